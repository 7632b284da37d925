//! Drive waveforms: the gauge pressure of each air path over time.
//!
//! - piecewise-linear (§2.2, Fig 2.9): with P paths the period has P sample times
//!   t_q = qT/P; path k is at p_m for half of them and at 0 for the rest, starting one
//!   sample later than path k-1 (`lag`) or earlier (`lead`); linear in between;
//! - sinusoidal with bias (eq 4.9): p_k = p_m/2·(1 + sin(c·2πt/T + (k−1)·2π/P)) + b_k,
//!   with c = −1 for `lag` (path k+1 lags path k by T/P, as in Fig 2.9) and c = +1 for
//!   `lead`. Eq 4.9 as printed swings p_m·sin about the bias and so would command
//!   negative gauge pressures, which a valve cannot make; written about p_m/2 it never
//!   goes below the bias (≥ 0), peaks at p_m + b_k, and opposing paths (k, k+2) still
//!   differ by p_m·sin, so Δp of eq 4.6 keeps its shape.
//! - the bias of eq 4.9 ramps linearly over one actuation period from its previous
//!   value b_pre to the new b ([`bias_ramp`]); eq 4.11 splits the action's two signed
//!   biases onto the paths ([`action_biases`]).
//!
//! Steering adds the bias to path 2 (left) or path 4 (right), §3.2.4, which is eq 4.11
//! with b_a,2 > 0 (left) or < 0 (right).
//!
//! [`Drive`] gathers the pressure drives of every family (planar waves, the spiral
//! allocation of eq 5.28) behind one per-channel interface for the firmware and plots.

use super::allocation::SpiralAllocation;
use crate::design::{Body, Design, Phase, Steer, WaveKind, Waveform};
use std::f64::consts::TAU;

/// A pressure drive for `paths` air paths.
#[derive(Clone, Debug)]
pub struct PressureDrive {
    pub kind: WaveKind,
    pub paths: usize,
    pub amplitude: f64,
    pub period: f64,
    pub phase: Phase,
    pub steer: Steer,
    pub bias: f64,
}

impl PressureDrive {
    /// The drive of a planar design, or `None` if it is not driven by pressures.
    pub fn planar(w: &Waveform, paths: usize) -> Option<PressureDrive> {
        matches!(w.kind, WaveKind::PiecewiseLinear | WaveKind::Sinusoidal).then(|| PressureDrive {
            kind: w.kind,
            paths,
            amplitude: w.amplitude,
            period: w.period,
            phase: w.phase,
            steer: w.steer,
            bias: w.bias,
        })
    }

    /// c of eq 4.9: −1 for `lag`, +1 for `lead`.
    pub fn c(&self) -> f64 {
        -self.phase.sign()
    }

    /// The same drive with the opposite phase: the wave runs the other way.
    pub fn reversed(&self) -> PressureDrive {
        PressureDrive { phase: self.phase.reversed(), ..self.clone() }
    }

    /// The 1-based path that carries the steering bias, if any.
    pub fn bias_path(&self) -> Option<usize> {
        match self.steer {
            Steer::None => None,
            Steer::Left => Some(2),
            Steer::Right => Some(4),
        }
        .filter(|&k| k <= self.paths)
    }

    /// Gauge pressure of path `k` (1-based) at time `t` without any bias, Pa.
    pub fn base(&self, k: usize, t: f64) -> f64 {
        self.base_and_rate(k, t).0
    }

    /// Gauge pressure of path `k` (1-based) at time `t` with the design's steady
    /// steering bias, Pa.
    pub fn pressure(&self, k: usize, t: f64) -> f64 {
        self.pressure_and_rate(k, t).0
    }

    /// [`pressure`](Self::pressure) and [`rate`](Self::rate) together (see
    /// [`base_and_rate`](Self::base_and_rate)).
    pub fn pressure_and_rate(&self, k: usize, t: f64) -> (f64, f64) {
        let (base, rate) = self.base_and_rate(k, t);
        if self.bias_path() == Some(k) {
            (base + self.bias, rate)
        } else {
            (base, rate)
        }
    }

    /// d/dt of [`pressure`](Self::pressure) just before `t` (the steady bias does not
    /// change it): [`base_rate`](Self::base_rate).
    pub fn rate(&self, k: usize, t: f64) -> f64 {
        self.base_rate(k, t)
    }

    /// d/dt of [`base`](Self::base) just before `t`, Pa/s. At a kink of the
    /// piecewise-linear drive this is the slope of the ramp that ends there (to within
    /// 10⁻⁹ of a sample, for a clock that rounds), which an implicit step ending at `t`
    /// needs: the mean of the two slopes made the serpentine speed converge only to
    /// first order in dt (docs/sweep.md has the measurements).
    pub fn base_rate(&self, k: usize, t: f64) -> f64 {
        self.base_and_rate(k, t).1
    }

    /// [`base`](Self::base) and [`base_rate`](Self::base_rate) together, Pa and Pa/s:
    /// the simulators need both at every step, and the sinusoid's sine and cosine then
    /// come from one call.
    pub fn base_and_rate(&self, k: usize, t: f64) -> (f64, f64) {
        let p = self.paths.max(1) as f64;
        let u = (t / self.period).rem_euclid(1.0);
        match self.kind {
            WaveKind::Sinusoidal => {
                let arg = self.c() * TAU * u + TAU * (k as f64 - 1.0) / p;
                let (sin, cos) = arg.sin_cos();
                (0.5 * self.amplitude * (1.0 + sin), 0.5 * self.amplitude * cos * self.c() * TAU / self.period)
            }
            _ => {
                // Sample index as a real number, shifted so that path k starts at 0.
                let x = u * p - self.phase.sign() * (k as f64 - 1.0);
                let level = |q: f64| if (q.rem_euclid(p)) < (p / 2.0).floor() { 1.0 } else { 0.0 };
                let q0 = x.floor();
                let frac = x - q0;
                let base = self.amplitude * (level(q0) * (1.0 - frac) + level(q0 + 1.0) * frac);
                // The rate's ramp: from sample q1 to q1 + 1, the one that ends at or after x.
                let q1 = (x - 1e-9).ceil() - 1.0;
                (base, self.amplitude * (level(q1 + 1.0) - level(q1)) * p / self.period)
            }
        }
    }

    /// Highest pressure the drive commands, Pa.
    pub fn peak(&self) -> f64 {
        self.amplitude + if self.bias_path().is_some() { self.bias } else { 0.0 }
    }
}

/// The bias of eq 4.9 at relative time `t_r` ∈ [0, T] of an actuation period: a linear
/// ramp from the previous period's bias `b_pre` to the new bias `b`, so that pressures
/// stay continuous across periods.
pub fn bias_ramp(b_pre: f64, b: f64, t_r: f64, period: f64) -> f64 {
    b_pre + (b - b_pre) * (t_r / period).clamp(0.0, 1.0)
}

/// Eq 4.11: the action's signed biases b_a,1, b_a,2 ∈ [−b_m, b_m] as the non-negative
/// biases [b1, b2, b3, b4] of the four paths (a positive b_a,1 goes on path 1, a
/// negative one on path 3; likewise b_a,2 on path 2 or 4).
pub fn action_biases(b_a1: f64, b_a2: f64) -> [f64; 4] {
    [b_a1.max(0.0), b_a2.max(0.0), -b_a1.min(0.0), -b_a2.min(0.0)]
}

/// The pressure drive of a design, one channel per air path, whatever the family.
#[derive(Clone, Debug)]
pub enum Drive {
    Planar(PressureDrive),
    Spiral(SpiralAllocation),
}

impl Drive {
    /// The drive of a pneumatic design; `None` for cable or curvature drives.
    pub fn of(d: &Design) -> Option<Drive> {
        match &d.body {
            Body::Planar(p) => PressureDrive::planar(&d.waveform, p.paths).map(Drive::Planar),
            Body::Spiral(s) => SpiralAllocation::new(d, s).map(Drive::Spiral),
            Body::Arm(_) => None,
        }
    }

    pub fn channels(&self) -> usize {
        match self {
            Drive::Planar(p) => p.paths,
            Drive::Spiral(_) => 3,
        }
    }

    pub fn period(&self) -> f64 {
        match self {
            Drive::Planar(p) => p.period,
            Drive::Spiral(s) => s.period,
        }
    }

    /// Unbiased gauge pressure of channel `ch` (0-based) at time `t`, Pa; `reverse`
    /// plays the wave that runs the other way (opposite phase, or φ = −2πt/T).
    pub fn pressure(&self, ch: usize, t: f64, reverse: bool) -> f64 {
        match self {
            Drive::Planar(p) if reverse => p.reversed().base(ch + 1, t),
            Drive::Planar(p) => p.base(ch + 1, t),
            Drive::Spiral(s) => s.pressures(t, reverse)[ch],
        }
    }

    /// The drive sampled as the firmware's tables sample it (see [`DriveTables`]).
    pub fn tables(&self, samples: usize, max: f64) -> DriveTables {
        let period = self.period();
        let sample = |reverse: bool| -> Vec<Vec<f64>> {
            (0..self.channels())
                .map(|ch| {
                    (0..samples)
                        .map(|j| self.pressure(ch, j as f64 * period / samples as f64, reverse).clamp(0.0, max))
                        .collect()
                })
                .collect()
        };
        DriveTables { period, samples, forward: sample(false), backward: sample(true) }
    }

    /// The 0-based channel that carries the design's steady steering bias, and the bias.
    pub fn steady_bias(&self) -> Option<(usize, f64)> {
        match self {
            Drive::Planar(p) => p.bias_path().map(|k| (k - 1, p.bias)).filter(|&(_, b)| b > 0.0),
            Drive::Spiral(_) => None,
        }
    }

    /// Channels that steer left and right (0-based), if the robot steers by bias.
    pub fn steer_channels(&self) -> Option<(usize, usize)> {
        match self {
            Drive::Planar(p) if p.paths >= 4 => Some((1, 3)),
            _ => None,
        }
    }
}

/// One period of the drive at `samples` points t_j = j·T/samples, each channel's
/// unbiased pressure clamped to [0, firmware.max_pressure] (Pa), for the wave forward
/// and backward: what the firmware's tables hold (it interpolates between samples and
/// adds the steering bias) and what the waveform plot draws.
#[derive(Clone, Debug)]
pub struct DriveTables {
    pub period: f64,
    pub samples: usize,
    /// `[channel][sample]`.
    pub forward: Vec<Vec<f64>>,
    pub backward: Vec<Vec<f64>>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drive(kind: WaveKind, phase: Phase) -> PressureDrive {
        PressureDrive { kind, paths: 4, amplitude: 100.0, period: 1.0, phase, steer: Steer::None, bias: 0.0 }
    }

    #[test]
    fn the_rate_is_the_slope_just_before_t() {
        for kind in [WaveKind::PiecewiseLinear, WaveKind::Sinusoidal] {
            for phase in [Phase::Lag, Phase::Lead] {
                let d = drive(kind, phase);
                for k in 1..=4 {
                    for i in 0..200 {
                        // A central difference away from the kinks (t = q/4)...
                        let t = (i as f64 + 0.37) / 100.0;
                        let h = 1e-6;
                        let fd = (d.pressure(k, t + h) - d.pressure(k, t - h)) / (2.0 * h);
                        assert!((d.rate(k, t) - fd).abs() < 1e-4, "{kind:?} {phase:?} path {k} t {t}");
                        // ...and a backward one at every time, kinks included.
                        let t = i as f64 / 8.0;
                        let back = (d.pressure(k, t) - d.pressure(k, t - h)) / h;
                        assert!((d.rate(k, t) - back).abs() < 1e-2, "{kind:?} {phase:?} path {k} t {t}");
                    }
                }
            }
        }
    }

    #[test]
    fn piecewise_linear_quarter_values() {
        let d = drive(WaveKind::PiecewiseLinear, Phase::Lag);
        // Fig 2.9: path 1 is high at 0 and T/4, low at T/2 and 3T/4.
        let v: Vec<f64> = (0..4).map(|q| d.pressure(1, q as f64 / 4.0)).collect();
        assert_eq!(v, vec![100.0, 100.0, 0.0, 0.0]);
        // Linear in between.
        assert!((d.pressure(1, 0.375) - 50.0).abs() < 1e-9);
        // Path 2 is path 1 delayed by a quarter.
        for i in 0..40 {
            let t = i as f64 / 40.0;
            assert!((d.pressure(2, t + 0.25) - d.pressure(1, t)).abs() < 1e-9);
        }
    }

    #[test]
    fn lead_reverses_the_lag() {
        let lag = drive(WaveKind::PiecewiseLinear, Phase::Lag);
        let lead = drive(WaveKind::PiecewiseLinear, Phase::Lead);
        for i in 0..40 {
            let t = i as f64 / 40.0;
            assert!((lead.pressure(2, t - 0.25) - lead.pressure(1, t)).abs() < 1e-9);
            assert!((lead.pressure(4, t) - lag.pressure(2, t)).abs() < 1e-9);
        }
    }

    #[test]
    fn sinusoid_stays_in_gauge_range() {
        let d = drive(WaveKind::Sinusoidal, Phase::Lag);
        for i in 0..100 {
            let p = d.pressure(3, i as f64 / 100.0);
            assert!((0.0..=100.0 + 1e-9).contains(&p));
        }
    }

    #[test]
    fn sinusoid_lag_delays_each_path_by_a_quarter() {
        for kind in [WaveKind::Sinusoidal, WaveKind::PiecewiseLinear] {
            let lag = drive(kind, Phase::Lag);
            let lead = drive(kind, Phase::Lead);
            for i in 0..80 {
                let t = i as f64 / 80.0;
                for k in 1..4 {
                    // lag: path k+1 at t + T/4 repeats path k at t; lead: at t − T/4.
                    assert!((lag.pressure(k + 1, t + 0.25) - lag.pressure(k, t)).abs() < 1e-9);
                    assert!((lead.pressure(k + 1, t - 0.25) - lead.pressure(k, t)).abs() < 1e-9);
                }
            }
        }
    }

    #[test]
    fn sinusoid_opposing_paths_differ_by_pm_sin() {
        // Paths k and k+2 sit on opposite sides; Δp = p_m·sin(c·ωt + (k−1)π/2).
        let d = drive(WaveKind::Sinusoidal, Phase::Lag);
        for i in 0..50 {
            let t = i as f64 / 50.0;
            let dp = d.pressure(1, t) - d.pressure(3, t);
            assert!((dp - 100.0 * (-TAU * t).sin()).abs() < 1e-9);
        }
    }

    #[test]
    fn bias_raises_only_its_own_path() {
        for (steer, path) in [(Steer::Left, 2), (Steer::Right, 4)] {
            for kind in [WaveKind::Sinusoidal, WaveKind::PiecewiseLinear] {
                let plain = drive(kind, Phase::Lag);
                let biased = PressureDrive { steer, bias: 30.0, ..plain.clone() };
                for i in 0..40 {
                    let t = i as f64 / 40.0;
                    for k in 1..=4 {
                        let rise = biased.pressure(k, t) - plain.pressure(k, t);
                        let want = if k == path { 30.0 } else { 0.0 };
                        assert!((rise - want).abs() < 1e-9, "{steer:?} path {k}: {rise}");
                    }
                }
            }
        }
    }

    #[test]
    fn eq_4_11_puts_each_sign_on_one_path() {
        assert_eq!(action_biases(10.0, -5.0), [10.0, 0.0, 0.0, 5.0]);
        assert_eq!(action_biases(-10.0, 5.0), [0.0, 5.0, 10.0, 0.0]);
        for (a1, a2) in [(3.0, 4.0), (-1.0, -2.0), (0.0, 7.0)] {
            let b = action_biases(a1, a2);
            assert!(b.iter().all(|&x| x >= 0.0));
            // Left-minus-right bias of each opposing pair gives back the signed action.
            assert_eq!((b[0] - b[2], b[1] - b[3]), (a1, a2));
        }
    }

    #[test]
    fn bias_ramp_is_continuous_across_periods() {
        // Period n ramps 0 -> 20, period n+1 ramps 20 -> 5: both meet at 20.
        assert_eq!(bias_ramp(0.0, 20.0, 1.0, 1.0), bias_ramp(20.0, 5.0, 0.0, 1.0));
        assert!((bias_ramp(0.0, 20.0, 0.25, 1.0) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn never_negative_never_above_peak() {
        for kind in [WaveKind::Sinusoidal, WaveKind::PiecewiseLinear] {
            for phase in [Phase::Lag, Phase::Lead] {
                let d = PressureDrive { steer: Steer::Right, bias: 20.0, ..drive(kind, phase) };
                for i in 0..200 {
                    for k in 1..=4 {
                        let p = d.pressure(k, i as f64 / 200.0);
                        assert!(p >= 0.0 && p <= d.peak() + 1e-9);
                    }
                }
            }
        }
    }
}
