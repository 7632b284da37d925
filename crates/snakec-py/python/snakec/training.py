"""``snakec train`` from Python: chapter 4's learners (BER with DDPG, and the DDPG, HER
and PPO baselines) on a design's robot, writing the same run folder as the CLI::

    run = snakec.train(algo="ber", task="fixed", epochs=200, seed=0, out="runs/ber-0")
    run.log["return"], run.log["success"]
    snakec.train(out="runs/ber-0", resume=True, epochs=400)   # continues bit for bit
    ev = snakec.evaluate(policy="runs/ber-0", targets=50)      # Table 4.1's protocol

The design defaults to ``designs/nav2023.toml``, the §4.2.3 robot. ``config`` is a
training config as TOML text or a path to one (docs/rl.md lists every field); the
keywords replace its fields. Training runs with the GIL released; Ctrl-C stops it
between epochs, writes a checkpoint (with ``out``) and raises KeyboardInterrupt.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from . import Design, DesignLike, Diagnostic, _native, _raise_on_errors

__all__ = ["TrainingRun", "train"]


@dataclass
class TrainingRun:
    """A finished (or stopped) training run."""

    #: Epochs trained in all.
    epoch: int
    #: One array per column of log.csv (epoch, return, success, steps, p_b, ...).
    log: dict[str, np.ndarray]
    #: The full training config, as TOML.
    config: str
    #: policy.safetensors, as bytes (also in ``out`` when given).
    policy: bytes
    #: The run folder, when the run wrote one.
    out: Path | None
    diagnostics: list[Diagnostic]


def _run_design(run_dir: Path) -> Design:
    """The design a run folder recorded: its text as read, with its ``--set`` overrides."""
    info = json.loads((run_dir / "run.json").read_text(encoding="utf-8"))
    text = (run_dir / "design.toml").read_text(encoding="utf-8")
    return Design(str(run_dir / "design.toml"), text, tuple(info["set"]))


def _config_text(config: str | os.PathLike[str] | None) -> str:
    if config is None:
        return ""
    if isinstance(config, os.PathLike) or (isinstance(config, str) and "=" not in config and "\n" not in config):
        return Path(os.fspath(config)).read_text(encoding="utf-8")
    if isinstance(config, str):
        return config
    raise TypeError(f"config must be TOML text or a path, not {type(config).__name__}")


def _write(out: Path, files) -> None:
    # Each file appears whole: a temporary sibling, then a rename over the target.
    for name, data in files:
        tmp = out / f".{name}.{os.getpid()}.tmp"
        tmp.write_bytes(data)
        os.replace(tmp, out / name)


def _log(header: str, rows: list[str]) -> dict[str, np.ndarray]:
    names = header.split(",")
    values = np.array([[float(v) for v in r.split(",")] for r in rows], dtype=np.float64).reshape(-1, len(names))
    cols = {n: values[:, i] for i, n in enumerate(names)}
    for n in ("epoch", "steps"):
        cols[n] = cols[n].astype(np.int64)
    for n in ("success", "backward"):
        cols[n] = cols[n].astype(bool)
    return cols


def train(
    design: DesignLike | None = None,
    *,
    algo: str | None = None,
    task: str | None = None,
    epochs: int | None = None,
    seed: int | None = None,
    config: str | os.PathLike[str] | None = None,
    checkpoint_every: int | None = None,
    elements: int | None = None,
    steps_per_period: int | None = None,
    out: str | os.PathLike[str] | None = None,
    resume: bool = False,
    overrides: Mapping[str, Any] | None = None,
) -> TrainingRun:
    """Trains a controller for the navigation task, as ``snakec train``.

    ``algo`` is ``"ber"``, ``"ddpg"``, ``"her"`` or ``"ppo"``; ``task`` is ``"fixed"``
    (the target (0, 0.5 m)) or ``"random"`` (the half ring with its curriculum). With
    ``out``, the run folder is written at every checkpoint exactly as the CLI writes it,
    and ``resume=True`` continues the run found there (only ``epochs`` and
    ``checkpoint_every`` may change). Raises DesignError for a design with errors,
    ValueError for bad settings, a design that cannot navigate, or an ``out`` that
    already holds a run."""
    from .planning import _design

    for name, v in (("algo", algo), ("task", task)):
        if v is not None and not isinstance(v, str):
            raise TypeError(f"{name} must be a str, not {type(v).__name__}")
    flags = {
        "algo": algo,
        "task": task,
        "epochs": epochs,
        "seed": seed,
        "checkpoint_every": checkpoint_every,
        "elements": elements,
        "steps_per_period": steps_per_period,
    }
    folder = Path(os.fspath(out)) if out is not None else None
    run_name = folder.name if folder is not None else "run"
    if resume:
        if folder is None:
            raise ValueError("resume=True needs out=<the run folder>")
        d = _run_design(folder)
        rows = (folder / "log.csv").read_text(encoding="utf-8").splitlines()[1:]
        report, run = _native.Training.resume(
            d.name,
            d.text,
            list(d.overrides),
            (folder / "config.toml").read_text(encoding="utf-8"),
            flags,
            (folder / "checkpoint.safetensors").read_bytes(),
            rows,
            run_name,
        )
    else:
        if folder is not None and (folder / "checkpoint.safetensors").exists():
            raise ValueError(f"{folder} already holds a run; pass resume=True to continue it, or choose another out")
        d = _design(design, overrides)
        report, run = _native.Training.start(d.name, d.text, list(d.overrides), _config_text(config), flags, run_name)
    diags = _raise_on_errors(report)
    if folder is not None and not resume:
        folder.mkdir(parents=True, exist_ok=True)
        _write(folder, run.inputs(d.name, d.text, list(d.overrides)))
    elif folder is not None:
        # A resumed run may be longer: its config says so, as the CLI's does.
        _write(folder, [("config.toml", run.config.encode())])
    try:
        while not run.finished:
            run.run(run.checkpoint_every - run.epoch % run.checkpoint_every)
            if folder is not None:
                _write(folder, run.state())
    except KeyboardInterrupt:
        if folder is not None:
            _write(folder, run.state())
        raise
    state = dict(run.state())
    return TrainingRun(
        epoch=run.epoch,
        log=_log(*run.log),
        config=run.config,
        policy=state["policy.safetensors"],
        out=folder,
        diagnostics=diags,
    )
