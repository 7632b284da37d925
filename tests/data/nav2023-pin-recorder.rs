//! Records the navigation environment of commit 48bc04d (`NavEnv::new(NavConfig::default())`,
//! the §4.2.3 robot hard-coded) on a fixed action sequence, as the regression pin of
//! tests/navigation.rs. It was run at that commit as a snakec-core example:
//! `cargo run --release -p snakec-core --example record_nav_pin > tests/data/nav2023-pin.txt`.
//! Kept here as the record of how the fixture was made; it builds only against that
//! commit's API, so no crate compiles it.

use snakec_core::design::Inertia;
use snakec_core::model::navigation::{Action, NavConfig, NavEnv};

/// One episode: its target and its actions (b_a1 Pa, b_a2 Pa, c).
type Episode = ([f64; 2], &'static [(f64, f64, f64)]);

/// Both signs of b_a1, b_a2 and c; 300 kPa is above b_m and must be clamped to 276 kPa;
/// the last episode starts within 0.03 m of its target (success), then steps once more
/// after it is done.
const EPISODES: [Episode; 3] = [
    (
        [0.0, 0.5],
        &[
            (0.0, 0.0, 1.0),
            (120e3, 0.0, 1.0),
            (0.0, 200e3, 1.0),
            (-80e3, -150e3, 1.0),
            (300e3, -276e3, -1.0),
            (-276e3, 60e3, -1.0),
            (0.0, 0.0, -1.0),
            (50e3, 50e3, 1.0),
        ],
    ),
    ([-0.8, 0.1], &[(-100e3, 200e3, -1.0), (0.0, -300e3, 1.0), (180e3, 0.0, -1.0), (-30e3, 90e3, 1.0)]),
    ([0.02, 0.01], &[(10e3, 0.0, 1.0), (0.0, 0.0, 1.0)]),
];

fn row(
    kind: &str,
    inertia: &str,
    ep: usize,
    step: usize,
    a: (f64, f64, f64),
    env: &NavEnv,
    r: Option<(f64, bool, bool)>,
    s: [f64; 7],
) {
    let (reward, done, success) = r.unwrap_or((0.0, false, false));
    let p = env.pose();
    let mut out = format!("{kind} {inertia} {ep} {step} {:?} {:?} {:?}", a.0, a.1, a.2);
    for v in s {
        out += &format!(" {v:?}");
    }
    out += &format!(" {reward:?} {} {} {:?} {:?} {:?} {:?}", done as u8, success as u8, p[0], p[1], p[2], env.time());
    println!("{out}");
}

fn main() {
    println!("# The navigation environment at commit 48bc04d: NavEnv::new(NavConfig::default()) (the");
    println!("# §4.2.3 robot: 6 × 80 mm modules, 4 mm links, Table 2.1, K_b = 0.058 /(kPa m), p_m = b_m =");
    println!("# 276 kPa, T = 1 s, μ 1:1:1.5, 125 elements, 100 steps per period), and the same with");
    println!("# inertia = QuasiStatic. Recorded by tests/data/nav2023-pin-recorder.rs.");
    println!("# Columns: kind (reset|step) inertia episode step b_a1 b_a2 c s0..s6 (eq 4.12) reward done");
    println!("# success x y heading t. Reset rows carry the returned state and zero action and reward.");
    println!("# Floats are Rust's shortest round-trip form.");
    for (label, inertia) in [("full", Inertia::Full), ("quasi-static", Inertia::QuasiStatic)] {
        let mut env = NavEnv::new(NavConfig { inertia, ..NavConfig::default() });
        for (ep, (target, actions)) in EPISODES.iter().enumerate() {
            let s = env.reset(*target);
            row("reset", label, ep, 0, (0.0, 0.0, 0.0), &env, None, s);
            for (i, &a) in actions.iter().enumerate() {
                let r = env.step(Action { b1: a.0, b2: a.1, c: a.2 });
                row("step", label, ep, i + 1, a, &env, Some((r.reward, r.done, r.success)), r.state);
            }
        }
    }
}
