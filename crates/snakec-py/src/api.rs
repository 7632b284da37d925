//! check, compile, build and simulate: a design in, the CLI's results out.
//!
//! Every function takes the design as (name, TOML text, `--set` override strings) and
//! returns its diagnostics as `(ok, json, text)`: the CLI's `--format json` array and
//! its rustc-style rendering. The Python side raises `DesignError` when `ok` is false.

use crate::interrupt::{guarded, interruptible};
use numpy::IntoPyArray;
use pyo3::exceptions::{PyFileExistsError, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use snakec_core::diag::{has_errors, render, Diagnostic, FileId, Sources};
use snakec_core::model::simulate::{self as sim, Run, CANCELLED};
use snakec_core::model::{sweep, Instance};
use std::path::PathBuf;

/// The diagnostics as the Python side reads them: (no errors, JSON array, the whole
/// rendering, each diagnostic's own rendering).
pub type Diags = (bool, String, String, Vec<String>);

/// A design and its overrides as sources, the way the CLI registers them.
pub fn sources(name: &str, text: &str, overrides: &[String]) -> (Sources, FileId, Vec<FileId>) {
    let mut s = Sources::default();
    let file = s.add(name, text);
    let o = overrides.iter().map(|x| s.add("--set", x.clone())).collect();
    (s, file, o)
}

pub fn diags(sources: &Sources, d: &[Diagnostic]) -> Diags {
    let each = d.iter().map(|x| render::text(sources, std::slice::from_ref(x))).collect();
    (!has_errors(d), render::json(sources, d), render::text(sources, d), each)
}

/// Parses, validates and instantiates: the instance when the design has no errors.
pub fn instance(name: &str, text: &str, overrides: &[String]) -> (Option<Instance>, Diags) {
    let (s, f, o) = sources(name, text, overrides);
    let (inst, d) = snakec_core::check(&s, f, &o);
    (inst, diags(&s, &d))
}

/// Diagnostics of a design (`snakec check`). Every check runs in `design::load`, so
/// this stops there, as the CLI does, and skips the models' predictions.
#[pyfunction]
pub fn check(py: Python<'_>, name: &str, text: &str, overrides: Vec<String>) -> PyResult<Diags> {
    interruptible(py, |_| {
        let (s, f, o) = sources(name, text, &overrides);
        diags(&s, &snakec_core::design::load(&s, f, &o).1)
    })
}

/// The instance as JSON: (diagnostics, airpaths.json, model.json); the JSON is `None`
/// when the design has errors, or when the family has no air-path map.
#[pyfunction]
pub fn compile(
    py: Python<'_>,
    name: &str,
    text: &str,
    overrides: Vec<String>,
) -> PyResult<(Diags, Option<String>, Option<String>)> {
    interruptible(py, |_| {
        let (inst, d) = instance(name, text, &overrides);
        let Some(inst) = inst else { return (d, None, None) };
        let mut out = Vec::new();
        snakec_emit::airpaths_json::emit(&inst, &mut out);
        snakec_emit::model_json::emit(&inst, &mut out);
        let get = |p: &str| out.iter().find(|a| a.path == p).map(|a| String::from_utf8_lossy(&a.bytes).into_owned());
        (d, get("airpaths.json"), get("model.json"))
    })
}

/// `snakec build`: compiles and writes the folder atomically, byte for byte as the
/// CLI does. Returns the diagnostics and the written paths (relative to `out`).
#[pyfunction]
#[pyo3(signature = (name, text, overrides, out, force=false))]
pub fn build(
    py: Python<'_>,
    name: &str,
    text: &str,
    overrides: Vec<String>,
    out: PathBuf,
    force: bool,
) -> PyResult<(Diags, Vec<String>)> {
    enum Failed {
        Foreign(Vec<PathBuf>),
        Io(String),
    }
    let r = interruptible(py, |_| {
        let (s, f, o) = sources(name, text, &overrides);
        let (artifacts, d) = snakec_emit::compile(&s, f, &o);
        let d = diags(&s, &d);
        let Some(artifacts) = artifacts else { return Ok((d, Vec::new())) };
        if !force {
            let foreign = snakec_emit::output::foreign_files(&out);
            if !foreign.is_empty() {
                return Err(Failed::Foreign(foreign));
            }
        }
        snakec_emit::output::write_atomically(&out, &artifacts).map_err(Failed::Io)?;
        Ok((d, artifacts.into_iter().map(|a| a.path).collect()))
    })?;
    r.map_err(|e| match e {
        Failed::Foreign(files) => {
            let list: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
            PyFileExistsError::new_err(format!(
                "{} holds {} file(s) that its manifest.json does not list, which a rebuild would delete: {}; \
                 move them out, build into another folder, or pass force=True",
                out.display(),
                list.len(),
                list.join(", ")
            ))
        }
        Failed::Io(msg) => PyOSError::new_err(msg),
    })
}

/// A run as Python gets it: its columns (the CSV's, plus the planar `body` snapshots)
/// and its JSON summary.
type RunData<'py> = (Bound<'py, PyDict>, String);

/// `snakec simulate` as arrays: (diagnostics, the run unless the design has errors).
#[pyfunction]
#[pyo3(signature = (name, text, overrides, periods=None))]
pub fn simulate<'py>(
    py: Python<'py>,
    name: &str,
    text: &str,
    overrides: Vec<String>,
    periods: Option<usize>,
) -> PyResult<(Diags, Option<RunData<'py>>)> {
    let r = interruptible(py, |cancel| -> Result<(Diags, Option<(Run, String)>), String> {
        let (inst, d) = instance(name, text, &overrides);
        let Some(inst) = inst else { return Ok((d, None)) };
        let keep_going = |_| !cancel.load(std::sync::atomic::Ordering::Relaxed);
        let run = sim::run(&inst, periods, &keep_going)?;
        let summary = snakec_emit::simulation::summary(&inst, &run);
        Ok((d, Some((run, summary))))
    })?;
    let (d, run) = match r {
        Ok(x) => x,
        // The interrupt itself was raised by `interruptible`; this is only its echo.
        Err(e) if e == CANCELLED => return Err(pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted")),
        Err(e) => return Err(PyValueError::new_err(e)),
    };
    let Some((run, summary)) = run else { return Ok((d, None)) };
    let cols = PyDict::new(py);
    guarded(|| columns(py, &run, &cols))??;
    Ok((d, Some((cols, summary))))
}

/// Fills `cols` with a run's columns, named as in the CSV.
fn columns<'py>(py: Python<'py>, run: &Run, cols: &Bound<'py, PyDict>) -> PyResult<()> {
    let put = |name: &str, v: Vec<f64>| cols.set_item(name, v.into_pyarray(py));
    match run {
        Run::Planar(p) => {
            let s = &p.samples;
            put("t", s.iter().map(|s| s.t).collect())?;
            put("x", s.iter().map(|s| s.x).collect())?;
            put("y", s.iter().map(|s| s.y).collect())?;
            put("heading", s.iter().map(|s| s.heading).collect())?;
            put("vb_x", s.iter().map(|s| s.vb[0]).collect())?;
            put("vb_y", s.iter().map(|s| s.vb[1]).collect())?;
            put("omega", s.iter().map(|s| s.omega).collect())?;
            let flat: Vec<f64> = p.snapshots.iter().flatten().flatten().copied().collect();
            let shape = (p.snapshots.len(), p.body_points, 2);
            let arr = numpy::ndarray::Array3::from_shape_vec(shape, flat)
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
            cols.set_item("body", arr.into_pyarray(py))?;
        }
        Run::Spiral(s) => {
            put("t", s.rows.iter().map(|r| r[0]).collect())?;
            put("x", s.rows.iter().map(|r| r[1]).collect())?;
            put("y", vec![0.0; s.rows.len()])?;
            put("heading", vec![0.0; s.rows.len()])?;
            put("roll", s.rows.iter().map(|r| r[2]).collect())?;
        }
        Run::Arm(a) => {
            let p = &a.points;
            put("t", p.iter().map(|x| x.0).collect())?;
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                put(&format!("target_{axis}"), p.iter().map(|x| x.1[k]).collect())?;
            }
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                put(&format!("tip_{axis}"), p.iter().map(|x| x.2[k]).collect())?;
            }
            put("error", p.iter().map(|x| (x.1 - x.2).norm()).collect())?;
            for s in 0..a.sections {
                put(&format!("bend_{}", s + 1), a.bends.iter().map(|b| b[s].0).collect())?;
                put(&format!("direction_{}", s + 1), a.bends.iter().map(|b| b[s].1).collect())?;
            }
            for s in 0..a.sections {
                for c in 0..a.cables_per_section {
                    let i = s * a.cables_per_section + c;
                    let col = a.cables.iter().map(|l| l.as_ref().map_or(f64::NAN, |l| l[i])).collect();
                    put(&format!("cable_{}_{}", s + 1, c + 1), col)?;
                }
            }
        }
    }
    Ok(())
}

/// The sweep metrics: (name, unit, family or "" for any design with a skin, description).
#[pyfunction]
pub fn metrics() -> Vec<(&'static str, &'static str, &'static str, &'static str)> {
    sweep::METRICS.iter().map(|m| (m.1, m.2, m.3.map_or("", |f| f.as_str()), m.4)).collect()
}
