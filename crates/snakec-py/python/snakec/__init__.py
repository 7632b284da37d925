"""snakec: a compiler for modular soft robots, from Python.

One TOML design goes in; the same checks, models and artifacts as the ``snakec`` CLI
come out, as Python objects and NumPy arrays::

    import snakec
    diags = snakec.check("designs/snake6.toml", overrides={"waveform.amplitude": "20 psi"})
    inst = snakec.compile("designs/snake6.toml")
    inst.predictions["serpentine"]["speed_m_per_s"]
    table = snakec.sweep("designs/spiral6.toml", vary={"waveform.bend": "60deg..120deg:10deg"})
    run = snakec.simulate("designs/nav2023.toml", periods=5)
    nav = snakec.navigate("designs/nav2023.toml", target=(0.0, 0.5))
    ev = snakec.evaluate("designs/nav2023.toml", controllers=("mpc", "random"), targets=10)
    run = snakec.train(algo="ber", epochs=100, out="runs/ber-0")   # chapter 4's learners

A design is a path (``str`` or ``os.PathLike``) or a :class:`Design` made by
:func:`load` or :func:`loads`. ``overrides`` are taken exactly like ``--set``: each
``"dotted.path": value`` pair is checked like the file, and errors point into it.

A design with errors raises :class:`DesignError` (a ``ValueError``) carrying the
diagnostics. Long calls release the GIL and stop on Ctrl-C. Importing snakec registers
its Gymnasium environments when Gymnasium is installed (see :mod:`snakec.envs`).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence, Union

import numpy as np

from . import _native
from ._native import InternalError, __version__

__all__ = [
    "Design",
    "DesignError",
    "Diagnostic",
    "Evaluation",
    "InternalError",
    "Instance",
    "Navigation",
    "Simulation",
    "SweepResult",
    "TrainingRun",
    "build",
    "check",
    "compile",
    "evaluate",
    "load",
    "loads",
    "metrics",
    "navigate",
    "simulate",
    "sweep",
    "train",
    "__version__",
]


@dataclass(frozen=True)
class Diagnostic:
    """One problem in a design: its stable code, where it is, and how to fix it."""

    severity: str
    code: str
    name: str
    message: str
    file: str | None
    line: int | None
    column: int | None
    end_line: int | None
    end_column: int | None
    label: str
    hints: tuple[str, ...]
    rendered: str = field(repr=False)

    @property
    def hint(self) -> str | None:
        """The hints joined by newlines, or None."""
        return "\n".join(self.hints) if self.hints else None

    @property
    def is_error(self) -> bool:
        return self.severity == "error"

    def __str__(self) -> str:
        return self.rendered


def _diagnostics(report: tuple[bool, str, str, list[str]]) -> list[Diagnostic]:
    _, js, _, each = report
    out = []
    for d, text in zip(json.loads(js), each):
        out.append(
            Diagnostic(
                severity=d["severity"],
                code=d["code"],
                name=d["name"],
                message=d["message"],
                file=d["file"],
                line=d["line"],
                column=d["column"],
                end_line=d["end_line"],
                end_column=d["end_column"],
                label=d["label"],
                hints=tuple(d["hints"]),
                rendered=text,
            )
        )
    return out


class DesignError(ValueError):
    """A design that snakec refuses. ``diagnostics`` lists every problem found;
    ``str()`` is the rustc-style rendering the CLI prints."""

    def __init__(self, diagnostics: list[Diagnostic], rendered: str):
        super().__init__(rendered)
        self.diagnostics = diagnostics
        self.rendered = rendered

    def __str__(self) -> str:
        return self.rendered


def _raise_on_errors(report: tuple[bool, str, str, list[str]]) -> list[Diagnostic]:
    diags = _diagnostics(report)
    if not report[0]:
        raise DesignError(diags, report[2])
    return diags


@dataclass(frozen=True)
class Design:
    """A design's source: its name (the file path, or ``<string>``), its TOML text and
    its overrides."""

    name: str
    text: str
    overrides: tuple[str, ...] = ()

    def with_overrides(self, overrides: Mapping[str, Any] | None) -> "Design":
        """The same design with more ``--set`` overrides, applied after these."""
        return Design(self.name, self.text, self.overrides + tuple(_override_strings(overrides)))


DesignLike = Union[str, "os.PathLike[str]", Design]


def load(path: str | os.PathLike[str], overrides: Mapping[str, Any] | None = None) -> Design:
    """Reads a design file. The path is kept as given, as the CLI names it in
    diagnostics and the manifest."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str or os.PathLike, not {type(path).__name__}")
    name = os.fspath(path)
    with open(name, encoding="utf-8") as f:
        text = f.read()
    return Design(name, text, tuple(_override_strings(overrides)))


def loads(text: str, overrides: Mapping[str, Any] | None = None, *, name: str = "<string>") -> Design:
    """A design from TOML text. ``name`` is how diagnostics name the source (the CLI
    uses the file path); ``overrides`` are applied like ``--set``."""
    if not isinstance(text, str):
        raise TypeError(f"text must be a str of TOML, not {type(text).__name__}")
    if not isinstance(name, str):
        raise TypeError(f"name must be a str, not {type(name).__name__}")
    return Design(name, text, tuple(_override_strings(overrides)))


def _toml_literal(key: str, value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        # JSON string escapes are valid TOML basic-string escapes.
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_literal(key, v) for v in value) + "]"
    raise TypeError(
        f"overrides[{key!r}]: a value must be a str (e.g. \"20 psi\"), int, float, bool or list, "
        f"not {type(value).__name__}"
    )


def _override_strings(overrides: Mapping[str, Any] | None) -> list[str]:
    if overrides is None:
        return []
    if not isinstance(overrides, Mapping):
        raise TypeError(f"overrides must be a mapping of dotted paths to values, not {type(overrides).__name__}")
    out = []
    for key, value in overrides.items():
        if not isinstance(key, str):
            raise TypeError(f"overrides: key {key!r} must be a str (a dotted path such as \"waveform.period\")")
        out.append(f"{key}={_toml_literal(key, value)}")
    return out


def _source(design: DesignLike, overrides: Mapping[str, Any] | None) -> Design:
    if isinstance(design, Design):
        return design.with_overrides(overrides)
    if isinstance(design, (str, os.PathLike)):
        return load(design, overrides)
    raise TypeError(
        f"design must be a path (str or os.PathLike) or a snakec.Design from snakec.load/loads, "
        f"not {type(design).__name__}"
    )


def check(design: DesignLike, overrides: Mapping[str, Any] | None = None) -> list[Diagnostic]:
    """Validates a design, as ``snakec check``: every diagnostic, errors and warnings.
    Never raises for a bad design; see ``Diagnostic.is_error``."""
    d = _source(design, overrides)
    return _diagnostics(_native.check(d.name, d.text, list(d.overrides)))


@dataclass(frozen=True)
class Instance:
    """A compiled design: the air-path map (``airpaths.json``, None for families
    without one), ``model.json``, and its model predictions (the family's blocks of
    model.json: serpentine, spiral, arm, skin)."""

    airpaths: dict | None
    model: dict
    diagnostics: list[Diagnostic]

    @property
    def predictions(self) -> dict:
        return {k: v for k, v in self.model.items() if k in ("serpentine", "spiral", "arm", "skin")}


def compile(design: DesignLike, overrides: Mapping[str, Any] | None = None) -> Instance:
    """Parses, validates and instantiates a design. Raises DesignError."""
    d = _source(design, overrides)
    report, airpaths, model = _native.compile(d.name, d.text, list(d.overrides))
    diags = _raise_on_errors(report)
    return Instance(
        airpaths=json.loads(airpaths) if airpaths is not None else None,
        model=json.loads(model) if model is not None else {},
        diagnostics=diags,
    )


def build(
    design: DesignLike,
    out: str | os.PathLike[str],
    overrides: Mapping[str, Any] | None = None,
    *,
    force: bool = False,
) -> list[Path]:
    """Writes every artifact of ``snakec build`` into the folder ``out``, byte for byte
    as the CLI does, atomically. A folder holding files its manifest.json does not list
    raises FileExistsError unless ``force``. Returns the written paths."""
    if not isinstance(out, (str, os.PathLike)):
        raise TypeError(f"out must be a folder path, not {type(out).__name__}")
    if not isinstance(force, bool):
        raise TypeError(f"force must be a bool, not {type(force).__name__}")
    d = _source(design, overrides)
    report, paths = _native.build(d.name, d.text, list(d.overrides), os.fspath(out), force)
    _raise_on_errors(report)
    return [Path(out) / p for p in paths]


def metrics() -> list[dict]:
    """The sweep metrics: name, unit, family ('' for any design with a skin) and
    description."""
    return [dict(name=n, unit=u, family=f, description=d) for n, u, f, d in _native.metrics()]


def _vary_strings(vary: Mapping[str, Any]) -> list[str]:
    if not isinstance(vary, Mapping) or not vary:
        raise TypeError(
            "vary must be a non-empty mapping of dotted paths to ranges, "
            "e.g. {\"waveform.bend\": \"60deg..120deg:10deg\"}"
        )
    out = []
    for key, rng in vary.items():
        if not isinstance(key, str):
            raise TypeError(f"vary: key {key!r} must be a str (a dotted path)")
        if isinstance(rng, (tuple, list)) and len(rng) == 3:
            start, end, step = (str(x) for x in rng)
            rng = f"{start}..{end}:{step}"
        if not isinstance(rng, str):
            raise TypeError(
                f"vary[{key!r}]: a range is \"START..END:STEP\" or (start, end, step), not {type(rng).__name__}"
            )
        out.append(f"{key}={rng}")
    return out


def _metric_names(metrics: Sequence[str] | None) -> list[str]:
    if metrics is None:
        return []
    if isinstance(metrics, str) or not all(isinstance(m, str) for m in metrics):
        raise TypeError("metrics must be a list of metric names (see snakec.metrics())")
    return list(metrics)


@dataclass
class SweepResult:
    """A sweep's valid points as columns (``columns[name]`` is a float64 array, or an
    array of strings for a field varied over words; a metric without a value is NaN),
    with the number of grid points, of invalid points (no
    row, as in the CSV) and the first invalid point's diagnostics."""

    columns: dict[str, np.ndarray]
    points: int
    invalid: int
    no_value: int
    first_error: list[Diagnostic] | None

    def to_arrow(self):
        """The columns as a ``pyarrow.Table``, sharing the arrays' memory; a metric
        without a value is null."""
        import pyarrow as pa

        arrays = []
        for col in self.columns.values():
            if col.dtype.kind != "f":
                arrays.append(pa.array(col))
                continue
            nan = np.isnan(col)
            arrays.append(pa.array(col, mask=nan) if nan.any() else pa.array(col))
        return pa.Table.from_arrays(arrays, names=list(self.columns))

    def __len__(self) -> int:
        return len(next(iter(self.columns.values()))) if self.columns else 0


def _prepare(design: DesignLike, vary, metrics, overrides):
    d = _source(design, overrides)
    report, plan = _native.SweepPlan.prepare(d.name, d.text, list(d.overrides), _vary_strings(vary), _metric_names(metrics))
    _raise_on_errors(report)
    return d, plan


def _result(names: list[str], parts: list[tuple], words: list[list[str]]) -> SweepResult:
    cols = [[] for _ in names]
    points = invalid = no_value = 0
    first = None
    for arrays, (p, i, n), err in parts:
        for c, a in zip(cols, arrays):
            c.append(a)
        points, invalid, no_value = points + p, invalid + i, no_value + n
        if first is None and err is not None:
            first = _diagnostics(err)
    columns = {
        name: (c[0] if len(c) == 1 else np.concatenate(c)) if c else np.empty(0) for name, c in zip(names, cols)
    }
    # A word axis comes as indices into its words.
    for name, w in zip(names, words):
        if w:
            columns[name] = np.asarray(w)[columns[name].astype(np.intp)]
    return SweepResult(columns, points, invalid, no_value, first)


def _format(result: SweepResult, format: str):
    if format not in ("auto", "numpy", "arrow"):
        raise ValueError(f"format must be 'auto', 'numpy' or 'arrow', not {format!r}")
    if format == "numpy":
        return result
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        if format == "arrow":
            raise
        return result
    return result.to_arrow()


def sweep(
    design: DesignLike,
    vary: Mapping[str, Any],
    metrics: Sequence[str] | None = None,
    overrides: Mapping[str, Any] | None = None,
    *,
    shard: tuple[int, int] | None = None,
    format: str = "auto",
):
    """A design-space sweep, as ``snakec sweep``: ``vary`` maps dotted paths to
    ``"START..END:STEP"`` ranges (with units), or to ``"WORD,WORD,..."`` for a field of
    words (``{"skin.arrangement": "RA,CA"}``), the first outermost. Returns the valid
    points' columns as a ``pyarrow.Table`` when pyarrow is installed (``format="auto"``
    or ``"arrow"``), else (or with ``format="numpy"``) a :class:`SweepResult`.
    ``shard=(k, n)`` computes the k-th (1-based) of n contiguous row ranges."""
    _, plan = _prepare(design, vary, metrics, overrides)
    lo, hi = _shard_range(plan.total, shard)
    return _format(_result(plan.columns, [plan.run(lo, hi)], plan.words), format)


def _shard_range(total: int, shard: tuple[int, int] | None) -> tuple[int, int]:
    if shard is None:
        return 0, total
    if not (isinstance(shard, tuple) and len(shard) == 2 and all(isinstance(x, int) for x in shard)):
        raise TypeError("shard must be a (k, n) tuple of ints")
    k, n = shard
    if not (1 <= k <= n):
        raise ValueError(f"shard {k}/{n}: need 1 <= k <= n")
    return total * (k - 1) // n, total * k // n


@dataclass
class Simulation:
    """A run of the design's model over time (``snakec simulate``): the trajectory
    CSV's columns as arrays, the planar body once per period (``body``, shape
    (periods + 1, N, 2)) and the JSON summary."""

    columns: dict[str, np.ndarray]
    body: np.ndarray | None
    summary: dict
    diagnostics: list[Diagnostic]


def simulate(
    design: DesignLike, periods: int | None = None, overrides: Mapping[str, Any] | None = None
) -> Simulation:
    """Runs the family's model for ``periods`` periods (default: the design's
    ``simulation.periods``). Raises DesignError, or ValueError for a run that cannot be
    made (no trajectory to track, too many rows)."""
    if periods is not None and (isinstance(periods, bool) or not isinstance(periods, int)):
        raise TypeError(f"periods must be an int, not {type(periods).__name__}")
    if periods is not None and periods < 1:
        raise ValueError(f"periods must be at least 1, not {periods}")
    d = _source(design, overrides)
    report, run = _native.simulate(d.name, d.text, list(d.overrides), periods)
    diags = _raise_on_errors(report)
    cols, summary = run
    body = cols.pop("body", None)
    return Simulation(dict(cols), body, json.loads(summary), diags)


# At the end: the module builds on the helpers above.
from .planning import Evaluation, Navigation, evaluate, navigate  # noqa: E402
from .training import TrainingRun, train  # noqa: E402

try:
    import gymnasium as _gymnasium  # noqa: F401
except ImportError:  # Gymnasium is optional: the environments need it.
    pass
else:
    from . import envs as _envs  # noqa: F401  (registers snakec/… environments)
