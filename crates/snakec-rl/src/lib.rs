//! Chapter 4's learners: DDPG, DDPG+HER, DDPG+BER, PPO, and DQN with and without BER
//! for the bit-flip game, on small hand-written networks, seeded and deterministic.
//!
//! - `nn`: the networks and Adam; `replay`: the buffer; `store`: safetensors files.
//! - `task`: goal-conditioned environments and the relabelling rules (Alg. 1's ⊙);
//!   `nav` (the design's robot, §4.2.2) and `bitflip` (§4.1.2.1) implement them.
//! - `ber` and `her`: replay components, each written once for any off-policy learner.
//! - `ddpg`, `dqn`: the off-policy learners; `offpolicy`: their epoch loop; `ppo`.
//! - `config`: the training config; `train`: a navigation run, checkpointed.

pub mod ber;
pub mod bitflip;
pub mod config;
pub mod ddpg;
pub mod dqn;
pub mod her;
pub mod nav;
pub mod nn;
pub mod offpolicy;
pub mod policy;
pub mod ppo;
pub mod replay;
pub mod store;
pub mod task;
pub mod train;

use rand::rngs::Xoshiro256PlusPlus;

/// An off-policy learner, as the epoch loop drives it.
pub trait OffPolicy {
    /// The action for an observation; `explore` adds the learner's exploration.
    fn act(&self, obs: &[f64], explore: bool, rng: &mut Xoshiro256PlusPlus) -> Vec<f64>;
    /// One optimisation step on a mini-batch; returns the critic's loss.
    fn update(&mut self, batch: &replay::Batch) -> f64;
    /// The network that acts (DDPG's actor, DQN's Q network).
    fn policy(&self) -> &nn::Mlp;
}
