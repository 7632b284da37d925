"""snakec.navigate and snakec.evaluate: the CLI's files and rows bit for bit, the
planner's determinism, the plant mismatch and the argument errors (Ctrl-C is in
test_errors.py, with the other long calls)."""

import csv
import json
import math

import numpy as np
import pytest

import snakec
from conftest import DESIGNS, run_cli


def r9(x: float) -> float:
    """The emitter's rounding (snakec_emit::num::r): 9 significant digits, 0 for
    non-finite values."""
    if not math.isfinite(x) or x == 0.0:
        return 0.0
    return float(f"{x:.8e}")


@pytest.fixture(scope="module")
def nav():
    # The defaults: designs/nav2023.toml, target (0, 0.5), the grid planner.
    return snakec.navigate()


def test_navigate_reaches_the_target_and_equals_the_cli(nav, root, tmp_path, monkeypatch):
    monkeypatch.chdir(root)
    run_cli("navigate", "designs/nav2023.toml", "--target", "0,0.5", "-o", tmp_path / "x.csv")
    assert nav.success and nav.time < 150.0 and nav.v_avg > 0.0
    for ext in ("csv", "svg", "json"):
        assert getattr(nav, ext) == (tmp_path / f"x.{ext}").read_text(), ext
    assert nav.summary == json.loads((tmp_path / "x.json").read_text())
    assert (nav.success, nav.time, nav.v_avg) == (True, nav.summary["time_s"], nav.summary["v_avg_m_per_s"])
    with open(tmp_path / "x.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert list(nav.columns) == list(rows[0])
    for name, col in nav.columns.items():
        assert col.dtype == np.float64 and len(col) == len(rows)
        assert [r9(v) for v in col] == [float(row[name]) for row in rows], name


def test_navigate_from_a_path_with_overrides_equals_the_cli_with_set(root, tmp_path, monkeypatch):
    monkeypatch.chdir(root)
    args = ("--target", "0.3,0.2", "--planner", "cem", "--candidates", "6", "--elites", "2", "--iterations", "2")
    run_cli("navigate", "designs/nav2023.toml", *args, "--set", "waveform.period=\"1.2 s\"", "-o", tmp_path / "c.csv")
    got = snakec.navigate(
        "designs/nav2023.toml",
        (0.3, 0.2),
        planner="cem",
        candidates=6,
        elites=2,
        iterations=2,
        overrides={"waveform.period": "1.2 s"},
    )
    assert got.csv == (tmp_path / "c.csv").read_text()
    assert got.summary == json.loads((tmp_path / "c.json").read_text())


def test_navigate_with_adaptation_equals_the_cli(root, tmp_path, monkeypatch):
    monkeypatch.chdir(root)
    run_cli("navigate", "designs/nav2023.toml", "--target", "0.3,0.2", "--adapt", "-o", tmp_path / "a.csv")
    got = snakec.navigate(target=(0.3, 0.2), adapt=True)
    assert got.summary == json.loads((tmp_path / "a.json").read_text())
    assert got.summary["planner"]["adapt"] is True
    assert got.summary["planner"]["fitted_k_b_factor"] in (0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3)
    with pytest.raises(TypeError, match="adapt"):
        snakec.navigate(adapt=1)


def test_the_random_planner_is_deterministic_in_its_seed():
    kw = dict(target=(0.0, 0.5), planner="random", candidates=10)
    a, b, c = (snakec.navigate(seed=s, **kw) for s in (3, 3, 4))
    assert a.csv == b.csv and a.summary == b.summary
    for name in a.columns:
        np.testing.assert_array_equal(a.columns[name], b.columns[name])
    assert a.summary["planner"]["seed"] == 3 and c.summary["planner"]["seed"] == 4
    assert a.csv != c.csv


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def assert_rows_equal(ev, rows, labels):
    """Every episode column equals the CLI's CSV; floats exactly (the CLI prints
    them in full)."""
    assert len(ev) == len(rows)
    cols = ev.columns
    assert list(cols) == list(rows[0])
    for i, row in enumerate(rows):
        assert cols["plant"][i] == row["plant"]
        assert labels[cols["controller"][i]] == row["controller"]
        assert int(cols["seed"][i]) == int(row["seed"])
        assert int(cols["success"][i]) == int(row["success"])
        assert int(cols["steps"][i]) == int(row["steps"])
        for name in ("target_x", "target_y", "time", "v_avg", "distance", "deflection", "return"):
            assert cols[name][i] == float(row[name]), (i, name)


def test_evaluate_equals_the_cli_rows(root, tmp_path, monkeypatch):
    monkeypatch.chdir(root)
    run_cli("evaluate", "designs/nav2023.toml", "--targets", "2", "--seeds", "0", "-o", tmp_path / "e.csv")
    ev = snakec.evaluate(targets=2, seeds=(0,))
    assert_rows_equal(ev, read_rows(tmp_path / "e.csv"), {"mpc": "MPC"})
    assert ev.plant == "nominal" and ev.targets.shape == (2, 2)
    np.testing.assert_array_equal(ev.targets, np.stack([ev.columns["target_x"], ev.columns["target_y"]], axis=1))
    s = ev.scores["mpc"]
    assert s["episodes"] == 2
    assert s["success_rate"] == pytest.approx(100.0 * ev.columns["success"].mean())
    for name in ("v_avg", "distance", "deflection", "time"):
        assert s[name] == pytest.approx(ev.columns[name].mean())


def test_a_mismatch_changes_the_plant_as_the_cli_does(root, tmp_path, monkeypatch):
    # The random baseline keeps this cheap: it never plans, and always runs 150 s.
    monkeypatch.chdir(root)
    args = ("--controller", "random", "--targets", "1", "--seeds", "5")
    run_cli("evaluate", "designs/nav2023.toml", *args, "--mismatch", "mu_t=0.8", "-o", tmp_path / "m.csv")
    kw = dict(controllers=("random",), targets=1, seeds=(5,))
    nominal = snakec.evaluate(**kw)
    perturbed = snakec.evaluate(mismatch={"mu_t": 0.8}, **kw)
    assert_rows_equal(perturbed, read_rows(tmp_path / "m.csv"), {"random": "random"})
    assert perturbed.plant == "mu_t×0.8" and nominal.plant == "nominal"
    assert perturbed.columns["distance"][0] != nominal.columns["distance"][0]
    # A factor of 1 is the nominal plant.
    assert snakec.evaluate(mismatch={"mu_t": 1.0}, **kw).columns["return"][0] == nominal.columns["return"][0]


@pytest.mark.parametrize(
    "kw,exc,words",
    [
        (dict(planner="astar"), ValueError, "planner"),
        (dict(planner=1), TypeError, "planner"),
        (dict(candidates=0), ValueError, "candidates"),
        (dict(candidates=2.5), TypeError, "candidates"),
        (dict(horizon=0), ValueError, "horizon"),
        (dict(seed=-1), ValueError, "seed"),
        (dict(model_elements=4), ValueError, "model_elements"),
        (dict(planner="cem", candidates=4, elites=5), ValueError, "elites"),
        (dict(target=(0.5,)), ValueError, "target"),
        (dict(target=(0.0, float("nan"))), ValueError, "target"),
        (dict(target="0,0.5"), TypeError, "target"),
        (dict(target=(0.0, None)), TypeError, "target"),
        (dict(target=(0.01, 0.02)), ValueError, "target is 22 mm from the start"),
        (dict(overrides="waveform.period=1"), TypeError, "overrides"),
    ],
)
def test_navigate_refuses_bad_arguments(kw, exc, words):
    with pytest.raises(exc, match=words):
        snakec.navigate(**kw)


@pytest.mark.parametrize(
    "kw,exc,words",
    [
        (dict(mismatch={"mu_x": 0.8}), ValueError, "mismatch: `mu_x` is an unknown parameter; known: mu_f, mu_b, mu_t"),
        (dict(mismatch={"mu_t": 0.0}), ValueError, "positive"),
        (dict(mismatch={"k_b": -1.2}), ValueError, "positive"),
        (dict(mismatch={"k_b": "1.2"}), TypeError, "mismatch"),
        (dict(mismatch=[("mu_t", 0.8)]), TypeError, "mismatch"),
        (dict(controllers=("ppo",)), ValueError, "controllers"),
        (dict(controllers=("mpc", "mpc")), ValueError, "controllers"),
        (dict(controllers=()), ValueError, "controllers"),
        (dict(targets=0), ValueError, "targets"),
        (dict(seeds=()), ValueError, "seeds"),
        (dict(seeds=(0, "1")), TypeError, "seeds"),
        (dict(target_seed=-3), ValueError, "target_seed"),
    ],
)
def test_evaluate_refuses_bad_arguments(kw, exc, words):
    with pytest.raises(exc, match=words):
        snakec.evaluate(**kw)


@pytest.mark.parametrize("call", [snakec.navigate, lambda d: snakec.evaluate(d, targets=1, seeds=(0,))])
def test_a_design_that_cannot_navigate_says_why(call):
    with pytest.raises(ValueError, match="navigation needs a planar design") as e:
        call(DESIGNS / "spiral6.toml")
    assert not isinstance(e.value, snakec.DesignError)


def test_design_errors_raise_design_error():
    with pytest.raises(snakec.DesignError) as e:
        snakec.navigate(overrides={"waveform.amplitude": "-3 psi"})
    assert any(d.is_error for d in e.value.diagnostics)
    with pytest.raises(snakec.DesignError):
        snakec.evaluate(snakec.loads("name = 3"), targets=1, seeds=(0,))


def test_the_api_is_exported_with_docstrings():
    for name in ("navigate", "evaluate", "Navigation", "Evaluation"):
        assert name in snakec.__all__ and getattr(snakec, name).__doc__
    assert snakec._native.navigate.__doc__ and snakec._native.evaluate.__doc__
