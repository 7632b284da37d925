//! The drive must fit under `firmware.max_pressure`, or the firmware would silently
//! clamp it and the robot would not do what the design says: the pneumatic waveform's
//! amplitude plus its steering bias, and the spiral's eq 5.28 allocation peak.

use super::sensor::kpa;
use crate::design::{Body, Design, Steer, WaveKind};
use crate::diag::{Code, Diagnostic};
use crate::model::allocation::SpiralAllocation;

pub fn check(d: &Design, out: &mut Vec<Diagnostic>) {
    let Some(max) = d.firmware.as_ref().and_then(|f| f.max_pressure) else { return };
    let w = &d.waveform;
    let above = |peak: f64| peak > max * (1.0 + 1e-12);
    match w.kind {
        WaveKind::PiecewiseLinear | WaveKind::Sinusoidal => {
            let bias = if w.steer == Steer::None { 0.0 } else { w.bias };
            let peak = w.amplitude + bias;
            if above(peak) {
                let mut diag = Diagnostic::error(
                    Code::DriveAboveMax,
                    format!("the drive peaks at {} but firmware.max_pressure is {}", kpa(peak), kpa(max)),
                )
                .at(d.span("waveform.amplitude"), "amplitude");
                if bias > 0.0 {
                    diag = diag.also(d.span("waveform.bias"), "plus this bias");
                }
                out.push(
                    diag.also(d.span("firmware.max_pressure"), "limit")
                        .hint("lower the amplitude or bias, or raise max_pressure within the sensor's range"),
                );
            }
        }
        WaveKind::Spiral => {
            let Body::Spiral(s) = &d.body else { return };
            let Some(a) = SpiralAllocation::new(d, s) else { return };
            let peak = a.peak();
            if above(peak) {
                out.push(
                    Diagnostic::error(
                        Code::DriveAboveMax,
                        format!(
                            "a {:.1} deg bend needs {} in one chamber (eq 5.28) but firmware.max_pressure is {}",
                            a.bend.to_degrees(),
                            kpa(peak),
                            kpa(max)
                        ),
                    )
                    .at(d.span("waveform.bend"), "this bend")
                    .also(d.span("firmware.max_pressure"), "limit")
                    .hint(format!(
                        "lower the bend to at most {:.1} deg, or raise max_pressure to at least {:.0} kPa within the sensor's range",
                        (a.bend * max / peak).to_degrees(),
                        (peak / 1e3).ceil()
                    )),
                );
            }
        }
        _ => {}
    }
}
