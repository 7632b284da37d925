//! The Table 4.1 protocol (§4.2.3.3): controllers of the navigation task driven to
//! targets on the half ring and scored by the dissertation's four metrics, on the
//! nominal plant or on a perturbed one ([`Mismatch`]).
//!
//! How the protocol is read here (the text gives the metrics, not every detail):
//! - targets g = (d cos α, d sin α), d uniform in [0.3, 1] m and α uniform in [0, π],
//!   drawn from `target_seed`, the same set for every controller and seed;
//! - an episode ends on success (COM within 0.03 m) or at 150 s;
//! - v_avg = ΔL₀/t_ep with t_ep the episode's length, so a failed episode counts with
//!   t_ep = 150 s;
//! - average distance: the mean over the episode's steps of ΔL_t/ΔL₀; average
//!   deflection: the mean of Δθ_r,t (eq 4.14); both after each step (t = 1..n);
//! - each metric is averaged over every episode of every seed.

use super::mpc::Mpc;
use super::navigation::{deflection, Action, Mismatch, NavEnv};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use std::f64::consts::PI;

/// Table 4.1 as printed (§4.2.3.3): (name, v_avg m/s, distance m/m, deflection rad,
/// success %).
pub const TABLE_4_1: [(&str, f64, f64, f64, f64); 4] = [
    ("PPO", 0.0061, 0.6241, 0.4049, 64.44),
    ("HER", 0.0080, 0.5202, 0.6702, 43.33),
    ("DDPG", 0.0114, 0.3903, 0.3915, 61.11),
    ("BER", 0.0169, 0.4002, 0.2920, 100.0),
];

/// The half ring of random targets (§4.2.3.3): distance range, m.
pub const RING_DISTANCE: (f64, f64) = (0.3, 1.0);

/// Anything that chooses the plant's next action (the planner, a learned policy, a
/// baseline).
pub trait Controller {
    /// Starts an episode; `seed` makes a stochastic controller reproducible.
    fn begin(&mut self, seed: u64);
    fn act(&mut self, plant: &NavEnv) -> Action;
}

impl Controller for Mpc {
    fn begin(&mut self, seed: u64) {
        Mpc::begin(self, seed);
    }
    fn act(&mut self, plant: &NavEnv) -> Action {
        Mpc::act(self, plant)
    }
}

/// Uniformly random actions: the floor every controller must beat.
pub struct RandomPolicy {
    rng: Xoshiro256PlusPlus,
}

impl RandomPolicy {
    pub fn new() -> RandomPolicy {
        RandomPolicy { rng: Xoshiro256PlusPlus::seed_from_u64(0) }
    }
}

impl Default for RandomPolicy {
    fn default() -> Self {
        RandomPolicy::new()
    }
}

impl Controller for RandomPolicy {
    fn begin(&mut self, seed: u64) {
        self.rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    }
    fn act(&mut self, plant: &NavEnv) -> Action {
        let bm = plant.max_bias();
        let b1 = self.rng.random_range(-bm..=bm);
        let b2 = self.rng.random_range(-bm..=bm);
        Action { b1, b2, c: if self.rng.random_bool(0.5) { 1.0 } else { -1.0 } }
    }
}

/// `n` targets from the half ring, reproducibly from `seed`.
pub fn half_ring_targets(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let d = rng.random_range(RING_DISTANCE.0..=RING_DISTANCE.1);
            let a = rng.random_range(0.0..=PI);
            [d * a.cos(), d * a.sin()]
        })
        .collect()
}

/// One episode's outcome, with the Table 4.1 metrics.
#[derive(Clone, Debug)]
pub struct Episode {
    pub target: [f64; 2],
    pub success: bool,
    /// t_ep, s.
    pub time: f64,
    /// ΔL₀/t_ep, m/s.
    pub v_avg: f64,
    /// Mean ΔL_t/ΔL₀ over the steps.
    pub distance: f64,
    /// Mean Δθ_r,t over the steps, rad.
    pub deflection: f64,
    /// The controller's steps (periods).
    pub steps: usize,
    /// Σ of the eq 4.13 rewards.
    pub ret: f64,
    /// The COM after every simulator step, (t, x, y, heading), when recorded.
    pub path: Vec<[f64; 4]>,
    /// The actions played, one per step.
    pub actions: Vec<Action>,
}

/// Runs one episode of `ctrl` on `plant` to `target`; `record` keeps the COM path.
pub fn episode(plant: &mut NavEnv, ctrl: &mut dyn Controller, target: [f64; 2], seed: u64, record: bool) -> Episode {
    episode_while(plant, ctrl, target, seed, record, &|| true).expect("never stopped")
}

/// [`episode`], asking `keep_going` before every period; `None` if it said no.
pub fn episode_while(
    plant: &mut NavEnv,
    ctrl: &mut dyn Controller,
    target: [f64; 2],
    seed: u64,
    record: bool,
    keep_going: &dyn Fn() -> bool,
) -> Option<Episode> {
    let obs = plant.reset(target);
    let dl0 = (obs[0].powi(2) + obs[1].powi(2)).sqrt();
    ctrl.begin(seed);
    let mut path = Vec::new();
    if record {
        let [x, y, h] = plant.pose();
        path.push([plant.time(), x, y, h]);
    }
    let (mut dist, mut defl, mut ret, mut success) = (0.0, 0.0, 0.0, false);
    let mut actions = Vec::new();
    while !plant.done() {
        if !keep_going() {
            return None;
        }
        let a = ctrl.act(plant);
        actions.push(a);
        let r = plant.step_observed(a, |s| {
            if record {
                path.push([s.t, s.x, s.y, s.heading]);
            }
        });
        dist += (r.state[0].powi(2) + r.state[1].powi(2)).sqrt() / dl0;
        defl += deflection(r.state[2]);
        ret += r.reward;
        success |= r.success;
    }
    let steps = actions.len().max(1) as f64;
    let time = plant.time();
    Some(Episode {
        target,
        success,
        time,
        v_avg: dl0 / time,
        distance: dist / steps,
        deflection: defl / steps,
        steps: actions.len(),
        ret,
        path,
        actions,
    })
}

/// A controller's Table 4.1 row.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Scores {
    pub episodes: usize,
    /// Percent.
    pub success_rate: f64,
    pub v_avg: f64,
    pub distance: f64,
    pub deflection: f64,
    /// Mean episode length, s.
    pub time: f64,
}

/// The mean metrics of a set of episodes.
pub fn score(eps: &[Episode]) -> Scores {
    let n = eps.len().max(1) as f64;
    let mean = |f: &dyn Fn(&Episode) -> f64| eps.iter().map(f).sum::<f64>() / n;
    Scores {
        episodes: eps.len(),
        success_rate: 100.0 * mean(&|e| if e.success { 1.0 } else { 0.0 }),
        v_avg: mean(&|e| e.v_avg),
        distance: mean(&|e| e.distance),
        deflection: mean(&|e| e.deflection),
        time: mean(&|e| e.time),
    }
}

/// The seed of a controller's episode: distinct per seed and target, the same for
/// every controller and plant, so columns differ only by what they are.
pub fn episode_seed(seed: u64, target_index: usize) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (target_index as u64).wrapping_add(1).wrapping_mul(0xBF58_476D_1CE4_E5B9)
}

/// Runs `ctrl` to every target for every seed on `plant` perturbed by `mismatch`,
/// calling `progress` after each episode; episodes in (seed, target) order. Asks
/// `keep_going` before every period, and returns `None` if it said no.
pub fn evaluate(
    plant: &mut NavEnv,
    ctrl: &mut dyn Controller,
    targets: &[[f64; 2]],
    seeds: &[u64],
    mismatch: Mismatch,
    progress: &dyn Fn(&Episode),
    keep_going: &dyn Fn() -> bool,
) -> Option<Vec<Episode>> {
    plant.set_mismatch(mismatch);
    let mut out = Vec::with_capacity(targets.len() * seeds.len());
    for &s in seeds {
        for (i, &g) in targets.iter().enumerate() {
            let Some(e) = episode_while(plant, ctrl, g, episode_seed(s, i), false, keep_going) else {
                plant.set_mismatch(Mismatch::default());
                return None;
            };
            progress(&e);
            out.push(e);
        }
    }
    plant.set_mismatch(Mismatch::default());
    Some(out)
}
