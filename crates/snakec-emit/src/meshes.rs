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
    pub mesh: Mesh,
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
struct Parts<'a> {
    units: &'static str,
    printed: Vec<PartsEntry<'a>>,
    cast: &'a [Cast],
    total_printed: usize,
    total_cast: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    scales: Option<usize>,
}

/// Moves a part onto the print bed (lowest point at z = 0).
fn on_bed(s: &Solid) -> Mesh {
    let mut m = s.mesh();
    let (lo, _) = m.bbox();
    if lo[2].is_finite() && lo[2] != 0.0 {
        for v in &mut m.vertices {
            v[2] -= lo[2];
        }
    }
    m
}

/// Every part of a design, and what is cast from the molds.
/// Manifold numbers every mesh from one process-wide counter and its boolean results
/// depend on how those numbers interleave, so two robots meshed at once (parallel
/// tests, a library user with threads) could get different triangle orders. Meshing one
/// robot at a time keeps the bytes the same however many compiles run.
static MESHING: std::sync::Mutex<()> = std::sync::Mutex::new(());

pub fn parts(inst: &Instance) -> (Vec<Part>, Vec<Cast>, Option<usize>) {
    let _one_at_a_time = MESHING.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    let d: &Design = &inst.design;
    let mut parts = Vec::new();
    let mut casts = Vec::new();
    let mut scales = None;
    // Parts that cannot be made are left out; the design check has said why.
    let spoiled: Vec<Group> = inst.printability.iter().map(|p| p.group).collect();
    let ok = |g: Group| !spoiled.contains(&g);
    let part = |name: &str, what: String, count: usize, material: &str, s: &Solid| Part {
        name: name.into(),
        what,
        count,
        material: material.into(),
        features: Features::Plain,
        mesh: on_bed(s),
    };
    // The design names only the body's material; molds are PLA unless it says more.
    let body = if d.material.name.is_empty() { "body material (not named in the design)" } else { &d.material.name };
    let mold = format!("PLA (mold), for casting {body}");
    let rigid = "rigid print (not named in the design)";
    match &d.body {
        Body::Planar(p) => {
            let g = ModuleGeometry::from_design(p);
            if let Some(rows) = inst.routing.clone().filter(|_| ok(Group::Modules)) {
                for (k, row) in rows.iter().enumerate().take(p.modules) {
                    let count = (0..p.modules).filter(|m| m % rows.len() == k).count();
                    let name = format!("module-{}", ordinal(k + 1));
                    let what =
                        format!("{} module body, chambers 1..{} fed by paths {:?}", ordinal(k + 1), row.len(), row);
                    let mut module = part(&name, what, count, body, &g.body(row));
                    module.features = Features::Module { geometry: g.clone(), paths: row.clone() };
                    parts.push(module);
                }
            }
            if ok(Group::Modules) {
                parts.push(part(
                    "endcap-head",
                    "head endcap: plugs the air paths at the head module's far end".into(),
                    1,
                    "not named in the design",
                    &g.head_endcap(),
                ));
            }
            if let Some(skin) = d.skin.as_ref().filter(|_| ok(Group::Skin)) {
                let s = SkinGeometry::from_design(p, skin);
                let solid = s.scales();
                let n = s.placements().len();
                scales = Some(n);
                let soft = "soft print (not named in the design)";
                parts.push(part(
                    "skin-base",
                    "soft snakeskin base with anchor pockets".into(),
                    1,
                    soft,
                    &s.base(&solid),
                ));
                parts.push(part("skin-scales", format!("{n} rigid scales with anchors"), 1, rigid, &solid));
            }
        }
        Body::Spiral(sp) if ok(Group::SpiralMolds) => {
            let g = ChamberGeometry::from_design(sp);
            let chambers = 3 * sp.sections;
            for (name, m, what) in [
                ("mold-chamber", g.chamber_mold(), "chamber mold (Fig 5.3A)"),
                ("mold-encapsulation", g.encapsulation_mold(), "encapsulation mold (Fig 5.3C)"),
            ] {
                parts.push(part(&format!("{name}-a"), format!("{what}, half A with keys"), 1, &mold, &m.half_a));
                parts.push(part(&format!("{name}-b"), format!("{what}, half B with key sockets"), 1, &mold, &m.half_b));
                parts.push(part(&format!("{name}-core"), format!("{what}, core"), 1, &mold, &m.core));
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
            parts.push(part("mold-section-sole", "section mold: sole plate".into(), 1, &mold, &g.sole_plate()));
            parts.push(part(
                "mold-section-wall",
                "section mold: 120° enclosure wall".into(),
                3,
                &mold,
                &g.wall_piece(),
            ));
            parts.push(part(
                "mold-section-rod-cavity",
                "section mold: rod for a fluid cavity".into(),
                a.cables,
                &mold,
                &g.rod(g.cavity),
            ));
            parts.push(part(
                "mold-section-rod-cable",
                "section mold: rod for a cable guide".into(),
                a.cables,
                &mold,
                &g.rod(g.guide),
            ));
            parts.push(part(
                "endcap-base",
                "rigid endcap, base side of a section".into(),
                a.sections,
                rigid,
                &g.endcap_base(),
            ));
            parts.push(part(
                "endcap-tip",
                "rigid endcap, tip side, with pour hole and vents".into(),
                a.sections,
                rigid,
                &g.endcap_tip_print(),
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
    (parts, casts, scales)
}

pub fn emit(inst: &Instance, out: &mut Vec<Artifact>) {
    let (parts, casts, scales) = parts(inst);
    let mut entries = Vec::new();
    for p in &parts {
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
    let doc = Parts {
        units: "mm",
        total_printed: entries.iter().map(|e| e.count).sum(),
        total_cast: casts.iter().map(|c| c.count).sum(),
        printed: entries,
        cast: &casts,
        scales,
    };
    out.push(Artifact::text("meshes/parts.json", num::json(&doc)));
}
