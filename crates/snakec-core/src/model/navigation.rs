//! The locomotion-and-navigation environment of §4.2.2, as a reset/step API, built from
//! any planar design driven by sinusoids (e.g. designs/nav2023.toml, the §4.2.3 robot).
//!
//! The robot is the design's instance: its simulator is the one `snakec simulate` runs
//! ([`serpentine::for_design`]: routing from the air-path map, K_b, lengths, friction
//! from `friction::ground`, gravity, inertia and friction law from `[simulation]`), and
//! its pressures are the design's drive ([`waveform::Drive`]). Only the task is set
//! here ([`NavSettings`]):
//!
//! - action a = (b_a1, b_a2, c) (eq 4.10), b_a ∈ [−b_m, b_m], c ∈ {−1, 1}; the four path
//!   biases follow eq 4.11 ([`action_biases`]);
//! - each action holds for one period T; path k carries the design's unbiased sinusoid
//!   plus the bias ramp of eq 4.9 ([`bias_ramp`]) from the previous period's bias, so
//!   pressures stay continuous across periods, even when c flips. c = +1 plays the
//!   design's wave (its `phase`), c = −1 the reversed one;
//! - b_m is half the amplitude: snakec's sinusoid swings 0..amplitude, i.e. ±amplitude/2
//!   about its mean, which is the p_m of eq 4.9 as printed, and §4.2.3 sets b_m = p_m. A
//!   design with firmware gets at most `max_pressure` − amplitude, so that no bias is
//!   clipped by the firmware. The design's steady steering bias is not used: the
//!   agent's biases take its place;
//! - state (eq 4.12): (ΔX, ΔY, Δθ, b_a1 of the last two steps, b_a2 of the last two);
//! - reward (eq 4.13–4.14) with w1 = −0.15, w2 = −1, R_g = 50 (§4.2.3);
//! - the episode ends when the COM comes within 0.03 m of the target or after 150 s;
//! - at each period start the drive's rate jumps (the new bias ramp, a flip of c); with
//!   `restart_steps` ≥ 1 the simulator restarts there with a graded first step
//!   ([`NavSettings::restart_steps`]), which removes BDF2's first-order error at the jump;
//! - the back-step map f(a) = (b_a1, b_a2, −c) (§4.2.3).

use super::serpentine::{self, DesignCurvature, Params, PressureCoupling, PressureLaw, Serpentine, SimSnapshot, State};
use super::waveform::{action_biases, bias_ramp, Drive, PressureDrive};
use super::Instance;
use crate::design::{Body, WaveKind};
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// The task of §4.2.2–4.2.3, apart from the robot; `Default` is §4.2.3.
#[derive(Clone, Debug)]
pub struct NavSettings {
    /// Body elements of the simulator (replaces the design's `simulation.body_points`).
    pub elements: usize,
    /// Simulator steps per period (replaces the design's `simulation.steps_per_period`).
    pub steps_per_period: usize,
    /// Gauss–Legendre nodes per piece of constant curvature, in place of `elements`
    /// equal elements ([`serpentine::with_gauss`]); `None`: equal elements.
    pub gauss_nodes: Option<usize>,
    /// k ≥ 1: at every period start, where the drive's rate jumps (the bias ramp's
    /// slope changes, and a flip of c reverses the wave's), the full-inertia integrator
    /// restarts and the period's first step becomes k steps dt/2ᵏ⁻¹, dt/2ᵏ⁻¹, dt/2ᵏ⁻²,
    /// …, dt/2 (backward Euler, then variable-step BDF2), which resolve the quick
    /// relaxation of the COM velocity after the jump. 0: BDF2 runs through the jump,
    /// which costs an error of first order in dt there (replaces the design's
    /// `simulation.restart_steps`).
    pub restart_steps: usize,
    /// ε of eq 4.13, m.
    pub target_radius: f64,
    /// Episode limit, s.
    pub time_limit: f64,
    pub w1: f64,
    pub w2: f64,
    /// R_g of eq 4.13.
    pub success_reward: f64,
}

impl NavSettings {
    /// The task at the resolution of the design's `[simulation]` (the robot that
    /// `snakec simulate` runs): what `snakec navigate` and `evaluate` use as the plant.
    pub fn for_design(d: &crate::design::Design) -> NavSettings {
        let sim = &d.simulation;
        NavSettings {
            elements: sim.body_points,
            steps_per_period: sim.steps_per_period,
            restart_steps: sim.restart_steps,
            ..NavSettings::default()
        }
    }
}

/// Δθ_r of eq 4.14: the deflection from the target's direction, forwards or backwards,
/// in [0, π/2].
pub fn deflection(dth: f64) -> f64 {
    let d = dth.abs();
    if d <= FRAC_PI_2 {
        d
    } else {
        PI - d
    }
}

impl NavSettings {
    /// The reward of eq 4.13 at distance `dl` (of ΔL₀ at the start) and relative
    /// direction `dth`, with R_g on success.
    pub fn reward(&self, dl: f64, dl0: f64, dth: f64, success: bool) -> f64 {
        let r = self.w1 * dl / dl0 + self.w2 * 2.0 * deflection(dth) / PI;
        if success {
            r + self.success_reward
        } else {
            r
        }
    }
}

impl Default for NavSettings {
    fn default() -> Self {
        NavSettings {
            elements: 125,
            steps_per_period: 100,
            gauss_nodes: None,
            restart_steps: 0,
            target_radius: 0.03,
            time_limit: 150.0,
            w1: -0.15,
            w2: -1.0,
            success_reward: 50.0,
        }
    }
}

/// One action (eq 4.10).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Action {
    pub b1: f64,
    pub b2: f64,
    /// Wave direction; any value ≥ 0 is +1, below 0 is −1.
    pub c: f64,
}

impl Action {
    /// The back-step action f(a) = (b_a1, b_a2, −c).
    pub fn back_step(self) -> Action {
        Action { b1: self.b1, b2: self.b2, c: -self.c }
    }
}

/// What a step returns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepResult {
    pub state: [f64; 7],
    pub reward: f64,
    pub done: bool,
    pub success: bool,
}

/// The drive of one actuation period (eq 4.9): the wave (reversed for c = −1), and the
/// bias ramp from b_pre to b that starts at t0, all times the plant's pressure gain. The
/// wave runs on absolute time; since every simulated period starts at a multiple of T
/// (an episode ends at a success), that is eq 4.9's t_r.
#[derive(Clone, Debug)]
struct Period {
    wave: PressureDrive,
    reversed: bool,
    t0: f64,
    b_pre: [f64; 4],
    b: [f64; 4],
    gain: f64,
}

impl Period {
    /// Path pressures and their rates at time t. The wave is the design's own, with its
    /// rate as [`serpentine::for_design`] takes it; the ramp's rate is its slope, so that
    /// the rate stays whole at the period's ends.
    fn fill(&self, t: f64, p: &mut [f64], pd: &mut [f64]) {
        let period = self.wave.period;
        let tr = (t - self.t0).clamp(0.0, period);
        for k in 0..4 {
            let (base, rate) = self.wave.base_and_rate(k + 1, t);
            p[k] = self.gain * (base + bias_ramp(self.b_pre[k], self.b[k], tr, period));
            pd[k] = self.gain * (rate + (self.b[k] - self.b_pre[k]) / period);
        }
    }
}

/// A plant that differs from the design's model: each field multiplies the nominal
/// value (1 is nominal). K_b and the pressure gain both scale κ = K_b·Δp, so in this
/// model they are one perturbation seen from two sides (a test holds them equal).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mismatch {
    pub mu_f: f64,
    pub mu_b: f64,
    pub mu_t: f64,
    pub k_b: f64,
    /// The actuation period T (the controller still acts once per period).
    pub period: f64,
    /// Chamber pressure over commanded pressure (a regulator's or sensor's gain).
    pub gain: f64,
}

impl Default for Mismatch {
    fn default() -> Self {
        Mismatch { mu_f: 1.0, mu_b: 1.0, mu_t: 1.0, k_b: 1.0, period: 1.0, gain: 1.0 }
    }
}

/// One parameter a [`Mismatch`] perturbs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parameter {
    MuF,
    MuB,
    MuT,
    KB,
    Period,
    Gain,
}

impl Parameter {
    pub const ALL: [Parameter; 6] =
        [Parameter::MuF, Parameter::MuB, Parameter::MuT, Parameter::KB, Parameter::Period, Parameter::Gain];

    /// The name tables and the CLI use.
    pub fn name(self) -> &'static str {
        match self {
            Parameter::MuF => "mu_f",
            Parameter::MuB => "mu_b",
            Parameter::MuT => "mu_t",
            Parameter::KB => "k_b",
            Parameter::Period => "period",
            Parameter::Gain => "gain",
        }
    }

    pub fn from_name(name: &str) -> Option<Parameter> {
        Parameter::ALL.into_iter().find(|p| p.name() == name)
    }
}

impl Mismatch {
    /// The nominal plant with one parameter multiplied by `factor`.
    pub fn of(p: Parameter, factor: f64) -> Mismatch {
        Mismatch::default().with(p, factor)
    }

    /// This plant with parameter `p`'s factor set to `factor`.
    pub fn with(mut self, p: Parameter, factor: f64) -> Mismatch {
        *self.field(p) = factor;
        self
    }

    /// Parameter `p`'s factor.
    pub fn get(mut self, p: Parameter) -> f64 {
        *self.field(p)
    }

    /// A plant from (parameter name, factor) pairs, or what is wrong with one.
    pub fn parse<'a>(items: impl IntoIterator<Item = (&'a str, f64)>) -> Result<Mismatch, String> {
        let mut m = Mismatch::default();
        for (name, f) in items {
            let Some(p) = Parameter::from_name(name) else {
                let known: Vec<&str> = Parameter::ALL.iter().map(|p| p.name()).collect();
                return Err(format!("`{name}` is an unknown parameter; known: {}", known.join(", ")));
            };
            if !(f.is_finite() && f > 0.0) {
                return Err(format!("{name} = {f}: the factor must be a positive number"));
            }
            m = m.with(p, f);
        }
        Ok(m)
    }

    /// "nominal", or the factors that differ from 1 ("mu_t×0.8 k_b×1.2").
    pub fn label(self) -> String {
        let parts: Vec<String> = Parameter::ALL
            .iter()
            .filter(|p| self.get(**p) != 1.0)
            .map(|p| format!("{}×{}", p.name(), self.get(*p)))
            .collect();
        if parts.is_empty() {
            "nominal".into()
        } else {
            parts.join(" ")
        }
    }

    fn field(&mut self, p: Parameter) -> &mut f64 {
        match p {
            Parameter::MuF => &mut self.mu_f,
            Parameter::MuB => &mut self.mu_b,
            Parameter::MuT => &mut self.mu_t,
            Parameter::KB => &mut self.k_b,
            Parameter::Period => &mut self.period,
            Parameter::Gain => &mut self.gain,
        }
    }
}

/// The design's own model, which a [`Mismatch`] perturbs.
struct Nominal {
    params: Params,
    coupling: PressureCoupling,
    drive: PressureDrive,
}

/// An environment's episode so far: restoring it into the same environment continues
/// the episode bit for bit ([`NavEnv::restore`]).
#[derive(Clone, Debug)]
pub struct NavSnapshot {
    sim: SimSnapshot,
    current: Period,
    hist: [[f64; 2]; 2],
    dl0: f64,
    done: bool,
    start: [f64; 2],
    target: [f64; 2],
}

/// An angle in (−π, π].
pub fn wrap(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w <= -PI {
        PI
    } else {
        w
    }
}

/// One environment.
pub struct NavEnv {
    pub settings: NavSettings,
    /// The design's simulator; its pressure law is replaced at every step.
    pub sim: Serpentine<DesignCurvature>,
    pub target: [f64; 2],
    nominal: Nominal,
    mismatch: Mismatch,
    /// The (plant's) unbiased drive: what c = +1 plays.
    drive: PressureDrive,
    /// b_m of eq 4.10, Pa.
    max_bias: f64,
    /// The drive of the period under way.
    current: Period,
    /// b_a1 and b_a2 of the last two steps, newest first.
    hist: [[f64; 2]; 2],
    dl0: f64,
    done: bool,
    start: [f64; 2],
}

impl NavEnv {
    /// The environment of a planar design driven by sinusoids on four paths; any other
    /// design is refused, with the reason.
    pub fn from_instance(inst: &Instance, settings: NavSettings) -> Result<NavEnv, String> {
        let d = &inst.design;
        let Body::Planar(body) = &d.body else {
            return Err(format!("{}: navigation needs a planar design, and this one is {}", d.name, d.family.as_str()));
        };
        if d.waveform.kind != WaveKind::Sinusoidal {
            return Err(format!(
                "{}: navigation plays the sinusoids of eq 4.9, but the design's waveform is `{}`",
                d.name,
                d.waveform.kind.as_str()
            ));
        }
        if body.paths != 4 {
            return Err(format!(
                "{}: eq 4.11 puts two biases on four air paths, but the design has {}",
                d.name, body.paths
            ));
        }
        let Some(Drive::Planar(drive)) = &inst.drive else {
            return Err(format!("{}: the design has no pressure drive", d.name));
        };
        let drive = drive.clone();
        // The task's resolution and scheme replace the design's; everything else is the
        // design's.
        let sim = match settings.gauss_nodes {
            Some(nodes) => serpentine::with_gauss(d, inst.airpaths.as_ref(), nodes),
            None => serpentine::with_elements(d, inst.airpaths.as_ref(), settings.elements),
        };
        let sim =
            sim.ok_or_else(|| format!("{}: the design has no air-path map to turn pressures into curvature", d.name))?;
        let headroom = d.firmware.as_ref().and_then(|f| f.max_pressure).map_or(f64::INFINITY, |m| m - drive.amplitude);
        let max_bias = (0.5 * drive.amplitude).min(headroom).max(0.0);
        let DesignCurvature::Pressure(pn) = &sim.curvature else {
            return Err(format!("{}: the design's body is not driven by pressures", d.name));
        };
        let nominal = Nominal { params: sim.params, coupling: pn.coupling.clone(), drive: drive.clone() };
        let current = Period { wave: drive.clone(), reversed: false, t0: 0.0, b_pre: [0.0; 4], b: [0.0; 4], gain: 1.0 };
        let mut env = NavEnv {
            settings,
            sim,
            target: [0.0, 0.5],
            nominal,
            mismatch: Mismatch::default(),
            drive,
            max_bias,
            current,
            hist: [[0.0; 2]; 2],
            dl0: 1.0,
            done: false,
            start: [0.0; 2],
        };
        env.reset([0.0, 0.5]);
        Ok(env)
    }

    /// b_m of eq 4.10, Pa.
    pub fn max_bias(&self) -> f64 {
        self.max_bias
    }

    /// The actuation period T, s.
    pub fn period(&self) -> f64 {
        self.drive.period
    }

    /// The plant's departure from the design's model.
    pub fn mismatch(&self) -> Mismatch {
        self.mismatch
    }

    /// Makes this environment a perturbed plant (or, with the default, the design's
    /// model again); call [`reset`](Self::reset) next.
    pub fn set_mismatch(&mut self, m: Mismatch) {
        let n = &self.nominal;
        let params = Params {
            mu_f: n.params.mu_f * m.mu_f,
            mu_b: n.params.mu_b * m.mu_b,
            mu_t: n.params.mu_t * m.mu_t,
            period: n.params.period * m.period,
            ..n.params
        };
        self.drive = PressureDrive { period: n.drive.period * m.period, ..n.drive.clone() };
        if let DesignCurvature::Pressure(pn) = &mut self.sim.curvature {
            pn.coupling = n.coupling.scaled(m.k_b);
        }
        self.sim.set_params(params);
        self.mismatch = m;
    }

    /// The episode so far.
    pub fn snapshot(&self) -> NavSnapshot {
        NavSnapshot {
            sim: self.sim.snapshot(),
            current: self.current.clone(),
            hist: self.hist,
            dl0: self.dl0,
            done: self.done,
            start: self.start,
            target: self.target,
        }
    }

    /// Continues an episode from a snapshot of this environment (or of one built the
    /// same way), bit for bit.
    pub fn restore(&mut self, s: &NavSnapshot) {
        self.sim.restore(&s.sim);
        self.current = s.current.clone();
        self.install();
        self.hist = s.hist;
        self.dl0 = s.dl0;
        self.done = s.done;
        self.start = s.start;
        self.target = s.target;
    }

    /// Takes over another environment's episode at a period boundary, as a planner's
    /// model of that plant: the COM state, the last action and the task, with this
    /// environment's own resolution, drive and parameters. The clock is this model's:
    /// the plant's period count times this period, so the wave's phase agrees.
    pub fn sync(&mut self, plant: &NavEnv) {
        let t = (plant.time() / plant.period()).round() * self.period();
        self.sim.start_from(State { t, ..plant.sim.state });
        let reversed = plant.current.reversed;
        let wave = if reversed { self.drive.reversed() } else { self.drive.clone() };
        let (b_pre, b) = (plant.current.b_pre, plant.current.b);
        self.current = Period { wave, reversed, t0: t - self.period(), b_pre, b, gain: self.mismatch.gain };
        self.install();
        self.hist = plant.hist;
        self.dl0 = plant.dl0;
        self.done = false;
        self.start = plant.start;
        self.target = plant.target;
    }

    /// Path pressures of the current period's drive at time t, Pa.
    pub fn pressures(&self, t: f64) -> [f64; 4] {
        let (mut p, mut pd) = ([0.0; 4], [0.0; 4]);
        self.current.fill(t, &mut p, &mut pd);
        p
    }

    /// Makes the simulator play the current period.
    fn install(&mut self) {
        let period = self.current.clone();
        let law: PressureLaw = Box::new(move |t, p, pd| period.fill(t, p, pd));
        if let DesignCurvature::Pressure(pn) = &mut self.sim.curvature {
            pn.drive = law;
        }
    }

    /// Starts an episode: COM at the origin heading along +X, the static shape of t = 0
    /// with zero biases and c = +1, zero action history, and the given target.
    pub fn reset(&mut self, target: [f64; 2]) -> [f64; 7] {
        let gain = self.mismatch.gain;
        self.current =
            Period { wave: self.drive.clone(), reversed: false, t0: 0.0, b_pre: [0.0; 4], b: [0.0; 4], gain };
        self.install();
        self.sim.reset(0.0, 0.0, 0.0, 0.0);
        self.target = target;
        self.hist = [[0.0; 2]; 2];
        self.done = false;
        self.start = [0.0, 0.0];
        self.dl0 = (target[0].powi(2) + target[1].powi(2)).sqrt().max(1e-12);
        self.observe()
    }

    /// The state of eq 4.12.
    pub fn observe(&self) -> [f64; 7] {
        let s = &self.sim.state;
        let (dx, dy) = (self.target[0] - s.x, self.target[1] - s.y);
        let dth = wrap(dy.atan2(dx) - s.heading);
        [dx, dy, dth, self.hist[0][0], self.hist[1][0], self.hist[0][1], self.hist[1][1]]
    }

    /// Distance from the COM to the target.
    pub fn distance(&self) -> f64 {
        let s = &self.sim.state;
        ((self.target[0] - s.x).powi(2) + (self.target[1] - s.y).powi(2)).sqrt()
    }

    /// Distance of the COM from where the episode started.
    pub fn travelled(&self) -> f64 {
        let s = &self.sim.state;
        ((s.x - self.start[0]).powi(2) + (s.y - self.start[1]).powi(2)).sqrt()
    }

    /// COM position and heading.
    pub fn pose(&self) -> [f64; 3] {
        let s = &self.sim.state;
        [s.x, s.y, s.heading]
    }

    pub fn time(&self) -> f64 {
        self.sim.state.t
    }

    /// Whether the episode has ended.
    pub fn done(&self) -> bool {
        self.done
    }

    /// Applies one action for one period (or until the target is reached).
    pub fn step(&mut self, a: Action) -> StepResult {
        self.step_observed(a, |_| {})
    }

    /// [`step`](Self::step), calling `seen` with the COM state after every simulator step.
    pub fn step_observed(&mut self, a: Action, mut seen: impl FnMut(&State)) -> StepResult {
        let bm = self.max_bias;
        let (b1, b2) = (a.b1.clamp(-bm, bm), a.b2.clamp(-bm, bm));
        let reversed = a.c < 0.0;
        let wave = if reversed { self.drive.reversed() } else { self.drive.clone() };
        let b_pre = self.current.b;
        let (t0, gain) = (self.sim.state.t, self.mismatch.gain);
        self.current = Period { wave, reversed, t0, b_pre, b: action_biases(b1, b2), gain };
        self.install();
        // The drive changed at t: the cached quasi-static solution there is stale.
        self.sim.invalidate();
        let dt = self.period() / self.settings.steps_per_period as f64;
        let mut success = false;
        if !self.done {
            let first = match self.settings.restart_steps.min(20) {
                0 => vec![dt],
                k => {
                    // The drive's rate jumps here: restart the multistep history and
                    // resolve the quick relaxation that follows with a graded first step.
                    self.sim.restart();
                    self.sim.variable_steps = true;
                    let base = dt / f64::from(1u32 << (k - 1));
                    std::iter::once(base).chain((0..k - 1).map(|j| base * f64::from(1u32 << j))).collect()
                }
            };
            let rest = std::iter::repeat_n(dt, self.settings.steps_per_period.saturating_sub(1));
            for h in first.into_iter().chain(rest) {
                self.sim.step(h);
                seen(&self.sim.state);
                if self.distance() <= self.settings.target_radius {
                    success = true;
                    break;
                }
            }
        }
        self.hist = [[b1, b2], self.hist[0]];
        let dl = self.distance();
        let s = self.observe();
        let reward = self.settings.reward(dl, self.dl0, s[2], success);
        self.done = self.done || success || self.sim.state.t >= self.settings.time_limit - 1e-9;
        StepResult { state: s, reward, done: self.done, success }
    }
}

/// Many independent environments of one design stepped in parallel (rayon).
pub struct BatchEnv {
    pub envs: Vec<NavEnv>,
}

impl BatchEnv {
    pub fn from_instance(inst: &Instance, settings: NavSettings, n: usize) -> Result<BatchEnv, String> {
        let envs = (0..n).map(|_| NavEnv::from_instance(inst, settings.clone())).collect::<Result<_, _>>()?;
        Ok(BatchEnv { envs })
    }

    pub fn reset(&mut self, targets: &[[f64; 2]]) -> Vec<[f64; 7]> {
        self.envs.par_iter_mut().zip(targets.par_iter()).map(|(e, &g)| e.reset(g)).collect()
    }

    /// Steps every environment with its action; results in environment order.
    pub fn step(&mut self, actions: &[Action]) -> Vec<StepResult> {
        self.envs.par_iter_mut().zip(actions.par_iter()).map(|(e, &a)| e.step(a)).collect()
    }
}
