//! The n-bit flipping game of §4.1.2.1 (from the HER paper): the state is n bits, an
//! action flips one, r = −[s ≠ g], and a trial ends when s = g or after n flips. It is
//! exactly reversible with f(a) = a, which makes it BER's test bench.

use crate::task::{Direction, GoalEnv, GoalTask, Setup, Step, Trial};
use rand::rngs::Xoshiro256PlusPlus;
use rand::RngExt;

#[derive(Clone, Debug, PartialEq)]
pub struct BitFlip {
    pub n: usize,
    bits: Vec<f64>,
    goal: Vec<f64>,
    t: usize,
}

impl BitFlip {
    pub fn new(n: usize) -> BitFlip {
        BitFlip { n, bits: vec![0.0; n], goal: vec![0.0; n], t: 0 }
    }

    fn obs_of(&self, s: &[f64], g: &[f64]) -> Vec<f64> {
        s.iter().chain(g).copied().collect()
    }
}

impl GoalTask for BitFlip {
    fn obs_dim(&self) -> usize {
        2 * self.n
    }
    fn act_dim(&self) -> usize {
        1
    }
    fn achieved(&self, s: &[f64]) -> Vec<f64> {
        s.to_vec()
    }
    fn reached(&self, s: &[f64], goal: &[f64]) -> bool {
        s == goal
    }
    fn observe(&self, trial: &Trial, k: usize, goal: &[f64], _: Direction) -> Vec<f64> {
        self.obs_of(&trial.states[k], goal)
    }
    fn reward(&self, trial: &Trial, to: usize, goal: &[f64], _: Direction) -> f64 {
        if self.reached(&trial.states[to], goal) {
            0.0
        } else {
            -1.0
        }
    }
    fn back_step(&self, a: &[f64]) -> Vec<f64> {
        a.to_vec()
    }
}

impl GoalEnv for BitFlip {
    /// s_0 and g uniform and distinct.
    fn sample_setup(&mut self, _: usize, rng: &mut Xoshiro256PlusPlus) -> Setup {
        let mut draw = || (0..self.n).map(|_| if rng.random_bool(0.5) { 1.0 } else { 0.0 }).collect::<Vec<f64>>();
        let start = draw();
        loop {
            let goal = draw();
            if goal != start {
                return Setup { start, goal };
            }
        }
    }
    fn swapped(&self, s: &Setup) -> Setup {
        Setup { start: s.goal.clone(), goal: s.start.clone() }
    }
    fn reset(&mut self, s: &Setup) -> (Vec<f64>, Vec<f64>) {
        self.bits = s.start.clone();
        self.goal = s.goal.clone();
        self.t = 0;
        (self.bits.clone(), self.obs_of(&self.bits, &self.goal))
    }
    fn step(&mut self, action: &[f64]) -> Step {
        let i = (action[0] as usize).min(self.n - 1);
        self.bits[i] = 1.0 - self.bits[i];
        self.t += 1;
        let terminal = self.bits == self.goal;
        Step {
            state: self.bits.clone(),
            obs: self.obs_of(&self.bits, &self.goal),
            reward: if terminal { 0.0 } else { -1.0 },
            terminal,
            done: terminal || self.t >= self.n,
        }
    }
}

/// The settings of the Fig 4.2 study (docs/rl.md gives the reasons).
#[derive(Clone, Debug, PartialEq)]
pub struct Study {
    pub n: usize,
    pub ber: bool,
    pub epochs: usize,
    pub seed: u64,
    pub dqn: crate::dqn::DqnConfig,
    pub batch: usize,
    pub updates_per_epoch: usize,
    /// BER's back-step transitions and backward trials stop after this epoch (§4.1.2.1: 1k).
    pub ber_until: usize,
    /// Greedy test trials every `test_every` epochs.
    pub test_every: usize,
    pub test_trials: usize,
}

impl Study {
    pub fn new(n: usize, ber: bool, epochs: usize, seed: u64) -> Study {
        Study {
            n,
            ber,
            epochs,
            seed,
            dqn: crate::dqn::DqnConfig::default(),
            batch: 128,
            updates_per_epoch: 16,
            ber_until: 1000,
            test_every: 25,
            test_trials: 50,
        }
    }

    /// A fresh run: DQN, with BER's memory (P_b = 1 and half of every batch from R_b
    /// until `ber_until`) or a plain buffer.
    pub fn start(&self) -> crate::offpolicy::OffPolicyRun<crate::dqn::Dqn> {
        use crate::ber::{Ber, Schedule};
        use crate::offpolicy::Memory;
        use rand::SeedableRng;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(self.seed);
        let learner = crate::dqn::Dqn::new(2 * self.n, self.n, self.dqn.clone(), &mut rng);
        let cap = 1_000_000;
        let memory = if self.ber {
            let until = self.ber_until;
            Memory::Ber(Ber::new(
                2 * self.n,
                1,
                cap,
                Schedule { p0: 0.5, decay: 0.0, until },
                Schedule { p0: 1.0, decay: 0.0, until },
            ))
        } else {
            Memory::Plain(crate::replay::Replay::new(2 * self.n, 1, cap))
        };
        crate::offpolicy::OffPolicyRun {
            learner,
            memory,
            rng,
            epoch: 0,
            batch: self.batch,
            updates_per_epoch: self.updates_per_epoch,
            warmup: self.batch,
        }
    }

    /// The greedy policy's success rate over `test_trials` setups (the same every time).
    pub fn test(&self, run: &crate::offpolicy::OffPolicyRun<crate::dqn::Dqn>) -> f64 {
        use rand::SeedableRng;
        let mut env = BitFlip::new(self.n);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x7e57 ^ self.seed);
        let wins = (0..self.test_trials)
            .filter(|_| {
                let s = env.sample_setup(0, &mut rng);
                run.test_trial(&mut env, &s).success
            })
            .count();
        wins as f64 / self.test_trials as f64
    }

    /// Trains for `epochs`, returning every epoch's log and the test success rate at
    /// every `test_every`-th epoch.
    pub fn train(&self) -> (Vec<crate::offpolicy::EpochLog>, Vec<(usize, f64)>) {
        let mut run = self.start();
        let mut env = BitFlip::new(self.n);
        let (mut logs, mut tests) = (Vec::new(), Vec::new());
        while run.epoch < self.epochs {
            logs.push(run.run_epoch(&mut env).0);
            if run.epoch.is_multiple_of(self.test_every) {
                tests.push((run.epoch, self.test(&run)));
            }
        }
        (logs, tests)
    }
}
