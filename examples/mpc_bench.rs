//! Benchmark of the model-predictive navigator (run by bench/run.sh; numbers go in
//! docs/rl.md and the notes): planning cost per episode and per step, and the Table 4.1
//! metrics on the nominal plant, for each candidate set.
//!
//! Usage: RAYON_NUM_THREADS=1 cargo run --release --example mpc_bench -- [targets [seeds]]
//! (one thread, so that wall time is CPU time).
use snakec_core::diag::Sources;
use snakec_core::model::evaluation::{self, Controller};
use snakec_core::model::mpc::{Candidates, Mpc, MpcSettings};
use snakec_core::model::navigation::{Mismatch, NavEnv, NavSettings};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n_targets: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let n_seeds: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/designs/nav2023.toml");
    let mut sources = Sources::default();
    let file = sources.add(path, std::fs::read_to_string(path).expect("read designs/nav2023.toml"));
    let (inst, diags) = snakec_core::check(&sources, file, &[]);
    let inst = inst.unwrap_or_else(|| panic!("nav2023: {diags:?}"));
    let task = NavSettings::default();
    let mut plant = NavEnv::from_instance(&inst, task.clone()).expect("nav2023 navigates");
    let targets = evaluation::half_ring_targets(n_targets, 2023);
    let seeds: Vec<u64> = (0..n_seeds).collect();
    let sets: Vec<Candidates> = match std::env::var("C") {
        Ok(c) => c
            .split(';')
            .map(|c| {
                let v: Vec<&str> = c.split(',').collect();
                let n = |i: usize| v[i].parse::<usize>().unwrap();
                match v[0] {
                    "grid" => Candidates::Grid { per_axis: n(1) },
                    "random" => Candidates::Random { n: n(1) },
                    _ => Candidates::Cem { n: n(1), elites: n(2), iterations: n(3) },
                }
            })
            .collect(),
        Err(_) => vec![
            Candidates::Random { n: 50 },
            Candidates::Grid { per_axis: 5 },
            Candidates::Cem { n: 20, elites: 5, iterations: 3 },
        ],
    };
    let hs: Vec<usize> =
        std::env::var("H").map(|h| h.split(',').map(|x| x.parse().unwrap()).collect()).unwrap_or(vec![1, 3, 5]);
    for horizon in hs {
        for &c in &sets {
            let mut s = MpcSettings { candidates: c, horizon, ..MpcSettings::default() };
            if let Ok(m) = std::env::var("M") {
                let v: Vec<usize> = m.split(',').map(|x| x.parse().unwrap()).collect();
                (s.model_elements, s.model_steps) = (v[0], v[1]);
            }
            if let Ok(d) = std::env::var("D") {
                s.discount = d.parse().unwrap();
            }
            if let Ok(w) = std::env::var("W") {
                let v: Vec<f64> = w.split(',').map(|x| x.parse().unwrap()).collect();
                (s.w1, s.w2) = (v[0], v[1]);
            }
            let mut mpc = Mpc::new(&inst, s, &task).expect("planner");
            let t0 = Instant::now();
            let eps = evaluation::evaluate(
                &mut plant,
                &mut mpc as &mut dyn Controller,
                &targets,
                &seeds,
                Mismatch::default(),
                &|_| {},
            );
            let wall = t0.elapsed().as_secs_f64();
            let sc = evaluation::score(&eps);
            let steps: usize = eps.iter().map(|e| e.steps).sum();
            println!(
                "{:>6} x{:>3} H={horizon}: success {:5.1} %  v_avg {:.4} m/s  dist {:.3}  defl {:.3}  | {:.3} s/episode, {:.2} ms/step, {} model periods/step",
                c.name(),
                c.per_decision(),
                sc.success_rate,
                sc.v_avg,
                sc.distance,
                sc.deflection,
                wall / eps.len() as f64,
                1e3 * wall / steps as f64,
                mpc.model_periods / steps as u64
            );
        }
    }
}
