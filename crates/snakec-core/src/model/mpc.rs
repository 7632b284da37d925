//! Model-predictive navigation: a controller for the chapter 4 task that plans on
//! snakec's own simulator instead of learning.
//!
//! Every period the planner copies the plant's episode into a pool of coarse models of
//! the design ([`NavEnv::sync`]: 36 elements and 40 steps per period by default, whose
//! displacement stays within 1 % of the default resolution; a test holds that), rolls
//! every candidate action out on its own copy for `horizon` periods, and plays the
//! first period of the best. A candidate is one eq 4.10 action held over the horizon:
//! holding is what a period-long action means to the robot, and it keeps the search
//! three-dimensional whatever the horizon. The score is the rollout's return under the
//! task's own reward (eq 4.13–4.14: distance, deflection and the success reward), so the
//! planner optimises what the learners are trained on.
//!
//! With `adapt`, the planner also re-fits K_b and μ_t of its models online
//! ([`Adaptation`]): after every period it replays the action it chose from where the
//! plant was, on models with each parameter scaled by a factor from
//! [`ADAPT_FACTORS`], and keeps the factors whose prediction matched the plant's COM
//! motion best (a running, forgetting sum of squared errors). K_b is fitted first, then
//! μ_t with K_b at its estimate.
//!
//! Candidates ([`Candidates`]): a grid over (b_a1, b_a2) for both wave directions,
//! random shooting, or the cross-entropy method. Random candidates always include the
//! previous action (a warm start). The rollouts run in parallel (rayon); the draws are
//! made before them, from one seeded generator, so decisions do not depend on the
//! thread count.

use super::evaluation::{episode_while, Episode};
use super::navigation::{Action, Mismatch, NavEnv, NavSettings, NavSnapshot, Parameter};
use super::Instance;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;

/// How the planner proposes actions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Candidates {
    /// (b_a1, b_a2) on a k × k grid over [−b_m, b_m]², each with c = ±1: 2k² actions.
    Grid { per_axis: usize },
    /// The previous action and n − 1 uniform draws (c = ±1 with even odds).
    Random { n: usize },
    /// The cross-entropy method: rounds of n draws from a Gaussian over (b_a1, b_a2)
    /// and a coin for c, refitted to the best `elites`; the first round is centred on
    /// the previous action.
    Cem { n: usize, elites: usize, iterations: usize },
}

/// The candidate sets by name, as the CLI and Python choose them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CandidateKind {
    Grid,
    Random,
    Cem,
}

impl CandidateKind {
    pub const ALL: [CandidateKind; 3] = [CandidateKind::Grid, CandidateKind::Random, CandidateKind::Cem];

    pub fn name(self) -> &'static str {
        match self {
            CandidateKind::Grid => "grid",
            CandidateKind::Random => "random",
            CandidateKind::Cem => "cem",
        }
    }

    pub fn from_name(name: &str) -> Option<CandidateKind> {
        CandidateKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

impl Candidates {
    /// A candidate set from the user's options: `count` is the grid's values per axis
    /// (default 3) or the draws per round (default 50 for random shooting, 20 for
    /// CEM); `elites` and `iterations` are CEM's, and must be left at their defaults
    /// (`None`) otherwise.
    pub fn new(
        kind: CandidateKind,
        count: Option<usize>,
        elites: Option<usize>,
        iterations: Option<usize>,
    ) -> Result<Candidates, String> {
        if count == Some(0) {
            return Err("the candidate count must be at least 1".into());
        }
        if kind != CandidateKind::Cem && (elites.is_some() || iterations.is_some()) {
            return Err(format!("elites and iterations belong to the cem planner, not to {}", kind.name()));
        }
        Ok(match kind {
            CandidateKind::Grid => Candidates::Grid { per_axis: count.unwrap_or(3) },
            CandidateKind::Random => Candidates::Random { n: count.unwrap_or(50) },
            CandidateKind::Cem => {
                let n = count.unwrap_or(20);
                let (elites, iterations) = (elites.unwrap_or(5.min(n)), iterations.unwrap_or(3));
                if iterations == 0 {
                    return Err("the cem planner needs at least 1 iteration".into());
                }
                if elites == 0 || elites > n {
                    return Err(format!("the cem planner needs 1..={n} elites, not {elites}"));
                }
                Candidates::Cem { n, elites, iterations }
            }
        })
    }

    /// Rollouts per round (the size of the model pool).
    fn round_size(self) -> usize {
        match self {
            Candidates::Grid { per_axis } => 2 * per_axis.max(1).pow(2),
            Candidates::Random { n } | Candidates::Cem { n, .. } => n.max(1),
        }
    }

    /// Rollouts per decision.
    pub fn per_decision(self) -> usize {
        match self {
            Candidates::Cem { n, iterations, .. } => n.max(1) * iterations.max(1),
            c => c.round_size(),
        }
    }

    /// The name the CLI and the tables use.
    pub fn name(self) -> &'static str {
        match self {
            Candidates::Grid { .. } => "grid",
            Candidates::Random { .. } => "random",
            Candidates::Cem { .. } => "cem",
        }
    }
}

/// The planner's settings; `Default` is the configuration docs/rl.md reports.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MpcSettings {
    pub candidates: Candidates,
    /// Periods each candidate is rolled out for.
    pub horizon: usize,
    /// Discount of the rollout return per period.
    pub discount: f64,
    /// w1 and w2 of eq 4.13 in the planner's score. The task's own (−0.15, −1) favour
    /// facing the target over closing on it: planned with them, the robot arrives at
    /// about 0.022 m/s; with (−1, −0.3) at about 0.032 (docs/rl.md).
    pub w1: f64,
    pub w2: f64,
    pub seed: u64,
    /// Resolution of the planning model: body elements and steps per period.
    pub model_elements: usize,
    pub model_steps: usize,
    /// Re-fit K_b and μ_t of the models online from the plant's observed motion.
    pub adapt: bool,
}

/// The factors on K_b and μ_t that adaptation chooses among.
pub const ADAPT_FACTORS: [f64; 7] = [0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3];

/// Forgetting factor of the adaptation's running error, per period.
const ADAPT_MEMORY: f64 = 0.8;

/// The online fit of K_b and μ_t: where the plant was at the last decision, what was
/// played, and each factor's running prediction error.
pub struct Adaptation {
    /// One model per factor.
    models: Vec<NavEnv>,
    last: Option<(NavSnapshot, Action)>,
    errors: [[f64; ADAPT_FACTORS.len()]; 2],
    /// The current estimate (the factors the planning models use).
    pub estimate: Mismatch,
}

impl Adaptation {
    /// Scores each factor of one parameter by replaying the last period, and returns the best.
    fn fit(&mut self, p: Parameter, k: usize, plant: &NavEnv) -> f64 {
        let Some((snap, a)) = &self.last else { return self.estimate.get(p) };
        let seen = plant.pose();
        let est = self.estimate;
        let errs: Vec<f64> = self
            .models
            .par_iter_mut()
            .zip(ADAPT_FACTORS.par_iter())
            .map(|(m, &f)| {
                m.set_mismatch(est.with(p, f));
                m.restore(snap);
                m.step(*a);
                let q = m.pose();
                // Position error plus the heading error over half a body length.
                let half = 0.25;
                (q[0] - seen[0]).powi(2) + (q[1] - seen[1]).powi(2) + (half * (q[2] - seen[2])).powi(2)
            })
            .collect();
        let mut best = 0;
        for (i, e) in errs.iter().enumerate() {
            self.errors[k][i] = ADAPT_MEMORY * self.errors[k][i] + e;
            if self.errors[k][i] < self.errors[k][best] {
                best = i;
            }
        }
        ADAPT_FACTORS[best]
    }
}

impl Default for MpcSettings {
    fn default() -> Self {
        MpcSettings {
            candidates: Candidates::Grid { per_axis: 3 },
            horizon: 3,
            discount: 1.0,
            w1: -1.0,
            w2: -0.3,
            seed: 0,
            model_elements: 36,
            model_steps: 40,
            adapt: false,
        }
    }
}

/// The planner: the design's coarse models and the generator of its draws.
pub struct Mpc {
    pub settings: MpcSettings,
    models: Vec<NavEnv>,
    rng: Xoshiro256PlusPlus,
    last: Action,
    /// Model periods simulated so far (the planning cost, machine-independent).
    pub model_periods: u64,
    pub adaptation: Option<Adaptation>,
}

impl Mpc {
    /// The planner of a design, for the task `task` (its reward and target radius; its
    /// resolution is replaced by the model's).
    pub fn new(inst: &Instance, settings: MpcSettings, task: &NavSettings) -> Result<Mpc, String> {
        if settings.horizon == 0 {
            return Err("the planning horizon must be at least one period".into());
        }
        if let Candidates::Cem { n, elites, .. } = settings.candidates {
            if elites == 0 || elites > n {
                return Err(format!("the cross-entropy method needs 1..={n} elites, not {elites}"));
            }
        }
        let model = NavSettings {
            elements: settings.model_elements,
            steps_per_period: settings.model_steps,
            // The model's clock never ends an episode: the plant's does.
            time_limit: f64::INFINITY,
            w1: settings.w1,
            w2: settings.w2,
            ..task.clone()
        };
        let models = (0..settings.candidates.round_size())
            .map(|_| NavEnv::from_instance(inst, model.clone()))
            .collect::<Result<_, _>>()?;
        let adaptation = if settings.adapt {
            let models =
                ADAPT_FACTORS.iter().map(|_| NavEnv::from_instance(inst, model.clone())).collect::<Result<_, _>>()?;
            Some(Adaptation {
                models,
                last: None,
                errors: [[0.0; ADAPT_FACTORS.len()]; 2],
                estimate: Mismatch::default(),
            })
        } else {
            None
        };
        Ok(Mpc {
            adaptation,
            settings,
            models,
            rng: Xoshiro256PlusPlus::seed_from_u64(settings.seed),
            last: Action { b1: 0.0, b2: 0.0, c: 1.0 },
            model_periods: 0,
        })
    }

    /// Starts an episode: the generator restarts from `seed`, the warm start from rest.
    pub fn begin(&mut self, seed: u64) {
        self.settings.seed = seed;
        self.rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        self.last = Action { b1: 0.0, b2: 0.0, c: 1.0 };
        if let Some(ad) = &mut self.adaptation {
            ad.last = None;
            ad.errors = [[0.0; ADAPT_FACTORS.len()]; 2];
            ad.estimate = Mismatch::default();
        }
        self.set_models(Mismatch::default());
    }

    /// Makes every planning model the plant `m`.
    fn set_models(&mut self, m: Mismatch) {
        for model in &mut self.models {
            if model.mismatch() != m {
                model.set_mismatch(m);
            }
        }
    }

    /// Updates the K_b and μ_t estimate from the period the plant just played.
    fn adapt(&mut self, plant: &NavEnv) {
        let Some(ad) = &mut self.adaptation else { return };
        if ad.last.is_some() {
            let kb = ad.fit(Parameter::KB, 0, plant);
            ad.estimate = ad.estimate.with(Parameter::KB, kb);
            let mu = ad.fit(Parameter::MuT, 1, plant);
            ad.estimate = ad.estimate.with(Parameter::MuT, mu);
            self.model_periods += 2 * ADAPT_FACTORS.len() as u64;
        }
        let est = ad.estimate;
        self.set_models(est);
    }

    /// Remembers where the plant is and what it will play, for the next fit.
    fn remember(&mut self, plant: &NavEnv, a: Action) {
        let Some(ad) = &mut self.adaptation else { return };
        let anchor = &mut ad.models[0];
        anchor.set_mismatch(Mismatch::default());
        anchor.sync(plant);
        ad.last = Some((anchor.snapshot(), a));
    }

    /// With adaptation, the fitted factors on K_b and μ_t.
    pub fn fitted(&self) -> Option<[f64; 2]> {
        self.adaptation.as_ref().map(|a| [a.estimate.k_b, a.estimate.mu_t])
    }

    /// b_m of the model, Pa.
    fn max_bias(&self) -> f64 {
        self.models[0].max_bias()
    }

    /// The action for the plant's next period.
    pub fn act(&mut self, plant: &NavEnv) -> Action {
        self.adapt(plant);
        let bm = self.max_bias();
        let best = match self.settings.candidates {
            Candidates::Grid { per_axis } => {
                let k = per_axis.max(1);
                let axis = |i: usize| if k == 1 { 0.0 } else { bm * (2.0 * i as f64 / (k - 1) as f64 - 1.0) };
                let cands: Vec<Action> = (0..2 * k * k)
                    .map(|j| Action { b1: axis(j / k % k), b2: axis(j % k), c: if j < k * k { 1.0 } else { -1.0 } })
                    .collect();
                self.best_of(plant, &cands).0
            }
            Candidates::Random { n } => {
                let mut cands = vec![self.last];
                cands.extend((1..n.max(1)).map(|_| self.uniform(bm)));
                self.best_of(plant, &cands).0
            }
            Candidates::Cem { n, elites, iterations } => self.cem(plant, n, elites, iterations, bm),
        };
        self.last = best;
        self.remember(plant, best);
        best
    }

    fn uniform(&mut self, bm: f64) -> Action {
        let b1 = self.rng.random_range(-bm..=bm);
        let b2 = self.rng.random_range(-bm..=bm);
        Action { b1, b2, c: if self.rng.random_bool(0.5) { 1.0 } else { -1.0 } }
    }

    fn cem(&mut self, plant: &NavEnv, n: usize, elites: usize, iterations: usize, bm: f64) -> Action {
        let (mut mean, mut sd, mut p_fwd) = ([self.last.b1, self.last.b2], [bm; 2], 0.5);
        let mut best = (self.last, f64::NEG_INFINITY);
        for _ in 0..iterations.max(1) {
            let cands: Vec<Action> = (0..n.max(1))
                .map(|_| {
                    let mut draw = |m: f64, s: f64| {
                        let z: f64 = Normal::new(0.0, 1.0).map_or(0.0, |d| d.sample(&mut self.rng));
                        (m + s * z).clamp(-bm, bm)
                    };
                    let (b1, b2) = (draw(mean[0], sd[0]), draw(mean[1], sd[1]));
                    Action { b1, b2, c: if self.rng.random_bool(p_fwd) { 1.0 } else { -1.0 } }
                })
                .collect();
            let (_, scores) = self.best_of(plant, &cands);
            let mut order: Vec<usize> = (0..cands.len()).collect();
            // Best first; ties keep the draw order, so the choice is deterministic.
            order.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]).then(a.cmp(&b)));
            if scores[order[0]] > best.1 {
                best = (cands[order[0]], scores[order[0]]);
            }
            let elite: Vec<Action> = order[..elites.min(order.len())].iter().map(|&i| cands[i]).collect();
            let e = elite.len() as f64;
            for (k, get) in [|a: &Action| a.b1, |a: &Action| a.b2].iter().enumerate() {
                let m = elite.iter().map(get).sum::<f64>() / e;
                let v = elite.iter().map(|a| (get(a) - m).powi(2)).sum::<f64>() / e;
                mean[k] = m;
                // A floor keeps the search alive (5 % of b_m).
                sd[k] = v.sqrt().max(0.05 * bm);
            }
            p_fwd = (elite.iter().filter(|a| a.c >= 0.0).count() as f64 / e).clamp(0.05, 0.95);
        }
        best.0
    }

    /// The best candidate (the first of equals) and every candidate's score.
    fn best_of(&mut self, plant: &NavEnv, cands: &[Action]) -> (Action, Vec<f64>) {
        let (horizon, discount) = (self.settings.horizon, self.settings.discount);
        let scores: Vec<(f64, u64)> = self
            .models
            .par_iter_mut()
            .zip(cands.par_iter())
            .map(|(m, &a)| rollout(m, plant, a, horizon, discount))
            .collect();
        self.model_periods += scores.iter().map(|s| s.1).sum::<u64>();
        let scores: Vec<f64> = scores.into_iter().map(|s| s.0).collect();
        let mut best = 0;
        for (i, s) in scores.iter().enumerate() {
            if *s > scores[best] {
                best = i;
            }
        }
        (cands[best], scores)
    }
}

/// A closed-loop run to one target, as `snakec navigate` reports it.
pub struct Navigation {
    pub episode: Episode,
    /// The plant's task (the design's `[simulation]` resolution).
    pub task: NavSettings,
    pub settings: MpcSettings,
    /// b_m, Pa.
    pub max_bias: f64,
    /// Model periods the planner simulated.
    pub model_periods: u64,
    /// With adaptation, the fitted factors on K_b and μ_t.
    pub fitted: Option<[f64; 2]>,
    /// The body at the start and at the end (element midpoints).
    pub bodies: [Vec<[f64; 2]>; 2],
}

/// Drives a design's robot from the origin to `target` with the planner, on the plant
/// of [`NavSettings::for_design`]. `keep_going` is asked before every period; `Ok(None)`
/// if it said no. Errors: a design that cannot navigate, a target inside the arrival
/// radius, or settings the planner refuses.
pub fn navigate(
    inst: &Instance,
    settings: MpcSettings,
    target: [f64; 2],
    keep_going: &dyn Fn() -> bool,
) -> Result<Option<Navigation>, String> {
    let task = NavSettings::for_design(&inst.design);
    let mut plant = NavEnv::from_instance(inst, task.clone())
        .map_err(|e| format!("{e}; see docs/rl.md for what navigation needs"))?;
    let mut mpc = Mpc::new(inst, settings, &task)?;
    let d0 = (target[0].powi(2) + target[1].powi(2)).sqrt();
    if !d0.is_finite() || d0 <= task.target_radius {
        return Err(format!(
            "the target is {:.0} mm from the start, {}",
            d0 * 1e3,
            if d0.is_finite() {
                format!("inside the {:.0} mm neighbourhood that counts as arrived", task.target_radius * 1e3)
            } else {
                "not a finite distance".into()
            }
        ));
    }
    plant.reset(target);
    let start = plant.sim.body_points();
    let Some(episode) = episode_while(&mut plant, &mut mpc, target, settings.seed, true, keep_going) else {
        return Ok(None);
    };
    Ok(Some(Navigation {
        episode,
        task,
        settings: mpc.settings,
        max_bias: plant.max_bias(),
        model_periods: mpc.model_periods,
        fitted: mpc.fitted(),
        bodies: [start, plant.sim.body_points()],
    }))
}

/// The discounted return of holding `a` for `horizon` periods from the plant's state,
/// and the periods simulated.
fn rollout(model: &mut NavEnv, plant: &NavEnv, a: Action, horizon: usize, discount: f64) -> (f64, u64) {
    model.sync(plant);
    let (mut ret, mut w, mut periods) = (0.0, 1.0, 0);
    for _ in 0..horizon {
        let r = model.step(a);
        periods += 1;
        ret += w * r.reward;
        w *= discount;
        if r.done {
            break;
        }
    }
    (ret, periods)
}
