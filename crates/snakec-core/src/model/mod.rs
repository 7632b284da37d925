//! Pure models of the robots. Nothing here reads files or checks its input again: every
//! model is built from a validated [`Design`](crate::design::Design).

pub mod airpath;
pub mod allocation;
pub mod arm;
pub mod arm_reach;
pub mod cable;
pub mod cable_steps;
pub mod chain;
pub mod evaluation;
pub mod friction;
pub mod locomotion;
pub mod mpc;
pub mod navigation;
pub mod pcc;
pub mod serpentine;
pub mod simulate;
pub mod spiral;
pub mod sweep;
pub mod waveform;

use crate::design::{Body, Design};

/// Table samples per period when the design has no `[firmware]` to say (the controls
/// and the cable timeline of a design without firmware).
pub const DEFAULT_SAMPLES: usize = 64;

/// Every model of a design, and every number an artifact prints: the complete, checked
/// result of instantiation. Emitters only format it.
#[derive(Clone, Debug)]
pub struct Instance {
    pub design: Design,
    pub airpaths: Option<airpath::AirPathMap>,
    /// The routing rows per module type (planar), with or without a pressure drive.
    pub routing: Option<Vec<Vec<usize>>>,
    /// The pressure drive, for pneumatic designs.
    pub drive: Option<waveform::Drive>,
    /// Table samples per period: `firmware.samples`, else [`DEFAULT_SAMPLES`].
    pub samples: usize,
    /// The drive sampled as the firmware tables hold it.
    pub tables: Option<waveform::DriveTables>,
    /// The arm's cable lengths over its trajectory (or pose cycle): the stepper tables,
    /// the waveform plot and the simulator's controls.
    pub cables: Option<cable_steps::CableTimeline>,
    /// The rigid-link chain of the URDF/MJCF export.
    pub chain: chain::Chain,
    /// The chain's hinge angles at t = 0 (the simulators' start pose).
    pub start_angles: Vec<f64>,
    /// Where the simulators place the chain's root: (position, quaternion w x y z).
    pub root_pose: ([f64; 3], [f64; 4]),
    /// One period of actuator targets for the simulators, a row per table sample:
    /// (t, every actuator's target), from the same drive as the firmware: each air
    /// path's pressure in kPa when the chain's actuators are its paths, else every
    /// hinge's angle (rad) or cable's length (m).
    pub controls: Vec<(f64, Vec<f64>)>,
    pub spiral: Option<spiral::SpiralModel>,
    pub arm: Option<arm::ArmModel>,
    pub skin: Option<friction::SkinModel>,
    /// The floor friction every simulator uses (the skin's when there is one).
    pub ground: friction::GroundFriction,
    /// The serpentine COM dynamics' prediction over `simulation.periods` (planar).
    pub serpentine: Option<serpentine::Summary>,
    /// What keeps parts from being meshed (reported by the printability check).
    pub printability: Vec<crate::dims::printability::Problem>,
}

/// Table samples per period: `firmware.samples`, else [`DEFAULT_SAMPLES`].
pub fn table_samples(design: &Design) -> usize {
    design.firmware.as_ref().map_or(DEFAULT_SAMPLES, |f| f.samples).max(2)
}

/// Builds the model instances of a design that passed every check
/// ([`crate::design::checks`]): nothing here can fail or report.
pub fn instantiate(design: Design) -> Instance {
    let airpaths = airpath::compile(&design);
    let routing = airpath::routing(&design, airpaths.as_ref());
    let drive = waveform::Drive::of(&design);
    let samples = table_samples(&design);
    let max = design.firmware.as_ref().and_then(|f| f.max_pressure).unwrap_or(f64::INFINITY);
    let tables = drive.as_ref().map(|dr| dr.tables(samples, max));
    let spiral = match &design.body {
        Body::Spiral(s) => Some(spiral::build(&design, s)),
        _ => None,
    };
    let arm = match &design.body {
        Body::Arm(a) => Some(arm::build(&design, a)),
        _ => None,
    };
    let skin = design.skin.as_ref().and_then(friction::build);
    let cables = match &design.body {
        Body::Arm(a) => cable_steps::CableTimeline::of(&design, a, arm.as_ref(), samples),
        _ => None,
    };
    // The arm's simulator plays the IK trajectory the firmware plays, one pose per
    // table sample (controls.csv has a row per firmware sample).
    let arm_path = cables.as_ref().filter(|c| c.model == "statics").map(|c| (c.bends.clone(), c.period));
    let chain = chain::build_driven(&design, airpaths.as_ref(), drive.as_ref(), arm_path);
    let cable_offset = match &design.body {
        Body::Arm(a) => Some(a.cable_offset),
        _ => None,
    };
    let start_angles = chain.hinge_angles(&chain.bends_at(0.0));
    let root_pose = chain.root_pose(&start_angles);
    let controls = match (&tables, &drive) {
        // Air-path actuators: each path's pressure in kPa, sample for sample the
        // firmware's table plus the steady steering bias it adds, clamped as it clamps.
        (Some(tb), Some(dr)) if !chain.paths.is_empty() => (0..samples)
            .map(|i| {
                let t = i as f64 * tb.period / samples as f64;
                let row = (0..tb.forward.len())
                    .map(|ch| {
                        let bias = dr.steady_bias().filter(|&(c, _)| c == ch).map_or(0.0, |(_, b)| b);
                        (tb.forward[ch][i] + bias).min(max) / 1e3
                    })
                    .collect();
                (t, row)
            })
            .collect(),
        _ => (0..samples)
            .map(|i| {
                let t = i as f64 * chain.period() / samples as f64;
                (t, chain.targets(t, cable_offset))
            })
            .collect(),
    };
    let ground = friction::ground(&design);
    let serpentine = serpentine::predict(&design, airpaths.as_ref());
    let printability = crate::dims::printability::problems(&design);
    Instance {
        design,
        airpaths,
        routing,
        drive,
        samples,
        tables,
        cables,
        chain,
        start_angles,
        root_pose,
        controls,
        spiral,
        arm,
        skin,
        ground,
        serpentine,
        printability,
    }
}
