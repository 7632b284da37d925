//! Loop rate: the pneumatic firmware's fixed-rate tick must fit its work (sensor reads,
//! interpolation, PID and telemetry for every channel) with a margin.

use crate::design::Design;
use crate::diag::{Code, Diagnostic};

/// Worst tick time per pressure channel on the Mega 2560, s. Measured in simavr on the
/// generated firmware: 3.44 ms for 4 channels, 2.58 ms for 3, including a telemetry
/// line and the leak watch (tests/firmware.rs prints the longest tick).
pub const TICK_PER_CHANNEL: f64 = 0.87e-3;
/// Share of the loop period the work may take.
const MARGIN: f64 = 0.9;

pub fn check(d: &Design, out: &mut Vec<Diagnostic>) {
    let Some(fw) = &d.firmware else { return };
    let channels = d.air_paths();
    if channels == 0 {
        return;
    }
    let work = channels as f64 * TICK_PER_CHANNEL;
    let period = 1.0 / fw.loop_rate;
    if work > MARGIN * period {
        let max_rate = MARGIN / work;
        out.push(
            Diagnostic::error(
                Code::LoopTooFast,
                format!(
                    "a {:.0} Hz loop leaves {:.2} ms per tick, but {channels} pressure channels take about {:.2} ms",
                    fw.loop_rate,
                    period * 1e3,
                    work * 1e3
                ),
            )
            .at(d.span("firmware.loop_rate"), "too fast for the Mega 2560")
            .hint(format!("use at most `loop_rate = \"{:.0} Hz\"`", max_rate.floor())),
        );
    }
}
