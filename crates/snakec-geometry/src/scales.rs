//! The snakeskin as two solids for multi-material printing, from the dimensions and
//! placements in [`snakec_core::dims::skin`]: rigid scales, each anchored by a T-shaped
//! foot, and the soft base with the matching anchor pockets.

use super::booleans::Solid;
pub use snakec_core::dims::skin::*;

/// The solids of [`SkinGeometry`].
pub trait SkinSolids {
    /// One scale with its anchor, inner end at the origin, pointing along +x.
    fn scale(&self) -> Solid;
    /// The rigid scales with their anchors (one STL, one body per scale).
    fn scales(&self) -> Solid;
    /// The soft base with the anchor pockets.
    fn base(&self, scales: &Solid) -> Solid;
}

impl SkinSolids for SkinGeometry {
    fn scale(&self) -> Solid {
        let (t, tb) = (self.thickness, self.base);
        let plate = Solid::prism(&self.planform(), 0.0, t, 1.0).rotate(0.0, -self.alpha.to_degrees(), 0.0).translate(
            0.0,
            0.0,
            tb - t / 2.0,
        );
        let stem = Solid::cuboid([0.0, -0.15 * self.w, 0.5 * tb], [0.2 * self.l, 0.15 * self.w, tb + t / 2.0]);
        let (lo, hi) = self.foot();
        Solid::union_all(vec![plate, stem, Solid::cuboid(lo, hi)])
    }
    fn scales(&self) -> Solid {
        let one = self.scale();
        Solid::union_all(
            self.placements().iter().map(|p| one.rotate(0.0, 0.0, p.angle).translate(p.x, p.y, 0.0)).collect(),
        )
    }
    fn base(&self, scales: &Solid) -> Solid {
        let slab = Solid::cuboid([0.0, -self.width / 2.0, 0.0], [self.length, self.width / 2.0, self.base]);
        slab.difference(scales)
    }
}
