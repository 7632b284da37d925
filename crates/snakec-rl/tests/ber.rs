//! BER's purification and the learners' determinism: P_b and P_t,b follow the schedule,
//! no back-step sample is drawn after it ends, and a run is a function of its seed.

use rand::rngs::Xoshiro256PlusPlus;
use rand::SeedableRng;
use snakec_rl::ber::{Ber, Schedule};
use snakec_rl::bitflip::Study;
use snakec_rl::offpolicy::Memory;
use snakec_rl::replay::Transition;
use snakec_rl::store::{Persist, Store};

fn marked(reward: f64) -> Transition {
    Transition { obs: vec![0.0], action: vec![0.0], reward, next: vec![0.0], terminal: false }
}

#[test]
fn batches_mix_the_buffers_by_the_schedule_and_stop_at_its_end() {
    let s = Schedule { p0: 0.5, decay: 0.002, until: 2500 };
    let mut ber = Ber::new(1, 1, 100, s, s);
    // R_f holds reward 0, R_b reward 1: a batch's mean reward is its share from R_b.
    for _ in 0..10 {
        ber.forward.push(&marked(0.0));
        ber.back.push(&marked(1.0));
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
    for epoch in [1, 300, 1000, 2500] {
        let n = 20_000;
        let b = ber.sample_batch(n, epoch, &mut rng);
        let share = b.reward.iter().sum::<f64>() / n as f64;
        let p = 0.5 * (-0.002 * epoch as f64).exp();
        let sigma = (p * (1.0 - p) / n as f64).sqrt();
        assert!((share - p).abs() < 5.0 * sigma + 1e-4, "epoch {epoch}: share {share} against P_t,b {p}");
    }
    for epoch in [2501, 3000, 10_000] {
        let b = ber.sample_batch(5000, epoch, &mut rng);
        assert!(b.reward.iter().all(|r| *r == 0.0), "epoch {epoch}: a back-step sample after the schedule ended");
        assert!(!ber.wants_backward(epoch, &mut rng));
    }
}

#[test]
fn backward_trials_and_back_steps_stop_with_the_schedule() {
    // The bit-flip study with the schedule ending at epoch 40.
    let study = Study { ber_until: 40, ..Study::new(5, true, 80, 1) };
    let mut run = study.start();
    let mut env = snakec_rl::bitflip::BitFlip::new(5);
    let mut back_len = Vec::new();
    while run.epoch < 80 {
        let (log, _) = run.run_epoch(&mut env);
        assert_eq!(log.p_b, if log.epoch <= 40 { 1.0 } else { 0.0 });
        assert_eq!(log.backward, log.epoch <= 40, "P_b = 1 until the end, 0 after");
        let Memory::Ber(b) = &run.memory else { unreachable!() };
        back_len.push(b.back.len);
    }
    assert!(back_len[39] > 0);
    assert!(back_len[40..].iter().all(|l| *l == back_len[39]), "R_b no longer grows after epoch 40");
}

#[test]
fn a_run_is_a_function_of_its_seed_and_resumes_exactly() {
    let study = Study::new(5, true, 60, 3);
    let (a, _) = study.train();
    let (b, _) = study.train();
    assert_eq!(a, b, "same seed, same run");
    let (c, _) = Study::new(5, true, 60, 4).train();
    assert_ne!(a, c, "another seed, another run");
    // 30 epochs, a checkpoint through the safetensors bytes, a fresh run loaded from it,
    // 30 more: the logs and every parameter equal the straight run's.
    let mut straight = study.start();
    let mut env = snakec_rl::bitflip::BitFlip::new(5);
    let logs: Vec<_> = (0..60).map(|_| straight.run_epoch(&mut env).0).collect();
    let mut first = study.start();
    let mut env = snakec_rl::bitflip::BitFlip::new(5);
    for _ in 0..30 {
        first.run_epoch(&mut env);
    }
    let mut s = Store::default();
    first.save("run", &mut s);
    let bytes = s.to_bytes();
    let mut resumed = study.start();
    resumed.load("run", &Store::from_bytes(&bytes).unwrap()).unwrap();
    let mut env = snakec_rl::bitflip::BitFlip::new(5);
    let rest: Vec<_> = (0..30).map(|_| resumed.run_epoch(&mut env).0).collect();
    assert_eq!(&logs[30..], &rest[..]);
    assert_eq!(resumed, straight);
}
