"""The model-predictive planner and the Table 4.1 evaluation, as ``snakec navigate``
and ``snakec evaluate`` run them::

    nav = snakec.navigate(target=(0.0, 0.5))
    nav.success, nav.time, nav.v_avg
    ev = snakec.evaluate(controllers=("mpc", "random"), targets=10, seeds=(0,))
    ev.scores["mpc"]["success_rate"]

The design defaults to ``designs/nav2023.toml`` (the §4.2.3 snake), as in the
environments. The task runs at the design's ``[simulation]`` resolution and every
planner keyword has the CLI's default, so a call returns what the CLI writes for the
same options: the same trajectory, summary and episode rows, bit for bit.

Planner keywords (``navigate`` and ``evaluate``):

- ``planner``: ``"grid"`` (a k × k grid over the two biases, both wave directions),
  ``"random"`` (random shooting) or ``"cem"`` (the cross-entropy method);
- ``candidates``: grid values per bias axis (default 3, i.e. 18 actions), or draws per
  round for random (default 50) and cem (default 20);
- ``horizon``: periods each candidate is rolled out for (default 3);
- ``iterations``, ``elites``: cem's rounds per decision (default 3) and elites per round
  (default 5); only the cem planner takes them;
- ``seed`` (``navigate`` only): the seed of the planner's draws (random, cem);
- ``model_elements``, ``model_steps``: the planning model's resolution;
- ``adapt``: re-fit the model's K_b and μ_t online from the plant's motion.
"""

from __future__ import annotations

import json
import math
import os
import numbers
import operator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from . import DesignLike, Diagnostic, _native, _raise_on_errors, _source, loads

__all__ = ["Evaluation", "Navigation", "evaluate", "navigate"]

_PLANNERS = ("grid", "random", "cem")
_CONTROLLERS = ("mpc", "random", "policy")
_U64 = 2**64


def _design(design: DesignLike | None, overrides: Mapping[str, Any] | None):
    # None is the environments' default robot, shipped inside the module.
    if design is None:
        return loads(_native.NAV2023_TOML, overrides, name="designs/nav2023.toml")
    return _source(design, overrides)


def _int(name: str, value, minimum: int, maximum: int | None = None) -> int:
    if isinstance(value, bool):
        raise TypeError(f"{name} must be an int, not bool")
    try:
        v = operator.index(value)
    except TypeError:
        raise TypeError(f"{name} must be an int, not {type(value).__name__}") from None
    if v < minimum or (maximum is not None and v > maximum):
        bound = f"at least {minimum}" if maximum is None else f"in {minimum}..{maximum}"
        raise ValueError(f"{name} must be {bound}, not {v}")
    return v


def _bool(name: str, value) -> bool:
    if not isinstance(value, bool):
        raise TypeError(f"{name} must be a bool, not {type(value).__name__}")
    return value


def _planner(planner, candidates, horizon, iterations, elites, seed, model_elements, model_steps, adapt) -> dict:
    if not isinstance(planner, str):
        raise TypeError(f"planner must be a str ('grid', 'random' or 'cem'), not {type(planner).__name__}")
    if planner not in _PLANNERS:
        raise ValueError(f"planner must be 'grid', 'random' or 'cem', not {planner!r}")
    return dict(
        kind=planner,
        candidates=None if candidates is None else _int("candidates", candidates, 1),
        horizon=_int("horizon", horizon, 1),
        iterations=None if iterations is None else _int("iterations", iterations, 1),
        elites=None if elites is None else _int("elites", elites, 1),
        seed=_int("seed", seed, 0, _U64 - 1),
        model_elements=_int("model_elements", model_elements, 8),
        model_steps=_int("model_steps", model_steps, 1),
        adapt=_bool("adapt", adapt),
    )


def _target(target) -> list[float]:
    if isinstance(target, (str, bytes)) or not hasattr(target, "__len__"):
        raise TypeError(f"target must be two numbers (x, y) in m, not {type(target).__name__}")
    if len(target) != 2:
        raise ValueError(f"target must be two numbers (x, y) in m, not {len(target)}")
    out = []
    for v in target:
        if isinstance(v, bool) or not isinstance(v, numbers.Real):
            raise TypeError(f"target must be two numbers (x, y) in m, not {target!r}")
        out.append(float(v))
    if not all(math.isfinite(v) for v in out):
        raise ValueError(f"target must be two finite numbers (x, y) in m, not {tuple(out)}")
    return out


@dataclass
class Navigation:
    """A closed-loop run of the planner to a target (``snakec navigate``).

    ``columns`` are the trajectory CSV's columns at full precision, one row per
    simulator step from the start: t, x, y (the COM, m), heading (rad, unwrapped),
    b_a1, b_a2 (the biases in force, as fractions of b_m) and c (the wave direction,
    ±1). ``summary`` is the JSON summary with the Table 4.1 metrics; ``csv``, ``svg``
    and ``json`` are the three files the CLI writes, byte for byte."""

    columns: dict[str, np.ndarray]
    summary: dict
    csv: str
    svg: str
    json: str
    diagnostics: list[Diagnostic]

    @property
    def success(self) -> bool:
        """Whether the COM came within the target radius before the time limit."""
        return bool(self.summary["success"])

    @property
    def time(self) -> float:
        """The episode's length t_ep, s (the time limit when the target was missed)."""
        return float(self.summary["time_s"])

    @property
    def v_avg(self) -> float:
        """ΔL₀/t_ep, m/s (Table 4.1)."""
        return float(self.summary["v_avg_m_per_s"])


def navigate(
    design: DesignLike | None = None,
    target: Sequence[float] = (0.0, 0.5),
    *,
    planner: str = "grid",
    candidates: int | None = None,
    horizon: int = 3,
    iterations: int | None = None,
    elites: int | None = None,
    seed: int = 0,
    model_elements: int = 36,
    model_steps: int = 40,
    adapt: bool = False,
    overrides: Mapping[str, Any] | None = None,
) -> Navigation:
    """Drives the design's robot from the origin (heading along +x) to ``target``
    (x, y in m) with the model-predictive planner, as ``snakec navigate DESIGN
    --target X,Y``; see the module for the planner keywords. Raises DesignError, or
    ValueError for a design that cannot navigate, bad planner settings or a target
    within the arrival radius (0.03 m) of the start."""
    goal = _target(target)
    settings = _planner(planner, candidates, horizon, iterations, elites, seed, model_elements, model_steps, adapt)
    d = _design(design, overrides)
    report, run = _native.navigate(d.name, d.text, list(d.overrides), goal, settings)
    diags = _raise_on_errors(report)
    cols, csv, svg, summary = run
    return Navigation(dict(cols), json.loads(summary), csv, svg, summary, diags)


@dataclass
class Evaluation:
    """The Table 4.1 protocol's results (``snakec evaluate``) on one plant.

    ``columns`` has one row per episode, in the CLI's CSV order (controller, then
    seed, then target): plant, controller (as named in ``controllers``; the CLI's CSV
    spells the planner "MPC"), seed, target_x, target_y, success, time, v_avg,
    distance, deflection, steps and return. ``scores[controller]`` holds the means over
    its episodes: episodes, success_rate (%), v_avg (m/s), distance (m/m), deflection
    (rad) and time (s). ``targets`` (N, 2) are the half-ring targets; ``plant`` is
    "nominal" or the perturbed factors."""

    columns: dict[str, np.ndarray]
    scores: dict[str, dict[str, float]]
    targets: np.ndarray
    plant: str
    diagnostics: list[Diagnostic]

    def __len__(self) -> int:
        return len(self.columns["seed"])


def _controllers(controllers) -> list[str]:
    if isinstance(controllers, str):
        controllers = (controllers,)
    if not isinstance(controllers, Sequence) or not all(isinstance(c, str) for c in controllers):
        raise TypeError("controllers must be a sequence of 'mpc', 'random' and 'policy'")
    if not controllers:
        raise ValueError("controllers must name at least one of 'mpc', 'random' and 'policy'")
    for c in controllers:
        if c not in _CONTROLLERS:
            raise ValueError(f"controllers: {c!r} is not 'mpc', 'random' or 'policy'")
    if len(set(controllers)) != len(controllers):
        raise ValueError(f"controllers must not repeat a name: {list(controllers)}")
    return list(controllers)


def _seeds(seeds) -> list[int]:
    if isinstance(seeds, (str, bytes)) or not isinstance(seeds, (Sequence, np.ndarray)):
        raise TypeError(f"seeds must be a sequence of ints, not {type(seeds).__name__}")
    if len(seeds) == 0:
        raise ValueError("seeds must not be empty")
    return [_int("seeds", s, 0, _U64 - 1) for s in seeds]


def _mismatch(mismatch) -> list[tuple[str, float]]:
    if mismatch is None:
        return []
    if not isinstance(mismatch, Mapping):
        raise TypeError(
            f"mismatch must be a dict of parameter names to factors, e.g. {{'mu_t': 0.8}}, not {type(mismatch).__name__}"
        )
    out = []
    for k, f in mismatch.items():
        if not isinstance(k, str):
            raise TypeError(f"mismatch: key {k!r} must be a parameter name (mu_f, mu_b, mu_t, k_b, period, gain)")
        if isinstance(f, bool) or not isinstance(f, numbers.Real):
            raise TypeError(f"mismatch[{k!r}] must be a number, not {type(f).__name__}")
        out.append((k, float(f)))
    # Names and factors are checked in Rust, which knows the parameters.
    return out


def evaluate(
    design: DesignLike | None = None,
    *,
    controllers: Sequence[str] | None = None,
    policy: str | os.PathLike[str] | None = None,
    targets: int = 50,
    target_seed: int = 2023,
    seeds: Sequence[int] = (0, 1, 2),
    mismatch: Mapping[str, float] | None = None,
    planner: str = "grid",
    candidates: int | None = None,
    horizon: int = 3,
    iterations: int | None = None,
    elites: int | None = None,
    model_elements: int = 36,
    model_steps: int = 40,
    adapt: bool = False,
    overrides: Mapping[str, Any] | None = None,
) -> Evaluation:
    """Scores controllers by the Table 4.1 protocol, as ``snakec evaluate``: every
    seed meets every one of ``targets`` half-ring targets drawn from ``target_seed``.
    ``controllers`` are ``"mpc"`` (the planner, with the planner keywords; see the
    module), ``"random"`` (uniform actions) and ``"policy"``: a trained policy, from
    ``policy`` (a ``snakec train`` run folder or its ``policy.safetensors``), played
    greedily. With a run folder and no ``design``, the run's own design is used. The
    default is ``("policy",)`` when ``policy`` is given, else ``("mpc",)``. ``mismatch`` perturbs the plant, not
    the planner's model: factors on the nominal parameters, e.g. ``{"mu_t": 0.8}``
    (mu_f, mu_b, mu_t, k_b, period, gain). There is no planner ``seed``: each
    episode's seed comes from ``seeds`` and the target (the CLI's ``--seed`` has no
    effect here). Raises DesignError, or ValueError for a design that cannot navigate
    or bad settings; Ctrl-C stops it between periods."""
    if controllers is None:
        controllers = ("policy",) if policy is not None else ("mpc",)
    names = _controllers(controllers)
    policy_bytes = None
    if "policy" in names:
        if policy is None:
            raise ValueError("the 'policy' controller needs policy=<run folder or policy.safetensors>")
        path = Path(os.fspath(policy))
        run_dir = path if path.is_dir() else None
        file = path / "policy.safetensors" if run_dir else path
        policy_bytes = file.read_bytes()
        if design is None and run_dir is not None:
            from .training import _run_design

            design, overrides = _run_design(run_dir), None
    n = _int("targets", targets, 1)
    tseed = _int("target_seed", target_seed, 0, _U64 - 1)
    ss = _seeds(seeds)
    mm = _mismatch(mismatch)
    # The planner's seed is replaced by each episode's, so any value gives the same.
    settings = _planner(planner, candidates, horizon, iterations, elites, 0, model_elements, model_steps, adapt)
    d = _design(design, overrides)
    report, out = _native.evaluate(d.name, d.text, list(d.overrides), names, n, tseed, ss, mm, settings, policy_bytes)
    diags = _raise_on_errors(report)
    cols, rows, plant, goals, scores = out
    columns = {"plant": np.full(len(rows), plant), "controller": np.array(rows, dtype=str)}
    columns.update(cols)
    keys = ("episodes", "success_rate", "v_avg", "distance", "deflection", "time")
    return Evaluation(
        columns=columns,
        scores={c: dict(zip(keys, s)) for c, s in scores},
        targets=np.array(goals, dtype=np.float64).reshape(-1, 2),
        plant=plant,
        diagnostics=diags,
    )
