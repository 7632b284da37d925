//! plots/*.svg: the spiral's shape with its central axis and encapsulating cylinder,
//! R against bend angle, the arm's workspace and tracked path, the skin's polar
//! friction plot; and the sweep plot (lines for one varied field, a heatmap for two).
//!
//! Drawn with plotters' SVG backend. The 3D spiral is shown as two projections in the
//! global frame g of eq 5.22: a side view (g_x, g_y) and the view along the axis.

use super::Artifact;
use plotters::prelude::*;
use snakec_core::model::arm::ArmModel;
use snakec_core::model::friction::SkinModel;
use snakec_core::model::spiral::SpiralModel;
use snakec_core::model::sweep::Plan;
use snakec_core::model::Instance;

const W: u32 = 900;
const H: u32 = 450;

pub fn emit(inst: &Instance, out: &mut Vec<Artifact>) {
    if let Some(s) = &inst.spiral {
        out.push(Artifact::text("plots/spiral_shape.svg", spiral_shape(s)));
        out.push(Artifact::text("plots/spiral_r_vs_bend.svg", r_vs_bend(s, inst.design.environment.pipe_diameter)));
    }
    if let Some(a) = &inst.arm {
        out.push(Artifact::text("plots/arm_workspace.svg", arm_workspace(a)));
    }
    if let Some(k) = &inst.skin {
        out.push(Artifact::text("plots/skin_polar.svg", skin_polar(k)));
    }
}

fn bounds(points: impl Iterator<Item = (f64, f64)>, pad: f64) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (x, y) in points {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if !x0.is_finite() {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let px = ((x1 - x0) * pad).max(1e-9);
    let py = ((y1 - y0) * pad).max(1e-9);
    ((x0 - px, x1 + px), (y0 - py, y1 + py))
}

/// Equal-aspect square bounds around points.
fn square(points: impl Iterator<Item = (f64, f64)>) -> (f64, f64, f64) {
    let ((x0, x1), (y0, y1)) = bounds(points, 0.08);
    let half = 0.5 * (x1 - x0).max(y1 - y0);
    (0.5 * (x0 + x1), 0.5 * (y0 + y1), half)
}

fn spiral_shape(s: &SpiralModel) -> String {
    let mut svg = String::new();
    let mm = 1e3;
    let curves: Vec<Vec<(f64, f64, f64)>> =
        s.centerline.iter().map(|sec| sec.iter().map(|g| (g.x * mm, g.y * mm, g.z * mm)).collect()).collect();
    let r_enc = s.encapsulation.at_midpoint * mm;
    let r_b = r_enc - s.radius * mm;
    {
        let root = SVGBackend::with_string(&mut svg, (W, H)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let (left, right) = root.split_horizontally(W / 2);
        let pts = curves.iter().flatten().map(|p| (p.0, p.1)).chain([(0.0, r_enc), (0.0, -r_enc)]);
        let (cx, cy, h) = square(pts);
        if let Ok(mut ch) = ChartBuilder::on(&left)
            .caption("spiral, side view in frame g (mm)", ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(40)
            .build_cartesian_2d(cx - h..cx + h, cy - h..cy + h)
        {
            let _ = ch.configure_mesh().x_desc("g_x").y_desc("g_y").draw();
            let (x0, x1) = (cx - h, cx + h);
            let _ = ch.draw_series(LineSeries::new([(x0, 0.0), (x1, 0.0)], BLACK.stroke_width(1)));
            for y in [r_enc, -r_enc] {
                let _ = ch.draw_series(LineSeries::new([(x0, y), (x1, y)], RGBColor(150, 150, 150).stroke_width(1)));
            }
            for c in &curves {
                let _ = ch.draw_series(LineSeries::new(c.iter().map(|p| (p.0, p.1)), BLUE.stroke_width(2)));
            }
        }
        let pts = curves.iter().flatten().map(|p| (p.1, p.2)).chain([(r_enc, r_enc), (-r_enc, -r_enc)]);
        let (cx, cy, h) = square(pts);
        if let Ok(mut ch) = ChartBuilder::on(&right)
            .caption(format!("along the axis: R = {:.2} mm", r_enc), ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(40)
            .build_cartesian_2d(cx - h..cx + h, cy - h..cy + h)
        {
            let _ = ch.configure_mesh().x_desc("g_y").y_desc("g_z").draw();
            for (rad, col) in [(r_enc, RGBColor(150, 150, 150)), (r_b, RGBColor(200, 200, 255))] {
                let circle = (0..=90).map(|k| {
                    let t = std::f64::consts::TAU * k as f64 / 90.0;
                    (rad * t.cos(), rad * t.sin())
                });
                let _ = ch.draw_series(LineSeries::new(circle, col.stroke_width(1)));
            }
            for c in &curves {
                let _ = ch.draw_series(LineSeries::new(c.iter().map(|p| (p.1, p.2)), BLUE.stroke_width(2)));
                let m = c[c.len() / 2];
                let _ = ch.draw_series([Circle::new((m.1, m.2), 4, RED.filled())]);
            }
        }
        let _ = root.present();
    }
    svg
}

fn r_vs_bend(s: &SpiralModel, pipe: Option<f64>) -> String {
    let data: Vec<(f64, f64)> = s.r_vs_bend.iter().map(|&(b, r)| (b.to_degrees(), r * 1e3)).collect();
    let mut all = data.clone();
    if let Some(p) = pipe {
        all.push((0.0, p * 500.0));
    }
    let (_, (y0, y1)) = bounds(all.iter().copied(), 0.1);
    line_chart(
        &format!("R vs bend angle at twist {:.0} deg", s.twist.abs().to_degrees()),
        "bend angle (deg)",
        "R (mm)",
        (0.0, 180.0),
        (y0.min(0.0), y1),
        &[(data, BLUE)],
        pipe.map(|p| p * 500.0),
    )
}

fn line_chart(
    title: &str,
    xdesc: &str,
    ydesc: &str,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    series: &[(Vec<(f64, f64)>, RGBColor)],
    hline: Option<f64>,
) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (W, H)).into_drawing_area();
        let _ = root.fill(&WHITE);
        if let Ok(mut ch) = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(15)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
        {
            let _ = ch.configure_mesh().x_desc(xdesc).y_desc(ydesc).draw();
            if let Some(y) = hline {
                let _ = ch.draw_series(LineSeries::new([(x0, y), (x1, y)], RED.stroke_width(1)));
            }
            for (pts, col) in series {
                let _ = ch
                    .draw_series(LineSeries::new(pts.iter().copied().filter(|p| p.1.is_finite()), col.stroke_width(2)));
            }
        }
        let _ = root.present();
    }
    svg
}

fn arm_workspace(a: &ArmModel) -> String {
    let mm = 1e3;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (W, H)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let (left, right) = root.split_horizontally(W / 2);
        let path: Vec<(nalgebra::Vector3<f64>, nalgebra::Vector3<f64>)> =
            a.tracking.iter().flat_map(|t| t.samples.iter().map(|s| (s.target, s.tip))).collect();
        for (area, (i, j), (xd, yd), title) in
            [(&left, (0, 2), ("x", "z"), "arm workspace, side (mm)"), (&right, (0, 1), ("x", "y"), "top (mm)")]
        {
            let pts = a.workspace.iter().map(|p| (p[i] * mm, p[j] * mm));
            let (cx, cy, h) = square(pts.chain([(0.0, 0.0)]));
            if let Ok(mut ch) = ChartBuilder::on(area)
                .caption(title, ("sans-serif", 16))
                .margin(10)
                .x_label_area_size(30)
                .y_label_area_size(40)
                .build_cartesian_2d(cx - h..cx + h, cy - h..cy + h)
            {
                let _ = ch.configure_mesh().x_desc(xd).y_desc(yd).draw();
                let _ = ch.draw_series(
                    a.workspace
                        .iter()
                        .map(|p| Circle::new((p[i] * mm, p[j] * mm), 1, RGBColor(120, 120, 200).filled())),
                );
                let _ = ch.draw_series(LineSeries::new(
                    path.iter().map(|(t, _)| (t[i] * mm, t[j] * mm)),
                    RED.stroke_width(2),
                ));
                let _ = ch.draw_series(LineSeries::new(
                    path.iter().map(|(_, p)| (p[i] * mm, p[j] * mm)),
                    BLACK.stroke_width(1),
                ));
            }
        }
        let _ = root.present();
    }
    svg
}

fn skin_polar(k: &SkinModel) -> String {
    let skin: Vec<(f64, f64)> = k
        .polar
        .iter()
        .map(|&(t, m)| (m * t.cos(), m * t.sin()))
        .chain(k.polar.first().map(|&(t, m)| (m * t.cos(), m * t.sin())))
        .collect();
    let scale: Vec<(f64, f64)> = (0..=72)
        .map(|i| (i as f64 * 5.0).to_radians())
        .map(|t| {
            let m = k.scale.at(t);
            (m * t.cos(), m * t.sin())
        })
        .collect();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (H + 100, H)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let (cx, cy, h) = square(skin.iter().chain(&scale).copied().chain([(0.0, 0.0)]));
        let title = format!(
            "{} skin on {}: mu_s (blue), scale mu (grey){}",
            k.arrangement.as_str(),
            k.substrate,
            if k.placeholder { ", PLACEHOLDER data" } else { "" }
        );
        if let Ok(mut ch) = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 14))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(40)
            .build_cartesian_2d(cx - h..cx + h, cy - h..cy + h)
        {
            let _ =
                ch.configure_mesh().x_desc("mu cos(theta), theta = 0: toward the head").y_desc("mu sin(theta)").draw();
            let _ = ch.draw_series(LineSeries::new(scale, RGBColor(150, 150, 150).stroke_width(1)));
            let _ = ch.draw_series(LineSeries::new(skin, BLUE.stroke_width(2)));
        }
        let _ = root.present();
    }
    svg
}

/// A colour from a viridis-like ramp, t in [0, 1].
fn ramp(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] =
        [(68.0, 1.0, 84.0), (59.0, 82.0, 139.0), (33.0, 145.0, 140.0), (94.0, 201.0, 98.0), (253.0, 231.0, 37.0)];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { return RGBColor(230, 230, 230) };
    let x = t * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor((a.0 + f * (b.0 - a.0)) as u8, (a.1 + f * (b.1 - a.1)) as u8, (a.2 + f * (b.2 - a.2)) as u8)
}

/// The sweep plot. `data` holds, per row, the varied values then the metric values.
pub fn sweep_svg(plan: &Plan, data: &[f64]) -> String {
    let na = plan.axes.len();
    let width = na + plan.metrics.len();
    let rows: Vec<&[f64]> = data.chunks(width).collect();
    if na == 1 {
        let palette = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
        let series: Vec<(Vec<(f64, f64)>, RGBColor)> = (0..plan.metrics.len())
            .map(|m| (rows.iter().map(|r| (r[0], r[na + m])).collect(), palette[m % palette.len()]))
            .collect();
        let (xr, yr) = bounds(series.iter().flat_map(|s| s.0.iter().copied()), 0.05);
        let names: Vec<&str> = plan.metrics.iter().map(|m| m.name()).collect();
        return line_chart(
            &format!("sweep: {}", names.join(", ")),
            &plan.axes[0].path,
            "metric (SI)",
            xr,
            yr,
            &series,
            None,
        );
    }
    // Heatmap of the first metric, at most 200 × 200 cells.
    let (a0, a1) = (&plan.axes[0], &plan.axes[1]);
    let (s0, s1) = (a0.count.div_ceil(200).max(1), a1.count.div_ceil(200).max(1));
    let vals: Vec<f64> = rows.iter().map(|r| r[na]).filter(|v| v.is_finite()).collect();
    let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = if hi > lo { hi - lo } else { 1.0 };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (W, H + 100)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let x = (a0.value(0), a0.value(a0.count - 1) + a0.step);
        let y = (a1.value(0), a1.value(a1.count - 1) + a1.step);
        let (xr, yr) = ((x.0.min(x.1), x.0.max(x.1)), (y.0.min(y.1), y.0.max(y.1)));
        if let Ok(mut ch) = ChartBuilder::on(&root)
            .caption(format!("{} ({:.4e} .. {:.4e})", plan.metrics[0].name(), lo, hi), ("sans-serif", 16))
            .margin(15)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        {
            let _ = ch.configure_mesh().x_desc(a0.path.as_str()).y_desc(a1.path.as_str()).draw();
            // Place cells by their grid values, so that a shard's rows plot correctly too.
            let index = |a: &snakec_core::model::sweep::Axis, v: f64| ((v - a.start) / a.step).round() as usize;
            let _ = ch.draw_series(rows.iter().filter(|r| index(a0, r[0]) % s0 == 0 && index(a1, r[1]) % s1 == 0).map(
                |r| {
                    let (xa, ya) = (r[0], r[1]);
                    Rectangle::new(
                        [(xa, ya), (xa + a0.step * s0 as f64, ya + a1.step * s1 as f64)],
                        ramp((r[na] - lo) / span).filled(),
                    )
                },
            ));
        }
        let _ = root.present();
    }
    svg
}
