//! robot.urdf: the link chain for PyBullet and ROS tools, built with urdf-rs types.
//!
//! Each chain link becomes a URDF link with its inertia and a cylinder (URDF has no
//! capsule in 1.0); a planar joint is one revolute joint, a two-hinge joint is two
//! revolute joints with a light intermediate link. Every joint carries position and
//! velocity limits (PyBullet's position control blows light links up without
//! them). Joint damping stays out: PyBullet integrates it explicitly, which is
//! unstable for these light links; the MJCF carries it. URDF cannot express tendons or anisotropic friction: the
//! arm's cable routing goes to cables.json, and a warning comment says so.

use super::mjcf::n;
use super::num::r;
use super::{num, Artifact};
use serde::Serialize;
use snakec_core::model::chain::Chain;
use snakec_core::model::Instance;
use std::f64::consts::FRAC_PI_2;
use urdf_rs::{
    Axis, Collision, Geometry, Inertia, Inertial, Joint, JointLimit, JointType, Link, LinkName, Mass, Pose, Robot,
    Vec3, Visual,
};

/// Fastest joint motion allowed, rad/s: well above what the drive commands.
pub fn velocity_limit(c: &Chain) -> f64 {
    let range = c.joints.iter().map(|j| j.range).fold(0.0, f64::max);
    (8.0 * std::f64::consts::PI * range / c.period()).max(2.0)
}

fn v3(x: [f64; 3]) -> Vec3 {
    Vec3([r(x[0]), r(x[1]), r(x[2])])
}

fn cylinder_link(name: &str, length: f64, radius: f64, mass: f64, inertia: [f64; 3]) -> Link {
    // URDF cylinders run along z; turn them onto the link's x axis.
    let along_x = Pose { xyz: v3([length / 2.0, 0.0, 0.0]), rpy: v3([0.0, FRAC_PI_2, 0.0]) };
    let geometry = Geometry::Cylinder { radius: r(radius), length: r(length) };
    Link {
        name: name.to_string(),
        inertial: Inertial {
            origin: Pose { xyz: v3([length / 2.0, 0.0, 0.0]), rpy: v3([0.0; 3]) },
            mass: Mass { value: r(mass) },
            inertia: Inertia { ixx: r(inertia[0]), iyy: r(inertia[1]), izz: r(inertia[2]), ..Default::default() },
        },
        visual: vec![Visual { name: None, origin: along_x.clone(), geometry: geometry.clone(), material: None }],
        collision: vec![Collision { name: None, origin: along_x, geometry }],
    }
}

pub fn robot(inst: &Instance) -> Robot {
    let c = &inst.chain;
    let vmax = velocity_limit(c);
    let mut links = Vec::new();
    let mut joints = Vec::new();
    for (i, l) in c.links.iter().enumerate() {
        links.push(cylinder_link(&l.name, l.length, l.radius, l.mass, l.inertia));
        let Some(j) = c.joints.iter().find(|j| j.link == i) else { continue };
        let prev = &c.links[i - 1];
        let effort = (c.servo_kp + j.stiffness) * 2.0 * j.range;
        let mut parent = prev.name.clone();
        for (h, hinge) in j.hinges.iter().enumerate() {
            let last = h + 1 == j.hinges.len();
            let child = if last {
                l.name.clone()
            } else {
                // A light intermediate link between the two hinges of one joint.
                let name = format!("{}_u", hinge.name);
                let m = 0.01 * l.mass;
                let i0 = 0.01 * l.inertia.iter().cloned().fold(f64::INFINITY, f64::min);
                links.push(Link {
                    name: name.clone(),
                    inertial: Inertial {
                        origin: Pose::default(),
                        mass: Mass { value: r(m) },
                        inertia: Inertia { ixx: r(i0), iyy: r(i0), izz: r(i0), ..Default::default() },
                    },
                    visual: vec![],
                    collision: vec![],
                });
                name
            };
            let origin = if h == 0 {
                Pose { xyz: v3([prev.length, 0.0, 0.0]), rpy: v3([prev.child_twist, 0.0, 0.0]) }
            } else {
                Pose::default()
            };
            joints.push(Joint {
                name: hinge.name.clone(),
                joint_type: JointType::Revolute,
                origin,
                parent: LinkName { link: parent.clone() },
                child: LinkName { link: child.clone() },
                axis: Axis { xyz: v3(hinge.axis) },
                limit: JointLimit {
                    lower: r(-j.range),
                    upper: r(j.range),
                    effort: r(effort),
                    velocity: r(vmax),
                    ..Default::default()
                },
                calibration: None,
                // No <dynamics>: PyBullet applies joint damping explicitly, and the
                // physical damping of these light links makes its 1/240 s step blow up.
                dynamics: None,
                mimic: None,
                safety_controller: None,
            });
            parent = child;
        }
    }
    Robot { name: inst.design.name.clone(), version: None, links, joints, materials: vec![] }
}

#[derive(Serialize)]
struct CableJson<'a> {
    name: &'a str,
    section: usize,
    angle_deg: f64,
    offset_m: f64,
    rest_length_m: f64,
    /// (link, position in the link frame) of each guide, base first.
    guides: Vec<(String, [f64; 3])>,
}

#[derive(Serialize)]
struct CablesJson<'a> {
    robot: &'a str,
    note: &'static str,
    cables: Vec<CableJson<'a>>,
}

pub fn emit(inst: &Instance, out: &mut Vec<Artifact>) {
    let c = &inst.chain;
    let text = match urdf_rs::write_to_string(&robot(inst)) {
        Ok(t) => t,
        Err(e) => format!("<!-- internal error: URDF serialization failed: {e} -->"),
    };
    let mut head = String::from("<?xml version=\"1.0\"?>\n");
    head.push_str(&format!(
        "<!-- {}: generated by snakec; {} links, K = {} per arc, chain-vs-PCC shape error {} mm. -->\n",
        inst.design.name,
        c.links.len(),
        c.k,
        n(c.shape_error * 1e3)
    ));
    head.push_str(
        "<!-- URDF has no anisotropic friction: set it in PyBullet with changeDynamics(anisotropicFriction=...). -->\n",
    );
    if !c.cables.is_empty() {
        head.push_str("<!-- WARNING: URDF has no tendons. This arm's cables are NOT in this file; their routing is in cables.json. -->\n");
    }
    let mut s = head + &text;
    s.push('\n');
    out.push(Artifact::text("robot.urdf", s));
    if let snakec_core::design::Body::Arm(a) = &inst.design.body {
        let cables = c
            .cables
            .iter()
            .map(|t| CableJson {
                name: &t.name,
                section: t.section,
                angle_deg: num::deg(t.angle),
                offset_m: r(a.cable_offset),
                rest_length_m: r(t.rest_length),
                guides: t
                    .sites
                    .iter()
                    .filter_map(|sname| {
                        c.links.iter().find_map(|l| {
                            l.sites.iter().find(|s| &s.name == sname).map(|s| (l.name.clone(), s.pos.map(r)))
                        })
                    })
                    .collect(),
            })
            .collect();
        out.push(Artifact::text(
            "cables.json",
            num::json(&CablesJson {
                robot: &inst.design.name,
                note: "URDF cannot express tendons: each cable runs straight between these guides, in order, from the base to its section's distal endcap; robot.mjcf.xml has them as spatial tendons",
                cables,
            }),
        ));
    }
}
