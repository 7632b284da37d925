//! Times each part builder of a design (a profiling aid for the mesh stage).
use snakec_core::design::Body;
use snakec_geometry::bellows::ModuleGeometry;
use snakec_geometry::molds::ChamberGeometry;
use snakec_geometry::prelude::*;
use snakec_geometry::scales::SkinGeometry;
use std::time::Instant;

fn main() {
    let d = std::env::args().nth(1).unwrap_or_else(|| "snake6".into());
    let path = format!("designs/{d}.toml");
    let mut sources = snakec_core::diag::Sources::default();
    let file = sources.add(path.clone(), std::fs::read_to_string(&path).expect("read"));
    let inst = snakec_core::check(&sources, file, &[]).0.expect("checks");
    let t = |name: &str, f: &dyn Fn() -> usize| {
        let t0 = Instant::now();
        let n = f();
        println!("{name:24} {:8.1} ms {n} triangles", t0.elapsed().as_secs_f64() * 1e3);
    };
    match &inst.design.body {
        Body::Planar(p) => {
            let g = ModuleGeometry::from_design(p);
            t("module body", &|| g.body(&[3, 2, 1, 4]).mesh().triangles.len());
            let s = SkinGeometry::from_design(p, inst.design.skin.as_ref().unwrap());
            t("skin scales+base", &|| {
                let sc = s.scales();
                sc.mesh().triangles.len() + s.base(&sc).mesh().triangles.len()
            });
        }
        Body::Spiral(sp) => {
            let g = ChamberGeometry::from_design(sp);
            t("chamber mold", &|| g.chamber_mold().half_a.mesh().triangles.len());
            t("encapsulation mold", &|| g.encapsulation_mold().half_a.mesh().triangles.len());
        }
        Body::Arm(_) => {}
    }
    let snakec_emit::meshes::Parts { printed: parts, .. } = snakec_emit::meshes::parts(&inst);
    let t0 = Instant::now();
    for p in &parts {
        let _ = snakec_emit::part_drawing::svg(&inst.design.name, p);
    }
    println!("drawings                 {:8.1} ms", t0.elapsed().as_secs_f64() * 1e3);
    let t0 = Instant::now();
    for p in &parts {
        let b = snakec_geometry::stl::to_stl(&p.mesh);
        let _ = snakec_geometry::stl::summary(&p.name, &p.mesh, &b);
    }
    println!("stl+summaries            {:8.1} ms", t0.elapsed().as_secs_f64() * 1e3);
}
