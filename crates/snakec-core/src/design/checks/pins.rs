//! Pins: no pin serves two functions, none takes the Serial port, and each can do its
//! job on the board (PWM for valves, analog input for sensors).

use crate::design::board::{pin_name, A0, PWM, SERIAL};
use crate::design::Design;
use crate::diag::{Code, Diagnostic};

pub fn check(d: &Design, out: &mut Vec<Diagnostic>) {
    let Some(fw) = &d.firmware else { return };
    let groups = [
        ("valve_pins", &fw.valve_pins),
        ("sensor_pins", &fw.sensor_pins),
        ("step_pins", &fw.step_pins),
        ("dir_pins", &fw.dir_pins),
    ];
    // Nothing is allocated unless something is reported: sweeps run this check per
    // point. `used` is a bitset of the pins seen so far.
    let mut used = [0u64; 4];
    let at = |field: &str, i: usize| format!("firmware.{field}[{i}]");
    let first_use = |p: u8| {
        groups
            .iter()
            .flat_map(|(f, ps)| ps.iter().enumerate().map(move |(j, &q)| (*f, j, q)))
            .find(|&(_, _, q)| q == p)
            .map_or(("valve_pins", 0), |(f, j, _)| (f, j))
    };
    for (group, (field, pins)) in groups.iter().enumerate() {
        let field = *field;
        for (i, &p) in pins.iter().enumerate() {
            let path = || at(field, i);
            if SERIAL.contains(&p) {
                out.push(
                    Diagnostic::error(
                        Code::PinConflict,
                        format!("pin {p} is the Serial port (RX0/TX0), used for telemetry"),
                    )
                    .at(d.span(&path()), "reserved for Serial")
                    .hint("pick another pin; 0 and 1 carry the USB serial link"),
                );
            }
            let (word, bit) = ((p / 64) as usize, 1u64 << (p % 64));
            if used[word] & bit != 0 {
                let (ff, fi) = first_use(p);
                out.push(
                    Diagnostic::error(Code::PinConflict, format!("pin {} is used twice", pin_name(p)))
                        .at(d.span(&path()), "used again here")
                        .also(d.span(&at(ff, fi)), "first used here")
                        .hint("every valve, sensor, step and direction pin must be distinct"),
                );
            } else {
                used[word] |= bit;
            }
            match group {
                0 if !SERIAL.contains(&p) && !PWM.contains(&p) => out.push(
                    Diagnostic::error(
                        Code::PinNotCapable,
                        format!("pin {} cannot do hardware PWM on the Mega 2560", pin_name(p)),
                    )
                    .at(d.span(&path()), "no PWM here")
                    .hint("valve pins must be PWM pins: 2-13 or 44-46"),
                ),
                1 if p < A0 => out.push(
                    Diagnostic::error(Code::PinNotCapable, format!("pin {} is not an analog input", pin_name(p)))
                        .at(d.span(&path()), "not analog")
                        .hint("sensor pins must be analog inputs, \"A0\" to \"A15\""),
                ),
                _ => {}
            }
        }
    }
}
