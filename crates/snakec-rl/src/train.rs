//! A training run on the navigation task, as `snakec train` and the Python package
//! drive it: built from a design's instance and a [`TrainConfig`], stepped an epoch
//! at a time, checkpointed to a [`Store`] and resumed from one bit for bit.

use crate::ber::Ber;
use crate::config::{Algo, TrainConfig};
use crate::ddpg::Ddpg;
use crate::her::Her;
use crate::nav::NavTask;
use crate::offpolicy::{EpochLog, Memory, OffPolicyRun};
use crate::ppo::Ppo;
use crate::replay::Replay;
use crate::store::{Persist, Store};
use crate::task::{GoalTask, Trial};
use rand::rngs::Xoshiro256PlusPlus;
use rand::SeedableRng;
use snakec_core::model::navigation::deflection;
use snakec_core::model::navigation::{NavEnv, NavSettings};
use snakec_core::model::Instance;
use std::f64::consts::PI;

pub enum Learner {
    OffPolicy(Box<OffPolicyRun<Ddpg>>),
    Ppo(Box<Ppo>),
}

pub struct Trainer {
    pub cfg: TrainConfig,
    pub task: NavTask,
    pub learner: Learner,
}

/// One epoch's line of the log: the learner's record and the trial's averages.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Record {
    pub log: EpochLog,
    /// Mean ΔL_t/ΔL₀ and mean Δθ_r,t over the trial's steps (Fig 4.6C–D).
    pub distance: f64,
    pub deflection: f64,
}

/// The trial's Table 4.1 averages, from its observations.
fn trial_metrics(trial: &Trial) -> (f64, f64) {
    let first = &trial.transitions[0].obs;
    let dl0 = first[0].hypot(first[1]).max(1e-12);
    let n = trial.transitions.len() as f64;
    let (mut dist, mut defl) = (0.0, 0.0);
    for t in &trial.transitions {
        dist += t.next[0].hypot(t.next[1]) / dl0 / n;
        defl += deflection(t.next[2] * PI) / n;
    }
    (dist, defl)
}

/// The simulator's settings for a training run.
pub fn nav_settings(cfg: &TrainConfig) -> Result<NavSettings, String> {
    Ok(NavSettings {
        elements: cfg.env.elements,
        steps_per_period: cfg.env.steps_per_period,
        target_radius: cfg.target_radius()?,
        time_limit: cfg.time_limit()?,
        ..NavSettings::default()
    })
}

impl Trainer {
    pub fn new(cfg: TrainConfig, inst: &Instance) -> Result<Trainer, String> {
        cfg.check()?;
        let env = NavEnv::from_instance(inst, nav_settings(&cfg)?)?;
        let mut task = NavTask::new(env, cfg.task, cfg.curriculum_epochs());
        task.fixed_target = cfg.fixed_target()?;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(cfg.seed);
        let (od, ad) = (task.obs_dim(), task.act_dim());
        let learner = if cfg.algo == Algo::Ppo {
            Learner::Ppo(Box::new(Ppo::new(od, ad, cfg.ppo.clone(), rng)))
        } else {
            let learner = Ddpg::new(od, ad, cfg.ddpg.clone(), &mut rng);
            let memory = match cfg.algo {
                Algo::Ber => Memory::Ber(Ber::new(od, ad, cfg.buffer, cfg.ber.sample, cfg.ber.backward)),
                Algo::Her => Memory::Her(Her::new(od, ad, cfg.buffer, cfg.her_k)),
                _ => Memory::Plain(Replay::new(od, ad, cfg.buffer)),
            };
            Learner::OffPolicy(Box::new(OffPolicyRun {
                learner,
                memory,
                rng,
                epoch: 0,
                batch: cfg.batch,
                updates_per_epoch: cfg.updates_per_epoch,
                warmup: cfg.warmup,
            }))
        };
        Ok(Trainer { cfg, task, learner })
    }

    /// Epochs done.
    pub fn epoch(&self) -> usize {
        match &self.learner {
            Learner::OffPolicy(r) => r.epoch,
            Learner::Ppo(p) => p.epoch,
        }
    }

    pub fn finished(&self) -> bool {
        self.epoch() >= self.cfg.epochs
    }

    pub fn run_epoch(&mut self) -> Record {
        let (log, trial) = match &mut self.learner {
            Learner::OffPolicy(r) => r.run_epoch(&mut self.task),
            Learner::Ppo(p) => {
                let (trial, loss) = p.run_epoch(&mut self.task);
                let log = EpochLog {
                    epoch: p.epoch,
                    ret: trial.ret,
                    success: trial.success,
                    steps: trial.steps(),
                    p_b: 0.0,
                    backward: false,
                    loss,
                };
                (log, trial)
            }
        };
        let (distance, deflection) = trial_metrics(&trial);
        Record { log, distance, deflection }
    }

    /// Everything a resumed run needs, with the config in the header.
    pub fn checkpoint(&self) -> Store {
        let mut s = Store::default();
        s.set("snakec.kind", "checkpoint");
        s.set("config", self.cfg.to_toml());
        match &self.learner {
            Learner::OffPolicy(r) => r.save("run", &mut s),
            Learner::Ppo(p) => p.save("run", &mut s),
        }
        s
    }

    /// A run continued from `checkpoint`; its config must be this one.
    pub fn resume(cfg: TrainConfig, inst: &Instance, checkpoint: &Store) -> Result<Trainer, String> {
        let saved = TrainConfig::from_toml(checkpoint.get("config")?)?;
        let same = TrainConfig { epochs: cfg.epochs, checkpoint_every: cfg.checkpoint_every, ..saved.clone() };
        if same != cfg {
            return Err("the checkpoint was made with other settings than the run's config.toml".into());
        }
        let mut t = Trainer::new(cfg, inst)?;
        match &mut t.learner {
            Learner::OffPolicy(r) => r.load("run", checkpoint)?,
            Learner::Ppo(p) => p.load("run", checkpoint)?,
        }
        Ok(t)
    }

    /// The acting network and how to use it: observations and actions as NumPy or
    /// PyTorch users need them (the header says the layout and scaling).
    pub fn policy(&self) -> Store {
        let mut s = Store::default();
        let (net, extra) = match &self.learner {
            Learner::OffPolicy(r) => (&r.learner.actor, None),
            Learner::Ppo(p) => (&p.policy, Some(&p.log_std)),
        };
        let act = match net.hidden {
            crate::nn::Activation::Relu => "relu",
            crate::nn::Activation::Tanh => "tanh",
            crate::nn::Activation::Identity => "identity",
        };
        for l in 0..net.sizes.len() - 1 {
            let (off, i, o) = net.layer(l);
            // Stored row-major (out × in) as PyTorch's Linear.weight; ours is column-major.
            let w: Vec<f64> =
                (0..o).flat_map(|r| (0..i).map(move |c| (r, c))).map(|(r, c)| net.params[off + c * o + r]).collect();
            s.put(&format!("layers.{l}.weight"), vec![o, i], &w);
            s.put_vec(&format!("layers.{l}.bias"), &net.params[off + i * o..off + i * o + o]);
        }
        if let Some(ls) = extra {
            s.put_vec("log_std", ls);
        }
        let bm = self.task.env.max_bias();
        s.set("snakec.kind", "policy");
        s.set("algo", self.cfg.algo.name());
        s.set("epoch", self.epoch());
        s.set("hidden_activation", act);
        s.set("output_activation", "tanh");
        s.set(
            "observation",
            "[dX m, dY m, dtheta/pi, b1(t-1)/b_m, b1(t-2)/b_m, b2(t-1)/b_m, b2(t-2)/b_m]: eq 4.12, target minus COM",
        );
        s.set("action", "[b_a1/b_m, b_a2/b_m, c]: eq 4.10; c >= 0 plays the design's wave, c < 0 the reversed one");
        s.set("max_bias_pa", bm);
        s
    }
}
