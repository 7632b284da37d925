//! The replay buffer: a ring of transitions in flat columns, sampled uniformly.

use nalgebra::DMatrix;
use rand::rngs::Xoshiro256PlusPlus;
use rand::RngExt;

/// One transition (s, a, r, s′, terminal). `terminal` means the task ended there (a
/// goal reached), so the learner does not bootstrap; a time limit is not terminal.
#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    pub obs: Vec<f64>,
    pub action: Vec<f64>,
    pub reward: f64,
    pub next: Vec<f64>,
    pub terminal: bool,
}

/// A mini-batch, one sample per column.
#[derive(Clone, Debug, PartialEq)]
pub struct Batch {
    pub obs: DMatrix<f64>,
    pub action: DMatrix<f64>,
    pub reward: Vec<f64>,
    pub next: DMatrix<f64>,
    /// 1 where the transition is terminal.
    pub terminal: Vec<f64>,
}

impl Batch {
    pub fn len(&self) -> usize {
        self.reward.len()
    }

    pub fn is_empty(&self) -> bool {
        self.reward.is_empty()
    }

    /// An empty batch of `n` samples, filled by [`Replay::copy_into`].
    pub fn zeros(obs_dim: usize, act_dim: usize, n: usize) -> Batch {
        Batch {
            obs: DMatrix::zeros(obs_dim, n),
            action: DMatrix::zeros(act_dim, n),
            reward: vec![0.0; n],
            next: DMatrix::zeros(obs_dim, n),
            terminal: vec![0.0; n],
        }
    }
}

/// A bounded ring of transitions; the oldest is overwritten when full.
#[derive(Clone, Debug, PartialEq)]
pub struct Replay {
    pub obs_dim: usize,
    pub act_dim: usize,
    pub capacity: usize,
    /// Where the next transition goes.
    pub head: usize,
    pub len: usize,
    pub obs: Vec<f64>,
    pub action: Vec<f64>,
    pub reward: Vec<f64>,
    pub next: Vec<f64>,
    pub terminal: Vec<f64>,
}

impl Replay {
    pub fn new(obs_dim: usize, act_dim: usize, capacity: usize) -> Replay {
        assert!(capacity > 0, "a replay buffer needs room");
        Replay {
            obs_dim,
            act_dim,
            capacity,
            head: 0,
            len: 0,
            obs: Vec::new(),
            action: Vec::new(),
            reward: Vec::new(),
            next: Vec::new(),
            terminal: Vec::new(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn push(&mut self, t: &Transition) {
        assert_eq!(t.obs.len(), self.obs_dim, "observation size");
        assert_eq!(t.next.len(), self.obs_dim, "observation size");
        assert_eq!(t.action.len(), self.act_dim, "action size");
        let term = if t.terminal { 1.0 } else { 0.0 };
        if self.len < self.capacity {
            // Grows as filled, so that a large capacity costs nothing until used.
            self.obs.extend_from_slice(&t.obs);
            self.action.extend_from_slice(&t.action);
            self.reward.push(t.reward);
            self.next.extend_from_slice(&t.next);
            self.terminal.push(term);
            self.len += 1;
        } else {
            let (i, o, a) = (self.head, self.obs_dim, self.act_dim);
            self.obs[i * o..(i + 1) * o].copy_from_slice(&t.obs);
            self.action[i * a..(i + 1) * a].copy_from_slice(&t.action);
            self.reward[i] = t.reward;
            self.next[i * o..(i + 1) * o].copy_from_slice(&t.next);
            self.terminal[i] = term;
        }
        self.head = (self.head + 1) % self.capacity;
    }

    /// Transition `i` (0 ≤ i < len, in storage order).
    pub fn get(&self, i: usize) -> Transition {
        let (o, a) = (self.obs_dim, self.act_dim);
        Transition {
            obs: self.obs[i * o..(i + 1) * o].to_vec(),
            action: self.action[i * a..(i + 1) * a].to_vec(),
            reward: self.reward[i],
            next: self.next[i * o..(i + 1) * o].to_vec(),
            terminal: self.terminal[i] > 0.5,
        }
    }

    /// Copies transition `i` into column `col` of `b`.
    pub fn copy_into(&self, i: usize, b: &mut Batch, col: usize) {
        let (o, a) = (self.obs_dim, self.act_dim);
        b.obs.column_mut(col).copy_from_slice(&self.obs[i * o..(i + 1) * o]);
        b.action.column_mut(col).copy_from_slice(&self.action[i * a..(i + 1) * a]);
        b.reward[col] = self.reward[i];
        b.next.column_mut(col).copy_from_slice(&self.next[i * o..(i + 1) * o]);
        b.terminal[col] = self.terminal[i];
    }

    /// `n` transitions drawn uniformly with replacement.
    pub fn sample(&self, n: usize, rng: &mut Xoshiro256PlusPlus) -> Batch {
        assert!(!self.is_empty(), "sampling an empty replay buffer");
        let mut b = Batch::zeros(self.obs_dim, self.act_dim, n);
        for col in 0..n {
            self.copy_into(rng.random_range(0..self.len), &mut b, col);
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn t(k: f64) -> Transition {
        Transition { obs: vec![k, -k], action: vec![k], reward: k, next: vec![k + 1.0, 0.0], terminal: k > 2.5 }
    }

    #[test]
    fn the_ring_keeps_the_newest() {
        let mut r = Replay::new(2, 1, 3);
        for k in 0..5 {
            r.push(&t(k as f64));
        }
        let mut kept: Vec<f64> = (0..r.len).map(|i| r.get(i).reward).collect();
        kept.sort_by(f64::total_cmp);
        assert_eq!(kept, vec![2.0, 3.0, 4.0]);
        assert_eq!(r.get(0), t(3.0), "slot 0 was overwritten by the fourth push");
    }

    #[test]
    fn a_sample_holds_whole_transitions() {
        let mut r = Replay::new(2, 1, 10);
        for k in 0..6 {
            r.push(&t(k as f64));
        }
        let b = r.sample(50, &mut Xoshiro256PlusPlus::seed_from_u64(1));
        for c in 0..b.len() {
            let k = b.reward[c];
            assert_eq!(b.obs.column(c).as_slice(), &[k, -k]);
            assert_eq!(b.next[(0, c)], k + 1.0);
            assert_eq!(b.terminal[c], if k > 2.5 { 1.0 } else { 0.0 });
        }
    }
}
