//! The model-predictive planner ([`snakec_core::model::mpc`]) and the Table 4.1
//! protocol ([`snakec_core::model::evaluation`]) for Python: `snakec navigate` and
//! `snakec evaluate` as arrays.
//!
//! The task, the candidate sets, the mismatch and the protocol are the core's, as in
//! the CLI (src/cli/navigate.rs, evaluate.rs); the tests compare both with the CLI's
//! files. Both calls release the GIL and stop on Ctrl-C before the next period.

use crate::api::{instance, Diags};
use crate::interrupt::{guarded, interruptible};
use numpy::IntoPyArray;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use snakec_core::model::evaluation::{self, Controller, Episode, RandomPolicy, Scores};
use snakec_core::model::mpc::{self, CandidateKind, Candidates, Mpc, MpcSettings};
use snakec_core::model::navigation::{Action, Mismatch, NavEnv, NavSettings};
use snakec_core::model::Instance;
use snakec_rl::policy::Policy;
use snakec_rl::store::Store;
use std::sync::atomic::Ordering;

/// The planner's keywords, as the Python side passes them (a dict).
#[derive(Clone, Debug, FromPyObject)]
#[pyo3(from_item_all)]
pub struct Planner {
    kind: String,
    candidates: Option<usize>,
    horizon: usize,
    iterations: Option<usize>,
    elites: Option<usize>,
    seed: u64,
    model_elements: usize,
    model_steps: usize,
    adapt: bool,
}

impl Planner {
    /// The settings `snakec navigate`/`evaluate` build from the same options.
    fn settings(&self) -> Result<MpcSettings, String> {
        if self.model_elements < 8 || self.model_steps < 1 {
            return Err("the planning model needs model_elements >= 8 and model_steps >= 1".into());
        }
        let kind = CandidateKind::from_name(&self.kind)
            .ok_or_else(|| format!("planner must be 'grid', 'random' or 'cem', not {:?}", self.kind))?;
        Ok(MpcSettings {
            candidates: Candidates::new(kind, self.candidates, self.elites, self.iterations)?,
            horizon: self.horizon,
            seed: self.seed,
            model_elements: self.model_elements,
            model_steps: self.model_steps,
            adapt: self.adapt,
            ..MpcSettings::default()
        })
    }
}

/// The plant of a design, or why the design cannot navigate (the CLI's words).
fn plant_of(inst: &Instance, task: &NavSettings) -> Result<NavEnv, String> {
    NavEnv::from_instance(inst, task.clone()).map_err(|e| format!("{e}; see docs/rl.md for what navigation needs"))
}

/// Why a run ended early: Ctrl-C (interruptible raises KeyboardInterrupt), or an error.
enum Stop {
    Cancelled,
    Error(String),
}

impl From<String> for Stop {
    fn from(e: String) -> Stop {
        Stop::Error(e)
    }
}

fn raise(s: Stop) -> PyErr {
    match s {
        Stop::Error(e) => PyValueError::new_err(e),
        // Unreachable in practice: interruptible has raised KeyboardInterrupt by then.
        Stop::Cancelled => pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted"),
    }
}

/// What a navigation run hands back to Python: the episode and the emitter's files.
struct NavOut {
    episode: Episode,
    max_bias: f64,
    steps_per_period: usize,
    files: snakec_emit::navigation::Files,
}

/// A run as Python gets it: (columns, CSV, SVG, JSON summary).
type NavData<'py> = (Bound<'py, PyDict>, String, String, String);

/// `snakec navigate` as arrays: (diagnostics, the run unless the design has errors).
/// Bad planner settings, a design that cannot navigate and a target at the start raise
/// ValueError.
#[pyfunction]
pub fn navigate<'py>(
    py: Python<'py>,
    name: &str,
    text: &str,
    overrides: Vec<String>,
    target: [f64; 2],
    planner: Planner,
) -> PyResult<(Diags, Option<NavData<'py>>)> {
    let r = interruptible(py, |cancel| -> Result<(Diags, Option<NavOut>), Stop> {
        let keep_going = || !cancel.load(Ordering::Relaxed);
        if !target.iter().all(|v| v.is_finite()) {
            return Err(format!("target ({}, {}) is not finite", target[0], target[1]).into());
        }
        let settings = planner.settings()?;
        let (inst, d) = instance(name, text, &overrides);
        let Some(inst) = inst else { return Ok((d, None)) };
        let nav = mpc::navigate(&inst, settings, target, &keep_going)?.ok_or(Stop::Cancelled)?;
        let run = snakec_emit::navigation::NavRun::of(&inst.design.name, &nav);
        let files =
            snakec_emit::navigation::files(&run).map_err(|e| Stop::Error(format!("cannot draw the path: {e}")))?;
        let out =
            NavOut { max_bias: nav.max_bias, steps_per_period: nav.task.steps_per_period, files, episode: nav.episode };
        Ok((d, Some(out)))
    })?;
    let (d, out) = r.map_err(raise)?;
    let Some(out) = out else { return Ok((d, None)) };
    let cols = PyDict::new(py);
    guarded(|| path_columns(py, &out, &cols))??;
    let f = out.files;
    Ok((d, Some((cols, f.csv, f.svg, f.json))))
}

/// The trajectory CSV's columns at full precision: one row per simulator step, row 0
/// the start, and the action in force (biases as fractions of b_m) beside each.
fn path_columns<'py>(py: Python<'py>, out: &NavOut, cols: &Bound<'py, PyDict>) -> PyResult<()> {
    let e = &out.episode;
    let spp = out.steps_per_period.max(1);
    // Row k > 0 ends a step of action (k − 1)/spp; the start has no action yet.
    let action = |k: usize| e.actions.get(k.saturating_sub(1) / spp).filter(|_| k > 0);
    let bias = |k: usize, f: fn(&Action) -> f64| action(k).map_or(0.0, |a| f(a) / out.max_bias);
    let n = e.path.len();
    let put = |name: &str, v: Vec<f64>| cols.set_item(name, v.into_pyarray(py));
    for (i, name) in ["t", "x", "y", "heading"].iter().enumerate() {
        put(name, e.path.iter().map(|p| p[i]).collect())?;
    }
    put("b_a1", (0..n).map(|k| bias(k, |a| a.b1)).collect())?;
    put("b_a2", (0..n).map(|k| bias(k, |a| a.b2)).collect())?;
    put("c", (0..n).map(|k| action(k).map_or(1.0, |a| a.c.signum())).collect())?;
    Ok(())
}

/// The controllers `evaluate` can score, by the names Python uses.
enum Kind {
    Mpc,
    Random,
    /// A trained policy (`snakec train`'s policy.safetensors).
    Policy,
}

/// One controller's episodes, in (seed, target) order.
struct Evaluated {
    controller: String,
    episodes: Vec<Episode>,
    scores: Scores,
}

/// A controller's scores: (episodes, success rate %, v_avg, distance, deflection, mean time).
type ScoreRow = (usize, f64, f64, f64, f64, f64);

/// An evaluation as Python gets it: (episode columns, controller of each row, plant
/// label, targets, each controller's scores).
type EvalData<'py> = (Bound<'py, PyDict>, Vec<String>, String, Vec<[f64; 2]>, Vec<(String, ScoreRow)>);

/// `snakec evaluate` on one plant: (diagnostics, the results unless the design has
/// errors). Bad settings and a design that cannot navigate raise ValueError.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn evaluate<'py>(
    py: Python<'py>,
    name: &str,
    text: &str,
    overrides: Vec<String>,
    controllers: Vec<String>,
    targets: usize,
    target_seed: u64,
    seeds: Vec<u64>,
    mismatch: Vec<(String, f64)>,
    planner: Planner,
    policy: Option<Vec<u8>>,
) -> PyResult<(Diags, Option<EvalData<'py>>)> {
    type Out = (Diags, Option<(Vec<Evaluated>, String, Vec<[f64; 2]>)>);
    let r = interruptible(py, |cancel| -> Result<Out, Stop> {
        let keep_going = || !cancel.load(Ordering::Relaxed);
        if targets == 0 || seeds.is_empty() || controllers.is_empty() {
            return Err(Stop::Error("targets, seeds and controllers must not be empty".into()));
        }
        let kinds = controllers
            .iter()
            .map(|c| match c.as_str() {
                "mpc" => Ok(Kind::Mpc),
                "random" => Ok(Kind::Random),
                "policy" => Ok(Kind::Policy),
                _ => Err(format!("controllers: {c:?} is not 'mpc', 'random' or 'policy'")),
            })
            .collect::<Result<Vec<_>, _>>()?;
        let settings = planner.settings()?;
        let m =
            Mismatch::parse(mismatch.iter().map(|(p, f)| (p.as_str(), *f))).map_err(|e| format!("mismatch: {e}"))?;
        let (inst, d) = instance(name, text, &overrides);
        let Some(inst) = inst else { return Ok((d, None)) };
        let task = NavSettings::for_design(&inst.design);
        let mut plant = plant_of(&inst, &task)?;
        // The planner is built only when asked for, as the CLI does.
        let mut mpc =
            if kinds.iter().any(|k| matches!(k, Kind::Mpc)) { Some(Mpc::new(&inst, settings, &task)?) } else { None };
        let mut random = RandomPolicy::new();
        let mut learned = match (&policy, kinds.iter().any(|k| matches!(k, Kind::Policy))) {
            (Some(bytes), true) => Some(Store::from_bytes(bytes).and_then(|s| Policy::from_store(&s))?),
            (None, true) => return Err(Stop::Error("the 'policy' controller needs a policy".into())),
            _ => None,
        };
        let goals = evaluation::half_ring_targets(targets, target_seed);
        let mut out = Vec::new();
        for (k, c) in kinds.iter().zip(&controllers) {
            let ctrl: &mut dyn Controller = match k {
                Kind::Mpc => mpc.as_mut().expect("built above"),
                Kind::Random => &mut random,
                Kind::Policy => learned.as_mut().expect("loaded above"),
            };
            let episodes = evaluation::evaluate(&mut plant, ctrl, &goals, &seeds, m, &|_| (), &keep_going)
                .ok_or(Stop::Cancelled)?;
            let scores = evaluation::score(&episodes);
            out.push(Evaluated { controller: c.clone(), episodes, scores });
        }
        Ok((d, Some((out, m.label(), goals))))
    })?;
    let (d, out) = r.map_err(raise)?;
    let Some((evals, plant, goals)) = out else { return Ok((d, None)) };
    let cols = PyDict::new(py);
    let names = guarded(|| episode_columns(py, &evals, &seeds, targets, &cols))??;
    let scores = evals
        .iter()
        .map(|e| {
            let s = &e.scores;
            (e.controller.clone(), (s.episodes, s.success_rate, s.v_avg, s.distance, s.deflection, s.time))
        })
        .collect();
    Ok((d, Some((cols, names, plant, goals, scores))))
}

/// The episode CSV's numeric columns, one row per episode in the CLI's order
/// (controller, then seed, then target); returns each row's controller.
fn episode_columns<'py>(
    py: Python<'py>,
    evals: &[Evaluated],
    seeds: &[u64],
    targets: usize,
    cols: &Bound<'py, PyDict>,
) -> PyResult<Vec<String>> {
    let rows: Vec<(&str, u64, &Episode)> = evals
        .iter()
        .flat_map(|e| e.episodes.iter().enumerate().map(|(i, ep)| (e.controller.as_str(), seeds[i / targets], ep)))
        .collect();
    let f = |get: fn(&Episode) -> f64| rows.iter().map(|r| get(r.2)).collect::<Vec<f64>>().into_pyarray(py);
    cols.set_item("seed", rows.iter().map(|r| r.1).collect::<Vec<u64>>().into_pyarray(py))?;
    cols.set_item("target_x", f(|e| e.target[0]))?;
    cols.set_item("target_y", f(|e| e.target[1]))?;
    cols.set_item("success", rows.iter().map(|r| r.2.success).collect::<Vec<bool>>().into_pyarray(py))?;
    cols.set_item("time", f(|e| e.time))?;
    cols.set_item("v_avg", f(|e| e.v_avg))?;
    cols.set_item("distance", f(|e| e.distance))?;
    cols.set_item("deflection", f(|e| e.deflection))?;
    cols.set_item("steps", rows.iter().map(|r| r.2.steps as i64).collect::<Vec<i64>>().into_pyarray(py))?;
    cols.set_item("return", f(|e| e.ret))?;
    Ok(rows.iter().map(|r| r.0.to_string()).collect())
}
