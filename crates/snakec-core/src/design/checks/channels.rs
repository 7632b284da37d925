//! Every air path needs a valve and a sensor; every arm cable needs a stepper.

use crate::design::{Body, Design};
use crate::diag::{Code, Diagnostic};

pub fn check(d: &Design, out: &mut Vec<Diagnostic>) {
    let Some(fw) = &d.firmware else { return };
    let paths = d.air_paths();
    if paths > 0 {
        if fw.valve_pins.len() < paths {
            out.push(
                Diagnostic::error(
                    Code::TooManyPaths,
                    format!(
                        "the robot has {paths} air paths but the firmware has {} valve channels",
                        fw.valve_pins.len()
                    ),
                )
                .at(d.span("firmware.valve_pins"), format!("{} valve pins", fw.valve_pins.len()))
                .hint(format!("give one PWM pin per air path: {paths} valve pins")),
            );
        }
        if fw.sensor_pins.len() != fw.valve_pins.len() {
            out.push(
                Diagnostic::error(
                    Code::LengthMismatch,
                    format!(
                        "{} valve pins but {} sensor pins: each valve channel needs its pressure sensor",
                        fw.valve_pins.len(),
                        fw.sensor_pins.len()
                    ),
                )
                .at(d.span("firmware.sensor_pins"), format!("{} sensor pins", fw.sensor_pins.len()))
                .also(d.span("firmware.valve_pins"), format!("{} valve pins", fw.valve_pins.len()))
                .hint("list one analog pin per valve, in the same order"),
            );
        }
        if fw.max_pressure.is_none() {
            out.push(
                Diagnostic::error(Code::MissingField, "missing field `firmware.max_pressure`")
                    .at(d.span("firmware"), "a pneumatic robot's firmware needs a pressure limit")
                    .hint("add `max_pressure = \"30 psi\"` to [firmware]; every setpoint is clamped to it"),
            );
        }
    }
    if let Body::Arm(a) = &d.body {
        let cables = a.sections * a.cables;
        for (field, n) in [("step_pins", fw.step_pins.len()), ("dir_pins", fw.dir_pins.len())] {
            if n != cables {
                out.push(
                    Diagnostic::error(
                        Code::LengthMismatch,
                        format!(
                            "the arm has {cables} cables ({} sections × {}) but {n} {}",
                            a.sections,
                            a.cables,
                            field.replace('_', " ")
                        ),
                    )
                    .at(d.span(&format!("firmware.{field}")), format!("{n} pins"))
                    .hint(format!(
                        "give one {} per cable: {cables} in all",
                        field.trim_end_matches('s').replace('_', " ")
                    )),
                );
            }
        }
    }
}
