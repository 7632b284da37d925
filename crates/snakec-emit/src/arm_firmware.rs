//! firmware/<name>/ for the cable arm: a stepper sketch, `waveform.h` (PROGMEM step
//! tables, one per cable, from the instance's cable timeline: the IK trajectory with the
//! immersed-cable statics when the design has one, else the poses by eq 6.28) and
//! `config.h` (pins, loop rate, steps per mm), rendered from templates/firmware/arm*.j2.

use super::firmware::{c_float, pin_list, render, telemetry_hz, watchdog_timeout};
use super::Artifact;
use minijinja::context;
use snakec_core::design::checks::telemetry;
use snakec_core::design::Body;
use snakec_core::model::Instance;

const SKETCH: &str = include_str!("../../../templates/firmware/arm.ino.j2");
const WAVEFORM_H: &str = include_str!("../../../templates/firmware/arm_waveform.h.j2");
const CONFIG_H: &str = include_str!("../../../templates/firmware/arm_config.h.j2");
const PER_LINE: usize = 12;

/// The most steps one cable takes per tick when it follows the tables, doubled for
/// margin (at least 4).
pub fn max_steps_per_tick(steps: &[Vec<i32>], period_ticks: u64) -> i64 {
    let samples = steps.first().map_or(1, |s| s.len()).max(1);
    let per_sample = steps
        .iter()
        .flat_map(|s| (0..s.len()).map(move |j| (s[(j + 1) % s.len()] as i64 - s[j] as i64).abs()))
        .max()
        .unwrap_or(0);
    let per_tick = (per_sample as f64 * samples as f64 / period_ticks as f64).ceil() as i64;
    (2 * per_tick).max(4)
}

pub fn emit(inst: &Instance, out: &mut Vec<Artifact>) {
    let d = &inst.design;
    let (Body::Arm(arm), Some(fw)) = (&d.body, &d.firmware) else { return };
    let Some(timeline) = &inst.cables else { return };
    let cables = arm.sections * arm.cables;
    let steps = timeline.steps();
    let loop_period_us = (1e6 / fw.loop_rate).round().max(1.0) as u64;
    let dt = loop_period_us as f64 * 1e-6;
    let period_ticks = (timeline.period / dt).round().max(1.0) as u64;
    let rows: Vec<minijinja::Value> = steps
        .iter()
        .enumerate()
        .map(|(c, s)| {
            let lo = s.iter().min().copied().unwrap_or(0);
            let hi = s.iter().max().copied().unwrap_or(0);
            let values = s
                .chunks(PER_LINE)
                .map(|c| c.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", "))
                .collect::<Vec<_>>()
                .join(",\n    ");
            context! {
                cable => c, section => c / arm.cables + 1, index => c % arm.cables + 1,
                range => format!("{lo} to {hi} steps"), values => values,
            }
        })
        .collect();
    let every = telemetry::ticks(d).unwrap_or(1);
    let ctx = context! {
        name => d.name.clone(),
        description => timeline.source.clone(),
        cables => cables,
        loop_rate_hz => c_float(1.0 / dt),
        loop_period_us => loop_period_us,
        deadman_ticks => fw.deadman.map_or(0, |s| (s / dt).ceil() as u64),
        deadman_ms => fw.deadman.map_or(0, |s| (s * 1e3).round() as u64),
        period_s => c_float(period_ticks as f64 * dt),
        period_ticks => period_ticks,
        samples => fw.samples,
        max_steps_per_tick => max_steps_per_tick(&steps, period_ticks),
        telemetry_every => every,
        telemetry_hz => telemetry_hz(every, dt),
        watchdog => watchdog_timeout(fw.baud),
        telemetry_max_chars => telemetry::line_chars(d).unwrap_or(0),
        baud => fw.baud,
        steps_per_rev => arm.steps_per_rev,
        microsteps => arm.microsteps,
        pulley_mm => c_float(arm.pulley_radius * 1e3),
        steps_per_mm => c_float(timeline.steps_per_m / 1e3),
        step_pins => pin_list(&fw.step_pins[..cables.min(fw.step_pins.len())]),
        dir_pins => pin_list(&fw.dir_pins[..cables.min(fw.dir_pins.len())]),
        rows => rows,
    };
    render(&d.name, [SKETCH, WAVEFORM_H, CONFIG_H], &ctx, out);
}
