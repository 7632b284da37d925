//! `snakec simulate FILE [--periods N] [-o traj.csv]`: runs the family's dynamic model
//! and writes a trajectory CSV, an SVG of it and a JSON summary.
//!
//! Planar designs run the serpentine COM dynamics (eq 4.3–4.8), driven by the air-path
//! map and waveform (or the prescribed curvature wave). The CSV has one row per time
//! step: `t,x,y,heading` (SI, COM; heading = mean tangent angle θ̄) then the body-frame
//! COM velocity `vb_x,vb_y` and `omega` = dθ̄/dt. Beside it go `<stem>.svg` (COM path and
//! the body once per period) and `<stem>.json` (speed and turning rate).
//!
//! Spiral designs run the in-pipe kinematics of eq 5.26–5.27 ([`spiral_pipe`]): the
//! CSV is `t,x,y,heading,roll` with x along the pipe axis (towards the head), y = 0 and
//! heading = 0 (the spiral's axis is the pipe's), and `roll` = the rotation about the
//! axis, rad. The SVG plots x and roll against time.
//!
//! Arm designs track their `[arm.trajectory]` with the IK (eq 6.22–6.27), lap after lap
//! (a line out and back): the CSV is `t`, the target and tip positions, the error, each
//! section's bend and direction and each cable's length from the immersed-cable statics
//! (m; empty where the statics has no solution). The SVG shows the paths from above and
//! the error against time.

use super::{load_sources, print_diagnostics, progress_bar, usage_error, DesignOpts, Exit};
use plotters::prelude::*;
use serde_json::json;
use snakec_core::design::{Body, Family};
use snakec_core::model::serpentine::{self, State};
use snakec_emit::num::{self, r};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// Design file
    pub file: PathBuf,
    /// Periods to simulate (default: the design's simulation.periods)
    #[arg(long)]
    pub periods: Option<usize>,
    /// Trajectory CSV (default: <design file stem>-trajectory.csv in the current folder)
    #[arg(short = 'o', long = "out")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub design: DesignOpts,
}

pub fn run(a: SimulateArgs) -> Exit {
    let (sources, file, overrides) = match load_sources(&a.file, &a.design) {
        Ok(x) => x,
        Err(e) => return usage_error(e),
    };
    let (inst, diags) = snakec_core::check(&sources, file, &overrides);
    print_diagnostics(&sources, &diags);
    let Some(inst) = inst else {
        eprintln!("{}: {}; nothing simulated", a.file.display(), snakec_core::diag::render::summary(&diags));
        return Exit::DesignErrors;
    };
    let d = &inst.design;
    match d.family {
        Family::Planar => {}
        Family::Spiral => return simulate_spiral(&a, &inst),
        Family::Arm => return simulate_arm(&a, &inst),
    }
    let Some(mut sim) = serpentine::for_design(d, inst.airpaths.as_ref()) else {
        return usage_error("this planar design has no curvature drive to simulate");
    };
    let (periods, steps) = match run_length(&a, d, d.simulation.steps_per_period) {
        Ok(x) => x,
        Err(exit) => return exit,
    };
    let dt = sim.params.period / steps as f64;
    // Run period by period so that the body can be drawn once per period.
    let mut samples = vec![sim.state];
    let mut snapshots = vec![sim.body_points()];
    let bar = progress_bar(periods as u64, "periods");
    for _ in 0..periods {
        for _ in 0..steps {
            sim.step(dt);
            samples.push(sim.state);
        }
        snapshots.push(sim.body_points());
        bar.inc(1);
    }
    bar.finish_and_clear();
    let starts: Vec<State> = (0..=periods).map(|p| samples[p * steps]).collect();
    let summary = serpentine::summarize(&starts, sim.params);

    let csv_path = a.out.unwrap_or_else(|| default_csv(&a.file));
    let svg_path = csv_path.with_extension("svg");
    let json_path = csv_path.with_extension("json");
    let mut csv = String::from("t,x,y,heading,vb_x,vb_y,omega\n");
    for s in &samples {
        csv.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            r(s.t),
            r(s.x),
            r(s.y),
            r(s.heading),
            r(s.vb[0]),
            r(s.vb[1]),
            r(s.omega)
        ));
    }
    let summary_json = json!({
        "robot": d.name,
        "model": "serpentine COM dynamics, eq 4.3-4.8 (Hu et al. 2009)",
        "inertia": d.simulation.inertia.as_str(),
        "periods": periods,
        "steps_per_period": steps,
        "body_points": sim.elements,
        "froude": r(summary.froude),
        "speed_m_per_s": r(summary.speed),
        "turning_rate_rad_per_s": if summary.turning_rate.abs() < 1e-9 { 0.0 } else { r(summary.turning_rate) },
        "travel_vs_heading_deg": num::deg(summary.travel_vs_heading),
        "averaged_over_periods": [periods / 2, periods],
        "friction": snakec_emit::model_json::ground_friction(d),
    });
    let svg = match plot(&samples, &snapshots) {
        Ok(s) => s,
        Err(e) => return usage_error(format!("cannot draw the trajectory: {e}")),
    };
    if let Err(exit) = write_all(&[(&csv_path, csv), (&svg_path, svg), (&json_path, num::json(&summary_json))]) {
        return exit;
    }
    eprintln!(
        "{}: {} periods, speed {:.4} m/s, turning {:+.4} rad/s, travel {:.0}° from the heading; wrote {}, {}, {}",
        d.name,
        periods,
        summary.speed,
        summary.turning_rate,
        summary.travel_vs_heading.to_degrees(),
        csv_path.display(),
        svg_path.display(),
        json_path.display()
    );
    Exit::Ok
}

/// In-pipe kinematics of a spiral design (eq 5.26-5.27): the contact points move at
/// 2πr/T along the tail tangent Σ_{0,s,x}; the component along the axis g_x is the
/// pipe speed v = 2πr/T·cos θ, and the component across it turns the robot about the
/// axis (the text under eq 5.26). We take that turn as a rigid rotation at the contact
/// radius R (eq 5.25's encapsulating radius, or D/2 in a pipe it is pressed into), so
/// Ω = 2πr/T·sin θ / R, with the sense of the tail's motion about the axis. Both
/// reverse with the phase (Fig 5.19-5.20).
pub struct SpiralPipe {
    pub speed: f64,
    pub roll_rate: f64,
    pub contact_radius: f64,
    /// False when a pipe is given and the spiral does not reach its wall (E0023).
    pub contact: bool,
}

pub fn spiral_pipe(d: &snakec_core::design::Design, sp: &snakec_core::model::spiral::SpiralModel) -> SpiralPipe {
    let sign = d.waveform.phase.sign();
    let u = std::f64::consts::TAU * sp.radius / d.waveform.period;
    let (a, p) = (sp.screw.axis, sp.screw.point);
    // Tail origin relative to the axis (p is the axis point nearest the tail origin).
    let rho = [-p[0], -p[1], -p[2]];
    // Σ_x = e_x; its part across the axis, and that part's sense about the axis.
    let perp = [1.0 - a[0] * a[0], -a[0] * a[1], -a[0] * a[2]];
    let cross =
        [rho[1] * perp[2] - rho[2] * perp[1], rho[2] * perp[0] - rho[0] * perp[2], rho[0] * perp[1] - rho[1] * perp[0]];
    let sense = (cross[0] * a[0] + cross[1] * a[1] + cross[2] * a[2]).signum();
    let encl = sp.encapsulation.max_over_arcs;
    let (contact_radius, contact) = match &sp.pipe {
        Some(pf) => (encl.min(0.5 * pf.diameter), pf.touches),
        None => (encl, true),
    };
    SpiralPipe {
        speed: sp.pipe_speed,
        roll_rate: sign * sense * u * sp.travel_angle.sin() / contact_radius.max(f64::MIN_POSITIVE),
        contact_radius,
        contact,
    }
}

fn simulate_spiral(a: &SimulateArgs, inst: &snakec_core::model::Instance) -> Exit {
    let d = &inst.design;
    let Some(sp) = &inst.spiral else { return usage_error("this spiral design has no spiral model") };
    let (periods, steps) = match run_length(a, d, d.simulation.steps_per_period) {
        Ok(x) => x,
        Err(exit) => return exit,
    };
    let k = spiral_pipe(d, sp);
    let dt = d.waveform.period / steps as f64;
    let rows: Vec<(f64, f64, f64)> = (0..=periods * steps)
        .map(|i| {
            let t = i as f64 * dt;
            (t, k.speed * t, k.roll_rate * t)
        })
        .collect();
    let csv_path = a.out.clone().unwrap_or_else(|| default_csv(&a.file));
    let svg_path = csv_path.with_extension("svg");
    let json_path = csv_path.with_extension("json");
    let mut csv = String::from("t,x,y,heading,roll\n");
    for &(t, x, roll) in &rows {
        csv.push_str(&format!("{},{},0,0,{}\n", r(t), r(x), r(roll)));
    }
    let summary_json = json!({
        "robot": d.name,
        "model": "spiral in-pipe kinematics, eq 5.26-5.27: v = 2*pi*r/T*cos(theta) along the axis; rotation about the axis = 2*pi*r/T*sin(theta)/R",
        "periods": periods,
        "steps_per_period": steps,
        "travel_angle_deg": num::deg(sp.travel_angle),
        "speed_m_per_s": r(k.speed),
        "roll_rate_rad_per_s": r(k.roll_rate),
        "contact_radius_m": r(k.contact_radius),
        "pipe_contact": k.contact,
        "pitch_m": if snakec_core::model::spiral::pitch(&sp.screw).is_finite() { json!(r(snakec_core::model::spiral::pitch(&sp.screw))) } else { serde_json::Value::Null },
    });
    let svg = match plot_spiral(&rows) {
        Ok(s) => s,
        Err(e) => return usage_error(format!("cannot draw the trajectory: {e}")),
    };
    if let Err(exit) = write_all(&[(&csv_path, csv), (&svg_path, svg), (&json_path, num::json(&summary_json))]) {
        return exit;
    }
    if !k.contact {
        eprintln!(
            "{}: warning: the spiral does not reach the pipe wall, so eq 5.27 assumes a contact it does not have",
            d.name
        );
    }
    eprintln!(
        "{}: {} periods in the pipe, speed {:.4} m/s along the axis, rotation {:+.4} rad/s about it; wrote {}, {}, {}",
        d.name,
        periods,
        k.speed,
        k.roll_rate,
        csv_path.display(),
        svg_path.display(),
        json_path.display()
    );
    Exit::Ok
}

/// IK tracking of an arm design's trajectory over `--periods` laps (eq 6.22-6.27 with
/// the least-bend null-space term, from the model's closed lap), with the cable lengths
/// of the immersed-cable statics (eq 6.1-6.21).
fn simulate_arm(a: &SimulateArgs, inst: &snakec_core::model::Instance) -> Exit {
    use snakec_core::model::arm;
    let d = &inst.design;
    let Body::Arm(body) = &d.body else { return usage_error("not an arm design") };
    let Some(tr) = &body.trajectory else {
        return usage_error(
            "this arm design has no [arm.trajectory] to track; add a circle or a line (see `snakec schema --markdown`)",
        );
    };
    let Some(track) = inst.arm.as_ref().and_then(|m| m.tracking.as_ref()) else {
        return usage_error("this arm design has no tracking model");
    };
    let per_lap = match tr {
        snakec_core::design::Trajectory::Circle { samples, .. } => *samples,
        snakec_core::design::Trajectory::Line { samples, .. } => 2 * *samples,
    };
    let (periods, _) = match run_length(a, d, per_lap) {
        Ok(x) => x,
        Err(exit) => return exit,
    };
    let kin = arm::Kin::of(body);
    let q0 = arm::config(&kin, &track.samples[0].bends);
    let (qs, pts) = arm::track_laps(&kin, tr, q0, periods);
    let p = arm::params(body);
    let m = 2 * body.sections;
    let mut csv = String::from("t,target_x,target_y,target_z,tip_x,tip_y,tip_z,error");
    for s in 1..=body.sections {
        csv.push_str(&format!(",bend_{s},direction_{s}"));
    }
    for s in 1..=body.sections {
        for c in 1..=body.cables {
            csv.push_str(&format!(",cable_{s}_{c}"));
        }
    }
    csv.push('\n');
    let (mut max_err, mut sq, mut no_statics) = (0.0f64, 0.0, 0usize);
    for (i, (t, xd, tip)) in pts.iter().enumerate() {
        let e = (xd - tip).norm();
        max_err = max_err.max(e);
        sq += e * e;
        csv.push_str(&format!(
            "{},{},{},{},{},{},{},{}",
            r(*t),
            r(xd.x),
            r(xd.y),
            r(xd.z),
            r(tip.x),
            r(tip.y),
            r(tip.z),
            r(e)
        ));
        let bd = arm::bends(&kin, &qs[i * m..(i + 1) * m]);
        for (b, g) in &bd {
            csv.push_str(&format!(",{},{}", r(*b), r(*g)));
        }
        match arm::cable_lengths(&p, &bd) {
            Ok(c) => c.statics.iter().flatten().for_each(|cs| csv.push_str(&format!(",{}", r(cs.length)))),
            Err(_) => {
                no_statics += 1;
                csv.push_str(&",".repeat(body.sections * body.cables));
            }
        }
        csv.push('\n');
    }
    let rms = (sq / pts.len().max(1) as f64).sqrt();
    let csv_path = a.out.clone().unwrap_or_else(|| default_csv(&a.file));
    let (svg_path, json_path) = (csv_path.with_extension("svg"), csv_path.with_extension("json"));
    let summary_json = json!({
        "robot": d.name,
        "model": "IK tracking, eq 6.22-6.27 with a least-bend null-space term; cable lengths from the immersed-cable statics, eq 6.1-6.21",
        "trajectory": match tr { snakec_core::design::Trajectory::Circle { .. } => "circle", _ => "line, out and back" },
        "periods": periods,
        "samples": pts.len(),
        "max_error_m": r(max_err),
        "rms_error_m": r(rms),
        "samples_without_statics": no_statics,
    });
    let svg = match plot_arm(&pts) {
        Ok(s) => s,
        Err(e) => return usage_error(format!("cannot draw the trajectory: {e}")),
    };
    if let Err(exit) = write_all(&[(&csv_path, csv), (&svg_path, svg), (&json_path, num::json(&summary_json))]) {
        return exit;
    }
    if no_statics > 0 {
        eprintln!(
            "{}: warning: the cable statics has no solution at {no_statics} samples; their cable columns are empty",
            d.name
        );
    }
    eprintln!(
        "{}: {} periods of IK tracking, tip error up to {:.3} mm (rms {:.3} mm); wrote {}, {}, {}",
        d.name,
        periods,
        max_err * 1e3,
        rms * 1e3,
        csv_path.display(),
        svg_path.display(),
        json_path.display()
    );
    Exit::Ok
}

/// The target (grey) and tip (blue) paths seen from above, in mm, equal scales (top),
/// and the tip error in µm against time (bottom).
fn plot_arm(pts: &[snakec_core::model::arm::TrackPoint]) -> Result<String, String> {
    let (w, h) = (800u32, 1000u32);
    let xy = |v: &nalgebra::Vector3<f64>| (v.x * 1e3, v.y * 1e3);
    let all: Vec<(f64, f64)> = pts.iter().flat_map(|(_, a, b)| [xy(a), xy(b)]).collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in &all {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let span = (x1 - x0).max(y1 - y0).max(1.0) * 1.1;
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let t1 = pts.last().map_or(1.0, |p| p.0).max(1e-9);
    let err: Vec<(f64, f64)> = pts.iter().map(|(t, a, b)| (*t, (a - b).norm() * 1e6)).collect();
    let e1 = err.iter().map(|e| e.1).fold(0.0f64, f64::max).max(1e-3) * 1.1;
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (top, bottom) = root.split_vertically(800);
        let mut chart = ChartBuilder::on(&top)
            .margin(30)
            .build_cartesian_2d(cx - span / 2.0..cx + span / 2.0, cy - span / 2.0..cy + span / 2.0)
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(LineSeries::new(pts.iter().map(|p| xy(&p.1)), RGBColor(160, 160, 160).stroke_width(4)))
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(LineSeries::new(pts.iter().map(|p| xy(&p.2)), BLUE.stroke_width(1)))
            .map_err(|e| e.to_string())?;
        let mut chart =
            ChartBuilder::on(&bottom).margin(30).build_cartesian_2d(0.0..t1, 0.0..e1).map_err(|e| e.to_string())?;
        chart.draw_series(LineSeries::new([(0.0, 0.0), (t1, 0.0)], BLACK)).map_err(|e| e.to_string())?;
        chart.draw_series(LineSeries::new(err, RED.stroke_width(2))).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    let legend = format!(
        "<text x=\"24\" y=\"18\" font-family=\"sans-serif\" font-size=\"13\">from above: target (grey) and tip (blue), {span:.0} mm across</text>\n<text x=\"24\" y=\"818\" font-family=\"sans-serif\" font-size=\"13\">tip error (red, 0 to {e1:.2} µm) over 0 to {t1:.1} s</text>\n"
    );
    Ok(with_legend(buf, &legend))
}

/// Position along the pipe (top, mm) and rotation about its axis (bottom, deg) against
/// time. Text is added as plain SVG (plotters has no font backend here).
fn plot_spiral(rows: &[(f64, f64, f64)]) -> Result<String, String> {
    let (w, h) = (800u32, 600u32);
    let t1 = rows.last().map_or(1.0, |r| r.0).max(1e-9);
    let span = |f: &dyn Fn(&(f64, f64, f64)) -> f64| {
        let (lo, hi) = rows.iter().map(f).fold((0.0f64, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        if hi - lo < 1e-9 {
            (lo - 1.0, hi + 1.0)
        } else {
            (lo, hi)
        }
    };
    let (x0, x1) = span(&|r| r.1 * 1e3);
    let (r0, r1) = span(&|r| r.2.to_degrees());
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (top, bottom) = root.split_vertically(h / 2);
        for (area, (lo, hi), f, colour) in [
            (&top, (x0, x1), (&|r: &(f64, f64, f64)| r.1 * 1e3) as &dyn Fn(&(f64, f64, f64)) -> f64, BLUE),
            (&bottom, (r0, r1), &|r: &(f64, f64, f64)| r.2.to_degrees(), RED),
        ] {
            let mut chart =
                ChartBuilder::on(area).margin(30).build_cartesian_2d(0.0..t1, lo..hi).map_err(|e| e.to_string())?;
            chart.draw_series(LineSeries::new([(0.0, lo), (t1, lo)], BLACK)).map_err(|e| e.to_string())?;
            chart.draw_series(LineSeries::new([(0.0, lo), (0.0, hi)], BLACK)).map_err(|e| e.to_string())?;
            chart
                .draw_series(LineSeries::new(rows.iter().map(|r| (r.0, f(r))), colour.stroke_width(2)))
                .map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    let legend = format!(
        "<text x=\"24\" y=\"18\" font-family=\"sans-serif\" font-size=\"13\">position along the pipe axis (blue, {x0:.1} to {x1:.1} mm) over 0 to {t1:.1} s</text>\n<text x=\"24\" y=\"318\" font-family=\"sans-serif\" font-size=\"13\">rotation about the axis (red, {r0:.1} to {r1:.1} deg)</text>\n"
    );
    Ok(with_legend(buf, &legend))
}

/// The COM path (blue) over the body once per period (grey), on a 0.1 m grid, equal
/// scales. No text is drawn by plotters (it needs a font backend); a legend is added
/// as plain SVG.
fn plot(samples: &[State], snapshots: &[Vec<[f64; 2]>]) -> Result<String, String> {
    let pts = samples.iter().map(|s| [s.x, s.y]).chain(snapshots.iter().flatten().copied());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for [x, y] in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let span = (x1 - x0).max(y1 - y0).max(1e-3) * 1.1;
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (w, h) = (800u32, 800u32);
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(&root)
            .margin(20)
            .build_cartesian_2d(cx - span / 2.0..cx + span / 2.0, cy - span / 2.0..cy + span / 2.0)
            .map_err(|e| e.to_string())?;
        let step = 0.1;
        let grid = RGBColor(230, 230, 230);
        let mut g = ((cx - span / 2.0) / step).ceil() * step;
        while g <= cx + span / 2.0 {
            chart
                .draw_series(LineSeries::new([(g, cy - span / 2.0), (g, cy + span / 2.0)], grid))
                .map_err(|e| e.to_string())?;
            g += step;
        }
        let mut g = ((cy - span / 2.0) / step).ceil() * step;
        while g <= cy + span / 2.0 {
            chart
                .draw_series(LineSeries::new([(cx - span / 2.0, g), (cx + span / 2.0, g)], grid))
                .map_err(|e| e.to_string())?;
            g += step;
        }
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
    let legend = "<text x=\"24\" y=\"16\" font-family=\"sans-serif\" font-size=\"13\">COM path (blue); body once per period (grey, red dot = head); grid 0.1 m</text>\n";
    Ok(with_legend(buf, legend))
}

/// Adds `legend` (plain SVG text: plotters has no font backend here) inside the SVG.
fn with_legend(mut buf: String, legend: &str) -> String {
    match buf.rfind("</svg>") {
        Some(i) => buf.insert_str(i, legend),
        None => buf.push_str(legend),
    }
    buf
}

/// `<stem>-trajectory.csv` in the current folder: beside, not inside, the build output,
/// which `snakec build` replaces as a whole.
fn default_csv(design: &std::path::Path) -> std::path::PathBuf {
    let stem = design.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "design".into());
    std::path::PathBuf::from(format!("{stem}-trajectory.csv"))
}

/// Periods and steps per period of a run, or the usage error that refuses it: every
/// step is kept for the CSV, so runs whose output would not fit in memory are refused.
fn run_length(a: &SimulateArgs, d: &snakec_core::design::Design, steps: usize) -> Result<(usize, usize), Exit> {
    const MAX_ROWS: usize = 5_000_000;
    if a.periods == Some(0) {
        return Err(usage_error("--periods must be at least 1"));
    }
    let periods = a.periods.unwrap_or(d.simulation.periods);
    let rows = periods.saturating_mul(steps);
    if rows > MAX_ROWS {
        return Err(usage_error(format!(
            "{periods} periods of {steps} steps make {rows} trajectory rows, more than {MAX_ROWS}; use fewer --periods or a smaller simulation.steps_per_period"
        )));
    }
    Ok((periods, steps))
}

/// Writes the trajectory, its plot and its summary, creating folders as needed.
fn write_all(files: &[(&std::path::PathBuf, String)]) -> Result<(), Exit> {
    for (path, bytes) in files {
        if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| usage_error(format!("cannot create {}: {e}", dir.display())))?;
        }
        std::fs::write(path, bytes).map_err(|e| usage_error(format!("cannot write {}: {e}", path.display())))?;
    }
    Ok(())
}
