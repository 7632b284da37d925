//! Benchmark of the mesh stage (run by bench/meshes.sh, not a test): wall time and
//! triangles per second of building every part of snake6, spiral6 and arm2, and of the
//! snakeskin alone, side by side with the same skin (same scales, same count) written
//! as an OpenSCAD script and rendered by `openscad`, which is what a user would
//! otherwise script.
//!
//! Usage: cargo run --release --example mesh_bench [-- OUT_DIR]

use snakec_core::design::Body;
use snakec_emit::meshes;
use snakec_geometry::prelude::*;
use snakec_geometry::scales::SkinGeometry;
use snakec_geometry::stl;
use std::process::Command;
use std::time::Instant;

fn instance(design: &str) -> snakec_core::model::Instance {
    let path = format!("designs/{design}.toml");
    let mut sources = snakec_core::diag::Sources::default();
    let file = sources.add(path.clone(), std::fs::read_to_string(&path).expect("read design"));
    snakec_core::check(&sources, file, &[]).0.expect("design checks")
}

/// Median wall time of `f` over `n` runs, seconds, and its last result.
fn time<T>(n: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut ts = Vec::new();
    let mut last = None;
    for _ in 0..n {
        let t = Instant::now();
        last = Some(f());
        ts.push(t.elapsed().as_secs_f64());
    }
    ts.sort_by(f64::total_cmp);
    (ts[n / 2], last.unwrap())
}

/// The same skin as an OpenSCAD script: identical planform, tilt, anchors and
/// placements, the base cut by the scales.
fn scad(s: &SkinGeometry, part: &str) -> String {
    let poly: Vec<String> = s.planform().iter().map(|p| format!("[{:.6},{:.6}]", p[0], p[1])).collect();
    let (t, tb, l, w) = (s.thickness, s.base, s.l, s.w);
    let mut out = format!(
        "$fn = 32;\nmodule scale() {{\n  translate([0,0,{z}]) rotate([0,{a},0]) linear_extrude({t}) polygon([{poly}]);\n  translate([0,{sy0},{sz0}]) cube([{sx},{sw},{sh}]);\n  translate([{fx0},{fy0},{fz0}]) cube([{fx},{fw},{fh}]);\n}}\nmodule scales() {{\n",
        z = tb - t / 2.0,
        a = -s.alpha.to_degrees(),
        poly = poly.join(","),
        sy0 = -0.15 * w,
        sz0 = 0.5 * tb,
        sx = 0.2 * l,
        sw = 0.3 * w,
        sh = tb + t / 2.0 - 0.5 * tb,
        fx0 = -0.1 * l,
        fy0 = -0.35 * w,
        fz0 = 0.25 * tb,
        fx = 0.4 * l,
        fw = 0.7 * w,
        fh = 0.35 * tb,
    );
    for p in s.placements() {
        out.push_str(&format!("  translate([{:.6},{:.6},0]) rotate([0,0,{}]) scale();\n", p.x, p.y, p.angle));
    }
    out.push_str("}\n");
    match part {
        "scales" => out.push_str("scales();\n"),
        _ => out.push_str(&format!(
            "difference() {{ translate([0,{:.6},0]) cube([{:.6},{:.6},{:.6}]); scales(); }}\n",
            -s.width / 2.0,
            s.length,
            s.width,
            tb
        )),
    }
    out
}

fn stl_triangles(path: &str) -> usize {
    let Ok(text) = std::fs::read(path) else { return 0 };
    if text.starts_with(b"solid") {
        String::from_utf8_lossy(&text).matches("endfacet").count()
    } else if text.len() > 84 {
        u32::from_le_bytes([text[80], text[81], text[82], text[83]]) as usize
    } else {
        0
    }
}

fn main() {
    let out = std::env::args().nth(1).unwrap_or_else(|| "target/bench-meshes".into());
    std::fs::create_dir_all(&out).expect("create output folder");
    println!("mesh stage (median of 5 runs; parts meshed, then meshed again with STL bytes, summaries and drawings):");
    for d in ["snake6", "spiral6", "arm2"] {
        let inst = instance(d);
        let (t_mesh, all) = time(5, || meshes::parts(&inst));
        let parts = &all.printed;
        let tris: usize = parts.iter().map(|p| p.mesh.triangles.len()).sum();
        let (t_emit, arts) = time(5, || {
            let mut v = Vec::new();
            meshes::emit(&inst, &meshes::parts(&inst), &mut v);
            v
        });
        println!(
            "  {d:8} {:2} parts {tris:6} triangles: meshing {:7.1} ms ({:8.0} triangles/s); with STL+summaries+drawings {:7.1} ms, {} files",
            parts.len(),
            t_mesh * 1e3,
            tris as f64 / t_mesh,
            t_emit * 1e3,
            arts.len()
        );
    }
    // The whole pipeline, as `snakec build` runs it minus the file writes.
    for d in ["snake6", "spiral6", "arm2"] {
        let path = format!("designs/{d}.toml");
        let text = std::fs::read_to_string(&path).expect("read design");
        let (t, n) = time(5, || {
            let mut sources = snakec_core::diag::Sources::default();
            let file = sources.add(path.clone(), text.clone());
            snakec_emit::compile(&sources, file, &[]).0.map(|a| a.len()).unwrap_or(0)
        });
        println!("  {d:8} whole compile (all artifacts): {:7.1} ms, {n} artifacts", t * 1e3);
    }
    // The skin alone, against OpenSCAD.
    let inst = instance("snake6");
    let (Body::Planar(p), Some(skin)) = (&inst.design.body, &inst.design.skin) else { return };
    let s = SkinGeometry::from_design(p, skin);
    let n = s.placements().len();
    let (t_ours, tris) = time(5, || {
        let scales = s.scales();
        let base = s.base(&scales);
        let (a, b) = (scales.mesh(), base.mesh());
        let bytes = stl::to_stl(&a).len() + stl::to_stl(&b).len();
        std::hint::black_box(bytes);
        a.triangles.len() + b.triangles.len()
    });
    println!("skin with {n} scales:");
    println!("  snakec   {:9.3} s  {tris:7} triangles  {:10.0} triangles/s", t_ours, tris as f64 / t_ours);
    let mut t_scad = 0.0;
    let mut scad_tris = 0;
    for part in ["scales", "base"] {
        let src = format!("{out}/skin-{part}.scad");
        let dst = format!("{out}/skin-{part}-openscad.stl");
        std::fs::write(&src, scad(&s, part)).expect("write scad");
        let t = Instant::now();
        let st = Command::new("openscad").args(["-o", &dst, &src]).output();
        let dt = t.elapsed().as_secs_f64();
        match st {
            Ok(o) if o.status.success() => {
                t_scad += dt;
                scad_tris += stl_triangles(&dst);
                println!("  openscad {part:6}: {dt:8.3} s, {} triangles", stl_triangles(&dst));
            }
            Ok(o) => println!(
                "  openscad {part} failed: {}",
                String::from_utf8_lossy(&o.stderr).lines().last().unwrap_or("")
            ),
            Err(e) => println!("  openscad not runnable: {e}"),
        }
    }
    if t_scad > 0.0 {
        println!(
            "  openscad {:9.3} s  {scad_tris:7} triangles  {:10.0} triangles/s",
            t_scad,
            scad_tris as f64 / t_scad
        );
        println!("  ratio (openscad wall time / snakec wall time): {:.0}x", t_scad / t_ours);
    }
}
