//! Solids and their booleans, on the Manifold kernel (through `manifold-rs`), whose
//! booleans are exact in topology and always return a manifold: we never hand-roll CSG.

use super::Mesh;
use manifold_rs::Manifold;

/// A closed solid. Cheap to combine; turned into a [`Mesh`] at the end.
pub struct Solid(Manifold);

impl Solid {
    pub fn empty() -> Solid {
        Solid(Manifold::empty())
    }

    /// An axis-aligned box between two corners.
    pub fn cuboid(lo: [f64; 3], hi: [f64; 3]) -> Solid {
        Solid(Manifold::cube(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]).translate(lo[0], lo[1], lo[2]))
    }

    /// A polygon (counter-clockwise, in the xy plane) extruded from z0 to z1. With
    /// `scale_top` < 1 the top is shrunk about the origin: a tapered (drafted) prism.
    pub fn prism(poly: &[[f64; 2]], z0: f64, z1: f64, scale_top: f64) -> Solid {
        let flat: Vec<f64> = poly.iter().flat_map(|p| [p[0], p[1]]).collect();
        Solid(Manifold::extrude(&[&flat], z1 - z0, 0, 0.0, scale_top, scale_top).translate(0.0, 0.0, z0))
    }

    /// A profile in the (r, z) half plane (counter-clockwise, r ≥ 0) revolved about
    /// the z axis from angle 0 through `degrees`, with `segments` per full turn.
    pub fn revolve(profile: &[[f64; 2]], segments: u32, degrees: f64) -> Solid {
        let flat: Vec<f64> = profile.iter().flat_map(|p| [p[0], p[1]]).collect();
        Solid(Manifold::revolve(&[&flat], segments, degrees))
    }

    /// A frustum along z from z0 to z1 about (x, y).
    pub fn cylinder(x: f64, y: f64, r0: f64, r1: f64, z0: f64, z1: f64, segments: u32) -> Solid {
        Solid(Manifold::cylinder(r0, r1, z1 - z0, segments).translate(x, y, z0))
    }

    pub fn union(&self, o: &Solid) -> Solid {
        Solid(self.0.union(&o.0))
    }

    pub fn difference(&self, o: &Solid) -> Solid {
        Solid(self.0.difference(&o.0))
    }

    pub fn intersection(&self, o: &Solid) -> Solid {
        Solid(self.0.intersection(&o.0))
    }

    /// The union of many solids, combined pairwise as a balanced tree so that the cost
    /// grows as n·log n rather than n².
    pub fn union_all(mut parts: Vec<Solid>) -> Solid {
        if parts.is_empty() {
            return Solid::empty();
        }
        while parts.len() > 1 {
            let mut next = Vec::with_capacity(parts.len().div_ceil(2));
            let mut it = parts.into_iter();
            while let Some(a) = it.next() {
                next.push(match it.next() {
                    Some(b) => a.union(&b),
                    None => a,
                });
            }
            parts = next;
        }
        parts.pop().unwrap_or_else(Solid::empty)
    }

    pub fn translate(&self, x: f64, y: f64, z: f64) -> Solid {
        Solid(self.0.translate(x, y, z))
    }

    /// Rotates about x, then y, then z, by the given degrees.
    pub fn rotate(&self, x: f64, y: f64, z: f64) -> Solid {
        Solid(self.0.rotate(x, y, z))
    }

    pub fn mirror_y(&self) -> Solid {
        Solid(self.0.scale(1.0, -1.0, 1.0))
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// The triangle mesh of the solid.
    pub fn mesh(&self) -> Mesh {
        let m = self.0.to_mesh();
        let np = m.num_props().max(3) as usize;
        let v = m.vertices();
        let vertices = v.chunks(np).map(|c| [c[0] as f64, c[1] as f64, c[2] as f64]).collect();
        let triangles = m.indices().chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        Mesh { vertices, triangles }
    }

    pub fn volume(&self) -> f64 {
        self.mesh().volume()
    }
}
