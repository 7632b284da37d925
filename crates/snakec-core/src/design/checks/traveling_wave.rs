//! The air-path map must make a traveling wave (§2.1.2): every half-module bends with
//! the same amplitude and a constant phase step that is neither 0 nor half a period.
//! With `routing = "auto"` the synthesizer must find a table that does.

use crate::design::Design;
use crate::diag::{Code, Diagnostic};
use crate::model::airpath::{planar_of, NoWave};

pub fn check(d: &Design, out: &mut Vec<Diagnostic>) {
    let Some(Err(why)) = planar_of(d) else { return };
    out.push(match why {
        NoWave::NoTable(why) => {
            Diagnostic::error(Code::NoTravelingWave, "no routing table makes a traveling wave for this body")
                .at(d.span("planar.routing"), "routing = \"auto\"")
                .hint(why)
        }
        NoWave::NotTraveling(reason) => {
            Diagnostic::error(Code::NoTravelingWave, "the air-path map does not make a traveling wave")
                .at(d.span("planar.routing"), "this routing")
                .hint(format!("{reason}; `routing = \"auto\"` synthesizes a table that does"))
        }
    });
}
