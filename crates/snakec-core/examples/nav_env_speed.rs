//! Iteration aid for issue 12's environment speed: steps per second of the §4.2.3
//! environment (one env and a rayon batch of 64), Newton iterations per simulator step,
//! and the pose after 40 periods of seeded random actions against a fine reference
//! (so a change of numerics shows its trajectory change). The reported figures come
//! from bench/nav_env.py; this only gives quick feedback without the wheel.
//!
//! Usage: cargo run --release --example nav_env_speed -- [ELEMENTS STEPS [REF_ELEMENTS REF_STEPS]]
//! where ELEMENTS is a count of equal elements, or gN for N Gauss nodes per piece, and
//! STEPS is a count of steps per period, or SrK for a restart at each period with its
//! first step split into K (`NavSettings::restart_steps`). `--table REF_ELEMENTS REF_STEPS E1 S1 E2 S2 ...` prints
//! only the pose errors of each resolution against the reference.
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

/// The settings for a resolution: "125" equal elements or "g3" Gauss nodes per piece.
fn settings(space: &str, time: &str) -> NavSettings {
    let (elements, gauss_nodes) = match space.strip_prefix('g') {
        Some(n) => (125, Some(n.parse().expect("gN"))),
        None => (space.parse().expect("a number"), None),
    };
    let (steps, restart_steps) = match time.split_once('r') {
        Some((s, k)) => (s.parse().expect("SrK"), k.parse().expect("SrK")),
        None => (time.parse().expect("a number"), 0),
    };
    NavSettings { elements, steps_per_period: steps, gauss_nodes, restart_steps, ..NavSettings::default() }
}

fn poses(inst: &Instance, space: &str, steps: &str, periods: usize, episodes: usize) -> Vec<[f64; 3]> {
    let cfg = NavSettings { time_limit: 1e9, target_radius: 0.0, ..settings(space, steps) };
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

/// Position error of each episode's final pose, mm.
fn errors(a: &[[f64; 3]], b: &[[f64; 3]]) -> Vec<f64> {
    a.iter().zip(b).map(|(a, b)| 1e3 * ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()).collect()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--table") {
        let inst = nav2023();
        let fine = poses(&inst, &args[1], &args[2], 40, 4);
        for pair in args[3..].chunks(2) {
            let e = errors(&poses(&inst, &pair[0], &pair[1], 40, 4), &fine);
            let cells: Vec<String> = e.iter().map(|v| format!("{v:6.2}")).collect();
            println!("{:>5} x {:<6} vs {}x{}: {} mm", pair[0], pair[1], args[1], args[2], cells.join(" "));
        }
        return;
    }
    let (elements, time) = if args.len() >= 2 { (args[0].as_str(), args[1].as_str()) } else { ("125", "100") };
    let inst = nav2023();
    let cfg = settings(elements, time);
    let steps = cfg.steps_per_period;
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
    println!("{elements}x{time}: 1 env {:.0} steps/s, {its:.2} Newton iterations per simulator step", 100.0 / best);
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
        let here = poses(&inst, elements, time, periods, episodes);
        let fine = poses(&inst, &args[2], &args[3], periods, episodes);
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
