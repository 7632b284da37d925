//! Casting molds and rigid parts as solids, from the dimensions in
//! [`snakec_core::dims::casting`] (which describes each part).
//!
//! All in mm; parts are placed in their assembly frame and moved onto the bed
//! (z ≥ 0) only when written.

use super::booleans::Solid;
use super::primitives::{rect, SEGMENTS};
pub use snakec_core::dims::casting::*;

/// A two-piece mold with its core.
pub struct Mold {
    pub half_a: Solid,
    pub half_b: Solid,
    pub core: Solid,
    /// The pour hole and vents as solids (the channels the silicone fills besides the part).
    pub sprues: Solid,
    /// The box the pieces fill together.
    pub block: Solid,
    /// The clearance around the keys in their sockets: closed gaps, no silicone.
    pub gaps: Solid,
}

/// The solids of [`ChamberGeometry`].
pub trait ChamberSolids {
    fn revolve_centered(&self, profile: &[[f64; 2]], span: f64) -> Solid;
    /// The outside of a chamber from z = 0 to z1.
    fn outer(&self, z1: f64) -> Solid;
    fn cavity(&self, z1: f64) -> Solid;
    /// The incomplete chamber of Fig 5.3B: cast in the chamber mold, open at the top.
    fn incomplete(&self) -> Solid;
    /// The core that fills the cavity while the lid is cast, with the port pin.
    fn cavity_core(&self, top: f64, pin: bool) -> Solid;
    /// The lid cast in the encapsulation mold (with the port through it).
    fn lid(&self) -> Solid;
    /// A two-piece mold around `shape` (already in place), with `inside` (a part held
    /// in the mold, or nothing) and a core.
    fn mold(&self, shape: &Solid, inside: Option<&Solid>, pin: bool, pour_r: f64) -> Mold;
    /// The mold of Fig 5.3A for the incomplete chamber.
    fn chamber_mold(&self) -> Mold;
    /// The encapsulation mold of Fig 5.3C: the incomplete chamber inside, a core in its
    /// cavity, the lid cast over it.
    fn encapsulation_mold(&self) -> Mold;
}

impl ChamberSolids for ChamberGeometry {
    fn revolve_centered(&self, profile: &[[f64; 2]], span: f64) -> Solid {
        Solid::revolve(profile, SEGMENTS * 2, span).rotate(0.0, 0.0, -span / 2.0)
    }
    fn outer(&self, z1: f64) -> Solid {
        self.revolve_centered(&self.profile(self.r1 - self.wall, self.wall, 0.0, z1), self.span_deg)
    }
    fn cavity(&self, z1: f64) -> Solid {
        self.revolve_centered(&self.profile(self.r1, 0.0, self.wall, z1), self.span_deg - 2.0 * self.inset_deg())
    }
    fn incomplete(&self) -> Solid {
        self.outer(self.rim()).difference(&self.cavity(self.rim() + 1.0))
    }
    fn cavity_core(&self, top: f64, pin: bool) -> Solid {
        let g = self.draft.tan();
        let core = self.cavity(self.rim());
        let print = if pin {
            let rc = (self.r1 + self.r2 - self.fold_depth) / 2.0;
            Solid::cylinder(rc, 0.0, PORT_RADIUS, PORT_RADIUS - (top - self.rim()) * g, self.rim() - 0.5, top, SEGMENTS)
        } else {
            // The core print through the top wall, drafted so that the core pulls up.
            let (a, b) = (self.r1, self.r2 - self.fold_depth);
            let h = top - (self.rim() - 0.5);
            let prof = vec![[a, self.rim() - 0.5], [b, self.rim() - 0.5], [b - h * g, top], [a + h * g, top]];
            self.revolve_centered(&prof, self.span_deg - 2.0 * self.inset_deg())
        };
        core.union(&print)
    }
    fn lid(&self) -> Solid {
        let full = self.outer(self.length);
        full.difference(&self.incomplete()).difference(&self.cavity_core(self.length + 1.0, true))
    }
    fn mold(&self, shape: &Solid, inside: Option<&Solid>, pin: bool, pour_r: f64) -> Mold {
        let (lo, hi) = shape.mesh().bbox();
        let m = MOLD_MARGIN;
        let (top, rim_z) = (hi[2] + m, hi[2]);
        let block = Solid::cuboid([lo[0] - m, lo[1] - m, -m], [hi[0] + m, hi[1] + m, top]);
        let core = self.cavity_core(top + 3.0, pin);
        let g = self.draft.tan();
        let hole = |x: f64, y: f64, r: f64| {
            Solid::cylinder(x, y, r, r + (top + 1.0 - rim_z) * g, rim_z - 0.01, top + 1.0, SEGMENTS / 2)
        };
        // The pour hole over the outer wall, vents over the sector's corners.
        let corner = (self.span_deg / 2.0 - self.inset_deg() / 2.0).to_radians();
        let rv = self.r2 - self.fold_depth / 2.0;
        let sprue_solid = Solid::union_all(vec![
            hole(pour_r, 0.0, POUR_RADIUS),
            hole(rv * corner.cos(), rv * corner.sin(), VENT_RADIUS),
            hole(rv * corner.cos(), -rv * corner.sin(), VENT_RADIUS),
        ]);
        let mut solid_inside = shape.union(&core);
        if let Some(p) = inside {
            solid_inside = solid_inside.union(p);
        }
        let body = block.difference(&shape.union(&sprue_solid)).difference(&core);
        let big = 1e3;
        let side_a = Solid::cuboid([-big, 0.0, -big], [big, big, big]);
        let side_b = Solid::cuboid([-big, -big, -big], [big, 0.0, big]);
        // Keys on half A's parting face, in the block's solid corners, drafted; their
        // sockets in half B are the same taper, wider and deeper by the clearance.
        let zk = (-m + top) / 2.0;
        let (r0, r1) = (KEY_RADIUS, KEY_RADIUS - KEY_LENGTH * g.max(0.02));
        let slope = (r0 - r1) / (KEY_LENGTH + 1.0);
        let c = self.clearance;
        let at_corners = |r0: f64, r1: f64, z1: f64| {
            Solid::union_all(
                [lo[0] - m / 2.0, hi[0] + m / 2.0]
                    .iter()
                    // Rooted 1 mm inside half A, standing out of its face along −y.
                    .map(|&x| {
                        Solid::cylinder(0.0, 0.0, r0, r1, -1.0, z1, SEGMENTS / 2)
                            .rotate(90.0, 0.0, 0.0)
                            .translate(x, 0.0, zk)
                    })
                    .collect(),
            )
        };
        let keys = at_corners(r0, r1, KEY_LENGTH);
        let sockets = at_corners(r0 + c, r1 + c - c * slope, KEY_LENGTH + c);
        let half_a = body.intersection(&side_a).union(&keys);
        let half_b = body.intersection(&side_b).difference(&sockets);
        let gaps = sockets.intersection(&side_b).difference(&keys);
        let sprues = block.intersection(&sprue_solid).difference(&solid_inside);
        Mold { half_a, half_b, core, sprues, block, gaps }
    }
    fn chamber_mold(&self) -> Mold {
        let part_outer = self.outer(self.rim());
        self.mold(&part_outer, None, false, self.r2 + self.wall / 2.0 - self.fold(self.rim()))
    }
    fn encapsulation_mold(&self) -> Mold {
        let full = self.outer(self.length);
        let part = self.incomplete();
        self.mold(&full, Some(&part), true, self.r2 - self.fold(self.length) - self.wall)
    }
}
/// The solids of [`ArmGeometry`].
pub trait ArmSolids {
    /// An endcap with its inner face at z = 0 and its body on z ∈ [−h, 0]; `tip` adds
    /// the pour hole and vents.
    fn endcap(&self, tip: bool) -> Solid;
    /// T-shaped anchors standing on an endcap's inner face (z = 0) into the body.
    fn anchors(&self) -> Solid;
    /// Endcaps in the assembly frame: base below the body, tip above it (flipped).
    fn endcap_base(&self) -> Solid;
    /// The tip endcap as printed: like the base, inner face (anchors) up.
    fn endcap_tip_print(&self) -> Solid;
    fn endcap_tip(&self) -> Solid;
    /// The sole plate under the base endcap, with blind holes for the rods and keys.
    fn sole_plate(&self) -> Solid;
    /// The keys at the foot of the walls, and (widened by `c`) their holes.
    fn wall_keys_widened(&self, c: f64) -> Vec<Solid>;
    fn wall_keys(&self) -> Vec<Solid>;
    /// One enclosure wall, spanning angles 0..120°, keyed into the sole plate.
    fn wall_piece(&self) -> Solid;
    /// The three walls, in place.
    fn walls(&self) -> Vec<Solid>;
    /// A rod of radius r standing at the origin (the print form).
    fn rod(&self, r: f64) -> Solid;
    /// Every rod, in place: cavities, then cable guides.
    fn rods(&self) -> Vec<Solid>;
    /// The rods widened by `c` and, at the sole plate's blind holes, deepened by `c`:
    /// the holes they slot into.
    fn rods_widened(&self, c: f64) -> Vec<Solid>;
    /// The backbone tube as it sits in the mold (a solid stand-in: silicone stays out).
    fn backbone_tube(&self) -> Solid;
    /// The cast soft body, for previews and counts.
    fn body(&self) -> Solid;
}

impl ArmSolids for ArmGeometry {
    fn endcap(&self, tip: bool) -> Solid {
        let h = self.endcap;
        let disk = Solid::cylinder(0.0, 0.0, self.radius, self.radius, -h, 0.0, SEGMENTS * 2);
        let mut holes = vec![
            // Backbone seat, and the pathway from the cable guides into the tube.
            Solid::cylinder(0.0, 0.0, self.backbone, self.backbone, -h / 2.0, 0.1, SEGMENTS),
            Solid::cylinder(0.0, 0.0, self.backbone / 2.0, self.backbone / 2.0, -h - 0.1, 0.1, SEGMENTS),
        ];
        // The rods pass through these while the body is cast.
        let c = self.clearance;
        for a in self.cable_angles() {
            let (x, y) = self.at(self.offset, a);
            holes.push(Solid::cylinder(x, y, self.guide + c, self.guide + c, -h - 0.1, 0.1, SEGMENTS / 2));
        }
        for a in self.cavity_angles() {
            let (x, y) = self.at(self.offset, a);
            holes.push(Solid::cylinder(x, y, self.cavity + c, self.cavity + c, -h - 0.1, 0.1, SEGMENTS));
        }
        if tip {
            for (i, a) in self.slot_angles().into_iter().enumerate() {
                let (x, y) = self.at(self.offset, a);
                let r = self.slot_radius(if i == 0 { POUR_RADIUS } else { VENT_RADIUS });
                holes.push(Solid::cylinder(x, y, r, r, -h - 0.1, 0.1, SEGMENTS / 2));
            }
        }
        let mut solid = disk.difference(&Solid::union_all(holes));
        solid = solid.union(&self.anchors());
        solid
    }
    fn anchors(&self) -> Solid {
        let (rs, hs) = ANCHOR_STEM;
        let (rh, hh) = ANCHOR_HEAD;
        Solid::union_all(
            self.anchor_angles()
                .into_iter()
                .map(|a| {
                    let (x, y) = self.at(self.offset, a);
                    Solid::cylinder(x, y, rs, rs, -0.1, hs, SEGMENTS / 2).union(&Solid::cylinder(
                        x,
                        y,
                        rh,
                        rh,
                        hs,
                        hs + hh,
                        SEGMENTS / 2,
                    ))
                })
                .collect(),
        )
    }
    fn endcap_base(&self) -> Solid {
        self.endcap(false)
    }
    fn endcap_tip_print(&self) -> Solid {
        self.endcap(true)
    }
    fn endcap_tip(&self) -> Solid {
        self.endcap(true).rotate(180.0, 0.0, 0.0).translate(0.0, 0.0, self.body_length)
    }
    fn sole_plate(&self) -> Solid {
        let (h, t) = (self.endcap, self.plate);
        let z0 = -h - t;
        let plate = Solid::cylinder(
            0.0,
            0.0,
            self.radius + self.wall + 3.0,
            self.radius + self.wall + 3.0,
            z0,
            -h,
            SEGMENTS * 2,
        );
        let c = self.clearance;
        plate.difference(&Solid::union_all(self.rods_widened(c).into_iter().chain(self.wall_keys_widened(c)).collect()))
    }
    fn wall_keys_widened(&self, c: f64) -> Vec<Solid> {
        // The key narrows by 0.1 mm towards its tip, so that it enters its hole; the
        // hole keeps that taper, c wider everywhere and c deeper.
        let (z0, z1) = (-self.endcap - self.plate / 2.0, -self.endcap + 0.1);
        let slope = 0.1 / (z1 - z0);
        (0..3)
            .map(|k| {
                let (x, y) = self.at(self.radius + self.wall / 2.0, 60.0 + 120.0 * k as f64);
                Solid::cylinder(x, y, 0.8 + c - c * slope, 0.9 + c, z0 - c, z1, SEGMENTS / 2)
            })
            .collect()
    }
    fn wall_keys(&self) -> Vec<Solid> {
        self.wall_keys_widened(0.0)
    }
    fn wall_piece(&self) -> Solid {
        let (r0, r1) = (self.radius, self.radius + self.wall);
        let prof = rect(r0, -self.endcap, r1, self.body_length + self.endcap);
        Solid::revolve(&prof, SEGMENTS * 2, 120.0).union(&self.wall_keys().remove(0))
    }
    fn walls(&self) -> Vec<Solid> {
        let w = self.wall_piece();
        (0..3).map(|k| w.rotate(0.0, 0.0, 120.0 * k as f64)).collect()
    }
    fn rod(&self, r: f64) -> Solid {
        let (z0, z1) = self.rod_span();
        Solid::cylinder(0.0, 0.0, r, r, 0.0, z1 - z0, SEGMENTS)
    }
    fn rods(&self) -> Vec<Solid> {
        self.rods_widened(0.0)
    }
    fn rods_widened(&self, c: f64) -> Vec<Solid> {
        let (z0, z1) = self.rod_span();
        let mut out = Vec::new();
        for a in self.cavity_angles() {
            let (x, y) = self.at(self.offset, a);
            out.push(Solid::cylinder(x, y, self.cavity + c, self.cavity + c, z0 - c, z1, SEGMENTS));
        }
        for a in self.cable_angles() {
            let (x, y) = self.at(self.offset, a);
            out.push(Solid::cylinder(x, y, self.guide + c, self.guide + c, z0 - c, z1, SEGMENTS / 2));
        }
        out
    }
    fn backbone_tube(&self) -> Solid {
        Solid::cylinder(
            0.0,
            0.0,
            self.backbone,
            self.backbone,
            -self.endcap / 2.0,
            self.body_length + self.endcap / 2.0,
            SEGMENTS,
        )
    }
    fn body(&self) -> Solid {
        let cyl = Solid::cylinder(0.0, 0.0, self.radius, self.radius, 0.0, self.body_length, SEGMENTS * 2);
        let mut cut = self.rods();
        cut.push(self.backbone_tube());
        cut.push(self.endcap_base());
        cut.push(self.endcap_tip());
        cyl.difference(&Solid::union_all(cut))
    }
}
