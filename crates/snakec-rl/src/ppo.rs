//! PPO (Schulman et al. 2017), clipped surrogate: a Gaussian policy (tanh mean, one
//! learned log σ per action), a value network, GAE(λ), and several passes of
//! mini-batches over each rollout. An epoch is one trial, as for the off-policy
//! learners; the update runs whenever the rollout holds enough steps.

use crate::nn::{Activation, Adam, Mlp};
use crate::store::{Persist, Store};
use crate::task::{play, GoalEnv, Trial};
use nalgebra::DMatrix;
use rand::rngs::Xoshiro256PlusPlus;
use rand::seq::SliceRandom;
use rand_distr::{Distribution, StandardNormal};

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    pub hidden: Vec<usize>,
    pub lr: f64,
    pub gamma: f64,
    pub lambda: f64,
    pub clip: f64,
    /// Steps collected before each update.
    pub rollout_steps: usize,
    /// Passes over the rollout per update.
    pub passes: usize,
    pub minibatch: usize,
    pub init_log_std: f64,
}

impl Default for PpoConfig {
    fn default() -> Self {
        PpoConfig {
            hidden: vec![64, 64],
            lr: 3e-4,
            gamma: 0.98,
            lambda: 0.95,
            clip: 0.2,
            rollout_steps: 2048,
            passes: 10,
            minibatch: 64,
            init_log_std: -0.5,
        }
    }
}

#[derive(Clone, Debug, Default, PartialEq)]
struct Rollout {
    obs: Vec<f64>,
    act: Vec<f64>,
    logp: Vec<f64>,
    value: Vec<f64>,
    reward: Vec<f64>,
    /// The value to bootstrap from after each step: 0 at a terminal step, V(s′) at a
    /// trial's truncation, NaN inside a trial (use the next step's value).
    tail: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Ppo {
    pub cfg: PpoConfig,
    pub policy: Mlp,
    pub log_std: Vec<f64>,
    pub value: Mlp,
    pub policy_opt: Adam,
    pub std_opt: Adam,
    pub value_opt: Adam,
    pub rng: Xoshiro256PlusPlus,
    pub epoch: usize,
    rollout: Rollout,
}

fn sizes(a: usize, hidden: &[usize], b: usize) -> Vec<usize> {
    std::iter::once(a).chain(hidden.iter().copied()).chain(std::iter::once(b)).collect()
}

const LN_2PI: f64 = 1.837_877_066_409_345_5;

impl Ppo {
    pub fn new(obs_dim: usize, act_dim: usize, cfg: PpoConfig, mut rng: Xoshiro256PlusPlus) -> Ppo {
        let policy =
            Mlp::new(&sizes(obs_dim, &cfg.hidden, act_dim), Activation::Tanh, Activation::Tanh, 1e-2, &mut rng);
        let value = Mlp::new(&sizes(obs_dim, &cfg.hidden, 1), Activation::Tanh, Activation::Identity, 1.0, &mut rng);
        Ppo {
            policy_opt: Adam::new(policy.params.len(), cfg.lr),
            std_opt: Adam::new(act_dim, cfg.lr),
            value_opt: Adam::new(value.params.len(), cfg.lr),
            log_std: vec![cfg.init_log_std; act_dim],
            policy,
            value,
            cfg,
            rng,
            epoch: 0,
            rollout: Rollout::default(),
        }
    }

    fn log_prob(&self, mu: &[f64], a: &[f64]) -> f64 {
        mu.iter()
            .zip(a)
            .zip(&self.log_std)
            .map(|((m, a), ls)| -0.5 * ((a - m) / ls.exp()).powi(2) - ls - 0.5 * LN_2PI)
            .sum()
    }

    /// The mean action (explore = false) or a sample of the policy.
    pub fn act(&self, obs: &[f64], explore: bool, rng: &mut Xoshiro256PlusPlus) -> Vec<f64> {
        let mu = self.policy.forward_one(obs);
        if !explore {
            return mu;
        }
        mu.iter()
            .zip(&self.log_std)
            .map(|(m, ls)| {
                let z: f64 = StandardNormal.sample(rng);
                m + ls.exp() * z
            })
            .collect()
    }

    /// One epoch: a trial with the stochastic policy, and an update if the rollout is full.
    pub fn run_epoch<E: GoalEnv + ?Sized>(&mut self, env: &mut E) -> (Trial, f64) {
        self.epoch += 1;
        let setup = env.sample_setup(self.epoch, &mut self.rng);
        let mut rng = self.rng.clone();
        let trial = play(env, &setup, &mut |o| self.act(o, true, &mut rng));
        self.rng = rng;
        for (i, t) in trial.transitions.iter().enumerate() {
            let mu = self.policy.forward_one(&t.obs);
            self.rollout.obs.extend_from_slice(&t.obs);
            self.rollout.act.extend_from_slice(&t.action);
            self.rollout.logp.push(self.log_prob(&mu, &t.action));
            self.rollout.value.push(self.value.forward_one(&t.obs)[0]);
            self.rollout.reward.push(t.reward);
            let last = i + 1 == trial.transitions.len();
            self.rollout.tail.push(match (t.terminal, last) {
                (true, _) => 0.0,
                (false, true) => self.value.forward_one(&t.next)[0],
                _ => f64::NAN,
            });
        }
        let loss = if self.rollout.reward.len() >= self.cfg.rollout_steps { self.update() } else { 0.0 };
        (trial, loss)
    }

    /// GAE(λ) advantages and the value targets.
    fn advantages(&self) -> (Vec<f64>, Vec<f64>) {
        let r = &self.rollout;
        let n = r.reward.len();
        let (mut adv, mut ret) = (vec![0.0; n], vec![0.0; n]);
        let mut next_adv = 0.0;
        for i in (0..n).rev() {
            let (next_v, carry) = if r.tail[i].is_nan() { (r.value[i + 1], next_adv) } else { (r.tail[i], 0.0) };
            let delta = r.reward[i] + self.cfg.gamma * next_v - r.value[i];
            adv[i] = delta + self.cfg.gamma * self.cfg.lambda * carry;
            ret[i] = adv[i] + r.value[i];
            next_adv = adv[i];
        }
        (adv, ret)
    }

    /// The clipped surrogate loss of a mini-batch: −mean min(ρA, clip(ρ)A), ρ = π/π_old.
    pub fn surrogate(&self, obs: &DMatrix<f64>, act: &[&[f64]], old_logp: &[f64], adv: &[f64]) -> f64 {
        let mu = self.policy.forward(obs);
        let (lo, hi) = (1.0 - self.cfg.clip, 1.0 + self.cfg.clip);
        let m = act.len() as f64;
        (0..act.len())
            .map(|c| {
                let mu_c: Vec<f64> = mu.column(c).iter().copied().collect();
                let ratio = (self.log_prob(&mu_c, act[c]) - old_logp[c]).exp();
                -(ratio * adv[c]).min(ratio.clamp(lo, hi) * adv[c]) / m
            })
            .sum()
    }

    /// ∂(surrogate)/∂(policy parameters) and ∂/∂(log σ), through log π.
    pub fn surrogate_gradient(
        &self,
        obs: &DMatrix<f64>,
        act: &[&[f64]],
        old_logp: &[f64],
        adv: &[f64],
    ) -> (Vec<f64>, Vec<f64>) {
        let (m, ad) = (act.len() as f64, self.policy.outputs());
        let tape = self.policy.forward_tape(obs);
        let mu = tape.output();
        let mut dmu = DMatrix::zeros(ad, act.len());
        let mut dls = vec![0.0; ad];
        for c in 0..act.len() {
            let a = act[c];
            let mu_c: Vec<f64> = mu.column(c).iter().copied().collect();
            let ratio = (self.log_prob(&mu_c, a) - old_logp[c]).exp();
            // The min picks the unclipped term unless clipping binds on its side.
            let active = if adv[c] >= 0.0 { ratio < 1.0 + self.cfg.clip } else { ratio > 1.0 - self.cfg.clip };
            if active {
                let g = -adv[c] * ratio / m;
                for k in 0..ad {
                    let s2 = (2.0 * self.log_std[k]).exp();
                    dmu[(k, c)] = g * (a[k] - mu_c[k]) / s2;
                    dls[k] += g * ((a[k] - mu_c[k]).powi(2) / s2 - 1.0);
                }
            }
        }
        let mut gp = vec![0.0; self.policy.params.len()];
        self.policy.backward(&tape, &dmu, &mut gp);
        (gp, dls)
    }

    fn update(&mut self) -> f64 {
        let (adv, ret) = self.advantages();
        let n = adv.len();
        let mean = adv.iter().sum::<f64>() / n as f64;
        let sd = (adv.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / n as f64).sqrt().max(1e-8);
        let adv: Vec<f64> = adv.iter().map(|a| (a - mean) / sd).collect();
        let (od, ad) = (self.policy.inputs(), self.policy.outputs());
        let mut idx: Vec<usize> = (0..n).collect();
        let mut vloss = 0.0;
        for _ in 0..self.cfg.passes {
            idx.shuffle(&mut self.rng);
            for chunk in idx.chunks(self.cfg.minibatch) {
                let m = chunk.len() as f64;
                let obs = DMatrix::from_fn(od, chunk.len(), |r, c| self.rollout.obs[chunk[c] * od + r]);
                let act: Vec<&[f64]> = chunk.iter().map(|&i| &self.rollout.act[i * ad..(i + 1) * ad]).collect();
                let old: Vec<f64> = chunk.iter().map(|&i| self.rollout.logp[i]).collect();
                let a: Vec<f64> = chunk.iter().map(|&i| adv[i]).collect();
                let (gp, dls) = self.surrogate_gradient(&obs, &act, &old, &a);
                self.policy_opt.step(&mut self.policy.params, &gp);
                self.std_opt.step(&mut self.log_std, &dls);
                // The value: squared error to the GAE returns.
                let tv = self.value.forward_tape(&obs);
                let mut dv = DMatrix::zeros(1, chunk.len());
                for (c, &i) in chunk.iter().enumerate() {
                    let e = tv.output()[(0, c)] - ret[i];
                    vloss += e * e / n as f64;
                    dv[(0, c)] = 2.0 * e / m;
                }
                let mut gv = vec![0.0; self.value.params.len()];
                self.value.backward(&tv, &dv, &mut gv);
                self.value_opt.step(&mut self.value.params, &gv);
            }
        }
        self.rollout = Rollout::default();
        vloss / self.cfg.passes as f64
    }
}

impl Persist for Ppo {
    fn save(&self, name: &str, s: &mut Store) {
        self.policy.save(&format!("{name}.policy"), s);
        s.put_vec(&format!("{name}.log_std"), &self.log_std);
        self.value.save(&format!("{name}.value"), s);
        self.policy_opt.save(&format!("{name}.policy_opt"), s);
        self.std_opt.save(&format!("{name}.std_opt"), s);
        self.value_opt.save(&format!("{name}.value_opt"), s);
        self.rng.save(&format!("{name}.rng"), s);
        s.set(&format!("{name}.epoch"), self.epoch);
        let r = &self.rollout;
        for (k, v) in [
            ("obs", &r.obs),
            ("act", &r.act),
            ("logp", &r.logp),
            ("value", &r.value),
            ("reward", &r.reward),
            ("tail", &r.tail),
        ] {
            s.put_vec(&format!("{name}.rollout.{k}"), v);
        }
    }
    fn load(&mut self, name: &str, s: &Store) -> Result<(), String> {
        self.policy.load(&format!("{name}.policy"), s)?;
        let n = self.log_std.len();
        s.read_into(&format!("{name}.log_std"), &mut self.log_std, n)?;
        self.value.load(&format!("{name}.value"), s)?;
        self.policy_opt.load(&format!("{name}.policy_opt"), s)?;
        self.std_opt.load(&format!("{name}.std_opt"), s)?;
        self.value_opt.load(&format!("{name}.value_opt"), s)?;
        self.rng.load(&format!("{name}.rng"), s)?;
        self.epoch = s.parse(&format!("{name}.epoch"))?;
        let r = &mut self.rollout;
        for (k, v) in [
            ("obs", &mut r.obs),
            ("act", &mut r.act),
            ("logp", &mut r.logp),
            ("value", &mut r.value),
            ("reward", &mut r.reward),
            ("tail", &mut r.tail),
        ] {
            let len = s.tensor(&format!("{name}.rollout.{k}"))?.len();
            s.read_into(&format!("{name}.rollout.{k}"), v, len)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn log_prob_is_the_gaussian_density() {
        let p = Ppo::new(
            2,
            2,
            PpoConfig { init_log_std: 0.3f64.ln(), ..PpoConfig::default() },
            Xoshiro256PlusPlus::seed_from_u64(0),
        );
        let (mu, a) = ([0.1, -0.2], [0.4, 0.0]);
        let pdf =
            |m: f64, x: f64| (-(x - m) * (x - m) / (2.0 * 0.09)).exp() / (0.3 * (2.0 * std::f64::consts::PI).sqrt());
        let want = (pdf(mu[0], a[0]) * pdf(mu[1], a[1])).ln();
        assert!((p.log_prob(&mu, &a) - want).abs() < 1e-12);
    }

    #[test]
    fn the_surrogate_gradient_matches_finite_differences() {
        use rand::RngExt;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let cfg = PpoConfig { hidden: vec![5], init_log_std: -0.3, ..PpoConfig::default() };
        let mut p = Ppo::new(4, 2, cfg, Xoshiro256PlusPlus::seed_from_u64(1));
        for v in p.policy.params.iter_mut() {
            *v += rng.random_range(-0.5..0.5);
        }
        let obs = DMatrix::from_fn(4, 6, |_, _| rng.random_range(-1.0..1.0));
        let acts: Vec<Vec<f64>> =
            (0..6).map(|_| vec![rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)]).collect();
        let act: Vec<&[f64]> = acts.iter().map(Vec::as_slice).collect();
        // Old log-probabilities near the current ones, so that some ratios clip and some do not.
        let mu = p.policy.forward(&obs);
        let old: Vec<f64> = (0..6)
            .map(|c| {
                p.log_prob(&mu.column(c).iter().copied().collect::<Vec<_>>(), act[c])
                    + [-0.5, 0.05, 0.4, -0.02, 0.3, -0.3][c]
            })
            .collect();
        let adv = [1.0, -0.7, 0.4, 2.0, -1.5, 0.3];
        let (gp, gs) = p.surrogate_gradient(&obs, &act, &old, &adv);
        let h = 1e-6;
        for (i, g) in gp.iter().enumerate() {
            let (mut up, mut down) = (p.clone(), p.clone());
            up.policy.params[i] += h;
            down.policy.params[i] -= h;
            let fd = (up.surrogate(&obs, &act, &old, &adv) - down.surrogate(&obs, &act, &old, &adv)) / (2.0 * h);
            assert!((fd - g).abs() < 1e-6 * (1.0 + fd.abs()), "parameter {i}: {fd} vs {g}");
        }
        for (k, g) in gs.iter().enumerate() {
            let (mut up, mut down) = (p.clone(), p.clone());
            up.log_std[k] += h;
            down.log_std[k] -= h;
            let fd = (up.surrogate(&obs, &act, &old, &adv) - down.surrogate(&obs, &act, &old, &adv)) / (2.0 * h);
            assert!((fd - g).abs() < 1e-6 * (1.0 + fd.abs()), "log σ {k}: {fd} vs {g}");
        }
    }

    #[test]
    fn gae_with_lambda_one_is_the_discounted_return() {
        // λ = 1: advantage + value = Σ γ^k r, bootstrapped at the truncation.
        let mut p = Ppo::new(
            1,
            1,
            PpoConfig { lambda: 1.0, gamma: 0.9, ..PpoConfig::default() },
            Xoshiro256PlusPlus::seed_from_u64(0),
        );
        p.rollout = Rollout {
            obs: vec![0.0; 3],
            act: vec![0.0; 3],
            logp: vec![0.0; 3],
            value: vec![5.0, -1.0, 2.0],
            reward: vec![1.0, 2.0, 3.0],
            tail: vec![f64::NAN, f64::NAN, 10.0],
        };
        let (_, ret) = p.advantages();
        let want0 = 1.0 + 0.9 * 2.0 + 0.81 * 3.0 + 0.729 * 10.0;
        assert!((ret[0] - want0).abs() < 1e-12, "{ret:?}");
        assert!((ret[2] - (3.0 + 9.0)).abs() < 1e-12);
    }
}
