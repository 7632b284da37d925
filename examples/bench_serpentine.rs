//! Benchmark of the serpentine simulator (run by bench/run.sh; numbers go in the notes).
//!
//! 1. The §4.2.3 robot (designs/nav2023.toml, default navigation settings): simulated
//!    seconds per wall second, one environment and a rayon batch.
//! 2. PyElastica's continuum snake: snakec driven by the curvature wave the Cosserat rod
//!    actually made (fitted by bench/pyelastica_snake.py), same length, friction,
//!    gravity and period; speeds and wall times side by side.
//!
//! 3. kinematic-snake (the same COM model in Python/SciPy): speeds and wall times.
//!
//! Usage: cargo run --release --example bench_serpentine -- [pyelastica.json [kinematic_snake.json]]
use snakec_core::design::{FrictionLaw, Inertia};
use snakec_core::diag::Sources;
use snakec_core::model::navigation::{Action, BatchEnv, NavEnv, NavSettings};
use snakec_core::model::serpentine::{simulate, CurvatureSeries, CurvatureWave, Params, Serpentine};
use snakec_core::model::Instance;
use std::time::Instant;

/// designs/nav2023.toml with the given inertia, through `snakec_core::check`.
fn nav2023(inertia: &str) -> Instance {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/designs/nav2023.toml");
    let mut sources = Sources::default();
    let file = sources.add(path, std::fs::read_to_string(path).expect("read designs/nav2023.toml"));
    let set = sources.add("--set", format!("simulation.inertia=\"{inertia}\""));
    let (inst, diags) = snakec_core::check(&sources, file, &[set]);
    inst.unwrap_or_else(|| panic!("nav2023: {diags:?}"))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    for (inertia, word) in [(Inertia::QuasiStatic, "quasi-static"), (Inertia::Full, "full")] {
        let inst = nav2023(word);
        let cfg = NavSettings::default();
        let mut env = NavEnv::from_instance(&inst, cfg.clone()).expect("nav2023 navigates");
        let period = env.period();
        env.reset([0.8, 0.1]);
        let a = Action { b1: 0.0, b2: 0.0, c: 1.0 };
        let periods = 60;
        let mut wall = f64::INFINITY;
        for _ in 0..3 {
            env.reset([0.8, 0.1]);
            let t0 = Instant::now();
            for _ in 0..periods {
                env.step(a);
            }
            wall = wall.min(t0.elapsed().as_secs_f64());
        }
        let sim_s = periods as f64 * period;
        println!(
            "nav robot ({inertia:?}, {} elements, {} steps/period): single env {:.0} sim-s/wall-s (best of 3); COM speed {:.4} m/s",
            cfg.elements,
            cfg.steps_per_period,
            sim_s / wall,
            env.travelled() / sim_s
        );
        let n = 64;
        let mut batch = BatchEnv::from_instance(&inst, cfg.clone(), n).expect("nav2023 navigates");
        let targets: Vec<[f64; 2]> = (0..n).map(|i| [0.5 * (i as f64).cos(), 0.5 * (i as f64).sin().abs()]).collect();
        batch.reset(&targets);
        let actions: Vec<Action> =
            (0..n).map(|i| Action { b1: 0.0, b2: if i % 2 == 0 { 50e3 } else { -50e3 }, c: 1.0 }).collect();
        let steps = 10;
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
        for (label, pool) in [("1 thread", Some(&one)), ("all threads", None)] {
            let mut wall = f64::INFINITY;
            for _ in 0..3 {
                batch.reset(&targets);
                let t0 = Instant::now();
                for _ in 0..steps {
                    match pool {
                        Some(p) => p.install(|| batch.step(&actions)),
                        None => batch.step(&actions),
                    };
                }
                wall = wall.min(t0.elapsed().as_secs_f64());
            }
            let threads = pool.map_or(rayon::current_num_threads(), |p| p.current_num_threads());
            println!(
                "nav robot ({inertia:?}): batch of {n}, {label} ({threads}): {:.0} sim-s/wall-s in total",
                (n * steps) as f64 * period / wall
            );
        }
    }
    let Some(path) = args.get(1) else { return };
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("read pyelastica json")).expect("json");
    let f = |k: &str| v[k].as_f64().unwrap();
    let s: Vec<f64> = v["curvature_s_m"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let h: Vec<Vec<f64>> = v["curvature_harmonics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect())
        .collect();
    let (length, period) = (f("length_m"), f("period_s"));
    let fit = v["fit_periods"].as_array().unwrap();
    let (first, last) = (fit[0].as_u64().unwrap() as usize, fit[1].as_u64().unwrap() as usize);
    for inertia in [Inertia::Full, Inertia::QuasiStatic] {
        for (n, steps) in [(50, 50), (50, 100), (50, 200), (100, 400)] {
            let params = Params {
                length,
                period,
                mu_f: f("mu_f"),
                mu_b: f("mu_b"),
                mu_t: f("mu_t"),
                gravity: f("gravity"),
                inertia,
                law: FrictionLaw::Hu,
                delta_rel: 1e-3,
            };
            // Best of 3: the machine is shared, so the fastest run is the least disturbed.
            let mut best = f64::INFINITY;
            let mut out = None;
            for _ in 0..3 {
                let mut sim = Serpentine::new(params, CurvatureSeries::new(&s, &h, length, period, n), n);
                let t0 = Instant::now();
                let run = simulate(&mut sim, last, steps);
                best = best.min(t0.elapsed().as_secs_f64());
                out = Some((sim, run));
            }
            let (sim, run) = out.unwrap();
            let wall = best;
            eprintln!("  newton iterations per step: {:.2}", sim.newton_iterations as f64 / (last * steps) as f64);
            let at = |p: usize| run.samples[p * steps];
            let (a, b) = (at(first), at(last));
            let speed = ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt() / ((last - first) as f64 * period);
            let pe_speed = f("speed_m_per_s");
            let pe_rate = f("simulated_s") / f("wall_s");
            let rate = last as f64 * period / wall;
            println!(
                "pyelastica snake ({inertia:?}, {n} elements, {steps} steps/period): snakec {speed:.5} m/s vs PyElastica {pe_speed:.5} m/s ({:+.1}%); snakec {rate:.0} sim-s/wall-s vs PyElastica {pe_rate:.3} -> {:.0}x",
                100.0 * (speed / pe_speed - 1.0),
                rate / pe_rate
            );
        }
    }
    let Some(path) = args.get(2) else { return };
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).expect("read json")).expect("json");
    for c in v["cases"].as_array().unwrap() {
        let f = |k: &str| c[k].as_f64().unwrap();
        let (periods, first) = (c["periods"].as_u64().unwrap() as usize, c["from_period"].as_u64().unwrap() as usize);
        for (n, steps) in [(64, 100), (200, 800)] {
            let p = Params {
                length: 1.0,
                period: 1.0,
                mu_f: f("mu_f"),
                mu_b: f("mu_b"),
                mu_t: f("mu_t"),
                gravity: 1.0 / f("froude"),
                inertia: Inertia::Full,
                law: FrictionLaw::Hu,
                delta_rel: 1e-3,
            };
            let mut best = f64::INFINITY;
            let mut speed = 0.0;
            for _ in 0..3 {
                let mut sim = Serpentine::new(p, CurvatureWave::new(f("epsilon"), f("wavenumber"), 1.0, 1.0, n), n);
                let t0 = Instant::now();
                let run = simulate(&mut sim, periods, steps);
                best = best.min(t0.elapsed().as_secs_f64());
                let (a, b) = (run.samples[first * steps], run.samples[periods * steps]);
                speed = ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt() / (periods - first) as f64;
            }
            let theirs = f("speed_L_per_T");
            println!(
                "kinematic-snake Fr={} mu={}:{}:{} ({n} el, {steps} steps/T): snakec {speed:.5} vs {theirs:.5} L/T ({:+.2}%); {:.0} vs {:.1} periods/wall-s",
                f("froude"),
                f("mu_f"),
                f("mu_b"),
                f("mu_t"),
                100.0 * (speed / theirs - 1.0),
                periods as f64 / best,
                periods as f64 / f("wall_s")
            );
        }
    }
}
