//! Previews of the meshes: a shaded isometric view of each part as SVG, so that a
//! person can see what each STL is without a viewer. The part is rasterised with a
//! depth buffer (correct hiding, whatever the triangles' sizes), the shades quantised,
//! and each row's runs written as rectangles with plotters' SVG backend, which keeps
//! the files small.

use plotters::prelude::*;
use snakec_geometry::Mesh;

const SIZE: (usize, usize) = (400, 300);
const MARGIN: f64 = 12.0;
const LEVELS: f64 = 12.0;

/// The part seen from the front-left-top, lit from the upper left. Parts much longer
/// than wide (a whole-body skin) are shown over a window at their tail end, at a
/// scale where the features are visible; the SVG's description says so.
pub fn svg(title: &str, mesh: &Mesh) -> String {
    let (lo, hi) = mesh.bbox();
    let (sx, sy) = (hi[0] - lo[0], hi[1] - lo[1]);
    let crop = if sx > 4.0 * sy.max(1.0) { Some(lo[0] + 3.0 * sy.max(1.0)) } else { None };
    // Camera: azimuth 35° to the right of the −y axis, 30° above the horizon.
    let (az, el) = (35f64.to_radians(), 30f64.to_radians());
    let right = [az.cos(), az.sin(), 0.0];
    let toward = [az.sin() * el.cos(), -az.cos() * el.cos(), el.sin()];
    let up = [
        toward[1] * right[2] - toward[2] * right[1],
        toward[2] * right[0] - toward[0] * right[2],
        toward[0] * right[1] - toward[1] * right[0],
    ];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let light = {
        let l = [-0.4, -0.5, 0.77];
        let n = dot(l, l).sqrt();
        [l[0] / n, l[1] / n, l[2] / n]
    };
    let mut faces: Vec<([[f64; 3]; 3], u8)> = Vec::new();
    for t in 0..mesh.triangles.len() {
        let c = mesh.corners(t);
        if let Some(xmax) = crop {
            if c.iter().all(|p| p[0] > xmax) {
                continue;
            }
        }
        let n = mesh.normal(t);
        if dot(n, toward) <= 0.0 {
            continue;
        }
        let shade = 0.35 + 0.65 * dot(n, light).max(0.0);
        let level = (shade * LEVELS).round().clamp(0.0, LEVELS) as u8;
        faces.push((c.map(|p| [dot(p, right), dot(p, up), dot(p, toward)]), level));
    }
    let (mut a, mut b) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for f in &faces {
        for p in f.0 {
            for i in 0..2 {
                a[i] = a[i].min(p[i]);
                b[i] = b[i].max(p[i]);
            }
        }
    }
    let (w, h) = SIZE;
    let scale =
        ((w as f64 - 2.0 * MARGIN) / (b[0] - a[0]).max(1e-9)).min((h as f64 - 2.0 * MARGIN) / (b[1] - a[1]).max(1e-9));
    let px = |p: [f64; 3]| [MARGIN + (p[0] - a[0]) * scale, h as f64 - MARGIN - (p[1] - a[1]) * scale, p[2]];
    let mut depth = vec![f64::NEG_INFINITY; w * h];
    let mut color = vec![u8::MAX; w * h];
    for (tri, level) in &faces {
        let [p0, p1, p2] = tri.map(px);
        let area = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1]);
        if area.abs() < 1e-12 {
            continue;
        }
        let x0 = p0[0].min(p1[0]).min(p2[0]).floor().max(0.0) as usize;
        let x1 = (p0[0].max(p1[0]).max(p2[0]).ceil() as usize).min(w - 1);
        let y0 = p0[1].min(p1[1]).min(p2[1]).floor().max(0.0) as usize;
        let y1 = (p0[1].max(p1[1]).max(p2[1]).ceil() as usize).min(h - 1);
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                let e = |a: [f64; 3], b: [f64; 3]| ((b[0] - a[0]) * (cy - a[1]) - (cx - a[0]) * (b[1] - a[1])) / area;
                let (l0, l1, l2) = (e(p1, p2), e(p2, p0), e(p0, p1));
                if l0 < 0.0 || l1 < 0.0 || l2 < 0.0 {
                    continue;
                }
                let z = l0 * p0[2] + l1 * p1[2] + l2 * p2[2];
                let i = y * w + x;
                if z > depth[i] {
                    depth[i] = z;
                    color[i] = *level;
                }
            }
        }
    }
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (w as u32, h as u32)).into_drawing_area();
        let _ = root.fill(&WHITE);
        // Runs of one shade per row; a run that repeats the one above it (same span,
        // same shade) extends that rectangle downwards instead of starting a new one.
        let mut rects: Vec<(usize, usize, usize, usize, u8)> = Vec::new(); // x0, x1, y0, y1, level
        let mut open: std::collections::HashMap<(usize, usize, u8), usize> = std::collections::HashMap::new();
        for y in 0..h {
            let mut next_open = std::collections::HashMap::new();
            let mut x = 0;
            while x < w {
                let c = color[y * w + x];
                let start = x;
                while x < w && color[y * w + x] == c {
                    x += 1;
                }
                if c == u8::MAX {
                    continue;
                }
                let key = (start, x, c);
                let i = match open.get(&key) {
                    Some(&i) => {
                        rects[i].3 = y + 1;
                        i
                    }
                    None => {
                        rects.push((start, x, y, y + 1, c));
                        rects.len() - 1
                    }
                };
                next_open.insert(key, i);
            }
            open = next_open;
        }
        for (x0, x1, y0, y1, c) in rects {
            let s = c as f64 / LEVELS;
            let ch = |base: f64| (base * s).round().clamp(0.0, 255.0) as u8;
            let style = RGBColor(ch(90.0), ch(150.0), ch(230.0)).filled();
            let _ = root.draw(&Rectangle::new([(x0 as i32, y0 as i32), (x1 as i32, y1 as i32)], style));
        }
        let _ = root.present();
    }
    let note = match crop {
        Some(x) => format!("{title}: isometric view of the tail end (x up to {x:.0} mm) of a {sx:.0} mm long part"),
        None => format!("{title}: isometric view, {sx:.1} x {sy:.1} x {:.1} mm", hi[2] - lo[2]),
    };
    match out.find('>') {
        Some(i) => format!("{}><desc>{}</desc>{}", &out[..i], note, &out[i + 1..]),
        None => out,
    }
}
