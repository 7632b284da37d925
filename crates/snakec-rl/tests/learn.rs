//! A short DDPG+BER run on the fixed target (0, 0.5 m) learns: its greedy policy earns
//! more than uniformly random actions on the same task. Coarse simulator and a short
//! time limit, so it runs in CI; the reproduction runs are in docs/rl.md.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use snakec_rl::config::{Algo, EnvConfig, Qty, TrainConfig};
use snakec_rl::nav::Targets;
use snakec_rl::task::{play, Setup};
use snakec_rl::train::{Learner, Trainer};

mod common;
use common::instance;

#[test]
fn ber_improves_the_return_over_random_actions() {
    for seed in [1, 2] {
        improves(seed);
    }
}

fn improves(seed: u64) {
    let cfg = TrainConfig {
        algo: Algo::Ber,
        task: Targets::Fixed,
        epochs: 200,
        seed,
        batch: 128,
        updates_per_epoch: 20,
        env: EnvConfig { elements: 32, steps_per_period: 20, time_limit: Qty("40 s".into()), ..EnvConfig::default() },
        ..TrainConfig::default()
    };
    let inst = instance();
    let mut t = Trainer::new(cfg, &inst).unwrap();
    while !t.finished() {
        t.run_epoch();
    }
    let setup = Setup { start: vec![0.0; 3], goal: vec![0.0, 0.5] };
    let Learner::OffPolicy(run) = &t.learner else { unreachable!() };
    let learned = run.test_trial(&mut t.task, &setup).ret;
    // Uniformly random actions on the same task (biases in ±b_m, c = ±1, as the
    // evaluation's RandomPolicy draws them), over 20 trials.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(77);
    let rets: Vec<f64> = (0..20)
        .map(|_| {
            let trial = play(&mut t.task, &setup, &mut |_| {
                let c = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                vec![rng.random_range(-1.0..=1.0), rng.random_range(-1.0..=1.0), c]
            });
            trial.ret
        })
        .collect();
    let mean = rets.iter().sum::<f64>() / rets.len() as f64;
    let sd = (rets.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / rets.len() as f64).sqrt();
    // The greedy policy is deterministic: one trial is its return. Random's mean is
    // known to ± sd/√20; the learned return must clear it by 3 standard errors.
    let se = sd / (rets.len() as f64).sqrt();
    eprintln!("seed {seed}: greedy return {learned:.2}; random {mean:.2} ± {se:.2} (standard error)");
    assert!(learned > mean + 3.0 * se, "seed {seed}: greedy return {learned:.2} against random {mean:.2} ± {se:.2}");
}
