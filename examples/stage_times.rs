//! Times the build's stages per example design (median of 5 runs): check (parse,
//! validate, instantiate), meshing the parts, the STLs and drawings, robot.glb,
//! report.html, and the whole emit stage, so that the glTF and report stages can be
//! compared with the rest. Run: cargo run --release --example stage_times
use snakec_emit::{gltf, meshes, report};
use std::time::Instant;

fn median<T>(runs: usize, f: &mut dyn FnMut() -> T) -> f64 {
    let mut t: Vec<f64> = (0..runs)
        .map(|_| {
            let t0 = Instant::now();
            std::hint::black_box(f());
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[runs / 2]
}

fn main() {
    println!(
        "{:8} {:>8} {:>8} {:>10} {:>8} {:>8} {:>10}   (ms, median of 5)",
        "design", "check", "mesh", "stl+draw", "glb", "report", "emit all"
    );
    for d in ["snake6", "spiral6", "arm2", "hu2009", "nav2023"] {
        let path = format!("designs/{d}.toml");
        let text = std::fs::read_to_string(&path).expect("read design");
        let mut sources = snakec_core::diag::Sources::default();
        let file = sources.add(path.clone(), text.clone());
        let check = median(5, &mut || snakec_core::check(&sources, file, &[]).0.expect("checks"));
        let inst = snakec_core::check(&sources, file, &[]).0.expect("checks");
        let mesh = median(5, &mut || meshes::parts(&inst));
        let parts = meshes::parts(&inst);
        let stl = median(5, &mut || meshes::emit(&inst, &parts, &mut Vec::new()));
        let glb = median(5, &mut || gltf::emit(&inst, &parts, &mut Vec::new()));
        let all = snakec_emit::emit_all(&inst, &text);
        let html = median(5, &mut || report::html(&inst, &parts, &all));
        let total = median(5, &mut || snakec_emit::emit_all(&inst, &text));
        println!("{d:8} {check:8.1} {mesh:8.1} {stl:10.1} {glb:8.1} {html:8.1} {total:10.1}");
    }
}
