//! The snakeskin (chapter 3, Fig 3.1E, 3.5A, 3.9) as two bodies for multi-material
//! printing: rigid scales, each anchored by a T-shaped foot, and the soft base with the
//! matching anchor pockets. The two are exact complements where they meet.
//!
//! Frame (mm): the base lies on z ∈ [0, t_b], x along the body from tail to head, y to
//! the left; it is as long as the body and as wide as a module. A scale's main
//! direction (inner end to free edge) is at angle φ from +x in the skin plane; it rises
//! from the base at the opening angle α. Rows run along x, mirrored about y = 0: the
//! upper half uses φ, the lower −φ, so the rows differ by 2φ. The three arrangements
//! (§3.2.3) are then our reading of Fig 3.9: CA, φ = 180° (both rows' free edges to the
//! tail, difference 0°); RA, φ = 90° (free edges outward, difference 180°); OA,
//! φ = 135° (difference 90°).

use super::polygon::{ccw, SEGMENTS};
use crate::design::{Arrangement, Planar, ScaleShape, Skin};

/// Clearance kept between neighbouring scales and around the skin's edge, mm.
pub const SCALE_GAP: f64 = 0.2;

#[derive(Clone, Debug, PartialEq)]
pub struct SkinGeometry {
    pub length: f64,
    pub width: f64,
    pub base: f64,
    pub thickness: f64,
    pub shape: ScaleShape,
    pub w: f64,
    pub l: f64,
    pub alpha: f64,
    pub arrangement: Arrangement,
    pub rows: usize,
    pub pitch: f64,
}

/// Where one scale sits: its inner end and main direction.
#[derive(Clone, Debug, PartialEq)]
pub struct Placement {
    pub row: usize,
    pub x: f64,
    pub y: f64,
    /// Main direction, degrees from +x.
    pub angle: f64,
}

/// The main direction of the upper rows, degrees (the lower rows use its negative).
pub fn row_angle(a: Arrangement) -> f64 {
    match a {
        Arrangement::Ca => 180.0,
        Arrangement::Ra => 90.0,
        Arrangement::Oa => 135.0,
    }
}

impl SkinGeometry {
    pub fn from_design(p: &Planar, s: &Skin) -> SkinGeometry {
        let mm = 1e3;
        SkinGeometry {
            length: p.length() * mm,
            width: p.module_width * mm,
            base: s.base_thickness * mm,
            thickness: s.scale_thickness * mm,
            shape: s.shape,
            w: s.width * mm,
            l: s.length * mm,
            alpha: s.opening_angle,
            arrangement: s.arrangement,
            rows: s.rows,
            pitch: s.pitch * mm,
        }
    }

    /// The scale's outline in its own (u, v) frame: u from the inner end to the free
    /// edge, v across.
    pub fn planform(&self) -> Vec<[f64; 2]> {
        let (w, l) = (self.w, self.l);
        let h = w / 2.0;
        ccw(match self.shape {
            ScaleShape::Triangular => vec![[0.0, -h], [l - h, -h], [l, 0.0], [l - h, h], [0.0, h]],
            ScaleShape::Trapezoidal => {
                vec![[0.0, -h], [l - h / 2.0, -h], [l, -h / 2.0], [l, h / 2.0], [l - h / 2.0, h], [0.0, h]]
            }
            ScaleShape::Circular => {
                let mut p = vec![[0.0, -h]];
                let n = SEGMENTS / 2;
                for i in 0..=n {
                    let a = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * i as f64 / n as f64;
                    p.push([l - h + h * a.cos(), h * a.sin()]);
                }
                p.push([0.0, h]);
                p
            }
        })
    }

    pub fn foot(&self) -> ([f64; 3], [f64; 3]) {
        ([-0.1 * self.l, -0.35 * self.w, 0.25 * self.base], [0.3 * self.l, 0.35 * self.w, 0.6 * self.base])
    }

    /// The scale's footprint in the skin plane at angle φ (degrees), relative to its
    /// inner end: (min, max) corners.
    pub fn footprint(&self, phi: f64) -> ([f64; 2], [f64; 2]) {
        let (ca, sa) = (self.alpha.cos(), self.alpha.sin());
        let mut pts: Vec<[f64; 2]> = Vec::new();
        for q in self.planform() {
            // Bottom and top faces of the tilted plate.
            pts.push([q[0] * ca, q[1]]);
            pts.push([q[0] * ca - self.thickness * sa, q[1]]);
        }
        let (lo, hi) = self.foot();
        pts.extend([[lo[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]], [hi[0], lo[1]]]);
        let (c, s) = (phi.to_radians().cos(), phi.to_radians().sin());
        let mut a = [f64::INFINITY; 2];
        let mut b = [f64::NEG_INFINITY; 2];
        for q in pts {
            let r = [q[0] * c - q[1] * s, q[0] * s + q[1] * c];
            for i in 0..2 {
                a[i] = a[i].min(r[i]);
                b[i] = b[i].max(r[i]);
            }
        }
        (a, b)
    }

    /// Row bands across the width, and each row's angle.
    pub fn row_specs(&self) -> Vec<(f64, f64)> {
        let band = self.width / self.rows as f64;
        let phi = row_angle(self.arrangement);
        (0..self.rows)
            .map(|r| {
                let y = -self.width / 2.0 + (r as f64 + 0.5) * band;
                (y, if y < -1e-9 { -phi } else { phi })
            })
            .collect()
    }

    /// Scales that fit along one row.
    pub fn per_row(&self) -> usize {
        let (a, b) = self.footprint(row_angle(self.arrangement));
        let span = self.length - 2.0 * self.base - (b[0] - a[0]);
        if span < 0.0 {
            0
        } else {
            (span / self.pitch + 1e-9).floor() as usize + 1
        }
    }

    /// Whether a scale fits across its row band (with clearance).
    pub fn fits_across(&self) -> bool {
        let (a, b) = self.footprint(row_angle(self.arrangement));
        b[1] - a[1] + SCALE_GAP <= self.width / self.rows as f64
    }

    /// Whether neighbours in a row stay apart: side by side (offset across the scale
    /// larger than its width) or stacked (normal offset of the tilted plates larger
    /// than the plate thickness).
    pub fn neighbours_clear(&self) -> bool {
        let phi = row_angle(self.arrangement).to_radians();
        let across = (self.pitch * phi.sin()).abs();
        let along = (self.pitch * phi.cos()).abs();
        across >= self.w + SCALE_GAP || along * self.alpha.sin() >= self.thickness + SCALE_GAP
    }

    /// Every scale's placement, row by row, tail to head.
    pub fn placements(&self) -> Vec<Placement> {
        let n = self.per_row();
        let mut out = Vec::new();
        for (row, (yc, phi)) in self.row_specs().into_iter().enumerate() {
            let (a, b) = self.footprint(phi);
            let used = (n.saturating_sub(1)) as f64 * self.pitch + (b[0] - a[0]);
            let x0 = (self.length - used) / 2.0 - a[0];
            let y = yc - (a[1] + b[1]) / 2.0;
            for i in 0..n {
                out.push(Placement { row, x: x0 + i as f64 * self.pitch, y, angle: phi });
            }
        }
        out
    }
}
