//! A saved policy (`policy.safetensors`) as a controller of the navigation task: read
//! back from its PyTorch-layout tensors, and played greedily by the Table 4.1 protocol
//! like the planner or random actions.

use crate::nn::{Activation, Mlp};
use crate::store::Store;
use snakec_core::model::evaluation::Controller;
use snakec_core::model::navigation::{Action, NavEnv};
use std::f64::consts::PI;

#[derive(Clone, Debug, PartialEq)]
pub struct Policy {
    pub net: Mlp,
    /// The algorithm that trained it (BER, DDPG, ...).
    pub algo: String,
    /// b_m it was trained with, Pa.
    pub max_bias: f64,
}

fn activation(name: &str) -> Result<Activation, String> {
    match name {
        "relu" => Ok(Activation::Relu),
        "tanh" => Ok(Activation::Tanh),
        "identity" => Ok(Activation::Identity),
        other => Err(format!("unknown activation `{other}` in the policy's header")),
    }
}

impl Policy {
    pub fn from_store(s: &Store) -> Result<Policy, String> {
        if s.get("snakec.kind")? != "policy" {
            return Err("this safetensors file is not a snakec policy".into());
        }
        let mut sizes = Vec::new();
        let mut params = Vec::new();
        for l in 0.. {
            let Some((shape, w)) = s.tensors.get(&format!("layers.{l}.weight")) else { break };
            let [o, i] = shape[..] else { return Err(format!("layers.{l}.weight is not a matrix")) };
            if sizes.is_empty() {
                sizes.push(i);
            } else if sizes.last() != Some(&i) {
                return Err(format!(
                    "layers.{l}.weight takes {i} inputs after a layer of {}",
                    sizes.last().unwrap_or(&0)
                ));
            }
            sizes.push(o);
            // Row-major (out × in) in the file; column-major in the network.
            params.extend((0..i).flat_map(|c| (0..o).map(move |r| w[r * i + c])));
            let b = s.tensor(&format!("layers.{l}.bias"))?;
            if b.len() != o {
                return Err(format!("layers.{l}.bias has {} values for {o} outputs", b.len()));
            }
            params.extend_from_slice(b);
        }
        if sizes.len() < 2 {
            return Err("the policy file holds no layers".into());
        }
        let net = Mlp {
            sizes,
            hidden: activation(s.get("hidden_activation")?)?,
            output: activation(s.get("output_activation")?)?,
            params,
        };
        Ok(Policy { net, algo: s.get("algo")?.to_string(), max_bias: s.parse("max_bias_pa")? })
    }

    /// The learner-space action for an eq 4.12 state as the environment gives it.
    pub fn act_on(&self, state: &[f64; 7]) -> Vec<f64> {
        let bm = self.max_bias;
        let obs = [state[0], state[1], state[2] / PI, state[3] / bm, state[4] / bm, state[5] / bm, state[6] / bm];
        self.net.forward_one(&obs)
    }
}

impl Controller for Policy {
    fn begin(&mut self, _seed: u64) {}

    fn act(&mut self, plant: &NavEnv) -> Action {
        let a = self.act_on(&plant.observe());
        let bm = plant.max_bias();
        Action { b1: a[0].clamp(-1.0, 1.0) * bm, b2: a[1].clamp(-1.0, 1.0) * bm, c: a[2] }
    }
}
