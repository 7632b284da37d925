//! DQN (Mnih et al. 2015) for discrete actions: a Q network with one output per
//! action, ε-greedy exploration and a Polyak-averaged target network. An action is
//! stored as its index in a one-element vector, so that the replay components handle
//! it like any other.

use crate::nn::{soft_update, Activation, Adam, Mlp};
use crate::replay::Batch;
use crate::store::{Persist, Store};
use crate::OffPolicy;
use nalgebra::DMatrix;
use rand::rngs::Xoshiro256PlusPlus;
use rand::RngExt;

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DqnConfig {
    pub hidden: Vec<usize>,
    pub lr: f64,
    pub gamma: f64,
    pub tau: f64,
    /// ε of ε-greedy exploration.
    pub epsilon: f64,
}

impl Default for DqnConfig {
    fn default() -> Self {
        DqnConfig { hidden: vec![256], lr: 1e-3, gamma: 0.98, tau: 0.05, epsilon: 0.2 }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Dqn {
    pub cfg: DqnConfig,
    pub q: Mlp,
    pub target: Mlp,
    pub opt: Adam,
}

fn argmax(v: &[f64]) -> usize {
    v.iter().enumerate().fold(0, |best, (i, x)| if *x > v[best] { i } else { best })
}

impl Dqn {
    pub fn new(obs_dim: usize, actions: usize, cfg: DqnConfig, rng: &mut Xoshiro256PlusPlus) -> Dqn {
        let sizes: Vec<usize> =
            std::iter::once(obs_dim).chain(cfg.hidden.iter().copied()).chain(std::iter::once(actions)).collect();
        let q = Mlp::new(
            &sizes,
            Activation::Relu,
            Activation::Identity,
            1.0 / (*sizes.iter().rev().nth(1).unwrap() as f64).sqrt(),
            rng,
        );
        Dqn { opt: Adam::new(q.params.len(), cfg.lr), target: q.clone(), q, cfg }
    }
}

impl OffPolicy for Dqn {
    fn act(&self, obs: &[f64], explore: bool, rng: &mut Xoshiro256PlusPlus) -> Vec<f64> {
        let n = self.q.outputs();
        let a = if explore && rng.random_bool(self.cfg.epsilon) {
            rng.random_range(0..n)
        } else {
            argmax(&self.q.forward_one(obs))
        };
        vec![a as f64]
    }

    fn update(&mut self, b: &Batch) -> f64 {
        let n = b.len() as f64;
        let q2 = self.target.forward(&b.next);
        let tape = self.q.forward_tape(&b.obs);
        let q = tape.output();
        let mut d = DMatrix::zeros(q.nrows(), b.len());
        let mut loss = 0.0;
        for j in 0..b.len() {
            let best = q2.column(j).max();
            let y = b.reward[j] + self.cfg.gamma * (1.0 - b.terminal[j]) * best;
            let a = b.action[(0, j)] as usize;
            let e = q[(a, j)] - y;
            loss += e * e / n;
            d[(a, j)] = 2.0 * e / n;
        }
        let mut g = vec![0.0; self.q.params.len()];
        self.q.backward(&tape, &d, &mut g);
        self.opt.step(&mut self.q.params, &g);
        soft_update(&mut self.target.params, &self.q.params, self.cfg.tau);
        loss
    }

    fn policy(&self) -> &Mlp {
        &self.q
    }
}

impl Persist for Dqn {
    fn save(&self, name: &str, s: &mut Store) {
        self.q.save(&format!("{name}.q"), s);
        self.target.save(&format!("{name}.target"), s);
        self.opt.save(&format!("{name}.opt"), s);
    }
    fn load(&mut self, name: &str, s: &Store) -> Result<(), String> {
        self.q.load(&format!("{name}.q"), s)?;
        self.target.load(&format!("{name}.target"), s)?;
        self.opt.load(&format!("{name}.opt"), s)
    }
}
