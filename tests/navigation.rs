//! The §4.2.2 navigation environment, built from designs/nav2023.toml (the §4.2.3
//! robot): the regression pin against the environment that hard-coded that robot, which
//! designs it refuses, that c = +1 plays the design's own simulation, that the design's
//! resolution is accurate against a converged one, and the
//! dissertation's claims through it: steering by bias (§3.2.4), pressure amplitude
//! (§3.2.3), c reversal (eq 4.9) and approximate reversibility (eq 4.2, §4.2.3).

mod common;

use snakec_core::diag::Sources;
use snakec_core::model::navigation::{Action, NavEnv, NavSettings};
use snakec_core::model::serpentine::{self, simulate};
use snakec_core::model::Instance;

/// A design with `--set` overrides, through `snakec_core::check` like the binary.
fn load(path: &str, sets: &[&str]) -> Instance {
    let text = std::fs::read_to_string(common::root().join(path)).unwrap();
    let mut s = Sources::default();
    let f = s.add(path, text);
    let o: Vec<_> = sets.iter().map(|x| s.add("--set", x.to_string())).collect();
    let (inst, diags) = snakec_core::check(&s, f, &o);
    inst.unwrap_or_else(|| panic!("{path} {sets:?}: {diags:?}"))
}

/// The §4.2.3 environment with design overrides and task settings.
fn nav_with(sets: &[&str], settings: NavSettings) -> NavEnv {
    NavEnv::from_instance(&load("designs/nav2023.toml", sets), settings).expect("nav2023 is a navigation design")
}

fn nav(sets: &[&str]) -> NavEnv {
    nav_with(sets, NavSettings::default())
}

const QUASI_STATIC: &str = "simulation.inertia=\"quasi-static\"";

/// Within 1e-9, absolute below magnitude 1 and relative above (rewards reach 50,
/// biases 276 000 Pa).
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1.0)
}

/// Regression pin: tests/data/nav2023-pin.txt was recorded at commit 48bc04d by
/// tests/data/nav2023-pin-recorder.rs from `NavEnv::new(NavConfig::default())`, the
/// environment that hard-coded the §4.2.3 robot (and the same with quasi-static
/// inertia). Its expected values therefore come from that old program, not from an
/// independent source. That robot had chamber 1 on the left; the default layout is now
/// its mirror image (docs/design-language.md, for §3.2.4's steering), so the robot
/// built from designs/nav2023.toml must be the recorded one reflected in the x axis:
/// with the target's y negated, every step gives the recorded state, reward and pose
/// with ΔY, Δθ, y and the heading negated, within 1e-9 (see [`close`]); done and
/// success exactly.
#[test]
fn nav2023_is_the_mirror_image_of_the_hard_coded_environment() {
    // Sign of each compared column under the reflection: s0..s6 (ΔX, ΔY, Δθ, then the
    // bias history, which the same actions repeat), reward, done, success, x, y,
    // heading, t.
    const MIRROR: [f64; 14] = [1.0, -1.0, -1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, -1.0, -1.0, 1.0];
    let text = std::fs::read_to_string(common::root().join("tests/data/nav2023-pin.txt")).unwrap();
    let rows: Vec<Vec<&str>> =
        text.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()).map(|l| l.split(' ').collect()).collect();
    assert_eq!(rows.len(), 2 * (3 + 14), "fixture rows");
    let num = |s: &str| s.parse::<f64>().unwrap();
    let (mut compared, mut worst) = (0, 0.0f64);
    for inertia in ["full", "quasi-static"] {
        let mut env = nav(&[&format!("simulation.inertia=\"{inertia}\"")]);
        for r in rows.iter().filter(|r| r[1] == inertia) {
            assert_eq!(r.len(), 21, "{r:?}");
            let want: Vec<f64> = r[7..].iter().zip(MIRROR).map(|(&v, m)| m * num(v)).collect();
            let (state, reward, done, success) = match r[0] {
                // At reset the COM is at the origin, so the state's ΔX, ΔY is the target.
                "reset" => (env.reset([want[0], want[1]]), 0.0, false, false),
                _ => {
                    let s = env.step(Action { b1: num(r[4]), b2: num(r[5]), c: num(r[6]) });
                    (s.state, s.reward, s.done, s.success)
                }
            };
            let p = env.pose();
            let got = [&state[..], &[reward], &[done as u8 as f64, success as u8 as f64], &p, &[env.time()]].concat();
            let at = format!("{inertia} episode {} step {}", r[2], r[3]);
            assert_eq!((got[8], got[9]), (want[8], want[9]), "{at}: done, success");
            for (i, (&g, &w)) in got.iter().zip(&want).enumerate() {
                assert!(close(g, w), "{at}, column {}: {g:?}, recorded {w:?} (off by {:e})", i + 7, (g - w).abs());
                worst = worst.max((g - w).abs() / w.abs().max(1.0));
                compared += 1;
            }
        }
    }
    assert_eq!(compared, 2 * 17 * 14);
    eprintln!("{compared} numbers, largest difference {worst:e} (scaled as in `close`)");
}

#[test]
fn the_robot_comes_from_the_design() {
    let env = nav(&[]);
    // §4.2.3: b_m = p_m = 276 kPa, half of snakec's 552 kPa amplitude; T = 1 s; L = 0.5 m.
    assert_eq!(env.max_bias(), 276e3);
    assert_eq!(env.period(), 1.0);
    assert!((env.sim.params.length - 0.5).abs() < 1e-12);
    assert_eq!((env.sim.params.mu_f, env.sim.params.mu_b, env.sim.params.mu_t), (1.0, 1.0, 1.5));
    // Another design, another robot: snake6's skin sets the friction (friction::ground),
    // and its firmware leaves 30 − 25 psi of headroom for the bias.
    let inst = load("designs/snake6.toml", &["waveform.kind=\"sinusoidal\""]);
    let env = NavEnv::from_instance(&inst, NavSettings::default()).unwrap();
    let g = snakec_core::model::friction::ground(&inst.design);
    assert_eq!((env.sim.params.mu_f, env.sim.params.mu_b, env.sim.params.mu_t), (g.mu_f, g.mu_b, g.mu_t));
    assert!((env.max_bias() - 5.0 * 6894.757).abs() < 1.0, "b_m = {}", env.max_bias());
}

#[test]
fn designs_that_cannot_navigate_are_refused() {
    for (path, sets, why) in [
        ("designs/spiral6.toml", &[][..], "planar"),
        ("designs/arm2.toml", &[][..], "planar"),
        ("designs/snake6.toml", &[][..], "piecewise-linear"),
        ("designs/hu2009.toml", &[][..], "curvature"),
    ] {
        let err = NavEnv::from_instance(&load(path, sets), NavSettings::default()).err();
        let err = err.unwrap_or_else(|| panic!("{path} was accepted"));
        assert!(err.contains(why), "{path}: {err}");
    }
}

#[test]
fn c_plus_one_without_bias_is_the_designs_own_simulation() {
    // The environment's pressures are the design's drive, so an unbiased c = +1 episode
    // is the run `snakec simulate` makes (same elements and steps).
    // Without the restart at period starts, which `snakec simulate` has no reason for.
    let inst = load("designs/nav2023.toml", &[]);
    let settings = NavSettings { restart_steps: 0, ..NavSettings::for_design(&inst.design) };
    let mut env = NavEnv::from_instance(&inst, settings).unwrap();
    env.reset([10.0, 10.0]);
    for _ in 0..3 {
        env.step(Action { b1: 0.0, b2: 0.0, c: 1.0 });
    }
    let mut sim = serpentine::for_design(&inst.design, inst.airpaths.as_ref()).unwrap();
    let end = *simulate(&mut sim, 3, inst.design.simulation.steps_per_period).samples.last().unwrap();
    assert_eq!(env.pose(), [end.x, end.y, end.heading]);
}

/// Seeded random actions (xorshift), the same on every platform.
fn random_actions(n: usize, bm: f64, seed: u64) -> Vec<Action> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut u = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    (0..n).map(|_| Action { b1: bm * u(), b2: bm * u(), c: u() }).collect()
}

/// The design's resolution (125 elements, 60 steps per period, a graded restart at each
/// period start) against a reference converged in space and time (250 elements, 400
/// steps, restart: within 0.6 mm of 10 Gauss nodes per segment × 1600 steps): after 40
/// periods of random actions (4 seeds) the pose is within 5 mm, closer than the 125 ×
/// 100 without restart used before (11, 16, 5, 9 mm: BDF2's first-order error at the
/// jumps of the drive's rate); a held action's displacement over 20 periods is within
/// 1 % (measured: 0.32, 3.97, 0.92, 1.11 mm; 0.64 % at most).
#[test]
fn the_design_resolution_holds_its_accuracy() {
    let inst = load("designs/nav2023.toml", &[]);
    let design = NavSettings::for_design(&inst.design);
    assert_eq!((design.elements, design.steps_per_period, design.restart_steps), (125, 60, 3));
    let open = |s: NavSettings| {
        NavEnv::from_instance(&inst, NavSettings { time_limit: 1e9, target_radius: 0.0, ..s }).unwrap()
    };
    let reference = NavSettings { elements: 250, steps_per_period: 400, restart_steps: 5, ..design.clone() };
    let before = NavSettings { restart_steps: 0, steps_per_period: 100, ..design.clone() };
    let (mut here, mut fine, mut old) = (open(design.clone()), open(reference), open(before));
    let bm = here.max_bias();
    let play = |env: &mut NavEnv, acts: &[Action]| {
        env.reset([5.0, 5.0]);
        for a in acts {
            env.step(*a);
        }
        env.pose()
    };
    let dist = |a: [f64; 3], b: [f64; 3]| (a[0] - b[0]).hypot(a[1] - b[1]);
    let (mut total, mut total_old) = (0.0, 0.0);
    for seed in 1..=4 {
        let acts = random_actions(40, bm, seed);
        let want = play(&mut fine, &acts);
        let (e, e_old) = (dist(play(&mut here, &acts), want), dist(play(&mut old, &acts), want));
        eprintln!("seed {seed}: {:.2} mm (before: {:.2} mm)", 1e3 * e, 1e3 * e_old);
        assert!(e < 5e-3, "seed {seed}: {e} m from the reference");
        (total, total_old) = (total + e, total_old + e_old);
    }
    assert!(total < 0.5 * total_old, "{total} vs {total_old}");
    for a in [
        Action { b1: 0.0, b2: 0.0, c: 1.0 },
        Action { b1: bm, b2: 0.0, c: 1.0 },
        Action { b1: 0.0, b2: bm, c: 1.0 },
        Action { b1: 0.5 * bm, b2: -0.5 * bm, c: -1.0 },
    ] {
        let acts = vec![a; 20];
        let (p, q) = (play(&mut here, &acts), play(&mut fine, &acts));
        let (d, d_ref) = (p[0].hypot(p[1]), q[0].hypot(q[1]));
        assert!((d / d_ref - 1.0).abs() < 0.01, "{a:?}: displacement {d} vs {d_ref}");
    }
}

/// Heading change per period and displacement over `periods` with a fixed action.
fn drive(env: &mut NavEnv, a: Action, periods: usize) -> (f64, [f64; 2]) {
    env.reset([10.0, 10.0]);
    // One period to leave the start-up shape and ramp the bias in.
    env.step(a);
    let p0 = env.pose();
    for _ in 0..periods {
        env.step(a);
    }
    let p1 = env.pose();
    ((p1[2] - p0[2]) / periods as f64, [p1[0] - p0[0], p1[1] - p0[1]])
}

#[test]
fn reversing_c_reverses_travel() {
    for sets in [&[QUASI_STATIC][..], &[]] {
        let mut env = nav(sets);
        let (_, fwd) = drive(&mut env, Action { b1: 0.0, b2: 0.0, c: 1.0 }, 4);
        let (_, back) = drive(&mut env, Action { b1: 0.0, b2: 0.0, c: -1.0 }, 4);
        let dot = fwd[0] * back[0] + fwd[1] * back[1];
        let (nf, nb) = ((fwd[0].hypot(fwd[1])), (back[0].hypot(back[1])));
        assert!(nf > 0.02 && nb > 0.02, "{sets:?}: barely moved: {nf} {nb}");
        assert!(dot < -0.9 * nf * nb, "{sets:?}: c=+1 went {fwd:?}, c=-1 went {back:?}");
    }
}

#[test]
fn bias_on_paths_2_and_4_turns_opposite_ways_and_more_with_more_bias() {
    // §3.2.4: a bias on path 2 turns the robot one way, on path 4 the other (their
    // chambers are mirror images), faster with more bias. Which way path 2 turns is
    // not asserted: in this model it depends on the amplitude.
    // The experiments biased up to a fraction of p_m; we test 12.5–50 kPa at 276 kPa.
    for c in [-1.0, 1.0] {
        let mut env = nav(&[QUASI_STATIC]);
        let mut two = Vec::new();
        let mut four = Vec::new();
        for bias in [12.5e3, 25e3, 50e3] {
            // b_a2 > 0 biases path 2, b_a2 < 0 path 4 (eq 4.11).
            two.push(drive(&mut env, Action { b1: 0.0, b2: bias, c }, 4).0);
            four.push(drive(&mut env, Action { b1: 0.0, b2: -bias, c }, 4).0);
        }
        let (straight, _) = drive(&mut env, Action { b1: 0.0, b2: 0.0, c }, 4);
        assert!(straight.abs() < 0.1 * two[0].abs(), "c = {c}: unbiased turns {straight} rad/period");
        for i in 0..3 {
            assert!(two[i] * four[i] < 0.0, "c = {c}: path 2 turns {} and path 4 {} rad/period", two[i], four[i]);
        }
        for w in [&two, &four] {
            assert!(
                w[0].abs() < w[1].abs() && w[1].abs() < w[2].abs(),
                "c = {c}: turning rates {w:?} do not grow with bias"
            );
        }
    }
}

#[test]
fn speed_grows_with_pressure_amplitude() {
    // p_m of eq 4.9 = 69..276 kPa is snakec's amplitude 2·p_m (designs/nav2023.toml).
    let mut last = 0.0;
    for amplitude in ["138 kPa", "276 kPa", "414 kPa", "552 kPa"] {
        let mut env = nav(&[QUASI_STATIC, &format!("waveform.amplitude=\"{amplitude}\"")]);
        let (_, d) = drive(&mut env, Action { b1: 0.0, b2: 0.0, c: 1.0 }, 4);
        let v = d[0].hypot(d[1]) / 4.0;
        assert!(v > last, "amplitude {amplitude}: {v} m/period after {last}");
        last = v;
    }
}

/// K of eq 4.2 for a then f(a), on the pose (x, y, θ̄) or on the position alone.
fn reversibility(env: &mut NavEnv, a: Action, with_heading: bool) -> f64 {
    env.reset([10.0, 0.0]);
    // Settle into a period with this bias first, so the step starts mid-episode.
    env.step(a);
    let s0 = env.pose();
    env.step(a);
    let s1 = env.pose();
    env.step(a.back_step());
    let sb = env.pose();
    let w = if with_heading { 1.0 } else { 0.0 };
    let d =
        |a: [f64; 3], b: [f64; 3]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + w * (a[2] - b[2]).powi(2)).sqrt();
    d(sb, s0) / d(s1, s0)
}

const ACTIONS: [(f64, f64, f64); 5] =
    [(0.0, 0.0, 1.0), (0.0, 0.0, -1.0), (60e3, 0.0, 1.0), (0.0, 80e3, 1.0), (-40e3, -100e3, -1.0)];

#[test]
fn back_step_map_is_approximately_reversible() {
    // Eq 4.2: ‖s_b − s_t‖ ≤ K‖s_{t+1} − s_t‖ with K < 1. Quasi-statically, Coulomb
    // friction is rate-independent, so running the shape change backwards (−c) retraces
    // the motion: K is ~0 on the whole pose. With inertia (Fr = L/(gT²) ≈ 0.05) the COM
    // still returns (K < 1 on position); the heading keeps a kick from the reversal.
    let mut qs = nav(&[QUASI_STATIC]);
    let mut full = nav(&[]);
    for (b1, b2, c) in ACTIONS {
        let a = Action { b1, b2, c };
        let k = reversibility(&mut qs, a, true);
        assert!(k < 0.05, "quasi-static {a:?}: K = {k}");
        let k = reversibility(&mut full, a, false);
        assert!(k < 0.5, "full inertia {a:?}: K = {k} on position");
    }
}

#[test]
fn pressures_are_continuous_across_periods() {
    let mut env = nav(&[QUASI_STATIC]);
    env.reset([1.0, 0.0]);
    let actions = [
        Action { b1: 100e3, b2: -50e3, c: 1.0 },
        Action { b1: -200e3, b2: 276e3, c: -1.0 },
        Action { b1: 0.0, b2: 0.0, c: 1.0 },
    ];
    for a in actions {
        // The last period's pressures at its end, then the new period's at its start.
        let t = env.time();
        let before = env.pressures(t);
        env.step(a);
        let after_start = env.pressures(t);
        for i in 0..4 {
            assert!((before[i] - after_start[i]).abs() < 1e-6, "path {}: {} then {}", i + 1, before[i], after_start[i]);
        }
    }
}

#[test]
fn state_reward_and_termination() {
    let mut env = nav(&[]);
    let s = env.reset([0.0, 0.5]);
    // Eq 4.12 at the start: the target relative to the COM at the origin, heading 0.
    assert!((s[0] - 0.0).abs() < 1e-12 && (s[1] - 0.5).abs() < 1e-12);
    assert!((s[2] - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert_eq!(&s[3..], &[0.0; 4]);
    let r = env.step(Action { b1: 10e3, b2: -20e3, c: 1.0 });
    // Histories hold the newest action first.
    assert_eq!((r.state[3], r.state[5]), (10e3, -20e3));
    // Eq 4.13–4.14 recomputed from the returned state.
    let dl = r.state[0].hypot(r.state[1]);
    let d = r.state[2].abs();
    let dr = if d <= std::f64::consts::FRAC_PI_2 { d } else { std::f64::consts::PI - d };
    let expect = -0.15 * dl / 0.5 - 2.0 * dr / std::f64::consts::PI;
    assert!((r.reward - expect).abs() < 1e-12 && !r.done);
    // A target within 0.03 m is reached at once, with the success reward.
    env.reset([0.02, 0.0]);
    let r = env.step(Action { b1: 0.0, b2: 0.0, c: 1.0 });
    assert!(r.success && r.done && r.reward > 40.0);
    // 150 s is the limit.
    let coarse = NavSettings { elements: 36, steps_per_period: 40, ..NavSettings::default() };
    let mut env = nav_with(&[QUASI_STATIC], coarse);
    env.reset([100.0, 100.0]);
    let mut n = 0;
    while !env.step(Action { b1: 0.0, b2: 0.0, c: 1.0 }).done {
        n += 1;
        assert!(n < 200);
    }
    assert_eq!(n + 1, 150);
}
