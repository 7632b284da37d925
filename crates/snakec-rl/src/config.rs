//! The training config: every choice the dissertation leaves open, as fields with
//! defaults (docs/rl.md gives the reason for each). Read from TOML; quantities carry
//! units ("150 s", "0.5 m") and are stored in SI.

use crate::ber::Schedule;
use crate::ddpg::DdpgConfig;
use crate::nav::Targets;
use crate::ppo::PpoConfig;
use serde::{Deserialize, Serialize};
use snakec_core::design::units::{parse_quantity, Dim};

/// Which learner trains.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Algo {
    Ddpg,
    Her,
    Ber,
    Ppo,
}

impl Algo {
    pub fn name(self) -> &'static str {
        match self {
            Algo::Ddpg => "DDPG",
            Algo::Her => "HER",
            Algo::Ber => "BER",
            Algo::Ppo => "PPO",
        }
    }
}

/// A quantity written with its unit, kept as written and read in SI.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Qty(pub String);

impl Qty {
    pub fn si(&self, dim: Dim, field: &str) -> Result<f64, String> {
        let q = parse_quantity(&self.0).map_err(|e| format!("`{field}` = \"{}\": {e:?}", self.0))?;
        if q.dim != dim {
            return Err(format!(
                "`{field}` = \"{}\" should be {}, with a unit such as {}",
                self.0,
                dim.describe(),
                dim.example_unit()
            ));
        }
        Ok(q.si)
    }
}

/// The task's settings (§4.2.2–4.2.3 unless the resolution is coarsened).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// Body elements of the simulator.
    pub elements: usize,
    /// Simulator steps per drive period.
    pub steps_per_period: usize,
    pub time_limit: Qty,
    pub target_radius: Qty,
    /// The fixed task's target (x, y).
    pub fixed_target: [Qty; 2],
    /// Epochs until the curriculum opens the whole half ring (0: the run's epochs).
    pub curriculum_epochs: usize,
}

impl Default for EnvConfig {
    fn default() -> Self {
        EnvConfig {
            elements: 125,
            steps_per_period: 100,
            time_limit: Qty("150 s".into()),
            target_radius: Qty("0.03 m".into()),
            fixed_target: [Qty("0 m".into()), Qty("0.5 m".into())],
            curriculum_epochs: 0,
        }
    }
}

/// BER's two probabilities over epochs (§4.2.3.1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BerConfig {
    /// P_t,b: the share of each batch drawn from R_b.
    pub sample: Schedule,
    /// P_b: the probability of a backward trial.
    pub backward: Schedule,
}

impl Default for BerConfig {
    fn default() -> Self {
        let s = Schedule { p0: 0.5, decay: 0.002, until: 2500 };
        BerConfig { sample: s, backward: s }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    pub algo: Algo,
    pub task: Targets,
    pub epochs: usize,
    pub seed: u64,
    /// Off-policy: mini-batch size and optimisation steps per epoch (Alg. 1's N).
    pub batch: usize,
    pub updates_per_epoch: usize,
    /// Replay capacity, transitions (each buffer).
    pub buffer: usize,
    /// Transitions stored before the first update.
    pub warmup: usize,
    /// HER's relabelled copies per transition (future strategy).
    pub her_k: usize,
    /// Epochs between checkpoints.
    pub checkpoint_every: usize,
    pub env: EnvConfig,
    pub ber: BerConfig,
    pub ddpg: DdpgConfig,
    pub ppo: PpoConfig,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            algo: Algo::Ber,
            task: Targets::Fixed,
            epochs: 10_000,
            seed: 0,
            batch: 256,
            updates_per_epoch: 40,
            buffer: 1_000_000,
            warmup: 256,
            her_k: 4,
            checkpoint_every: 50,
            env: EnvConfig::default(),
            ber: BerConfig::default(),
            ddpg: DdpgConfig::default(),
            ppo: PpoConfig::default(),
        }
    }
}

/// Settings given beside a config (the CLI's flags, the Python keywords), which
/// replace the config's.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Flags {
    pub algo: Option<Algo>,
    pub task: Option<Targets>,
    pub epochs: Option<usize>,
    pub seed: Option<u64>,
    pub checkpoint_every: Option<usize>,
    pub elements: Option<usize>,
    pub steps_per_period: Option<usize>,
}

impl Flags {
    pub fn apply(&self, cfg: &mut TrainConfig) {
        cfg.algo = self.algo.unwrap_or(cfg.algo);
        cfg.task = self.task.unwrap_or(cfg.task);
        cfg.epochs = self.epochs.unwrap_or(cfg.epochs);
        cfg.seed = self.seed.unwrap_or(cfg.seed);
        cfg.checkpoint_every = self.checkpoint_every.unwrap_or(cfg.checkpoint_every);
        cfg.env.elements = self.elements.unwrap_or(cfg.env.elements);
        cfg.env.steps_per_period = self.steps_per_period.unwrap_or(cfg.env.steps_per_period);
    }

    /// A resumed run continues as configured: only its length and checkpoint interval
    /// may change.
    pub fn apply_to_resumed(&self, cfg: &mut TrainConfig) -> Result<(), String> {
        let before = cfg.clone();
        self.apply(cfg);
        let kept = TrainConfig { epochs: before.epochs, checkpoint_every: before.checkpoint_every, ..cfg.clone() };
        if kept != before {
            return Err(
                "a resumed run continues as configured: only the epochs and the checkpoint interval may change".into(),
            );
        }
        cfg.check()
    }
}

impl Algo {
    pub fn from_name(name: &str) -> Result<Algo, String> {
        match name {
            "ber" => Ok(Algo::Ber),
            "ddpg" => Ok(Algo::Ddpg),
            "her" => Ok(Algo::Her),
            "ppo" => Ok(Algo::Ppo),
            other => Err(format!("algo {other:?} is not one of ber, ddpg, her, ppo")),
        }
    }
}

impl Targets {
    pub fn from_name(name: &str) -> Result<Targets, String> {
        match name {
            "fixed" => Ok(Targets::Fixed),
            "random" => Ok(Targets::Random),
            other => Err(format!("task {other:?} is not fixed or random")),
        }
    }
}

impl TrainConfig {
    pub fn from_toml(text: &str) -> Result<TrainConfig, String> {
        let cfg: TrainConfig = toml::from_str(text).map_err(|e| e.to_string())?;
        cfg.check()?;
        Ok(cfg)
    }

    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("the config serialises")
    }

    /// Refuses settings no run can use, naming the field.
    pub fn check(&self) -> Result<(), String> {
        let positive = [
            ("epochs", self.epochs),
            ("batch", self.batch),
            ("buffer", self.buffer),
            ("checkpoint_every", self.checkpoint_every),
            ("env.elements", self.env.elements),
            ("env.steps_per_period", self.env.steps_per_period),
        ];
        for (name, v) in positive {
            if v == 0 {
                return Err(format!("`{name}` must be at least 1"));
            }
        }
        self.time_limit()?;
        self.target_radius()?;
        self.fixed_target()?;
        for (name, p) in [("ber.sample.p0", self.ber.sample.p0), ("ber.backward.p0", self.ber.backward.p0)] {
            if !(0.0..=1.0).contains(&p) {
                return Err(format!("`{name}` = {p} is a probability, in [0, 1]"));
            }
        }
        Ok(())
    }

    pub fn time_limit(&self) -> Result<f64, String> {
        self.env.time_limit.si(Dim::TIME, "env.time_limit")
    }

    pub fn target_radius(&self) -> Result<f64, String> {
        self.env.target_radius.si(Dim::LENGTH, "env.target_radius")
    }

    pub fn fixed_target(&self) -> Result<[f64; 2], String> {
        Ok([
            self.env.fixed_target[0].si(Dim::LENGTH, "env.fixed_target[0]")?,
            self.env.fixed_target[1].si(Dim::LENGTH, "env.fixed_target[1]")?,
        ])
    }

    pub fn curriculum_epochs(&self) -> usize {
        if self.env.curriculum_epochs == 0 {
            self.epochs
        } else {
            self.env.curriculum_epochs
        }
    }
}
