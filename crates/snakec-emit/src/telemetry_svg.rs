//! telemetry.svg of `snakec monitor`: one panel per channel, the setpoint (grey) against
//! the measurement (blue) over the firmware's time, with every FAULT marked as a
//! labelled red vertical line in each panel. A pure function of the recorded rows.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// What the channels carry: pressure (rows in Pa, drawn in kPa) or the arm's cable
/// steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    Pressure,
    Steps,
}

/// One recorded telemetry row in SI: time in s, setpoints and measurements in Pa (or
/// steps), one value per channel.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub time_s: f64,
    pub set: Vec<f64>,
    pub meas: Vec<f64>,
}

/// A moment to mark, such as a FAULT: its time on the rows' clock and a short label.
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    pub time_s: f64,
    pub label: String,
}

const W: u32 = 900;
const PANEL_H: u32 = 200;
/// At most this many points per line: longer recordings are thinned evenly.
const MAX_POINTS: usize = 4000;

/// The plot. `title` names the robot and the recording.
pub fn svg(title: &str, quantity: Quantity, rows: &[Row], markers: &[Marker]) -> Result<String, String> {
    let channels = rows.iter().map(|r| r.set.len().min(r.meas.len())).max().unwrap_or(0);
    let mut buf = String::new();
    if channels == 0 {
        {
            let root = SVGBackend::with_string(&mut buf, (W, PANEL_H)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| e.to_string())?;
            root.titled(&format!("{title}: no telemetry recorded"), ("sans-serif", 16)).map_err(|e| e.to_string())?;
            root.present().map_err(|e| e.to_string())?;
        }
        return Ok(buf);
    }
    let (scale, unit) = match quantity {
        Quantity::Pressure => (1e-3, "kPa"),
        Quantity::Steps => (1.0, "steps"),
    };
    let stride = rows.len().div_ceil(MAX_POINTS).max(1);
    let shown: Vec<&Row> = rows.iter().step_by(stride).chain(rows.last().filter(|_| stride > 1)).collect();
    let finite = |v: f64| v.is_finite();
    let (mut t0, mut t1) = (f64::INFINITY, f64::NEG_INFINITY);
    for r in rows.iter().map(|r| r.time_s).chain(markers.iter().map(|m| m.time_s)).filter(|t| finite(*t)) {
        t0 = t0.min(r);
        t1 = t1.max(r);
    }
    if t1 - t0 < 1e-3 {
        t1 = t0 + 1.0;
    }
    let gap = gap_of(rows);
    let h = 40 + PANEL_H * channels as u32;
    {
        let root = SVGBackend::with_string(&mut buf, (W, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (head, body) = root.split_vertically(40);
        head.titled(&format!("{title}: setpoint (grey) and measured (blue), FAULTs in red"), ("sans-serif", 16))
            .map_err(|e| e.to_string())?;
        let panels = body.split_evenly((channels, 1));
        for (ch, area) in panels.iter().enumerate() {
            let value = |r: &Row, set: bool| {
                let v = if set { r.set.get(ch) } else { r.meas.get(ch) };
                v.map(|v| v * scale).filter(|v| v.is_finite())
            };
            let (mut y0, mut y1) = (0.0f64, f64::NEG_INFINITY);
            for v in rows.iter().flat_map(|r| [value(r, true), value(r, false)]).flatten() {
                y0 = y0.min(v);
                y1 = y1.max(v);
            }
            if !y1.is_finite() || y1 - y0 < 1e-6 {
                y1 = y0 + 1.0;
            }
            let pad = 0.08 * (y1 - y0);
            let (y0, y1) = (if y0 < 0.0 { y0 - pad } else { y0 }, y1 + pad);
            let mut chart = ChartBuilder::on(area)
                .caption(format!("channel {ch}"), ("sans-serif", 14))
                .margin(10)
                .x_label_area_size(30)
                .y_label_area_size(60)
                .build_cartesian_2d(t0..t1, y0..y1)
                .map_err(|e| e.to_string())?;
            chart.configure_mesh().x_desc("t (s)").y_desc(unit).draw().map_err(|e| e.to_string())?;
            for m in markers.iter().filter(|m| m.time_s.is_finite()) {
                chart
                    .draw_series(LineSeries::new([(m.time_s, y0), (m.time_s, y1)], RED.stroke_width(1)))
                    .map_err(|e| e.to_string())?;
                let label: String = m.label.chars().take(40).collect();
                // Beside the line, on the side with room: left of a late FAULT.
                let side = if m.time_s > 0.5 * (t0 + t1) { HPos::Right } else { HPos::Left };
                let style = ("sans-serif", 11).into_font().color(&RED).pos(Pos::new(side, VPos::Top));
                chart.draw_series([Text::new(label, (m.time_s, y1), style)]).map_err(|e| e.to_string())?;
            }
            for (set, style) in [(true, RGBColor(150, 150, 150).stroke_width(2)), (false, BLUE.stroke_width(1))] {
                let pts: Vec<(f64, f64)> =
                    shown.iter().filter_map(|r| value(r, set).map(|v| (r.time_s, v))).filter(|p| finite(p.0)).collect();
                for run in segments(&pts, gap) {
                    chart.draw_series(LineSeries::new(run.iter().copied(), style)).map_err(|e| e.to_string())?;
                }
            }
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(buf)
}

/// A pause in the telemetry that the lines do not bridge (the firmware sends none while
/// stopped): longer than 1 s and than five times the usual interval.
fn gap_of(rows: &[Row]) -> f64 {
    let mut dts: Vec<f64> =
        rows.windows(2).map(|w| w[1].time_s - w[0].time_s).filter(|d| d.is_finite() && *d > 0.0).collect();
    if dts.is_empty() {
        return 1.0;
    }
    dts.sort_by(f64::total_cmp);
    (5.0 * dts[dts.len() / 2]).max(1.0)
}

/// The points split where time jumps by more than `gap`.
fn segments(pts: &[(f64, f64)], gap: f64) -> Vec<&[(f64, f64)]> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..pts.len() {
        if pts[i].0 - pts[i - 1].0 > gap {
            out.push(&pts[start..i]);
            start = i;
        }
    }
    if start < pts.len() {
        out.push(&pts[start..]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows() -> Vec<Row> {
        (0..50)
            .map(|i| {
                let t = i as f64 * 0.1;
                Row { time_s: t, set: vec![20e3, 0.0], meas: vec![20e3 * (1.0 - (-t).exp()), 1e3] }
            })
            .collect()
    }

    #[test]
    fn one_panel_per_channel_with_the_faults_labelled() {
        let m = [Marker { time_s: 2.5, label: "FAULT leak on channel 1".into() }];
        let s = svg("snake6", Quantity::Pressure, &rows(), &m).unwrap();
        assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
        assert_eq!(s.matches("channel 0").count(), 1);
        assert!(s.contains("channel 1"));
        assert!(s.contains("FAULT leak on channel 1"));
        assert!(s.contains("kPa"));
        // The setpoint of 20 kPa is drawn in kPa: the axis reaches 20, not 20000.
        assert!(!s.contains(">20000<"));
        let two = svg("snake6", Quantity::Pressure, &rows(), &[]).unwrap();
        assert!(!two.contains("FAULT leak"));
    }

    #[test]
    fn an_empty_recording_still_gives_a_plot_that_says_so() {
        let s = svg("arm2", Quantity::Steps, &[], &[]).unwrap();
        assert!(s.contains("no telemetry recorded") && s.contains("</svg>"));
    }

    #[test]
    fn a_pause_in_the_telemetry_is_not_bridged() {
        let mut r: Vec<Row> =
            (0..10).map(|i| Row { time_s: i as f64 * 0.1, set: vec![1.0], meas: vec![1.0] }).collect();
        r.extend((0..10).map(|i| Row { time_s: 5.0 + i as f64 * 0.1, set: vec![1.0], meas: vec![1.0] }));
        let gap = gap_of(&r);
        assert!((1.0..4.0).contains(&gap), "{gap}");
        let pts: Vec<(f64, f64)> = r.iter().map(|r| (r.time_s, r.set[0])).collect();
        let runs = segments(&pts, gap);
        assert_eq!(runs.iter().map(|s| s.len()).collect::<Vec<_>>(), [10, 10]);
    }

    #[test]
    fn long_recordings_are_thinned() {
        let many: Vec<Row> =
            (0..100_000).map(|i| Row { time_s: i as f64 * 1e-3, set: vec![1.0], meas: vec![2.0] }).collect();
        let s = svg("x", Quantity::Steps, &many, &[]).unwrap();
        assert!(s.len() < 400_000, "{} bytes", s.len());
    }
}
