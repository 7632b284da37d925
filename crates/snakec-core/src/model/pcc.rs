//! Piecewise-constant-curvature (PCC) primitives shared by the spiral snake (ch. 5) and
//! the cable arm (ch. 6): arc transforms, small rotations, and the stable forms of
//! sin(x)/x and (1 − cos x)/x that keep straight sections finite.

use nalgebra::{Matrix3, Matrix4, Vector3};

/// sin(x)/x, exact at 0.
pub fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        1.0 - x * x / 6.0
    } else {
        x.sin() / x
    }
}

/// (1 − cos x)/x, exact at 0.
pub fn versinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        x / 2.0 - x * x * x / 24.0
    } else {
        (1.0 - x.cos()) / x
    }
}

/// d/dx sinc(x).
pub fn d_sinc(x: f64) -> f64 {
    if x.abs() < 1e-3 {
        -x / 3.0 + x * x * x / 30.0
    } else {
        (x * x.cos() - x.sin()) / (x * x)
    }
}

/// d/dx versinc(x).
pub fn d_versinc(x: f64) -> f64 {
    if x.abs() < 1e-3 {
        0.5 - x * x / 8.0
    } else {
        (x * x.sin() - (1.0 - x.cos())) / (x * x)
    }
}

pub fn rot_x(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

pub fn rot_y(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

pub fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// A homogeneous transform from a rotation and a translation.
pub fn homogeneous(r: &Matrix3<f64>, p: &Vector3<f64>) -> Matrix4<f64> {
    let mut t = Matrix4::identity();
    t.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    t.fixed_view_mut::<3, 1>(0, 3).copy_from(p);
    t
}

pub fn translation(t: &Matrix4<f64>) -> Vector3<f64> {
    Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)])
}

pub fn rotation(t: &Matrix4<f64>) -> Matrix3<f64> {
    t.fixed_view::<3, 3>(0, 0).into_owned()
}

/// Eq 5.9: an arc of curvature κ and length s that starts along +x and bends in the
/// x-y plane about the local z axis. Finite as κ → 0 (a straight segment).
pub fn arc_xy(kappa: f64, s: f64) -> Matrix4<f64> {
    let a = kappa * s;
    homogeneous(&rot_z(a), &Vector3::new(s * sinc(a), s * versinc(a), 0.0))
}

/// The bending part of eq 6.22: an arc of bend angle φ_b = κ·L that starts along +z and
/// bends toward +x about y, with p = [(1 − cos φ_b)/κ, 0, sin φ_b/κ].
pub fn arc_xz(kappa: f64, length: f64) -> Matrix4<f64> {
    let phi = kappa * length;
    homogeneous(&rot_y(phi), &Vector3::new(length * versinc(phi), 0.0, length * sinc(phi)))
}

/// A constant-curvature arc along +z whose bending plane is turned by `direction` about
/// z: Rz(γ)·arc_xz·Rz(−γ), the middle of eq 6.22.
pub fn arc_in_plane(kappa: f64, direction: f64, length: f64) -> Matrix4<f64> {
    let rz = homogeneous(&rot_z(direction), &Vector3::zeros());
    let rz_back = homogeneous(&rot_z(-direction), &Vector3::zeros());
    rz * arc_xz(kappa, length) * rz_back
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stable_forms_match_their_definitions() {
        for &x in &[1e-6, 1e-3, 0.2, 1.0, 3.0] {
            assert!((sinc(x) - x.sin() / x).abs() < 1e-12);
            // 2 sin²(x/2)/x is (1 − cos x)/x without the cancellation at small x.
            assert!((versinc(x) - 2.0 * (x / 2.0).sin().powi(2) / x).abs() < 1e-12);
            let h = 1e-6;
            assert!((d_sinc(x) - (sinc(x + h) - sinc(x - h)) / (2.0 * h)).abs() < 1e-7);
            assert!((d_versinc(x) - (versinc(x + h) - versinc(x - h)) / (2.0 * h)).abs() < 1e-7);
        }
    }

    #[test]
    fn arc_xy_is_eq_5_9() {
        let (k, s) = (12.5, 0.05);
        let t = arc_xy(k, s);
        let a = k * s;
        assert!((t[(0, 3)] - a.sin() / k).abs() < 1e-14);
        assert!((t[(1, 3)] - (1.0 - a.cos()) / k).abs() < 1e-14);
        assert!((t[(0, 0)] - a.cos()).abs() < 1e-15 && (t[(0, 1)] + a.sin()).abs() < 1e-15);
    }
}
