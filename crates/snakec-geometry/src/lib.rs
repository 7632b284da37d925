//! Meshes: the printable and castable parts of a robot as watertight triangle meshes,
//! built from the part dimensions of `snakec_core::dims`.
//!
//! Pure code, no files: [`booleans`] wraps the Manifold kernel (robust mesh booleans),
//! [`primitives`] builds prisms on it, [`bellows`] the planar module bodies, [`scales`]
//! the snakeskin, [`molds`] the spiral and arm casting molds and endcaps, and [`stl`]
//! turns a [`Mesh`] into binary STL and its golden summary. Geometry is in millimetres, the unit slicers assume for STL; the
//! design (SI) is converted at the entry of each builder.

pub mod bellows;
pub mod booleans;
pub mod molds;
pub mod primitives;
pub mod scales;
pub mod stl;

/// The traits that add solids to the core's part dimensions.
pub mod prelude {
    pub use crate::bellows::ModuleSolids;
    pub use crate::molds::{ArmSolids, ChamberSolids};
    pub use crate::scales::SkinSolids;
}

use std::collections::HashMap;

pub use snakec_core::dims::MIN_WALL_MM;

/// An indexed triangle mesh, counter-clockwise seen from outside, in millimetres.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

/// What the Rust-side mesh check found.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshReport {
    pub triangles: usize,
    /// Edges used by only one triangle (holes).
    pub boundary_edges: usize,
    /// Edges used by more than two triangles.
    pub nonmanifold_edges: usize,
    /// Edges traversed twice in the same direction (inconsistent winding).
    pub misoriented_edges: usize,
    /// Triangles with (numerically) zero area.
    pub degenerate: usize,
    pub volume: f64,
    /// Connected parts (triangles sharing edges).
    pub parts: usize,
}

impl MeshReport {
    /// Watertight, manifold, consistently wound, outward (positive volume), no slivers.
    pub fn is_sound(&self) -> bool {
        self.triangles > 0
            && self.boundary_edges == 0
            && self.nonmanifold_edges == 0
            && self.misoriented_edges == 0
            && self.degenerate == 0
            && self.volume > 0.0
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl Mesh {
    pub fn corners(&self, t: usize) -> [[f64; 3]; 3] {
        let [a, b, c] = self.triangles[t];
        [self.vertices[a as usize], self.vertices[b as usize], self.vertices[c as usize]]
    }

    /// Twice the area vector of a triangle (right-hand rule).
    pub fn area_vector(&self, t: usize) -> [f64; 3] {
        let [a, b, c] = self.corners(t);
        cross(sub(b, a), sub(c, a))
    }

    /// Unit normal of a triangle, or zero for a degenerate one.
    pub fn normal(&self, t: usize) -> [f64; 3] {
        let n = self.area_vector(t);
        let l = dot(n, n).sqrt();
        if l > 0.0 {
            [n[0] / l, n[1] / l, n[2] / l]
        } else {
            [0.0; 3]
        }
    }

    /// Signed volume by the divergence theorem, mm³ (positive when wound outward).
    pub fn volume(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| {
                let [a, b, c] = self.corners(t);
                dot(a, cross(b, c))
            })
            .sum::<f64>()
            / 6.0
    }

    pub fn area(&self) -> f64 {
        (0..self.triangles.len()).map(|t| dot(self.area_vector(t), self.area_vector(t)).sqrt() / 2.0).sum()
    }

    /// Axis-aligned bounds, (min, max).
    pub fn bbox(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for v in &self.vertices {
            for i in 0..3 {
                lo[i] = lo[i].min(v[i]);
                hi[i] = hi[i].max(v[i]);
            }
        }
        (lo, hi)
    }

    /// Merges vertices with identical coordinates, as an STL reader must.
    pub fn welded(&self) -> Mesh {
        let mut index: HashMap<[u64; 3], u32> = HashMap::new();
        let mut vertices = Vec::new();
        let remap: Vec<u32> = self
            .vertices
            .iter()
            .map(|v| {
                let key = [v[0].to_bits(), v[1].to_bits(), v[2].to_bits()];
                *index.entry(key).or_insert_with(|| {
                    vertices.push(*v);
                    (vertices.len() - 1) as u32
                })
            })
            .collect();
        let triangles = self.triangles.iter().map(|t| t.map(|i| remap[i as usize])).collect();
        Mesh { vertices, triangles }
    }

    /// The connected parts (triangles sharing an edge), each as its own mesh, in
    /// order of their first triangle.
    pub fn components(&self) -> Vec<Mesh> {
        let m = self.welded();
        let mut edges: HashMap<(u32, u32), usize> = HashMap::new();
        let mut parent: Vec<usize> = (0..m.triangles.len()).collect();
        fn find(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        for (t, tri) in m.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                if let Some(&u) = edges.get(&(a.min(b), a.max(b))) {
                    let (x, y) = (find(&mut parent, u), find(&mut parent, t));
                    if x != y {
                        parent[y] = x;
                    }
                } else {
                    edges.insert((a.min(b), a.max(b)), t);
                }
            }
        }
        let mut order: Vec<usize> = Vec::new();
        let mut groups: HashMap<usize, Vec<[u32; 3]>> = HashMap::new();
        for t in 0..m.triangles.len() {
            let r = find(&mut parent, t);
            if !groups.contains_key(&r) {
                order.push(r);
            }
            groups.entry(r).or_default().push(m.triangles[t]);
        }
        order
            .into_iter()
            .map(|r| Mesh { vertices: m.vertices.clone(), triangles: groups.remove(&r).unwrap_or_default() })
            .collect()
    }

    /// Mean of the vertices that triangles use.
    pub fn centroid(&self) -> [f64; 3] {
        let mut used: Vec<u32> = self.triangles.iter().flatten().copied().collect();
        used.sort_unstable();
        used.dedup();
        let mut c = [0.0; 3];
        for &i in &used {
            for (ck, vk) in c.iter_mut().zip(self.vertices[i as usize]) {
                *ck += vk;
            }
        }
        c.map(|x| x / used.len().max(1) as f64)
    }

    /// Edge manifoldness, winding, slivers, volume and part count.
    pub fn check(&self) -> MeshReport {
        let m = self.welded();
        // Directed edge -> number of uses; undirected edge -> triangles.
        let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
        let mut undirected: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
        let mut degenerate = 0;
        let scale = {
            let (lo, hi) = m.bbox();
            (0..3).map(|i| hi[i] - lo[i]).fold(0.0, f64::max).max(1e-9)
        };
        for (t, tri) in m.triangles.iter().enumerate() {
            let n = m.area_vector(t);
            // Zero area at f32 precision relative to the part's size.
            if dot(n, n).sqrt() <= 1e-12 * scale * scale || tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
                degenerate += 1;
            }
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                *directed.entry((a, b)).or_default() += 1;
                undirected.entry((a.min(b), a.max(b))).or_default().push(t);
            }
        }
        let mut boundary = 0;
        let mut nonmanifold = 0;
        let mut misoriented = 0;
        for (&(a, b), ts) in &undirected {
            match ts.len() {
                1 => boundary += 1,
                2 => {
                    if directed.get(&(a, b)).copied().unwrap_or(0) != 1 {
                        misoriented += 1;
                    }
                }
                _ => nonmanifold += 1,
            }
        }
        // Parts: union-find over triangles sharing an edge.
        let mut parent: Vec<usize> = (0..m.triangles.len()).collect();
        fn find(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        for ts in undirected.values() {
            for w in ts.windows(2) {
                let (x, y) = (find(&mut parent, w[0]), find(&mut parent, w[1]));
                if x != y {
                    parent[x] = y;
                }
            }
        }
        let parts = (0..parent.len()).filter(|&i| find(&mut parent, i) == i).count();
        MeshReport {
            triangles: m.triangles.len(),
            boundary_edges: boundary,
            nonmanifold_edges: nonmanifold,
            misoriented_edges: misoriented,
            degenerate,
            volume: m.volume(),
            parts,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::booleans::Solid;

    #[test]
    fn the_check_passes_a_box_and_catches_each_defect() {
        let good = Solid::cuboid([0.0; 3], [1.0, 2.0, 3.0]).mesh();
        let rep = good.check();
        assert!(rep.is_sound(), "{rep:?}");
        assert!((rep.volume - 6.0).abs() < 1e-9 && rep.parts == 1);

        let mut flipped = good.clone();
        flipped.triangles[0].swap(1, 2);
        assert!(flipped.check().misoriented_edges > 0 && !flipped.check().is_sound());

        let mut holed = good.clone();
        holed.triangles.pop();
        assert!(holed.check().boundary_edges > 0 && !holed.check().is_sound());

        let mut inside_out = good.clone();
        for t in &mut inside_out.triangles {
            t.swap(1, 2);
        }
        assert!(inside_out.check().volume < 0.0 && !inside_out.check().is_sound());

        let mut sliver = good.clone();
        let v = sliver.vertices.len() as u32;
        sliver.vertices.push([0.5, 0.0, 0.0]);
        sliver.triangles.push([0, v, 0]);
        assert!(sliver.check().degenerate > 0);

        let two =
            Solid::union_all(vec![Solid::cuboid([0.0; 3], [1.0; 3]), Solid::cuboid([2.0, 0.0, 0.0], [3.0, 1.0, 1.0])])
                .mesh();
        assert_eq!(two.check().parts, 2);
        assert_eq!(two.components().len(), 2);
    }
}
