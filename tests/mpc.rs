//! Model-predictive navigation (`model::mpc`) and the Table 4.1 protocol
//! (`model::evaluation`) on designs/nav2023.toml: the planner reaches a target,
//! decides deterministically, plans on a coarse model that moves like the plant, and
//! the environment's snapshots and plant perturbations do what they say.

mod common;

use snakec_core::diag::Sources;
use snakec_core::model::evaluation::{self, RandomPolicy};
use snakec_core::model::mpc::{Candidates, Mpc, MpcSettings};
use snakec_core::model::navigation::{Action, Mismatch, NavEnv, NavSettings, Parameter};
use snakec_core::model::Instance;

fn nav2023() -> Instance {
    let path = "designs/nav2023.toml";
    let mut s = Sources::default();
    let f = s.add(path, std::fs::read_to_string(common::root().join(path)).unwrap());
    let (inst, diags) = snakec_core::check(&s, f, &[]);
    inst.unwrap_or_else(|| panic!("{path}: {diags:?}"))
}

fn plant(inst: &Instance) -> NavEnv {
    NavEnv::from_instance(inst, NavSettings::default()).expect("nav2023 navigates")
}

/// A fixed, turning action sequence in both wave directions.
fn actions(bm: f64) -> Vec<Action> {
    (0..6)
        .map(|i| Action {
            b1: bm * (0.7 - 0.3 * i as f64),
            b2: bm * (-0.5 + 0.2 * i as f64),
            c: if i % 3 == 2 { -1.0 } else { 1.0 },
        })
        .collect()
}

#[test]
fn a_snapshot_restores_the_continuation_bit_for_bit() {
    let inst = nav2023();
    let mut env = plant(&inst);
    let acts = actions(env.max_bias());
    env.reset([0.2, 0.6]);
    for a in &acts[..3] {
        env.step(*a);
    }
    let snap = env.snapshot();
    let run = |env: &mut NavEnv| acts[3..].iter().map(|a| (env.step(*a), env.pose(), env.time())).collect::<Vec<_>>();
    let first = run(&mut env);
    // Restored into the same environment after it moved on, and into a fresh one.
    env.restore(&snap);
    let again = run(&mut env);
    let mut other = plant(&inst);
    other.restore(&snap);
    let elsewhere = run(&mut other);
    assert_eq!(first, again, "same environment");
    assert_eq!(first, elsewhere, "another environment of the same design");
}

/// The COM error of a model of `elements` × `steps` against the plant over six
/// periods of `acts`, as a fraction of the plant's displacement, and the heading error.
fn model_error(inst: &Instance, elements: usize, steps: usize, acts: &[Action]) -> (f64, f64) {
    let mut fine = plant(inst);
    let task = NavSettings { elements, steps_per_period: steps, ..NavSettings::default() };
    let mut model = NavEnv::from_instance(inst, task).unwrap();
    fine.reset([5.0, 5.0]);
    model.reset([5.0, 5.0]);
    for a in acts {
        fine.step(*a);
        model.step(*a);
    }
    let (p, q) = (fine.pose(), model.pose());
    let d = (p[0].powi(2) + p[1].powi(2)).sqrt();
    (((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt() / d, (p[2] - q[2]).abs())
}

#[test]
fn the_planning_model_is_a_coarse_copy_of_the_plant() {
    // The planner's default model (36 elements, 40 steps) smears the 4 mm links and
    // the chamber ends over 14 mm elements: docs/rl.md states its error (up to 7 % of
    // the displacement over six periods), which falls with more elements; with the
    // plant's 125 (an element boundary at every module and link end) what is left is
    // the time step's.
    let inst = nav2023();
    let s = MpcSettings::default();
    let bm = plant(&inst).max_bias();
    let cases = [
        ("straight", vec![Action { b1: 0.0, b2: 0.0, c: 1.0 }; 6]),
        ("fastest", vec![Action { b1: bm, b2: -0.5 * bm, c: 1.0 }; 6]),
        ("turning", vec![Action { b1: bm, b2: bm, c: -1.0 }; 6]),
        ("mixed", actions(bm)),
    ];
    for (what, acts) in &cases {
        let (e36, h36) = model_error(&inst, s.model_elements, s.model_steps, acts);
        let (e60, _) = model_error(&inst, 60, s.model_steps, acts);
        let (e125, h125) = model_error(&inst, 125, s.model_steps, acts);
        assert!(e36 <= 0.08 && h36 <= 0.25, "{what}: the 36-element model is off by {e36} of the way, {h36} rad");
        assert!(e60 < e36, "{what}: no convergence in the elements ({e36}, {e60})");
        assert!(e125 <= 0.035 && h125 <= 0.05, "{what}: 125 elements at 40 steps are off by {e125}, {h125} rad");
    }
}

#[test]
fn the_planner_reaches_the_fixed_target_deterministically() {
    let inst = nav2023();
    let task = NavSettings::default();
    let mut env = plant(&inst);
    let mut mpc = Mpc::new(&inst, MpcSettings::default(), &task).unwrap();
    let a = evaluation::episode(&mut env, &mut mpc, [0.0, 0.5], 7, true);
    assert!(a.success, "did not reach (0, 0.5 m): {a:?}");
    let [_, x, y, _] = *a.path.last().unwrap();
    assert!(((x).powi(2) + (y - 0.5).powi(2)).sqrt() <= 0.03);
    // Faster than Table 4.1's BER (0.0169 m/s) on this target.
    assert!(a.v_avg > 0.0169, "v_avg {}", a.v_avg);
    // The same decisions again, whatever the thread count.
    let b = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| evaluation::episode(&mut env, &mut mpc, [0.0, 0.5], 7, true));
    assert_eq!(a.actions, b.actions);
    assert_eq!(a.path, b.path);
}

#[test]
fn random_shooting_and_cem_are_seeded() {
    let inst = nav2023();
    let task = NavSettings::default();
    let mut env = plant(&inst);
    for c in [Candidates::Random { n: 8 }, Candidates::Cem { n: 6, elites: 2, iterations: 2 }] {
        let s = MpcSettings { candidates: c, horizon: 1, ..MpcSettings::default() };
        let mut mpc = Mpc::new(&inst, s, &task).unwrap();
        let run = |env: &mut NavEnv, mpc: &mut Mpc, seed: u64| {
            env.reset([0.4, 0.4]);
            mpc.begin(seed);
            (0..3)
                .map(|_| {
                    let a = mpc.act(env);
                    env.step(a);
                    a
                })
                .collect::<Vec<_>>()
        };
        let (a, b, c2) = (run(&mut env, &mut mpc, 1), run(&mut env, &mut mpc, 1), run(&mut env, &mut mpc, 2));
        assert_eq!(a, b, "{c:?}: same seed");
        assert_ne!(a, c2, "{c:?}: another seed");
    }
}

#[test]
fn every_perturbed_parameter_changes_the_trajectory() {
    let inst = nav2023();
    let mut env = plant(&inst);
    let acts = actions(env.max_bias());
    let mut run = |m: Mismatch| {
        env.set_mismatch(m);
        env.reset([1.0, 1.0]);
        acts.iter().map(|a| env.step(*a).state).collect::<Vec<_>>()
    };
    let nominal = run(Mismatch::default());
    assert_eq!(nominal, run(Mismatch::of(Parameter::MuF, 1.0)), "a factor of 1 is the nominal plant");
    let mut seen = Vec::new();
    for p in Parameter::ALL {
        let moved = run(Mismatch::of(p, 1.2));
        let dist =
            nominal.iter().zip(&moved).map(|(a, b)| (a[0] - b[0]).abs() + (a[1] - b[1]).abs()).fold(0.0, f64::max);
        assert!(dist > 1e-3, "{}: the trajectory moved only {dist} m", p.name());
        seen.push((p, moved));
    }
    // κ = K_b·Δp: a K_b error and a pressure-gain error are the same plant.
    let kb = &seen.iter().find(|s| s.0 == Parameter::KB).unwrap().1;
    let gain = &seen.iter().find(|s| s.0 == Parameter::Gain).unwrap().1;
    for (a, b) in kb.iter().zip(gain) {
        for k in 0..3 {
            assert!((a[k] - b[k]).abs() <= 1e-9, "K_b ×1.2 {a:?} vs gain ×1.2 {b:?}");
        }
    }
}

#[test]
fn the_protocol_scores_as_documented() {
    let targets = evaluation::half_ring_targets(200, 3);
    for g in &targets {
        let d = (g[0].powi(2) + g[1].powi(2)).sqrt();
        assert!((0.3..=1.0).contains(&d) && g[1] >= 0.0, "{g:?} off the half ring");
    }
    assert_eq!(targets, evaluation::half_ring_targets(200, 3));
    // Random actions rarely arrive: failures count at t_ep = 150 s.
    let inst = nav2023();
    let mut env = NavEnv::from_instance(&inst, NavSettings { time_limit: 20.0, ..NavSettings::default() }).unwrap();
    let eps = evaluation::evaluate(
        &mut env,
        &mut RandomPolicy::new(),
        &targets[..2],
        &[0],
        Mismatch::default(),
        &|_| {},
        &|| true,
    )
    .unwrap();
    let s = evaluation::score(&eps);
    for e in &eps {
        if !e.success {
            assert!((e.time - 20.0).abs() < 1e-9 && e.steps == 20);
        }
        let d0 = (e.target[0].powi(2) + e.target[1].powi(2)).sqrt();
        assert!((e.v_avg - d0 / e.time).abs() < 1e-12);
    }
    assert_eq!(s.episodes, 2);
    assert!((s.v_avg - (eps[0].v_avg + eps[1].v_avg) / 2.0).abs() < 1e-15);
}

#[test]
fn adaptation_finds_the_plants_k_b_and_mu_t() {
    // The planner models the nominal robot; the plants differ in K_b or μ_t by a factor
    // on the adaptation's grid. After a few periods the estimate is that factor, and
    // the other parameter stays nominal.
    let inst = nav2023();
    let task = NavSettings::default();
    let s = MpcSettings { adapt: true, ..MpcSettings::default() };
    let mut mpc = Mpc::new(&inst, s, &task).unwrap();
    let mut env = plant(&inst);
    for (p, f) in [(Parameter::KB, 0.8), (Parameter::MuT, 1.2), (Parameter::KB, 1.0)] {
        env.set_mismatch(Mismatch::of(p, f));
        env.reset([0.6, 0.6]);
        mpc.begin(0);
        for _ in 0..8 {
            let a = mpc.act(&env);
            env.step(a);
        }
        let est = mpc.adaptation.as_ref().unwrap().estimate;
        let other = if p == Parameter::KB { Parameter::MuT } else { Parameter::KB };
        assert_eq!(est.get(p), f, "{}: estimate {est:?}", p.name());
        assert_eq!(est.get(other), 1.0, "{}: estimate {est:?}", p.name());
    }
}
