//! Pure models of the robots. Nothing here reads files or checks its input again: every
//! model is built from a validated [`Design`](crate::design::Design).

pub mod airpath;
pub mod allocation;
pub mod arm;
pub mod cable;
pub mod cable_steps;
pub mod chain;
pub mod friction;
pub mod navigation;
pub mod pcc;
pub mod serpentine;
pub mod spiral;
pub mod sweep;
pub mod waveform;

use crate::design::{Body, Design};

/// Every model instance of a design: what the emitters turn into artifacts.
#[derive(Clone, Debug)]
pub struct Instance {
    pub design: Design,
    pub airpaths: Option<airpath::AirPathMap>,
    /// The pressure drive, for pneumatic designs.
    pub drive: Option<waveform::Drive>,
    /// The rigid-link chain of the URDF/MJCF export.
    pub chain: chain::Chain,
    pub spiral: Option<spiral::SpiralModel>,
    pub arm: Option<arm::ArmModel>,
    pub skin: Option<friction::SkinModel>,
}

/// Builds the model instances of a design that passed every check
/// ([`crate::design::checks`]): nothing here can fail or report.
pub fn instantiate(design: Design) -> Instance {
    let airpaths = airpath::compile(&design);
    let drive = waveform::Drive::of(&design);
    let spiral = match &design.body {
        Body::Spiral(s) => Some(spiral::build(&design, s)),
        _ => None,
    };
    let arm = match &design.body {
        Body::Arm(a) => Some(arm::build(&design, a)),
        _ => None,
    };
    let skin = design.skin.as_ref().and_then(friction::build);
    // The arm's simulator plays the IK trajectory the firmware plays, one pose per
    // table sample (controls.csv has a row per firmware sample).
    let arm_path = match (&design.body, &arm) {
        (Body::Arm(a), Some(m)) => {
            let samples = design.firmware.as_ref().map(|f| f.samples).unwrap_or(64).max(2);
            cable_steps::CableTimeline::trajectory(a, m, samples).map(|t| (t.bends, t.period))
        }
        _ => None,
    };
    let chain = chain::build_driven(&design, airpaths.as_ref(), drive.as_ref(), arm_path);
    Instance { design, airpaths, drive, chain, spiral, arm, skin }
}
