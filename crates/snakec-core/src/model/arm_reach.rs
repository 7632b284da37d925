//! A goal-reaching task for the cable arm of chapter 6, as a reset/step API: the arm's
//! counterpart of [`super::navigation`], where back-stepping (named as future work in
//! chapter 6) can be tried.
//!
//! - the controls are the cable contractions c_i = L − l_i (pulled in: positive), every
//!   cable of every section; an action adds increments of at most `max_increment` per
//!   step and the contractions stay within ±d·[`arm::MAX_BEND`];
//! - the pose follows from the immersed-cable statics (eq 6.1–6.21): each section takes
//!   the bend whose statics lengths match its contractions, in least squares
//!   ([`cable::section_pose`]); a command that no pose meets (cables pulled against
//!   each other) gets the nearest pose, and its misfit is reported;
//! - the tip is the forward kinematics of eq 6.22–6.23;
//! - the reward is sparse, −1 until the tip is within `tolerance` of the goal and 0
//!   then (the convention of goal-conditioned reaching), or −distance when dense;
//! - an episode lasts `max_steps` steps; reaching the goal does not end it.

use super::arm::{self, Kin};
use super::cable::{self, SectionParams, StaticsError};
use super::Instance;
use crate::design::Body;
use nalgebra::Vector3;

/// The task, apart from the arm.
#[derive(Clone, Copy, Debug)]
pub struct ReachSettings {
    /// Largest contraction change per cable per step, m.
    pub max_increment: f64,
    /// Success radius, m.
    pub tolerance: f64,
    pub max_steps: usize,
    /// Dense reward (−distance) instead of the sparse −1/0.
    pub dense: bool,
}

impl Default for ReachSettings {
    fn default() -> Self {
        ReachSettings { max_increment: 1e-3, tolerance: 5e-3, max_steps: 50, dense: false }
    }
}

/// What a step returns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReachStep {
    pub reward: f64,
    pub success: bool,
    pub truncated: bool,
    /// RMS misfit between the commanded contractions and the statics of the pose, m.
    pub misfit: f64,
}

pub struct ArmReach {
    pub settings: ReachSettings,
    kin: Kin,
    params: SectionParams,
    /// Commanded contractions, section-major, m.
    contractions: Vec<f64>,
    /// Each section's bend vector φ_b·(cos γ, sin γ).
    bends: Vec<[f64; 2]>,
    goal: Vector3<f64>,
    steps: usize,
    misfit: f64,
}

impl ArmReach {
    /// The task of an arm design; any other design is refused, with the reason.
    pub fn from_instance(inst: &Instance, settings: ReachSettings) -> Result<ArmReach, String> {
        let d = &inst.design;
        let Body::Arm(a) = &d.body else {
            return Err(format!("{}: reaching needs an arm design, not a {} one", d.name, d.family.as_str()));
        };
        if a.cables < 3 {
            return Err(format!(
                "{}: the statics cannot balance a bend in every direction with {} cables",
                d.name, a.cables
            ));
        }
        let kin = Kin::of(a);
        let params = arm::params(a);
        let mut env = ArmReach {
            settings,
            kin,
            params,
            contractions: vec![0.0; a.sections * a.cables],
            bends: vec![[0.0; 2]; a.sections],
            goal: Vector3::zeros(),
            steps: 0,
            misfit: 0.0,
        };
        env.reset([0.0, 0.0, 0.0]);
        Ok(env)
    }

    pub fn sections(&self) -> usize {
        self.kin.sections
    }

    pub fn cables(&self) -> usize {
        self.params.cables
    }

    /// The largest contraction magnitude, d·MAX_BEND, m.
    pub fn max_contraction(&self) -> f64 {
        self.params.offset * arm::MAX_BEND
    }

    /// The configuration q of [`Kin`] from the bend vectors.
    fn q(&self) -> Vec<f64> {
        self.bends.iter().flat_map(|v| [v[1].atan2(v[0]), v[0].hypot(v[1]) / self.kin.length]).collect()
    }

    pub fn tip(&self) -> [f64; 3] {
        let t = self.kin.tip(&self.q());
        [t.x, t.y, t.z]
    }

    /// The tip of the arm posed with (bend, direction) per section, for drawing goals.
    pub fn tip_of(&self, bends: &[(f64, f64)]) -> [f64; 3] {
        let t = self.kin.tip(&arm::config(&self.kin, bends));
        [t.x, t.y, t.z]
    }

    /// The contractions, section-major, that hold the arm at (bend, direction) per
    /// section under the statics.
    pub fn contractions_of(&self, bends: &[(f64, f64)]) -> Result<Vec<f64>, StaticsError> {
        let mut out = Vec::with_capacity(bends.len() * self.params.cables);
        for &(b, g) in bends {
            let (s, c) = g.sin_cos();
            out.extend(cable::section_contractions(&self.params, [b * c, b * s])?);
        }
        Ok(out)
    }

    pub fn goal(&self) -> [f64; 3] {
        [self.goal.x, self.goal.y, self.goal.z]
    }

    pub fn distance(&self) -> f64 {
        (self.kin.tip(&self.q()) - self.goal).norm()
    }

    pub fn contractions(&self) -> &[f64] {
        &self.contractions
    }

    pub fn bend_vectors(&self) -> &[[f64; 2]] {
        &self.bends
    }

    pub fn misfit(&self) -> f64 {
        self.misfit
    }

    /// The centre line, base to tip.
    pub fn centre_line(&self) -> Vec<[f64; 3]> {
        self.kin.centre_line(&self.q(), 12).iter().map(|p| [p.x, p.y, p.z]).collect()
    }

    /// Starts an episode: the arm straight, every cable at its rest length.
    pub fn reset(&mut self, goal: [f64; 3]) {
        self.contractions.fill(0.0);
        self.bends.fill([0.0; 2]);
        self.goal = Vector3::new(goal[0], goal[1], goal[2]);
        self.steps = 0;
        self.misfit = 0.0;
    }

    /// Adds `increments` (each in [−1, 1], times `max_increment`) to the contractions
    /// and poses the arm by the statics.
    pub fn step(&mut self, increments: &[f64]) -> Result<ReachStep, StaticsError> {
        let limit = self.max_contraction();
        for (c, &u) in self.contractions.iter_mut().zip(increments) {
            let u = if u.is_nan() { 0.0 } else { u.clamp(-1.0, 1.0) };
            *c = (*c + u * self.settings.max_increment).clamp(-limit, limit);
        }
        let n = self.params.cables;
        let mut worst: f64 = 0.0;
        for s in 0..self.kin.sections {
            let wanted = &self.contractions[s * n..(s + 1) * n];
            let (v, misfit) = cable::section_pose(&self.params, wanted, Some(self.bends[s]), arm::MAX_BEND)?;
            self.bends[s] = v;
            worst = worst.max(misfit);
        }
        self.misfit = worst;
        self.steps += 1;
        let d = self.distance();
        let success = d <= self.settings.tolerance;
        let reward = if self.settings.dense {
            -d
        } else if success {
            0.0
        } else {
            -1.0
        };
        Ok(ReachStep { reward, success, truncated: self.steps >= self.settings.max_steps, misfit: worst })
    }
}
