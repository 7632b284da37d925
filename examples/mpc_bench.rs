//! Benchmark of the model-predictive navigator (bench/mpc.sh runs it; the numbers go in
//! docs/rl.md and the notes): for each planner configuration, the Table 4.1 metrics on
//! the nominal plant and the planning cost, as CPU time per episode and per step (the
//! time spent choosing actions, apart from simulating the plant) and as model periods
//! per step.
//!
//! Usage: RAYON_NUM_THREADS=1 cargo run --release --example mpc_bench -- [targets [seeds]]
//! (one thread, so that the wall time measured is CPU time).
use snakec_core::diag::Sources;
use snakec_core::model::evaluation::{self, Controller};
use snakec_core::model::mpc::{Candidates, Mpc, MpcSettings};
use snakec_core::model::navigation::{Action, Mismatch, NavEnv, NavSettings};
use std::time::{Duration, Instant};

/// The planner, timing its decisions.
struct Timed {
    mpc: Mpc,
    spent: Duration,
}

impl Controller for Timed {
    fn begin(&mut self, seed: u64) {
        self.mpc.begin(seed);
    }
    fn act(&mut self, plant: &NavEnv) -> Action {
        let t = Instant::now();
        let a = self.mpc.act(plant);
        self.spent += t.elapsed();
        a
    }
}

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
    let d = MpcSettings::default();
    let configs = [
        ("default", d),
        ("task weights", MpcSettings { w1: task.w1, w2: task.w2, ..d }),
        ("grid 5, H = 4", MpcSettings { candidates: Candidates::Grid { per_axis: 5 }, horizon: 4, ..d }),
        ("random 50", MpcSettings { candidates: Candidates::Random { n: 50 }, ..d }),
        ("cem 20/5/3", MpcSettings { candidates: Candidates::Cem { n: 20, elites: 5, iterations: 3 }, ..d }),
        ("plant's resolution", MpcSettings { model_elements: task.elements, model_steps: task.steps_per_period, ..d }),
    ];
    println!("{n_targets} targets x {n_seeds} seeds, {} thread(s)", rayon::current_num_threads());
    for (name, s) in configs {
        let mut ctrl = Timed { mpc: Mpc::new(&inst, s, &task).expect("planner"), spent: Duration::ZERO };
        let t0 = Instant::now();
        let eps = evaluation::evaluate(&mut plant, &mut ctrl, &targets, &seeds, Mismatch::default(), &|_| {}, &|| true)
            .expect("never stopped");
        let wall = t0.elapsed().as_secs_f64();
        let sc = evaluation::score(&eps);
        let steps: usize = eps.iter().map(|e| e.steps).sum();
        let plan = ctrl.spent.as_secs_f64();
        println!(
            "{name:<19} success {:5.1} %  v_avg {:.4} m/s  distance {:.3}  deflection {:.3}  | planning {:.3} s/episode, \
             {:.2} ms/step, {} model periods/step; plant {:.3} s/episode",
            sc.success_rate,
            sc.v_avg,
            sc.distance,
            sc.deflection,
            plan / eps.len() as f64,
            1e3 * plan / steps as f64,
            ctrl.mpc.model_periods / steps as u64,
            (wall - plan) / eps.len() as f64,
        );
    }
}
