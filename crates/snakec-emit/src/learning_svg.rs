//! Learning curves as SVG (`snakec train`, and the chapter 4 reproductions): panels
//! stacked vertically, each a set of series; a series with several runs (seeds) is
//! drawn as their mean with a band of ± one standard deviation, as in Figs 4.2 and 4.6;
//! and COM trajectories to targets, as in Fig 4.9.

use plotters::prelude::*;

/// One curve: its runs share their x values (the first run's are used).
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub label: String,
    pub runs: Vec<Vec<(f64, f64)>>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    pub y_label: String,
    pub series: Vec<Series>,
}

const W: u32 = 900;
const PANEL_H: u32 = 260;

/// The mean of each window of `w` values ending at each index (shorter at the start):
/// the dissertation's moving window.
pub fn moving_average(ys: &[f64], w: usize) -> Vec<f64> {
    let w = w.max(1);
    let mut out = Vec::with_capacity(ys.len());
    let mut sum = 0.0;
    for i in 0..ys.len() {
        sum += ys[i];
        if i >= w {
            sum -= ys[i - w];
        }
        out.push(sum / (i + 1).min(w) as f64);
    }
    out
}

/// Mean and standard deviation across runs at each shared x.
fn mean_band(runs: &[Vec<(f64, f64)>]) -> Vec<(f64, f64, f64)> {
    let n = runs.iter().map(Vec::len).min().unwrap_or(0);
    (0..n)
        .map(|i| {
            let ys: Vec<f64> = runs.iter().map(|r| r[i].1).collect();
            let m = ys.iter().sum::<f64>() / ys.len() as f64;
            let var = ys.iter().map(|y| (y - m).powi(2)).sum::<f64>() / ys.len() as f64;
            (runs[0][i].0, m, var.sqrt())
        })
        .collect()
}

/// An epoch tick without plotters' ".0": epochs are whole numbers.
fn whole(v: &f64) -> String {
    if v.fract() == 0.0 {
        format!("{v:.0}")
    } else {
        format!("{v}")
    }
}

pub fn svg(title: &str, x_label: &str, panels: &[Panel]) -> Result<String, String> {
    let mut buf = String::new();
    {
        let h = 40 + PANEL_H * panels.len().max(1) as u32;
        let root = SVGBackend::with_string(&mut buf, (W, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (head, body) = root.split_vertically(40);
        head.titled(title, ("sans-serif", 16)).map_err(|e| e.to_string())?;
        for (panel, area) in panels.iter().zip(body.split_evenly((panels.len().max(1), 1)).iter()) {
            let bands: Vec<Vec<(f64, f64, f64)>> = panel.series.iter().map(|s| mean_band(&s.runs)).collect();
            let pts = || bands.iter().flatten();
            let x0 = pts().map(|p| p.0).fold(f64::INFINITY, f64::min);
            let x1 = pts().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
            let y0 = pts().map(|p| p.1 - p.2).fold(f64::INFINITY, f64::min);
            let y1 = pts().map(|p| p.1 + p.2).fold(f64::NEG_INFINITY, f64::max);
            let (x0, x1) = if x0.is_finite() && x1 > x0 { (x0, x1) } else { (0.0, 1.0) };
            let (y0, y1) =
                if y0.is_finite() && y1 > y0 { (y0, y1 + 0.05 * (y1 - y0)) } else { (y0.min(0.0), y0.max(0.0) + 1.0) };
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(36)
                .y_label_area_size(64)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .x_label_formatter(&whole)
                .y_desc(panel.y_label.as_str())
                .draw()
                .map_err(|e| e.to_string())?;
            for (i, (s, band)) in panel.series.iter().zip(&bands).enumerate() {
                let colour = Palette99::pick(i).to_rgba();
                if s.runs.len() > 1 {
                    let poly: Vec<(f64, f64)> = band
                        .iter()
                        .map(|p| (p.0, p.1 + p.2))
                        .chain(band.iter().rev().map(|p| (p.0, p.1 - p.2)))
                        .collect();
                    chart
                        .draw_series(std::iter::once(Polygon::new(poly, colour.mix(0.18).filled())))
                        .map_err(|e| e.to_string())?;
                }
                chart
                    .draw_series(LineSeries::new(band.iter().map(|p| (p.0, p.1)), colour.stroke_width(2)))
                    .map_err(|e| e.to_string())?
                    .label(s.label.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::LowerRight)
                .draw()
                .map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(buf)
}

/// One trajectory of the COM to its target, for [`paths`].
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    pub label: String,
    pub xy: Vec<(f64, f64)>,
    pub target: (f64, f64),
    /// The target's neighbourhood, m.
    pub radius: f64,
}

/// COM trajectories from the origin (Fig 4.9): each path in its colour, its target as a
/// circle of the success radius, equal scales on both axes.
pub fn paths(title: &str, runs: &[Path]) -> Result<String, String> {
    let pts = || runs.iter().flat_map(|r| r.xy.iter().copied().chain([r.target, (0.0, 0.0)]));
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (x, y) in pts().filter(|p| p.0.is_finite() && p.1.is_finite()) {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let pad = 0.1 * (x1 - x0).max(y1 - y0).max(0.1);
    let (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    // Equal scales: the plot's aspect follows the data's.
    let w = W;
    let h = (((y1 - y0) / (x1 - x0)) * (w as f64 - 80.0) + 100.0).clamp(250.0, 900.0) as u32;
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        chart.configure_mesh().x_desc("x (m)").y_desc("y (m)").draw().map_err(|e| e.to_string())?;
        for (i, r) in runs.iter().enumerate() {
            let colour = Palette99::pick(i).to_rgba();
            chart
                .draw_series(LineSeries::new(r.xy.iter().copied(), colour.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(r.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
            let ring: Vec<(f64, f64)> = (0..=48)
                .map(|k| std::f64::consts::TAU * k as f64 / 48.0)
                .map(|a| (r.target.0 + r.radius * a.cos(), r.target.1 + r.radius * a.sin()))
                .collect();
            chart
                .draw_series(std::iter::once(PathElement::new(ring, colour.stroke_width(1))))
                .map_err(|e| e.to_string())?;
        }
        chart.draw_series(std::iter::once(Circle::new((0.0, 0.0), 4, BLACK.filled()))).map_err(|e| e.to_string())?;
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_moving_average_is_the_window_mean() {
        assert_eq!(moving_average(&[1.0, 3.0, 5.0, 7.0], 2), vec![1.0, 2.0, 4.0, 6.0]);
    }

    #[test]
    fn a_band_is_the_mean_and_spread_of_the_seeds() {
        let b = mean_band(&[vec![(0.0, 1.0), (1.0, 2.0)], vec![(0.0, 3.0), (1.0, 2.0)]]);
        assert_eq!(b, vec![(0.0, 2.0, 1.0), (1.0, 2.0, 0.0)]);
    }

    #[test]
    fn curves_render_with_their_labels() {
        let p = Panel {
            y_label: "success rate".into(),
            series: vec![Series { label: "DQN+BER".into(), runs: vec![vec![(0.0, 0.0), (10.0, 1.0)]] }],
        };
        let s = svg("bit flip", "epoch", &[p]).unwrap();
        assert!(s.contains("DQN+BER") && s.contains("success rate") && s.contains("<svg"));
    }
}
