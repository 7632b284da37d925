//! firmware/<name>/: the Arduino Mega 2560 sketch, `waveform.h` (PROGMEM tables in the
//! pressure sensor's ADC counts) and `config.h` (pins, PID gains, loop rate, limits),
//! rendered from the minijinja templates in templates/firmware/.
//!
//! The templates are compiled into the binary, so `compile()` stays pure.

use super::Artifact;
use minijinja::{context, Environment};
use snakec_core::design::board::pin_name;
use snakec_core::design::checks::sensor::sensor_range;
use snakec_core::design::checks::telemetry;
use snakec_core::model::waveform::Drive;
use snakec_core::model::Instance;

const SKETCH: &str = include_str!("../../../templates/firmware/sketch.ino.j2");
const WAVEFORM_H: &str = include_str!("../../../templates/firmware/waveform.h.j2");
const CONFIG_H: &str = include_str!("../../../templates/firmware/config.h.j2");
/// The Serial protocol's line reader and word parser, included by both sketches.
const PROTOCOL: &str = include_str!("../../../templates/firmware/protocol.inc.j2");

/// Table values per line of waveform.h.
const PER_LINE: usize = 16;

/// The ASDXAVX100PGAA5 transfer function read by a 10-bit ADC on the sensor's own
/// supply: counts = 1024·(0.8·P/Pmax + 0.1), not rounded.
pub fn counts(p: f64, full_scale: f64) -> f64 {
    1024.0 * (0.8 * p / full_scale + 0.1)
}

/// Inverse of [`counts`]: gauge pressure of an ADC reading, Pa.
pub fn pressure_of_counts(c: f64, full_scale: f64) -> f64 {
    (c / 1024.0 - 0.1) / 0.8 * full_scale
}

/// The avr-libc watchdog timeout for a baud: the shortest of 0.5, 1, 2, 4 and 8 s that
/// outlasts twice the longest blocking output (a reply after a drained telemetry line,
/// under 256 characters), so that only a hung loop trips it.
pub(super) fn watchdog_timeout(baud: u32) -> &'static str {
    let need = 2.0 * 256.0 * 10.0 / baud as f64;
    [(0.5, "WDTO_500MS"), (1.0, "WDTO_1S"), (2.0, "WDTO_2S"), (4.0, "WDTO_4S")]
        .iter()
        .find(|(s, _)| *s >= need)
        .map_or("WDTO_8S", |(_, w)| w)
}

/// Telemetry lines per second while moving, for the config comment.
pub(super) fn telemetry_hz(every: usize, dt: f64) -> String {
    c_float(1.0 / (every as f64 * dt))
}

pub(super) fn pin_list(pins: &[u8]) -> String {
    pins.iter().map(|&p| pin_name(p)).collect::<Vec<_>>().join(", ")
}

/// A float literal for C with fixed formatting.
pub(super) fn c_float(x: f64) -> String {
    let s = format!("{:.6}", x);
    let s = s.trim_end_matches('0');
    if s.ends_with('.') {
        format!("{s}0")
    } else {
        s.to_string()
    }
}

/// One table per channel: the sampled drive (already clamped to [0, max]) in whole
/// ADC counts.
fn rows(tables: &[Vec<f64>], fs: f64) -> Vec<minijinja::Value> {
    tables
        .iter()
        .enumerate()
        .map(|(ch, pressures)| {
            let t: Vec<u16> = pressures.iter().map(|&p| counts(p, fs).round() as u16).collect();
            let peak = t.iter().map(|&c| pressure_of_counts(c as f64, fs)).fold(0.0, f64::max);
            let values = t
                .chunks(PER_LINE)
                .map(|c| c.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", "))
                .collect::<Vec<_>>()
                .join(",\n    ");
            context! { ch => ch, values => values, peak_kpa => format!("{:.2}", peak / 1e3) }
        })
        .collect()
}

pub fn emit(inst: &Instance, out: &mut Vec<Artifact>) {
    let d = &inst.design;
    let (Some(fw), Some(drive), Some(tables)) = (&d.firmware, &inst.drive, &inst.tables) else { return };
    // Validation guarantees a pressure limit and a known sensor for pneumatic robots.
    let (Some(max), Some(fs)) = (fw.max_pressure, sensor_range(&fw.sensor)) else { return };
    let n = drive.channels();
    let loop_period_us = (1e6 / fw.loop_rate).round().max(1.0) as u64;
    let dt = loop_period_us as f64 * 1e-6;
    let period_ticks = (drive.period() / dt).round().max(1.0) as u64;
    let span: f64 = 0.8 * 1024.0;
    let (steer_left, steer_right) = drive.steer_channels().map(|(l, r)| (l as i64, r as i64)).unwrap_or((-1, -1));
    let (init_ch, init_bias) = drive.steady_bias().map(|(c, b)| (c as i64, b)).unwrap_or((-1, 0.0));
    let description = match drive {
        Drive::Planar(p) => format!(
            "{} drive, p_m = {:.2} kPa, phase `{}` forward",
            if p.kind == snakec_core::design::WaveKind::Sinusoidal {
                "Sinusoidal (eq 4.9)"
            } else {
                "Piecewise-linear (Fig 2.9)"
            },
            p.amplitude / 1e3,
            p.phase.as_str()
        ),
        Drive::Spiral(s) => format!(
            "Spiral allocation (eq 5.28): bend {:.2} deg, orientation +-2*pi*t/T, least total pressure",
            s.bend.to_degrees()
        ),
    };
    let every = telemetry::ticks(d).unwrap_or(1);
    let ctx = context! {
        name => d.name.clone(),
        description => description,
        channels => n,
        loop_rate_hz => c_float(1.0 / dt),
        loop_period_us => loop_period_us,
        deadman_ticks => fw.deadman.map_or(0, |s| (s / dt).ceil() as u64),
        deadman_ms => fw.deadman.map_or(0, |s| (s * 1e3).round() as u64),
        dt_s => c_float(dt),
        period_s => c_float(period_ticks as f64 * dt),
        period_ticks => period_ticks,
        samples => fw.samples,
        telemetry_every => every,
        telemetry_hz => telemetry_hz(every, dt),
        watchdog => watchdog_timeout(fw.baud),
        telemetry_max_chars => telemetry::line_chars(d).unwrap_or(0),
        leak_ticks => (fw.leak_time / dt).ceil().max(1.0) as u64,
        leak_ms => (fw.leak_time * 1e3).round() as u64,
        leak_margin_kpa => c_float(fw.leak_margin / 1e3),
        family => d.family.as_str(),

        baud => fw.baud,
        kp => c_float(fw.pid.kp),
        ki => c_float(fw.pid.ki),
        kd => c_float(fw.pid.kd),
        max_kpa => c_float(max / 1e3),
        sensor => fw.sensor.clone(),
        full_scale_kpa => c_float(fs / 1e3),
        fault_low => (1024.0_f64 * 0.1 - 0.02 * span).floor() as i64,
        fault_high => (1024.0_f64 * 0.9 + 0.02 * span).ceil() as i64,
        steer_left => steer_left,
        steer_right => steer_right,
        init_bias_ch => init_ch,
        init_bias_kpa => c_float(init_bias / 1e3),
        valve_pins => pin_list(&fw.valve_pins[..n.min(fw.valve_pins.len())]),
        sensor_pins => pin_list(&fw.sensor_pins[..n.min(fw.sensor_pins.len())]),
        tables => vec![
            context! { name => "WAVE_FWD", rows => rows(&tables.forward, fs) },
            context! { name => "WAVE_BWD", rows => rows(&tables.backward, fs) },
        ],
    };
    render(&d.name, [SKETCH, WAVEFORM_H, CONFIG_H], &ctx, out);
}

/// Renders the sketch, waveform.h and config.h templates into firmware/<name>/.
pub(super) fn render(name: &str, templates: [&str; 3], ctx: &minijinja::Value, out: &mut Vec<Artifact>) {
    let mut env = Environment::new();
    if let Ok(syntax) = minijinja::syntax::SyntaxConfig::builder().keep_trailing_newline(true).build() {
        env.set_syntax(syntax);
    }
    // A fixed template covered by the tests; a failure shows in the rendered sketch.
    let _ = env.add_template("protocol.inc", PROTOCOL);
    let files = [format!("{name}.ino"), "waveform.h".into(), "config.h".into()];
    for (file, src) in files.iter().zip(templates) {
        // The templates are fixed at build time and covered by tests; a failure here is
        // a bug, reported in the file rather than by a panic.
        let text = env
            .render_str(src, ctx)
            .unwrap_or_else(|e| format!("// snakec template error in {file}: {e}\n#error \"snakec template error\"\n"));
        out.push(Artifact::text(format!("firmware/{name}/{file}"), text));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use snakec_core::design::{Phase, Steer, WaveKind};
    use snakec_core::model::waveform::PressureDrive;

    const PSI: f64 = 6_894.757_293_168_361;
    const FS: f64 = 100.0 * PSI;

    #[test]
    fn transfer_function_at_datasheet_points() {
        // 0 psi -> 0.5 V, 50 psi -> 2.5 V, 100 psi -> 4.5 V on a 5 V, 10-bit ADC.
        assert!((counts(0.0, FS) - 0.5 / 5.0 * 1024.0).abs() < 1e-9);
        assert!((counts(50.0 * PSI, FS) - 512.0).abs() < 1e-9);
        assert!((counts(FS, FS) - 4.5 / 5.0 * 1024.0).abs() < 1e-9);
        for c in [102.4, 300.0, 921.6] {
            assert!((counts(pressure_of_counts(c, FS), FS) - c).abs() < 1e-9);
        }
    }

    #[test]
    fn tables_are_clamped_to_the_limit_and_never_negative() {
        let p = PressureDrive {
            kind: WaveKind::Sinusoidal,
            paths: 4,
            amplitude: 200e3,
            period: 1.0,
            phase: Phase::Lag,
            steer: Steer::None,
            bias: 0.0,
        };
        let drive = Drive::Planar(p);
        let max = 150e3;
        let tables = drive.tables(64, max);
        for table in [&tables.forward, &tables.backward] {
            for row in rows(table, FS) {
                let t: Vec<u16> =
                    row.get_attr("values").unwrap().to_string().split(',').map(|v| v.trim().parse().unwrap()).collect();
                assert_eq!(t.len(), 64);
                assert!(t.iter().all(|&c| c as f64 <= counts(max, FS) + 0.5 && c as f64 >= counts(0.0, FS) - 0.5));
                assert!(t.iter().any(|&c| c == counts(max, FS).round() as u16), "the clamp was not reached");
            }
        }
    }
}
