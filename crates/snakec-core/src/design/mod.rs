//! The design stage: TOML text in, a typed, SI-unit, validated [`Design`] out.
//!
//! parse ([`tree`]) → apply `--set` overrides → check against the language
//! ([`read`], driven by [`spec`]) → typed extraction ([`typed`]) → semantic checks
//! ([`checks`], one file per check). Later stages only ever see a validated `Design`.

pub mod board;
pub mod checks;
pub mod read;
pub mod schema;
pub mod spec;
pub mod tree;
pub mod typed;
pub mod units;

use crate::diag::{has_errors, Diagnostic, FileId, Sources, Span};
use read::{C, V};

/// An enum of the design language with its words: `WORDS` (what the spec accepts, in
/// order), `as_str` (what artifacts print) and `parse`, from one list, so the reader,
/// the schema and the emitters cannot spell a value differently.
macro_rules! words {
    ($(#[$m:meta])* pub enum $name:ident { $($(#[$vm:meta])* $variant:ident = $word:literal,)* }) => {
        $(#[$m])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum $name { $($(#[$vm])* $variant,)* }

        impl $name {
            pub const WORDS: &'static [&'static str] = &[$($word,)*];

            pub fn as_str(self) -> &'static str {
                match self { $($name::$variant => $word,)* }
            }

            pub fn parse(word: &str) -> Option<$name> {
                match word { $($word => Some($name::$variant),)* _ => None }
            }
        }
    };
}

words! {
    pub enum Family {
        Planar = "planar",
        Spiral = "spiral",
        Arm = "arm",
    }
}

impl Family {
    /// The waveform kinds that can drive a robot of this family.
    pub fn drives(self) -> &'static [WaveKind] {
        match self {
            Family::Planar => &[WaveKind::PiecewiseLinear, WaveKind::Sinusoidal, WaveKind::Curvature],
            Family::Spiral => &[WaveKind::Spiral],
            Family::Arm => &[WaveKind::Cable],
        }
    }
}

/// A validated design. All quantities are SI (m, kg, s, rad, Pa).
#[derive(Clone, Debug)]
pub struct Design {
    pub name: String,
    pub description: String,
    pub family: Family,
    pub body: Body,
    pub material: Material,
    pub waveform: Waveform,
    pub friction: Friction,
    pub skin: Option<Skin>,
    pub environment: Environment,
    pub firmware: Option<Firmware>,
    pub simulation: Simulation,
    pub export: Export,
    pub poses: Vec<Pose>,
    /// The checked tree, kept for spans and for sweeps over dotted paths.
    pub tree: C,
}

#[derive(Clone, Debug)]
pub enum Body {
    Planar(Planar),
    Spiral(Spiral),
    Arm(Arm),
}

words! {
    pub enum Side {
        Left = "left",
        Right = "right",
    }
}

impl Phase {
    /// The direction the wave runs, as a sign: +1 for `lag` (Fig 2.9, the design's
    /// forward), −1 for `lead`. The one statement of that convention.
    pub fn sign(self) -> f64 {
        match self {
            Phase::Lag => 1.0,
            Phase::Lead => -1.0,
        }
    }

    pub fn reversed(self) -> Phase {
        match self {
            Phase::Lag => Phase::Lead,
            Phase::Lead => Phase::Lag,
        }
    }
}

impl Side {
    /// How a chamber's pressure enters Δp = left − right (eq 4.6): +1 on the left side,
    /// −1 on the right. The one statement of that convention.
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// Where a chamber sits in its module.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChamberPos {
    pub side: Side,
    /// Segment along the module, 0 = proximal (tail side).
    pub segment: usize,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Routing {
    Auto,
    /// One row per module type; row[c] is the 1-based path feeding chamber c+1.
    Table(Vec<Vec<usize>>),
}

#[derive(Clone, Debug)]
pub struct Planar {
    pub modules: usize,
    pub paths: usize,
    pub layout: Vec<ChamberPos>,
    pub routing: Routing,
    pub module_length: f64,
    pub module_width: f64,
    pub module_height: f64,
    pub wall_thickness: f64,
    pub bellows: usize,
    pub channel_diameter: f64,
    pub link_length: f64,
    /// K_b of eq 4.6, 1/(Pa·m).
    pub k_b: f64,
    pub line_density: Option<f64>,
}

impl Planar {
    /// Segments (half-modules for the default layout) per module.
    pub fn segments(&self) -> usize {
        self.layout.iter().map(|c| c.segment + 1).max().unwrap_or(0)
    }

    /// Body length L: the modules and the links between them.
    pub fn length(&self) -> f64 {
        self.modules as f64 * self.module_length + (self.modules.saturating_sub(1)) as f64 * self.link_length
    }
}

words! {
    pub enum Handedness {
        Right = "right",
        Left = "left",
    }
}

#[derive(Clone, Debug)]
pub struct Spiral {
    pub sections: usize,
    pub twist: f64,
    pub handedness: Handedness,
    pub section_length: f64,
    pub radius: f64,
    pub chamber_inner_radius: f64,
    pub chamber_outer_radius: f64,
    pub chamber_span: f64,
    pub ei: Option<f64>,
    pub tube_radius: f64,
    pub bellows: usize,
    pub wall_thickness: f64,
    pub draft: f64,
    /// Radial gap between the mold keys and their sockets, m.
    pub fit_clearance: f64,
}

#[derive(Clone, Debug)]
pub enum Trajectory {
    Circle { center: [f64; 3], radius: f64, normal: [f64; 3], period: f64, samples: usize },
    Line { start: [f64; 3], end: [f64; 3], period: f64, samples: usize },
}

impl Trajectory {
    pub const CIRCLE: &'static str = "circle";
    pub const LINE: &'static str = "line";
    /// The `kind` words of `[arm.trajectory]`.
    pub const KINDS: &'static [&'static str] = &[Trajectory::CIRCLE, Trajectory::LINE];

    pub fn kind(&self) -> &'static str {
        match self {
            Trajectory::Circle { .. } => Trajectory::CIRCLE,
            Trajectory::Line { .. } => Trajectory::LINE,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Arm {
    pub sections: usize,
    pub section_length: f64,
    pub radius: f64,
    pub cables: usize,
    pub cable_offset: f64,
    pub endcap_thickness: f64,
    pub backbone_diameter: f64,
    pub cavity_diameter: f64,
    /// Bending stiffness K_b of eq 6.12, N·m².
    pub k_b: f64,
    /// Immersion coefficient K_c of eq 6.11, N/m².
    pub k_c: f64,
    pub pulley_radius: f64,
    pub steps_per_rev: u32,
    pub microsteps: u32,
    /// Radial gap between printed parts that slot together, m.
    pub fit_clearance: f64,
    pub trajectory: Option<Trajectory>,
    /// Largest tip error the IK may make along the trajectory, m.
    pub tolerance: f64,
}

#[derive(Clone, Debug)]
pub struct Material {
    pub name: String,
    pub youngs_modulus: Option<f64>,
    pub density: Option<f64>,
    pub poisson: f64,
}

words! {
    pub enum WaveKind {
        PiecewiseLinear = "piecewise-linear",
        Sinusoidal = "sinusoidal",
        Spiral = "spiral",
        Curvature = "curvature",
        Cable = "cable",
    }
}

words! {
    pub enum Phase {
        /// Each path lags the previous one (c = -1 in eq 4.9 as printed, Fig 2.9).
        Lag = "lag",
        /// Each path leads the previous one (c = +1): the wave reverses.
        Lead = "lead",
    }
}

words! {
    pub enum Steer {
        None = "none",
        Left = "left",
        Right = "right",
    }
}

#[derive(Clone, Debug)]
pub struct Waveform {
    pub kind: WaveKind,
    /// p_m, Pa. Zero where the drive is not a pressure wave.
    pub amplitude: f64,
    pub period: f64,
    pub phase: Phase,
    pub steer: Steer,
    pub bias: f64,
    pub bend: Option<f64>,
    pub epsilon: Option<f64>,
    pub wavenumber: Option<f64>,
}

#[derive(Clone, Copy, Debug)]
pub struct Friction {
    pub mu_f: f64,
    pub mu_b: f64,
    pub mu_t: f64,
}

words! {
    pub enum ScaleShape {
        Triangular = "triangular",
        Circular = "circular",
        Trapezoidal = "trapezoidal",
    }
}

words! {
    pub enum Arrangement {
        /// Reversed: rows differ by 180°.
        Ra = "RA",
        /// Collateral: rows differ by 0°.
        Ca = "CA",
        /// Orthogonal: rows differ by 90°.
        Oa = "OA",
    }
}

#[derive(Clone, Debug)]
pub struct FrictionTable {
    pub theta: Vec<f64>,
    pub mu: Vec<f64>,
    pub placeholder: bool,
    pub source: String,
}

#[derive(Clone, Debug)]
pub struct Skin {
    pub shape: ScaleShape,
    pub width: f64,
    pub length: f64,
    pub opening_angle: f64,
    pub arrangement: Arrangement,
    pub rows: usize,
    pub pitch: f64,
    pub base_thickness: f64,
    pub scale_thickness: f64,
    pub substrate: String,
    /// Friction tables by substrate name, sorted by name.
    pub friction: Vec<(String, FrictionTable)>,
}

impl Skin {
    /// The table of the substrate in use (validated to exist).
    pub fn table(&self) -> Option<&FrictionTable> {
        self.friction.iter().find(|(n, _)| *n == self.substrate).map(|(_, t)| t)
    }
}

#[derive(Clone, Debug)]
pub struct Environment {
    pub pipe_diameter: Option<f64>,
    pub gravity: f64,
}

#[derive(Clone, Copy, Debug)]
pub struct Pid {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
}

#[derive(Clone, Debug)]
pub struct Firmware {
    pub board: String,
    pub sensor: String,
    /// Digital pin numbers; analog inputs A0.. are 54...
    pub valve_pins: Vec<u8>,
    pub sensor_pins: Vec<u8>,
    pub step_pins: Vec<u8>,
    pub dir_pins: Vec<u8>,
    pub pid: Pid,
    pub loop_rate: f64,
    pub samples: usize,
    pub max_pressure: Option<f64>,
    pub baud: u32,
    /// Longest silence on Serial while moving before the robot stops, s.
    pub deadman: Option<f64>,
    /// Telemetry lines per second while moving; `None`: as fast as the wire allows.
    pub telemetry_rate: Option<f64>,
    /// Leak fault: time at full duty far below the setpoint before a FAULT, s.
    pub leak_time: f64,
    /// Leak fault: how far below the setpoint counts as far, Pa.
    pub leak_margin: f64,
}

words! {
    pub enum Inertia {
        Full = "full",
        QuasiStatic = "quasi-static",
    }
}

#[derive(Clone, Debug)]
pub struct Simulation {
    pub body_points: usize,
    pub steps_per_period: usize,
    pub inertia: Inertia,
    pub friction_law: FrictionLaw,
    pub periods: usize,
    /// The navigation environment's graded restart at each period start (0: none).
    pub restart_steps: usize,
}

words! {
    /// How anisotropic Coulomb friction turns a sliding velocity into a force.
    pub enum FrictionLaw {
        /// Eq 4.7: f = −ρg(μ_l·u_t t̂ + μ_t·u_n n̂)/|u|.
        Hu = "hu",
        /// f = −ρg(μ_l²·u_t t̂ + μ_t²·u_n n̂)/√(μ_l²u_t² + μ_t²u_n²): the point of the
        /// friction ellipse that dissipates most, as MuJoCo's elliptic cone.
        MaxDissipation = "max-dissipation",
    }
}

words! {
    /// What the MJCF's actuators stand for.
    pub enum Actuators {
        /// One actuator per air path (planar, spiral), its control a pressure in kPa.
        AirPaths = "air-paths",
        /// One actuator per hinge, its control the hinge's target angle in rad.
        Joints = "joints",
    }
}

#[derive(Clone, Debug)]
pub struct Export {
    pub links_per_half_module: Option<usize>,
    pub shape_tolerance: f64,
    pub actuators: Actuators,
}

#[derive(Clone, Debug)]
pub struct Pose {
    pub name: String,
    pub bend: Vec<f64>,
    pub direction: Vec<f64>,
}

impl Design {
    /// Number of independently driven air paths (0 for the cable arm).
    pub fn air_paths(&self) -> usize {
        match &self.body {
            Body::Planar(p) => p.paths,
            Body::Spiral(_) => 3,
            Body::Arm(_) => 0,
        }
    }

    /// The span of a field by its dotted path, e.g. `planar.routing[1][2]`.
    pub fn span(&self, path: &str) -> Span {
        span_in(&self.tree, path).unwrap_or_else(|| self.tree.span.clone())
    }

    /// True if the user wrote this field (rather than it taking its default).
    pub fn given(&self, path: &str) -> bool {
        lookup(&self.tree, path).is_some_and(|c| c.given)
    }
}

/// Finds a checked value by dotted path with `[i]` indices.
pub fn lookup<'a>(root: &'a C, path: &str) -> Option<&'a C> {
    let mut cur = root;
    for part in path.split('.') {
        let (name, idx) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !name.is_empty() {
            let V::Table(t) = &cur.v else { return None };
            cur = t.get(name)?;
        }
        for ix in idx.split('[').filter(|s| !s.is_empty()) {
            let i: usize = ix.trim_end_matches(']').parse().ok()?;
            let V::List(items) = &cur.v else { return None };
            cur = items.get(i)?;
        }
    }
    Some(cur)
}

fn span_in(root: &C, path: &str) -> Option<Span> {
    // Fall back to the nearest enclosing value that exists.
    let mut p = path.to_string();
    loop {
        if let Some(c) = lookup(root, &p) {
            return Some(c.span.clone());
        }
        let cut = p.rfind(['.', '['])?;
        p.truncate(cut);
    }
}

/// Runs the whole design stage on a source and its overrides.
pub fn load(sources: &Sources, file: FileId, overrides: &[FileId]) -> (Option<Design>, Vec<Diagnostic>) {
    let mut diags = Vec::new();
    let mut doc = match tree::parse(file, sources.text(file)) {
        Ok(doc) => doc,
        Err(errs) => return (None, errs),
    };
    for &o in overrides {
        match tree::parse_override(o, sources.text(o)) {
            Ok(ov) => {
                if let Err(d) = tree::apply_override(&mut doc, ov) {
                    diags.push(d);
                }
            }
            Err(d) => diags.push(d),
        }
    }
    if has_errors(&diags) {
        return (None, diags);
    }
    let Some(checked) = read::read(&doc, &mut diags) else {
        return (None, diags);
    };
    let design = match typed::extract(checked, &mut diags) {
        Some(d) => d,
        None => return (None, diags),
    };
    checks::run(&design, &mut diags);
    if has_errors(&diags) {
        (None, diags)
    } else {
        (Some(design), diags)
    }
}
