"""Errors the way Python users expect them: DesignError with diagnostics, TypeError and
ValueError naming the argument, no crash for any input (hypothesis), and Ctrl-C."""

import signal
import subprocess
import sys
import textwrap
import time

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import snakec
from conftest import DESIGNS

SNAKE6 = (DESIGNS / "snake6.toml").read_text()


def test_design_error_carries_the_diagnostics():
    bad = SNAKE6.replace('period = "1 s"', 'period = "1 kg"', 1)
    assert bad != SNAKE6
    with pytest.raises(snakec.DesignError) as e:
        snakec.compile(snakec.loads(bad, name="bad.toml"))
    err = e.value
    assert isinstance(err, ValueError)
    d = err.diagnostics[0]
    assert d.is_error and d.code.startswith("E") and d.file == "bad.toml"
    line = next(i for i, l in enumerate(bad.splitlines(), 1) if 'period = "1 kg"' in l)
    assert d.line == line and d.column == bad.splitlines()[line - 1].index('"1 kg"') + 1
    assert d.hint, "a unit error comes with a hint"
    # str() is the rustc-style rendering, with the file, the line and a caret.
    s = str(err)
    assert f"bad.toml:{line}:" in s and "^" in s and d.code in s
    assert d.rendered in s


def test_check_reports_instead_of_raising():
    diags = snakec.check(snakec.loads("[robot]\nname = 3\n"))
    assert diags and all(isinstance(d, snakec.Diagnostic) for d in diags)
    assert any(d.is_error for d in diags)


@pytest.mark.parametrize(
    "call,exc,match",
    [
        (lambda: snakec.check(42), TypeError, "design must be a path"),
        (lambda: snakec.check(DESIGNS / "snake6.toml", overrides=[("a", 1)]), TypeError, "overrides must be a mapping"),
        (lambda: snakec.check(DESIGNS / "snake6.toml", overrides={1: "x"}), TypeError, "key 1"),
        (lambda: snakec.check(DESIGNS / "snake6.toml", overrides={"waveform.period": object()}), TypeError, r"overrides\['waveform.period'\]"),
        (lambda: snakec.loads(b"[robot]"), TypeError, "text must be a str"),
        (lambda: snakec.sweep(DESIGNS / "spiral6.toml", vary="waveform.bend"), TypeError, "vary must be"),
        (lambda: snakec.sweep(DESIGNS / "spiral6.toml", vary={"waveform.bend": 3}), TypeError, r"vary\['waveform.bend'\]"),
        (lambda: snakec.sweep(DESIGNS / "spiral6.toml", vary={"waveform.bend": "1..2"}), ValueError, "waveform.bend"),
        (lambda: snakec.sweep(DESIGNS / "spiral6.toml", vary={"waveform.bend": "0deg..10deg:1deg"}, metrics=["nonsense"]), ValueError, "unknown metric `nonsense`"),
        (lambda: snakec.sweep(DESIGNS / "spiral6.toml", vary={"waveform.bend": "0deg..10deg:1deg"}, metrics=["tip_x"]), ValueError, "does not apply"),
        (lambda: snakec.sweep(DESIGNS / "spiral6.toml", vary={"waveform.bend": "0deg..10deg:1deg"}, shard=(3, 2)), ValueError, "shard"),
        (lambda: snakec.simulate(DESIGNS / "spiral6.toml", periods="3"), TypeError, "periods must be an int"),
        (lambda: snakec.simulate(DESIGNS / "spiral6.toml", periods=0), ValueError, "periods must be at least 1"),
        (lambda: snakec.build(DESIGNS / "spiral6.toml", out=3), TypeError, "out must be"),
        (lambda: snakec.check(DESIGNS / "missing.toml"), FileNotFoundError, "missing.toml"),
    ],
)
def test_bad_arguments_name_the_argument(call, exc, match):
    with pytest.raises(exc, match=match):
        call()


toml_ish = st.lists(st.sampled_from(list('[]=".,#\n abcdefgilmnoprstuvwxyz0123456789_-{}') + ["mm", "psi", "kPa", "[planar]", "modules", "[robot]", "family"]), max_size=120).map("".join)
values = st.recursive(
    st.one_of(st.text(max_size=20), st.integers(), st.floats(allow_nan=True, allow_infinity=True), st.booleans()),
    lambda inner: st.lists(inner, max_size=4),
    max_leaves=8,
)
paths = st.one_of(
    st.sampled_from(["waveform.amplitude", "waveform.period", "planar.modules", "robot.name", "skin.rows", "planar.routing", "simulation.body_points"]),
    st.text(max_size=30),
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(text=st.one_of(st.text(max_size=400), toml_ish, st.binary(max_size=200).map(lambda b: b.decode("latin-1"))))
def test_no_text_crashes_check(text):
    diags = snakec.check(snakec.loads(text))
    assert all(isinstance(d, snakec.Diagnostic) for d in diags)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(overrides=st.dictionaries(paths, values, max_size=4))
def test_no_override_map_crashes(overrides):
    try:
        diags = snakec.check(snakec.loads(SNAKE6), overrides=overrides)
    except TypeError:
        return  # a value Python cannot express as TOML, refused by name
    for d in diags:
        assert d.code and d.message


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    overrides=st.dictionaries(
        st.sampled_from(["waveform.amplitude", "waveform.period", "spiral.twist", "spiral.radius", "waveform.bend", "spiral.sections"]),
        st.one_of(st.sampled_from(["0 mm", "-3 deg", "1e300 psi", "nan s", "0.5 s", "200 kPa", "25deg"]), st.integers(-5, 40), st.floats()),
        max_size=3,
    )
)
def test_no_override_crashes_compile_or_simulate(overrides):
    design = snakec.load(DESIGNS / "spiral6.toml", overrides)
    for call in (lambda: snakec.compile(design), lambda: snakec.simulate(design, periods=1)):
        try:
            call()
        except (snakec.DesignError, ValueError):
            pass


def test_deep_nesting_is_an_error_not_a_stack_overflow():
    diags = snakec.check(snakec.loads("a = " + "[" * 100_000 + "]" * 100_000))
    assert any(d.is_error for d in diags)


INTERRUPT = textwrap.dedent(
    """
    import sys, time, snakec
    design = sys.argv[1]
    kind = sys.argv[2]
    print("start", flush=True)
    try:
        if kind == "sweep":
            snakec.sweep(design, vary={"waveform.bend": "0deg..150deg:0.001deg", "spiral.twist": "1deg..30deg:0.01deg"}, format="numpy")
        elif kind == "evaluate":
            snakec.evaluate(design, controllers=("mpc",), targets=50, seeds=(0, 1, 2))
        else:
            snakec.simulate(design, periods=40000)
    except KeyboardInterrupt:
        print("interrupted", time.monotonic(), flush=True)
        sys.exit(0)
    print("finished", flush=True)
    sys.exit(1)
    """
)


@pytest.mark.parametrize(
    "kind,design", [("sweep", "spiral6.toml"), ("simulate", "nav2023.toml"), ("evaluate", "nav2023.toml")]
)
def test_ctrl_c_interrupts_a_long_call_within_half_a_second(kind, design, tmp_path):
    script = tmp_path / "long.py"
    script.write_text(INTERRUPT)
    p = subprocess.Popen([sys.executable, str(script), str(DESIGNS / design), kind], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "start"
    time.sleep(1.5)  # well inside the call
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=30)
    assert p.returncode == 0, out
    word, at = out.split()
    assert word == "interrupted"
    assert float(at) - sent < 0.5, f"KeyboardInterrupt {float(at) - sent:.3f} s after SIGINT"
