//! The trajectory of a simulation run ([`snakec_core::model::simulate`]) as the three
//! files `snakec simulate` writes: a CSV with one row per step (SI), an SVG of the
//! motion, and a JSON summary.
//!
//! - planar: `t,x,y,heading,vb_x,vb_y,omega` (COM; heading = mean tangent angle θ̄,
//!   body-frame COM velocity, ω = dθ̄/dt); the SVG draws the COM path over the body once
//!   per period; the summary is model.json's `serpentine` block plus the run's length;
//! - spiral: `t,x,y,heading,roll` with x along the pipe axis (towards the head), y = 0,
//!   heading = 0 (the spiral's axis is the pipe's) and `roll` the rotation about the
//!   axis; the SVG plots x and roll against time;
//! - arm: `t`, the target and tip positions, the error, each section's bend and
//!   direction and each cable's length (empty where the statics has no solution); the
//!   SVG shows the paths from above and the error against time.

use super::model_json;
use super::num::{self, r};
use plotters::prelude::*;
use serde_json::{json, Value};
use snakec_core::model::arm::TrackPoint;
use snakec_core::model::serpentine::State;
use snakec_core::model::simulate::{ArmRun, PlanarRun, Run, SpiralRun};
use snakec_core::model::Instance;
use std::fmt::Write;

/// A run's files: (CSV, SVG, JSON summary).
pub struct Files {
    pub csv: String,
    pub svg: String,
    pub json: String,
}

/// Formats a run of `inst`.
pub fn files(inst: &Instance, run: &Run) -> Result<Files, String> {
    let (csv, svg) = match run {
        Run::Planar(p) => (planar_csv(p), plot_planar(&p.samples, &p.snapshots)?),
        Run::Spiral(s) => (spiral_csv(s), plot_spiral(&s.rows)?),
        Run::Arm(a) => (arm_csv(a), plot_arm(&a.points)?),
    };
    Ok(Files { csv, svg, json: summary(inst, run) })
}

/// The run's JSON summary (the third file), on its own for library users.
pub fn summary(inst: &Instance, run: &Run) -> String {
    num::json(&match run {
        Run::Planar(p) => planar_summary(inst, p),
        Run::Spiral(s) => spiral_summary(inst, s),
        Run::Arm(a) => arm_summary(inst, a),
    })
}

fn planar_csv(p: &PlanarRun) -> String {
    let mut csv = String::from("t,x,y,heading,vb_x,vb_y,omega\n");
    for s in &p.samples {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{}",
            r(s.t),
            r(s.x),
            r(s.y),
            r(s.heading),
            r(s.vb[0]),
            r(s.vb[1]),
            r(s.omega)
        );
    }
    csv
}

/// model.json's serpentine summary, with the run's own length and resolution.
fn planar_summary(inst: &Instance, p: &PlanarRun) -> Value {
    let mut m = model_json::serpentine(inst, &p.summary);
    m.insert("robot".into(), json!(inst.design.name));
    m.insert("model".into(), json!("serpentine COM dynamics, eq 4.3-4.8 (Hu et al. 2009)"));
    m.insert("periods".into(), json!(p.periods));
    m.insert("steps_per_period".into(), json!(p.steps_per_period));
    m.insert("body_points".into(), json!(p.body_points));
    m.insert("averaged_over_periods".into(), json!([p.periods / 2, p.periods]));
    Value::Object(m)
}

fn spiral_csv(s: &SpiralRun) -> String {
    let mut csv = String::from("t,x,y,heading,roll\n");
    for &[t, x, roll] in &s.rows {
        let _ = writeln!(csv, "{},{},0,0,{}", r(t), r(x), r(roll));
    }
    csv
}

fn spiral_summary(inst: &Instance, s: &SpiralRun) -> Value {
    let sp = inst.spiral.as_ref();
    let pitch = sp.map(|sp| sp.pitch).filter(|p| p.is_finite());
    json!({
        "robot": inst.design.name,
        "model": "spiral in-pipe kinematics, eq 5.26-5.27: v = 2*pi*r/T*cos(theta) along the axis; rotation about the axis = 2*pi*r/T*sin(theta)/R",
        "periods": s.periods,
        "steps_per_period": s.steps_per_period,
        "travel_angle_deg": sp.map(|sp| num::deg(sp.travel_angle)),
        "speed_m_per_s": r(s.in_pipe.speed),
        "roll_rate_rad_per_s": r(s.in_pipe.roll_rate),
        "contact_radius_m": r(s.in_pipe.contact_radius),
        "pipe_contact": s.in_pipe.contact,
        "pitch_m": pitch.map(r),
    })
}

fn arm_csv(a: &ArmRun) -> String {
    let mut csv = String::from("t,target_x,target_y,target_z,tip_x,tip_y,tip_z,error");
    for s in 1..=a.sections {
        let _ = write!(csv, ",bend_{s},direction_{s}");
    }
    for s in 1..=a.sections {
        for c in 1..=a.cables_per_section {
            let _ = write!(csv, ",cable_{s}_{c}");
        }
    }
    csv.push('\n');
    for (((t, xd, tip), bends), cables) in a.points.iter().zip(&a.bends).zip(&a.cables) {
        let e = (xd - tip).norm();
        let _ = write!(
            csv,
            "{},{},{},{},{},{},{},{}",
            r(*t),
            r(xd.x),
            r(xd.y),
            r(xd.z),
            r(tip.x),
            r(tip.y),
            r(tip.z),
            r(e)
        );
        for (b, g) in bends {
            let _ = write!(csv, ",{},{}", r(*b), r(*g));
        }
        match cables {
            Some(c) => c.iter().for_each(|l| {
                let _ = write!(csv, ",{}", r(*l));
            }),
            None => csv.push_str(&",".repeat(a.sections * a.cables_per_section)),
        }
        csv.push('\n');
    }
    csv
}

fn arm_summary(inst: &Instance, a: &ArmRun) -> Value {
    json!({
        "robot": inst.design.name,
        "model": "IK tracking, eq 6.22-6.27 with a least-bend null-space term; cable lengths from the immersed-cable statics, eq 6.1-6.21",
        "trajectory": a.path,
        "periods": a.periods,
        "samples": a.points.len(),
        "max_error_m": r(a.max_error),
        "rms_error_m": r(a.rms_error),
        "samples_without_statics": a.samples_without_statics(),
    })
}

/// The target (grey) and tip (blue) paths seen from above, in mm, equal scales (top),
/// and the tip error against time in the unit its size reads best in (bottom).
fn plot_arm(pts: &[TrackPoint]) -> Result<String, String> {
    let (w, h) = (800u32, 1100u32);
    let xy = |v: &nalgebra::Vector3<f64>| (v.x * 1e3, v.y * 1e3);
    let all: Vec<(f64, f64)> = pts.iter().flat_map(|(_, a, b)| [xy(a), xy(b)]).collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in &all {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let span = (x1 - x0).max(y1 - y0).max(1.0) * 1.1;
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let t1 = pts.last().map_or(1.0, |p| p.0).max(1e-9);
    let worst = pts.iter().map(|(_, a, b)| (a - b).norm()).fold(0.0f64, f64::max);
    let (unit, per_m) = length_unit(worst);
    let err: Vec<(f64, f64)> = pts.iter().map(|(t, a, b)| (*t, (a - b).norm() * per_m)).collect();
    let e1 = (worst * per_m).max(1e-3) * 1.1;
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (top, bottom) = root.split_vertically(820);
        let mut chart = ChartBuilder::on(&top)
            .caption("tip path from above: target (grey), tip (blue)", ("sans-serif", 16))
            .margin(20)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(cx - span / 2.0..cx + span / 2.0, cy - span / 2.0..cy + span / 2.0)
            .map_err(|e| e.to_string())?;
        chart.configure_mesh().x_desc("x (mm)").y_desc("y (mm)").draw().map_err(|e| e.to_string())?;
        chart
            .draw_series(LineSeries::new(pts.iter().map(|p| xy(&p.1)), RGBColor(160, 160, 160).stroke_width(4)))
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(LineSeries::new(pts.iter().map(|p| xy(&p.2)), BLUE.stroke_width(1)))
            .map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(&bottom)
            .caption(format!("tip error, up to {:.3} {unit}", worst * per_m), ("sans-serif", 16))
            .margin(20)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..t1, 0.0..e1)
            .map_err(|e| e.to_string())?;
        chart.configure_mesh().x_desc("t (s)").y_desc(format!("error ({unit})")).draw().map_err(|e| e.to_string())?;
        chart.draw_series(LineSeries::new(err, RED.stroke_width(2))).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(buf)
}

/// The unit a length of this size reads best in, and how many of it make a metre.
fn length_unit(worst: f64) -> (&'static str, f64) {
    match worst {
        w if w < 1e-3 => ("µm", 1e6),
        w if w < 1.0 => ("mm", 1e3),
        _ => ("m", 1.0),
    }
}

/// Position along the pipe (top, mm) and rotation about its axis (bottom, deg) against
/// time.
fn plot_spiral(rows: &[[f64; 3]]) -> Result<String, String> {
    let (w, h) = (800u32, 640u32);
    let t1 = rows.last().map_or(1.0, |r| r[0]).max(1e-9);
    let span = |f: &dyn Fn(&[f64; 3]) -> f64| {
        let (lo, hi) = rows.iter().map(f).fold((0.0f64, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        if hi - lo < 1e-9 {
            (lo - 1.0, hi + 1.0)
        } else {
            (lo, hi)
        }
    };
    let (x0, x1) = span(&|r| r[1] * 1e3);
    let (r0, r1) = span(&|r| r[2].to_degrees());
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (top, bottom) = root.split_vertically(h / 2);
        for (area, (lo, hi), f, colour, title, ydesc) in [
            (
                &top,
                (x0, x1),
                (&|r: &[f64; 3]| r[1] * 1e3) as &dyn Fn(&[f64; 3]) -> f64,
                BLUE,
                "position along the pipe axis",
                "x (mm)",
            ),
            (&bottom, (r0, r1), &|r: &[f64; 3]| r[2].to_degrees(), RED, "rotation about the pipe axis", "roll (deg)"),
        ] {
            let mut chart = ChartBuilder::on(area)
                .caption(title, ("sans-serif", 16))
                .margin(20)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(0.0..t1, lo..hi)
                .map_err(|e| e.to_string())?;
            chart.configure_mesh().x_desc("t (s)").y_desc(ydesc).draw().map_err(|e| e.to_string())?;
            chart
                .draw_series(LineSeries::new(rows.iter().map(|r| (r[0], f(r))), colour.stroke_width(2)))
                .map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(buf)
}

/// A chart of the floor seen from above, fitted around `pts` (enlarged by `pad`), with
/// equal scales and axes in metres; the planar plots of `simulate` and `navigate` share it.
pub(crate) fn floor_chart<'a, DB: DrawingBackend + 'a>(
    root: &'a DrawingArea<DB, plotters::coord::Shift>,
    caption: &str,
    pts: impl Iterator<Item = [f64; 2]>,
    pad: f64,
) -> Result<
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>,
    String,
> {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for [x, y] in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let span = (x1 - x0).max(y1 - y0).max(1e-3) * pad;
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(root)
        .caption(caption, ("sans-serif", 16))
        .margin(20)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(cx - span / 2.0..cx + span / 2.0, cy - span / 2.0..cy + span / 2.0)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(225, 225, 225))
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(chart)
}

/// The COM path (blue) over the body once per period (grey, the head a red dot), on a
/// 0.1 m grid, equal scales, with labelled axes in metres.
fn plot_planar(samples: &[State], snapshots: &[Vec<[f64; 2]>]) -> Result<String, String> {
    let pts = samples.iter().map(|s| [s.x, s.y]).chain(snapshots.iter().flatten().copied());
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (800, 840)).into_drawing_area();
        let caption = "COM path (blue); body once per period (grey, red dot = head)";
        let mut chart = floor_chart(&root, caption, pts, 1.1)?;
        for body in snapshots {
            chart
                .draw_series(LineSeries::new(
                    body.iter().map(|p| (p[0], p[1])),
                    RGBColor(150, 150, 150).stroke_width(2),
                ))
                .map_err(|e| e.to_string())?;
            // The head end, so the direction of travel can be read off.
            if let Some(hd) = body.last() {
                chart
                    .draw_series(std::iter::once(Circle::new((hd[0], hd[1]), 3, RGBColor(200, 60, 60).filled())))
                    .map_err(|e| e.to_string())?;
            }
        }
        chart
            .draw_series(LineSeries::new(samples.iter().map(|s| (s.x, s.y)), BLUE.stroke_width(2)))
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(buf)
}
