//! The design language, as data: every table and field, its type, unit, range,
//! default and documentation.
//!
//! This one description drives the reader (type, unit and range checks, unknown fields
//! with "did you mean"), the JSON Schema (`snakec schema`) and the field reference in
//! docs/design-language.md, so the three cannot disagree.

use super::units::Dim;
use super::{
    Actuators, Arrangement, Family, FrictionLaw, Handedness, Inertia, Phase, ScaleShape, Steer, Trajectory, WaveKind,
};
use std::f64::consts::PI;

/// An interval of allowed SI values.
#[derive(Clone, Copy, Debug)]
pub struct Range {
    pub lo: f64,
    pub lo_open: bool,
    pub hi: f64,
    pub hi_open: bool,
}

impl Range {
    pub const ANY: Range = Range { lo: f64::NEG_INFINITY, lo_open: false, hi: f64::INFINITY, hi_open: false };
    /// (lo, hi]
    pub const fn above(lo: f64, hi: f64) -> Range {
        Range { lo, lo_open: true, hi, hi_open: false }
    }
    /// [lo, hi]
    pub const fn within(lo: f64, hi: f64) -> Range {
        Range { lo, lo_open: false, hi, hi_open: false }
    }
    /// (lo, hi)
    pub const fn between(lo: f64, hi: f64) -> Range {
        Range { lo, lo_open: true, hi, hi_open: true }
    }

    pub fn contains(&self, x: f64) -> bool {
        let lo_ok = if self.lo_open { x > self.lo } else { x >= self.lo };
        let hi_ok = if self.hi_open { x < self.hi } else { x <= self.hi };
        lo_ok && hi_ok && !x.is_nan()
    }
}

/// The type of a field.
#[derive(Debug)]
pub enum Ty {
    /// A whole number in [min, max].
    Int {
        min: i64,
        max: i64,
    },
    /// A plain (dimensionless) number.
    Num(Range),
    /// A quantity with a unit, written as a string; the range is in SI.
    Qty(Dim, Range),
    /// Free text.
    Str,
    /// One of a fixed set of words.
    Enum(&'static [&'static str]),
    Bool,
    /// A list of items of one type, with a length between min and max.
    List {
        item: &'static Ty,
        min: usize,
        max: usize,
    },
    /// A table with fixed fields.
    Table(&'static [Field]),
    /// A table whose keys are names chosen by the user (e.g. substrates).
    Map(&'static Ty),
    /// Either the word "auto" or a list of rows of path numbers.
    Routing,
    /// An Arduino pin: a digital pin number or an analog name "A0".."A15".
    Pin,
    /// A chamber position: "left-proximal", "right-2", ...
    Chamber,
    /// A list of tables (`[[poses]]`).
    Tables(&'static [Field]),
}

/// Whether a field must be given, and what it is when it is not.
#[derive(Debug)]
pub enum Presence {
    Required,
    Optional,
    /// The default, written as a TOML value exactly as a user would write it.
    Default(&'static str),
}

#[derive(Debug)]
pub struct Field {
    pub name: &'static str,
    pub ty: Ty,
    pub presence: Presence,
    pub doc: &'static str,
}

const fn f(name: &'static str, ty: Ty, presence: Presence, doc: &'static str) -> Field {
    Field { name, ty, presence, doc }
}

use Presence::{Default as Def, Optional as Opt, Required as Req};

const LEN: Ty = Ty::Qty(Dim::LENGTH, Range::above(0.0, 10.0));
const SMALL_LEN: Ty = Ty::Qty(Dim::LENGTH, Range::above(0.0, 1.0));
const PRESSURE: Ty = Ty::Qty(Dim::PRESSURE, Range::above(0.0, 2.0e6));
const PRESSURE0: Ty = Ty::Qty(Dim::PRESSURE, Range::within(0.0, 2.0e6));
const PERIOD: Ty = Ty::Qty(Dim::TIME, Range::above(0.0, 3600.0));
const ANGLE_ITEM: Ty = Ty::Qty(Dim::ANGLE, Range::within(-2.0 * PI, 2.0 * PI));
const LEN_ITEM: Ty = Ty::Qty(Dim::LENGTH, Range::within(-10.0, 10.0));
/// A fit clearance: up to 1 mm, beyond which a key no longer registers.
const FIT: Ty = Ty::Qty(Dim::LENGTH, Range::within(0.0, 1.0e-3));
const MU: Ty = Ty::Num(Range::above(0.0, 10.0));
const PIN_ITEM: Ty = Ty::Pin;
const CHAMBER_ITEM: Ty = Ty::Chamber;

pub const FAMILIES: &[&str] = Family::WORDS;

const ROBOT: &[Field] = &[
    f("name", Ty::Str, Req, "Name of the robot; becomes the firmware folder and sketch name. ASCII letters, digits, `_` and `-`, starting with a letter."),
    f("family", Ty::Enum(FAMILIES), Req, "Robot family: `planar` (4-path traveling-wave snake, ch. 2-4), `spiral` (3-path helical snake, ch. 5) or `arm` (cable-driven arm, ch. 6)."),
    f("description", Ty::Str, Opt, "Free text, copied into model.json."),
];

const PLANAR: &[Field] = &[
    f("modules", Ty::Int { min: 1, max: 1000 }, Req, "Number of bending modules N along the body (6 in the prototype). Module 1 is the tail, where the air ports are."),
    f("paths", Ty::Int { min: 1, max: 16 }, Def("4"), "Number of air paths P running through the whole body."),
    f("layout", Ty::List { item: &CHAMBER_ITEM, min: 2, max: 16 }, Def(r#"["right-proximal", "right-distal", "left-proximal", "left-distal"]"#), "Position of each chamber of a module, in chamber-number order. Proximal is the tail side. The default is the layout under which the text agrees with Table 2.1 (DESIGN §1), on the side that the steering experiments of §3.2.4 (Fig 3.13) pin: a bias on path 2 turns the robot left."),
    f("routing", Ty::Routing, Def(r#""auto""#), "Per-type routing table: one row per module type (1st, 2nd, ...), each row giving the air path that feeds chamber 1, 2, ... of that type. Module types repeat along the body. `\"auto\"` synthesizes a table that makes a traveling wave."),
    f("module_length", LEN, Req, "Length of one module along the body axis."),
    f("module_width", SMALL_LEN, Def(r#""24 mm""#), "Width of a module across the body (left to right)."),
    f("module_height", SMALL_LEN, Def(r#""20 mm""#), "Height of a module (dorsal to ventral)."),
    f("wall_thickness", SMALL_LEN, Def(r#""1.2 mm""#), "Wall thickness of the printed chambers and bellows."),
    f("bellows", Ty::Int { min: 1, max: 100 }, Def("5"), "Number of bellow folds per chamber."),
    f("channel_diameter", SMALL_LEN, Def(r#""2 mm""#), "Diameter of the internal air-path channels."),
    f("link_length", SMALL_LEN, Def(r#""4 mm""#), "Length of the link tubing between neighbouring modules."),
    f("k_b", Ty::Qty(Dim::CURVATURE_PER_PRESSURE, Range::above(0.0, 1.0)), Req, "Curvature per pressure difference K_b of eq 4.6: κ = K_b·Δp."),
    f("line_density", Ty::Qty(Dim::LINE_DENSITY, Range::above(0.0, 100.0)), Opt, "Mass per length ρ of the body (eq 4.8). When absent it follows from the material density and the module cross-section."),
];

const SPIRAL: &[Field] = &[
    f("sections", Ty::Int { min: 1, max: 100 }, Req, "Number of identical sections n (6 in the prototype). Section 1 is the tail."),
    f("twist", Ty::Qty(Dim::ANGLE, Range::above(0.0, PI)), Req, "Twist angle γ between linked chambers of adjacent sections, in (0°, 180°]."),
    f("handedness", Ty::Enum(Handedness::WORDS), Def(r#""right""#), "Direction in which linked chambers turn from section to section: `right` (counterclockwise, right-handed spiral) or `left` (clockwise)."),
    f("section_length", LEN, Req, "Backbone length l of one section."),
    f("radius", SMALL_LEN, Req, "Radius r of the bending actuator (eq 5.23, 5.27)."),
    f("chamber_inner_radius", SMALL_LEN, Req, "Inner radius r1 of the chamber annulus (eq 5.2)."),
    f("chamber_outer_radius", SMALL_LEN, Req, "Outer radius r2 of the chamber annulus (eq 5.2)."),
    f("chamber_span", Ty::Qty(Dim::ANGLE, Range::above(0.0, 2.0 * PI / 3.0)), Def(r#""120 deg""#), "Angular span of one chamber (the ψ range of eq 5.2)."),
    f("ei", Ty::Qty(Dim::FLEXURAL_RIGIDITY, Range::above(0.0, 1.0e4)), Opt, "Calibrated bending stiffness EI (eq 5.1). When absent it is computed from material.youngs_modulus and the section geometry."),
    f("tube_radius", SMALL_LEN, Def(r#""2 mm""#), "Outer radius of the central flexible tube that keeps the length constant."),
    f("bellows", Ty::Int { min: 1, max: 100 }, Def("6"), "Number of bellow folds per chamber."),
    f("wall_thickness", SMALL_LEN, Def(r#""1.5 mm""#), "Wall thickness of the cast chambers."),
    f("draft", Ty::Qty(Dim::ANGLE, Range::within(0.0, PI / 12.0)), Def(r#""1 deg""#), "Draft angle of the casting molds."),
    f("fit_clearance", FIT, Def(r#""0.2 mm""#), "Radial gap between the mold keys and their sockets, for the printer's tolerance. 0 makes a press fit."),
];

const TRAJECTORY: &[Field] = &[
    f("kind", Ty::Enum(Trajectory::KINDS), Req, "Shape of the tip path that the inverse kinematics tracks."),
    f(
        "center",
        Ty::List { item: &LEN_ITEM, min: 3, max: 3 },
        Opt,
        "Centre of the circle, [x, y, z] in the base frame.",
    ),
    f("radius", SMALL_LEN, Opt, "Radius of the circle."),
    f(
        "normal",
        Ty::List { item: &Ty::Num(Range::ANY), min: 3, max: 3 },
        Def("[0.0, 0.0, 1.0]"),
        "Normal of the circle's plane.",
    ),
    f("start", Ty::List { item: &LEN_ITEM, min: 3, max: 3 }, Opt, "Start point of the line."),
    f("end", Ty::List { item: &LEN_ITEM, min: 3, max: 3 }, Opt, "End point of the line."),
    f("period", PERIOD, Def(r#""10 s""#), "Time to go once around the circle or along the line."),
    f("samples", Ty::Int { min: 2, max: 100_000 }, Def("100"), "Points along the path."),
    f(
        "tolerance",
        SMALL_LEN,
        Def(r#""1 mm""#),
        "Largest distance the tip may stray from the path under the inverse kinematics. A path the arm cannot track within it is refused (E0026), and no firmware is written for it.",
    ),
];

const ARM: &[Field] = &[
    f("sections", Ty::Int { min: 1, max: 50 }, Req, "Number of sections."),
    f("section_length", LEN, Req, "Length l of the bending part of one section: the soft body between its two endcaps (eq 6.22 adds the endcaps, h each, as straight parts)."),
    f("radius", SMALL_LEN, Req, "Outer radius of the silicone body."),
    f("cables", Ty::Int { min: 1, max: 12 }, Def("3"), "Cables per section n_c, evenly spaced around the backbone."),
    f("cable_offset", SMALL_LEN, Req, "Distance d from the backbone to each cable guide (eq 6.7)."),
    f("endcap_thickness", SMALL_LEN, Req, "Thickness h of the rigid endcaps that decouple the sections."),
    f("backbone_diameter", SMALL_LEN, Def(r#""6 mm""#), "Outer diameter of the backbone tube."),
    f("cavity_diameter", SMALL_LEN, Def(r#""6 mm""#), "Diameter of the fluid cavities."),
    f("k_b", Ty::Qty(Dim::FLEXURAL_RIGIDITY, Range::above(0.0, 1.0e4)), Req, "Bending stiffness K_b of eq 6.12: -M_r = K_b·κ_c."),
    f("k_c", Ty::Qty(Dim::STIFFNESS_DENSITY, Range::above(0.0, 1.0e12)), Req, "Cable-immersion coefficient K_c of eq 6.11: ρ = K_c·Δh."),
    f("pulley_radius", SMALL_LEN, Def(r#""10 mm""#), "Radius of the stepper pulley that winds each cable."),
    f("steps_per_rev", Ty::Int { min: 1, max: 100_000 }, Def("200"), "Full steps per revolution of the stepper (200 for a NEMA-17)."),
    f("microsteps", Ty::Int { min: 1, max: 256 }, Def("16"), "Microstep setting of the stepper driver."),
    f("fit_clearance", FIT, Def(r#""0.2 mm""#), "Radial gap between printed parts that slot together (the rods and wall keys in the sole plate, the rods in the endcaps' locating holes), for the printer's tolerance. 0 makes a press fit."),
    f("trajectory", Ty::Table(TRAJECTORY), Opt, "A tip path for the inverse kinematics; its cable-length timelines drive the firmware."),
];

const MATERIAL: &[Field] = &[
    f("name", Ty::Str, Opt, "Name of the body material."),
    f("youngs_modulus", Ty::Qty(Dim::PRESSURE, Range::above(0.0, 1.0e12)), Opt, "Young's modulus E."),
    f("density", Ty::Qty(Dim::DENSITY, Range::above(0.0, 1.0e5)), Opt, "Mass density."),
    f("poisson", Ty::Num(Range::within(0.0, 0.5)), Def("0.49"), "Poisson ratio."),
];

pub const WAVE_KINDS: &[&str] = WaveKind::WORDS;

const WAVEFORM: &[Field] = &[
    f("kind", Ty::Enum(WAVE_KINDS), Req, "Drive: `piecewise-linear` (§2.2, Fig 2.9), `sinusoidal` with bias (eq 4.9-4.11), `spiral` (the eq 5.28 allocation), `curvature` (a prescribed curvature wave κ = (ε/L)·cos(2π(k·s/L + t/T)), for comparison with Hu et al. 2009) or `cable` (arm cable timelines)."),
    f("amplitude", PRESSURE, Opt, "Maximum pressure p_m of the unbiased drive (planar)."),
    f("period", PERIOD, Def(r#""1 s""#), "Period T of the drive."),
    f("phase", Ty::Enum(Phase::WORDS), Def(r#""lag""#), "`lag`: path k+1 lags path k by T/P, the sequence of Fig 2.9 (c = -1 in eq 4.9 as printed); `lead` reverses the traveling wave (c = +1)."),
    f("steer", Ty::Enum(Steer::WORDS), Def(r#""none""#), "Steering: a bias on path 2 turns left, on path 4 turns right (§3.2.4)."),
    f("bias", PRESSURE0, Def(r#""0 kPa""#), "Steering bias p_bias added to the steering path."),
    f("bend", Ty::Qty(Dim::ANGLE, Range::above(0.0, 2.0 * PI)), Opt, "Target bend angle θ_tar of every section (spiral, eq 5.28)."),
    f("epsilon", Ty::Num(Range::above(0.0, 100.0)), Opt, "Dimensionless curvature amplitude ε of the prescribed curvature wave."),
    f("wavenumber", Ty::Num(Range::above(0.0, 100.0)), Opt, "Waves per body length k of the prescribed curvature wave."),
];

const FRICTION: &[Field] = &[
    f("mu_f", MU, Def("1.0"), "Forward friction coefficient μ_f of eq 4.7."),
    f("mu_b", MU, Def("1.0"), "Backward friction coefficient μ_b of eq 4.7."),
    f("mu_t", MU, Def("1.5"), "Transverse friction coefficient μ_t of eq 4.7."),
];

const FRICTION_TABLE: &[Field] = &[
    f(
        "theta",
        Ty::List { item: &ANGLE_ITEM, min: 2, max: 361 },
        Req,
        "Angles θ between the scale direction and the direction of motion (Fig 3.5).",
    ),
    f("mu", Ty::List { item: &MU, min: 2, max: 361 }, Req, "Measured scale friction μ_θ at each angle (eq 3.2)."),
    f(
        "placeholder",
        Ty::Bool,
        Def("false"),
        "True when the numbers are illustrative and not measured. Results that use them say so.",
    ),
    f("source", Ty::Str, Opt, "Where the numbers come from."),
];

const FRICTION_TABLE_TY: Ty = Ty::Table(FRICTION_TABLE);

const SKIN: &[Field] = &[
    f("shape", Ty::Enum(ScaleShape::WORDS), Req, "Outline of each scale (Fig 3.5A)."),
    f("width", SMALL_LEN, Def(r#""5 mm""#), "Scale width w."),
    f("length", SMALL_LEN, Def(r#""6 mm""#), "Scale length l."),
    f("opening_angle", Ty::Qty(Dim::ANGLE, Range::between(0.0, PI / 2.0)), Def(r#""30 deg""#), "Opening angle α between the skin base and the scale."),
    f("arrangement", Ty::Enum(Arrangement::WORDS), Req, "Reversed (RA, 180°), collateral (CA, 0°) or orthogonal (OA, 90°) orientation difference between the mirrored rows."),
    f("rows", Ty::Int { min: 2, max: 16 }, Def("2"), "Rows of scales across the belly, in mirrored pairs."),
    f("pitch", SMALL_LEN, Def(r#""6 mm""#), "Spacing of scales along a row. Scales that sit side by side (RA) need a pitch above their width, or they fuse."),
    f("base_thickness", SMALL_LEN, Def(r#""1 mm""#), "Thickness of the soft skin base."),
    f("scale_thickness", SMALL_LEN, Def(r#""0.8 mm""#), "Thickness of the rigid scales."),
    f("substrate", Ty::Str, Req, "Substrate the robot moves on; names a table in [skin.friction]."),
    f("friction", Ty::Map(&FRICTION_TABLE_TY), Req, "Scale friction tables μ_θ(θ), one per substrate: [skin.friction.<substrate>]."),
];

const ENVIRONMENT: &[Field] = &[
    f(
        "pipe_diameter",
        Ty::Qty(Dim::LENGTH, Range::above(0.0, 10.0)),
        Opt,
        "Inner diameter of a pipe the robot must fit (spiral pipe-fit check, in-pipe kinematics).",
    ),
    f(
        "gravity",
        Ty::Qty(Dim::ACCELERATION, Range::above(0.0, 100.0)),
        Def(r#""9.81 m/s^2""#),
        "Gravitational acceleration g of eq 4.7.",
    ),
];

const PID: &[Field] = &[
    f("kp", Ty::Num(Range::within(0.0, 1.0e6)), Def("2.0"), "Proportional gain, PWM duty counts per kPa of error."),
    f("ki", Ty::Num(Range::within(0.0, 1.0e6)), Def("4.0"), "Integral gain, duty counts per kPa·s."),
    f("kd", Ty::Num(Range::within(0.0, 1.0e6)), Def("0.0"), "Derivative gain, duty counts per kPa/s."),
];

pub const BOARDS: &[&str] = &["mega2560"];
pub const SENSORS: &[&str] = &["ASDXAVX100PGAA5"];

const FIRMWARE: &[Field] = &[
    f("board", Ty::Enum(BOARDS), Def(r#""mega2560""#), "Microcontroller board."),
    f(
        "sensor",
        Ty::Enum(SENSORS),
        Def(r#""ASDXAVX100PGAA5""#),
        "Pressure sensor part number (sets the transfer function and the range).",
    ),
    f(
        "valve_pins",
        Ty::List { item: &PIN_ITEM, min: 0, max: 16 },
        Def("[]"),
        "PWM pins that drive the valve MOSFETs, one per air path, in path order.",
    ),
    f(
        "sensor_pins",
        Ty::List { item: &PIN_ITEM, min: 0, max: 16 },
        Def("[]"),
        "Analog pins of the pressure sensors, one per valve, in path order.",
    ),
    f(
        "step_pins",
        Ty::List { item: &PIN_ITEM, min: 0, max: 32 },
        Def("[]"),
        "Step pins of the stepper drivers (arm), one per cable.",
    ),
    f(
        "dir_pins",
        Ty::List { item: &PIN_ITEM, min: 0, max: 32 },
        Def("[]"),
        "Direction pins of the stepper drivers (arm), one per cable.",
    ),
    f("pid", Ty::Table(PID), Def("{}"), "PID gains of every pressure channel."),
    f(
        "loop_rate",
        Ty::Qty(Dim::FREQUENCY, Range::above(0.0, 10_000.0)),
        Def(r#""200 Hz""#),
        "Rate of the fixed-rate control loop.",
    ),
    f("samples", Ty::Int { min: 4, max: 4096 }, Def("64"), "Table samples per waveform period."),
    f(
        "max_pressure",
        PRESSURE,
        Opt,
        "Highest setpoint the firmware may command; every setpoint is clamped to it. Required for pneumatic robots.",
    ),
    f("baud", Ty::Int { min: 300, max: 2_000_000 }, Def("115200"), "Serial baud rate."),
    f(
        "deadman",
        PERIOD,
        Opt,
        "Dead-man timeout: while the robot moves, the longest it goes without a command it runs, or a good framed line, on Serial before it stops (planar and spiral: valves off; arm: cables held). Absent: no dead-man. See docs/serial.md.",
    ),
    f(
        "telemetry_rate",
        Ty::Qty(Dim::FREQUENCY, Range::above(0.0, 10_000.0)),
        Opt,
        "Telemetry lines per second while the robot moves (while stopped, one per `t` request). Absent: as fast as the wire allows, each line taking at most half of its interval at `baud`.",
    ),
    f(
        "leak_time",
        PERIOD,
        Def(r#""1 s""#),
        "Leak fault: how long a pressure channel may spend at full duty more than `leak_margin` below its setpoint, in net (time near its setpoint counts back), before the firmware latches a FAULT and vents. Longer than the slowest fill the design asks for. See docs/serial.md.",
    ),
    f(
        "leak_margin",
        PRESSURE,
        Def(r#""20 kPa""#),
        "Leak fault: how far below its setpoint a channel at full duty must stay, for `leak_time`, to count as unable to hold pressure.",
    ),
];

const SIMULATION: &[Field] = &[
    f("body_points", Ty::Int { min: 8, max: 100_000 }, Def("64"), "Points along the body in the serpentine simulator."),
    f("steps_per_period", Ty::Int { min: 8, max: 1_000_000 }, Def("400"), "Time steps per drive period."),
    f("inertia", Ty::Enum(Inertia::WORDS), Def(r#""full""#), "`full` integrates the COM dynamics with inertia (Froude number); `quasi-static` drops inertia."),
    f("friction_law", Ty::Enum(FrictionLaw::WORDS), Def(r#""hu""#), "`hu`: eq 4.7 as written, each direction's μ acting on its own velocity component (Hu et al. 2009). `max-dissipation`: the anisotropic Coulomb law of maximum dissipation, whose force lies on the friction ellipse; MuJoCo's elliptic cone applies it, so it is the law to compare the exported MJCF with."),
    f("periods", Ty::Int { min: 1, max: 1_000_000 }, Def("10"), "Periods to simulate by default."),
    f("restart_steps", Ty::Int { min: 0, max: 20 }, Def("0"), "Navigation environment, full inertia: k ≥ 1 restarts the integrator at every period start, where the drive's rate jumps (a new bias ramp, a flip of the wave), and splits the period's first step into k steps dt/2^(k−1), dt/2^(k−1), dt/2^(k−2), …, dt/2 (backward Euler, then variable-step BDF2) to resolve the quick relaxation that follows. 0: BDF2 runs through the jump, with an error of first order in dt there."),
];

const EXPORT: &[Field] = &[
    f("links_per_half_module", Ty::Int { min: 1, max: 64 }, Opt, "Links K per half-module (per section for spiral and arm) in URDF/MJCF; when absent the smallest K whose shape error stays under shape_tolerance."),
    f("shape_tolerance", SMALL_LEN, Def(r#""1 mm""#), "Largest allowed distance between the link chain and the PCC arcs."),
    f("actuators", Ty::Enum(Actuators::WORDS), Def(r#""air-paths""#), "What the MJCF's actuators and controls.csv's columns are. `air-paths`: one actuator per air path (planar, spiral), its control the path's pressure in kPa as the firmware's tables hold it, turned into each hinge's bending moment through the air-path map and K_b (a fixed tendon per path). `joints`: one position actuator per hinge, its control the hinge's target angle in rad. The arm's actuators are its cables either way."),
];

const POSE: &[Field] = &[
    f("name", Ty::Str, Req, "Name of the pose, used in model.json."),
    f("bend", Ty::List { item: &ANGLE_ITEM, min: 1, max: 50 }, Req, "Bend angle φ_b of each section, tail first."),
    f(
        "direction",
        Ty::List { item: &ANGLE_ITEM, min: 1, max: 50 },
        Opt,
        "Bending-plane direction of each section; 0 when absent.",
    ),
];

/// The top level of a design.
pub const DESIGN: &[Field] = &[
    f("robot", Ty::Table(ROBOT), Req, "What the robot is."),
    f(
        "planar",
        Ty::Table(PLANAR),
        Opt,
        "Body of a planar traveling-wave snake (required when robot.family = \"planar\").",
    ),
    f("spiral", Ty::Table(SPIRAL), Opt, "Body of a spiral snake (required when robot.family = \"spiral\")."),
    f("arm", Ty::Table(ARM), Opt, "Body of a cable-driven arm (required when robot.family = \"arm\")."),
    f("material", Ty::Table(MATERIAL), Def("{}"), "Body material."),
    f("waveform", Ty::Table(WAVEFORM), Req, "The drive."),
    f("friction", Ty::Table(FRICTION), Def("{}"), "Friction coefficients of eq 4.7, used when there is no skin."),
    f("skin", Ty::Table(SKIN), Opt, "Snakeskin on the belly (planar, chapter 3)."),
    f("environment", Ty::Table(ENVIRONMENT), Def("{}"), "Where the robot moves."),
    f("firmware", Ty::Table(FIRMWARE), Opt, "Arduino firmware settings."),
    f("simulation", Ty::Table(SIMULATION), Def("{}"), "Settings of `snakec simulate`."),
    f("export", Ty::Table(EXPORT), Def("{}"), "Settings of the URDF/MJCF export."),
    f("poses", Ty::Tables(POSE), Def("[]"), "Static poses of the arm, [[poses]]."),
];

/// Finds the field description at a dotted path of field names, for error hints.
pub fn lookup(path: &[&str]) -> Option<&'static Field> {
    let mut fields = DESIGN;
    let mut found = None;
    for part in path {
        let fld = fields.iter().find(|f| f.name == *part)?;
        found = Some(fld);
        fields = match &fld.ty {
            Ty::Table(t) | Ty::Tables(t) => t,
            _ => &[],
        };
    }
    found
}
