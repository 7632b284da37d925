//! Displacement of the §4.2.3 environment under held actions at several resolutions,
//! against a fine reference: how coarse the simulator may be for training.
//!
//! Usage: cargo run --release --example nav_resolution -- E1xS1 E2xS2 ...
//! where E is a count of equal elements or gN (N Gauss nodes per segment), S a count of
//! steps per period or SrK (restart at each period, its first step split into K). The
//! reference is g10x1600r5.
use snakec_core::diag::Sources;
use snakec_core::model::navigation::{Action, NavEnv, NavSettings};
use snakec_core::model::Instance;
use std::time::Instant;

fn nav2023() -> Instance {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../designs/nav2023.toml");
    let mut sources = Sources::default();
    let file = sources.add(path, std::fs::read_to_string(path).expect("read designs/nav2023.toml"));
    let (inst, diags) = snakec_core::check(&sources, file, &[]);
    inst.unwrap_or_else(|| panic!("nav2023: {diags:?}"))
}

/// The settings of a resolution "ExS" (see the usage).
fn settings(spec: &str) -> NavSettings {
    let (e, s) = spec.split_once('x').expect("ExS");
    let (elements, gauss_nodes) = match e.strip_prefix('g') {
        Some(n) => (125, Some(n.parse().expect("gN"))),
        None => (e.parse().expect("elements"), None),
    };
    let (steps, restart_steps) = match s.split_once('r') {
        Some((s, k)) => (s.parse().expect("SrK"), k.parse().expect("SrK")),
        None => (s.parse().expect("steps"), 0),
    };
    NavSettings { elements, steps_per_period: steps, gauss_nodes, restart_steps, ..NavSettings::default() }
}

fn run(inst: &Instance, spec: &str, a: Action, periods: usize) -> [f64; 3] {
    let cfg = NavSettings { time_limit: 1e9, target_radius: 0.0, ..settings(spec) };
    let mut env = NavEnv::from_instance(inst, cfg).unwrap();
    env.reset([9.0, 9.0]);
    for _ in 0..periods {
        env.step(a);
    }
    env.pose()
}

fn main() {
    let inst = nav2023();
    let bm = NavEnv::from_instance(&inst, NavSettings::default()).unwrap().max_bias();
    let acts = [
        ("straight", Action { b1: 0.0, b2: 0.0, c: 1.0 }),
        ("back", Action { b1: 0.0, b2: 0.0, c: -1.0 }),
        ("b1 max", Action { b1: bm, b2: 0.0, c: 1.0 }),
        ("b2 max", Action { b1: 0.0, b2: bm, c: 1.0 }),
        ("b1/2", Action { b1: 0.5 * bm, b2: -0.5 * bm, c: -1.0 }),
    ];
    let periods = 20;
    let reference: Vec<[f64; 3]> = acts.iter().map(|(_, a)| run(&inst, "g10x1600r5", *a, periods)).collect();
    for r in std::env::args().skip(1) {
        let t0 = Instant::now();
        let mut line = format!("{r}:");
        for ((name, a), p) in acts.iter().zip(&reference) {
            let q = run(&inst, &r, *a, periods);
            let d = (p[0] * p[0] + p[1] * p[1]).sqrt();
            let dq = (q[0] * q[0] + q[1] * q[1]).sqrt();
            let err = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
            line += &format!(
                "  {name}: |d| {:.1} mm ({:+.2}%, pos err {:.2}%, dth {:+.4})",
                1e3 * dq,
                100.0 * (dq / d - 1.0),
                100.0 * err / d,
                q[2] - p[2]
            );
        }
        println!("{line}  [{:.2} s]", t0.elapsed().as_secs_f64());
    }
}
