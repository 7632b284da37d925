//! Solids from polygons: prisms along any axis on the Manifold kernel. The polygons
//! themselves (rectangles, circles, teardrops) are the core's [`snakec_core::dims::polygon`].

use super::booleans::Solid;
pub use snakec_core::dims::polygon::*;

/// A profile in the (y, z) plane extruded along x from x0 to x1.
pub fn prism_x(profile_yz: &[[f64; 2]], x0: f64, x1: f64) -> Solid {
    // Extrude (u, v, w) along w, then rotate so that (u, v, w) -> (y, z, x).
    Solid::prism(profile_yz, x0, x1, 1.0).rotate(90.0, 0.0, 90.0)
}

/// A profile in the (x, z) plane extruded along y from y0 to y1.
pub fn prism_y(profile_xz: &[[f64; 2]], y0: f64, y1: f64) -> Solid {
    // Rotating by 90° about x maps (u, v, w) -> (u, -w, v).
    Solid::prism(profile_xz, -y1, -y0, 1.0).rotate(90.0, 0.0, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prisms_point_along_their_axes() {
        let sq = rect(0.0, 0.0, 1.0, 2.0);
        let (lo, hi) = prism_x(&sq, 3.0, 7.0).mesh().bbox();
        for (a, b) in lo.iter().zip([3.0, 0.0, 0.0]).chain(hi.iter().zip([7.0, 1.0, 2.0])) {
            assert!((a - b).abs() < 1e-5, "{lo:?} {hi:?}");
        }
        let (lo, hi) = prism_y(&sq, 3.0, 7.0).mesh().bbox();
        for (a, b) in lo.iter().zip([0.0, 3.0, 0.0]).chain(hi.iter().zip([1.0, 7.0, 2.0])) {
            assert!((a - b).abs() < 1e-5, "{lo:?} {hi:?}");
        }
    }
}
