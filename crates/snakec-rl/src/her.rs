//! Hindsight Experience Replay (Andrychowicz et al. 2017), "future" strategy, as a
//! replay component: each transition is stored as played and again towards k goals
//! achieved later in the same trial.

use crate::replay::{Batch, Replay, Transition};
use crate::task::{GoalTask, Trial};
use rand::rngs::Xoshiro256PlusPlus;
use rand::RngExt;

#[derive(Clone, Debug, PartialEq)]
pub struct Her {
    pub buffer: Replay,
    /// Relabelled copies per transition.
    pub k: usize,
}

impl Her {
    pub fn new(obs_dim: usize, act_dim: usize, capacity: usize, k: usize) -> Her {
        Her { buffer: Replay::new(obs_dim, act_dim, capacity), k }
    }

    pub fn store<T: GoalTask + ?Sized>(&mut self, task: &T, trial: &Trial, rng: &mut Xoshiro256PlusPlus) {
        for t in &trial.transitions {
            self.buffer.push(t);
        }
        for t in future_relabels(task, trial, self.k, rng) {
            self.buffer.push(&t);
        }
    }

    pub fn sample_batch(&self, n: usize, rng: &mut Xoshiro256PlusPlus) -> Batch {
        self.buffer.sample(n, rng)
    }
}

/// For every step i, k transitions towards goals achieved at random later states.
pub fn future_relabels<T: GoalTask + ?Sized>(
    task: &T,
    trial: &Trial,
    k: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> Vec<Transition> {
    use crate::task::Direction::Forward;
    let n = trial.steps();
    let mut out = Vec::with_capacity(n * k);
    for i in 0..n {
        for _ in 0..k {
            let j = rng.random_range(i + 1..=n);
            let goal = task.achieved(&trial.states[j]);
            out.push(Transition {
                obs: task.observe(trial, i, &goal, Forward),
                action: trial.actions[i].clone(),
                reward: task.reward(trial, i + 1, &goal, Forward),
                next: task.observe(trial, i + 1, &goal, Forward),
                terminal: task.reached(&trial.states[i + 1], &goal),
            });
        }
    }
    out
}
