//! BER on the bit-flip game: its back-step transitions are the true reverse ones, and
//! DQN+BER learns n = 4 completely within a stated budget.

use rand::rngs::Xoshiro256PlusPlus;
use rand::RngExt;
use rand::SeedableRng;
use snakec_rl::ber::back_steps;
use snakec_rl::bitflip::{BitFlip, Study};
use snakec_rl::task::{play, GoalEnv, Setup};

#[test]
fn back_step_transitions_are_the_true_reverse_transitions() {
    let mut env = BitFlip::new(6);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    for _ in 0..50 {
        let setup = env.sample_setup(1, &mut rng);
        let trial = play(&mut env, &setup, &mut |_| vec![rng.random_range(0..6) as f64]);
        let back = back_steps(&env, &trial);
        assert!(!back.is_empty());
        for (i, t) in back.iter().enumerate() {
            // Play the back-step action from the state it starts at, towards s_0.
            let k = trial.steps() - i;
            let mut truth = BitFlip::new(6);
            truth.reset(&Setup { start: trial.states[k].clone(), goal: trial.states[0].clone() });
            let st = truth.step(&t.action);
            assert_eq!(st.state, trial.states[k - 1], "f(a) = a undoes the flip");
            assert_eq!(st.obs, t.next);
            assert_eq!(st.reward, t.reward);
            assert_eq!(st.terminal, t.terminal);
        }
        assert!(back.last().unwrap().terminal, "a reversed trial reaches its virtual goal s_0");
    }
}

#[test]
fn dqn_with_ber_solves_four_bits() {
    // Budget: 300 epochs (each a trial of at most 4 flips and 16 updates); 3 seeds.
    for seed in 0..3 {
        let study = Study { test_every: 50, test_trials: 100, ..Study::new(4, true, 300, seed) };
        let (_, tests) = study.train();
        let last = tests.last().unwrap().1;
        assert_eq!(last, 1.0, "seed {seed}: greedy success {last} after 300 epochs; tests {tests:?}");
    }
}
