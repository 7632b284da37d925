//! The locomotion-and-navigation environment of §4.2.2, as a reset/step API.
//!
//! - action a = (b_a1, b_a2, c) (eq 4.10), b_a ∈ [−b_m, b_m], c ∈ {−1, 1}; the four path
//!   biases follow eq 4.11: b1, b3 = max(0, b_a1), −min(0, b_a1); b2, b4 likewise;
//! - each action holds for one period; the pressures follow eq 4.9,
//!   p_i = p_m sin(c·2πt_r/T + (i−1)π/2) + b_i,pre + (b_i − b_i,pre)·t_r/T, so the bias
//!   ramps from the previous period's value and the pressures are continuous across
//!   periods, even when c flips;
//! - state (eq 4.12): (ΔX, ΔY, Δθ, b_a1 of the last two steps, b_a2 of the last two);
//! - reward (eq 4.13–4.14) with w1 = −0.15, w2 = −1, R_g = 50 (§4.2.3);
//! - the episode ends when the COM comes within 0.03 m of the target or after 150 s;
//! - the back-step map f(a) = (b_a1, b_a2, −c) (§4.2.3).
//!
//! The robot is the §4.2.3 one: six 80 mm modules with 4 mm links (L = 0.5 m),
//! ρ = 1.08 kg/m, μ_f:μ_b:μ_t = 1:1:1.5, p_m = b_m = 276 kPa, K_b = 0.058 /(kPa·m),
//! T = 1 s, routed by Table 2.1 with the chamber layout of DESIGN §1.
//!
//! Eq 4.9 is taken literally: the sinusoid swings ±p_m about the bias, so Δp across a
//! segment swings ±2p_m and |κ| reaches 2·K_b·p_m ≈ 32 /m at the defaults.

use super::serpentine::{Curvature, Params, PressureCoupling, Serpentine};
use crate::design::{ChamberPos, FrictionLaw, Inertia, Side};
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Settings of the environment; `Default` is §4.2.3.
#[derive(Clone, Debug)]
pub struct NavConfig {
    pub modules: usize,
    pub module_length: f64,
    pub link_length: f64,
    /// ρ of §4.2.3, kg/m. Friction and inertia both scale with it, so it cancels out
    /// of the COM dynamics; it is kept so the configuration reads like the text.
    pub line_density: f64,
    pub mu_f: f64,
    pub mu_b: f64,
    pub mu_t: f64,
    /// Sinusoid amplitude p_m, Pa.
    pub p_m: f64,
    /// Largest bias b_m, Pa.
    pub b_m: f64,
    /// K_b of eq 4.6, 1/(Pa·m).
    pub k_b: f64,
    pub period: f64,
    pub gravity: f64,
    pub inertia: Inertia,
    pub elements: usize,
    pub steps_per_period: usize,
    pub target_radius: f64,
    pub time_limit: f64,
    pub w1: f64,
    pub w2: f64,
    pub success_reward: f64,
}

impl Default for NavConfig {
    fn default() -> Self {
        NavConfig {
            modules: 6,
            module_length: 0.080,
            link_length: 0.004,
            line_density: 1.08,
            mu_f: 1.0,
            mu_b: 1.0,
            mu_t: 1.5,
            p_m: 276e3,
            b_m: 276e3,
            k_b: 0.058e-3,
            period: 1.0,
            gravity: 9.81,
            inertia: Inertia::Full,
            elements: 125,
            steps_per_period: 100,
            target_radius: 0.03,
            time_limit: 150.0,
            w1: -0.15,
            w2: -1.0,
            success_reward: 50.0,
        }
    }
}

impl NavConfig {
    pub fn length(&self) -> f64 {
        self.modules as f64 * self.module_length + self.modules.saturating_sub(1) as f64 * self.link_length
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

/// The eq 4.9 drive of one period, turned into curvature.
#[derive(Clone, Debug)]
pub struct NavCurvature {
    pub coupling: PressureCoupling,
    pub p_m: f64,
    pub period: f64,
    pub t0: f64,
    pub c: f64,
    pub b_pre: [f64; 4],
    pub b: [f64; 4],
}

impl NavCurvature {
    /// Path pressures and their rates at time t (eq 4.9).
    pub fn pressures(&self, t: f64) -> ([f64; 4], [f64; 4]) {
        let w = TAU / self.period;
        let tr = (t - self.t0).clamp(0.0, self.period);
        let mut p = [0.0; 4];
        let mut pd = [0.0; 4];
        for i in 0..4 {
            let arg = self.c * w * tr + i as f64 * FRAC_PI_2;
            p[i] = self.p_m * arg.sin() + self.b_pre[i] + (self.b[i] - self.b_pre[i]) * tr / self.period;
            pd[i] = self.p_m * self.c * w * arg.cos() + (self.b[i] - self.b_pre[i]) / self.period;
        }
        (p, pd)
    }
}

impl Curvature for NavCurvature {
    fn fill(&self, t: f64, kappa: &mut [f64], kdot: &mut [f64]) {
        let (p, pd) = self.pressures(t);
        self.coupling.apply(&p, &pd, kappa, kdot);
    }
}

/// Table 2.1 (one row per module type) with chambers LP, LD, RP, RD.
fn table_2_1() -> (Vec<ChamberPos>, Vec<Vec<usize>>) {
    let layout = vec![
        ChamberPos { side: Side::Left, segment: 0 },
        ChamberPos { side: Side::Left, segment: 1 },
        ChamberPos { side: Side::Right, segment: 0 },
        ChamberPos { side: Side::Right, segment: 1 },
    ];
    let rows = vec![vec![3, 2, 1, 4], vec![2, 1, 4, 3], vec![1, 4, 3, 2], vec![4, 3, 2, 1]];
    (layout, rows)
}

fn wrap(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w <= -PI {
        PI
    } else {
        w
    }
}

/// One environment.
pub struct NavEnv {
    pub cfg: NavConfig,
    pub sim: Serpentine<NavCurvature>,
    pub target: [f64; 2],
    /// b_a1 and b_a2 of the last two steps, newest first.
    hist: [[f64; 2]; 2],
    dl0: f64,
    done: bool,
    start: [f64; 2],
}

impl NavEnv {
    pub fn new(cfg: NavConfig) -> Self {
        let (layout, rows) = table_2_1();
        let chamber_paths: Vec<Vec<usize>> = (0..cfg.modules).map(|m| rows[m % rows.len()].clone()).collect();
        let coupling = PressureCoupling::new(
            &layout,
            &chamber_paths,
            4,
            cfg.module_length,
            cfg.link_length,
            cfg.k_b,
            cfg.elements,
        );
        let curvature =
            NavCurvature { coupling, p_m: cfg.p_m, period: cfg.period, t0: 0.0, c: 1.0, b_pre: [0.0; 4], b: [0.0; 4] };
        let params = Params {
            length: cfg.length(),
            period: cfg.period,
            mu_f: cfg.mu_f,
            mu_b: cfg.mu_b,
            mu_t: cfg.mu_t,
            gravity: cfg.gravity,
            inertia: cfg.inertia,
            law: FrictionLaw::Hu,
            delta_rel: 1e-3,
        };
        let sim = Serpentine::new(params, curvature, cfg.elements);
        let mut env =
            NavEnv { cfg, sim, target: [0.0, 0.5], hist: [[0.0; 2]; 2], dl0: 1.0, done: false, start: [0.0; 2] };
        env.reset([0.0, 0.5]);
        env
    }

    /// Starts an episode: COM at the origin heading along +X, the static shape of t = 0
    /// with zero biases, zero action history, and the given target.
    pub fn reset(&mut self, target: [f64; 2]) -> [f64; 7] {
        let cv = &mut self.sim.curvature;
        cv.t0 = 0.0;
        cv.c = 1.0;
        cv.b_pre = [0.0; 4];
        cv.b = [0.0; 4];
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

    /// Applies one action for one period (or until the target is reached).
    pub fn step(&mut self, a: Action) -> StepResult {
        let bm = self.cfg.b_m;
        let (b1, b2) = (a.b1.clamp(-bm, bm), a.b2.clamp(-bm, bm));
        let c = if a.c >= 0.0 { 1.0 } else { -1.0 };
        let t = self.sim.state.t;
        {
            let cv = &mut self.sim.curvature;
            cv.b_pre = cv.b;
            cv.b = [b1.max(0.0), b2.max(0.0), -b1.min(0.0), -b2.min(0.0)];
            cv.c = c;
            cv.t0 = t;
        }
        // The drive changed at t: the cached quasi-static solution there is stale.
        self.sim.invalidate();
        let dt = self.cfg.period / self.cfg.steps_per_period as f64;
        let mut success = false;
        if !self.done {
            for _ in 0..self.cfg.steps_per_period {
                self.sim.step(dt);
                if self.distance() <= self.cfg.target_radius {
                    success = true;
                    break;
                }
            }
        }
        self.hist = [[b1, b2], self.hist[0]];
        let dl = self.distance();
        let s = self.observe();
        let d = s[2].abs();
        let dr = if d <= FRAC_PI_2 { d } else { PI - d };
        let mut reward = self.cfg.w1 * dl / self.dl0 + self.cfg.w2 * 2.0 * dr / PI;
        if success {
            reward += self.cfg.success_reward;
        }
        self.done = self.done || success || self.sim.state.t >= self.cfg.time_limit - 1e-9;
        StepResult { state: s, reward, done: self.done, success }
    }
}

/// Many independent environments stepped in parallel (rayon).
pub struct BatchEnv {
    pub envs: Vec<NavEnv>,
}

impl BatchEnv {
    pub fn new(cfg: NavConfig, n: usize) -> Self {
        BatchEnv { envs: (0..n).map(|_| NavEnv::new(cfg.clone())).collect() }
    }

    pub fn reset(&mut self, targets: &[[f64; 2]]) -> Vec<[f64; 7]> {
        self.envs.par_iter_mut().zip(targets.par_iter()).map(|(e, &g)| e.reset(g)).collect()
    }

    /// Steps every environment with its action; results in environment order.
    pub fn step(&mut self, actions: &[Action]) -> Vec<StepResult> {
        self.envs.par_iter_mut().zip(actions.par_iter()).map(|(e, &a)| e.step(a)).collect()
    }
}
