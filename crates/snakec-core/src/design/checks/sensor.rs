//! The firmware's maximum pressure must be measurable by its sensor, or the PID could
//! not see the pressure it is asked to reach.

use crate::design::Design;
use crate::diag::{Code, Diagnostic};

/// Full-scale range of a supported sensor, Pa gauge.
pub fn sensor_range(part: &str) -> Option<f64> {
    match part {
        // Honeywell ASDXAVX100PGAA5: 0-100 psi gauge.
        "ASDXAVX100PGAA5" => Some(100.0 * 6_894.757_293_168_361),
        _ => None,
    }
}

pub(super) fn kpa(x: f64) -> String {
    format!("{:.1} kPa", x / 1e3)
}

pub fn check(d: &Design, out: &mut Vec<Diagnostic>) {
    let Some(fw) = &d.firmware else { return };
    let Some(max) = fw.max_pressure else { return };
    if let Some(range) = sensor_range(&fw.sensor) {
        if max > range {
            out.push(
                Diagnostic::error(
                    Code::AboveSensorRange,
                    format!("max_pressure {} is above the {} sensor's range of {}", kpa(max), fw.sensor, kpa(range)),
                )
                .at(d.span("firmware.max_pressure"), "above the sensor's range")
                .also(d.span("firmware.sensor"), "this sensor measures 0-100 psi")
                .hint(format!("use at most `max_pressure = \"{:.0} kPa\"`", (range / 1e3).floor())),
            );
        }
    }
}
