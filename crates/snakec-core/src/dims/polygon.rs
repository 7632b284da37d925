//! Polygons: signed area, winding, rectangles, circles, teardrop bores that print
//! without support, and the first moment whose product with the revolved angle is the
//! Pappus volume of a revolved profile. Pure 2D math shared by the part dimensions and
//! the mesh builder.

use std::f64::consts::{PI, TAU};

/// Segments per full circle: moderate, so that a whole robot meshes well under a second.
pub const SEGMENTS: u32 = 32;

/// Signed area (positive when counter-clockwise).
pub fn signed_area(p: &[[f64; 2]]) -> f64 {
    (0..p.len())
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        / 2.0
}

/// The polygon, counter-clockwise.
pub fn ccw(mut p: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    if signed_area(&p) < 0.0 {
        p.reverse();
    }
    p
}

/// ∫∫ x dA over a polygon: times the revolved angle, the volume of revolution (Pappus).
pub fn first_moment_x(p: &[[f64; 2]]) -> f64 {
    (0..p.len())
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            (a[0] + b[0]) * (a[0] * b[1] - b[0] * a[1])
        })
        .sum::<f64>()
        / 6.0
}

pub fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<[f64; 2]> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

pub fn circle(cx: f64, cy: f64, r: f64, n: u32) -> Vec<[f64; 2]> {
    (0..n)
        .map(|i| {
            let a = TAU * i as f64 / n as f64;
            [cx + r * a.cos(), cy + r * a.sin()]
        })
        .collect()
}

/// A circle of radius r about (cx, cy) whose top is drawn out to a 45° point at
/// r·√2: a horizontal bore of this shape has no overhang steeper than 45°, so an FDM
/// printer closes it without support (§2.1.3). "Up" is +y of the polygon.
pub fn teardrop(cx: f64, cy: f64, r: f64, n: u32) -> Vec<[f64; 2]> {
    let mut p = vec![[cx, cy + r * 2f64.sqrt()]];
    // The arc from 135° round the bottom to 45° (405°), tangent to the 45° flanks.
    let steps = (n as f64 * 0.75).ceil() as u32;
    for i in 0..=steps {
        let a = 0.75 * PI + 1.5 * PI * i as f64 / steps as f64;
        p.push([cx + r * a.cos(), cy + r * a.sin()]);
    }
    ccw(p)
}

/// Area of a regular n-gon inscribed in a circle of radius r (what a meshed circle is).
pub fn ngon_area(r: f64, n: u32) -> f64 {
    0.5 * n as f64 * r * r * (TAU / n as f64).sin()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pappus_matches_a_cylinder() {
        // A 2 x 3 rectangle at r in [1, 3] revolved fully: π(3² − 1²)·3.
        let v = TAU * first_moment_x(&rect(1.0, 0.0, 3.0, 3.0));
        assert!((v - PI * 8.0 * 3.0).abs() < 1e-9);
    }

    #[test]
    fn teardrop_has_no_steep_overhang() {
        let p = teardrop(0.0, 0.0, 1.0, 32);
        assert!(signed_area(&p) > PI * 0.99);
        // Every edge on the upper half (the ceiling of the bore) rises at most 45°
        // from the horizontal... seen from inside, its slope magnitude is >= 1.
        for i in 0..p.len() {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            if a[1] > 1e-9 && b[1] > 1e-9 {
                let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                assert!(dy.abs() >= dx.abs() - 1e-9, "edge {a:?}-{b:?} is flatter than 45°");
            }
        }
    }
}
