//! The §4.2.2 navigation task for the learners: the core's [`NavEnv`] (the design's
//! own robot) seen through scaled observations and actions, with the relabelling
//! rules BER and HER need.
//!
//! - State: the COM pose (x, y, θ); goal: a target position.
//! - Observation: eq 4.12 scaled to order one: ΔX and ΔY in metres, Δθ/π, and the
//!   two-step bias histories over b_m.
//! - Action: (b_a1/b_m, b_a2/b_m, c) in [−1, 1]³; the environment reads c ≥ 0 as +1.
//!   f(a) negates the third component (§4.2.3).
//! - History when walked backwards: the reversed trial reaches s_k by playing f(a_k)
//!   from s_{k+1}, after f(a_{k+1}); since f keeps the biases, the history at s_k is
//!   (b(a_k), b(a_{k+1})), and zero past the trial's end, where the reversed walk
//!   starts as every trial does.
//! - Backward trial: the task is the same wherever the robot stands (its observation
//!   is relative), so starting at g with the goal at the origin is the trial from the
//!   origin towards −g.

use crate::task::{Direction, GoalEnv, GoalTask, Setup, Step, Trial};
use rand::rngs::Xoshiro256PlusPlus;
use rand::RngExt;
use snakec_core::model::evaluation::RING_DISTANCE;
use snakec_core::model::navigation::{wrap, Action, NavEnv};
use std::f64::consts::{FRAC_PI_2, PI};

/// Which targets the forward trials pursue.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Targets {
    /// One target, (0, 0.5 m) in §4.2.3.2.
    Fixed,
    /// The half ring d ∈ [0.3, 1] m, α ∈ [0, π], through the expanding-area curriculum.
    Random,
}

pub struct NavTask {
    pub env: NavEnv,
    pub targets: Targets,
    pub fixed_target: [f64; 2],
    /// n of the curriculum's ψ = π·i²/(4n²): the epoch at which the whole ring opens.
    pub curriculum_epochs: usize,
    // The trial under way: its actions give the observations' history.
    actions: Vec<Vec<f64>>,
    goal: Vec<f64>,
}

impl NavTask {
    pub fn new(env: NavEnv, targets: Targets, curriculum_epochs: usize) -> NavTask {
        NavTask { env, targets, fixed_target: [0.0, 0.5], curriculum_epochs, actions: Vec::new(), goal: vec![0.0, 0.0] }
    }

    /// The environment's action for a learner's.
    pub fn action(&self, a: &[f64]) -> Action {
        let bm = self.env.max_bias();
        Action { b1: a[0].clamp(-1.0, 1.0) * bm, b2: a[1].clamp(-1.0, 1.0) * bm, c: a[2] }
    }

    /// ψ of the curriculum at epoch i (1-based), capped at π/4 where the areas join.
    pub fn psi(&self, epoch: usize) -> f64 {
        let (i, n) = (epoch as f64, self.curriculum_epochs.max(1) as f64);
        (PI * i * i / (4.0 * n * n)).min(PI / 4.0)
    }

    fn obs(&self, pose: &[f64], goal: &[f64], h0: [f64; 2], h1: [f64; 2]) -> Vec<f64> {
        let (dx, dy) = (goal[0] - pose[0], goal[1] - pose[1]);
        let dth = wrap(dy.atan2(dx) - pose[2]);
        vec![dx, dy, dth / PI, h0[0], h1[0], h0[1], h1[1]]
    }

    fn bias(a: Option<&Vec<f64>>) -> [f64; 2] {
        a.map_or([0.0; 2], |a| [a[0].clamp(-1.0, 1.0), a[1].clamp(-1.0, 1.0)])
    }
}

impl GoalTask for NavTask {
    fn obs_dim(&self) -> usize {
        7
    }
    fn act_dim(&self) -> usize {
        3
    }
    fn achieved(&self, s: &[f64]) -> Vec<f64> {
        vec![s[0], s[1]]
    }
    fn reached(&self, s: &[f64], goal: &[f64]) -> bool {
        ((s[0] - goal[0]).powi(2) + (s[1] - goal[1]).powi(2)).sqrt() <= self.env.settings.target_radius
    }
    fn observe(&self, trial: &Trial, k: usize, goal: &[f64], dir: Direction) -> Vec<f64> {
        let a = &trial.actions;
        let (h0, h1) = match dir {
            Direction::Forward => (
                Self::bias(k.checked_sub(1).and_then(|i| a.get(i))),
                Self::bias(k.checked_sub(2).and_then(|i| a.get(i))),
            ),
            Direction::Reversed => (Self::bias(a.get(k)), Self::bias(a.get(k + 1))),
        };
        self.obs(&trial.states[k], goal, h0, h1)
    }
    /// Eq 4.13–4.14, with ΔL₀ from where the walk starts.
    fn reward(&self, trial: &Trial, to: usize, goal: &[f64], dir: Direction) -> f64 {
        let start = match dir {
            Direction::Forward => &trial.states[0],
            Direction::Reversed => trial.states.last().expect("a trial has states"),
        };
        let dist = |s: &[f64]| ((goal[0] - s[0]).powi(2) + (goal[1] - s[1]).powi(2)).sqrt();
        let s = &trial.states[to];
        let dth = wrap((goal[1] - s[1]).atan2(goal[0] - s[0]) - s[2]);
        self.env.settings.reward(dist(s), dist(start).max(1e-12), dth, self.reached(s, goal))
    }
    fn back_step(&self, a: &[f64]) -> Vec<f64> {
        vec![a[0], a[1], -a[2]]
    }
}

impl GoalEnv for NavTask {
    fn sample_setup(&mut self, epoch: usize, rng: &mut Xoshiro256PlusPlus) -> Setup {
        let goal = match self.targets {
            Targets::Fixed => self.fixed_target,
            Targets::Random => {
                // α uniform over [0, ψ] ∪ (π/2 − ψ, π/2 + ψ] ∪ (π − ψ, π], 4ψ in all.
                let psi = self.psi(epoch);
                let u = rng.random_range(0.0..4.0 * psi);
                let alpha = if u < psi {
                    u
                } else if u < 3.0 * psi {
                    FRAC_PI_2 - psi + (u - psi)
                } else {
                    PI - psi + (u - 3.0 * psi)
                };
                let d = rng.random_range(RING_DISTANCE.0..=RING_DISTANCE.1);
                [d * alpha.cos(), d * alpha.sin()]
            }
        };
        Setup { start: vec![0.0, 0.0, 0.0], goal: goal.to_vec() }
    }
    fn swapped(&self, s: &Setup) -> Setup {
        Setup { start: vec![0.0, 0.0, 0.0], goal: vec![s.start[0] - s.goal[0], s.start[1] - s.goal[1]] }
    }
    fn reset(&mut self, s: &Setup) -> (Vec<f64>, Vec<f64>) {
        self.env.reset([s.goal[0], s.goal[1]]);
        self.goal = s.goal.clone();
        self.actions.clear();
        let pose = self.env.pose().to_vec();
        let obs = self.obs(&pose, &self.goal, [0.0; 2], [0.0; 2]);
        (pose, obs)
    }
    fn step(&mut self, a: &[f64]) -> Step {
        let r = self.env.step(self.action(a));
        let pose = self.env.pose().to_vec();
        self.actions.push(a.to_vec());
        let n = self.actions.len();
        let obs = self.obs(
            &pose,
            &self.goal,
            Self::bias(self.actions.get(n - 1)),
            Self::bias(n.checked_sub(2).and_then(|i| self.actions.get(i))),
        );
        Step { state: pose, obs, reward: r.reward, terminal: r.success, done: r.done }
    }
}
