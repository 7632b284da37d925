//! plots/waveforms.svg: every channel over one period, as the firmware tables command
//! it, drawn with plotters' SVG backend. Pneumatic robots: each air path's gauge
//! pressure (clamped to the design's maximum), forward wave solid and backward wave
//! dashed. Cable arm: each cable's length change from straight over the pose cycle.

use super::Artifact;
use plotters::prelude::*;
use snakec_core::design::Body;
use snakec_core::model::cable_steps::CableTimeline;
use snakec_core::model::waveform::DriveTables;
use snakec_core::model::Instance;

/// Okabe-Ito colours, colour-blind safe, in channel order.
const COLOURS: &[RGBColor] = &[
    RGBColor(0xE6, 0x9F, 0x00),
    RGBColor(0x56, 0xB4, 0xE9),
    RGBColor(0x00, 0x9E, 0x73),
    RGBColor(0xCC, 0x79, 0xA7),
    RGBColor(0x00, 0x72, 0xB2),
    RGBColor(0xD5, 0x5E, 0x00),
];

/// What to draw: solid curves, optional dashed ones, per channel.
struct Plot {
    title: String,
    y_desc: &'static str,
    period: f64,
    solid: Vec<Vec<(f64, f64)>>,
    dashed: Vec<Vec<(f64, f64)>>,
    labels: Vec<String>,
}

fn draw<'a>(p: &Plot, svg: &'a mut String) -> Result<(), Box<dyn std::error::Error + 'a>> {
    let root = SVGBackend::with_string(svg, (760, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let ys = p.solid.iter().chain(&p.dashed).flatten().map(|&(_, y)| y);
    let (lo, hi) = ys.fold((0.0f64, 1.0f64), |(a, b), y| (a.min(y), b.max(y)));
    let pad = 0.1 * (hi - lo);
    let mut chart = ChartBuilder::on(&root)
        .caption(&p.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..p.period, (lo - if lo < 0.0 { pad } else { 0.0 })..(hi + pad))?;
    chart.configure_mesh().x_desc("t (s)").y_desc(p.y_desc).light_line_style(WHITE.mix(0.0)).draw()?;
    for (ch, curve) in p.solid.iter().enumerate() {
        let colour = COLOURS[ch % COLOURS.len()];
        chart
            .draw_series(LineSeries::new(curve.clone(), colour.stroke_width(2)))?
            .label(p.labels[ch].clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
        if let Some(d) = p.dashed.get(ch) {
            chart.draw_series(DashedLineSeries::new(d.clone(), 6, 4, colour.stroke_width(1)))?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    root.present()?;
    Ok(())
}

/// The table samples joined by straight lines (the firmware interpolates linearly
/// between them), the cycle closed at t = T.
fn closed(samples: &[f64], period: f64, scale: f64) -> Vec<(f64, f64)> {
    let n = samples.len();
    (0..=n).map(|j| (j as f64 * period / n.max(1) as f64, samples[j % n.max(1)] * scale)).collect()
}

fn pressures(name: &str, tables: &DriveTables) -> Plot {
    let n = tables.forward.len();
    Plot {
        title: format!("{name}: channel pressures over one period (dashed: backward)"),
        y_desc: "gauge pressure (kPa)",
        period: tables.period,
        solid: tables.forward.iter().map(|s| closed(s, tables.period, 1e-3)).collect(),
        dashed: tables.backward.iter().map(|s| closed(s, tables.period, 1e-3)).collect(),
        labels: (0..n).map(|ch| format!("channel {ch} (path {})", ch + 1)).collect(),
    }
}

fn cables(name: &str, tl: &CableTimeline, per_section: usize) -> Plot {
    let n = tl.lengths.len();
    Plot {
        title: match tl.model {
            "statics" => format!("{name}: cable length change along the trajectory (IK, immersed-cable statics)"),
            _ => format!("{name}: cable length change over one cycle (eq 6.28 baseline)"),
        },
        y_desc: "length change (mm)",
        period: tl.period,
        // Close the cycle: the last point is the first one again at t = T.
        solid: tl.lengths.iter().map(|l| closed(l, tl.period, 1e3)).collect(),
        dashed: Vec::new(),
        labels: (0..n)
            .map(|c| format!("cable {c} (section {}, cable {})", c / per_section + 1, c % per_section + 1))
            .collect(),
    }
}

pub fn emit(inst: &Instance, out: &mut Vec<Artifact>) {
    let d = &inst.design;
    let plot = match (&inst.tables, &inst.cables, &d.body) {
        (Some(tables), _, _) => pressures(&d.name, tables),
        (None, Some(tl), Body::Arm(arm)) => cables(&d.name, tl, arm.cables),
        _ => return,
    };
    if plot.solid.iter().all(|c| c.is_empty()) {
        return;
    }
    let mut svg = String::new();
    if draw(&plot, &mut svg).is_ok() {
        out.push(Artifact::text("plots/waveforms.svg", svg));
    }
}
