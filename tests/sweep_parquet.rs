//! `snakec sweep -o OUT.parquet`: the CSV's rows as typed Parquet columns, read back
//! with pyarrow and polars (from the validators' venv; skipped without it, failed under
//! CI=true), units in the schema, shards that concatenate, and outputs that appear
//! whole or not at all.

mod common;

use common::{python_with, scratch, snakec};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Runs a sweep into `dir/name`; returns the output path.
fn sweep(dir: &Path, name: &str, args: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let o = snakec().arg("sweep").args(args).arg("-o").arg(&out).output().expect("run snakec");
    assert!(o.status.success(), "sweep failed: {}", String::from_utf8_lossy(&o.stderr));
    out
}

/// What tests/validators/read_parquet.py says of the files, concatenated.
fn read(py: &Path, files: &[PathBuf]) -> Value {
    let o = std::process::Command::new(py)
        .arg(common::root().join("tests/validators/read_parquet.py"))
        .args(files)
        .output()
        .expect("run python");
    assert!(o.status.success(), "read_parquet.py failed: {}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("json")
}

/// The CSV as columns: header names, and cells (None for an empty one), parsed.
fn csv_columns(path: &Path) -> Vec<(String, Vec<Option<f64>>)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let mut cols: Vec<(String, Vec<Option<f64>>)> =
        lines.next().unwrap().split(',').map(|h| (h.to_string(), Vec::new())).collect();
    for l in lines {
        for (c, cell) in cols.iter_mut().zip(l.split(',')) {
            c.1.push((!cell.is_empty()).then(|| cell.parse().unwrap()));
        }
    }
    cols
}

/// The columns one library read, as numbers, bit for bit.
fn columns(v: &Value, lib: &str, names: &[String]) -> Vec<Vec<Option<f64>>> {
    names
        .iter()
        .map(|n| {
            v[lib][n.as_str()]
                .as_array()
                .unwrap_or_else(|| panic!("{lib} has no column {n}"))
                .iter()
                .map(|c| c.as_str().map(|s| s.parse::<f64>().unwrap()))
                .collect()
        })
        .collect()
}

fn bits(cols: &[Vec<Option<f64>>]) -> Vec<Vec<Option<u64>>> {
    cols.iter().map(|c| c.iter().map(|x| x.map(f64::to_bits)).collect()).collect()
}

/// Asserts that both libraries read exactly the CSV's rows from the Parquet file(s).
fn same_rows(py: &Path, csv: &Path, parquet: &[PathBuf]) -> Value {
    let want = csv_columns(csv);
    let names: Vec<String> = want.iter().map(|c| c.0.clone()).collect();
    let want: Vec<Vec<Option<f64>>> = want.into_iter().map(|c| c.1).collect();
    let v = read(py, parquet);
    assert!(!want[0].is_empty());
    for lib in ["pyarrow", "polars"] {
        assert_eq!(bits(&columns(&v, lib, &names)), bits(&want), "{lib} reads other rows than the CSV has");
    }
    v
}

const GRID: [&str; 5] =
    ["designs/spiral6.toml", "--vary", "waveform.bend=0deg..150deg:7deg", "--vary", "spiral.twist=20deg..180deg:13deg"];

#[test]
fn parquet_has_the_csv_rows_typed_and_with_units() {
    let Some(py) = python_with("pyarrow, polars") else { return };
    let d = scratch("sweep-parquet-rows");
    // Bend 0 is out of range: those points have no row in either format.
    let csv = sweep(&d, "a.csv", &GRID);
    let pq = sweep(&d, "a.parquet", &GRID);
    let v = same_rows(&py, &csv, &[pq]);
    let fields = v["fields"].as_array().unwrap();
    let names: Vec<&str> = fields.iter().map(|f| f["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["waveform.bend", "spiral.twist", "encapsulating_radius", "pitch", "pipe_speed"]);
    let units: Vec<&str> = fields.iter().map(|f| f["metadata"]["unit"].as_str().unwrap()).collect();
    assert_eq!(units, ["rad", "rad", "m", "m", "m/s"]);
    for (i, f) in fields.iter().enumerate() {
        assert_eq!(f["type"], "double", "{f}");
        // The varied fields always have a value; a metric may not.
        assert_eq!(f["nullable"], i >= 2, "{f}");
    }
    assert!(v["polars_dtypes"].as_array().unwrap().iter().all(|t| t == "Float64"), "{v}");
    let meta = &v["metadata"];
    assert_eq!(meta["snakec.design"], "spiral6");
    assert_eq!(meta["snakec.shard"], "1/1");
    assert_eq!(meta["snakec.version"], env!("CARGO_PKG_VERSION"));
    let vary: Vec<String> = serde_json::from_str(meta["snakec.vary"].as_str().unwrap()).unwrap();
    assert_eq!(vary, [GRID[2], GRID[4]]);
}

#[test]
fn a_field_of_words_is_a_string_column() {
    let Some(py) = python_with("pyarrow, polars") else { return };
    let d = scratch("sweep-parquet-words");
    let args = ["designs/snake6.toml", "--vary", "skin.arrangement=CA,RA", "--metric", "mu_f"];
    let v = read(&py, &[sweep(&d, "w.parquet", &args)]);
    assert_eq!(v["fields"][0]["type"], "string", "{v}");
    assert_eq!(v["fields"][0]["nullable"], false, "{v}");
    for lib in ["pyarrow", "polars"] {
        assert_eq!(v[lib]["skin.arrangement"], serde_json::json!(["CA", "RA"]), "{lib}: {v}");
    }
    // The metric column is the CSV's.
    let csv = std::fs::read_to_string(sweep(&d, "w.csv", &args)).unwrap();
    let want: Vec<String> = csv.lines().skip(1).map(|l| repr(l.split(',').nth(1).unwrap())).collect();
    assert_eq!(v["pyarrow"]["mu_f"], serde_json::json!(want), "{v}");
}

/// Python's repr() of a float as the CSV writes it (the shortest round-trip text).
fn repr(cell: &str) -> String {
    let x: f64 = cell.parse().unwrap();
    if x.fract() == 0.0 && x.abs() < 1e16 {
        format!("{x:.1}")
    } else {
        cell.to_string()
    }
}

#[test]
fn a_metric_without_a_value_is_null() {
    let Some(py) = python_with("pyarrow, polars") else { return };
    let d = scratch("sweep-parquet-null");
    // With a bend and a twist of 1e-12°, a section hardly turns: the pitch is infinite,
    // an empty cell in the CSV and a null here. Bend 0 is refused and has no row.
    let args = [
        "designs/spiral6.toml",
        "--vary",
        "waveform.bend=0deg..2e-12deg:1e-12deg",
        "--set",
        "spiral.twist=\"1e-12 deg\"",
        "--metric",
        "pitch",
        "--metric",
        "encapsulating_radius",
    ];
    let csv = sweep(&d, "n.csv", &args);
    let pq = sweep(&d, "n.parquet", &args);
    let v = same_rows(&py, &csv, &[pq]);
    assert_eq!(v["pyarrow"]["pitch"], serde_json::json!([null, null]), "{v}");
    assert_eq!(v["polars"]["pitch"], serde_json::json!([null, null]), "{v}");
}

#[test]
fn shards_concatenate_to_the_single_run() {
    let Some(py) = python_with("pyarrow, polars") else { return };
    let d = scratch("sweep-parquet-shards");
    let csv = sweep(&d, "w.csv", &GRID);
    let shards: Vec<PathBuf> = (1..=3)
        .map(|k| sweep(&d, &format!("s{k}.parquet"), &[&GRID[..], &["--shard", &format!("{k}/3")]].concat()))
        .collect();
    let v = same_rows(&py, &csv, &shards);
    assert_eq!(v["metadata"]["snakec.shard"], "1/3");
    // More row groups than one, each encoded as it was computed.
    let big = sweep(&d, "big.parquet", &["designs/spiral6.toml", "--vary", "bend=1deg..150deg:0.0001deg"]);
    let v = read(&py, &[big]);
    assert!(v["row_groups"][0].as_u64().unwrap() > 1, "{}", v["row_groups"]);
}

#[test]
fn the_plot_is_the_same_from_parquet() {
    let d = scratch("sweep-parquet-plot");
    let (a, b) = (d.join("a.svg"), d.join("b.svg"));
    let args = [&GRID[..], &["--metric", "encapsulating_radius", "--plot"]].concat();
    sweep(&d, "a.csv", &[&args[..], &[a.to_str().unwrap()]].concat());
    let pq = sweep(&d, "b.parquet", &[&args[..], &[b.to_str().unwrap()]].concat());
    assert_eq!(std::fs::read_to_string(a).unwrap(), std::fs::read_to_string(b).unwrap());
    let bytes = std::fs::read(pq).unwrap();
    assert!(bytes.starts_with(b"PAR1") && bytes.ends_with(b"PAR1"));
}

#[test]
fn the_size_estimate_names_the_format() {
    let o = snakec()
        .args(["sweep", "designs/spiral6.toml", "--vary", "bend=1deg..150deg:0.0001deg", "--max-points", "10"])
        .args(["-o", "never-written.parquet"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    // 1 490 001 rows of four Float64 columns: the bend and the three default metrics.
    assert!(err.contains("about 47.7 MB of Parquet"), "{err}");
    assert!(!common::root().join("never-written.parquet").exists());
}

#[test]
fn an_unwritable_output_fails_cleanly() {
    let d = scratch("sweep-parquet-unwritable");
    std::fs::write(d.join("file"), "").unwrap();
    std::fs::create_dir(d.join("folder.parquet")).unwrap();
    std::fs::create_dir(d.join("folder.csv")).unwrap();
    for out in ["file/x.parquet", "file/x.csv", "folder.parquet", "folder.csv"] {
        let o = snakec().arg("sweep").args(GRID).arg("-o").arg(d.join(out)).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{out}: {err}");
        assert!(err.contains("error: cannot write"), "{out}: {err}");
    }
    // The folders are untouched, and no temporary file is left beside them.
    let left: Vec<String> =
        std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into()).collect();
    let mut left = left;
    left.sort();
    assert_eq!(left, ["file", "folder.csv", "folder.parquet"]);
    assert_eq!(std::fs::read_dir(d.join("folder.parquet")).unwrap().count(), 0);
}

/// With the radius as the only metric, the last axis is evaluated in runs: the rows are
/// the re-validated ones (refused points among them), and Parquet files of chunks
/// large enough for pages of their own, single or sharded, read back as the CSV.
#[test]
fn runs_along_the_last_axis_give_the_re_validated_rows() {
    let d = scratch("sweep-parquet-runs");
    for hand in ["right", "left"] {
        let set = format!("spiral.handedness=\"{hand}\"");
        let grid = [
            "designs/spiral6.toml",
            "--vary",
            "spiral.radius=20mm..30mm:5mm",
            "--vary",
            "waveform.bend=30deg..330deg:60deg",
            "--vary",
            "spiral.ei=5.5e-4N*m^2..2.2e-3N*m^2:5.5e-4N*m^2",
            "--vary",
            "spiral.twist=0deg..180deg:4deg",
            "--metric",
            "encapsulating_radius",
            "--set",
            &set,
        ];
        let fast = std::fs::read_to_string(sweep(&d, "fast.csv", &grid)).unwrap();
        let full =
            std::fs::read_to_string(sweep(&d, "full.csv", &[&grid[..], &["--full-validation"]].concat())).unwrap();
        assert_eq!(fast, full, "{hand}");
        let rows = fast.lines().count() - 1;
        assert!(rows > 100 && rows < 3 * 6 * 4 * 46, "{hand}: {rows} rows");
    }
    let Some(py) = python_with("pyarrow, polars") else { return };
    // 151 × 1601 points; bend 0 is refused, so the first chunk has holes.
    let big = [
        "designs/spiral6.toml",
        "--vary",
        "waveform.bend=0deg..150deg:1deg",
        "--vary",
        "spiral.twist=20deg..180deg:0.1deg",
        "--metric",
        "encapsulating_radius",
    ];
    let csv = sweep(&d, "big.csv", &big);
    same_rows(&py, &csv, &[sweep(&d, "big.parquet", &big)]);
    let shards: Vec<PathBuf> = (1..=3)
        .map(|k| sweep(&d, &format!("big{k}.parquet"), &[&big[..], &["--shard", &format!("{k}/3")]].concat()))
        .collect();
    same_rows(&py, &csv, &shards);
}
