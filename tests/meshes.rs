//! The meshes of the example designs: sound STLs (checked here in Rust and by trimesh,
//! manifold3d and admesh), windows where the air-path map says (parry3d ray casts),
//! molds whose cavities match their parts' closed-form volumes, scales counted and
//! spaced as designed, printability diagnostics, and deterministic output.

mod common;

use common::{build, root, snakec, validator_python};
use parry3d::math::Vector;
use parry3d::query::{Ray, RayCast};
use parry3d::shape::TriMesh;
use snakec_core::design::{Body, Side};
use snakec_core::model::airpath::AirPathMap;
use snakec_core::model::Instance;
use snakec_geometry::bellows::ModuleGeometry;
use snakec_geometry::booleans::Solid;
use snakec_geometry::molds::{ArmGeometry, ChamberGeometry};
use snakec_geometry::prelude::*;
use snakec_geometry::stl::from_stl;
use snakec_geometry::Mesh;
use std::path::{Path, PathBuf};
use std::process::Command;

fn instance(design: &str) -> Instance {
    instance_with(design, &[])
}

/// A design with `--set` overrides applied, checked in process.
fn instance_with(design: &str, sets: &[&str]) -> Instance {
    let path = root().join("designs").join(format!("{design}.toml"));
    let mut sources = snakec_core::diag::Sources::default();
    let file = sources.add(path.display().to_string(), std::fs::read_to_string(&path).unwrap());
    let overrides: Vec<_> = sets.iter().map(|s| sources.add("--set", *s)).collect();
    let (inst, diags) = snakec_core::check(&sources, file, &overrides);
    inst.unwrap_or_else(|| panic!("{design} {sets:?} does not check: {diags:?}"))
}

fn stls(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir.join("meshes")) else { return Vec::new() };
    let mut v: Vec<PathBuf> =
        entries.map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|e| e == "stl")).collect();
    v.sort();
    v
}

fn read(p: &Path) -> (Mesh, Vec<[f32; 3]>) {
    from_stl(&std::fs::read(p).unwrap()).unwrap_or_else(|| panic!("{} is not a binary STL", p.display()))
}

fn builds() -> Vec<(&'static str, PathBuf)> {
    ["snake6", "spiral6", "arm2"]
        .into_iter()
        .map(|d| (d, build(&root().join(format!("designs/{d}.toml")), &format!("meshes-{d}"))))
        .collect()
}

/// How many bodies each part must have: one, except the skin's separate scales.
fn expected_parts(dir: &Path, stl: &Path) -> usize {
    if stl.file_name().unwrap() == "skin-scales.stl" {
        let parts: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("meshes/parts.json")).unwrap()).unwrap();
        parts["scales"].as_u64().unwrap() as usize
    } else {
        1
    }
}

#[test]
fn every_stl_is_sound_by_the_rust_check() {
    for (design, dir) in builds() {
        let files = stls(&dir);
        assert!(files.len() >= 6, "{design}: only {} STLs", files.len());
        for f in files {
            let name = f.file_name().unwrap().to_string_lossy().to_string();
            assert!(
                ["module", "skin", "scale", "mold", "endcap"].iter().any(|w| name.contains(w)),
                "{name} does not say what it is"
            );
            let (mesh, normals) = read(&f);
            let rep = mesh.check();
            assert!(rep.is_sound(), "{design}/{name}: {rep:?}");
            assert_eq!(rep.parts, expected_parts(&dir, &f), "{design}/{name}: wrong number of bodies");
            // Stored normals are unit and agree with the winding.
            for (t, n) in normals.iter().enumerate() {
                let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                assert!((len - 1.0).abs() < 1e-5, "{name}: normal {t} has length {len}");
                let w = mesh.normal(t);
                let c = n[0] as f64 * w[0] + n[1] as f64 * w[1] + n[2] as f64 * w[2];
                assert!(c > 0.999, "{name}: normal {t} disagrees with the winding ({c})");
            }
            // The golden summary beside it describes this very file.
            let txt = std::fs::read_to_string(f.with_extension("txt")).unwrap();
            let bytes = std::fs::read(&f).unwrap();
            let sha = snakec_emit::manifest::sha256_hex(&bytes);
            assert!(txt.contains(&format!("triangles: {}\n", normals.len())), "{name}: summary triangle count");
            assert!(txt.contains(&sha), "{name}: summary hash");
            assert!(
                dir.join("plots").join(format!("{}.svg", name.trim_end_matches(".stl"))).is_file(),
                "{name}: no drawing"
            );
        }
    }
}

#[test]
fn external_validators_accept_every_stl() {
    let Some(py) = validator_python() else { return };
    if !common::have_cmd("admesh") {
        return;
    }
    for (design, dir) in builds() {
        let files = stls(&dir);
        let out = Command::new(&py)
            .arg(root().join("tests/validators/check_stl.py"))
            .args(&files)
            .output()
            .expect("run check_stl.py");
        assert!(out.status.success(), "check_stl.py failed: {}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8_lossy(&out.stdout);
        let lines: Vec<serde_json::Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
        assert_eq!(lines.len(), files.len());
        for (r, f) in lines.iter().zip(&files) {
            let name = format!("{design}/{}", f.file_name().unwrap().to_string_lossy());
            assert_eq!(r["size_ok"], true, "{name}: {r}");
            assert_eq!(r["watertight"], true, "{name}: trimesh says not watertight");
            assert_eq!(r["winding_consistent"], true, "{name}: trimesh says winding inconsistent");
            assert!(r["volume"].as_f64().unwrap() > 0.0, "{name}: trimesh volume {}", r["volume"]);
            assert_eq!(r["manifold3d_status"], "NoError", "{name}: manifold3d {}", r["manifold3d_status"]);
            assert!(r["manifold3d_volume"].as_f64().unwrap() > 0.0, "{name}: manifold3d volume");
            assert!(r["normals_agree_min_cos"].as_f64().unwrap() > 0.999, "{name}: stored normals vs winding");
            assert!(r["normals_unit_max_err"].as_f64().unwrap() < 1e-5, "{name}: normals not unit");
            assert_eq!(r["admesh"]["repaired"], false, "{name}: admesh had to repair: {}", r["admesh"]);
            let parts = expected_parts(&dir, f);
            assert_eq!(r["bodies"].as_u64().unwrap() as usize, parts, "{name}: trimesh bodies");
            assert_eq!(r["admesh"]["parts"].as_u64().unwrap() as usize, parts, "{name}: admesh parts");
        }
    }
}

fn trimesh_of(mesh: &Mesh) -> TriMesh {
    let v = mesh.vertices.iter().map(|p| Vector::new(p[0] as f32, p[1] as f32, p[2] as f32)).collect();
    TriMesh::new(v, mesh.triangles.clone()).expect("parry trimesh")
}

/// Probes every module body of a design: each path's channel runs the whole length,
/// and opens (a ray from the channel axis goes through the spine wall into the
/// chamber) exactly into the chamber that the air-path map's routing gives it.
fn probe_windows(inst: &Instance) {
    let Body::Planar(p) = &inst.design.body else { panic!() };
    let Some(AirPathMap::Planar(map)) = &inst.airpaths else { panic!("no map") };
    let g = ModuleGeometry::from_design(p);
    let snakec_emit::meshes::Parts { printed: parts, .. } = snakec_emit::meshes::parts(inst);
    let ls = g.length / g.segments as f64;
    assert_eq!(parts.iter().filter(|q| q.name.starts_with("module-")).count(), map.routing.len().min(p.modules));
    for (k, row) in map.routing.iter().enumerate().take(p.modules) {
        let name = snakec_emit::airpaths_json::ordinal(k + 1);
        let part = parts.iter().find(|q| q.name == format!("module-{name}")).expect("module part");
        // Through the STL bytes, as a user's tool would read it.
        let (mesh, _) = from_stl(&snakec_geometry::stl::to_stl(&part.mesh)).unwrap();
        let tm = trimesh_of(&mesh);
        for (path, &z) in g.channel_z.iter().enumerate() {
            let along = Ray::new(Vector::new((-g.boss_length - 5.0) as f32, 0.0, z as f32), Vector::new(1.0, 0.0, 0.0));
            assert!(tm.cast_local_ray(&along, 1000.0, false).is_none(), "{name}: channel {} is blocked", path + 1);
            for (c, pos) in p.layout.iter().enumerate() {
                let x = (pos.segment as f64 + 0.5) * ls;
                let dy = if pos.side == Side::Left { 1.0 } else { -1.0 };
                let ray = Ray::new(Vector::new(x as f32, 0.0, z as f32), Vector::new(0.0, dy, 0.0));
                let t = tm.cast_local_ray(&ray, 100.0, false).expect("a ray from inside a channel hits a wall") as f64;
                if row[c] == path + 1 {
                    // Through the window, across the chamber, to its outer wall.
                    assert!(
                        t > g.spine + 1.0,
                        "{name}: no window from path {} into chamber {} (hit at {t:.2} mm)",
                        path + 1,
                        c + 1
                    );
                } else {
                    assert!(t < g.spine, "{name}: path {} opens into chamber {} (hit at {t:.2} mm)", path + 1, c + 1);
                }
            }
        }
    }
}

#[test]
fn windows_are_where_the_air_path_map_says() {
    // Table 2.1 as written in snake6.
    probe_windows(&instance("snake6"));
    // Three segments per module, six paths, a synthesized table.
    probe_windows(&instance_with(
        "snake6",
        &[
            r#"planar.layout=["left-1","left-2","left-3","right-1","right-2","right-3"]"#,
            "planar.paths=6",
            r#"planar.routing="auto""#,
            r#"planar.module_height="30 mm""#,
            "planar.modules=7",
            "firmware.valve_pins=[2,3,5,6,7,8]",
            r#"firmware.sensor_pins=["A0","A1","A2","A3","A4","A5"]"#,
            r#"firmware.loop_rate="100 Hz""#,
        ],
    ));
}

#[test]
fn every_scale_shape_and_arrangement_meshes_soundly() {
    for shape in ["triangular", "circular", "trapezoidal"] {
        for arr in ["RA", "CA", "OA"] {
            let sets = [format!("skin.shape=\"{shape}\""), format!("skin.arrangement=\"{arr}\"")];
            let inst = instance_with("snake6", &[sets[0].as_str(), sets[1].as_str()]);
            let snakec_emit::meshes::Parts { printed: parts, scales, .. } = snakec_emit::meshes::parts(&inst);
            let n = scales.unwrap();
            assert!(n >= 100, "{shape} {arr}: only {n} scales");
            for q in parts.iter().filter(|q| q.name.starts_with("skin-")) {
                let rep = q.mesh.check();
                assert!(rep.is_sound(), "{shape} {arr} {}: {rep:?}", q.name);
                let want = if q.name == "skin-scales" { n } else { 1 };
                assert_eq!(rep.parts, want, "{shape} {arr} {}: bodies", q.name);
            }
        }
    }
}

#[test]
fn modules_print_without_unsupported_spans_but_the_chamber_ceilings() {
    let inst = instance("snake6");
    let Body::Planar(p) = &inst.design.body else { panic!() };
    let g = ModuleGeometry::from_design(p);
    let dir = build(&root().join("designs/snake6.toml"), "meshes-overhang");
    let (mesh, _) = read(&dir.join("meshes/module-1st.stl"));
    let ceiling = g.height - g.wall;
    let mut ceiling_area = 0.0;
    for t in 0..mesh.triangles.len() {
        let n = mesh.normal(t);
        // Steeper than 45° from vertical, facing down: needs support or a bridge.
        if n[2] < -0.75 {
            let c = mesh.corners(t);
            let on_bed = c.iter().all(|q| q[2].abs() < 1e-4);
            let on_ceiling = c.iter().all(|q| (q[2] - ceiling).abs() < 1e-4);
            assert!(on_bed || on_ceiling, "overhang at {c:?}");
            if on_ceiling {
                ceiling_area += snakec_geometry::Mesh { vertices: c.to_vec(), triangles: vec![[0, 1, 2]] }.area();
            }
        }
    }
    // The bridges are the chamber ceilings: no wider than a chamber at its crest.
    assert!(ceiling_area > 0.0);
    let widest = p.module_width * 1e3 / 2.0 - g.spine;
    assert!(ceiling_area < 4.0 * widest * g.length / 2.0);
}

#[test]
fn spiral_mold_cavities_hold_exactly_the_part() {
    let inst = instance("spiral6");
    let Body::Spiral(s) = &inst.design.body else { panic!() };
    let g = ChamberGeometry::from_design(s);
    // Tolerance: the meshed arcs are chords of 5.6°, which lose 0.16% of a revolved
    // volume (1 - sin Δ/Δ); 0.5% leaves room for that and nothing else.
    let tol = 5e-3;
    let rel = |a: f64, b: f64| (a - b).abs() / b;
    let incomplete = g.incomplete().volume();
    assert!(
        rel(incomplete, g.incomplete_volume()) < tol,
        "part mesh {incomplete} vs closed form {}",
        g.incomplete_volume()
    );

    // The clearance gaps around the keys are closed, so they hold no silicone.
    let m = g.chamber_mold();
    let filled = Solid::union_all(vec![m.half_a, m.half_b, m.core, m.gaps]);
    let void = m.block.difference(&filled).volume() - m.sprues.volume();
    assert!(
        rel(void, g.incomplete_volume()) < tol,
        "chamber mold cavity {void:.1} mm³ vs part {:.1} mm³",
        g.incomplete_volume()
    );

    let m = g.encapsulation_mold();
    let filled = Solid::union_all(vec![m.half_a, m.half_b, m.core, m.gaps, g.incomplete()]);
    let void = m.block.difference(&filled).volume() - m.sprues.volume();
    assert!(rel(void, g.lid_volume()) < tol, "encapsulation cavity {void:.1} mm³ vs lid {:.1} mm³", g.lid_volume());
}

#[test]
fn arm_mold_assembly_encloses_exactly_the_section_body() {
    let inst = instance("arm2");
    let Body::Arm(a) = &inst.design.body else { panic!() };
    let g = ArmGeometry::from_design(a);
    let mut pieces = g.walls();
    pieces.extend(g.rods());
    pieces.push(g.endcap_base());
    pieces.push(g.endcap_tip());
    pieces.push(g.backbone_tube());
    pieces.push(g.sole_plate());
    // Everything inside the walls' outer skin between the endcaps' inner faces.
    let r = g.radius + g.wall / 2.0;
    let region = Solid::cylinder(0.0, 0.0, r, r, 0.0, g.body_length, 64);
    let void = region.difference(&Solid::union_all(pieces)).volume();
    let want = g.body_volume();
    assert!((void - want).abs() / want < 5e-3, "mold cavity {void:.1} mm³ vs body {want:.1} mm³");
    // The pieces do not overlap where they meet: walls against the plate and endcaps.
    let walls = g.walls();
    let ov = walls[0].intersection(&walls[1]).volume() + walls[0].intersection(&g.endcap_base()).volume();
    assert!(ov.abs() < 1e-3, "pieces overlap by {ov} mm³");
}

#[test]
fn scales_are_counted_and_spaced_as_designed() {
    let inst = instance("snake6");
    let Body::Planar(p) = &inst.design.body else { panic!() };
    let skin = inst.design.skin.as_ref().unwrap();
    let dir = build(&root().join("designs/snake6.toml"), "meshes-scales");
    let (mesh, _) = read(&dir.join("meshes/skin-scales.stl"));
    let parts = mesh.components();
    // RA: scales point across the body, so each takes its width w along a row; the
    // rows run the body length L less a base-thickness margin at each end.
    let (l, w, pitch, tb) = (p.length() * 1e3, skin.width * 1e3, skin.pitch * 1e3, skin.base_thickness * 1e3);
    let per_row = ((l - 2.0 * tb - w) / pitch).floor() as usize + 1;
    assert_eq!(parts.len(), skin.rows * per_row);
    let mut rows: Vec<Vec<[f64; 3]>> = vec![Vec::new(); 2];
    for c in &parts {
        let q = c.centroid();
        rows[(q[1] > 0.0) as usize].push(q);
        // Each scale points across the body (RA): longer in y than in x.
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for t in 0..c.triangles.len() {
            for v in c.corners(t) {
                for i in 0..3 {
                    lo[i] = lo[i].min(v[i]);
                    hi[i] = hi[i].max(v[i]);
                }
            }
        }
        assert!(hi[1] - lo[1] > hi[0] - lo[0], "a scale does not point across the body");
        assert!((hi[0] - lo[0] - w).abs() < 1e-3, "scale width along the row {}", hi[0] - lo[0]);
    }
    for r in &mut rows {
        r.sort_by(|a, b| a[0].total_cmp(&b[0]));
        assert_eq!(r.len(), per_row);
        for pair in r.windows(2) {
            assert!((pair[1][0] - pair[0][0] - pitch).abs() < 1e-3, "spacing {}", pair[1][0] - pair[0][0]);
        }
    }
    // Mirrored rows: the same x, opposite y, and the two rows point opposite ways.
    for (a, b) in rows[0].iter().zip(&rows[1]) {
        assert!((a[0] - b[0]).abs() < 1e-3 && (a[1] + b[1]).abs() < 1e-3, "rows not mirrored: {a:?} {b:?}");
    }
}

/// Builds snake6 (or another design) with overrides; returns stderr and the STL names.
fn build_with(design: &str, args: &[&str]) -> (String, Vec<String>) {
    let out = common::scratch("meshes-bad");
    let o =
        snakec().arg("build").arg(format!("designs/{design}.toml")).args(args).arg("-o").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(0), "a printability problem must not stop the build: {err}");
    assert!(out.join("airpaths.json").is_file() || design != "snake6", "the other artifacts are still written");
    let names = stls(&out).iter().map(|p| p.file_name().unwrap().to_string_lossy().to_string()).collect();
    (err, names)
}

#[test]
fn walls_too_thin_to_print_get_a_diagnostic_not_a_mesh() {
    let modules =
        |names: &[String]| names.iter().filter(|n| n.starts_with("module-") || n.starts_with("endcap-head")).count();
    let (e, names) = build_with("snake6", &["--set", "planar.wall_thickness=\"0.6 mm\""]);
    assert!(e.contains("warning[E0027]") && e.contains("the module wall would be 0.60 mm"), "{e}");
    assert!(e.contains("the module bodies will not be meshed"), "{e}");
    assert_eq!(modules(&names), 0, "{names:?}");
    assert!(names.contains(&"skin-base.stl".to_string()), "the skin is still fine: {names:?}");

    let (e, names) = build_with("snake6", &["--set", "skin.pitch=\"4 mm\""]);
    assert!(e.contains("neighbouring scales touch"), "{e}");
    assert!(!names.iter().any(|n| n.starts_with("skin-")) && modules(&names) == 5, "{names:?}");

    let (e, names) = build_with("snake6", &["--set", "planar.module_height=\"12 mm\""]);
    assert!(e.contains("warning[E0027]") && modules(&names) == 0, "{e}");
    // Six channels do not stack in a 20 mm module with printable walls between them.
    let (e, names) = build_with(
        "snake6",
        &[
            "--set",
            r#"planar.layout=["left-1","left-2","left-3","right-1","right-2","right-3"]"#,
            "--set",
            "planar.paths=6",
            "--set",
            r#"planar.routing="auto""#,
            "--set",
            "firmware.valve_pins=[2,3,5,6,7,8]",
            "--set",
            r#"firmware.sensor_pins=["A0","A1","A2","A3","A4","A5"]"#,
            "--set",
            r#"firmware.loop_rate="100 Hz""#,
        ],
    );
    assert!(e.contains("warning[E0027]") && e.contains("stacked air-path sockets") && modules(&names) == 0, "{e}");
    for (design, set) in [("spiral6", "spiral.wall_thickness=\"0.5 mm\""), ("arm2", "arm.cable_offset=\"13 mm\"")] {
        let (e, names) = build_with(design, &["--set", set]);
        assert!(e.contains("warning[E0027]"), "{design}: {e}");
        assert!(names.is_empty(), "{design}: {names:?}");
    }
}

#[test]
fn meshes_are_deterministic() {
    for d in ["snake6", "spiral6", "arm2"] {
        let a = build(&root().join(format!("designs/{d}.toml")), &format!("meshes-det-a-{d}"));
        let b = build(&root().join(format!("designs/{d}.toml")), &format!("meshes-det-b-{d}"));
        for sub in ["meshes", "plots"] {
            let mut names: Vec<_> = std::fs::read_dir(a.join(sub)).unwrap().map(|e| e.unwrap().file_name()).collect();
            names.sort();
            for n in names {
                assert_eq!(
                    std::fs::read(a.join(sub).join(&n)).unwrap(),
                    std::fs::read(b.join(sub).join(&n)).unwrap(),
                    "{d}/{sub}/{n:?}"
                );
            }
        }
    }
}

#[test]
fn manifest_counts_the_parts_of_the_whole_robot() {
    let dir = build(&root().join("designs/spiral6.toml"), "meshes-manifest");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    let cast = m["parts"]["cast"].as_array().unwrap();
    // Six sections of three chambers, each cast once and closed once.
    let chambers = cast.iter().find(|c| c["mold"] == "mold-chamber").unwrap();
    assert_eq!(chambers["count"], 18);
    assert_eq!(m["parts"]["total_printed"], 6);
    let dir = build(&root().join("designs/snake6.toml"), "meshes-manifest6");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    let printed = m["parts"]["printed"].as_array().unwrap();
    // 6 modules of 4 types (1st, 2nd, 3rd, 4th, 1st, 2nd): two each of the first two.
    let count = |f: &str| printed.iter().find(|p| p["file"] == f).unwrap()["count"].as_u64().unwrap();
    assert_eq!((count("meshes/module-1st.stl"), count("meshes/module-3rd.stl")), (2, 1));
}

#[test]
fn spiral_molds_part_on_a_plane_with_keys_and_open_sprues() {
    let inst = instance("spiral6");
    let Body::Spiral(s) = &inst.design.body else { panic!() };
    let g = ChamberGeometry::from_design(s);
    for (name, m) in [("chamber", g.chamber_mold()), ("encapsulation", g.encapsulation_mold())] {
        let (a, b) = (m.half_a.mesh(), m.half_b.mesh());
        let (alo, _) = a.bbox();
        let (_, bhi) = b.bbox();
        // Half B stays on its side of the parting plane y = 0; only half A's keys cross it.
        assert!(bhi[1].abs() < 1e-4, "{name}: half B crosses the parting plane to y = {}", bhi[1]);
        assert!(alo[1] < -1.0, "{name}: half A has no keys standing proud of the parting face");
        // The keys sit in sockets: the halves do not overlap.
        let overlap = m.half_a.intersection(&m.half_b).volume();
        assert!(overlap.abs() < 1e-3, "{name}: halves overlap by {overlap} mm³");
        // The clearance around each key is a closed gap of its own, away from the cavity.
        let gaps = m.gaps.mesh().components().into_iter().filter(|c| c.volume().abs() > 1e-3).count();
        assert_eq!(gaps, 2, "{name}: {gaps} key gaps, want one around each of the two keys");
        // What the silicone fills is one connected space, open at the top of the block
        // through the pour hole and two vents.
        let mut filled = vec![m.half_a, m.half_b, m.core, m.gaps];
        if name == "encapsulation" {
            filled.push(g.incomplete());
        }
        let void = m.block.difference(&Solid::union_all(filled));
        let vm = void.mesh();
        // Booleans of parts that touch on coplanar faces may leave zero-volume sheets;
        // those hold no silicone, so only components with volume count.
        let real: Vec<Mesh> = vm.components().into_iter().filter(|c| c.volume().abs() > 1e-3).collect();
        assert_eq!(real.len(), 1, "{name}: the cavity is not one connected space");
        let (_, top) = m.block.mesh().bbox();
        let (blo, _) = m.block.mesh().bbox();
        let below = Solid::cuboid([blo[0] - 1.0, blo[1] - 1.0, blo[2] - 1.0], [top[0] + 1.0, top[1] + 1.0, -0.01]);
        let leak = void.intersection(&below).volume();
        assert!(leak.abs() < 1e-3, "{name}: {leak} mm³ of cavity below the part");
        let slab =
            Solid::cuboid([blo[0] - 1.0, blo[1] - 1.0, top[2] - 1.0], [top[0] + 1.0, top[1] + 1.0, top[2] + 1.0]);
        let openings = void.intersection(&slab).mesh().components().iter().filter(|c| c.volume().abs() > 1e-3).count();
        // The core print (chamber mold) or port pin (encapsulation) fills its own hole.
        assert_eq!(openings, 3, "{name}: {openings} openings at the top, want a pour hole and two vents");
    }
}

/// Whether `a`, shifted by `d` mm along x or z (in the plane of the joint), still
/// clears `b`.
fn clears_when_shifted(a: &Solid, b: &Solid, d: f64) -> bool {
    [[d, 0.0, 0.0], [-d, 0.0, 0.0], [0.0, 0.0, d], [0.0, 0.0, -d]]
        .iter()
        .all(|t| a.translate(t[0], t[1], t[2]).intersection(b).volume().abs() < 1e-4)
}

#[test]
fn mold_keys_slot_in_with_the_fit_clearance() {
    // A key in a socket wider by c can move by a little under c before it touches, and
    // binds beyond c. The faceted circles put flat sides at cos(π/16) of the radius, so
    // 0.9·c is safely clear.
    for c in [0.2, 0.4] {
        let inst = instance_with("spiral6", &[&format!("spiral.fit_clearance=\"{c} mm\"")]);
        let Body::Spiral(s) = &inst.design.body else { panic!() };
        let m = ChamberGeometry::from_design(s).chamber_mold();
        assert!(clears_when_shifted(&m.half_a, &m.half_b, 0.9 * c), "spiral keys bind within {c} mm");
        assert!(!clears_when_shifted(&m.half_a, &m.half_b, c + 0.05), "spiral keys rattle beyond {c} mm");

        let inst = instance_with("arm2", &[&format!("arm.fit_clearance=\"{c} mm\"")]);
        let Body::Arm(a) = &inst.design.body else { panic!() };
        let g = ArmGeometry::from_design(a);
        // Rods and wall keys in the sole plate, shifted across (x) only: they stand in
        // blind holes, and z is the direction they slot in.
        let plate = g.sole_plate();
        let shift = |s: &Solid, d: f64| {
            [d, -d].iter().all(|&t| s.translate(t, 0.0, 0.0).intersection(&plate).volume().abs() < 1e-4)
        };
        let wall = g.walls().remove(0);
        for (what, piece) in [("rods", Solid::union_all(g.rods())), ("wall key", wall)] {
            assert!(shift(&piece, 0.9 * c), "arm {what} bind in the sole plate within {c} mm");
            assert!(!shift(&piece, c + 0.05), "arm {what} rattle in the sole plate beyond {c} mm");
        }
        // The rods through the endcaps' locating holes.
        let caps = Solid::union_all(vec![g.endcap_base(), g.endcap_tip()]);
        let rods = Solid::union_all(g.rods());
        let through =
            |d: f64| [d, -d].iter().all(|&t| rods.translate(t, 0.0, 0.0).intersection(&caps).volume().abs() < 1e-4);
        assert!(through(0.9 * c) && !through(c + 0.05), "arm rods and endcap holes: clearance is not {c} mm");
    }
}

#[test]
fn endcaps_have_cable_holes_at_offset_d_and_a_backbone_seat() {
    let inst = instance("arm2");
    let Body::Arm(a) = &inst.design.body else { panic!() };
    let dir = build(&root().join("designs/arm2.toml"), "meshes-endcaps");
    let (d, h, rb) = (a.cable_offset * 1e3, a.endcap_thickness * 1e3, a.backbone_diameter * 1e3 / 2.0);
    for cap in ["endcap-base", "endcap-tip"] {
        let (mesh, _) = read(&dir.join(format!("meshes/{cap}.stl")));
        let tm = trimesh_of(&mesh);
        let down = |x: f64, y: f64| {
            let ray = Ray::new(Vector::new(x as f32, y as f32, (h + 20.0) as f32), Vector::new(0.0, 0.0, -1.0));
            tm.cast_local_ray(&ray, 100.0, false).map(|t| h + 20.0 - t as f64)
        };
        // n_c cable holes, evenly spaced on the circle of radius d, go straight through.
        for k in 0..a.cables {
            let ang = std::f64::consts::TAU * k as f64 / a.cables as f64;
            assert_eq!(down(d * ang.cos(), d * ang.sin()), None, "{cap}: no cable hole at angle {k}");
        }
        // Solid plate at the same radius half-way between a cable and a cavity, and
        // just outside the offset circle.
        let q = std::f64::consts::TAU / a.cables as f64 / 8.0;
        let hit = down((d + 3.0) * q.cos(), (d + 3.0) * q.sin()).expect("plate");
        assert!((hit - h).abs() < 1e-3, "{cap}: face at {hit}");
        // The backbone seat: a counterbore of the tube's radius half-way down.
        let seat = down(0.75 * rb, 0.0).expect("seat floor");
        assert!((seat - h / 2.0).abs() < 1e-3, "{cap}: seat floor at {seat} mm, want {}", h / 2.0);
        // Anchors stand above the inner face.
        let (_, hi) = mesh.bbox();
        assert!(hi[2] > h + 1.0, "{cap}: no anchors above the inner face");
    }
}

/// A small deterministic pseudo-random generator, so that the sweep below is the same
/// on every run.
struct Lcg(u64);
impl Lcg {
    fn pick<'a>(&mut self, xs: &[&'a str]) -> &'a str {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        xs[(self.0 >> 33) as usize % xs.len()]
    }
}

/// A field and the values a sweep picks from.
type Choice<'a> = (&'a str, &'a [&'a str]);

/// Over many designs near the examples: a part that cannot be made is reported and
/// left out, and every part that is meshed is sound (and one body where it should be).
#[test]
fn designs_near_the_examples_mesh_soundly_or_leave_parts_out() {
    let mut rng = Lcg(7);
    let (mut built, mut rejected, mut spoiled) = (0, 0, 0);
    let cases: &[(&str, &[Choice])] = &[
        (
            "snake6",
            &[
                ("planar.wall_thickness", &["0.7 mm", "0.9 mm", "1.2 mm", "1.8 mm", "2.5 mm"]),
                ("planar.module_width", &["14 mm", "18 mm", "24 mm", "32 mm"]),
                ("planar.module_height", &["12 mm", "16 mm", "20 mm", "28 mm"]),
                ("planar.bellows", &["1", "3", "5", "8", "14"]),
                ("planar.channel_diameter", &["1 mm", "2 mm", "3 mm"]),
                ("skin.shape", &["\"triangular\"", "\"circular\"", "\"trapezoidal\""]),
                ("skin.arrangement", &["\"RA\"", "\"CA\"", "\"OA\""]),
                ("skin.rows", &["2", "4"]),
                ("skin.pitch", &["5 mm", "6 mm", "8 mm"]),
            ],
        ),
        (
            "spiral6",
            &[
                ("spiral.wall_thickness", &["0.8 mm", "1 mm", "1.5 mm", "2 mm"]),
                ("spiral.bellows", &["1", "3", "6", "10"]),
                ("spiral.chamber_inner_radius", &["3 mm", "3.5 mm", "4.5 mm"]),
                ("spiral.chamber_outer_radius", &["6 mm", "8.5 mm", "9.5 mm"]),
                ("spiral.chamber_span", &["90 deg", "120 deg"]),
                ("spiral.draft", &["0 deg", "1 deg", "5 deg"]),
            ],
        ),
        (
            "arm2",
            &[
                ("arm.cables", &["2", "3", "4"]),
                ("arm.cable_offset", &["7 mm", "10 mm", "12 mm"]),
                ("arm.cavity_diameter", &["3 mm", "5 mm", "7 mm"]),
                ("arm.radius", &["12 mm", "15 mm", "20 mm"]),
                ("arm.endcap_thickness", &["3 mm", "5 mm", "8 mm"]),
            ],
        ),
    ];
    for (design, fields) in cases {
        for _ in 0..30 {
            let sets: Vec<String> = fields
                .iter()
                .map(|(f, vals)| {
                    let v = rng.pick(vals);
                    if v.starts_with('"') || v.parse::<i64>().is_ok() {
                        format!("{f}={v}")
                    } else {
                        format!("{f}=\"{v}\"")
                    }
                })
                .collect();
            let mut sets: Vec<String> = sets;
            if *design == "arm2" {
                // The firmware drives one stepper per cable.
                let n: usize = sets.iter().find(|s| s.starts_with("arm.cables=")).unwrap()[11..].parse().unwrap();
                let pins = |base: usize| (0..2 * n).map(|i| (base + 2 * i).to_string()).collect::<Vec<_>>().join(",");
                sets.push(format!("firmware.step_pins=[{}]", pins(22)));
                sets.push(format!("firmware.dir_pins=[{}]", pins(23)));
            }
            let path = root().join("designs").join(format!("{design}.toml"));
            let mut sources = snakec_core::diag::Sources::default();
            let file = sources.add(path.display().to_string(), std::fs::read_to_string(&path).unwrap());
            let overrides: Vec<_> = sets.iter().map(|s| sources.add("--set", s.clone())).collect();
            let (inst, diags) = snakec_core::check(&sources, file, &overrides);
            let Some(inst) = inst else {
                assert!(snakec_core::diag::has_errors(&diags), "{design} {sets:?}: no instance and no error");
                rejected += 1;
                continue;
            };
            built += 1;
            let problems = snakec_core::dims::printability::problems(&inst.design);
            // Every problem is reported as a warning with its code.
            for p in &problems {
                assert!(
                    diags.iter().any(|d| d.code == p.code && !d.is_error()),
                    "{design} {sets:?}: {} unreported",
                    p.message
                );
            }
            if !problems.is_empty() {
                spoiled += 1;
            }
            let snakec_emit::meshes::Parts { printed: parts, scales, .. } = snakec_emit::meshes::parts(&inst);
            let groups: Vec<_> = problems.iter().map(|p| p.group).collect();
            use snakec_core::dims::printability::Group;
            for q in &parts {
                let g = if q.name.starts_with("skin-") {
                    Group::Skin
                } else if q.name.starts_with("module-") || q.name == "endcap-head" {
                    Group::Modules
                } else if *design == "spiral6" {
                    Group::SpiralMolds
                } else {
                    Group::ArmParts
                };
                assert!(!groups.contains(&g), "{design} {sets:?}: {} meshed despite {problems:?}", q.name);
            }
            for q in &parts {
                let rep = q.mesh.check();
                assert!(rep.is_sound(), "{design} {sets:?} {}: {rep:?}", q.name);
                let want = if q.name == "skin-scales" { scales.unwrap() } else { 1 };
                assert_eq!(rep.parts, want, "{design} {sets:?} {}: bodies", q.name);
            }
            if *design == "snake6" && !groups.contains(&Group::Modules) {
                probe_windows(&inst);
            }
        }
    }
    eprintln!("built {built} ({spoiled} with parts left out), rejected {rejected}");
    // The sweep must exercise every outcome.
    assert!(
        built - spoiled >= 15 && spoiled >= 10 && rejected >= 3,
        "built {built}, spoiled {spoiled}, rejected {rejected}"
    );
}

#[test]
fn the_chamber_core_is_drafted_by_the_design_angle() {
    let inst = instance_with("spiral6", &[r#"spiral.draft="3 deg""#]);
    let Body::Spiral(s) = &inst.design.body else { panic!() };
    let g = ChamberGeometry::from_design(s);
    let core = g.chamber_mold().core;
    // The core print above the chamber is an annular sector whose radial extent
    // narrows by tan(draft) per unit height on both sides.
    let (a, b) = (g.r1, g.r2 - g.fold_depth);
    let theta = (g.span_deg - 2.0 * (g.wall / g.r1).to_degrees()).to_radians();
    let z0 = g.length - g.wall - 0.5;
    let t = 0.2;
    for z in [g.length + 1.0, g.length + 6.0] {
        let slab = Solid::cuboid([-50.0, -50.0, z], [50.0, 50.0, z + t]);
        let area = core.intersection(&slab).volume() / t;
        let d = (z + t / 2.0 - z0) * s.draft.tan();
        let want = theta / 2.0 * ((b - d).powi(2) - (a + d).powi(2));
        assert!((area - want).abs() / want < 0.01, "section at z = {z}: {area:.3} mm² vs {want:.3} mm²");
    }
}
