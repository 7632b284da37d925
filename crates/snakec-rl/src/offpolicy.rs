//! The epoch loop of an off-policy learner (Alg. 1 with BER, and the same loop without
//! it): a forward trial, for BER perhaps a backward one, then N optimisation steps
//! on mini-batches from the replay component.

use crate::ber::Ber;
use crate::her::Her;
use crate::replay::{Batch, Replay};
use crate::store::{Persist, Store};
use crate::task::{play, GoalEnv, GoalTask, Trial};
use crate::OffPolicy;
use rand::rngs::Xoshiro256PlusPlus;

/// Where transitions go and how batches are drawn: the one place BER and HER differ
/// from the plain learner.
#[derive(Clone, Debug, PartialEq)]
pub enum Memory {
    Plain(Replay),
    Her(Her),
    Ber(Ber),
}

impl Memory {
    fn store<T: GoalTask + ?Sized>(&mut self, task: &T, trial: &Trial, epoch: usize, rng: &mut Xoshiro256PlusPlus) {
        match self {
            Memory::Plain(r) => trial.transitions.iter().for_each(|t| r.push(t)),
            Memory::Her(h) => h.store(task, trial, rng),
            Memory::Ber(b) => b.store(task, trial, epoch),
        }
    }

    fn len(&self) -> usize {
        match self {
            Memory::Plain(r) => r.len,
            Memory::Her(h) => h.buffer.len,
            Memory::Ber(b) => b.forward.len,
        }
    }

    fn sample(&self, n: usize, epoch: usize, rng: &mut Xoshiro256PlusPlus) -> Batch {
        match self {
            Memory::Plain(r) => r.sample(n, rng),
            Memory::Her(h) => h.sample_batch(n, rng),
            Memory::Ber(b) => b.sample_batch(n, epoch, rng),
        }
    }

    /// P_b at this epoch (0 without BER).
    pub fn p_b(&self, epoch: usize) -> f64 {
        match self {
            Memory::Ber(b) => b.backward.at(epoch),
            _ => 0.0,
        }
    }
}

impl Persist for Memory {
    fn save(&self, name: &str, s: &mut Store) {
        match self {
            Memory::Plain(r) => r.save(name, s),
            Memory::Her(h) => h.buffer.save(name, s),
            Memory::Ber(b) => {
                b.forward.save(&format!("{name}.forward"), s);
                b.back.save(&format!("{name}.back"), s);
            }
        }
    }
    fn load(&mut self, name: &str, s: &Store) -> Result<(), String> {
        match self {
            Memory::Plain(r) => r.load(name, s),
            Memory::Her(h) => h.buffer.load(name, s),
            Memory::Ber(b) => {
                b.forward.load(&format!("{name}.forward"), s)?;
                b.back.load(&format!("{name}.back"), s)
            }
        }
    }
}

/// What one epoch did.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct EpochLog {
    pub epoch: usize,
    /// The forward trial's return and outcome.
    pub ret: f64,
    pub success: bool,
    pub steps: usize,
    pub p_b: f64,
    pub backward: bool,
    /// Mean critic loss over the epoch's updates (0 before the first).
    pub loss: f64,
}

/// An off-policy learner with its memory and generator, epoch by epoch.
#[derive(Clone, Debug, PartialEq)]
pub struct OffPolicyRun<L> {
    pub learner: L,
    pub memory: Memory,
    pub rng: Xoshiro256PlusPlus,
    /// Epochs done; the next is `epoch + 1` (Alg. 1 counts from 1).
    pub epoch: usize,
    pub batch: usize,
    pub updates_per_epoch: usize,
    /// Transitions in the memory before the first update.
    pub warmup: usize,
}

impl<L: OffPolicy + Persist> OffPolicyRun<L> {
    /// One epoch; returns its log and the forward trial.
    pub fn run_epoch<E: GoalEnv + ?Sized>(&mut self, env: &mut E) -> (EpochLog, Trial) {
        let epoch = self.epoch + 1;
        let setup = env.sample_setup(epoch, &mut self.rng);
        let (learner, rng) = (&self.learner, &mut self.rng);
        let trial = play(env, &setup, &mut |o| learner.act(o, true, rng));
        self.memory.store(env, &trial, epoch, &mut self.rng);
        let mut backward = false;
        if let Memory::Ber(b) = &self.memory {
            if b.wants_backward(epoch, &mut self.rng) {
                backward = true;
                let (learner, rng) = (&self.learner, &mut self.rng);
                let back = play(env, &env.swapped(&setup), &mut |o| learner.act(o, true, rng));
                self.memory.store(env, &back, epoch, &mut self.rng);
            }
        }
        let mut loss = 0.0;
        if self.memory.len() >= self.warmup.max(1) {
            for _ in 0..self.updates_per_epoch {
                let b = self.memory.sample(self.batch, epoch, &mut self.rng);
                loss += self.learner.update(&b) / self.updates_per_epoch as f64;
            }
        }
        self.epoch = epoch;
        let log = EpochLog {
            epoch,
            ret: trial.ret,
            success: trial.success,
            steps: trial.steps(),
            p_b: self.memory.p_b(epoch),
            backward,
            loss,
        };
        (log, trial)
    }

    /// A greedy trial (no exploration), for testing a policy.
    pub fn test_trial<E: GoalEnv + ?Sized>(&self, env: &mut E, setup: &crate::task::Setup) -> Trial {
        let mut rng = self.rng.clone();
        play(env, setup, &mut |o| self.learner.act(o, false, &mut rng))
    }
}

impl<L: Persist> Persist for OffPolicyRun<L> {
    fn save(&self, name: &str, s: &mut Store) {
        self.learner.save(&format!("{name}.learner"), s);
        self.memory.save(&format!("{name}.memory"), s);
        self.rng.save(&format!("{name}.rng"), s);
        s.set(&format!("{name}.epoch"), self.epoch);
    }
    fn load(&mut self, name: &str, s: &Store) -> Result<(), String> {
        self.learner.load(&format!("{name}.learner"), s)?;
        self.memory.load(&format!("{name}.memory"), s)?;
        self.rng.load(&format!("{name}.rng"), s)?;
        self.epoch = s.parse(&format!("{name}.epoch"))?;
        Ok(())
    }
}
