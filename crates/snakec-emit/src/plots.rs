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
/// An axis label in the unit the user wrote the range in, and the factor from SI.
fn axis_label(a: &snakec_core::model::sweep::Axis) -> (String, f64) {
    match a.display_unit() {
        Some((unit, per)) => (format!("{} ({unit})", a.path), 1.0 / per),
        None => (a.path.clone(), 1.0),
    }
}

/// A tick's text on the axis of a field varied over words: the word at a whole index (a
/// cell spans its index ± ½), and nothing between.
fn word_tick(a: &snakec_core::model::sweep::Axis, v: f64) -> String {
    let i = v.round();
    match a.words.get(i as usize) {
        Some(w) if (v - i).abs() < 1e-6 && i >= 0.0 => w.to_string(),
        _ => String::new(),
    }
}

/// Where a cell starts on a varied field's axis: at its value, or half a step before it
/// on a field of words, so that the word's tick sits mid-cell.
fn cell_start(a: &snakec_core::model::sweep::Axis, v: f64) -> f64 {
    if a.words.is_empty() {
        v
    } else {
        v - 0.5
    }
}

/// A metric's name with its unit, as the CSV states it in SI.
fn metric_label(m: snakec_core::model::sweep::Metric) -> String {
    let unit = snakec_core::model::sweep::METRICS.iter().find(|x| x.0 == m).map_or("", |x| x.2);
    if unit.is_empty() || unit == "1" {
        m.name().to_string()
    } else {
        format!("{} ({unit})", m.name())
    }
}

/// How the heatmap's values map to colour: linear over the 1st..99th percentile (so
/// that a few extreme points do not flatten the rest), or logarithmic when the values
/// are positive and span more than two decades.
#[derive(Clone, Copy, Debug)]
struct Scale {
    lo: f64,
    hi: f64,
    log: bool,
}

impl Scale {
    fn of(vals: &mut [f64]) -> Scale {
        vals.sort_by(f64::total_cmp);
        let (min, max) = (vals[0], vals[vals.len() - 1]);
        if min > 0.0 && max / min > 100.0 {
            return Scale { lo: min, hi: max, log: true };
        }
        let at = |q: f64| vals[((vals.len() - 1) as f64 * q).round() as usize];
        let (lo, hi) = (at(0.01), at(0.99));
        if hi > lo {
            Scale { lo, hi, log: false }
        } else {
            Scale { lo: min, hi: if max > min { max } else { min + 1.0 }, log: false }
        }
    }

    /// Position 0..1 of a value on the scale (clamped).
    fn unit(&self, v: f64) -> f64 {
        let t = if self.log {
            (v.ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        };
        t.clamp(0.0, 1.0)
    }

    /// The value at position 0..1 of the scale (the inverse of [`Self::unit`]).
    fn value_at(&self, u: f64) -> f64 {
        if self.log {
            self.lo * (self.hi / self.lo).powf(u)
        } else {
            self.lo + (self.hi - self.lo) * u
        }
    }

    fn color(&self, v: f64) -> RGBColor {
        if !v.is_finite() {
            return RGBColor(230, 230, 230);
        }
        plotters::style::colors::colormaps::ViridisRGB.get_color(self.unit(v))
    }
}

/// The sweep plot. `data` holds, per row, the varied values then the metric values.
/// Axes are in the units the user wrote; one varied field gives a line per metric with
/// a legend under the chart, two give a viridis heatmap of the first metric with a
/// colour bar, and the design's own point marked where the design states it.
pub fn sweep_svg(plan: &Plan, data: &[f64]) -> String {
    let na = plan.axes.len();
    let width = na + plan.metrics.len();
    let rows: Vec<&[f64]> = data.chunks(width).collect();
    if na == 1 {
        return sweep_lines(plan, &rows);
    }
    let (a0, a1) = (&plan.axes[0], &plan.axes[1]);
    let ((xl, fx), (yl, fy)) = (axis_label(a0), axis_label(a1));
    // At most 200 × 200 cells.
    let (s0, s1) = (a0.count.div_ceil(200).max(1), a1.count.div_ceil(200).max(1));
    let mut vals: Vec<f64> = rows.iter().map(|r| r[na]).filter(|v| v.is_finite()).collect();
    let mut svg = String::new();
    if vals.is_empty() {
        let root = SVGBackend::with_string(&mut svg, (W, H + 100)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let _ = root.titled("no valid points to plot", ("sans-serif", 18));
        let _ = root.present();
        drop(root);
        return svg;
    }
    let scale = Scale::of(&mut vals);
    {
        let root = SVGBackend::with_string(&mut svg, (W, H + 100)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let (main, bar) = root.split_horizontally(W - 150);
        let x = (cell_start(a0, a0.value(0)) * fx, (cell_start(a0, a0.value(a0.count - 1)) + a0.step) * fx);
        let y = (cell_start(a1, a1.value(0)) * fy, (cell_start(a1, a1.value(a1.count - 1)) + a1.step) * fy);
        let (xr, yr) = ((x.0.min(x.1), x.0.max(x.1)), (y.0.min(y.1), y.0.max(y.1)));
        let title = metric_label(plan.metrics[0]);
        if let Ok(mut ch) = ChartBuilder::on(&main)
            .caption(&title, ("sans-serif", 18))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        {
            let (wx, wy) = (|v: &f64| word_tick(a0, *v), |v: &f64| word_tick(a1, *v));
            let mut mesh = ch.configure_mesh();
            mesh.disable_mesh().x_desc(xl.as_str()).y_desc(yl.as_str());
            if !a0.words.is_empty() {
                mesh.x_label_formatter(&wx);
            }
            if !a1.words.is_empty() {
                mesh.y_label_formatter(&wy);
            }
            let _ = mesh.draw();
            // Place cells by their grid values, so that a shard's rows plot correctly too.
            let index = |a: &snakec_core::model::sweep::Axis, v: f64| ((v - a.start) / a.step).round() as usize;
            let _ = ch.draw_series(rows.iter().filter(|r| index(a0, r[0]) % s0 == 0 && index(a1, r[1]) % s1 == 0).map(
                |r| {
                    let (xa, ya) = (cell_start(a0, r[0]) * fx, cell_start(a1, r[1]) * fy);
                    Rectangle::new(
                        [(xa, ya), (xa + a0.step * s0 as f64 * fx, ya + a1.step * s1 as f64 * fy)],
                        scale.color(r[na]).filled(),
                    )
                },
            ));
            if let (Some(bx), Some(by)) = (plan.base_value(a0), plan.base_value(a1)) {
                let p = (bx * fx, by * fy);
                if p.0 >= xr.0 && p.0 <= xr.1 && p.1 >= yr.0 && p.1 <= yr.1 {
                    let _ = ch.draw_series([
                        Cross::new(p, 7, WHITE.stroke_width(4)),
                        Cross::new(p, 7, BLACK.stroke_width(2)),
                    ]);
                    // The label goes left of a point near the right edge, and above one
                    // near the bottom edge, so that it stays inside the plot.
                    let label = format!("{} design", plan.base.name);
                    let dx = if p.0 > xr.0 + 0.7 * (xr.1 - xr.0) { -10 - 8 * label.len() as i32 } else { 10 };
                    let _ = ch
                        .draw_series([EmptyElement::at(p)
                            + Text::new(label, (dx, -18), ("sans-serif", 14).into_font().color(&WHITE))]);
                }
            }
        }
        // The colour bar: the quantity and its unit, on its own axis.
        let label = if scale.log { format!("{title}, log scale") } else { title.clone() };
        if scale.log {
            colour_bar(&bar, (scale.lo..scale.hi).log_scale(), &label, &scale);
        } else {
            colour_bar(&bar, scale.lo..scale.hi, &label, &scale);
        }
        let _ = root.present();
    }
    svg
}

/// A vertical colour bar of `scale` in `area`, on the value axis `y` (linear or log).
fn colour_bar<Y>(area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>, y: Y, label: &str, scale: &Scale)
where
    Y: plotters::coord::ranged1d::AsRangedCoord<Value = f64>,
    Y::CoordDescType: plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let Ok(mut cb) = ChartBuilder::on(area)
        .margin_top(40)
        .margin_bottom(60)
        .margin_right(10)
        .y_label_area_size(85)
        .build_cartesian_2d(0.0..1.0, y)
    else {
        return;
    };
    let _ = cb
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(label)
        .y_label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .draw();
    let steps = 100;
    let _ = cb.draw_series((0..steps).map(|k| {
        let (v0, v1) = (scale.value_at(k as f64 / steps as f64), scale.value_at((k + 1) as f64 / steps as f64));
        Rectangle::new([(0.0, v0), (1.0, v1)], scale.color(0.5 * (v0 + v1)).filled())
    }));
}

/// One varied field: a line per metric, x in the user's unit, the legend under the
/// plot area so that it never covers a curve.
fn sweep_lines(plan: &Plan, rows: &[&[f64]]) -> String {
    let na = plan.axes.len();
    let (xl, fx) = axis_label(&plan.axes[0]);
    let palette = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
    let series: Vec<(Vec<(f64, f64)>, RGBColor)> = (0..plan.metrics.len())
        .map(|m| (rows.iter().map(|r| (r[0] * fx, r[na + m])).collect(), palette[m % palette.len()]))
        .collect();
    let (xr, yr) = bounds(series.iter().flat_map(|s| s.0.iter().copied()), 0.05);
    let units: Vec<&str> = plan
        .metrics
        .iter()
        .filter_map(|&m| snakec_core::model::sweep::METRICS.iter().find(|x| x.0 == m).map(|x| x.2))
        .collect();
    let ydesc = if units.windows(2).all(|w| w[0] == w[1]) && units.first().is_some_and(|u| *u != "1") {
        format!("value ({})", units[0])
    } else {
        "value (SI units, see legend)".into()
    };
    let legend_rows = plan.metrics.len().div_ceil(3) as u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (W, H + 24 * legend_rows)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let (plot, legend) = root.split_vertically(H);
        if let Ok(mut ch) = ChartBuilder::on(&plot)
            .caption(format!("sweep over {}", plan.axes[0].path), ("sans-serif", 18))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        {
            let a0 = &plan.axes[0];
            let wx = |v: &f64| word_tick(a0, *v);
            let mut mesh = ch.configure_mesh();
            mesh.x_desc(xl.as_str()).y_desc(ydesc.as_str());
            if !a0.words.is_empty() {
                mesh.x_label_formatter(&wx);
            }
            let _ = mesh.draw();
            for (pts, col) in &series {
                let _ = ch
                    .draw_series(LineSeries::new(pts.iter().copied().filter(|p| p.1.is_finite()), col.stroke_width(2)));
            }
        }
        for (k, (&m, (_, col))) in plan.metrics.iter().zip(&series).enumerate() {
            let (cx, cy) = (90 + 270 * (k % 3) as i32, 12 + 24 * (k / 3) as i32);
            let _ = legend.draw(&PathElement::new(vec![(cx, cy), (cx + 30, cy)], col.stroke_width(3)));
            let _ = legend.draw(&Text::new(metric_label(m), (cx + 38, cy - 7), ("sans-serif", 14)));
        }
        let _ = root.present();
    }
    svg
}

#[cfg(test)]
mod tests {
    use super::Scale;

    #[test]
    fn the_colour_scale_resists_outliers_and_goes_log_over_decades() {
        // One huge value among ordinary ones: linear between the 1st and 99th
        // percentiles, so the ordinary values spread over the colours.
        let mut v: Vec<f64> = (0..1000).map(|i| i as f64).chain([1e9]).collect();
        let s = Scale::of(&mut v);
        assert!(!s.log || s.lo <= 0.0);
        assert!(s.hi < 1e3 && s.unit(500.0) > 0.4 && s.unit(500.0) < 0.6, "{s:?}");
        assert_eq!(s.unit(1e9), 1.0);
        // Positive values over five decades: logarithmic, each decade a fifth.
        let mut w: Vec<f64> = (0..=50).map(|i| 10f64.powf(i as f64 / 10.0)).collect();
        let s = Scale::of(&mut w);
        assert!(s.log && (s.unit(100.0) - 0.4).abs() < 1e-12, "{s:?}");
        // A constant field still has a range.
        let mut c = vec![2.0; 10];
        let s = Scale::of(&mut c);
        assert!(s.hi > s.lo);
    }
}
