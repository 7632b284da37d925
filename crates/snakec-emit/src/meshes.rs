//! meshes/*.stl: the printable and castable parts of the robot, each with a golden
//! summary (meshes/<part>.txt) and a three-view drawing (plots/<part>.svg), and
//! meshes/parts.json, the bill of parts for the whole robot (also in the manifest).
//!
//! Planar: one body per module type (module-1st.stl, ...), with windows from the
//! resolved routing of the air-path map, and the snakeskin as skin-base.stl (soft) and
//! skin-scales.stl (rigid). Spiral: the chamber and encapsulation molds with their
//! cores. Arm: the section mold (sole plate, wall, rods) and the two endcaps.

use super::airpaths_json::ordinal;
use super::part_drawing::{self, Features};
use super::{num, Artifact};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};
use serde::Serialize;
use snakec_core::design::{Body, Design};
use snakec_core::dims::printability::Group;
use snakec_core::model::Instance;
use snakec_geometry::bellows::ModuleGeometry;
use snakec_geometry::booleans::Solid;
use snakec_geometry::molds::{ArmGeometry, ChamberGeometry};
use snakec_geometry::prelude::*;
use snakec_geometry::scales::SkinGeometry;
use snakec_geometry::{stl, Mesh};

/// One part to print, and how many the whole robot needs.
pub struct Part {
    pub name: String,
    pub what: String,
    pub count: usize,
    /// What it is made of, for the drawing's title block.
    pub material: String,
    /// What the drawing dimensions beyond the overall sizes.
    pub features: Features,
    /// The STL's mesh, on the print bed.
    pub mesh: Mesh,
    /// Where each copy sits in the assembled robot; empty for tooling (molds).
    pub placements: Vec<Placement>,
}

/// Where one copy of a part sits in the assembled robot in its straight pose: the
/// backbone's arc length at the part frame's origin, m, and the rigid map from the
/// STL's coordinates (mm, on the bed) to the backbone frame there (mm; x along the
/// backbone from the tail or base, y to the left, z up, the axis at y = z = 0).
#[derive(Clone, Debug)]
pub struct Placement {
    pub s: f64,
    pub to_backbone: Isometry3<f64>,
}

/// The rigid map that takes a bed mesh back to where `design_to_backbone` places
/// the part's design frame, given the print rotation applied before `on_bed`.
fn placed(s: f64, lift: f64, print_rotation: UnitQuaternion<f64>, design_to_backbone: Isometry3<f64>) -> Placement {
    let unbed = Isometry3::from_parts(Translation3::new(0.0, 0.0, -lift), UnitQuaternion::identity());
    let unrotate = Isometry3::from_parts(Translation3::identity(), print_rotation.inverse());
    Placement { s, to_backbone: design_to_backbone * unrotate * unbed }
}

/// Something cast in the molds, and how many the whole robot needs.
#[derive(Clone, Debug, Serialize)]
pub struct Cast {
    pub what: String,
    pub mold: String,
    pub count: usize,
    pub material: String,
}

#[derive(Serialize)]
struct PartsEntry<'a> {
    file: String,
    what: &'a str,
    count: usize,
    triangles: usize,
}

#[derive(Serialize)]
struct PartsJson<'a> {
    units: &'static str,
    printed: Vec<PartsEntry<'a>>,
    cast: &'a [Cast],
    total_printed: usize,
    total_cast: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    scales: Option<usize>,
}

/// Moves a part onto the print bed (lowest point at z = 0), and says by how much it
/// was lifted.
fn on_bed(s: &Solid) -> (Mesh, f64) {
    let mut m = s.mesh();
    let (lo, _) = m.bbox();
    if lo[2].is_finite() && lo[2] != 0.0 {
        for v in &mut m.vertices {
            v[2] -= lo[2];
        }
        return (m, -lo[2]);
    }
    (m, 0.0)
}

/// A rotation by degrees about x, then y, then z, as `Solid::rotate` turns a part.
fn rotation(x: f64, y: f64, z: f64) -> UnitQuaternion<f64> {
    let r =
        |axis: Vector3<f64>, deg: f64| UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis), deg.to_radians());
    r(Vector3::z(), z) * r(Vector3::y(), y) * r(Vector3::x(), x)
}

fn iso(t: [f64; 3], r: UnitQuaternion<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(t[0], t[1], t[2]), r)
}

/// Every part of a design, and what is cast from the molds.
/// Manifold numbers every mesh from one process-wide counter and its boolean results
/// depend on how those numbers interleave, so two robots meshed at once (parallel
/// tests, a library user with threads) could get different triangle orders. Meshing one
/// robot at a time keeps the bytes the same however many compiles run.
static MESHING: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Every part of a design, what is cast from the molds, and the number of scales.
pub struct Parts {
    pub printed: Vec<Part>,
    pub cast: Vec<Cast>,
    pub scales: Option<usize>,
}

pub fn parts(inst: &Instance) -> Parts {
    let _one_at_a_time = MESHING.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    let d: &Design = &inst.design;
    let mut parts = Vec::new();
    let mut casts = Vec::new();
    let mut scales = None;
    // Parts that cannot be made are left out; the design check has said why.
    let spoiled: Vec<Group> = inst.printability.iter().map(|p| p.group).collect();
    let ok = |g: Group| !spoiled.contains(&g);
    let part = |name: &str,
                what: String,
                count: usize,
                material: &str,
                s: &Solid,
                print: UnitQuaternion<f64>,
                places: &[(f64, Isometry3<f64>)]| {
        let (mesh, lift) = on_bed(s);
        let placements = places.iter().map(|&(at, to)| placed(at, lift, print, to)).collect();
        Part { name: name.into(), what, count, material: material.into(), features: Features::Plain, mesh, placements }
    };
    let upright = UnitQuaternion::identity();
    // The design names only the body's material; molds are PLA unless it says more.
    let body = if d.material.name.is_empty() { "body material (not named in the design)" } else { &d.material.name };
    let mold = format!("PLA (mold), for casting {body}");
    let rigid = "rigid print (not named in the design)";
    match &d.body {
        Body::Planar(p) => {
            let g = ModuleGeometry::from_design(p);
            // A module's frame has its belly at z = 0; the backbone runs through its middle.
            let centred = iso([0.0, 0.0, -g.height / 2.0], upright);
            let module_s = |m: usize| m as f64 * (p.module_length + p.link_length);
            if let Some(rows) = inst.routing.clone().filter(|_| ok(Group::Modules)) {
                for (k, row) in rows.iter().enumerate().take(p.modules) {
                    let places: Vec<_> =
                        (0..p.modules).filter(|m| m % rows.len() == k).map(|m| (module_s(m), centred)).collect();
                    let name = format!("module-{}", ordinal(k + 1));
                    let what =
                        format!("{} module body, chambers 1..{} fed by paths {:?}", ordinal(k + 1), row.len(), row);
                    let mut module = part(&name, what, places.len(), body, &g.body(row), upright, &places);
                    module.features = Features::Module { geometry: g.clone(), paths: row.clone() };
                    parts.push(module);
                }
            }
            if ok(Group::Modules) {
                // Its pins point back into the head module's distal sockets.
                let at_head = iso([g.length + g.boss_length, 0.0, -g.height / 2.0], rotation(0.0, 0.0, 180.0));
                parts.push(part(
                    "endcap-head",
                    "head endcap: plugs the air paths at the head module's far end".into(),
                    1,
                    "not named in the design",
                    &g.head_endcap(),
                    rotation(0.0, -90.0, 0.0),
                    &[(module_s(p.modules - 1), at_head)],
                ));
            }
            if let Some(skin) = d.skin.as_ref().filter(|_| ok(Group::Skin)) {
                let s = SkinGeometry::from_design(p, skin);
                let solid = s.scales();
                let n = s.placements().len();
                scales = Some(n);
                // Under the belly, scales towards the floor.
                let under = [(0.0, iso([0.0, 0.0, -g.height / 2.0], rotation(180.0, 0.0, 0.0)))];
                let soft = "soft print (not named in the design)";
                let base = s.base(&solid);
                let what = "soft snakeskin base with anchor pockets".to_string();
                parts.push(part("skin-base", what, 1, soft, &base, upright, &under));
                parts.push(part(
                    "skin-scales",
                    format!("{n} rigid scales with anchors"),
                    1,
                    rigid,
                    &solid,
                    upright,
                    &under,
                ));
            }
        }
        Body::Spiral(sp) if ok(Group::SpiralMolds) => {
            let g = ChamberGeometry::from_design(sp);
            let chambers = 3 * sp.sections;
            for (name, m, what) in [
                ("mold-chamber", g.chamber_mold(), "chamber mold (Fig 5.3A)"),
                ("mold-encapsulation", g.encapsulation_mold(), "encapsulation mold (Fig 5.3C)"),
            ] {
                for (half, solid, which) in [
                    ("a", &m.half_a, "half A with keys"),
                    ("b", &m.half_b, "half B with key sockets"),
                    ("core", &m.core, "core"),
                ] {
                    parts.push(part(
                        &format!("{name}-{half}"),
                        format!("{what}, {which}"),
                        1,
                        &mold,
                        solid,
                        upright,
                        &[],
                    ));
                }
            }
            let mat = d.material.name.clone();
            casts.push(Cast {
                what: "incomplete chamber (Fig 5.3B)".into(),
                mold: "mold-chamber".into(),
                count: chambers,
                material: mat.clone(),
            });
            casts.push(Cast {
                what: "chamber lid with port".into(),
                mold: "mold-encapsulation".into(),
                count: chambers,
                material: mat.clone(),
            });
            casts.push(Cast {
                what: "section bonding (Fig 5.3D)".into(),
                mold: "none".into(),
                count: sp.sections,
                material: mat,
            });
        }
        Body::Arm(a) if ok(Group::ArmParts) => {
            let g = ArmGeometry::from_design(a);
            let tool = |name: &str, what: &str, count: usize, s: &Solid| {
                part(name, what.into(), count, &mold, s, upright, &[])
            };
            parts.push(tool("mold-section-sole", "section mold: sole plate", 1, &g.sole_plate()));
            parts.push(tool("mold-section-wall", "section mold: 120° enclosure wall", 3, &g.wall_piece()));
            parts.push(tool(
                "mold-section-rod-cavity",
                "section mold: rod for a fluid cavity",
                a.cables,
                &g.rod(g.cavity),
            ));
            parts.push(tool(
                "mold-section-rod-cable",
                "section mold: rod for a cable guide",
                a.cables,
                &g.rod(g.guide),
            ));
            // The section frame has z along the backbone from the soft body's base face and
            // x where the cable angles start: the backbone's y.
            let axes =
                UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[
                    Vector3::y(),
                    Vector3::z(),
                    Vector3::x(),
                ])));
            let body_s = |i: usize| i as f64 * (a.section_length + 2.0 * a.endcap_thickness) + a.endcap_thickness;
            let base: Vec<_> = (0..a.sections).map(|i| (body_s(i), iso([0.0; 3], axes))).collect();
            // The tip endcap prints inner face up: turned over onto the body's far end.
            let tip_turn = iso([0.0; 3], axes) * iso([0.0, 0.0, g.body_length], rotation(180.0, 0.0, 0.0));
            let tip: Vec<_> = (0..a.sections).map(|i| (body_s(i), tip_turn)).collect();
            parts.push(part(
                "endcap-base",
                "rigid endcap, base side of a section".into(),
                a.sections,
                rigid,
                &g.endcap_base(),
                upright,
                &base,
            ));
            parts.push(part(
                "endcap-tip",
                "rigid endcap, tip side, with pour hole and vents".into(),
                a.sections,
                rigid,
                &g.endcap_tip_print(),
                upright,
                &tip,
            ));
            casts.push(Cast {
                what: "soft section body".into(),
                mold: "mold-section".into(),
                count: a.sections,
                material: d.material.name.clone(),
            });
        }
        Body::Spiral(_) | Body::Arm(_) => {}
    }
    Parts { printed: parts, cast: casts, scales }
}

pub fn emit(inst: &Instance, all: &Parts, out: &mut Vec<Artifact>) {
    let Parts { printed: parts, cast: casts, scales } = all;
    let mut entries = Vec::new();
    for p in parts {
        let file = format!("meshes/{}.stl", p.name);
        let bytes = stl::to_stl(&p.mesh);
        out.push(Artifact::text(format!("meshes/{}.txt", p.name), stl::summary(&file, &p.mesh, &bytes)));
        out.push(Artifact::text(format!("plots/{}.svg", p.name), part_drawing::svg(&inst.design.name, p)));
        entries.push(PartsEntry {
            file: file.clone(),
            what: &p.what,
            count: p.count,
            triangles: p.mesh.triangles.len(),
        });
        out.push(Artifact { path: file, bytes });
    }
    if parts.is_empty() {
        return;
    }
    let doc = PartsJson {
        units: "mm",
        total_printed: entries.iter().map(|e| e.count).sum(),
        total_cast: casts.iter().map(|c| c.count).sum(),
        printed: entries,
        cast: casts,
        scales: *scales,
    };
    out.push(Artifact::text("meshes/parts.json", num::json(&doc)));
}
