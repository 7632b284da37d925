//! Iteration aid for issue 12's environment speed: steps per second of the §4.2.3
//! environment (one env and a rayon batch of 64), Newton iterations per simulator step,
//! and the pose after 40 periods of seeded random actions against a fine reference
//! (so a change of numerics shows its trajectory change). The reported figures come
//! from bench/nav_env.py; this only gives quick feedback without the wheel.
//!
//! Usage: cargo run --release --example nav_env_speed -- [ELEMENTS STEPS [REF_ELEMENTS REF_STEPS]]
use snakec_core::diag::Sources;
use snakec_core::model::navigation::{Action, BatchEnv, NavEnv, NavSettings};
use snakec_core::model::Instance;
use std::time::Instant;

fn nav2023() -> Instance {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../designs/nav2023.toml");
    let mut sources = Sources::default();
    let file = sources.add(path, std::fs::read_to_string(path).expect("read designs/nav2023.toml"));
    let (inst, diags) = snakec_core::check(&sources, file, &[]);
    inst.unwrap_or_else(|| panic!("nav2023: {diags:?}"))
}

/// A small deterministic generator (xorshift), so runs are repeatable without a crate.
fn actions(n: usize, bm: f64, seed: u64) -> Vec<Action> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut u = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..n).map(|_| Action { b1: bm * u(), b2: bm * u(), c: u() }).collect()
}

fn poses(inst: &Instance, elements: usize, steps: usize, periods: usize, episodes: usize) -> Vec<[f64; 3]> {
    let cfg = NavSettings {
        elements,
        steps_per_period: steps,
        time_limit: 1e9,
        target_radius: 0.0,
        ..NavSettings::default()
    };
    let mut env = NavEnv::from_instance(inst, cfg).expect("nav2023 navigates");
    (0..episodes)
        .map(|k| {
            env.reset([5.0, 5.0]);
            for a in actions(periods, env.max_bias(), k as u64 + 1) {
                env.step(a);
            }
            env.pose()
        })
        .collect()
}

fn main() {
    let args: Vec<usize> = std::env::args().skip(1).map(|a| a.parse().expect("a number")).collect();
    let (elements, steps) = if args.len() >= 2 { (args[0], args[1]) } else { (125, 100) };
    let inst = nav2023();
    let cfg = NavSettings { elements, steps_per_period: steps, ..NavSettings::default() };
    let mut env = NavEnv::from_instance(&inst, cfg.clone()).expect("nav2023 navigates");
    let acts = actions(100, env.max_bias(), 7);
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        env.reset([3.0, 3.0]);
        env.sim.newton_iterations = 0;
        let t0 = Instant::now();
        for a in &acts {
            env.step(*a);
        }
        best = best.min(t0.elapsed().as_secs_f64());
    }
    let its = env.sim.newton_iterations as f64 / (100 * steps) as f64;
    println!("{elements}x{steps}: 1 env {:.0} steps/s, {its:.2} Newton iterations per simulator step", 100.0 / best);
    let n = 64;
    let mut batch = BatchEnv::from_instance(&inst, cfg, n).expect("nav2023 navigates");
    let targets = vec![[3.0, 3.0]; n];
    let ba: Vec<Action> = actions(n, batch.envs[0].max_bias(), 11);
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        batch.reset(&targets);
        let t0 = Instant::now();
        for _ in 0..10 {
            batch.step(&ba);
        }
        best = best.min(t0.elapsed().as_secs_f64());
    }
    println!("batch {n} ({} threads): {:.0} steps/s", rayon::current_num_threads(), (10 * n) as f64 / best);
    if args.len() >= 4 {
        let (periods, episodes) = (40, 4);
        let here = poses(&inst, elements, steps, periods, episodes);
        let fine = poses(&inst, args[2], args[3], periods, episodes);
        for (k, (a, b)) in here.iter().zip(&fine).enumerate() {
            let e = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
            println!(
                "episode {k}: pose ({:.9}, {:.9}, {:.9}); vs {}x{}: {:.3} mm, {:.2e} rad",
                a[0],
                a[1],
                a[2],
                args[2],
                args[3],
                1e3 * e,
                (a[2] - b[2]).abs()
            );
        }
    }
}
