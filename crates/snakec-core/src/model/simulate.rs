//! A design's model run over time: what `snakec simulate` writes and a library user
//! gets back as data.
//!
//! - planar: the serpentine COM dynamics (eq 4.3–4.8), driven by the air-path map and
//!   waveform (or the prescribed curvature wave), every step kept, the body once per
//!   period;
//! - spiral: the in-pipe kinematics of eq 5.26–5.27 ([`super::spiral::InPipe`]): steady
//!   travel along the pipe axis and rotation about it;
//! - arm: IK tracking of `[arm.trajectory]` lap after lap (a line out and back), with the
//!   cable lengths of the immersed-cable statics.

use super::arm::{self, TrackPoint};
use super::serpentine::{self, State, Summary};
use super::spiral::InPipe;
use super::Instance;
use crate::design::{Body, Design, Trajectory};

/// The error of a run that its caller stopped.
pub const CANCELLED: &str = "cancelled";

/// Most rows a run keeps: every step is stored, so longer runs are refused.
pub const MAX_ROWS: usize = 5_000_000;

/// A finished run.
pub enum Run {
    Planar(PlanarRun),
    Spiral(SpiralRun),
    Arm(ArmRun),
}

pub struct PlanarRun {
    pub periods: usize,
    pub steps_per_period: usize,
    pub body_points: usize,
    /// The state at every step, the start included.
    pub samples: Vec<State>,
    /// The body's points at the start and after every period.
    pub snapshots: Vec<Vec<[f64; 2]>>,
    /// Speed and turning over the second half of the run.
    pub summary: Summary,
}

pub struct SpiralRun {
    pub periods: usize,
    pub steps_per_period: usize,
    pub in_pipe: InPipe,
    /// (t, position along the pipe axis, rotation about it) at every step.
    pub rows: Vec<[f64; 3]>,
}

pub struct ArmRun {
    pub periods: usize,
    /// "circle", or "line, out and back".
    pub path: &'static str,
    pub sections: usize,
    pub cables_per_section: usize,
    /// (t, target, tip) at every sample.
    pub points: Vec<TrackPoint>,
    /// (bend, direction) of every section at every sample.
    pub bends: Vec<Vec<(f64, f64)>>,
    /// Every cable's length (section-major) at every sample; `None` where the statics
    /// has no solution.
    pub cables: Vec<Option<Vec<f64>>>,
    pub max_error: f64,
    pub rms_error: f64,
}

impl ArmRun {
    pub fn samples_without_statics(&self) -> usize {
        self.cables.iter().filter(|c| c.is_none()).count()
    }
}

impl Run {
    pub fn periods(&self) -> usize {
        match self {
            Run::Planar(r) => r.periods,
            Run::Spiral(r) => r.periods,
            Run::Arm(r) => r.periods,
        }
    }
}

/// Rows one period of a run has: a step each for planar and spiral designs, a sample of
/// the trajectory for an arm (a line runs out and back).
pub fn rows_per_period(d: &Design) -> usize {
    match &d.body {
        Body::Arm(a) => match &a.trajectory {
            Some(Trajectory::Circle { samples, .. }) => *samples,
            Some(Trajectory::Line { samples, .. }) => 2 * *samples,
            None => 1,
        },
        _ => d.simulation.steps_per_period,
    }
}

/// The periods a run lasts: those asked for, else the design's `simulation.periods`.
pub fn periods(d: &Design, requested: Option<usize>) -> usize {
    requested.unwrap_or(d.simulation.periods)
}

/// Runs the design's model for `periods` periods (the design's `simulation.periods`
/// when `None`), calling `progress` with the periods done; a run stops with
/// [`CANCELLED`] when `progress` returns false. Refuses, with the reason, a run of no
/// periods, one over [`MAX_ROWS`] rows, and designs that have nothing to run.
pub fn run(inst: &Instance, periods: Option<usize>, progress: &dyn Fn(u64) -> bool) -> Result<Run, String> {
    let d = &inst.design;
    if periods == Some(0) {
        return Err("--periods must be at least 1".into());
    }
    let periods = self::periods(d, periods);
    let steps = rows_per_period(d);
    let rows = periods.saturating_mul(steps);
    if rows > MAX_ROWS {
        return Err(format!(
            "{periods} periods of {steps} steps make {rows} trajectory rows, more than {MAX_ROWS}; use fewer --periods or a smaller simulation.steps_per_period"
        ));
    }
    match &d.body {
        Body::Planar(_) => planar(inst, periods, steps, progress).map(Run::Planar),
        Body::Spiral(_) => spiral(inst, periods, steps).map(Run::Spiral),
        Body::Arm(_) => arm(inst, periods).map(Run::Arm),
    }
}

fn planar(inst: &Instance, periods: usize, steps: usize, progress: &dyn Fn(u64) -> bool) -> Result<PlanarRun, String> {
    let Some(mut sim) = serpentine::for_design(&inst.design, inst.airpaths.as_ref()) else {
        return Err("this planar design has no curvature drive to simulate".into());
    };
    let dt = sim.params.period / steps as f64;
    // Period by period, so that the body is kept once per period.
    let mut samples = vec![sim.state];
    let mut snapshots = vec![sim.body_points()];
    for _ in 0..periods {
        for _ in 0..steps {
            sim.step(dt);
            samples.push(sim.state);
        }
        snapshots.push(sim.body_points());
        if !progress(1) {
            return Err(CANCELLED.into());
        }
    }
    let starts: Vec<State> = (0..=periods).map(|p| samples[p * steps]).collect();
    let summary = serpentine::summarize(&starts, sim.params);
    Ok(PlanarRun { periods, steps_per_period: steps, body_points: sim.elements, samples, snapshots, summary })
}

fn spiral(inst: &Instance, periods: usize, steps: usize) -> Result<SpiralRun, String> {
    let Some(sp) = &inst.spiral else { return Err("this spiral design has no spiral model".into()) };
    let k = sp.in_pipe;
    let dt = inst.design.waveform.period / steps as f64;
    let rows = (0..=periods * steps)
        .map(|i| {
            let t = i as f64 * dt;
            [t, k.speed * t, k.roll_rate * t]
        })
        .collect();
    Ok(SpiralRun { periods, steps_per_period: steps, in_pipe: k, rows })
}

/// IK tracking over `periods` laps (eq 6.22–6.27 with the least-bend null-space term,
/// from the model's closed lap), with the immersed-cable statics (eq 6.1–6.21).
fn arm(inst: &Instance, periods: usize) -> Result<ArmRun, String> {
    let Body::Arm(body) = &inst.design.body else { return Err("not an arm design".into()) };
    let Some(tr) = &body.trajectory else {
        return Err(
            "this arm design has no [arm.trajectory] to track; add a circle or a line (see `snakec schema --markdown`)"
                .into(),
        );
    };
    let Some(track) = inst.arm.as_ref().and_then(|m| m.tracking.as_ref()) else {
        return Err("this arm design has no tracking model".into());
    };
    let kin = arm::Kin::of(body);
    let q0 = arm::config(&kin, &track.samples[0].bends);
    let (qs, points) = arm::track_laps(&kin, tr, q0, periods);
    let p = arm::params(body);
    let m = 2 * body.sections;
    let bends: Vec<Vec<(f64, f64)>> = (0..points.len()).map(|i| arm::bends(&kin, &qs[i * m..(i + 1) * m])).collect();
    let cables = bends
        .iter()
        .map(|bd| arm::cable_lengths(&p, bd).ok().map(|c| c.statics.iter().flatten().map(|s| s.length).collect()))
        .collect();
    let errors: Vec<f64> = points.iter().map(|(_, xd, tip)| (xd - tip).norm()).collect();
    let max_error = errors.iter().copied().fold(0.0, f64::max);
    let rms_error = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len().max(1) as f64).sqrt();
    let path = match tr {
        Trajectory::Circle { .. } => "circle",
        Trajectory::Line { .. } => "line, out and back",
    };
    Ok(ArmRun {
        periods,
        path,
        sections: body.sections,
        cables_per_section: body.cables,
        points,
        bends,
        cables,
        max_error,
        rms_error,
    })
}
