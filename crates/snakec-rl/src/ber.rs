//! Back-stepping Experience Replay (§4.1.2, Alg. 1) as a replay component: it stores a
//! trial's own transitions in R_f and its back-stepped reversal in R_b, decides
//! whether a backward trial follows, and mixes the two buffers in every mini-batch by
//! the purification schedule. It knows nothing of the learner, so it serves DDPG and
//! DQN alike.

use crate::replay::{Batch, Replay};
use crate::task::{relabel, Direction, GoalTask, Trial};
use rand::rngs::Xoshiro256PlusPlus;
use rand::RngExt;

/// p(i) = p0·e^(−decay·i) for epochs i ≤ until, then 0 (§4.2.3.1's P_t,b).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Schedule {
    pub p0: f64,
    pub decay: f64,
    pub until: usize,
}

impl Schedule {
    pub fn at(&self, epoch: usize) -> f64 {
        if epoch <= self.until {
            self.p0 * (-self.decay * epoch as f64).exp()
        } else {
            0.0
        }
    }
}

/// BER's two buffers and its two probabilities.
#[derive(Clone, Debug, PartialEq)]
pub struct Ber {
    /// R_f: the transitions as played, forward and backward trials alike.
    pub forward: Replay,
    /// R_b: the back-step transitions (s_{t+1} ⊙ s_0, f(a_t), r_b, s_t ⊙ s_0).
    pub back: Replay,
    /// P_t,b: the share of a mini-batch drawn from R_b (P_t,f = 1 − P_t,b).
    pub sample: Schedule,
    /// P_b: the probability of a backward trial after the forward one.
    pub backward: Schedule,
}

impl Ber {
    pub fn new(obs_dim: usize, act_dim: usize, capacity: usize, sample: Schedule, backward: Schedule) -> Ber {
        Ber {
            forward: Replay::new(obs_dim, act_dim, capacity),
            back: Replay::new(obs_dim, act_dim, capacity),
            sample,
            backward,
        }
    }

    /// Stores a trial (lines 9–14 of Alg. 1). Back-step transitions are built only
    /// while the schedule can still draw them.
    pub fn store<T: GoalTask + ?Sized>(&mut self, task: &T, trial: &Trial, epoch: usize) {
        for t in &trial.transitions {
            self.forward.push(t);
        }
        if self.sample.at(epoch) > 0.0 {
            for t in back_steps(task, trial) {
                self.back.push(&t);
            }
        }
    }

    /// Whether a backward trial follows this epoch's forward one.
    pub fn wants_backward(&self, epoch: usize, rng: &mut Xoshiro256PlusPlus) -> bool {
        let p = self.backward.at(epoch);
        p > 0.0 && rng.random_bool(p.min(1.0))
    }

    /// A mini-batch: each sample from R_b with probability P_t,b, else from R_f.
    pub fn sample_batch(&self, n: usize, epoch: usize, rng: &mut Xoshiro256PlusPlus) -> Batch {
        let p = if self.back.is_empty() { 0.0 } else { self.sample.at(epoch).min(1.0) };
        let mut b = Batch::zeros(self.forward.obs_dim, self.forward.act_dim, n);
        for col in 0..n {
            let from_back = p > 0.0 && rng.random_bool(p);
            let buf = if from_back { &self.back } else { &self.forward };
            buf.copy_into(rng.random_range(0..buf.len), &mut b, col);
        }
        b
    }

    /// Transitions in R_f.
    pub fn len(&self) -> usize {
        self.forward.len
    }

    pub fn is_empty(&self) -> bool {
        self.forward.is_empty()
    }
}

/// A trial's reversal: from s_T back to s_0 under f(a), towards the virtual goal that
/// s_0 achieves, so it ends in a success by construction.
pub fn back_steps<T: GoalTask + ?Sized>(task: &T, trial: &Trial) -> Vec<crate::replay::Transition> {
    let goal = task.achieved(&trial.states[0]);
    relabel(task, trial, &goal, Direction::Reversed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schedule_is_the_dissertations() {
        let s = Schedule { p0: 0.5, decay: 0.002, until: 2500 };
        assert_eq!(s.at(0), 0.5);
        assert!((s.at(1000) - 0.5 * (-2.0f64).exp()).abs() < 1e-15);
        assert!(s.at(2500) > 0.003 && s.at(2500) < 0.0034, "0.5·e^−5 ≈ 0.00337");
        assert_eq!(s.at(2501), 0.0);
        assert!((1..2500).all(|i| s.at(i) < s.at(i - 1)), "it decays");
    }
}
