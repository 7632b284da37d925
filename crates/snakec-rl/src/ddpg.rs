//! DDPG (Lillicrap et al. 2016): a deterministic actor, a Q critic, target copies of
//! both by Polyak averaging, and Gaussian plus uniform exploration.

use crate::nn::{soft_update, Activation, Adam, Mlp};
use crate::replay::Batch;
use crate::store::{Persist, Store};
use crate::OffPolicy;
use nalgebra::DMatrix;
use rand::rngs::Xoshiro256PlusPlus;
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};

/// DDPG's settings; docs/rl.md gives the reason for each default.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DdpgConfig {
    pub hidden: Vec<usize>,
    pub actor_lr: f64,
    pub critic_lr: f64,
    pub gamma: f64,
    pub tau: f64,
    /// σ of the Gaussian exploration noise, in the actor's [−1, 1] units.
    pub noise: f64,
    /// Probability of a uniformly random action instead of the noisy policy.
    pub random_eps: f64,
    /// Penalty on the actor's squared outputs, which keeps tanh out of saturation.
    pub action_l2: f64,
}

impl Default for DdpgConfig {
    fn default() -> Self {
        DdpgConfig {
            hidden: vec![64, 64],
            actor_lr: 1e-3,
            critic_lr: 1e-3,
            gamma: 0.98,
            tau: 0.05,
            noise: 0.2,
            random_eps: 0.2,
            action_l2: 1.0,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Ddpg {
    pub cfg: DdpgConfig,
    pub actor: Mlp,
    pub critic: Mlp,
    pub actor_target: Mlp,
    pub critic_target: Mlp,
    pub actor_opt: Adam,
    pub critic_opt: Adam,
}

fn sizes(first: usize, hidden: &[usize], last: usize) -> Vec<usize> {
    std::iter::once(first).chain(hidden.iter().copied()).chain(std::iter::once(last)).collect()
}

/// [obs; action] stacked, one sample per column.
fn stack(obs: &DMatrix<f64>, action: &DMatrix<f64>) -> DMatrix<f64> {
    let mut x = DMatrix::zeros(obs.nrows() + action.nrows(), obs.ncols());
    x.rows_mut(0, obs.nrows()).copy_from(obs);
    x.rows_mut(obs.nrows(), action.nrows()).copy_from(action);
    x
}

impl Ddpg {
    pub fn new(obs_dim: usize, act_dim: usize, cfg: DdpgConfig, rng: &mut Xoshiro256PlusPlus) -> Ddpg {
        let actor = Mlp::new(&sizes(obs_dim, &cfg.hidden, act_dim), Activation::Relu, Activation::Tanh, 3e-3, rng);
        let critic =
            Mlp::new(&sizes(obs_dim + act_dim, &cfg.hidden, 1), Activation::Relu, Activation::Identity, 3e-3, rng);
        Ddpg {
            actor_opt: Adam::new(actor.params.len(), cfg.actor_lr),
            critic_opt: Adam::new(critic.params.len(), cfg.critic_lr),
            actor_target: actor.clone(),
            critic_target: critic.clone(),
            actor,
            critic,
            cfg,
        }
    }

    /// Q(s, a) for one observation and action.
    pub fn q(&self, obs: &[f64], action: &[f64]) -> f64 {
        let x: Vec<f64> = obs.iter().chain(action).copied().collect();
        self.critic.forward_one(&x)[0]
    }
}

impl Ddpg {
    /// The actor's loss: −mean Q(s, π(s)) plus the L2 penalty on its outputs.
    pub fn actor_loss(&self, obs: &DMatrix<f64>) -> f64 {
        let a = self.actor.forward(obs);
        let q = self.critic.forward(&stack(obs, &a));
        let n = obs.ncols() as f64;
        -q.sum() / n + self.cfg.action_l2 * a.map(|v| v * v).sum() / n
    }

    /// ∂(actor loss)/∂(actor parameters), through the critic's input gradient.
    pub fn actor_gradient(&self, obs: &DMatrix<f64>) -> Vec<f64> {
        let n = obs.ncols() as f64;
        let ta = self.actor.forward_tape(obs);
        let a = ta.output();
        let tq = self.critic.forward_tape(&stack(obs, a));
        let dq = DMatrix::from_element(1, obs.ncols(), -1.0 / n);
        let mut unused = vec![0.0; self.critic.params.len()];
        let dx = self.critic.backward(&tq, &dq, &mut unused);
        let da = dx.rows(obs.nrows(), a.nrows()) + a * (2.0 * self.cfg.action_l2 / n);
        let mut ga = vec![0.0; self.actor.params.len()];
        self.actor.backward(&ta, &da, &mut ga);
        ga
    }
}

impl OffPolicy for Ddpg {
    fn act(&self, obs: &[f64], explore: bool, rng: &mut Xoshiro256PlusPlus) -> Vec<f64> {
        let n = self.actor.outputs();
        if explore && rng.random_bool(self.cfg.random_eps) {
            return (0..n).map(|_| rng.random_range(-1.0..=1.0)).collect();
        }
        let mut a = self.actor.forward_one(obs);
        if explore {
            for v in &mut a {
                let z: f64 = StandardNormal.sample(rng);
                *v = (*v + self.cfg.noise * z).clamp(-1.0, 1.0);
            }
        }
        a
    }

    fn update(&mut self, b: &Batch) -> f64 {
        let n = b.len() as f64;
        // The critic regresses on y = r + γ(1 − terminal)·Q′(s′, π′(s′)).
        let a2 = self.actor_target.forward(&b.next);
        let q2 = self.critic_target.forward(&stack(&b.next, &a2));
        let tape = self.critic.forward_tape(&stack(&b.obs, &b.action));
        let q = tape.output();
        let mut d = DMatrix::zeros(1, b.len());
        let mut loss = 0.0;
        for j in 0..b.len() {
            let y = b.reward[j] + self.cfg.gamma * (1.0 - b.terminal[j]) * q2[(0, j)];
            let e = q[(0, j)] - y;
            loss += e * e / n;
            d[(0, j)] = 2.0 * e / n;
        }
        let mut g = vec![0.0; self.critic.params.len()];
        self.critic.backward(&tape, &d, &mut g);
        self.critic_opt.step(&mut self.critic.params, &g);

        let ga = self.actor_gradient(&b.obs);
        self.actor_opt.step(&mut self.actor.params, &ga);

        soft_update(&mut self.actor_target.params, &self.actor.params, self.cfg.tau);
        soft_update(&mut self.critic_target.params, &self.critic.params, self.cfg.tau);
        loss
    }

    fn policy(&self) -> &Mlp {
        &self.actor
    }
}

impl Persist for Ddpg {
    fn save(&self, name: &str, s: &mut Store) {
        self.actor.save(&format!("{name}.actor"), s);
        self.critic.save(&format!("{name}.critic"), s);
        self.actor_target.save(&format!("{name}.actor_target"), s);
        self.critic_target.save(&format!("{name}.critic_target"), s);
        self.actor_opt.save(&format!("{name}.actor_opt"), s);
        self.critic_opt.save(&format!("{name}.critic_opt"), s);
    }
    fn load(&mut self, name: &str, s: &Store) -> Result<(), String> {
        self.actor.load(&format!("{name}.actor"), s)?;
        self.critic.load(&format!("{name}.critic"), s)?;
        self.actor_target.load(&format!("{name}.actor_target"), s)?;
        self.critic_target.load(&format!("{name}.critic_target"), s)?;
        self.actor_opt.load(&format!("{name}.actor_opt"), s)?;
        self.critic_opt.load(&format!("{name}.critic_opt"), s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn the_actor_gradient_matches_finite_differences() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
        let cfg = DdpgConfig { hidden: vec![6, 5], ..DdpgConfig::default() };
        let mut d = Ddpg::new(4, 3, cfg, &mut rng);
        // Larger last layers than the near-zero start, so the test sees real curvature.
        for p in d.actor.params.iter_mut().chain(d.critic.params.iter_mut()) {
            *p += rng.random_range(-0.3..0.3);
        }
        let obs = DMatrix::from_fn(4, 5, |_, _| rng.random_range(-1.0..1.0));
        let g = d.actor_gradient(&obs);
        let h = 1e-6;
        for (i, gi) in g.iter().enumerate() {
            let (mut up, mut down) = (d.clone(), d.clone());
            up.actor.params[i] += h;
            down.actor.params[i] -= h;
            let fd = (up.actor_loss(&obs) - down.actor_loss(&obs)) / (2.0 * h);
            assert!((fd - gi).abs() < 1e-7 * (1.0 + fd.abs()), "parameter {i}: {fd} vs {gi}");
        }
    }
}
