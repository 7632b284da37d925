//! The navigation task as the learners see it: relabelled forward transitions are the
//! environment's own, and a reversed trial ends on its virtual goal with the history
//! rebuilt as documented.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use snakec_core::model::navigation::{NavEnv, NavSettings};
use snakec_rl::ber::back_steps;
use snakec_rl::nav::{NavTask, Targets};
use snakec_rl::task::{play, relabel, Direction, GoalEnv, Setup};

mod common;
use common::instance;

fn task() -> NavTask {
    let settings = NavSettings { elements: 32, steps_per_period: 20, time_limit: 12.0, ..NavSettings::default() };
    NavTask::new(NavEnv::from_instance(&instance(), settings).unwrap(), Targets::Fixed, 100)
}

#[test]
fn forward_relabelling_gives_the_environments_transitions() {
    let mut t = task();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    // Far targets (the time limit) and a near one where the design's wave goes (−x:
    // reached, so the success reward and the terminal flag are compared too).
    let mut reached = false;
    for goal in [[0.3, 0.4], [-0.3, 0.1], [-0.05, 0.0]] {
        let setup = Setup { start: vec![0.0; 3], goal: goal.to_vec() };
        let near = goal == [-0.05, 0.0];
        let trial = play(&mut t, &setup, &mut |_| {
            if near {
                vec![0.0, 0.0, 1.0]
            } else {
                vec![rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)]
            }
        });
        reached |= trial.success;
        let again = relabel(&t, &trial, &setup.goal, Direction::Forward);
        assert_eq!(again.len(), trial.transitions.len());
        for (a, b) in again.iter().zip(&trial.transitions) {
            assert_eq!(a.obs, b.obs);
            assert_eq!(a.next, b.next);
            assert_eq!(a.action, b.action);
            assert_eq!(a.terminal, b.terminal);
            assert!((a.reward - b.reward).abs() < 1e-12, "{} vs {}", a.reward, b.reward);
        }
    }
    assert!(reached, "the near target is reached, so the success branch was compared");
}

#[test]
fn a_reversed_trial_ends_on_the_start_with_the_history_rebuilt() {
    let mut t = task();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
    let setup = t.sample_setup(1, &mut rng);
    let trial = play(&mut t, &setup, &mut |_| vec![rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), 1.0]);
    let back = back_steps(&t, &trial);
    let last = back.last().unwrap();
    assert!(last.terminal && last.reward > 40.0, "the walk reaches s_0 and earns R_g: {}", last.reward);
    // It stops at the first state within the target radius of s_0.
    assert!(last.next[0].hypot(last.next[1]) <= 0.03);
    let n = trial.steps();
    // The first reversed step starts at s_T with no history, as a trial starts.
    assert_eq!(&back[0].obs[3..], &[0.0; 4]);
    // f(a) keeps the biases and flips c.
    assert_eq!(back[0].action, vec![trial.actions[n - 1][0], trial.actions[n - 1][1], -1.0]);
    // After it, s_{T−1} carries b(a_{T−1}) as its newest history.
    assert_eq!(back[0].next[3], trial.actions[n - 1][0]);
    assert_eq!(back[0].next[5], trial.actions[n - 1][1]);
    assert_eq!(back[0].next[4], 0.0);
}

#[test]
fn the_curriculum_opens_the_half_ring() {
    let mut t = task();
    t.targets = Targets::Random;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(4);
    // Early epochs: α within ψ of 0, π/2 or π; at the end, anywhere in [0, π].
    let early = t.psi(20);
    assert!((early - std::f64::consts::PI * 400.0 / 40_000.0).abs() < 1e-15, "ψ = πi²/(4n²)");
    for _ in 0..500 {
        let g = t.sample_setup(20, &mut rng).goal;
        let (d, a) = (g[0].hypot(g[1]), g[1].atan2(g[0]));
        assert!((0.3..=1.0).contains(&d));
        let near =
            [0.0, std::f64::consts::FRAC_PI_2, std::f64::consts::PI].iter().any(|c| (a - c).abs() <= early + 1e-12);
        assert!(near, "α = {a} is outside the opened areas");
    }
    let late: Vec<f64> = (0..2000).map(|_| t.sample_setup(100, &mut rng).goal).map(|g| g[1].atan2(g[0])).collect();
    let quarter = |lo: f64| late.iter().filter(|a| (lo..lo + std::f64::consts::FRAC_PI_4).contains(*a)).count();
    for q in 0..4 {
        let c = quarter(q as f64 * std::f64::consts::FRAC_PI_4);
        assert!((400..=600).contains(&c), "uniform over the half ring at the end: quarter {q} has {c} of 2000");
    }
}

#[test]
fn a_saved_policy_acts_as_the_trained_network() {
    use snakec_rl::config::{Algo, EnvConfig, Qty, TrainConfig};
    use snakec_rl::policy::Policy;
    use snakec_rl::store::Store;
    use snakec_rl::train::{Learner, Trainer};
    use snakec_rl::OffPolicy;
    for algo in [Algo::Ber, Algo::Ppo] {
        let cfg = TrainConfig {
            algo,
            epochs: 3,
            batch: 16,
            warmup: 16,
            updates_per_epoch: 5,
            env: EnvConfig {
                elements: 32,
                steps_per_period: 20,
                time_limit: Qty("8 s".into()),
                ..EnvConfig::default()
            },
            ..TrainConfig::default()
        };
        let mut t = Trainer::new(cfg, &instance()).unwrap();
        while !t.finished() {
            t.run_epoch();
        }
        let saved = Policy::from_store(&Store::from_bytes(&t.policy().to_bytes()).unwrap()).unwrap();
        assert_eq!(saved.algo, algo.name());
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        for _ in 0..20 {
            let obs: Vec<f64> = (0..7).map(|_| rng.random_range(-1.0..1.0)).collect();
            let want = match &t.learner {
                Learner::OffPolicy(r) => r.learner.act(&obs, false, &mut rng),
                Learner::Ppo(p) => p.act(&obs, false, &mut rng),
            };
            // The environment's state: Δθ in rad and the biases in Pa.
            let bm = saved.max_bias;
            let state =
                [obs[0], obs[1], obs[2] * std::f64::consts::PI, obs[3] * bm, obs[4] * bm, obs[5] * bm, obs[6] * bm];
            let got = saved.act_on(&state);
            for (g, w) in got.iter().zip(&want) {
                assert!((g - w).abs() < 1e-12, "{algo:?}: {got:?} vs {want:?}");
            }
        }
    }
}
