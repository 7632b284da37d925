//! Discretization of a soft body into a chain of rigid links for URDF/MJCF.
//!
//! The body is a sequence of pieces along its backbone: bending arcs (a planar
//! half-module, a spiral section, an arm section), straight parts (links between
//! planar modules, arm endcaps) and fixed twists (between spiral sections). Each arc
//! of length L gets K joints at s = (j+½)·L/K, each bending by a K-th of the arc's
//! angle, so every link between joints points along the arc's tangent at its own
//! midpoint (the midpoint rule) and the half links at both ends of an arc keep its
//! end tangents exact. A planar joint is one yaw hinge (joint angle = κ·l, l = L/K);
//! a 3-D joint has two hinges, whose order alternates from joint to joint so that
//! the small twist a universal joint adds cancels pairwise.
//!
//! K comes from `export.links_per_half_module`, or is the smallest K whose chain
//! stays within `export.shape_tolerance` of the PCC arcs, with the error measured as
//! the largest distance between a chain vertex and the PCC backbone point at the same
//! arc length, over the poses the drive commands.
//!
//! Masses and inertias come from the material density and the cross-section; joint
//! stiffness is E·I/l and joint damping critical for that stiffness and the link's
//! inertia. Everything here is pure: the emitters turn a [`Chain`] into files.

use super::airpath::delta_p;
use super::airpath::AirPathMap;
use super::allocation::SpiralAllocation;
use super::waveform::{Drive, PressureDrive};
use crate::design::{Actuators, Body, Design, Handedness, Planar, WaveKind};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use std::f64::consts::{PI, TAU};

/// Largest K tried when K is chosen automatically.
pub const MAX_AUTO_K: usize = 16;
/// Most links in a chain: MuJoCo's XML parser stops at about 500 nested elements.
pub const MAX_LINKS: usize = 480;
/// Poses sampled over one period when measuring the shape error.
const ERROR_SAMPLES: usize = 16;
/// Density assumed when the design gives none, kg/m³ (a silicone).
const DEFAULT_DENSITY: f64 = 1100.0;
/// Young's modulus assumed when the design gives none, Pa (a soft silicone).
const DEFAULT_E: f64 = 1.0e6;

/// One piece of the backbone, tail (or base) first.
#[derive(Clone, Debug, PartialEq)]
pub enum Piece {
    Straight(f64),
    /// A bending arc; `group` indexes the bends of [`Chain::bends_at`].
    Arc {
        len: f64,
        group: usize,
    },
    /// A fixed rotation about the backbone between two pieces, rad.
    Twist(f64),
}

/// The bend of one arc: its total angle and the direction it bends towards, measured
/// in the link's cross-section plane from local +y towards local +z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bend {
    pub angle: f64,
    pub dir: f64,
}

/// How a joint is built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// One hinge about −z: a positive angle bends the body towards its right (−y),
    /// away from a pressurized left chamber.
    Yaw,
    /// Hinge about z, then about y.
    ZY,
    /// Hinge about y, then about z.
    YZ,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Hinge {
    pub name: String,
    pub axis: [f64; 3],
}

/// A joint location on the backbone.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// The link whose origin the joint sits at (its parent is link − 1).
    pub link: usize,
    /// The arc the joint belongs to.
    pub group: usize,
    pub kind: JointKind,
    pub hinges: Vec<Hinge>,
    /// Arc length this joint stands for, m.
    pub l: f64,
    /// E·I/l, N·m/rad.
    pub stiffness: f64,
    pub damping: f64,
    /// Rotor inertia added to the hinge in the MJCF, kg·m² (see where it is set).
    pub armature: f64,
    /// Symmetric joint limit, rad.
    pub range: f64,
    /// The pitch hinge beside a planar yaw hinge in the MJCF, when the chain drapes.
    pub pitch: Option<PitchHinge>,
}

/// A hinge about the link's y axis that lets a planar chain bend out of its plane as
/// its section does (E·I_y/l), so that each link rests on the floor under its own
/// weight; nothing drives it.
#[derive(Clone, Debug, PartialEq)]
pub struct PitchHinge {
    pub name: String,
    /// E·I_y/l, N·m/rad.
    pub stiffness: f64,
    pub damping: f64,
    pub armature: f64,
}

/// A point on a link, in the link frame (x along the backbone).
#[derive(Clone, Debug, PartialEq)]
pub struct Site {
    pub name: String,
    pub pos: [f64; 3],
}

#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    pub name: String,
    /// Arc length of the link's origin from the tail or base, m.
    pub s: f64,
    pub length: f64,
    pub mass: f64,
    /// Principal moments about the centre (length/2, 0, 0), along x, y, z.
    pub inertia: [f64; 3],
    pub radius: f64,
    /// Fixed twist about x between this link's end and the next link.
    pub child_twist: f64,
    pub sites: Vec<Site>,
}

/// One cable of the arm, routed through sites on successive links.
#[derive(Clone, Debug, PartialEq)]
pub struct Cable {
    pub name: String,
    /// 1-based section whose distal endcap anchors the cable.
    pub section: usize,
    /// Angle of the cable around the backbone (from the base frame's x), rad.
    pub angle: f64,
    /// Site names from the base to the anchor.
    pub sites: Vec<String>,
    /// Length in the straight pose, m.
    pub rest_length: f64,
}

/// One air path (planar) or chamber path (spiral) as the MJCF drives it under
/// `export.actuators = "air-paths"`: a fixed tendon over the hinges the path bends.
/// A force of p (the path's pressure) on it puts `moment[h]·p` on hinge h, which the
/// hinge's spring (its stiffness plus the servo stiffness) balances at `gain[h]·p`:
/// the hinge angle the path's pressure commands through the air-path map and K_b.
#[derive(Clone, Debug, PartialEq)]
pub struct PathTendon {
    pub name: String,
    /// Hinge angle per pascal on this path, rad/Pa, for every hinge in joint-then-hinge order.
    pub gain: Vec<f64>,
    /// Moment on every hinge per pascal, (E·I/l + servo stiffness)·gain, N·m/Pa.
    pub moment: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Root {
    /// Free-floating (snakes on the floor).
    Free,
    /// Welded to the world at the origin, backbone pointing up (the arm).
    Fixed,
}

#[derive(Clone, Debug)]
pub struct Chain {
    pub pieces: Vec<Piece>,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    pub cables: Vec<Cable>,
    /// The air paths as tendons, when the MJCF's actuators are the paths (empty
    /// otherwise: per-hinge actuators, or the arm's cables).
    pub paths: Vec<PathTendon>,
    pub root: Root,
    /// Links per arc.
    pub k: usize,
    pub k_auto: bool,
    /// Largest chain-vs-PCC distance over the sampled poses, m.
    pub shape_error: f64,
    pub tolerance: f64,
    /// Servo stiffness added to each hinge's E·I/l, N·m/rad (0 when the elastic body
    /// holds the commanded shape by itself).
    pub servo_kp: f64,
    /// Tendon-actuator stiffness, N/m, and the largest pull, N (arm).
    pub tendon_kp: f64,
    pub tendon_force: f64,
    /// Friction along and across a link against the floor.
    /// Where the floor friction comes from: "skin" or "design" ([`crate::model::friction::ground`]).
    pub friction_source: &'static str,
    pub mu_axial: f64,
    pub mu_lateral: f64,
    /// Integration step chosen for the stiffest joint, s.
    pub timestep: f64,
    /// Time constant of the link-floor contacts (MuJoCo's solref), s.
    pub contact_timeconst: f64,
    /// Whether every yaw hinge gets a pitch hinge beside it in the MJCF ([`PitchHinge`]),
    /// so that the body bends out of its plane as its section allows (planar snakes).
    pub drape: bool,
    pub total_mass: f64,
    pub length: f64,
    /// What MuJoCo/URDF cannot express of this design, or what was assumed.
    pub limitations: Vec<String>,
    /// How the joints move, kept to evaluate bends over time.
    motion: Motion,
}

/// How the chain's arcs bend over one period. The pneumatic cases play the design's
/// one pressure drive ([`Drive`], the drive the firmware tables sample); the others
/// are the drives that have no pressures.
#[derive(Clone, Debug)]
enum Motion {
    /// Planar: the path pressures, clamped to [0, firmware.max_pressure] as the
    /// firmware's tables are, through the air-path map into each half-module's Δp.
    Pressure { drive: PressureDrive, map: super::airpath::PlanarMap, k_b: f64, seg_len: f64, segs: usize, max: f64 },
    /// Spiral: every section bent by the allocation's θ at its orientation φ(t) (eq 5.28).
    Spiral { drive: Drive, sections: usize },
    /// κ(s,t) = (ε/L)·cos(2π(k·s/L ± t/T)) sampled at each arc's midpoint.
    Curvature { eps: f64, wavenumber: f64, length: f64, period: f64, sign: f64, mids: Vec<(f64, f64)> },
    /// The arm's poses, held one after the other over the period.
    Poses { poses: Vec<Vec<Bend>>, period: f64 },
    /// No drive: straight.
    Still { groups: usize },
}

impl Chain {
    /// Number of arcs (bend groups).
    pub fn groups(&self) -> usize {
        self.pieces.iter().filter(|p| matches!(p, Piece::Arc { .. })).count()
    }

    /// The bends of every arc at time t (one period of the drive).
    pub fn bends_at(&self, t: f64) -> Vec<Bend> {
        bends_at(&self.motion, t, false)
    }

    /// The bends at time t of the drive named by [`drives`](Self::drives): `reverse`
    /// plays the wave that runs the other way, as the firmware's backward tables do.
    pub fn bends_of(&self, t: f64, reverse: bool) -> Vec<Bend> {
        bends_at(&self.motion, t, reverse)
    }

    /// The drives this chain plays, with whether each is the reversed wave: forward and
    /// backward for the waves, the trajectory (or pose cycle) for the arm, none when
    /// nothing moves.
    pub fn drives(&self) -> Vec<(&'static str, bool)> {
        match &self.motion {
            Motion::Pressure { .. } | Motion::Spiral { .. } | Motion::Curvature { .. } => {
                vec![("forward", false), ("backward", true)]
            }
            Motion::Poses { .. } => vec![("trajectory", false)],
            Motion::Still { .. } => Vec::new(),
        }
    }

    /// The root's pose in the simulators' world for the start angles `q0`: (position,
    /// quaternion w x y z).
    pub fn root_pose(&self, q0: &[f64]) -> ([f64; 3], [f64; 4]) {
        match self.root {
            Root::Free => {
                // Lift the start pose so that its lowest link axis touches the floor at the
                // capsule radius.
                let frames = self.forward(q0);
                let min_z = frames.iter().map(|f| f.translation.vector.z).fold(0.0, f64::min);
                let r = self.links.first().map(|l| l.radius).unwrap_or(0.0);
                ([0.0, 0.0, r - min_z], [1.0, 0.0, 0.0, 0.0])
            }
            Root::Fixed => {
                // The arm hangs from its base: the backbone (local x) points down, local y
                // along world x, local z along world −y.
                let m = Matrix3::from_columns(&[
                    Vector3::new(0.0, 0.0, -1.0),
                    Vector3::new(1.0, 0.0, 0.0),
                    Vector3::new(0.0, -1.0, 0.0),
                ]);
                let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m));
                ([0.0, 0.0, self.length + 0.1], [q.w, q.i, q.j, q.k])
            }
        }
    }

    /// The actuator targets at time t: every hinge angle, or for a cable-driven body
    /// (`cable_offset` d) every cable's length from the base.
    pub fn targets(&self, t: f64, cable_offset: Option<f64>) -> Vec<f64> {
        let bends = self.bends_at(t);
        match cable_offset {
            Some(d) => self.cable_lengths(&bends, d),
            None => self.hinge_angles(&bends),
        }
    }

    /// Hinge angles of every joint, in joint then hinge order, for the given bends.
    pub fn hinge_angles(&self, bends: &[Bend]) -> Vec<f64> {
        joint_angles(&self.joints, &self.pieces, bends)
    }

    /// World pose of every link origin plus the tip, for given hinge angles, with the
    /// root at the identity.
    pub fn forward(&self, q: &[f64]) -> Vec<Isometry3<f64>> {
        forward(&self.links, &self.joints, q)
    }

    /// The drive's period, s (1 s when there is no drive).
    pub fn period(&self) -> f64 {
        period_of(&self.motion)
    }

    /// Baseline cable lengths for given bends, each from the base to its section's
    /// distal endcap face: the backbone's length up to its own section (inside the
    /// tubing), the radial hop d to its guide, then eq 6.28 in its own section plus the
    /// straight endcaps.
    pub fn cable_lengths(&self, bends: &[Bend], d: f64) -> Vec<f64> {
        self.cables
            .iter()
            .map(|c| {
                // Arm pieces are [cap, arc, cap] per section.
                let own = c.section - 1;
                d + self
                    .pieces
                    .iter()
                    .take(3 * c.section)
                    .map(|p| match p {
                        Piece::Straight(l) => *l,
                        Piece::Arc { len, group } if *group == own => {
                            len - d * bends[*group].angle * (c.angle - bends[*group].dir).cos()
                        }
                        Piece::Arc { len, .. } => *len,
                        Piece::Twist(_) => 0.0,
                    })
                    .sum::<f64>()
            })
            .collect()
    }
}

/// The two (or one) hinge angles that realise a bend of α towards direction φ.
pub fn hinge_angles(kind: JointKind, alpha: f64, dir: f64) -> Vec<f64> {
    // Target direction of the child's x axis in the parent frame.
    let (sa, ca) = alpha.sin_cos();
    let (tx, ty, tz) = (ca, sa * dir.cos(), sa * dir.sin());
    match kind {
        JointKind::Yaw => {
            // Bending towards −y (dir = π) by α is a positive angle about −z.
            vec![-alpha * dir.cos()]
        }
        JointKind::ZY => {
            // Rz(a)·Ry(b)·x = (cos a cos b, sin a cos b, −sin b).
            let b = (-tz).clamp(-1.0, 1.0).asin();
            let a = ty.atan2(tx);
            vec![a, b]
        }
        JointKind::YZ => {
            // Ry(b)·Rz(a)·x = (cos b cos a, sin a, −sin b cos a).
            let a = ty.clamp(-1.0, 1.0).asin();
            let b = (-tz).atan2(tx);
            vec![b, a]
        }
    }
}

fn axis_rot(axis: [f64; 3], angle: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(Vector3::new(axis[0], axis[1], axis[2])), angle)
}

fn forward(links: &[Link], joints: &[Joint], q: &[f64]) -> Vec<Isometry3<f64>> {
    let mut out = Vec::with_capacity(links.len() + 1);
    let mut t = Isometry3::identity();
    let mut qi = 0;
    let mut ji = 0;
    for (i, l) in links.iter().enumerate() {
        while ji < joints.len() && joints[ji].link == i {
            for h in &joints[ji].hinges {
                t *= axis_rot(h.axis, q.get(qi).copied().unwrap_or(0.0));
                qi += 1;
            }
            ji += 1;
        }
        out.push(t);
        t = t * Translation3::new(l.length, 0.0, 0.0) * axis_rot([1.0, 0.0, 0.0], l.child_twist);
    }
    out.push(t);
    out
}

/// The exact PCC backbone point at arc length s, root at the identity.
pub fn pcc_point(pieces: &[Piece], bends: &[Bend], s: f64) -> Vector3<f64> {
    let mut t = Isometry3::identity();
    let mut s0 = 0.0;
    for p in pieces {
        match p {
            Piece::Twist(a) => t *= axis_rot([1.0, 0.0, 0.0], *a),
            Piece::Straight(l) => {
                let u = (s - s0).min(*l);
                if u < *l {
                    return (t * Translation3::new(u, 0.0, 0.0)).translation.vector;
                }
                t *= Translation3::new(*l, 0.0, 0.0);
                s0 += l;
            }
            Piece::Arc { len, group } => {
                let u = (s - s0).min(*len);
                let b = bends[*group];
                t *= arc(b, *len, u);
                if u < *len {
                    return t.translation.vector;
                }
                s0 += len;
            }
        }
    }
    t.translation.vector
}

/// The transform u along an arc of length `len` bent by `b`.
fn arc(b: Bend, len: f64, u: f64) -> Isometry3<f64> {
    let k = b.angle / len;
    let th = k * u;
    let d = Vector3::new(0.0, b.dir.cos(), b.dir.sin());
    let (x, y) = if th.abs() < 1e-9 { (u, 0.5 * k * u * u) } else { (th.sin() / k, (1.0 - th.cos()) / k) };
    let p = Vector3::new(x, 0.0, 0.0) + d * y;
    let axis = Vector3::x().cross(&d);
    Isometry3::from_parts(
        Translation3::from(p),
        UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), th),
    )
}

/// Length of arc `group` (1 m if absent, which a built chain never asks for).
fn arc_length(pieces: &[Piece], group: usize) -> f64 {
    pieces
        .iter()
        .find_map(|p| match p {
            Piece::Arc { len, group: g } if *g == group => Some(*len),
            _ => None,
        })
        .unwrap_or(1.0)
}

/// Hinge angles of every joint for the given bends.
fn joint_angles(joints: &[Joint], pieces: &[Piece], bends: &[Bend]) -> Vec<f64> {
    let mut q = Vec::new();
    for j in joints {
        let b = bends[j.group];
        q.extend(hinge_angles(j.kind, b.angle * j.l / arc_length(pieces, j.group), b.dir));
    }
    q
}

/// Largest distance between the chain's vertices and the PCC backbone over `poses`.
fn shape_error(links: &[Link], joints: &[Joint], pieces: &[Piece], poses: &[Vec<Bend>]) -> f64 {
    let mut worst: f64 = 0.0;
    for bends in poses {
        let q = joint_angles(joints, pieces, bends);
        let frames = forward(links, joints, &q);
        let total: f64 = links.iter().map(|l| l.length).sum();
        for (i, f) in frames.iter().enumerate() {
            let s = links.get(i).map(|l| l.s).unwrap_or(total);
            let e = (f.translation.vector - pcc_point(pieces, bends, s)).norm();
            worst = worst.max(e);
        }
    }
    worst
}

/// An arm's path: (bend, direction) of every section per sample, and the period.
pub type ArmPath = (Vec<Vec<(f64, f64)>>, f64);

/// Builds the chain of a design (families that bend along arcs), moved by the design's
/// drive. An arm with `arm_path` = (bends per sample, period) plays those bends in turn
/// instead of its poses: the IK trajectory the firmware plays
/// ([`crate::model::cable_steps::CableTimeline::trajectory`]), so the simulator and
/// the hardware run the same motion.
pub fn build_driven(
    d: &Design,
    airpaths: Option<&AirPathMap>,
    drive: Option<&Drive>,
    arm_path: Option<ArmPath>,
) -> Chain {
    let mut limitations = Vec::new();
    let g = d.environment.gravity;
    let density = d.material.density.unwrap_or_else(|| {
        limitations.push(format!("material.density is not given: links assume {DEFAULT_DENSITY} kg/m^3"));
        DEFAULT_DENSITY
    });
    // Geometry per family: pieces, cross-section (mass per length, second moments,
    // radius), bending stiffness, the drive, and the contact model.
    let (pieces, sect, ei, motion, root, k_req) = match &d.body {
        Body::Planar(p) => planar(d, p, airpaths, drive, density, &mut limitations),
        Body::Spiral(s) => {
            let h = if s.handedness == Handedness::Right { 1.0 } else { -1.0 };
            let mut pieces = Vec::new();
            for i in 0..s.sections {
                if i > 0 {
                    pieces.push(Piece::Twist(h * s.twist));
                }
                pieces.push(Piece::Arc { len: s.section_length, group: i });
            }
            let r = s.radius;
            let sect = Section::disc(r, density);
            let ei = s.ei.unwrap_or_else(|| {
                let e = d.material.youngs_modulus.unwrap_or(DEFAULT_E);
                limitations.push("spiral.ei is not given: E·I of a solid disc section is used".into());
                e * PI * r.powi(4) / 4.0
            });
            // Without EI the design has no allocation, but its bend and orientation are
            // known: the joints only need those.
            let drive = match drive {
                Some(drive @ Drive::Spiral(_)) => Some(drive.clone()),
                _ => SpiralAllocation::with_ei(d, s, ei).map(Drive::Spiral),
            };
            let motion = match drive {
                Some(drive) => Motion::Spiral { drive, sections: s.sections },
                None => Motion::Still { groups: s.sections },
            };
            (pieces, sect, ei, motion, Root::Free, d.export.links_per_half_module)
        }
        Body::Arm(a) => {
            let mut pieces = Vec::new();
            for i in 0..a.sections {
                pieces.push(Piece::Straight(a.endcap_thickness));
                pieces.push(Piece::Arc { len: a.section_length, group: i });
                pieces.push(Piece::Straight(a.endcap_thickness));
            }
            let sect = Section::disc(a.radius, density);
            let poses: Vec<Vec<Bend>> = d
                .poses
                .iter()
                .map(|p| (0..a.sections).map(|i| Bend { angle: p.bend[i], dir: p.direction[i] }).collect())
                .collect();
            let motion = match arm_path {
                Some((path, period)) if !path.is_empty() => Motion::Poses {
                    poses: path.iter().map(|bd| bd.iter().map(|&(angle, dir)| Bend { angle, dir }).collect()).collect(),
                    period,
                },
                _ if poses.is_empty() => Motion::Still { groups: a.sections },
                _ => Motion::Poses { poses, period: d.waveform.period },
            };
            (pieces, sect, a.k_b, motion, Root::Fixed, d.export.links_per_half_module)
        }
    };

    // The poses over which the shape error is measured.
    let mut poses: Vec<Vec<Bend>> = (0..ERROR_SAMPLES)
        .map(|i| bends_at(&motion, i as f64 * period_of(&motion) / ERROR_SAMPLES as f64, false))
        .collect();
    if let Motion::Still { groups } = &motion {
        // An undriven arm: measure at a quarter-turn bend of every section.
        poses = vec![(0..*groups).map(|_| Bend { angle: PI / 2.0, dir: 0.0 }).collect()];
    }
    let three_d = !matches!(d.body, Body::Planar(_));
    let assemble = |k: usize| assemble(&pieces, k, three_d, &sect, ei);
    // MuJoCo's XML parser refuses bodies nested deeper than about 500, and each link
    // nests one level deeper.
    let arcs = pieces.iter().filter(|p| matches!(p, Piece::Arc { .. })).count().max(1);
    let k_cap = (MAX_LINKS / arcs).max(1);
    let (k, k_auto) = match k_req {
        Some(k) if k > k_cap => {
            limitations.push(format!(
                "links_per_half_module = {k} would nest more than {MAX_LINKS} links, deeper than MuJoCo's XML parser allows; K = {k_cap} is used"
            ));
            (k_cap, false)
        }
        Some(k) => (k, false),
        None => {
            let mut pick = MAX_AUTO_K.min(k_cap);
            for k in 1..=MAX_AUTO_K.min(k_cap) {
                let (links, joints) = assemble(k);
                if shape_error(&links, &joints, &pieces, &poses) <= d.export.shape_tolerance {
                    pick = k;
                    break;
                }
            }
            (pick, true)
        }
    };
    let (mut links, mut joints) = assemble(k);
    let err = shape_error(&links, &joints, &pieces, &poses);
    if k_auto && err > d.export.shape_tolerance {
        limitations.push(format!(
            "no K up to {MAX_AUTO_K} keeps the chain within the shape tolerance; K = {MAX_AUTO_K} is used"
        ));
    }
    let total_mass: f64 = links.iter().map(|l| l.mass).sum();
    let length: f64 = links.iter().map(|l| l.length).sum();
    let (mu_axial, mu_lateral, fric_notes) = floor_friction(d);
    limitations.extend(fric_notes);

    // Joint limits: the largest commanded angle with margin, at most a right angle.
    let mut qmax: f64 = 0.0;
    for pose in &poses {
        for j in &joints {
            qmax = qmax.max((pose[j.group].angle * j.l / arc_length(&pieces, j.group)).abs());
        }
    }
    let range = (2.0 * qmax).clamp(0.2, PI / 2.0);
    // The actuator is the pressure moment M = E·I·κ_target = k·q_target (K_b's
    // definition: a free actuator reaches κ = K_b·Δp), acting against the joint
    // spring k = E·I/l. When the elastic body alone is too soft to hold the commanded
    // shape against the whole body's sideways friction (μ·M·g·L/4 at mid-body, within
    // a tenth of the largest commanded angle; the serpentine model imposes the shape),
    // a servo stiffness is added so that the total reaches that.
    let q_ref = qmax.max(0.05);
    let kmin = joints.iter().map(|j| j.stiffness).fold(f64::INFINITY, f64::min);
    let servo_kp = match root {
        Root::Free => {
            let need = mu_lateral.max(mu_axial) * total_mass * g * length / 4.0 / (0.1 * q_ref);
            (need - kmin).max(0.0)
        }
        Root::Fixed => 0.0,
    };
    // Soft actuators are overdamped: damping proportional to stiffness with a time
    // constant of a hundredth of the period (at least 5 ms). Stiffness-proportional
    // damping, integrated implicitly, keeps every mode stable for dt < 2τ.
    let tau = (period_of(&motion) / 100.0).clamp(0.005, 0.02);
    for j in joints.iter_mut() {
        j.damping = tau * (j.stiffness + servo_kp);
        j.range = range;
    }
    let timestep = nice_step((tau / 5.0).min(1e-3));
    // Stiff contacts, as near rigid Coulomb friction as the step allows (MuJoCo wants
    // the time constant at least twice the step). MuJoCo's default 20 ms made snake6's
    // speed depend on where the kinematic tree is rooted and on the time constant
    // itself; from 5 ms down it no longer changes (docs/mujoco.md).
    let contact_timeconst = (2.0 * timestep).max(0.002);
    // A planar chain's yaw hinges leave it rigid out of the plane: a rigid body on
    // many soft contacts spreads its weight as the contacts' regularisation dictates,
    // not as gravity does (measured: 0 to 2.7 times each node's share). A pitch hinge
    // at every joint with the section's own out-of-plane stiffness E·I_y/l lets the
    // body bend to the floor as the real one does (docs/mujoco.md).
    let drape = matches!(d.body, Body::Planar(_)) && root == Root::Free;
    // The links are light (inertia ~1e-7 kg·m² about a hinge) and the hinges stiff, so
    // ω = √(k/I) is ~10⁴ rad/s and MuJoCo's explicit part (stiffness, Coriolis) is
    // unstable at any practical step: a step change of the command blows snake6 up. An
    // armature of k·dt² puts ω·dt at 1. It barely moves the converged motion (snake6,
    // lead, 0.2 ms: 0.0973 m/s with it, 0.0973 without at 0.05 ms), and at the default
    // step it is nearer that than without (0.090 against 0.075).
    for j in joints.iter_mut() {
        j.armature = (j.stiffness + servo_kp) * timestep * timestep;
    }
    if drape {
        // The same stiffness-proportional damping and armature as the yaw hinges.
        for j in joints.iter_mut() {
            let k = sect.pitch_ei / j.l;
            j.pitch = Some(PitchHinge {
                name: format!("{}_pitch", j.hinges[0].name),
                stiffness: k,
                damping: tau * k,
                armature: k * timestep * timestep,
            });
        }
    }

    // Arm cables (layout: model::cable::layout_angle, shared with the statics and the
    // firmware). From the base each cable runs inside the backbone tubing (sites on
    // the axis at every joint, so its length there is exactly the backbone's), steps
    // out to its guide at the proximal face of its own section (a radial hop of d on
    // one rigid link), then runs through guides at the cable offset on both sides of
    // every joint of that section to the distal face of the section's endcap.
    let mut cables = Vec::new();
    let (mut tendon_kp, mut tendon_force) = (0.0, 0.0);
    if let Body::Arm(a) = &d.body {
        let n = a.cables;
        for sec in 0..a.sections {
            for c in 0..n {
                let angle = crate::model::cable::layout_angle(c, n);
                let name = format!("cable_s{}_c{}", sec + 1, c + 1);
                let end_s: f64 = pieces_len_through_section(&pieces, sec);
                let start_s: f64 = if sec == 0 { 0.0 } else { pieces_len_through_section(&pieces, sec - 1) };
                let out_pos = |m: f64| [m, a.cable_offset * angle.cos(), a.cable_offset * angle.sin()];
                // (link, position) of every site, in order from the base.
                let mut marks: Vec<(usize, [f64; 3])> = Vec::new();
                for (li, l) in links.iter().enumerate() {
                    if l.s + 1e-12 < start_s {
                        marks.push((li, [0.0, 0.0, 0.0]));
                    }
                }
                let (li0, m0) = locate(&links, start_s);
                marks.push((li0, [m0, 0.0, 0.0]));
                marks.push((li0, out_pos(m0)));
                let nlinks = links.len();
                for (li, l) in links.iter().enumerate() {
                    // Guides just either side of every joint: near enough that the
                    // cable barely cuts the kink's corner (error ~ ε·α²/4 per joint),
                    // far enough (ε > d·α/2) that an inner cable never runs backwards.
                    let eps = (0.6 * a.cable_offset * range).min(0.5 * l.length);
                    let mut at = Vec::new();
                    if li > 0 {
                        at.push(eps);
                    }
                    if li + 1 < nlinks {
                        at.push(l.length - eps);
                    }
                    for m in at {
                        let s = l.s + m;
                        if s > start_s + 1e-12 && s <= end_s + 1e-12 {
                            marks.push((li, out_pos(m)));
                        }
                    }
                }
                // The anchor on the distal face of the section's endcap.
                let (li, m) = locate(&links, end_s);
                marks.push((li, out_pos(m)));
                let mut sites = Vec::new();
                for (li, pos) in marks {
                    let site = format!("{name}_{}", sites.len() + 1);
                    links[li].sites.push(Site { name: site.clone(), pos });
                    sites.push(site);
                }
                cables.push(Cable { name, section: sec + 1, angle, sites, rest_length: end_s + a.cable_offset });
            }
        }
        // A tendon as stiff as ten times the section's bending stiffness seen at the
        // cable (K_b/(L·d²)), pulling at most ten times what a quarter-turn bend takes.
        let k_eq = a.k_b / (a.section_length * a.cable_offset.powi(2));
        tendon_kp = 10.0 * k_eq;
        tendon_force = 10.0 * a.k_b * (PI / 2.0) / (a.section_length * a.cable_offset);
        limitations
            .push("URDF has no tendons: the cable routing is in cables.json and only the MJCF pulls the cables".into());
        limitations.push("cable sinking into the soft body (K_c, eq 6.11) is not modelled: tendons follow the geometric baseline (eq 6.28)".into());
    }
    // Spiral and planar: sites at every arc's midpoint and start, for the tests.
    let mut s0 = 0.0;
    for p in &pieces {
        match p {
            Piece::Arc { len, group } => {
                for (tag, s) in [("start", s0), ("mid", s0 + len / 2.0)] {
                    let (li, m) = locate(&links, s);
                    links[li].sites.push(Site { name: format!("arc{}_{tag}", group + 1), pos: [m, 0.0, 0.0] });
                }
                s0 += len;
            }
            Piece::Straight(l) => s0 += l,
            Piece::Twist(_) => {}
        }
    }
    if matches!(root, Root::Free) {
        limitations.push("links do not collide with each other: only link-floor contact pairs are modelled".into());
        if servo_kp > 0.0 {
            limitations.push(format!(
                "the elastic body (E*I/l = {:.3e} N m/rad) is too soft to hold its commanded shape against floor friction: a servo stiffness of {:.3e} N m/rad is added",
                kmin, servo_kp
            ));
        }
    }
    let paths = match (d.export.actuators, drive) {
        (Actuators::AirPaths, Some(drive)) => path_tendons(&motion, drive, &joints, &pieces, servo_kp),
        _ => Vec::new(),
    };
    if !paths.is_empty() && three_d {
        limitations.push("the MJCF's air paths bend each two-hinge joint by moments linear in the pressures: the hinges reach the bend to first order in its angle per joint (exactly at phi = 0 and 90 deg); export.actuators = \"joints\" commands the exact hinge angles".into());
    }
    Chain {
        pieces,
        links,
        joints,
        cables,
        paths,
        root,
        k,
        k_auto,
        shape_error: err,
        tolerance: d.export.shape_tolerance,
        servo_kp,
        tendon_kp,
        tendon_force,
        friction_source: crate::model::friction::ground(d).source,
        mu_axial,
        mu_lateral,
        timestep,
        contact_timeconst,
        drape,
        total_mass,
        length,
        limitations,
        motion,
    }
}

fn pieces_len_through_section(pieces: &[Piece], sec: usize) -> f64 {
    // Arm pieces are [cap, arc, cap] per section.
    pieces
        .iter()
        .take(3 * (sec + 1))
        .map(|p| match p {
            Piece::Straight(l) | Piece::Arc { len: l, .. } => *l,
            Piece::Twist(_) => 0.0,
        })
        .sum()
}

/// The link holding arc length s, and the offset into it.
fn locate(links: &[Link], s: f64) -> (usize, f64) {
    for (i, l) in links.iter().enumerate() {
        if s < l.s + l.length - 1e-12 || i + 1 == links.len() {
            return (i, (s - l.s).clamp(0.0, l.length));
        }
    }
    (0, 0.0)
}

fn nice_step(dt: f64) -> f64 {
    // Round down to 1, 2 or 5 times a power of ten, so the step reads well.
    let e = dt.log10().floor();
    let base = 10f64.powf(e);
    let m = dt / base;
    let n = if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    };
    n * base
}

/// Friction of a link against the floor: along the link and across it, from
/// [`crate::model::friction::ground`] (the skin's effective μ when there is a skin).
pub fn floor_friction(d: &Design) -> (f64, f64, Vec<String>) {
    let f = crate::model::friction::ground(d);
    let mut notes = Vec::new();
    if (f.mu_f - f.mu_b).abs() > 1e-12 {
        notes.push(format!(
            "MuJoCo friction is symmetric: mu_f = {:.4} and mu_b = {:.4} cannot differ, both become their mean {:.4}",
            f.mu_f,
            f.mu_b,
            0.5 * (f.mu_f + f.mu_b)
        ));
    }
    if f.placeholder {
        notes
            .push("floor friction comes from the snakeskin model, whose mu table is marked as placeholder data".into());
    }
    if matches!(d.body, Body::Planar(_)) {
        notes.push("MuJoCo's elliptic friction cone applies the law of maximum dissipation, not eq 4.7 as written: compare it with the serpentine model under simulation.friction_law = \"max-dissipation\"".into());
        notes.push("the MJCF's contacts are stiff (solref 2 ms, at least twice the step) and a pitch hinge with the section's own E*I_y/l beside each yaw hinge (*_pitch) lets the body rest on the floor as its weight, not the contacts' regularisation, dictates; so the speed no longer depends on solref or on where the kinematic tree is rooted, and lag and lead agree".into());
        notes.push("MuJoCo against the serpentine model under max dissipation on MuJoCo's floor (snake6, converged): within 9 % for RA and CA skins, lag and lead (docs/mujoco.md)".into());
    }
    notes.push(
        "URDF has no anisotropic friction: PyBullet needs changeDynamics(anisotropicFriction) at run time".into(),
    );
    notes.push("URDF carries no joint damping (PyBullet integrates it explicitly, unstable for these light links); the MJCF has it".into());
    (0.5 * (f.mu_f + f.mu_b), f.mu_t, notes)
}

/// A link cross-section: mass per length, second moments of area per unit density
/// about y and z (for inertia), and the capsule radius.
struct Section {
    mass_per_len: f64,
    /// ∫y² dA and ∫z² dA, scaled by density (kg·m).
    jyy: f64,
    jzz: f64,
    radius: f64,
    /// E·I about the section's y axis (out of a planar body's plane), N·m²; 0 when
    /// the chain does not drape.
    pitch_ei: f64,
}

impl Section {
    fn disc(r: f64, density: f64) -> Section {
        let area = PI * r * r;
        Section {
            mass_per_len: density * area,
            jyy: density * area * r * r / 4.0,
            jzz: density * area * r * r / 4.0,
            radius: r,
            pitch_ei: 0.0,
        }
    }
}

type Family = (Vec<Piece>, Section, f64, Motion, Root, Option<usize>);

fn planar(
    d: &Design,
    p: &Planar,
    airpaths: Option<&AirPathMap>,
    drive: Option<&Drive>,
    density: f64,
    lim: &mut Vec<String>,
) -> Family {
    let segs = p.segments().max(1);
    let seg_len = p.module_length / segs as f64;
    let mut pieces = Vec::new();
    for m in 0..p.modules {
        if m > 0 {
            pieces.push(Piece::Straight(p.link_length));
        }
        for s in 0..segs {
            pieces.push(Piece::Arc { len: seg_len, group: m * segs + s });
        }
    }
    // Hollow rectangular section: width across (y), height up (z).
    let (w, h, t) = (p.module_width, p.module_height, p.wall_thickness);
    let (wi, hi) = ((w - 2.0 * t).max(0.0), (h - 2.0 * t).max(0.0));
    let area = w * h - wi * hi;
    // ∫y² dA (about z: yaw bending) and ∫z² dA.
    let iz = (h * w.powi(3) - hi * wi.powi(3)) / 12.0;
    let iy = (w * h.powi(3) - wi * hi.powi(3)) / 12.0;
    let rho_l = match p.line_density {
        Some(rl) => rl,
        None => density * area,
    };
    let scale = rho_l / area.max(1e-12);
    let e = d.material.youngs_modulus.unwrap_or_else(|| {
        lim.push(format!("material.youngs_modulus is not given: joint stiffness assumes E = {DEFAULT_E} Pa"));
        DEFAULT_E
    });
    let sect =
        Section { mass_per_len: rho_l, jyy: scale * iz, jzz: scale * iy, radius: 0.5 * w.min(h), pitch_ei: e * iy };
    let ei = e * iz;
    let sign = d.waveform.phase.sign();
    let motion = match (d.waveform.kind, airpaths, drive) {
        (
            WaveKind::PiecewiseLinear | WaveKind::Sinusoidal,
            Some(AirPathMap::Planar(map)),
            Some(Drive::Planar(drive)),
        ) => {
            let max = d.firmware.as_ref().and_then(|f| f.max_pressure).unwrap_or(f64::INFINITY);
            Motion::Pressure { drive: drive.clone(), map: map.clone(), k_b: p.k_b, seg_len, segs, max }
        }
        (WaveKind::Curvature, _, _) => {
            let mut mids = Vec::new();
            let mut s0 = 0.0;
            for pc in &pieces {
                match pc {
                    Piece::Arc { len, .. } => {
                        mids.push((s0 + len / 2.0, *len));
                        s0 += len;
                    }
                    Piece::Straight(l) => s0 += l,
                    Piece::Twist(_) => {}
                }
            }
            Motion::Curvature {
                eps: d.waveform.epsilon.unwrap_or(0.0),
                wavenumber: d.waveform.wavenumber.unwrap_or(1.0),
                length: p.length(),
                period: d.waveform.period,
                sign,
                mids,
            }
        }
        _ => Motion::Still { groups: p.modules * segs },
    };
    if p.line_density.is_some() {
        lim.push("planar.line_density sets the link masses instead of the material density".into());
    }
    (pieces, sect, ei, motion, Root::Free, d.export.links_per_half_module)
}

fn period_of(m: &Motion) -> f64 {
    match m {
        Motion::Pressure { drive, .. } => drive.period,
        Motion::Spiral { drive, .. } => drive.period(),
        Motion::Curvature { period, .. } | Motion::Poses { period, .. } => *period,
        Motion::Still { .. } => 1.0,
    }
}

fn bends_at(m: &Motion, t: f64, reverse: bool) -> Vec<Bend> {
    match m {
        Motion::Pressure { drive, map, k_b, seg_len, segs, max } => {
            let drive = if reverse { drive.reversed() } else { drive.clone() };
            let p = |k: usize| drive.pressure(k, t).clamp(0.0, *max);
            let mut out = Vec::new();
            for m in &map.modules {
                for s in 0..*segs {
                    // Δp = left − right in this half-module (eq 4.6), from the air-path map.
                    let dp = delta_p(&map.layout, &m.chamber_paths, s, p);
                    out.push(planar_bend(k_b * dp * seg_len));
                }
            }
            out
        }
        Motion::Curvature { eps, wavenumber, length, period, sign, mids } => mids
            .iter()
            .map(|&(s, len)| {
                let sign = if reverse { -sign } else { *sign };
                let kappa = eps / length * (TAU * (wavenumber * s / length + sign * t / period)).cos();
                planar_bend(kappa * len)
            })
            .collect(),
        Motion::Spiral { drive: Drive::Spiral(a), sections } => {
            let phi = a.orientation(t, reverse);
            (0..*sections).map(|_| Bend { angle: a.bend, dir: phi }).collect()
        }
        Motion::Spiral { sections, .. } => vec![Bend { angle: 0.0, dir: 0.0 }; *sections],
        Motion::Poses { poses, period, .. } => {
            let i = ((t / period).rem_euclid(1.0) * poses.len() as f64).floor() as usize;
            poses[i.min(poses.len() - 1)].clone()
        }
        Motion::Still { groups } => vec![Bend { angle: 0.0, dir: 0.0 }; *groups],
    }
}

/// Hinge angle of a small bend α towards direction φ (from local +y towards +z) on a
/// hinge about `axis` (±y or ±z): a rotation q about z turns x towards +y, about y
/// towards −z. Exact for the planar yaw hinge; for the spiral's two hinges it is
/// [`hinge_angles`] to first order in α.
fn linear_hinge(axis: [f64; 3], alpha: f64, dir: f64) -> f64 {
    alpha * (axis[2] * dir.cos() - axis[1] * dir.sin())
}

/// The air paths as tendons (see [`PathTendon`]): each path's hinge angle per pascal
/// from the drive the chain plays, and the moment that holds it.
fn path_tendons(motion: &Motion, drive: &Drive, joints: &[Joint], pieces: &[Piece], servo_kp: f64) -> Vec<PathTendon> {
    let gains: Vec<Vec<f64>> = match (motion, drive) {
        (Motion::Pressure { map, k_b, seg_len, segs, .. }, Drive::Planar(p)) => (1..=p.paths)
            .map(|k| {
                joints
                    .iter()
                    .flat_map(|j| {
                        let (m, s) = (j.group / segs, j.group % segs);
                        // Δp per pascal on path k (left − right, eq 4.6), as bends_at reads it.
                        let unit = delta_p(&map.layout, &map.modules[m].chamber_paths, s, |q| (q == k) as u8 as f64);
                        let b = planar_bend(k_b * unit * seg_len);
                        let alpha = b.angle * j.l / arc_length(pieces, j.group);
                        j.hinges.iter().map(move |h| linear_hinge(h.axis, alpha, b.dir)).collect::<Vec<_>>()
                    })
                    .collect()
            })
            .collect(),
        (Motion::Spiral { .. }, Drive::Spiral(a)) => (0..3)
            .map(|i| {
                // Chamber i's moment g per pascal points at φ_i (eq 5.2-5.3, 5.7) and
                // bends a joint of length l by g·l/EI (eq 5.6).
                let dir = super::allocation::chamber_orientation(i);
                joints
                    .iter()
                    .flat_map(|j| {
                        let alpha = a.moment_per_pa * j.l / a.ei;
                        j.hinges.iter().map(move |h| linear_hinge(h.axis, alpha, dir)).collect::<Vec<_>>()
                    })
                    .collect()
            })
            .collect(),
        _ => return Vec::new(),
    };
    let stiff: Vec<f64> = joints.iter().flat_map(|j| j.hinges.iter().map(move |_| j.stiffness + servo_kp)).collect();
    gains
        .into_iter()
        .enumerate()
        .map(|(i, gain)| PathTendon {
            name: format!("path{}", i + 1),
            moment: gain.iter().zip(&stiff).map(|(g, k)| g * k).collect(),
            gain,
        })
        .collect()
}

/// A planar bend of signed angle κ·L: positive (left chamber pressurized) bends the
/// body towards its right side, −y.
fn planar_bend(angle: f64) -> Bend {
    Bend { angle, dir: PI }
}

/// Places K joints in every arc and cuts the backbone into links between them.
fn assemble(pieces: &[Piece], k: usize, three_d: bool, sect: &Section, ei: f64) -> (Vec<Link>, Vec<Joint>) {
    // Joint positions (s, group, l) and twists (s, angle).
    let mut js = Vec::new();
    let mut twists = Vec::new();
    let mut s0 = 0.0;
    for p in pieces {
        match p {
            Piece::Straight(l) => s0 += l,
            Piece::Arc { len, group } => {
                let l = len / k as f64;
                for j in 0..k {
                    js.push((s0 + (j as f64 + 0.5) * l, *group, l));
                }
                s0 += len;
            }
            Piece::Twist(a) => twists.push((s0, *a)),
        }
    }
    let total = s0;
    let mut cuts = vec![0.0];
    cuts.extend(js.iter().map(|j| j.0));
    cuts.push(total);
    let mut links = Vec::new();
    for i in 0..cuts.len() - 1 {
        let (a, b) = (cuts[i], cuts[i + 1]);
        let len = b - a;
        let m = sect.mass_per_len * len;
        let axial = sect.jyy + sect.jzz;
        let inertia = [axial * len, m * len * len / 12.0 + sect.jzz * len, m * len * len / 12.0 + sect.jyy * len];
        let child_twist: f64 = twists.iter().filter(|(s, _)| *s >= a - 1e-12 && *s < b - 1e-12).map(|t| t.1).sum();
        links.push(Link {
            name: format!("link{}", i + 1),
            s: a,
            length: len,
            mass: m,
            inertia,
            radius: sect.radius,
            child_twist,
            sites: Vec::new(),
        });
    }
    let joints = js
        .iter()
        .enumerate()
        .map(|(i, &(_, group, l))| {
            let name = format!("j{}", i + 1);
            let (kind, hinges) = if !three_d {
                (JointKind::Yaw, vec![Hinge { name, axis: [0.0, 0.0, -1.0] }])
            } else if i % 2 == 0 {
                (
                    JointKind::ZY,
                    vec![
                        Hinge { name: format!("{name}z"), axis: [0.0, 0.0, 1.0] },
                        Hinge { name: format!("{name}y"), axis: [0.0, 1.0, 0.0] },
                    ],
                )
            } else {
                (
                    JointKind::YZ,
                    vec![
                        Hinge { name: format!("{name}y"), axis: [0.0, 1.0, 0.0] },
                        Hinge { name: format!("{name}z"), axis: [0.0, 0.0, 1.0] },
                    ],
                )
            };
            Joint {
                link: i + 1,
                group,
                kind,
                hinges,
                l,
                stiffness: ei / l,
                damping: 0.0,
                armature: 0.0,
                range: 0.0,
                pitch: None,
            }
        })
        .collect();
    (links, joints)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sect() -> Section {
        Section::disc(0.01, 1000.0)
    }

    #[test]
    fn hinge_angles_reach_the_bend_direction() {
        // The child's x axis must point where a pure bend of α towards φ sends it.
        for kind in [JointKind::ZY, JointKind::YZ] {
            for &(alpha, dir) in &[(0.3, 0.0), (0.3, 1.0), (0.7, 2.5), (0.2, -2.0)] {
                let q = hinge_angles(kind, alpha, dir);
                let axes: Vec<[f64; 3]> = match kind {
                    JointKind::ZY => vec![[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]],
                    _ => vec![[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                };
                let r = axis_rot(axes[0], q[0]) * axis_rot(axes[1], q[1]);
                let got = r * Vector3::x();
                let want = Vector3::new(alpha.cos(), alpha.sin() * dir.cos(), alpha.sin() * dir.sin());
                assert!((got - want).norm() < 1e-12, "{kind:?} {alpha} {dir}: {got:?} vs {want:?}");
            }
        }
    }

    #[test]
    fn yaw_hinge_bends_right_for_positive_angle() {
        assert_eq!(hinge_angles(JointKind::Yaw, 0.2, PI), vec![0.2]);
        let r = axis_rot([0.0, 0.0, -1.0], 0.2) * Vector3::x();
        assert!(r.y < 0.0);
    }

    #[test]
    fn shape_error_shrinks_like_one_over_k_squared() {
        // One arc of 40 mm bent by 0.4 rad: the midpoint-rule chain's error is O(l²κ).
        let pieces =
            vec![Piece::Arc { len: 0.04, group: 0 }, Piece::Straight(0.004), Piece::Arc { len: 0.04, group: 1 }];
        let pose = vec![vec![Bend { angle: 0.4, dir: PI }, Bend { angle: -0.4, dir: PI }]];
        let e: Vec<f64> = [1, 2, 4, 8]
            .iter()
            .map(|&k| {
                let (l, j) = assemble(&pieces, k, false, &sect(), 1e-4);
                shape_error(&l, &j, &pieces, &pose)
            })
            .collect();
        for w in e.windows(2) {
            let ratio = w[0] / w[1];
            assert!((3.0..5.5).contains(&ratio), "errors {e:?}");
        }
        // Against the sagitta of a single chord (the worst one-link chain): same order.
        let sag = 0.04 * 0.4 / 8.0;
        assert!(e[0] < 2.0 * sag && e[0] > 0.2 * sag, "{e:?} vs {sag}");
    }

    #[test]
    fn a_straight_chain_has_no_error_and_exact_length() {
        let pieces = vec![
            Piece::Straight(0.005),
            Piece::Arc { len: 0.1, group: 0 },
            Piece::Twist(1.0),
            Piece::Arc { len: 0.1, group: 1 },
        ];
        let (links, joints) = assemble(&pieces, 3, true, &sect(), 1e-3);
        let total: f64 = links.iter().map(|l| l.length).sum();
        assert!((total - 0.205).abs() < 1e-12);
        assert_eq!(joints.len(), 6);
        let still = vec![vec![Bend { angle: 0.0, dir: 0.0 }; 2]];
        assert!(shape_error(&links, &joints, &pieces, &still) < 1e-12);
        // The twist lands in the link that spans the section boundary.
        assert_eq!(links.iter().filter(|l| l.child_twist != 0.0).count(), 1);
    }

    #[test]
    fn inertias_are_physical() {
        let (links, _) = assemble(&[Piece::Arc { len: 0.08, group: 0 }], 2, false, &sect(), 1e-4);
        for l in &links {
            let [a, b, c] = l.inertia;
            assert!(a + b >= c && b + c >= a && a + c >= b && l.mass > 0.0);
        }
    }
}
