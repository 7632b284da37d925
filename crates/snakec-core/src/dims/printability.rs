//! Printability: the walls, webs and gaps of the parts snakec meshes must be thick
//! enough to make, and the snakeskin's scales must fit and stay apart. Each problem
//! names the group of parts it spoils; the design check reports it (a warning), and
//! the mesh emitter leaves that group out rather than write a broken or unprintable
//! mesh. The other artifacts (air paths, models, firmware) are still built.

use super::casting::{ArmGeometry, ChamberGeometry};
use super::module::ModuleGeometry;
use super::skin::{SkinGeometry, SCALE_GAP};
use super::MIN_WALL_MM;
use crate::design::{Body, Design};
use crate::diag::Code;

/// Most scales snakec meshes in one skin: far beyond any real skin (the prototype has
/// about 170), and it bounds the mesh stage's time and output size.
pub const MAX_SCALES: usize = 20_000;

/// Jetted (PolyJet) snakeskin: least material around an anchor, mm.
pub const MIN_JET_FEATURE_MM: f64 = 0.2;

/// The parts a problem keeps from being meshed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    /// Planar module bodies and the head endcap.
    Modules,
    Skin,
    SpiralMolds,
    ArmParts,
}

impl Group {
    pub fn describe(self) -> &'static str {
        match self {
            Group::Modules => "the module bodies",
            Group::Skin => "the snakeskin",
            Group::SpiralMolds => "the chamber molds",
            Group::ArmParts => "the section mold and endcaps",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    pub group: Group,
    pub code: Code,
    /// Dotted path of the field to change.
    pub path: &'static str,
    pub message: String,
    pub hint: String,
}

/// Everything that keeps a part of the design from being made.
pub fn problems(d: &Design) -> Vec<Problem> {
    let mut out = Vec::new();
    let mut thin = |group: Group, path: &'static str, what: &str, got: f64, need: f64, hint: String| {
        out.push(Problem {
            group,
            code: Code::TooThinToPrint,
            path,
            message: format!("{what} would be {:.2} mm, thinner than the {need:.2} mm that can be made", got.max(0.0)),
            hint,
        });
    };
    match &d.body {
        Body::Planar(p) => {
            let g = ModuleGeometry::from_design(p);
            if g.wall < MIN_WALL_MM {
                let hint = format!("use wall_thickness = \"{MIN_WALL_MM} mm\" or more");
                thin(Group::Modules, "planar.wall_thickness", "the module wall", g.wall, MIN_WALL_MM, hint);
            } else {
                if g.channel_z.len() > 1 && g.channel_gap() < MIN_WALL_MM {
                    let hint = "make the module taller, or the channels or walls thinner".to_string();
                    thin(
                        Group::Modules,
                        "planar.module_height",
                        "the wall between stacked air-path sockets",
                        g.channel_gap(),
                        MIN_WALL_MM,
                        hint,
                    );
                }
                if g.chamber_width() < MIN_WALL_MM {
                    let hint =
                        "make the module wider, use fewer bellow folds, or thinner walls or channels".to_string();
                    thin(
                        Group::Modules,
                        "planar.module_width",
                        "the narrowest chamber",
                        g.chamber_width(),
                        MIN_WALL_MM,
                        hint,
                    );
                }
            }
            if let Some(skin) = &d.skin {
                let s = SkinGeometry::from_design(p, skin);
                if 0.25 * s.base < MIN_JET_FEATURE_MM {
                    let hint = format!("use base_thickness = \"{:.1} mm\" or more", 4.0 * MIN_JET_FEATURE_MM);
                    thin(
                        Group::Skin,
                        "skin.base_thickness",
                        "the skin base under the scale anchors",
                        0.25 * s.base,
                        MIN_JET_FEATURE_MM,
                        hint,
                    );
                }
                if s.thickness < 2.0 * MIN_JET_FEATURE_MM {
                    thin(
                        Group::Skin,
                        "skin.scale_thickness",
                        "a scale",
                        s.thickness,
                        2.0 * MIN_JET_FEATURE_MM,
                        "use a thicker scale".into(),
                    );
                }
                let mut geometry = |path: &'static str, code: Code, message: String, hint: String| {
                    out.push(Problem { group: Group::Skin, code, path, message, hint });
                };
                if !s.neighbours_clear() {
                    geometry(
                        "skin.pitch",
                        Code::Geometry,
                        format!("neighbouring scales touch: a pitch of {:.2} mm fuses them into one rigid strip", s.pitch),
                        format!("in this arrangement scales sit side by side; make pitch larger than the scale width plus {SCALE_GAP:.1} mm"),
                    );
                }
                if !s.fits_across() {
                    geometry(
                        "skin.rows",
                        Code::Geometry,
                        format!("{} rows of scales do not fit across a {:.1} mm belly", s.rows, s.width),
                        "use fewer rows or smaller scales".into(),
                    );
                }
                let count = s.per_row().saturating_mul(s.rows);
                if s.per_row() == 0 {
                    geometry(
                        "skin.length",
                        Code::Geometry,
                        "a scale is longer than the body".into(),
                        "use smaller scales".into(),
                    );
                } else if count > MAX_SCALES {
                    geometry(
                        "skin.pitch",
                        Code::OutOfRange,
                        format!("the skin would have {count} scales, more than the {MAX_SCALES} snakec meshes"),
                        "use a larger pitch, or fewer rows".into(),
                    );
                }
            }
        }
        Body::Spiral(sp) => {
            let g = ChamberGeometry::from_design(sp);
            if g.wall < MIN_WALL_MM {
                let hint = format!("use wall_thickness = \"{MIN_WALL_MM} mm\" or more");
                thin(Group::SpiralMolds, "spiral.wall_thickness", "the chamber wall", g.wall, MIN_WALL_MM, hint);
            } else if g.cavity_inner_width() < MIN_WALL_MM {
                let hint = "widen chamber_span or chamber_inner_radius, or thin the wall".to_string();
                thin(
                    Group::SpiralMolds,
                    "spiral.chamber_span",
                    "the chamber cavity at its inner radius",
                    g.cavity_inner_width(),
                    MIN_WALL_MM,
                    hint,
                );
            }
            let cavity = 0.7 * (g.r2 - g.r1);
            if cavity < MIN_WALL_MM {
                thin(
                    Group::SpiralMolds,
                    "spiral.chamber_outer_radius",
                    "the chamber cavity at a bellow fold",
                    cavity,
                    MIN_WALL_MM,
                    "widen the annulus r1..r2".into(),
                );
            }
            if g.r1 - g.wall < sp.tube_radius * 1e3 - 1e-9 {
                out.push(Problem {
                    group: Group::SpiralMolds,
                    code: Code::Geometry,
                    path: "spiral.chamber_inner_radius",
                    message: "the chamber's inner wall cuts into the central tube".into(),
                    hint: "chamber_inner_radius - wall_thickness >= tube_radius".into(),
                });
            }
        }
        Body::Arm(a) => {
            let g = ArmGeometry::from_design(a);
            if g.min_web() < MIN_WALL_MM {
                thin(
                    Group::ArmParts,
                    "arm.cable_offset",
                    "the narrowest web between cable guides, cavities, anchors, backbone and skin",
                    g.min_web(),
                    MIN_WALL_MM,
                    "change cable_offset, cavity_diameter, radius or section_length so the features stay apart".into(),
                );
            }
        }
    }
    out
}
