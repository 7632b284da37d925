"""The Python API against the CLI: the same diagnostics, the same build bytes, the same
sweep rows and the same trajectory."""

import csv
import io
import json

import numpy as np
import pyarrow as pa
import pytest

import snakec
from conftest import DESIGNS, run_cli

ALL = ["snake6", "spiral6", "arm2", "nav2023", "hu2009"]
CASES = sorted(f"tests/designs/{kind}/{p.name}" for kind in ("err", "warn") for p in (DESIGNS.parent / "tests" / "designs" / kind).glob("*.toml"))


@pytest.mark.parametrize("path", [f"designs/{n}.toml" for n in ALL] + CASES)
def test_check_matches_cli_json(path, root, monkeypatch):
    monkeypatch.chdir(root)
    cli = run_cli("check", path, "--format", "json", check=False)
    want = json.loads(cli.stdout)[0]["diagnostics"]
    got = snakec.check(path)
    assert [(d.severity, d.code, d.message, d.file, d.line, d.column, d.end_line, d.end_column, d.hints) for d in got] == [
        (d["severity"], d["code"], d["message"], d["file"], d["line"], d["column"], d["end_line"], d["end_column"], tuple(d["hints"]))
        for d in want
    ]
    assert any(d.is_error for d in got) == (cli.returncode == 1)
    if path.startswith("tests/designs/err"):
        assert any(d.is_error for d in got)
        # The error's own rendering is the CLI's text for it.
        text = run_cli("check", path, check=False).stderr
        assert all(d.rendered in text for d in got)


def test_overrides_are_taken_like_set(root, monkeypatch):
    monkeypatch.chdir(root)
    cli = run_cli("check", "designs/snake6.toml", "--set", 'waveform.amplitude="9000 psi"', "--format", "json", check=False)
    assert cli.returncode == 1
    want = json.loads(cli.stdout)[0]["diagnostics"]
    with pytest.raises(snakec.DesignError) as e:
        snakec.compile("designs/snake6.toml", overrides={"waveform.amplitude": "9000 psi"})
    got = e.value.diagnostics
    assert [(d.code, d.message, d.file, d.line, d.column, d.hints) for d in got] == [
        (d["code"], d["message"], d["file"], d["line"], d["column"], tuple(d["hints"])) for d in want
    ]
    assert got[0].file == "--set"
    # A valid override changes the model.
    slow = snakec.compile("designs/snake6.toml", overrides={"waveform.period": "2 s"})
    assert slow.model["drive"]["period_s"] == 2.0


def test_loads_from_a_string_equals_the_file():
    text = (DESIGNS / "spiral6.toml").read_text()
    a = snakec.compile(snakec.loads(text))
    b = snakec.compile(DESIGNS / "spiral6.toml")
    assert a.model == b.model
    assert a.predictions["spiral"] == b.model["spiral"]


def test_compile_returns_airpaths_and_predictions():
    inst = snakec.compile(DESIGNS / "snake6.toml")
    assert inst.airpaths["paths"] == 4 and len(inst.airpaths["routing"]) == 4
    assert inst.predictions["serpentine"]["speed_m_per_s"] > 0
    arm = snakec.compile(DESIGNS / "arm2.toml")
    assert arm.airpaths is None and "arm" in arm.predictions


@pytest.mark.parametrize("name", ["snake6", "arm2"])
def test_build_is_byte_for_byte_the_cli(name, root, tmp_path, monkeypatch):
    monkeypatch.chdir(root)
    run_cli("build", f"designs/{name}.toml", "-o", tmp_path / "cli")
    written = snakec.build(f"designs/{name}.toml", tmp_path / "py")
    cli_files = sorted(p.relative_to(tmp_path / "cli") for p in (tmp_path / "cli").rglob("*") if p.is_file())
    py_files = sorted(p.relative_to(tmp_path / "py") for p in written)
    assert cli_files == py_files and len(py_files) > 5
    for rel in cli_files:
        assert (tmp_path / "cli" / rel).read_bytes() == (tmp_path / "py" / rel).read_bytes(), rel


def test_build_refuses_foreign_files(tmp_path):
    out = tmp_path / "out"
    snakec.build(DESIGNS / "spiral6.toml", out)
    (out / "notes.txt").write_text("mine")
    with pytest.raises(FileExistsError, match="notes.txt"):
        snakec.build(DESIGNS / "spiral6.toml", out)
    assert (out / "notes.txt").exists()
    snakec.build(DESIGNS / "spiral6.toml", out, force=True)
    assert not (out / "notes.txt").exists()


def _cli_csv(path):
    rows = list(csv.reader(io.StringIO(path.read_text())))
    return rows[0], rows[1:]


@pytest.mark.parametrize(
    "name,vary",
    [
        ("spiral6", {"waveform.bend": "60deg..120deg:5deg", "spiral.twist": "5deg..25deg:5deg"}),
        ("spiral6", {"spiral.radius": "20mm..30mm:5mm"}),  # 30 mm is refused: no row
        ("arm2", {"poses.0.bend.0": "10deg..80deg:10deg"}),
        # The planar gait, over a field of words and a pressure.
        ("snake6", {"skin.arrangement": "RA,CA", "waveform.amplitude": "20psi..25psi:5psi"}),
    ],
)
def test_sweep_equals_the_cli_csv(name, vary, root, tmp_path, monkeypatch):
    monkeypatch.chdir(root)
    args = [a for k, v in vary.items() for a in ("--vary", f"{k}={v}")]
    run_cli("sweep", f"designs/{name}.toml", *args, "-o", tmp_path / "s.csv")
    header, rows = _cli_csv(tmp_path / "s.csv")
    r = snakec.sweep(f"designs/{name}.toml", vary=vary, format="numpy")
    assert list(r.columns) == header
    assert len(r) == len(rows)
    for j, name_ in enumerate(header):
        if r.columns[name_].dtype.kind == "U":
            assert list(r.columns[name_]) == [row[j] for row in rows], name_
            continue
        want = np.array([float(row[j]) if row[j] else np.nan for row in rows])
        # The CSV prints the shortest text that reads back as the same double.
        np.testing.assert_array_equal(r.columns[name_], want, err_msg=name_)
    assert r.points == len(rows) + r.invalid


def test_sweep_refused_points_have_no_row_and_say_why():
    r = snakec.sweep(DESIGNS / "spiral6.toml", vary={"spiral.radius": "20mm..30mm:5mm"}, format="numpy")
    assert r.invalid == 1 and len(r) == 2
    assert r.first_error and r.first_error[0].is_error


def test_sweep_arrow_shares_memory_and_shards_concatenate():
    vary = {"waveform.bend": "0deg..150deg:1deg", "spiral.twist": "1deg..30deg:1deg"}
    whole = snakec.sweep(DESIGNS / "spiral6.toml", vary=vary, format="numpy")
    table = whole.to_arrow()
    assert isinstance(snakec.sweep(DESIGNS / "spiral6.toml", vary=vary), pa.Table)
    col = whole.columns["pitch"]
    if not np.isnan(col).any():
        buf = table.column("pitch").chunk(0).buffers()[1]
        assert buf.address == col.ctypes.data, "the Arrow column copies the NumPy array"
    parts = [snakec.sweep(DESIGNS / "spiral6.toml", vary=vary, shard=(k, 3), format="numpy") for k in (1, 2, 3)]
    for name in whole.columns:
        np.testing.assert_array_equal(np.concatenate([p.columns[name] for p in parts]), whole.columns[name])


def test_simulate_matches_the_cli_trajectory(root, tmp_path, monkeypatch):
    monkeypatch.chdir(root)
    run_cli("simulate", "designs/nav2023.toml", "--periods", "3", "-o", tmp_path / "t.csv")
    header, rows = _cli_csv(tmp_path / "t.csv")
    run = snakec.simulate("designs/nav2023.toml", periods=3)
    assert list(run.columns) == header
    for j, name in enumerate(header):
        want = np.array([float(row[j]) for row in rows])
        # The CSV rounds to fixed significant digits.
        np.testing.assert_allclose(run.columns[name], want, rtol=1e-8, atol=1e-12, err_msg=name)
    assert run.body.shape == (4, 125, 2)
    assert run.summary == json.loads((tmp_path / "t.json").read_text())


def test_simulate_arm_and_spiral_columns():
    arm = snakec.simulate(DESIGNS / "arm2.toml", periods=1)
    err = np.hypot.reduce([arm.columns[f"target_{a}"] - arm.columns[f"tip_{a}"] for a in "xyz"])
    np.testing.assert_allclose(arm.columns["error"], err, rtol=1e-12, atol=1e-15)
    sp = snakec.simulate(DESIGNS / "spiral6.toml", periods=2)
    speed = sp.summary["speed_m_per_s"]
    np.testing.assert_allclose(sp.columns["x"], speed * sp.columns["t"], rtol=1e-6, atol=1e-12)


def test_metrics_are_listed():
    names = {m["name"] for m in snakec.metrics()}
    assert {"pitch", "tip_x", "mu_f"} <= names


def test_the_wheel_ships_type_stubs_and_docstrings():
    from importlib import resources

    pkg = resources.files("snakec")
    assert (pkg / "py.typed").is_file() and (pkg / "_native.pyi").is_file()
    for f in (snakec.check, snakec.compile, snakec.build, snakec.sweep, snakec.simulate, snakec.load, snakec.loads):
        assert f.__doc__ and len(f.__doc__) > 40, f.__name__
