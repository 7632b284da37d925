//! robot.mjcf.xml: the link chain of the design for MuJoCo, rendered from the
//! minijinja template in templates/mjcf/.
//!
//! Capsule links (the only shape whose contact frame follows the link, so that
//! anisotropic friction works), one `<contact><pair>` per link with the floor
//! (condim 3, elliptic cone, stiff: [`Chain::contact_timeconst`]), for planar snakes a
//! pitch hinge of the section's E·I_y/l beside every yaw hinge so that the body rests
//! on the floor under its own weight ([`snakec_core::model::chain::PitchHinge`]; both
//! measured in docs/mujoco.md), hinges with stiffness E·I/l, stiffness-proportional
//! damping and an armature that keeps the stiff, light chain stable at the time step
//! (model::chain). The actuators are, by `export.actuators`:
//! - `air-paths` (the default, planar and spiral with a pressure drive): one motor per
//!   air path on a fixed tendon whose coefficients are the moments a kPa on that path
//!   puts on each hinge ([`snakec_core::model::chain::PathTendon`]); the hinge springs
//!   carry the servo stiffness too, so each hinge settles at its own K_b·Δp·l;
//! - `joints`: a position actuator per hinge (the pressure moment E·I·κ plus any servo
//!   stiffness, settling exactly at its target).
//!
//! The arm has spatial tendons through sites at the cable offset with tendon position
//! actuators that can only pull, whatever `export.actuators` says. A keyframe holds
//! the pose at t = 0 of controls.csv.

use super::num::r;
use super::Artifact;
use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;
use snakec_core::model::chain::{Chain, Root};
use snakec_core::model::Instance;

const TEMPLATE: &str = include_str!("../../../templates/mjcf/robot.mjcf.xml.j2");

/// A number for XML/CSV: rounded to 9 significant digits, shortest form.
pub fn n(x: f64) -> String {
    format!("{}", r(x))
}

/// Numbers joined by spaces.
pub fn ns(xs: &[f64]) -> String {
    xs.iter().map(|&x| n(x)).collect::<Vec<_>>().join(" ")
}

/// Actuator names, in the column order of controls.csv.
pub fn actuator_names(c: &Chain) -> Vec<String> {
    if !c.cables.is_empty() {
        c.cables.iter().map(|t| format!("act_{}", t.name)).collect()
    } else if !c.paths.is_empty() {
        c.paths.iter().map(|p| p.name.clone()).collect()
    } else {
        c.joints.iter().flat_map(|j| j.hinges.iter().map(|h| format!("act_{}", h.name))).collect()
    }
}

#[derive(Serialize)]
struct JointCtx {
    name: String,
    /// The pitch hinge beside a planar yaw hinge (name, stiffness, damping, armature).
    pitch: Option<[String; 4]>,
    axis: String,
    range: String,
    stiffness: String,
    damping: String,
    armature: String,
}

#[derive(Serialize)]
struct SiteCtx {
    name: String,
    pos: String,
}

#[derive(Serialize)]
struct BodyCtx {
    indent: String,
    name: String,
    pos: String,
    quat: Option<String>,
    free: bool,
    joints: Vec<JointCtx>,
    com: String,
    mass: String,
    inertia: String,
    length: String,
    radius: String,
    sites: Vec<SiteCtx>,
}

#[derive(Serialize)]
struct TendonCtx {
    name: String,
    sites: Vec<String>,
}

#[derive(Serialize)]
struct FixedCtx {
    name: String,
    /// (hinge, moment per kPa).
    joints: Vec<(String, String)>,
}

#[derive(Serialize)]
struct ActCtx {
    name: String,
    joint: Option<String>,
    tendon: Option<String>,
    gain: String,
    kp: String,
    ctrlrange: String,
    forcerange: String,
}

#[derive(Serialize)]
struct Ctx {
    robot: String,
    links: usize,
    joints: usize,
    k: usize,
    shape_error_mm: String,
    timestep: String,
    solref: String,
    gravity: String,
    bodies: Vec<BodyCtx>,
    closing: Vec<String>,
    pairs: Vec<String>,
    friction: String,
    tendons: Vec<TendonCtx>,
    fixed: Vec<FixedCtx>,
    air_paths: bool,
    spiral: bool,
    drape: bool,
    actuators: Vec<ActCtx>,
    key_qpos: String,
    key_ctrl: String,
}

pub fn emit(inst: &Instance, out: &mut Vec<Artifact>) {
    let c = &inst.chain;
    let q0 = &inst.start_angles;
    let air_paths = !c.paths.is_empty();
    // With air-path actuators nothing else holds a hinge: its spring carries the servo
    // stiffness too.
    let servo = if air_paths { c.servo_kp } else { 0.0 };
    let (root_pos, root_quat) = inst.root_pose;
    let mut bodies = Vec::new();
    for (i, l) in c.links.iter().enumerate() {
        let indent = "  ".repeat(i + 2);
        let (pos, quat) = if i == 0 {
            (ns(&root_pos), (root_quat != [1.0, 0.0, 0.0, 0.0]).then(|| ns(&root_quat)))
        } else {
            let prev = &c.links[i - 1];
            let q = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), prev.child_twist);
            (ns(&[prev.length, 0.0, 0.0]), (prev.child_twist != 0.0).then(|| ns(&[q.w, q.i, q.j, q.k])))
        };
        let joints = c
            .joints
            .iter()
            .filter(|j| j.link == i)
            .flat_map(|j| {
                j.hinges.iter().map(move |h| JointCtx {
                    name: h.name.clone(),
                    pitch: j.pitch.as_ref().map(|p| [p.name.clone(), n(p.stiffness), n(p.damping), n(p.armature)]),
                    axis: ns(&h.axis),
                    range: ns(&[-j.range, j.range]),
                    stiffness: n(j.stiffness + servo),
                    damping: n(j.damping),
                    armature: n(j.armature),
                })
            })
            .collect();
        bodies.push(BodyCtx {
            indent,
            name: l.name.clone(),
            pos,
            quat,
            free: i == 0 && c.root == Root::Free,
            joints,
            com: ns(&[l.length / 2.0, 0.0, 0.0]),
            mass: n(l.mass),
            inertia: ns(&l.inertia),
            length: n(l.length),
            radius: n(l.radius),
            sites: l.sites.iter().map(|s| SiteCtx { name: s.name.clone(), pos: ns(&s.pos) }).collect(),
        });
    }
    let closing = (0..c.links.len()).rev().map(|i| "  ".repeat(i + 2)).collect();
    let pairs = if c.root == Root::Free { c.links.iter().map(|l| l.name.clone()).collect() } else { Vec::new() };
    let names = actuator_names(c);
    let hinges: Vec<&str> = c.joints.iter().flat_map(|j| j.hinges.iter().map(|h| h.name.as_str())).collect();
    let fixed: Vec<FixedCtx> = c
        .paths
        .iter()
        .map(|p| FixedCtx {
            name: p.name.clone(),
            // Per kPa, the unit of the control; hinges the path does not bend are left out.
            joints: hinges
                .iter()
                .zip(&p.moment)
                .filter(|(_, &m)| m != 0.0)
                .map(|(h, &m)| (h.to_string(), n(m * 1e3)))
                .collect(),
        })
        .collect();
    let actuators = if air_paths {
        // The control range: no negative gauge pressure, at most the table's top.
        let top = inst.controls.iter().flat_map(|(_, v)| v.iter().cloned()).fold(0.0, f64::max);
        let top = inst.design.firmware.as_ref().and_then(|f| f.max_pressure).map_or(top, |m| m / 1e3);
        c.paths
            .iter()
            .map(|p| ActCtx {
                name: p.name.clone(),
                joint: None,
                tendon: Some(p.name.clone()),
                gain: String::new(),
                kp: String::new(),
                ctrlrange: ns(&[0.0, top]),
                forcerange: String::new(),
            })
            .collect()
    } else if c.cables.is_empty() {
        let mut v = Vec::new();
        for j in &c.joints {
            for h in &j.hinges {
                // force = (k + kp)·ctrl − kp·q; with the joint spring −k·q the hinge
                // settles exactly at ctrl.
                v.push(ActCtx {
                    name: format!("act_{}", h.name),
                    joint: Some(h.name.clone()),
                    tendon: None,
                    gain: n(j.stiffness + c.servo_kp),
                    kp: n(-c.servo_kp + 0.0),
                    ctrlrange: ns(&[-j.range, j.range]),
                    forcerange: String::new(),
                });
            }
        }
        v
    } else {
        c.cables
            .iter()
            .zip(&names)
            .map(|(t, name)| {
                let swing = 0.5 * t.rest_length;
                ActCtx {
                    name: name.clone(),
                    joint: None,
                    tendon: Some(t.name.clone()),
                    gain: String::new(),
                    kp: n(c.tendon_kp),
                    ctrlrange: ns(&[t.rest_length - swing, t.rest_length + swing]),
                    forcerange: ns(&[-c.tendon_force, 0.0]),
                }
            })
            .collect()
    };
    let mut key_qpos = Vec::new();
    if c.root == Root::Free {
        key_qpos.extend_from_slice(&root_pos);
        key_qpos.extend_from_slice(&root_quat);
    }
    for &q in q0 {
        key_qpos.push(q);
        if c.drape {
            // The pitch hinge starts flat (every planar joint has one yaw hinge).
            key_qpos.push(0.0);
        }
    }
    let ctx = Ctx {
        robot: inst.design.name.clone(),
        links: c.links.len(),
        joints: c.joints.len(),
        k: c.k,
        shape_error_mm: n(c.shape_error * 1e3),
        timestep: n(c.timestep),
        solref: ns(&[c.contact_timeconst, 1.0]),
        gravity: n(inst.design.environment.gravity),
        bodies,
        closing,
        pairs,
        // Along the link, across it, torsional, rolling ×2.
        friction: ns(&[c.mu_axial, c.mu_lateral, 0.005, 0.0001, 0.0001]),
        tendons: c.cables.iter().map(|t| TendonCtx { name: t.name.clone(), sites: t.sites.clone() }).collect(),
        fixed,
        air_paths,
        spiral: matches!(inst.design.body, snakec_core::design::Body::Spiral(_)),
        drape: c.drape,
        actuators,
        key_qpos: ns(&key_qpos),
        key_ctrl: ns(inst.controls.first().map_or(&[][..], |(_, v)| &v[..])),
    };
    let mut env = minijinja::Environment::new();
    let text = env
        .add_template("robot.mjcf.xml", TEMPLATE)
        .and_then(|_| env.get_template("robot.mjcf.xml"))
        .and_then(|t| t.render(minijinja::Value::from(minijinja::value::Serde(&ctx))))
        .unwrap_or_else(|e| format!("<!-- internal error: MJCF template failed: {e} -->\n"));
    let mut text = text;
    if !text.ends_with('\n') {
        text.push('\n');
    }
    out.push(Artifact::text("robot.mjcf.xml", text));
}

#[derive(Serialize)]
struct SimJson<'a> {
    robot: &'a str,
    links_per_arc: usize,
    links_per_arc_auto: bool,
    shape_error_m: f64,
    shape_tolerance_m: f64,
    links: usize,
    joints: usize,
    actuators: Vec<String>,
    timestep_s: f64,
    total_mass_kg: f64,
    length_m: f64,
    servo_kp_nm_per_rad: f64,
    friction_source: &'static str,
    friction_along: f64,
    friction_across: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    air_paths: Option<AirPathsJson>,
    limitations: &'a [String],
}

/// How controls.csv's path pressures become hinge targets: the angle each hinge
/// settles at per kPa on each path (what the MJCF's hinge springs balance; a tool
/// without tendons, such as PyBullet on the URDF, can command these sums).
#[derive(Serialize)]
struct AirPathsJson {
    hinges: Vec<String>,
    rad_per_kpa: std::collections::BTreeMap<String, Vec<f64>>,
}

/// simulator.json: the discretization facts (K, its shape error) and what the
/// simulator files cannot express of the design.
pub fn emit_sidecar(inst: &Instance, out: &mut Vec<Artifact>) {
    let c = &inst.chain;
    let j = SimJson {
        robot: &inst.design.name,
        links_per_arc: c.k,
        links_per_arc_auto: c.k_auto,
        shape_error_m: r(c.shape_error),
        shape_tolerance_m: r(c.tolerance),
        links: c.links.len(),
        joints: c.joints.len(),
        actuators: actuator_names(c),
        timestep_s: r(c.timestep),
        total_mass_kg: r(c.total_mass),
        length_m: r(c.length),
        servo_kp_nm_per_rad: r(c.servo_kp),
        friction_source: c.friction_source,
        friction_along: r(c.mu_axial),
        friction_across: r(c.mu_lateral),
        air_paths: (!c.paths.is_empty()).then(|| AirPathsJson {
            hinges: c.joints.iter().flat_map(|j| j.hinges.iter().map(|h| h.name.clone())).collect(),
            rad_per_kpa: c
                .paths
                .iter()
                .map(|p| (p.name.clone(), p.gain.iter().map(|g| r(g * 1e3)).collect()))
                .collect(),
        }),
        limitations: &c.limitations,
    };
    out.push(Artifact::text("simulator.json", super::num::json(&j)));
}
