//! Binary STL (through `stl_io`) with real unit normals, and the golden summary that
//! sits beside every STL: triangle count, bounds, volume and hash, in fixed format.

use super::Mesh;
use sha2::{Digest, Sha256};
use stl_io::{Normal, Triangle, Vertex};

/// The mesh as binary STL, millimetres. Each facet's normal is its unit normal
/// computed from the f32 corners actually written, so it agrees with the winding.
pub fn to_stl(mesh: &Mesh) -> Vec<u8> {
    let f = |p: [f64; 3]| [p[0] as f32, p[1] as f32, p[2] as f32];
    let tris: Vec<Triangle> = mesh
        .triangles
        .iter()
        .map(|t| {
            let c = t.map(|i| f(mesh.vertices[i as usize]));
            let d = |a: [f32; 3], b: [f32; 3]| [(b[0] - a[0]) as f64, (b[1] - a[1]) as f64, (b[2] - a[2]) as f64];
            let (u, v) = (d(c[0], c[1]), d(c[0], c[2]));
            let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
            let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt().max(f64::MIN_POSITIVE);
            Triangle {
                normal: Normal::new([(n[0] / l) as f32, (n[1] / l) as f32, (n[2] / l) as f32]),
                vertices: c.map(Vertex::new),
            }
        })
        .collect();
    let mut out = Vec::with_capacity(84 + 50 * tris.len());
    // Writing to a Vec cannot fail.
    let _ = stl_io::write_stl(&mut out, tris.iter());
    out
}

/// Reads a binary STL back (for checks), vertices welded by exact position.
pub fn from_stl(bytes: &[u8]) -> Option<(Mesh, Vec<[f32; 3]>)> {
    let mut cur = std::io::Cursor::new(bytes);
    let tris: Vec<Triangle> = stl_io::create_stl_reader(&mut cur).ok()?.collect::<Result<_, _>>().ok()?;
    let mut mesh = Mesh::default();
    let mut normals = Vec::new();
    for t in &tris {
        let base = mesh.vertices.len() as u32;
        for v in &t.vertices {
            mesh.vertices.push([v.0[0] as f64, v.0[1] as f64, v.0[2] as f64]);
        }
        mesh.triangles.push([base, base + 1, base + 2]);
        normals.push(t.normal.0);
    }
    Some((mesh.welded(), normals))
}

fn g(x: f64) -> String {
    // Fixed precision, and no "-0.000".
    let s = format!("{x:.3}");
    if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// The golden summary of one STL.
pub fn summary(path: &str, mesh: &Mesh, stl: &[u8]) -> String {
    let (lo, hi) = mesh.bbox();
    let rep = mesh.check();
    let hash: String = Sha256::digest(stl).iter().map(|b| format!("{b:02x}")).collect();
    format!(
        "file: {path}\nunits: mm\ntriangles: {}\nparts: {}\nbbox_min: {} {} {}\nbbox_max: {} {} {}\nvolume_mm3: {}\narea_mm2: {}\nsha256: {hash}\n",
        rep.triangles,
        rep.parts,
        g(lo[0]),
        g(lo[1]),
        g(lo[2]),
        g(hi[0]),
        g(hi[1]),
        g(hi[2]),
        g(rep.volume),
        g(mesh.area()),
    )
}
