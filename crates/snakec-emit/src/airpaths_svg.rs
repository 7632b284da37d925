//! airpaths.svg: the air-path map drawn so that a person reads it at a glance.
//!
//! Planar: modules from the tail (left) to the head (right), seen from above; each
//! chamber is coloured by the path that feeds it, the top row being the robot's left
//! side. Under each module, its mode at each quarter period. Spiral: each section as
//! seen down the body axis, chambers coloured by path, with the bending plane at t = 0.

use super::airpaths_json::{ordinal, shape_string};
use super::Artifact;
use snakec_core::design::Side;
use snakec_core::model::airpath::{AirPathMap, PlanarMap, SpiralMap, WaveAnalysis};
use snakec_core::model::Instance;
use std::fmt::Write;

/// Path colours, colour-blind safe (Okabe-Ito), in path order.
const COLOURS: &[&str] = &["#E69F00", "#56B4E9", "#009E73", "#CC79A7", "#0072B2", "#D55E00", "#F0E442", "#999999"];

fn colour(path: usize) -> &'static str {
    COLOURS[(path.max(1) - 1) % COLOURS.len()]
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

pub fn emit(inst: &Instance, out: &mut Vec<Artifact>) {
    let Some(map) = &inst.airpaths else { return };
    let svg = match map {
        AirPathMap::Planar(p) => planar(&inst.design.name, p),
        AirPathMap::Spiral(s) => spiral(&inst.design.name, s),
    };
    out.push(Artifact::text("airpaths.svg", svg));
}

fn header(s: &mut String, w: f64, h: f64, title: &str) {
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="Helvetica, Arial, sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let _ = writeln!(s, r#"<text x="16" y="24" font-size="16" font-weight="bold">{}</text>"#, esc(title));
}

fn verdict(s: &mut String, y: f64, wave: &WaveAnalysis) {
    let text = if wave.traveling {
        format!(
            "Traveling wave, {} · phase step {:.1}° per module · wavelength {:.2} modules",
            wave.propagation.as_str(),
            wave.phase_step.to_degrees(),
            wave.wavelength_modules
        )
    } else {
        format!("No traveling wave: {}", wave.reason)
    };
    let fill = if wave.traveling { "#1a7f37" } else { "#b42318" };
    let _ = writeln!(s, r#"<text x="16" y="{y}" font-size="13" fill="{fill}">{}</text>"#, esc(&text));
}

fn legend(s: &mut String, x0: f64, y: f64, paths: usize) {
    let _ = writeln!(s, r#"<text x="{x0}" y="{y}">air paths:</text>"#);
    for k in 1..=paths {
        let x = x0 + 70.0 + (k - 1) as f64 * 70.0;
        let _ = writeln!(
            s,
            r##"<rect x="{x}" y="{}" width="14" height="14" fill="{}" stroke="#333"/><text x="{}" y="{y}">path {k}</text>"##,
            y - 11.0,
            colour(k),
            x + 18.0
        );
    }
}

fn planar(name: &str, p: &PlanarMap) -> String {
    let segs = p.layout.iter().map(|c| c.segment + 1).max().unwrap_or(1);
    let cell_w = 34.0;
    let cell_h = 26.0;
    let mod_w = cell_w * segs as f64 + 8.0;
    let gap = 18.0;
    // Room on the left for the time labels of the mode rows.
    let x0 = 72.0;
    let top = 70.0;
    let n = p.modules.len();
    let width = (x0 + 16.0 + n as f64 * (mod_w + gap)).max(720.0);
    let height = top + 2.0 * cell_h + 30.0 + 4.0 * 22.0 + 96.0;
    let mut s = String::new();
    header(&mut s, width, height, &format!("{name}: air-path map (tail left, head right, seen from above)"));
    legend(&mut s, 16.0, 48.0, p.paths);
    for (i, m) in p.modules.iter().enumerate() {
        let x = x0 + i as f64 * (mod_w + gap);
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">M{} · {}</text>"#,
            x + mod_w / 2.0,
            top - 6.0,
            m.index,
            ordinal(m.kind)
        );
        let _ = writeln!(
            s,
            r##"<rect x="{x}" y="{top}" width="{mod_w}" height="{}" rx="6" fill="#f4f4f4" stroke="#333"/>"##,
            2.0 * cell_h + 8.0
        );
        for (c, pos) in p.layout.iter().enumerate() {
            let path = m.chamber_paths[c];
            let cx = x + 4.0 + pos.segment as f64 * cell_w;
            let cy = top + 4.0 + if pos.side == Side::Left { 0.0 } else { cell_h };
            let _ = writeln!(
                s,
                r##"<rect x="{cx}" y="{cy}" width="{}" height="{}" fill="{}" stroke="#333"><title>module {} chamber {} ← path {path}</title></rect>"##,
                cell_w - 2.0,
                cell_h - 2.0,
                colour(path),
                m.index,
                c + 1
            );
            let _ = writeln!(
                s,
                r#"<text x="{}" y="{}" text-anchor="middle" font-size="10">c{}·p{path}</text>"#,
                cx + (cell_w - 2.0) / 2.0,
                cy + cell_h / 2.0 + 3.0,
                c + 1
            );
        }
        // Link tubing to the next module.
        if i + 1 < n {
            let _ = writeln!(
                s,
                r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#333" stroke-width="3"/>"##,
                x + mod_w,
                top + cell_h + 4.0,
                x + mod_w + gap,
                top + cell_h + 4.0
            );
        }
        for q in &m.modes {
            let y = top + 2.0 * cell_h + 30.0 + q.quarter as f64 * 22.0;
            let label = match q.letter {
                Some(l) => format!("{l} ({})", shape_string(&q.shape)),
                None => shape_string(&q.shape),
            };
            let _ = writeln!(s, r#"<text x="{}" y="{y}" text-anchor="middle">{label}</text>"#, x + mod_w / 2.0);
        }
    }
    for q in 0..4 {
        let y = top + 2.0 * cell_h + 30.0 + q as f64 * 22.0;
        let label = ["t = 0", "t = T/4", "t = T/2", "t = 3T/4"][q];
        let _ = writeln!(
            s,
            r##"<text x="{}" y="{y}" text-anchor="end" fill="#555" font-size="10">{label}</text>"##,
            x0 - 8.0
        );
    }
    // The letters name chambers as the text does, so they are stated from chamber 1's side.
    let (own, other) = match p.layout.first().map(|c| c.side) {
        Some(snakec_core::design::Side::Right) => ("right", "left"),
        _ => ("left", "right"),
    };
    let _ = writeln!(
        s,
        r##"<text x="16" y="{}" fill="#555" font-size="11">Mode letters (chamber 1 is on the {own}): A = both segments pushed from the {other}, B = {other} then {own}, C = both from the {own},</text>"##,
        height - 58.0
    );
    let _ = writeln!(
        s,
        r##"<text x="16" y="{}" fill="#555" font-size="11">D = {own} then {other} (tail side first); in brackets, the side pressurized in each segment. Top row = the robot's left side.</text>"##,
        height - 42.0
    );
    verdict(&mut s, height - 20.0, &p.wave);
    s.push_str("</svg>\n");
    s
}

fn spiral(name: &str, m: &SpiralMap) -> String {
    let r = 34.0;
    let pitch = 2.0 * r + 28.0;
    let n = m.sections.len();
    let width = (32.0 + n as f64 * pitch).max(520.0);
    let height = 230.0;
    let cy = 120.0;
    let mut s = String::new();
    header(&mut s, width, height, &format!("{name}: air paths per section, seen down the body axis (tail first)"));
    legend(&mut s, 16.0, 48.0, 3);
    for (i, sec) in m.sections.iter().enumerate() {
        let cx = 16.0 + r + 8.0 + i as f64 * pitch;
        let _ = writeln!(s, r##"<circle cx="{cx}" cy="{cy}" r="{r}" fill="#f4f4f4" stroke="#333"/>"##);
        for (k, &a) in sec.path_angles.iter().enumerate() {
            let (x, y) = (cx + 0.6 * r * a.cos(), cy - 0.6 * r * a.sin());
            let _ = writeln!(
                s,
                r##"<circle cx="{x:.2}" cy="{y:.2}" r="9" fill="{}" stroke="#333"><title>section {} path {}</title></circle>"##,
                colour(k + 1),
                sec.index,
                k + 1
            );
        }
        let a = sec.orientation[0];
        let _ = writeln!(
            s,
            r##"<line x1="{cx}" y1="{cy}" x2="{:.2}" y2="{:.2}" stroke="#b42318" stroke-width="2"/>"##,
            cx + r * a.cos(),
            cy - r * a.sin()
        );
        let _ = writeln!(s, r#"<text x="{cx}" y="{}" text-anchor="middle">S{}</text>"#, cy + r + 16.0, sec.index);
    }
    let _ = writeln!(
        s,
        r##"<text x="16" y="{}" fill="#555" font-size="11">Red line: bending plane at t = 0. Each section's chambers are turned by the twist γ from the previous one.</text>"##,
        height - 40.0
    );
    verdict(&mut s, height - 18.0, &m.wave);
    s.push_str("</svg>\n");
    s
}
