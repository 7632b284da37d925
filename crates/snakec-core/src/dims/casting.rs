//! Casting molds and rigid parts: their dimensions, closed-form volumes and the
//! clearances that decide whether they can be made (solids: `snakec-geometry`).
//!
//! Spiral (§5.1, Fig 5.2–5.3): each chamber is a bellowed annular sector cast in two
//! steps. The chamber mold casts the incomplete chamber, open at its top end, around a
//! core; the encapsulation mold holds that part with a core in its cavity and casts
//! the lid that closes it, leaving a port for the link tube. Each mold has two halves
//! split on the sector's plane of symmetry (the bellows have no undercut for that
//! pull), a pour hole and vents at the top, two tapered registration keys in sockets
//! wider by the fit clearance, and draft on the core print, the pin, the pour hole, the
//! vents and the keys.
//!
//! Arm (§6.1, Fig 6.1–6.2): the section mold is a sole plate, three 120° enclosure
//! walls keyed into it, and rods for the fluid cavities and the cable guides; the rigid
//! endcaps carry the cable holes at offset d, the backbone-tube seat, locating holes
//! for the rods, T-shaped anchors that the silicone locks onto, and (tip) the
//! auxiliary pour hole and vents. Every hole that a rod or key slots into is wider by
//! the fit clearance.
//!
//! All in mm; parts are placed in their assembly frame and moved onto the bed
//! (z ≥ 0) only when written.

use super::polygon::{first_moment_x, ngon_area, SEGMENTS};
use super::MIN_WALL_MM;
use crate::design::{Arm, Spiral};
use std::f64::consts::PI;

/// Mold wall around a cavity, mm.
pub const MOLD_MARGIN: f64 = 5.0;
/// Registration key radius and length, mm.
pub const KEY_RADIUS: f64 = 1.5;
pub const KEY_LENGTH: f64 = 3.0;
/// Radius of the pour hole and of the vents, mm.
pub const POUR_RADIUS: f64 = 1.5;
pub const VENT_RADIUS: f64 = 0.75;
/// Radius of the port pin that leaves the link-tube hole in the lid, mm.
pub const PORT_RADIUS: f64 = 1.0;
/// Radius of the arm's cable guides, mm (a guide for a Kevlar thread).
pub const CABLE_GUIDE_RADIUS: f64 = 1.0;
/// Anchor peg on an endcap: stem and head radii and heights, mm.
pub const ANCHOR_STEM: (f64, f64) = (0.8, 1.5);
pub const ANCHOR_HEAD: (f64, f64) = (1.2, 1.0);

#[derive(Clone, Debug, PartialEq)]
pub struct ChamberGeometry {
    pub length: f64,
    pub wall: f64,
    pub r1: f64,
    pub r2: f64,
    pub span_deg: f64,
    pub folds: usize,
    pub fold_depth: f64,
    pub draft: f64,
    /// Radial gap between a key and its socket, mm.
    pub clearance: f64,
}

impl ChamberGeometry {
    pub fn from_design(s: &Spiral) -> ChamberGeometry {
        let mm = 1e3;
        ChamberGeometry {
            length: s.section_length * mm,
            wall: s.wall_thickness * mm,
            r1: s.chamber_inner_radius * mm,
            r2: s.chamber_outer_radius * mm,
            span_deg: s.chamber_span.to_degrees(),
            folds: s.bellows.max(1),
            fold_depth: 0.3 * (s.chamber_outer_radius - s.chamber_inner_radius) * mm,
            draft: s.draft,
            clearance: s.fit_clearance * mm,
        }
    }

    /// Depth of the bellow fold at height z (0 at the crests).
    pub fn fold(&self, z: f64) -> f64 {
        let u = (z * self.folds as f64 / self.length).rem_euclid(1.0);
        self.fold_depth * (1.0 - (2.0 * u - 1.0).abs())
    }

    /// Profile in (r, z) from r_in to the folded outer line offset by `out`, z0..z1.
    pub fn profile(&self, r_in: f64, out: f64, z0: f64, z1: f64) -> Vec<[f64; 2]> {
        let half = self.length / self.folds as f64 / 2.0;
        let mut zs = vec![z0];
        let mut j = 1;
        while (j as f64) * half < z1 - 1e-9 {
            if (j as f64) * half > z0 + 1e-9 {
                zs.push(j as f64 * half);
            }
            j += 1;
        }
        zs.push(z1);
        let mut p = vec![[r_in, z0]];
        p.extend(zs.iter().map(|&z| [self.r2 + out - self.fold(z.min(self.length)), z]));
        p.push([r_in, z1]);
        p
    }

    /// Width of the cavity across its narrow (inner) end, mm.
    pub fn cavity_inner_width(&self) -> f64 {
        self.r1 * (self.span_deg - 2.0 * self.inset_deg()).to_radians()
    }

    /// Angular inset of the cavity on each side, degrees: a wall of `wall` at r1.
    pub fn inset_deg(&self) -> f64 {
        (self.wall / self.r1).to_degrees()
    }

    /// Top of the incomplete chamber (the lid covers the rest).
    pub fn rim(&self) -> f64 {
        self.length - self.wall
    }

    /// Closed-form volume of the incomplete chamber (Pappus), mm³, for checking meshes.
    pub fn incomplete_volume(&self) -> f64 {
        let rad = |d: f64| d.to_radians();
        rad(self.span_deg) * first_moment_x(&self.profile(self.r1 - self.wall, self.wall, 0.0, self.rim()))
            - rad(self.span_deg - 2.0 * self.inset_deg())
                * first_moment_x(&self.profile(self.r1, 0.0, self.wall, self.rim()))
    }

    /// Closed-form volume of the lid, mm³ (the port taken as a cylinder).
    pub fn lid_volume(&self) -> f64 {
        self.span_deg.to_radians()
            * first_moment_x(&self.profile(self.r1 - self.wall, self.wall, self.rim(), self.length))
            - PI * PORT_RADIUS * PORT_RADIUS * self.wall
    }
}

/// The arm section's casting set and endcaps.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmGeometry {
    pub radius: f64,
    /// Cast body length between the endcaps.
    pub body_length: f64,
    pub endcap: f64,
    pub cables: usize,
    pub offset: f64,
    pub backbone: f64,
    pub cavity: f64,
    pub guide: f64,
    pub wall: f64,
    pub plate: f64,
    /// Radial gap around a rod or key in the hole it slots into, mm.
    pub clearance: f64,
}

impl ArmGeometry {
    pub fn from_design(a: &Arm) -> ArmGeometry {
        let mm = 1e3;
        ArmGeometry {
            radius: a.radius * mm,
            // §6.2.3: a section is straight (endcap h), bending (the soft body, l =
            // section_length), straight (endcap h), as the kinematics and the chain have it.
            body_length: a.section_length * mm,
            endcap: a.endcap_thickness * mm,
            cables: a.cables.max(1),
            offset: a.cable_offset * mm,
            backbone: a.backbone_diameter * mm / 2.0,
            cavity: a.cavity_diameter * mm / 2.0,
            guide: CABLE_GUIDE_RADIUS,
            wall: 2.5,
            plate: 4.0,
            clearance: a.fit_clearance * mm,
        }
    }

    pub fn at(&self, r: f64, deg: f64) -> (f64, f64) {
        (r * deg.to_radians().cos(), r * deg.to_radians().sin())
    }

    pub fn step(&self) -> f64 {
        360.0 / self.cables as f64
    }

    /// Angles of the cables, the fluid cavities, the anchors and the free slots.
    pub fn cable_angles(&self) -> Vec<f64> {
        (0..self.cables).map(|k| k as f64 * self.step()).collect()
    }
    pub fn cavity_angles(&self) -> Vec<f64> {
        self.cable_angles().iter().map(|a| a + self.step() / 2.0).collect()
    }
    pub fn anchor_angles(&self) -> Vec<f64> {
        self.cable_angles().iter().map(|a| a + self.step() / 4.0).collect()
    }
    pub fn slot_angles(&self) -> Vec<f64> {
        self.cable_angles().iter().map(|a| a + 3.0 * self.step() / 4.0).collect()
    }

    /// Radius of a pour hole or vent in a free slot of the offset circle: as large as
    /// `max`, but small enough to leave a printable web to the neighbouring holes.
    pub fn slot_radius(&self, max: f64) -> f64 {
        let q = self.step() / 4.0;
        let chord = 2.0 * self.offset * (q.to_radians() / 2.0).sin();
        (chord - self.cavity.max(self.guide) - self.clearance - MIN_WALL_MM - 0.01).min(max).max(0.5)
    }

    /// Narrowest web of silicone or endcap between two features, mm: between
    /// neighbouring holes on the offset circle, and outside them to the skin.
    pub fn min_web(&self) -> f64 {
        let chord = |deg: f64| 2.0 * self.offset * (deg.to_radians() / 2.0).sin();
        let q = self.step() / 4.0;
        let head = ANCHOR_HEAD.0;
        // The endcaps' holes are wider than the rods by the clearance.
        let (cavity, guide) = (self.cavity + self.clearance, self.guide + self.clearance);
        [
            chord(q) - guide - head,
            chord(q) - cavity - head,
            chord(q) - cavity - self.slot_radius(POUR_RADIUS),
            chord(q) - guide - self.slot_radius(POUR_RADIUS),
            self.radius - self.offset - cavity,
            self.offset - cavity - self.backbone,
            self.offset - guide - self.backbone,
            self.offset - head - self.backbone,
            // Silicone between the anchors of the two endcaps.
            self.body_length - 2.0 * (ANCHOR_STEM.1 + ANCHOR_HEAD.1),
        ]
        .into_iter()
        .fold(f64::INFINITY, f64::min)
    }

    pub fn rod_span(&self) -> (f64, f64) {
        (-self.endcap - self.plate / 2.0, self.body_length + self.endcap + 5.0)
    }

    /// Closed-form volume of the cast body between the endcaps, mm³, with the meshed
    /// circles' polygon areas.
    pub fn body_volume(&self) -> f64 {
        let l = self.body_length;
        let n = self.cables as f64;
        let (rs, hs) = ANCHOR_STEM;
        let (rh, hh) = ANCHOR_HEAD;
        let anchors = 2.0 * n * (ngon_area(rs, SEGMENTS / 2) * hs + ngon_area(rh, SEGMENTS / 2) * hh);
        (ngon_area(self.radius, SEGMENTS * 2)
            - ngon_area(self.backbone, SEGMENTS)
            - n * ngon_area(self.cavity, SEGMENTS)
            - n * ngon_area(self.guide, SEGMENTS / 2))
            * l
            - anchors
    }
}
