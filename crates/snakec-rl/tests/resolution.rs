//! The shortened training protocol's simulator (docs/rl.md, "The navigation task"):
//! the design's 125 elements with 50 time steps per period instead of 100. The issue
//! allows a coarser environment if its displacement stays within 1 % of the default's;
//! this holds that claim for held actions that go straight, back and turn both ways,
//! against the design's resolution and the one the runs were evaluated at.

use snakec_core::model::navigation::{Action, NavEnv, NavSettings};
use snakec_core::model::Instance;

mod common;
use common::instance;

/// `experiments/fig4_6.sh`'s STEPS_PER_PERIOD for the shortened runs.
const TRAINING_STEPS: usize = 50;

/// The pose after `periods` of one held action, from rest at the origin.
fn pose(inst: &Instance, settings: &NavSettings, a: Action, periods: usize) -> [f64; 3] {
    let s = NavSettings { time_limit: 1e9, target_radius: 0.0, ..settings.clone() };
    let mut env = NavEnv::from_instance(inst, s).unwrap();
    env.reset([9.0, 9.0]);
    for _ in 0..periods {
        env.step(a);
    }
    env.pose()
}

#[test]
fn the_training_simulator_moves_within_one_percent_of_the_default() {
    let inst = instance();
    let design = NavSettings::for_design(&inst.design);
    // The trainer's simulator: the design's elements at TRAINING_STEPS, without the
    // restart at period starts (the runs in docs/rl.md were made before it existed).
    let coarse = NavSettings { steps_per_period: TRAINING_STEPS, restart_steps: 0, ..design.clone() };
    // Against nav2023's resolution now, and against the one its runs were evaluated at
    // (their design.toml: 100 steps, no restart).
    let defaults = [
        ("the design's resolution", design.clone()),
        ("125×100 without restart", NavSettings { steps_per_period: 100, restart_steps: 0, ..design.clone() }),
    ];
    let bm = NavEnv::from_instance(&inst, design.clone()).unwrap().max_bias();
    let held = [
        ("straight", Action { b1: 0.0, b2: 0.0, c: 1.0 }),
        ("reversed", Action { b1: 0.0, b2: 0.0, c: -1.0 }),
        ("b1 = b_m", Action { b1: bm, b2: 0.0, c: 1.0 }),
        ("b2 = b_m", Action { b1: 0.0, b2: bm, c: 1.0 }),
        ("b1 = -b2 = b_m/2, reversed", Action { b1: 0.5 * bm, b2: -0.5 * bm, c: -1.0 }),
    ];
    for (name, a) in held {
        let q = pose(&inst, &coarse, a, 20);
        for (which, default) in &defaults {
            let p = pose(&inst, default, a, 20);
            let (d, dq) = (p[0].hypot(p[1]), q[0].hypot(q[1]));
            let rel = dq / d - 1.0;
            let apart = (p[0] - q[0]).hypot(p[1] - q[1]) / d;
            println!(
                "{name}: displacement {:.1} mm at {which}, {:.1} mm at 125×{TRAINING_STEPS} ({:+.2} %); \
                 positions {:.2} % of it apart; headings {:+.4} rad apart",
                1e3 * d,
                1e3 * dq,
                100.0 * rel,
                100.0 * apart,
                q[2] - p[2]
            );
            // A held action moves the robot at least a body length in 20 periods, so the
            // comparison is not between two small numbers.
            assert!(d > 0.3, "{name}: moved only {d} m");
            assert!(rel.abs() < 0.01, "{name} against {which}: displacement differs by {:.2} %", 100.0 * rel);
        }
    }
}
