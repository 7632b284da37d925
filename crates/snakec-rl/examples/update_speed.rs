//! Time of one DDPG update (batch 256, 64-64 actor and critic, the navigation task's
//! 7 observations and 3 actions): the learner's own cost, without the environment.
//! bench/sb3_ddpg.py measures the whole training loop against Stable-Baselines3.
//!
//! usage: cargo run --release -p snakec-rl --example update_speed [-- UPDATES]
use nalgebra::DMatrix;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

use snakec_rl::ddpg::{Ddpg, DdpgConfig};
use snakec_rl::replay::Batch;
use snakec_rl::OffPolicy;
use std::time::Instant;

fn main() {
    let updates: usize = std::env::args().nth(1).map_or(500, |a| a.parse().expect("a count"));
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let mut ddpg = Ddpg::new(7, 3, DdpgConfig::default(), &mut rng);
    let n = 256;
    let mut m = |rows| DMatrix::from_fn(rows, n, |_, _| rng.random_range(-1.0..1.0));
    let (obs, action, next) = (m(7), m(3), m(7));
    let batch = Batch { obs, action, reward: vec![-0.5; n], next, terminal: vec![0.0; n] };
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t0 = Instant::now();
        for _ in 0..updates {
            ddpg.update(&batch);
        }
        best = best.min(t0.elapsed().as_secs_f64() / updates as f64);
    }
    println!("one DDPG update (batch {n}, 64-64): {:.3} ms (best of 5 × {updates})", 1e3 * best);
}
