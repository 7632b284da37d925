//! The chapter 4 navigation environment ([`snakec_core::model::navigation`]) for Python:
//! one environment, and a batch stepped in parallel with the GIL released.
//!
//! Both speak the Gymnasium convention the Python side exposes: actions in [−1, 1]³,
//! (b_a1, b_a2) = b_m·(a₀, a₁) and c = +1 for a₂ ≥ 0, else −1 (eq 4.10); the eq 4.12
//! state with its bias history as fractions of b_m; `terminated` on reaching the target,
//! `truncated` at the time limit. The observation is computed here, once, for both, so
//! that a batch equals its environments stepped one by one, bit for bit.

use crate::api::{instance, Diags};
use crate::interrupt::guarded;
use crate::render;
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;
use snakec_core::model::navigation::{self as nav, Action, NavSettings};

/// The task's settings from Python; `None` resolution takes the design's `[simulation]`.
#[derive(Clone, Copy, Debug, FromPyObject)]
#[pyo3(from_item_all)]
pub struct Task {
    elements: Option<usize>,
    steps_per_period: Option<usize>,
    target_radius: f64,
    time_limit: f64,
    w1: f64,
    w2: f64,
    success_reward: f64,
}

/// One environment and the COM trail of its episode (for rendering).
struct Env {
    env: nav::NavEnv,
    trail: Vec<[f64; 2]>,
}

/// What one step returns: observation, reward, terminated, truncated.
type Step = ([f64; 7], f64, bool, bool);

impl Env {
    /// The design's environments: (diagnostics, `n` environments, or none when the
    /// design has errors), or why the design cannot navigate.
    fn new(name: &str, text: &str, overrides: &[String], task: Task, n: usize) -> Result<(Diags, Vec<Env>), String> {
        let (inst, d) = instance(name, text, overrides);
        let Some(inst) = inst else { return Ok((d, Vec::new())) };
        let sim = &inst.design.simulation;
        let settings = NavSettings {
            elements: task.elements.unwrap_or(sim.body_points),
            steps_per_period: task.steps_per_period.unwrap_or(sim.steps_per_period),
            gauss_nodes: None,
            restart_steps: sim.restart_steps,
            target_radius: task.target_radius,
            time_limit: task.time_limit,
            w1: task.w1,
            w2: task.w2,
            success_reward: task.success_reward,
        };
        if settings.elements < 8 || settings.steps_per_period < 1 {
            return Err("elements must be at least 8 and steps_per_period at least 1".into());
        }
        let envs = (0..n)
            .map(|_| {
                nav::NavEnv::from_instance(&inst, settings.clone()).map(|env| Env { env, trail: vec![[0.0, 0.0]] })
            })
            .collect::<Result<_, _>>()?;
        Ok((d, envs))
    }

    /// The eq 4.12 state with the bias history as fractions of b_m.
    fn observe(&self, state: [f64; 7]) -> [f64; 7] {
        let bm = self.env.max_bias();
        let scale = if bm > 0.0 { 1.0 / bm } else { 1.0 };
        let mut o = state;
        for v in &mut o[3..] {
            *v *= scale;
        }
        o
    }

    fn reset(&mut self, target: [f64; 2]) -> [f64; 7] {
        let s = self.env.reset(target);
        self.trail.clear();
        self.trail.push([0.0, 0.0]);
        self.observe(s)
    }

    fn step(&mut self, a: [f64; 3]) -> Step {
        let bm = self.env.max_bias();
        let a = a.map(|x| if x.is_nan() { 0.0 } else { x.clamp(-1.0, 1.0) });
        let r = self.env.step(Action { b1: a[0] * bm, b2: a[1] * bm, c: if a[2] >= 0.0 { 1.0 } else { -1.0 } });
        let p = self.env.pose();
        self.trail.push([p[0], p[1]]);
        (self.observe(r.state), r.reward, r.success, r.done && !r.success)
    }

    fn frame(&mut self, width: usize, height: usize) -> Vec<u8> {
        let body = self.env.sim.body_points();
        render::navigation(&body, &self.trail, self.env.target, self.env.settings.target_radius, width, height)
    }
}

fn frame_array(py: Python<'_>, rgb: Vec<u8>, width: usize, height: usize) -> PyResult<Bound<'_, PyArray3<u8>>> {
    let a = numpy::ndarray::Array3::from_shape_vec((height, width, 3), rgb)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py))
}

fn check_size(width: usize, height: usize) -> PyResult<()> {
    if !(16..=4096).contains(&width) || !(16..=4096).contains(&height) {
        return Err(PyValueError::new_err(format!("render size {width}×{height}: each side must be 16..4096 pixels")));
    }
    Ok(())
}

/// One navigation environment.
#[pyclass(module = "snakec._native")]
pub struct NavEnv {
    inner: Env,
}

#[pymethods]
impl NavEnv {
    /// Builds the environment of a design: (diagnostics, environment or None when the
    /// design has errors). A design that cannot navigate raises ValueError with why.
    #[staticmethod]
    fn create(name: &str, text: &str, overrides: Vec<String>, task: Task) -> PyResult<(Diags, Option<NavEnv>)> {
        let (d, envs) = guarded(|| Env::new(name, text, &overrides, task, 1))?.map_err(PyValueError::new_err)?;
        Ok((d, envs.into_iter().next().map(|inner| NavEnv { inner })))
    }

    fn reset<'py>(&mut self, py: Python<'py>, x: f64, y: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let o = guarded(|| self.inner.reset([x, y]))?;
        Ok(Array1::from(o.to_vec()).into_pyarray(py))
    }

    /// One period: (observation, reward, terminated, truncated).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        a0: f64,
        a1: f64,
        a2: f64,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, bool, bool)> {
        let inner = &mut self.inner;
        let (o, r, term, trunc) = py.detach(|| guarded(|| inner.step([a0, a1, a2])))?;
        Ok((Array1::from(o.to_vec()).into_pyarray(py), r, term, trunc))
    }

    /// COM (x, y) and heading θ̄ (unwrapped), m and rad.
    fn pose(&self) -> [f64; 3] {
        self.inner.env.pose()
    }

    fn time(&self) -> f64 {
        self.inner.env.time()
    }

    fn distance(&self) -> f64 {
        self.inner.env.distance()
    }

    fn target(&self) -> [f64; 2] {
        self.inner.env.target
    }

    /// b_m of eq 4.10, Pa.
    fn max_bias(&self) -> f64 {
        self.inner.env.max_bias()
    }

    /// The actuation period T, s.
    fn period(&self) -> f64 {
        self.inner.env.period()
    }

    /// (elements, steps per period) of the simulator.
    fn resolution(&self) -> (usize, usize) {
        (self.inner.env.settings.elements, self.inner.env.settings.steps_per_period)
    }

    /// Lab-frame body points, (N, 2), m.
    fn body<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let pts = guarded(|| self.inner.env.sim.body_points())?;
        Ok(PyArray2::from_vec2(py, &pts.iter().map(|p| p.to_vec()).collect::<Vec<_>>())?)
    }

    /// A top-down RGB frame, (height, width, 3) uint8.
    fn render<'py>(&mut self, py: Python<'py>, width: usize, height: usize) -> PyResult<Bound<'py, PyArray3<u8>>> {
        check_size(width, height)?;
        let rgb = guarded(|| self.inner.frame(width, height))?;
        frame_array(py, rgb, width, height)
    }
}

/// B environments of one design, stepped in parallel.
#[pyclass(module = "snakec._native")]
pub struct NavBatch {
    envs: Vec<Env>,
}

/// (observations (B, 7), rewards, terminated, truncated, poses (B, 3)).
type BatchStep<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray2<f64>>,
);

#[pymethods]
impl NavBatch {
    #[staticmethod]
    fn create(
        name: &str,
        text: &str,
        overrides: Vec<String>,
        task: Task,
        n: usize,
    ) -> PyResult<(Diags, Option<NavBatch>)> {
        if n == 0 || n > 65536 {
            return Err(PyValueError::new_err(format!("num_envs = {n}: must be 1..65536")));
        }
        let (d, envs) = guarded(|| Env::new(name, text, &overrides, task, n))?.map_err(PyValueError::new_err)?;
        Ok((d, (!envs.is_empty()).then_some(NavBatch { envs })))
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// Steps every environment with its action (B, 3); those flagged in `reset` (B,)
    /// are reset to their row of `targets` (B, 2) instead and report the reset
    /// observation with reward 0 (Gymnasium's next-step autoreset).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
        reset: PyReadonlyArray1<'py, bool>,
        targets: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<BatchStep<'py>> {
        let n = self.envs.len();
        let (a, m, g) = (actions.as_array(), reset.as_array(), targets.as_array());
        if a.shape() != [n, 3] || m.shape() != [n] || g.shape() != [n, 2] {
            return Err(PyValueError::new_err(format!(
                "expected actions ({n}, 3), reset ({n},) and targets ({n}, 2); got {:?}, {:?}, {:?}",
                a.shape(),
                m.shape(),
                g.shape()
            )));
        }
        let jobs: Vec<([f64; 3], bool, [f64; 2])> =
            (0..n).map(|i| ([a[[i, 0]], a[[i, 1]], a[[i, 2]]], m[i], [g[[i, 0]], g[[i, 1]]])).collect();
        let envs = &mut self.envs;
        let results: Vec<(Step, [f64; 3])> = py.detach(|| {
            guarded(|| {
                envs.par_iter_mut()
                    .zip(jobs.par_iter())
                    .map(|(e, &(act, reset, target))| {
                        let s = if reset { (e.reset(target), 0.0, false, false) } else { e.step(act) };
                        (s, e.env.pose())
                    })
                    .collect()
            })
        })?;
        let mut obs = Array2::<f64>::zeros((n, 7));
        let mut poses = Array2::<f64>::zeros((n, 3));
        let (mut rew, mut term, mut trunc) = (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
        for (i, ((o, r, te, tr), p)) in results.into_iter().enumerate() {
            for k in 0..7 {
                obs[[i, k]] = o[k];
            }
            for k in 0..3 {
                poses[[i, k]] = p[k];
            }
            rew.push(r);
            term.push(te);
            trunc.push(tr);
        }
        Ok((
            obs.into_pyarray(py),
            rew.into_pyarray(py),
            term.into_pyarray(py),
            trunc.into_pyarray(py),
            poses.into_pyarray(py),
        ))
    }

    /// Resets every environment to its row of `targets`: observations (B, 7).
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        targets: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.envs.len();
        let g = targets.as_array();
        if g.shape() != [n, 2] {
            return Err(PyValueError::new_err(format!("expected targets ({n}, 2), got {:?}", g.shape())));
        }
        let mut obs = Array2::<f64>::zeros((n, 7));
        for (i, e) in self.envs.iter_mut().enumerate() {
            let o = guarded(|| e.reset([g[[i, 0]], g[[i, 1]]]))?;
            for k in 0..7 {
                obs[[i, k]] = o[k];
            }
        }
        Ok(obs.into_pyarray(py))
    }

    /// b_m of eq 4.10, Pa (the same for every environment).
    fn max_bias(&self) -> f64 {
        self.envs[0].env.max_bias()
    }

    /// A frame of environment i.
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        i: usize,
        width: usize,
        height: usize,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        check_size(width, height)?;
        let n = self.envs.len();
        let e = self.envs.get_mut(i).ok_or_else(|| PyValueError::new_err(format!("environment {i} of {n}")))?;
        let rgb = guarded(|| e.frame(width, height))?;
        frame_array(py, rgb, width, height)
    }
}
