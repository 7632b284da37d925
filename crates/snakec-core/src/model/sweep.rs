//! Design-space sweeps: a grid over numeric design fields named by dotted TOML paths,
//! and per-family metrics at every point, as tidy CSV rows.
//!
//! The base design is validated once. A point then changes only the varied fields:
//! - fast path: for fields the typed [`Design`] holds directly, the SI value is set into
//!   a per-chunk copy of the validated design, checked against the field's range from
//!   the language description, and the semantic checks are run on the result, which
//!   is what `--set` would do;
//! - slow path, for every other field (whole numbers such as `spiral.sections` that
//!   change the design's structure, table entries): the values are written as
//!   `--set` overrides and the design goes through [`crate::design::load`] again.
//!
//! A point that is not a valid design (what `check --set` would refuse) has no row; the
//! plot data keeps it, as NaN metrics. Rows are in row-major order of the grid, the
//! first `--vary` outermost, whatever the thread count: chunks are computed in parallel
//! and joined in order. A shard K/N is the K-th of N contiguous row ranges, so shards
//! concatenate to the whole CSV.

use crate::design::spec::{self, Ty};
use crate::design::units::{self, Dim};
use crate::design::{self, Arrangement, Body, Design, Family};
use crate::diag::{Diagnostic, FileId, Sources};
use crate::model::{arm, cable, friction, locomotion, spiral};
use rayon::prelude::*;

/// One varied field.
#[derive(Clone, Debug)]
pub struct Axis {
    pub path: String,
    /// The `--vary` text, and its span once registered as a pseudo-file.
    pub text: String,
    span: Option<crate::diag::Span>,
    pub start: f64,
    pub step: f64,
    pub count: usize,
    kind: FieldKind,
    setter: Option<Setter>,
    /// The words of a word axis (`waveform.steer=left,right`), whose values are their
    /// indices 0, 1, ...; empty for a numeric axis.
    pub words: Vec<&'static str>,
}

impl Axis {
    #[inline]
    pub fn value(&self, i: usize) -> f64 {
        self.start + self.step * i as f64
    }

    /// Whether a value is in the field's range from the design language.
    #[inline]
    fn in_range(&self, v: f64) -> bool {
        match self.kind {
            FieldKind::Num(r) | FieldKind::Qty(_, r) => r.contains(v),
            FieldKind::Int | FieldKind::Word(_) => true,
        }
    }

    /// The field's SI unit (`rad`, `m`, ...), the unit of its column; `1` for plain
    /// and whole numbers.
    pub fn si_unit(&self) -> String {
        match self.kind {
            FieldKind::Qty(dim, _) => dim.si_unit(),
            FieldKind::Num(_) | FieldKind::Int => "1".to_string(),
            FieldKind::Word(_) => String::new(),
        }
    }

    /// The unit the user wrote the range's start in, and its size in SI units (e.g.
    /// `("deg", 0.01745…)`), for plots in the user's units; `None` for plain numbers.
    pub fn display_unit(&self) -> Option<(String, f64)> {
        if !self.words.is_empty() {
            return None;
        }
        let FieldKind::Qty(..) = self.kind else { return None };
        let start = self.text.split_once('=')?.1.split_once("..")?.0.trim();
        let unit = start.trim_start_matches(|c: char| c.is_ascii_digit() || "+-.eE".contains(c)).trim();
        let q = units::parse_quantity(&format!("1 {unit}")).ok()?;
        (!unit.is_empty() && q.si > 0.0).then(|| (unit.to_string(), q.si))
    }
}

#[derive(Clone, Copy, Debug)]
enum FieldKind {
    Int,
    Num(spec::Range),
    Qty(Dim, spec::Range),
    /// One of a field's words.
    Word(&'static [&'static str]),
}

/// How the fast path writes a value into a typed design.
#[derive(Clone, Copy, Debug)]
enum Setter {
    Field(fn(&mut Design, f64) -> bool),
    PoseBend(usize, usize),
    PoseDirection(usize, usize),
}

/// The metrics a sweep can report.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Metric {
    EncapsulatingRadius,
    Pitch,
    PipeSpeed,
    TravelAngle,
    PipeInterference,
    TipX,
    TipY,
    TipZ,
    CableContraction,
    CableContractionBaseline,
    SkinAnisotropy,
    MuF,
    MuB,
    MuT,
    Speed,
    TurningRate,
    GaitTravelAngle,
    LateralDrift,
    WorkPerMetre,
}

/// (metric, name, unit, family or None for any design with a skin, description).
pub const METRICS: &[(Metric, &str, &str, Option<Family>, &str)] = &[
    (
        Metric::EncapsulatingRadius,
        "encapsulating_radius",
        "m",
        Some(Family::Spiral),
        "radius R of the encapsulating cylinder, eq 5.25",
    ),
    (Metric::Pitch, "pitch", "m", Some(Family::Spiral), "axial length of one turn of the spiral"),
    (
        Metric::PipeSpeed,
        "pipe_speed",
        "m/s",
        Some(Family::Spiral),
        "speed along a pipe, eq 5.27 (negative for the lead drive)",
    ),
    (
        Metric::TravelAngle,
        "travel_angle",
        "rad",
        Some(Family::Spiral),
        "angle between the tail tangent and the central axis, eq 5.26",
    ),
    (
        Metric::PipeInterference,
        "pipe_interference",
        "m",
        Some(Family::Spiral),
        "R minus the pipe radius (negative: no wall contact)",
    ),
    (Metric::TipX, "tip_x", "m", Some(Family::Arm), "tip x of the first [[poses]] entry, eq 6.23"),
    (Metric::TipY, "tip_y", "m", Some(Family::Arm), "tip y of the first pose"),
    (Metric::TipZ, "tip_z", "m", Some(Family::Arm), "tip z of the first pose"),
    (
        Metric::CableContraction,
        "cable_contraction",
        "m",
        Some(Family::Arm),
        "largest cable contraction L - l of the first pose, immersed-cable statics",
    ),
    (
        Metric::CableContractionBaseline,
        "cable_contraction_baseline",
        "m",
        Some(Family::Arm),
        "the same under the geometric baseline, eq 6.28",
    ),
    (Metric::SkinAnisotropy, "skin_anisotropy", "1", None, "orthotropic friction anisotropy of the skin, eq 3.13/3.14"),
    (Metric::MuF, "mu_f", "1", None, "effective forward friction of the skin"),
    (Metric::MuB, "mu_b", "1", None, "effective backward friction of the skin"),
    (Metric::MuT, "mu_t", "1", None, "effective transverse friction of the skin"),
    (Metric::Speed, "speed", "m/s", Some(Family::Planar), "COM speed, serpentine dynamics eq 4.3-4.8"),
    (Metric::TurningRate, "turning_rate", "rad/s", Some(Family::Planar), "mean turning rate (positive: left)"),
    (
        Metric::GaitTravelAngle,
        "travel_angle",
        "rad",
        Some(Family::Planar),
        "direction of travel relative to the heading (positive: left; pi: tail first)",
    ),
    (
        Metric::LateralDrift,
        "lateral_drift",
        "m/s",
        Some(Family::Planar),
        "COM velocity across the heading (positive: left)",
    ),
    (
        Metric::WorkPerMetre,
        "work_per_metre",
        "J/m",
        Some(Family::Planar),
        "supply p.dV work per metre travelled (pneumatic drives)",
    ),
];

impl Metric {
    pub fn name(self) -> &'static str {
        METRICS.iter().find(|m| m.0 == self).map_or("", |m| m.1)
    }

    /// The metric of that name, preferring the one that applies to `d` (`travel_angle`
    /// names the spiral's eq 5.26 angle and a planar gait's).
    pub fn parse(s: &str, d: &Design) -> Option<Metric> {
        let mut named = METRICS.iter().filter(|m| m.1 == s).map(|m| m.0);
        let first = named.next()?;
        Some(std::iter::once(first).chain(named).find(|m| m.applies(d)).unwrap_or(first))
    }

    /// Whether the metric comes from the serpentine simulator (milliseconds a point).
    pub fn is_gait(self) -> bool {
        matches!(
            self,
            Metric::Speed | Metric::TurningRate | Metric::GaitTravelAngle | Metric::LateralDrift | Metric::WorkPerMetre
        )
    }

    /// Whether the metric means something for a design.
    pub fn applies(self, d: &Design) -> bool {
        match METRICS.iter().find(|m| m.0 == self).and_then(|m| m.3) {
            Some(f) => f == d.family,
            None => d.skin.is_some(),
        }
    }
}

/// The metrics reported when none are asked for.
pub fn default_metrics(d: &Design) -> Vec<Metric> {
    match d.family {
        Family::Spiral => vec![Metric::EncapsulatingRadius, Metric::Pitch, Metric::PipeSpeed],
        Family::Arm => vec![Metric::TipX, Metric::TipY, Metric::TipZ, Metric::CableContraction],
        Family::Planar => vec![
            Metric::Speed,
            Metric::TurningRate,
            Metric::GaitTravelAngle,
            Metric::LateralDrift,
            Metric::WorkPerMetre,
        ],
    }
}

/// The metrics named, each of which must apply to the design, or the family's defaults
/// ([`default_metrics`]) when none are named. `what` names the option in the messages
/// (`--metric` for the CLI).
pub fn metrics_for(names: &[String], d: &Design, what: &str) -> Result<Vec<Metric>, String> {
    let mut out = Vec::new();
    for name in names {
        match Metric::parse(name, d) {
            Some(m) if m.applies(d) => out.push(m),
            Some(_) => return Err(format!("{what} `{name}` does not apply to a {} design", d.family.as_str())),
            None => {
                let known: Vec<&str> = METRICS.iter().map(|m| m.1).collect();
                return Err(format!("unknown {what} `{name}`; known metrics: {}", known.join(", ")));
            }
        }
    }
    if out.is_empty() {
        out = default_metrics(d);
    }
    if out.is_empty() {
        return Err(format!("this design has no default sweep metrics; name some with {what}"));
    }
    Ok(out)
}

/// The gait of a planar design when one of `metrics` needs it, so that a point runs the
/// serpentine simulator once however many gait metrics it reports (`None`: none does).
fn gait_for(metrics: &[Metric], d: &Design) -> Option<Option<locomotion::Gait>> {
    metrics.iter().any(|m| m.is_gait()).then(|| locomotion::gait(d, &locomotion::Resolution::SWEEP))
}

/// A metric at a validated design, taking a gait metric from `gait` ([`gait_for`]).
fn value(m: Metric, d: &Design, gait: &Option<Option<locomotion::Gait>>) -> Option<f64> {
    match gait {
        Some(g) if m.is_gait() => g.as_ref().and_then(|g| gait_metric(m, g, d)),
        _ => compute(m, d),
    }
}

/// A gait metric from the gait of a planar design.
fn gait_metric(m: Metric, g: &locomotion::Gait, d: &Design) -> Option<f64> {
    match m {
        Metric::Speed => Some(g.speed),
        Metric::TurningRate => Some(g.turning_rate),
        Metric::GaitTravelAngle => Some(g.travel_angle),
        Metric::LateralDrift => Some(g.lateral_drift),
        Metric::WorkPerMetre => g.work_per_metre(d.waveform.period),
        _ => None,
    }
}

/// A metric at a validated design; `None` where the model has no answer (e.g. the cable
/// statics have no solution), which becomes an empty CSV cell.
#[inline]
pub fn compute(m: Metric, d: &Design) -> Option<f64> {
    if m.is_gait() {
        return locomotion::gait(d, &locomotion::Resolution::SWEEP).and_then(|g| gait_metric(m, &g, d));
    }
    match (&d.body, m) {
        (Body::Spiral(s), _) => {
            let theta = d.waveform.bend.unwrap_or(0.0);
            let gamma = spiral::signed_twist(s);
            match m {
                Metric::EncapsulatingRadius => {
                    Some(spiral::encapsulating_radius(theta, gamma, s.section_length, s.radius))
                }
                Metric::Pitch => Some(spiral::pitch(&spiral::screw(theta, gamma, s.section_length))),
                Metric::PipeSpeed => Some(spiral::pipe_speed(
                    &spiral::screw(theta, gamma, s.section_length),
                    s.radius,
                    d.waveform.period,
                    d.waveform.phase,
                )),
                Metric::TravelAngle => Some(spiral::travel_angle(&spiral::screw(theta, gamma, s.section_length))),
                Metric::PipeInterference => spiral::pipe_fit(d, s).map(|p| p.interference),
                _ => skin_metric(m, d),
            }
        }
        (Body::Arm(a), Metric::TipX | Metric::TipY | Metric::TipZ) => {
            let k = arm::Kin::of(a);
            let tip = k.tip(&arm::config(&k, &first_pose(d, a.sections)));
            Some(match m {
                Metric::TipX => tip.x,
                Metric::TipY => tip.y,
                _ => tip.z,
            })
        }
        (Body::Arm(a), Metric::CableContraction) => {
            let p = arm::params(a);
            let mut worst: f64 = 0.0;
            for (b, g) in first_pose(d, a.sections) {
                for c in cable::section_statics(&p, b, g).ok()? {
                    worst = worst.max(a.section_length - c.length);
                }
            }
            Some(worst)
        }
        (Body::Arm(a), Metric::CableContractionBaseline) => {
            let p = arm::params(a);
            let pose = first_pose(d, a.sections);
            Some(
                pose.iter()
                    .flat_map(|&(b, g)| cable::section_baseline(&p, b, g))
                    .map(|l| a.section_length - l)
                    .fold(0.0, f64::max),
            )
        }
        _ => skin_metric(m, d),
    }
}

/// The bends of the first `[[poses]]` entry, as the arm model reads them (straight
/// when the design has no pose).
fn first_pose(d: &Design, sections: usize) -> Vec<(f64, f64)> {
    d.poses.first().map_or_else(|| vec![(0.0, 0.0); sections], |p| arm::pose_bends(p, sections))
}

fn skin_metric(m: Metric, d: &Design) -> Option<f64> {
    let skin = d.skin.as_ref()?;
    let scale = friction::ScaleFriction::from_table(skin.table()?);
    let a: Arrangement = skin.arrangement;
    let mu = |deg: f64| friction::skin_mu(&scale, a, deg.to_radians());
    match m {
        Metric::SkinAnisotropy => Some(friction::skin_anisotropy(&scale, a)),
        Metric::MuF => Some(mu(0.0)),
        Metric::MuB => Some(mu(180.0)),
        Metric::MuT => Some(mu(90.0)),
        _ => None,
    }
}

/// Splits a dotted path into names and indices: `poses.0.bend.1` or `poses[0].bend[1]`.
fn parts(path: &str) -> Vec<String> {
    path.replace('[', ".").replace(']', "").split('.').filter(|p| !p.is_empty()).map(str::to_string).collect()
}

fn field_kind(path: &str) -> Result<FieldKind, String> {
    let ps = parts(path);
    let names: Vec<&str> = ps.iter().filter(|p| p.parse::<usize>().is_err()).map(String::as_str).collect();
    let f = spec::lookup(&names)
        .ok_or_else(|| format!("`{path}` is not a field of the design language (see `snakec schema`)"))?;
    let mut ty = &f.ty;
    // An index into a list selects its item type.
    if ps.last().is_some_and(|p| p.parse::<usize>().is_ok()) {
        if let Ty::List { item, .. } = ty {
            ty = item;
        }
    }
    match ty {
        Ty::Int { .. } => Ok(FieldKind::Int),
        Ty::Num(r) => Ok(FieldKind::Num(*r)),
        Ty::Qty(d, r) => Ok(FieldKind::Qty(*d, *r)),
        Ty::Enum(words) if path != "robot.family" => Ok(FieldKind::Word(words)),
        _ => Err(format!("`{path}` is not a numeric field or a choice of words")),
    }
}

fn setter(path: &str) -> Option<Setter> {
    // Plain numbers go where the reader puts them.
    if let Some(f) = design::typed::setter(path) {
        return Some(Setter::Field(f));
    }
    let ps = parts(path);
    if ps.len() == 4 && ps[0] == "poses" {
        let (i, j) = (ps[1].parse().ok()?, ps[3].parse().ok()?);
        return match ps[2].as_str() {
            "bend" => Some(Setter::PoseBend(i, j)),
            "direction" => Some(Setter::PoseDirection(i, j)),
            _ => None,
        };
    }
    None
}

/// Every field a sweep of a `family` design can vary, with its description in the
/// language: the numeric fields outside the other families' tables, and, in lists of
/// tables, their numeric list items, written with placeholders (`poses.N.bend.M`).
pub fn fields(family: Family) -> Vec<(String, &'static spec::Field)> {
    fn walk(
        fields: &'static [spec::Field],
        prefix: &str,
        family: Family,
        out: &mut Vec<(String, &'static spec::Field)>,
    ) {
        for f in fields {
            // Skip the bodies of the other families.
            if prefix.is_empty() && spec::FAMILIES.contains(&f.name) && f.name != family.as_str() {
                continue;
            }
            let path = if prefix.is_empty() { f.name.to_string() } else { format!("{prefix}.{}", f.name) };
            match &f.ty {
                Ty::Table(t) => walk(t, &path, family, out),
                Ty::Tables(t) => walk(t, &format!("{path}.N"), family, out),
                Ty::Int { .. } | Ty::Num(_) | Ty::Qty(..) => out.push((path, f)),
                Ty::Enum(_) if path != "robot.family" => out.push((path, f)),
                Ty::List { item, .. } if prefix.contains(".N") && matches!(item, Ty::Num(_) | Ty::Qty(..)) => {
                    out.push((format!("{path}.M"), f))
                }
                _ => {}
            }
        }
    }
    let mut out = Vec::new();
    walk(spec::DESIGN, "", family, &mut out);
    out
}

/// Resolves a bare field name such as `bend` or `twist` to the one numeric field of
/// that name a design of this family can have (`waveform.bend`, `spiral.twist`).
/// Dotted paths are returned unchanged.
pub fn resolve_path(name: &str, family: Family) -> Result<String, String> {
    if name.contains('.') || name.contains('[') {
        return Ok(name.to_string());
    }
    let mut found: Vec<String> =
        fields(family).into_iter().filter(|(p, f)| f.name == name && !p.contains(".N")).map(|(p, _)| p).collect();
    match found.len() {
        1 => Ok(found.remove(0)),
        0 => Err(format!(
            "`{name}` is not a numeric field of a {} design; give its dotted path (`snakec sweep --list-fields` lists them)",
            family.as_str()
        )),
        _ => Err(format!("`{name}` is ambiguous: {}", found.join(", "))),
    }
}

/// Parses `dotted.path=START..END:STEP`, the three values with units where the field
/// has a dimension. A bare field name is resolved with [`resolve_path`].
pub fn parse_axis(spec_text: &str, family: Family) -> Result<Axis, String> {
    let (path, range) =
        spec_text.split_once('=').ok_or_else(|| format!("`{spec_text}`: expected PATH=START..END:STEP"))?;
    let path = resolve_path(path.trim(), family)?;
    if let Some(first) = parts(&path).first() {
        if spec::FAMILIES.contains(&first.as_str()) && first != family.as_str() {
            return Err(format!(
                "`{path}` is a field of {first} robots, and this design is a {} robot",
                family.as_str()
            ));
        }
    }
    let kind = field_kind(&path)?;
    if let FieldKind::Word(allowed) = kind {
        return word_axis(spec_text, path, range, allowed);
    }
    let (start, rest) = range.split_once("..").ok_or_else(|| format!("`{spec_text}`: expected START..END:STEP"))?;
    let (end, step) =
        rest.rsplit_once(':').ok_or_else(|| format!("`{spec_text}`: expected START..END:STEP, the step after `:`"))?;
    let value = |t: &str, what: &str| -> Result<f64, String> {
        let t = t.trim();
        match kind {
            FieldKind::Int => t
                .parse::<i64>()
                .map(|n| n as f64)
                .map_err(|_| format!("{what} `{t}` of `{path}` must be a whole number")),
            FieldKind::Num(_) => {
                t.parse::<f64>().map_err(|_| format!("{what} `{t}` of `{path}` must be a plain number"))
            }
            FieldKind::Qty(dim, _) => match units::parse_quantity(t) {
                Ok(q) if q.dim == dim => Ok(q.si),
                Ok(q) => Err(format!(
                    "{what} `{t}` of `{path}` is in {}, but the field is {}",
                    q.dim.si_unit(),
                    dim.describe()
                )),
                Err(units::QtyError::NoUnit) => {
                    Err(format!("{what} `{t}` of `{path}` needs a unit, e.g. `{t}{}`", dim.example_unit()))
                }
                Err(_) => Err(format!("{what} `{t}` of `{path}` is not a quantity, e.g. `5{}`", dim.example_unit())),
            },
            FieldKind::Word(_) => unreachable!("word axes are parsed by word_axis"),
        }
    };
    let (start, end, step) = (value(start, "start")?, value(end, "end")?, value(step, "step")?);
    if !(step.is_finite() && step != 0.0) || (end - start) * step < 0.0 {
        return Err(format!("`{spec_text}`: the step must be non-zero and lead from START to END"));
    }
    let steps = ((end - start) / step + 1e-9).floor();
    // Also catches a NaN from an infinite range.
    if steps.is_nan() || steps >= MAX_POINTS as f64 {
        return Err(format!("`{spec_text}` has more than {MAX_POINTS} values"));
    }
    let count = steps as usize + 1;
    Ok(Axis {
        setter: setter(&path),
        path,
        text: spec_text.to_string(),
        span: None,
        start,
        step,
        count,
        kind,
        words: Vec::new(),
    })
}

/// `path=WORD,WORD,...` for a field that takes one of a set of words: each point goes
/// through the design reader with that word (the slow path).
fn word_axis(spec_text: &str, path: String, list: &str, allowed: &'static [&'static str]) -> Result<Axis, String> {
    let mut words = Vec::new();
    for w in list.split(',').map(|w| w.trim().trim_matches('"')) {
        let Some(&known) = allowed.iter().find(|a| **a == w) else {
            return Err(format!("`{spec_text}`: `{w}` is not a value of `{path}`; it takes {}", allowed.join(", ")));
        };
        if words.contains(&known) {
            return Err(format!("`{spec_text}`: `{w}` is given twice"));
        }
        words.push(known);
    }
    Ok(Axis {
        setter: None,
        path,
        text: spec_text.to_string(),
        span: None,
        start: 0.0,
        step: 1.0,
        count: words.len(),
        kind: FieldKind::Word(allowed),
        words,
    })
}

/// The largest grid a sweep accepts.
pub const MAX_POINTS: u64 = 1_000_000_000_000;

/// Formats a value of an axis as an override literal the design reader accepts.
fn literal(axis: &Axis, v: f64) -> String {
    match axis.kind {
        FieldKind::Word(_) => format!("\"{}\"", axis.words[v as usize]),
        FieldKind::Int => format!("{}", v.round() as i64),
        FieldKind::Num(_) => format!("{v:e}"),
        FieldKind::Qty(dim, _) => format!("\"{v:e} {}\"", dim.si_unit()),
    }
}

/// A prepared sweep.
pub struct Plan {
    pub base: Design,
    pub axes: Vec<Axis>,
    pub metrics: Vec<Metric>,
    /// The design source and its `--set` overrides, for the slow path.
    sources: Sources,
    file: FileId,
    overrides: Vec<FileId>,
    fast: bool,
    /// The CSV text of every grid value, per axis (small axes only): a row then copies
    /// its varied columns instead of formatting them again.
    labels: Vec<Option<Vec<String>>>,
    /// The checks that can refuse a point, each with the axes it reads, the design
    /// stage's first.
    gates: Vec<Gate>,
    /// Every axis some gate reads: while none of them moves, the verdict stands.
    gated_axes: u64,
    /// The encapsulating radius from per-value tables, when bend or twist is varied.
    radius: Option<RadiusKernel>,
    /// When the last axis can be evaluated in runs ([`Plan::evaluate_runs`]): whether
    /// each of its values is in its field's range.
    runs: Option<Vec<bool>>,
}

/// A check that can refuse a point, and the bit mask of the axes its verdict reads
/// ([`axis_bit`]): the fast path re-runs it only when one of those axes moves.
#[derive(Clone, Copy)]
struct Gate {
    check: &'static design::checks::Check,
    axes: u64,
}

/// The bit of axis `k` in a [`Gate`]'s mask; axes past 63 share the last bit, which
/// only re-runs a check more often than needed.
#[inline]
fn axis_bit(k: usize) -> u64 {
    1 << k.min(63)
}

/// [`spiral::encapsulating_radius`] with the parts of each bend and twist value made
/// once per grid value (their `sin_cos` and the bend's chord and midpoint): the same
/// arithmetic on the same inputs as [`compute`], so the same bits, at a fraction of the
/// time per point.
struct RadiusKernel {
    /// The bend axis and the part of each of its values (at the design's section length).
    bend: Option<(usize, Vec<spiral::BendPart>)>,
    /// The twist axis and the parts of its signed values, as columns.
    twist: Option<(usize, spiral::TwistParts)>,
}

impl RadiusKernel {
    /// Largest axis that gets a table.
    const MAX_VALUES: usize = 1 << 20;

    fn new(base: &Design, axes: &[Axis]) -> Option<RadiusKernel> {
        let Body::Spiral(s) = &base.body else { return None };
        let axis = |path: &str| {
            axes.iter().position(|a| {
                a.path == path && a.count <= Self::MAX_VALUES && matches!(a.setter, Some(Setter::Field(_)))
            })
        };
        // A bend's part holds the section length, so a varied length makes it per point.
        let l = s.section_length;
        let bend = axis("waveform.bend").filter(|_| axis("spiral.section_length").is_none()).map(|k| {
            let a = &axes[k];
            (k, (0..a.count).map(|i| spiral::BendPart::new(a.value(i), l)).collect())
        });
        // The sign that `signed_twist` gives the twist.
        let left = spiral::signed_twist(s) < 0.0;
        let twist = axis("spiral.twist").map(|k| {
            let a = &axes[k];
            (k, spiral::TwistParts::new((0..a.count).map(|i| if left { -a.value(i) } else { a.value(i) })))
        });
        (bend.is_some() || twist.is_some()).then_some(RadiusKernel { bend, twist })
    }

    /// The radius at a point whose varied fields are set in `d`, with grid indices `idx`.
    #[inline(always)]
    fn at(&self, d: &Design, idx: &[usize]) -> Option<f64> {
        let Body::Spiral(s) = &d.body else { return None };
        let b = match &self.bend {
            Some((k, t)) => t[idx[*k]],
            None => spiral::BendPart::new(d.waveform.bend.unwrap_or(0.0), s.section_length),
        };
        let t = match &self.twist {
            Some((k, t)) => t.get(idx[*k]),
            None => spiral::TwistPart::new(spiral::signed_twist(s)),
        };
        Some(spiral::encapsulating_radius_of(&b, &t, s.radius))
    }

    /// Whether [`Self::along`] can run over axis `k`: it has a table.
    fn tabulates(&self, k: usize) -> bool {
        self.bend.as_ref().is_some_and(|b| b.0 == k) || self.twist.as_ref().is_some_and(|t| t.0 == k)
    }

    /// The radii of the points whose axis `k` takes the indices `first..first +
    /// out.len()`, the other axes at `idx` (their values set in `d`): [`Self::at`] at
    /// each, as one loop over axis `k`'s table.
    #[inline]
    fn along(&self, d: &Design, idx: &[usize], k: usize, first: usize, out: &mut [f64]) {
        let Body::Spiral(s) = &d.body else {
            out.fill(f64::NAN);
            return;
        };
        match (&self.bend, &self.twist) {
            (Some((kb, bends)), twist) if *kb == k => {
                let t = match twist {
                    Some((kt, t)) => t.get(idx[*kt]),
                    None => spiral::TwistPart::new(spiral::signed_twist(s)),
                };
                spiral::encapsulating_radii_over_bends(bends, first, &t, s.radius, out);
            }
            (bend, Some((kt, twists))) if *kt == k => {
                let b = match bend {
                    Some((kb, t)) => t[idx[*kb]],
                    None => spiral::BendPart::new(d.waveform.bend.unwrap_or(0.0), s.section_length),
                };
                spiral::encapsulating_radii_over_twists(&b, twists, first, s.radius, out);
            }
            _ => {
                let mut at = idx.to_vec();
                for (i, o) in out.iter_mut().enumerate() {
                    at[k] = first + i;
                    *o = self.at(d, &at).unwrap_or(f64::NAN);
                }
            }
        }
    }
}

/// Counters over the evaluated points.
#[derive(Clone, Copy, Debug, Default)]
pub struct Stats {
    pub points: u64,
    pub invalid: u64,
    pub no_value: u64,
}

impl Plan {
    pub fn new(
        mut sources: Sources,
        file: FileId,
        overrides: Vec<FileId>,
        base: Design,
        mut axes: Vec<Axis>,
        metrics: Vec<Metric>,
    ) -> Plan {
        // Each --vary is a pseudo-file, so that a range error can point into it.
        for a in axes.iter_mut() {
            let id = sources.add("--vary", a.text.clone());
            a.span = Some(crate::diag::Span::new(id, 0..a.text.len()));
        }
        // The fast path needs a setter that applies to this design (a field of another
        // family, or a pose that does not exist, goes through the reader, which says why).
        let mut probe = base.clone();
        let fast = axes.iter().all(|a| {
            !matches!(a.kind, FieldKind::Int | FieldKind::Word(_))
                && match a.setter {
                    Some(Setter::Field(f)) => f(&mut probe, a.start),
                    Some(Setter::PoseBend(i, j)) => probe.poses.get(i).is_some_and(|p| j < p.bend.len()),
                    Some(Setter::PoseDirection(i, j)) => probe.poses.get(i).is_some_and(|p| j < p.direction.len()),
                    None => false,
                }
        });
        let mut buf = zmij::Buffer::new();
        let labels = axes
            .iter()
            .map(|a| {
                if !a.words.is_empty() {
                    return Some(a.words.iter().map(|w| w.to_string()).collect());
                }
                (a.count <= 1 << 20).then(|| (0..a.count).map(|i| buf.format(a.value(i)).to_string()).collect())
            })
            .collect();
        let mut gates: Vec<Gate> = design::checks::CHECKS
            .iter()
            .filter(|c| c.refuses)
            .map(|check| {
                let axes =
                    axes.iter().enumerate().filter(|(_, a)| check.reads(&a.path)).fold(0, |m, (k, _)| m | axis_bit(k));
                Gate { check, axes }
            })
            .collect();
        // A stable sort keeps the registry's order within each stage.
        gates.sort_by_key(|g| g.check.stage == design::checks::Stage::Model);
        let gated_axes = gates.iter().fold(0, |m, g| m | g.axes);
        let radius =
            if metrics.contains(&Metric::EncapsulatingRadius) { RadiusKernel::new(&base, &axes) } else { None };
        // Runs along the last axis need every metric from a table over it, and no
        // check that reads it (so that a run's verdict is that of its first point).
        let inner = axes.len().wrapping_sub(1);
        let runs = (fast
            && !axes.is_empty()
            && gated_axes & axis_bit(inner) == 0
            && metrics.iter().all(|&m| m == Metric::EncapsulatingRadius)
            && radius.as_ref().is_some_and(|k| k.tabulates(inner)))
        .then(|| {
            let a = &axes[inner];
            (0..a.count).map(|i| a.in_range(a.value(i))).collect()
        });
        Plan { base, axes, metrics, sources, file, overrides, fast, labels, gates, gated_axes, radius, runs }
    }

    /// Sends every point through the design reader, as `--set` does; for checking the
    /// fast path and for measuring what it saves.
    pub fn force_full_validation(&mut self) {
        self.fast = false;
    }

    /// The design, its overrides and the `--vary` texts, for rendering diagnostics.
    pub fn sources(&self) -> &Sources {
        &self.sources
    }

    /// Whether every point takes the fast path.
    pub fn is_fast(&self) -> bool {
        self.fast
    }

    /// Number of grid points, or `None` beyond [`MAX_POINTS`].
    pub fn checked_total(&self) -> Option<u64> {
        self.axes.iter().try_fold(1u64, |t, a| t.checked_mul(a.count as u64)).filter(|&t| t <= MAX_POINTS)
    }

    pub fn total(&self) -> u64 {
        self.checked_total().unwrap_or(MAX_POINTS)
    }

    /// The CSV header line.
    pub fn header(&self) -> String {
        self.columns().join(",") + "\n"
    }

    /// The grid indices of a row: the last axis varies fastest.
    #[inline]
    fn coords(&self, mut row: u64, out: &mut [usize]) {
        for (k, a) in self.axes.iter().enumerate().rev() {
            out[k] = (row % a.count as u64) as usize;
            row /= a.count as u64;
        }
    }

    /// Evaluates rows `range` into CSV text (valid points only), with the grid values
    /// and metric values of every point handed to `sink` (for plots) when given.
    pub fn rows(
        &self,
        range: std::ops::Range<u64>,
        out: &mut String,
        mut sink: Option<&mut Vec<f64>>,
        first_error: &mut Option<Vec<Diagnostic>>,
    ) -> Stats {
        out.clear();
        out.reserve((range.end - range.start) as usize * (2 + 20 * (self.axes.len() + self.metrics.len())));
        let (na, nm) = (self.axes.len(), self.metrics.len());
        let mut buf = zmij::Buffer::new();
        self.evaluate(range, first_error, true, |b, _, n| {
            // A point that `check` would refuse has no row: a sweep never answers there.
            for r in (0..n).filter(|&r| b.valid[r]) {
                for k in 0..na {
                    if k > 0 {
                        out.push(',');
                    }
                    match &self.labels[k] {
                        Some(l) => out.push_str(&l[b.idx[r * na + k]]),
                        None => out.push_str(buf.format(b.vals[r * na + k])),
                    }
                }
                for &x in &b.metrics[r * nm..(r + 1) * nm] {
                    out.push(',');
                    if x.is_finite() {
                        out.push_str(buf.format(x));
                    }
                }
                out.push('\n');
            }
            if let Some(s) = sink.as_deref_mut() {
                for r in 0..n {
                    s.extend_from_slice(&b.vals[r * na..(r + 1) * na]);
                    s.extend_from_slice(&b.metrics[r * nm..(r + 1) * nm]);
                }
            }
        })
    }

    /// Evaluates rows `range` as columns: the varied fields, then the metrics, of the
    /// valid points only (the rows of the CSV, as numbers; a metric without a value is
    /// NaN). Chunks run in parallel; `cancel` stops the work between chunks, and the
    /// result is then `None`.
    pub fn table(&self, range: std::ops::Range<u64>, cancel: &std::sync::atomic::AtomicBool) -> Option<Table> {
        let chunk = self.chunk_rows(1024);
        let width = self.axes.len() + self.metrics.len();
        let chunks: Vec<std::ops::Range<u64>> =
            (range.start..range.end).step_by(chunk as usize).map(|s| s..(s + chunk).min(range.end)).collect();
        let parts: Vec<Option<Table>> = chunks
            .into_par_iter()
            .map(|r| {
                if cancel.load(std::sync::atomic::Ordering::Relaxed) {
                    return None;
                }
                let mut t = Table::empty(width);
                self.table_into(r, &mut t, None, true);
                Some(t)
            })
            .collect();
        let mut table = Table::empty(width);
        for part in parts {
            let part = part?;
            for (all, c) in table.columns.iter_mut().zip(part.columns) {
                all.extend_from_slice(&c);
            }
            for run in part.runs {
                table.push_run(run.0, run.1);
            }
            table.stats.points += part.stats.points;
            table.stats.invalid += part.stats.invalid;
            table.stats.no_value += part.stats.no_value;
            if table.first_error.is_none() {
                table.first_error = part.first_error;
            }
        }
        Some(table)
    }

    /// Rows per parallel chunk: `closed_form` for metrics of microseconds a point, and a
    /// few rows for the simulator's milliseconds, so that the threads share the work
    /// evenly and the progress bar moves.
    fn chunk_rows(&self, closed_form: u64) -> u64 {
        if self.metrics.iter().any(|m| m.is_gait()) || !self.fast {
            4
        } else {
            closed_form
        }
    }

    /// Evaluates rows `range` into `t`'s columns (emptied first), as [`Self::table`]
    /// does but on this thread, with every point's grid and metric values appended to
    /// `sink` when given, as [`Self::rows`] does. Without `values`, the varied fields'
    /// columns stay empty (`t.runs` says which grid points the rows are).
    fn table_into(&self, range: std::ops::Range<u64>, t: &mut Table, mut sink: Option<&mut Vec<f64>>, values: bool) {
        let (na, nm) = (self.axes.len(), self.metrics.len());
        for (k, c) in t.columns.iter_mut().enumerate() {
            c.clear();
            if values || k >= na {
                c.reserve((range.end - range.start) as usize);
            }
        }
        t.runs.clear();
        t.first_error = None;
        let runs = &mut t.runs;
        let columns = &mut t.columns;
        let grid = values || sink.is_some();
        t.stats = self.evaluate(range, &mut t.first_error, grid, |b, row, n| {
            let (vals, metrics) = columns.split_at_mut(na);
            if nm == 1 && b.valid[..n].iter().all(|&v| v) {
                // The common case: one metric, every point valid.
                metrics[0].extend_from_slice(&b.metrics[..n]);
                if values {
                    for (k, col) in vals.iter_mut().enumerate() {
                        col.extend((0..n).map(|r| b.vals[r * na + k]));
                    }
                }
                push_run(runs, row, n as u32);
            } else {
                for r in (0..n).filter(|&r| b.valid[r]) {
                    if values {
                        for (col, &v) in vals.iter_mut().zip(&b.vals[r * na..(r + 1) * na]) {
                            col.push(v);
                        }
                    }
                    for (col, &v) in metrics.iter_mut().zip(&b.metrics[r * nm..(r + 1) * nm]) {
                        col.push(v);
                    }
                    push_run(runs, row + r as u64, 1);
                }
            }
            if let Some(s) = sink.as_deref_mut() {
                for r in 0..n {
                    s.extend_from_slice(&b.vals[r * na..(r + 1) * na]);
                    s.extend_from_slice(&b.metrics[r * nm..(r + 1) * nm]);
                }
            }
        });
    }

    /// The base design's own value of a varied field (SI), where the design gives it as
    /// a plain field, for marking the design's point on a plot.
    pub fn base_value(&self, axis: &Axis) -> Option<f64> {
        crate::design::typed::number_at(&self.base.tree, &axis.path)
    }

    /// The column names of [`Self::table`] (and the CSV header's fields).
    pub fn columns(&self) -> Vec<&str> {
        let mut h: Vec<&str> = self.axes.iter().map(|a| a.path.as_str()).collect();
        h.extend(self.metrics.iter().map(|m| m.name()));
        h
    }

    /// Validates and evaluates rows `range` in blocks, handing each block and its
    /// length to `each`. Points are validated and evaluated a block at a time, so that
    /// the model's arithmetic of neighbouring points can overlap in the CPU.
    /// Without `grid`, a block's `idx` and `vals` may be left unset.
    fn evaluate(
        &self,
        range: std::ops::Range<u64>,
        first_error: &mut Option<Vec<Diagnostic>>,
        grid: bool,
        mut each: impl FnMut(&Block, u64, usize),
    ) -> Stats {
        if let (true, Some(inner_ok)) = (self.fast, &self.runs) {
            return self.evaluate_runs(inner_ok, range, first_error, grid, each);
        }
        let (na, nm) = (self.axes.len(), self.metrics.len());
        let mut stats = Stats::default();
        let mut design = self.base.clone();
        let mut idx = vec![0usize; na];
        let mut vals = vec![0.0f64; na];
        let mut b = Block::new(na, nm);
        let mut diags = Vec::new();
        // Each gate's last verdict (true: refused), until an axis it reads moves, and
        // theirs together.
        let mut verdicts = Verdicts { each: vec![None; self.gates.len()], all: None };
        // The axes that moved since the previous point; all of them at the first.
        let mut moved = !0u64;
        // An odometer over the grid indices: the last axis turns fastest.
        self.coords(range.start, &mut idx);
        for (k, a) in self.axes.iter().enumerate() {
            vals[k] = a.value(idx[k]);
        }
        let mut row = range.start;
        while row < range.end {
            let n = ((range.end - row) as usize).min(BLOCK);
            for r in 0..n {
                if row + r as u64 > range.start {
                    moved = 0;
                    for k in (0..na).rev() {
                        moved |= axis_bit(k);
                        idx[k] += 1;
                        if idx[k] < self.axes[k].count {
                            vals[k] = self.axes[k].value(idx[k]);
                            break;
                        }
                        idx[k] = 0;
                        vals[k] = self.axes[k].value(0);
                    }
                }
                b.idx[r * na..(r + 1) * na].copy_from_slice(&idx);
                b.vals[r * na..(r + 1) * na].copy_from_slice(&vals);
                let valid = if self.fast {
                    let valid = self.point_fast(&mut design, &vals, moved, &mut verdicts, &mut diags);
                    if !valid && first_error.is_none() {
                        diags = self.refusal(&design, &vals);
                    }
                    valid
                } else {
                    match self.point_slow(&vals) {
                        Ok(d) => {
                            design = d;
                            true
                        }
                        Err(ds) => {
                            diags = ds;
                            false
                        }
                    }
                };
                let ms = &mut b.metrics[r * nm..(r + 1) * nm];
                b.valid[r] = valid;
                if valid {
                    let gait = gait_for(&self.metrics, &design);
                    for (slot, &m) in ms.iter_mut().zip(&self.metrics) {
                        let v = match (&self.radius, m) {
                            (Some(k), Metric::EncapsulatingRadius) if self.fast => k.at(&design, &idx),
                            _ => value(m, &design, &gait),
                        };
                        *slot = v.unwrap_or(f64::NAN);
                    }
                    stats.no_value += ms.iter().any(|x| !x.is_finite()) as u64;
                } else {
                    stats.invalid += 1;
                    ms.fill(f64::NAN);
                    if first_error.is_none() {
                        *first_error = Some(diags.clone());
                    }
                }
            }
            each(&b, row, n);
            stats.points += n as u64;
            row += n as u64;
        }
        stats
    }

    /// [`Self::evaluate`] in runs along the last axis (when [`Plan::runs`] allows it,
    /// with `inner_ok` its values' range verdicts): the points of a run share the other
    /// axes' values and so the checks' verdict, which is found once per run, and the
    /// metric is one loop over the last axis's table. The same rows, bit for bit.
    fn evaluate_runs(
        &self,
        inner_ok: &[bool],
        range: std::ops::Range<u64>,
        first_error: &mut Option<Vec<Diagnostic>>,
        grid: bool,
        mut each: impl FnMut(&Block, u64, usize),
    ) -> Stats {
        let (na, nm) = (self.axes.len(), self.metrics.len());
        let inner = na - 1;
        let axis = &self.axes[inner];
        let Some(kernel) = &self.radius else { unreachable!("runs need the radius tables") };
        let mut stats = Stats::default();
        let mut design = self.base.clone();
        let mut idx = vec![0usize; na];
        let mut vals = vec![0.0f64; na];
        // The grid buffers are filled only for a block that needs them (below).
        let mut b = Block { idx: Vec::new(), vals: Vec::new(), ..Block::new(0, nm) };
        let mut scratch = vec![0.0f64; if nm == 1 { 0 } else { BLOCK }];
        let mut diags = Vec::new();
        let mut verdicts = Verdicts { each: vec![None; self.gates.len()], all: None };
        let mut moved = !0u64;
        // Whether the other axes' values and the checks accept the current run; `None`
        // when a new run starts.
        let mut run_ok: Option<bool> = None;
        self.coords(range.start, &mut idx);
        let mut row = range.start;
        while row < range.end {
            let n = ((range.end - row) as usize).min(BLOCK);
            let mut r0 = 0;
            while r0 < n {
                let first = idx[inner];
                let len = (axis.count - first).min(n - r0);
                if run_ok.is_none() {
                    for (k, a) in self.axes.iter().enumerate() {
                        vals[k] = a.value(idx[k]);
                    }
                    self.invalidate(moved, &mut verdicts);
                    // The last axis's range is judged per point, below.
                    let others = self.axes[..inner].iter().zip(&vals).all(|(a, &v)| a.in_range(v));
                    let set = self.set_fields(&mut design, &vals);
                    run_ok = Some(others && set && self.verdict(&design, &mut verdicts, &mut diags));
                }
                let ok = run_ok == Some(true);
                for (v, &i_ok) in b.valid[r0..r0 + len].iter_mut().zip(&inner_ok[first..first + len]) {
                    *v = ok && i_ok;
                }
                let all_valid = ok && b.valid[r0..r0 + len].iter().all(|&v| v);
                if grid || !all_valid {
                    if b.idx.is_empty() {
                        b.idx.resize(BLOCK * na, 0);
                        b.vals.resize(BLOCK * na, 0.0);
                    }
                    for j in 0..len {
                        let (r, i) = (r0 + j, first + j);
                        b.idx[r * na..(r + 1) * na].copy_from_slice(&idx);
                        b.idx[r * na + inner] = i;
                        b.vals[r * na..(r + 1) * na].copy_from_slice(&vals);
                        b.vals[r * na + inner] = axis.value(i);
                    }
                }
                if nm == 1 {
                    kernel.along(&design, &idx, inner, first, &mut b.metrics[r0..r0 + len]);
                } else {
                    kernel.along(&design, &idx, inner, first, &mut scratch[..len]);
                    for (j, &x) in scratch[..len].iter().enumerate() {
                        b.metrics[(r0 + j) * nm..(r0 + j + 1) * nm].fill(x);
                    }
                }
                if all_valid && nm == 1 {
                    stats.no_value += b.metrics[r0..r0 + len].iter().filter(|x| !x.is_finite()).count() as u64;
                }
                for r in (r0..r0 + len).filter(|_| !(all_valid && nm == 1)) {
                    let ms = &mut b.metrics[r * nm..(r + 1) * nm];
                    if b.valid[r] {
                        stats.no_value += ms.iter().any(|x| !x.is_finite()) as u64;
                    } else {
                        stats.invalid += 1;
                        ms.fill(f64::NAN);
                        if first_error.is_none() {
                            let v = b.vals[r * na..(r + 1) * na].to_vec();
                            self.set_values(&mut design, &v);
                            *first_error = Some(self.refusal(&design, &v));
                        }
                    }
                }
                r0 += len;
                idx[inner] = first + len;
                if idx[inner] == axis.count {
                    idx[inner] = 0;
                    moved = axis_bit(inner);
                    for k in (0..inner).rev() {
                        moved |= axis_bit(k);
                        idx[k] += 1;
                        if idx[k] < self.axes[k].count {
                            break;
                        }
                        idx[k] = 0;
                    }
                    run_ok = None;
                }
            }
            each(&b, row, n);
            stats.points += n as u64;
            row += n as u64;
        }
        stats
    }

    /// Sets the values into the typed design and says whether `--set` would accept it:
    /// the fields' ranges, then the checks that can refuse, in their stages. A check's
    /// verdict is kept until an axis it reads moves (`moved`, a mask of axis bits), so
    /// only the checks of the moving fields run; `scratch` holds their diagnostics.
    #[inline]
    fn point_fast(
        &self,
        d: &mut Design,
        vals: &[f64],
        moved: u64,
        verdicts: &mut Verdicts,
        scratch: &mut Vec<Diagnostic>,
    ) -> bool {
        self.invalidate(moved, verdicts);
        if !self.set_values(d, vals) {
            return false;
        }
        self.verdict(d, verdicts, scratch)
    }

    /// Forgets the kept verdicts of the checks that read an axis in `moved`.
    #[inline]
    fn invalidate(&self, moved: u64, verdicts: &mut Verdicts) {
        if moved & self.gated_axes != 0 {
            verdicts.all = None;
            for (g, v) in self.gates.iter().zip(verdicts.each.iter_mut()) {
                if g.axes & moved != 0 {
                    *v = None;
                }
            }
        }
    }

    /// Whether the checks accept the design `d`, from the kept verdicts where they stand.
    #[inline]
    fn verdict(&self, d: &Design, verdicts: &mut Verdicts, scratch: &mut Vec<Diagnostic>) -> bool {
        if let Some(ok) = verdicts.all {
            return ok;
        }
        // In stage order, stopping at the first refusal: the model stage then runs only
        // where the design stage refuses nothing, as in `check`.
        let mut ok = true;
        for (g, v) in self.gates.iter().zip(verdicts.each.iter_mut()) {
            let refused = *v.get_or_insert_with(|| {
                scratch.clear();
                (g.check.run)(d, scratch);
                crate::diag::has_errors(scratch)
            });
            if refused {
                ok = false;
                break;
            }
        }
        verdicts.all = Some(ok);
        ok
    }

    /// Sets the values into the typed design; false when one is out of its field's range
    /// (or cannot be set).
    #[inline]
    fn set_values(&self, d: &mut Design, vals: &[f64]) -> bool {
        let in_range = self.axes.iter().zip(vals).fold(true, |ok, (a, &v)| ok & a.in_range(v));
        self.set_fields(d, vals) && in_range
    }

    /// Sets the values into the typed design, whatever their ranges; false when one
    /// cannot be set.
    #[inline]
    fn set_fields(&self, d: &mut Design, vals: &[f64]) -> bool {
        let mut ok = true;
        for (a, &v) in self.axes.iter().zip(vals) {
            let set = match a.setter {
                Some(Setter::Field(f)) => f(d, v),
                Some(Setter::PoseBend(i, j)) => {
                    d.poses.get_mut(i).and_then(|p| p.bend.get_mut(j)).map(|x| *x = v).is_some()
                }
                Some(Setter::PoseDirection(i, j)) => {
                    d.poses.get_mut(i).and_then(|p| p.direction.get_mut(j)).map(|x| *x = v).is_some()
                }
                None => false,
            };
            ok &= set;
        }
        ok
    }

    /// Why `--set` refuses a point the fast path refused (its values are set in `d`): the
    /// reader's range errors, or else every refusing check's diagnostics, as `check` runs them.
    #[cold]
    fn refusal(&self, d: &Design, vals: &[f64]) -> Vec<Diagnostic> {
        let mut diags = Vec::new();
        for (a, &v) in self.axes.iter().zip(vals) {
            let (r, dim) = match a.kind {
                FieldKind::Num(r) => (r, Dim::NONE),
                FieldKind::Qty(d, r) => (r, d),
                FieldKind::Int | FieldKind::Word(_) => continue,
            };
            if !r.contains(v) {
                let span = a.span.clone().unwrap_or_else(|| self.base.span(&a.path));
                diags.push(crate::design::read::out_of_range(&a.path, &span, v, &r, dim));
            }
        }
        if !diags.is_empty() {
            return diags;
        }
        let mut probe = d.clone();
        if !self.set_values(&mut probe, vals) {
            diags.push(Diagnostic::error(crate::diag::Code::OutOfRange, "a varied field cannot be set on this design"));
            return diags;
        }
        design::checks::run_refusing(d, &mut diags);
        diags
    }

    /// Full re-validation through `--set` overrides.
    fn point_slow(&self, vals: &[f64]) -> Result<Design, Vec<Diagnostic>> {
        let mut sources = self.sources.clone();
        let mut overrides = self.overrides.clone();
        for (a, &v) in self.axes.iter().zip(vals) {
            let dotted = parts(&a.path).join(".");
            overrides.push(sources.add("--vary", format!("{dotted}={}", literal(a, v))));
        }
        match design::load(&sources, self.file, &overrides) {
            (Some(d), _) => Ok(d),
            (None, diags) => Err(diags),
        }
    }

    /// Runs rows `range` in parallel chunks, in row order, calling `write` with each
    /// batch of CSV text and `progress` with the rows done. While one batch is written,
    /// the next is computed. With `collect`, also returns every point's grid and metric
    /// values, row-major (for plots).
    pub fn run(
        &self,
        range: std::ops::Range<u64>,
        collect: bool,
        write: &mut (dyn FnMut(&str) -> std::io::Result<()> + Send),
        progress: &(dyn Fn(u64) + Sync),
    ) -> std::io::Result<(Stats, Vec<f64>, Option<Vec<Diagnostic>>)> {
        let mut out = Outcome::default();
        self.pipeline(
            range,
            CSV_CHUNK,
            &|slot: &mut Slot, r| {
                slot.sink.clear();
                slot.error = None;
                slot.stats = self.rows(r, &mut slot.text, collect.then_some(&mut slot.sink), &mut slot.error);
            },
            &mut |slot: &mut Slot| {
                write(&slot.text)?;
                out.add(slot.stats, &slot.sink, &mut slot.error);
                Ok(())
            },
            progress,
        )?;
        Ok((out.stats, out.data, out.first_error))
    }

    /// [`Self::run`] as columns: `write` gets each chunk's valid points as a [`Table`]
    /// (which it may empty), in row order, while the next batch is computed. Memory
    /// stays that of two batches whatever the range. Without `values` the varied
    /// fields' columns are left empty, for a writer that makes them from `Table::runs`.
    /// `prepare` runs on the worker thread that computed a chunk, with a slot of the
    /// writer's own (`E`) that `write` then gets with the chunk: for work a writer can
    /// do in parallel, such as encoding.
    pub fn run_columns<E: Default + Send>(
        &self,
        range: std::ops::Range<u64>,
        collect: bool,
        values: bool,
        prepare: &(dyn Fn(&Table, &mut E) + Sync),
        write: &mut (dyn FnMut(&mut Table, &mut E) -> std::io::Result<()> + Send),
        progress: &(dyn Fn(u64) + Sync),
    ) -> std::io::Result<(Stats, Vec<f64>, Option<Vec<Diagnostic>>)> {
        let width = self.axes.len() + self.metrics.len();
        let mut out = Outcome::default();
        self.pipeline(
            range,
            COLUMN_CHUNK,
            &|slot: &mut ColumnSlot<E>, r| {
                if slot.table.columns.len() != width {
                    slot.table = Table::empty(width);
                }
                slot.sink.clear();
                self.table_into(r, &mut slot.table, collect.then_some(&mut slot.sink), values);
                prepare(&slot.table, &mut slot.extra);
            },
            &mut |slot: &mut ColumnSlot<E>| {
                write(&mut slot.table, &mut slot.extra)?;
                out.add(slot.table.stats, &slot.sink, &mut slot.table.first_error);
                Ok(())
            },
            progress,
        )?;
        Ok((out.stats, out.data, out.first_error))
    }

    /// The chunked, double-buffered loop of [`Self::run`] and [`Self::run_columns`]:
    /// `fill` computes one chunk into a slot (chunks of a batch in parallel), and
    /// `drain` hands the slots of the previous batch on, in order, meanwhile.
    fn pipeline<S: Default + Send>(
        &self,
        range: std::ops::Range<u64>,
        closed_form: u64,
        fill: &(dyn Fn(&mut S, std::ops::Range<u64>) + Sync),
        drain: &mut (dyn FnMut(&mut S) -> std::io::Result<()> + Send),
        progress: &(dyn Fn(u64) + Sync),
    ) -> std::io::Result<()> {
        const BATCH: usize = 32;
        let chunk = self.chunk_rows(closed_form);
        let batch_rows = chunk * BATCH as u64;
        let batches: Vec<std::ops::Range<u64>> =
            (range.start..range.end).step_by(batch_rows as usize).map(|s| s..(s + batch_rows).min(range.end)).collect();
        // Slots are reused from batch to batch, so their pages are touched once.
        let fresh = || -> Vec<S> { (0..BATCH).map(|_| S::default()).collect() };
        let compute = |slots: &mut Vec<S>, r: &std::ops::Range<u64>| {
            let used = (r.end - r.start).div_ceil(chunk) as usize;
            slots[..used].par_iter_mut().enumerate().for_each(|(c, slot)| {
                let s = r.start + c as u64 * chunk;
                let e = (s + chunk).min(r.end);
                fill(slot, s..e);
                progress(e - s);
            });
            used
        };
        let mut flush = |slots: &mut Vec<S>, used: usize| -> std::io::Result<()> {
            slots[..used].iter_mut().try_for_each(&mut *drain)
        };
        let (mut cur, mut next) = (fresh(), fresh());
        let mut used = match batches.first() {
            Some(r) => compute(&mut cur, r),
            None => 0,
        };
        for i in 0..batches.len() {
            if let Some(r) = batches.get(i + 1) {
                let (written, next_used) = rayon::join(|| flush(&mut cur, used), || compute(&mut next, r));
                written?;
                used = next_used;
                std::mem::swap(&mut cur, &mut next);
            } else {
                flush(&mut cur, used)?;
            }
        }
        Ok(())
    }
}

/// Closed-form rows per chunk of CSV: 8192 rows are about half a megabyte of text.
const CSV_CHUNK: u64 = 8192;

/// Closed-form rows per chunk of columns: fewer, larger chunks cost less per row (a
/// design to clone, buffers to set up, pages to begin), and a batch of them is one of
/// the Parquet writer's row groups.
const COLUMN_CHUNK: u64 = 32768;

/// What a run adds up over its chunks.
#[derive(Default)]
struct Outcome {
    stats: Stats,
    data: Vec<f64>,
    first_error: Option<Vec<Diagnostic>>,
}

impl Outcome {
    fn add(&mut self, stats: Stats, sink: &[f64], error: &mut Option<Vec<Diagnostic>>) {
        self.stats.points += stats.points;
        self.stats.invalid += stats.invalid;
        self.stats.no_value += stats.no_value;
        self.data.extend_from_slice(sink);
        if self.first_error.is_none() {
            self.first_error = error.take();
        }
    }
}

/// One chunk's columns, for [`Plan::run_columns`], and what its writer prepared.
#[derive(Default)]
struct ColumnSlot<E> {
    table: Table,
    sink: Vec<f64>,
    extra: E,
}

/// The fast path's kept verdicts: each gate's (true: it refuses) and all of theirs
/// (true: the checks accept the point), `None` once an axis they read moves.
struct Verdicts {
    each: Vec<Option<bool>>,
    all: Option<bool>,
}

/// Points evaluated together by [`Plan::evaluate`], row-major.
const BLOCK: usize = 1024;

/// One block of points: grid indices, grid values, metrics and validity.
struct Block {
    idx: Vec<usize>,
    vals: Vec<f64>,
    metrics: Vec<f64>,
    valid: [bool; BLOCK],
}

impl Block {
    fn new(na: usize, nm: usize) -> Block {
        Block {
            idx: vec![0; BLOCK * na],
            vals: vec![0.0; BLOCK * na],
            metrics: vec![0.0; BLOCK * nm],
            valid: [false; BLOCK],
        }
    }
}

/// A sweep's valid points as columns ([`Plan::table`]).
#[derive(Clone, Debug, Default)]
pub struct Table {
    /// The varied fields, then the metrics, in [`Plan::columns`] order.
    pub columns: Vec<Vec<f64>>,
    /// The grid rows of the table's rows, in order, as runs of consecutive rows (first
    /// row, count).
    pub runs: Vec<(u64, u32)>,
    pub stats: Stats,
    /// Why the first invalid point was refused.
    pub first_error: Option<Vec<Diagnostic>>,
}

impl Table {
    fn empty(width: usize) -> Table {
        Table { columns: vec![Vec::new(); width], runs: Vec::new(), stats: Stats::default(), first_error: None }
    }

    fn push_run(&mut self, first: u64, count: u32) {
        push_run(&mut self.runs, first, count);
    }
}

/// Appends grid rows `first..first + count` to runs, joining them to the last run
/// when they follow it.
fn push_run(runs: &mut Vec<(u64, u32)>, first: u64, count: u32) {
    match runs.last_mut() {
        Some(last) if last.0 + last.1 as u64 == first && last.1.checked_add(count).is_some() => last.1 += count,
        _ => runs.push((first, count)),
    }
}

/// One chunk's CSV, for [`Plan::run`].
#[derive(Default)]
struct Slot {
    text: String,
    stats: Stats,
    sink: Vec<f64>,
    error: Option<Vec<Diagnostic>>,
}

/// The row range of shard `k` (1-based) of `n`.
pub fn shard_range(total: u64, k: u64, n: u64) -> std::ops::Range<u64> {
    let lo = (total as u128 * (k - 1) as u128 / n as u128) as u64;
    let hi = (total as u128 * k as u128 / n as u128) as u64;
    lo..hi
}
