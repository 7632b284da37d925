//! Goal-conditioned tasks, as the learners and the replay components (HER, BER) see
//! them: an environment that plays trials, and the rules to rebuild a trial's
//! transitions for another goal or walked backwards.
//!
//! A trial is recorded as the task's own states s_0..s_T (the navigation task keeps
//! the COM pose, the bit-flip game its bits) and the actions a_0..a_{T−1} as the
//! learner emitted them. Observations are derived from those with a goal, which is
//! Alg. 1's `s ⊙ g`, history included, so one recorded trial can be seen towards
//! any goal and in either direction.

use crate::replay::Transition;
use rand::rngs::Xoshiro256PlusPlus;

/// Where a trial starts and what it pursues, in the task's state and goal spaces.
#[derive(Clone, Debug, PartialEq)]
pub struct Setup {
    pub start: Vec<f64>,
    pub goal: Vec<f64>,
}

/// A played trial.
#[derive(Clone, Debug, PartialEq)]
pub struct Trial {
    pub goal: Vec<f64>,
    /// s_0..s_T in the task's state space.
    pub states: Vec<Vec<f64>>,
    /// a_0..a_{T−1}, as the learner emitted them.
    pub actions: Vec<Vec<f64>>,
    /// The environment's own transitions, as played.
    pub transitions: Vec<Transition>,
    /// Σ of the rewards.
    pub ret: f64,
    pub success: bool,
}

impl Trial {
    pub fn steps(&self) -> usize {
        self.actions.len()
    }
}

/// Which way a recorded trial is walked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// As played: s_k → s_{k+1} under a_k.
    Forward,
    /// Back-stepped: s_{k+1} → s_k under f(a_k), from s_T to s_0 (Alg. 1's R_b).
    Reversed,
}

/// The relabelling rules of a goal-conditioned task.
pub trait GoalTask {
    fn obs_dim(&self) -> usize;
    fn act_dim(&self) -> usize;
    /// The goal that state `s` achieves (HER's achieved goal, BER's virtual goal).
    fn achieved(&self, s: &[f64]) -> Vec<f64>;
    /// Whether `s` is within the goal's neighbourhood.
    fn reached(&self, s: &[f64], goal: &[f64]) -> bool;
    /// The observation at state k of `trial` towards `goal`, walked in `dir` (which
    /// decides the action history the observation carries).
    fn observe(&self, trial: &Trial, k: usize, goal: &[f64], dir: Direction) -> Vec<f64>;
    /// The reward for arriving at state `to`, walked in `dir` towards `goal`.
    fn reward(&self, trial: &Trial, to: usize, goal: &[f64], dir: Direction) -> f64;
    /// f(a): the action whose transition undoes a's (eq 4.4–4.5).
    fn back_step(&self, a: &[f64]) -> Vec<f64>;
}

/// What the training loop needs from an environment.
pub trait GoalEnv: GoalTask {
    /// The setup of the next forward trial (Alg. 1's "sample a goal g with s_0").
    fn sample_setup(&mut self, epoch: usize, rng: &mut Xoshiro256PlusPlus) -> Setup;
    /// The backward trial's setup: s_0 and g swapped.
    fn swapped(&self, setup: &Setup) -> Setup;
    /// Starts a trial; returns its state s_0 and observation.
    fn reset(&mut self, setup: &Setup) -> (Vec<f64>, Vec<f64>);
    /// Plays one action: the new state and observation, the reward, whether the goal
    /// was reached (terminal) and whether the trial is over (terminal or time limit).
    fn step(&mut self, action: &[f64]) -> Step;
}

/// One environment step.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    pub state: Vec<f64>,
    pub obs: Vec<f64>,
    pub reward: f64,
    pub terminal: bool,
    pub done: bool,
}

/// Plays one trial with `policy`.
pub fn play<E: GoalEnv + ?Sized>(env: &mut E, setup: &Setup, policy: &mut dyn FnMut(&[f64]) -> Vec<f64>) -> Trial {
    let (s0, mut obs) = env.reset(setup);
    let mut trial = Trial {
        goal: setup.goal.clone(),
        states: vec![s0],
        actions: Vec::new(),
        transitions: Vec::new(),
        ret: 0.0,
        success: false,
    };
    loop {
        let a = policy(&obs);
        let st = env.step(&a);
        trial.transitions.push(Transition {
            obs: std::mem::take(&mut obs),
            action: a.clone(),
            reward: st.reward,
            next: st.obs.clone(),
            terminal: st.terminal,
        });
        trial.ret += st.reward;
        trial.success |= st.terminal;
        trial.states.push(st.state);
        trial.actions.push(a);
        obs = st.obs;
        if st.done {
            return trial;
        }
    }
}

/// The transitions of walking `trial` in `dir` towards `goal`, up to the first state
/// that reaches it. Forward towards the trial's own goal, they are the environment's
/// transitions (a test holds each task to that).
pub fn relabel<T: GoalTask + ?Sized>(task: &T, trial: &Trial, goal: &[f64], dir: Direction) -> Vec<Transition> {
    let n = trial.steps();
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let (from, to, action) = match dir {
            Direction::Forward => (i, i + 1, trial.actions[i].clone()),
            Direction::Reversed => (n - i, n - i - 1, task.back_step(&trial.actions[n - i - 1])),
        };
        let terminal = task.reached(&trial.states[to], goal);
        out.push(Transition {
            obs: task.observe(trial, from, goal, dir),
            action,
            reward: task.reward(trial, to, goal, dir),
            next: task.observe(trial, to, goal, dir),
            terminal,
        });
        if terminal {
            break;
        }
    }
    out
}
