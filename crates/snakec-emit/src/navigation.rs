//! A closed-loop navigation episode (`snakec navigate`, [`snakec_core::model::mpc`]) as
//! three files: the COM trajectory CSV (one row per simulator step, SI, with the action
//! in force), an SVG of the path with the target, and a JSON summary with the Table 4.1
//! metrics (units in the key names, as in model.json).

use super::num::{self, r};
use super::simulation::floor_chart;
use plotters::prelude::*;
use serde_json::json;
use snakec_core::model::evaluation::Episode;
use snakec_core::model::mpc::{Candidates, MpcSettings, Navigation};
use snakec_core::model::navigation::NavSettings;
use std::fmt::Write;

/// Table 4.1's BER row (§4.2.3.3), which the summary quotes beside the run.
pub const TABLE_4_1_BER_V_AVG: f64 = 0.0169;

/// What `snakec navigate` ran: the episode on the plant, and how it was planned.
pub struct NavRun<'a> {
    pub design: &'a str,
    pub episode: &'a Episode,
    pub task: &'a NavSettings,
    pub planner: &'a MpcSettings,
    /// b_m, Pa (the CSV gives the biases as fractions of it, as the environments do).
    pub max_bias: f64,
    /// Model periods the planner simulated.
    pub model_periods: u64,
    /// With adaptation, the final K_b and μ_t factors it fitted.
    pub estimate: Option<[f64; 2]>,
    /// The body at the start and at the end (element midpoints), for the plot.
    pub bodies: &'a [Vec<[f64; 2]>; 2],
}

impl<'a> NavRun<'a> {
    /// The run of `snakec navigate` on the design named `design`.
    pub fn of(design: &'a str, nav: &'a Navigation) -> NavRun<'a> {
        NavRun {
            design,
            episode: &nav.episode,
            task: &nav.task,
            planner: &nav.settings,
            max_bias: nav.max_bias,
            model_periods: nav.model_periods,
            estimate: nav.fitted,
            bodies: &nav.bodies,
        }
    }
}

/// The three files: (CSV, SVG, JSON).
pub struct Files {
    pub csv: String,
    pub svg: String,
    pub json: String,
}

pub fn files(run: &NavRun) -> Result<Files, String> {
    Ok(Files { csv: csv(run), svg: svg(run)?, json: summary(run) })
}

fn csv(run: &NavRun) -> String {
    let e = run.episode;
    let spp = run.task.steps_per_period.max(1);
    let mut out = String::from("t,x,y,heading,b_a1,b_a2,c\n");
    for (k, p) in e.path.iter().enumerate() {
        // Row 0 is the start; step k > 0 belongs to action (k − 1)/spp.
        let a = e.actions.get(k.saturating_sub(1) / spp).filter(|_| k > 0);
        let (b1, b2, c) = a.map_or((0.0, 0.0, 1.0), |a| (a.b1 / run.max_bias, a.b2 / run.max_bias, a.c.signum()));
        let _ = writeln!(out, "{},{},{},{},{},{},{}", r(p[0]), r(p[1]), r(p[2]), r(p[3]), r(b1), r(b2), c);
    }
    out
}

/// The run's JSON summary, on its own for library users.
pub fn summary(run: &NavRun) -> String {
    let (e, p) = (run.episode, run.planner);
    let candidates = match p.candidates {
        Candidates::Grid { per_axis } => json!({"kind": "grid", "per_axis": per_axis}),
        Candidates::Random { n } => json!({"kind": "random", "n": n}),
        Candidates::Cem { n, elites, iterations } => {
            json!({"kind": "cem", "n": n, "elites": elites, "iterations": iterations})
        }
    };
    let end = e.path.last().map_or([0.0; 4], |q| *q);
    let final_distance = ((e.target[0] - end[1]).powi(2) + (e.target[1] - end[2]).powi(2)).sqrt();
    let steps = e.steps.max(1) as f64;
    num::json(&json!({
        "design": run.design,
        "target_m": [r(e.target[0]), r(e.target[1])],
        "success": e.success,
        "time_s": r(e.time),
        "steps": e.steps,
        "v_avg_m_per_s": r(e.v_avg),
        "average_distance_m_per_m": r(e.distance),
        "average_deflection_rad": r(e.deflection),
        "return": r(e.ret),
        "final_distance_m": r(final_distance),
        "table_4_1_ber_v_avg_m_per_s": TABLE_4_1_BER_V_AVG,
        "plant": {
            "elements": run.task.elements,
            "steps_per_period": run.task.steps_per_period,
            "target_radius_m": run.task.target_radius,
            "time_limit_s": run.task.time_limit,
        },
        "planner": {
            "candidates": candidates,
            "rollouts_per_step": p.candidates.per_decision(),
            "horizon_periods": p.horizon,
            "discount": p.discount,
            "w1": p.w1,
            "w2": p.w2,
            "seed": p.seed,
            "model_elements": p.model_elements,
            "model_steps_per_period": p.model_steps,
            "model_periods": run.model_periods,
            "model_periods_per_step": r(run.model_periods as f64 / steps),
            "adapt": p.adapt,
            "fitted_k_b_factor": run.estimate.map(|e| e[0]),
            "fitted_mu_t_factor": run.estimate.map(|e| e[1]),
        },
    }))
}

fn svg(run: &NavRun) -> Result<String, String> {
    let e = run.episode;
    let g = e.target;
    let pts = e.path.iter().map(|p| [p[1], p[2]]).chain(run.bodies.iter().flatten().copied()).chain([g, [0.0, 0.0]]);
    let caption = format!(
        "{}: target ({:.2}, {:.2}) m {} in {:.1} s, v_avg {:.4} m/s",
        run.design,
        g[0],
        g[1],
        if e.success { "reached" } else { "not reached" },
        e.time,
        e.v_avg
    );
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (800, 840)).into_drawing_area();
        let mut chart = floor_chart(&root, &caption, pts, 1.15)?;
        let err = |e: DrawingAreaErrorKind<_>| e.to_string();
        // The target's ε-neighbourhood, as a polygon so that it is drawn to scale.
        let eps = run.task.target_radius;
        let ring: Vec<(f64, f64)> = (0..=48)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / 48.0;
                (g[0] + eps * a.cos(), g[1] + eps * a.sin())
            })
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(ring, RGBColor(255, 200, 120).filled()))).map_err(err)?;
        let looks =
            [(RGBColor(160, 160, 160), "body at the start (red dot: head)"), (RGBColor(90, 90, 90), "body at the end")];
        for (body, (color, what)) in run.bodies.iter().zip(looks) {
            chart
                .draw_series(LineSeries::new(body.iter().map(|p| (p[0], p[1])), color.stroke_width(3)))
                .map_err(err)?
                .label(what)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], color.stroke_width(3)));
            if let Some(hd) = body.last() {
                chart
                    .draw_series(std::iter::once(Circle::new((hd[0], hd[1]), 3, RGBColor(200, 60, 60).filled())))
                    .map_err(err)?;
            }
        }
        chart
            .draw_series(LineSeries::new(e.path.iter().map(|p| (p[1], p[2])), BLUE.stroke_width(2)))
            .map_err(err)?
            .label("COM path")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLUE.stroke_width(2)));
        chart
            .draw_series(std::iter::once(Cross::new((g[0], g[1]), 6, RGBColor(220, 120, 0).stroke_width(2))))
            .map_err(err)?
            .label(format!("target, ε = {:.0} mm", eps * 1e3))
            .legend(|(x, y)| Cross::new((x + 10, y), 5, RGBColor(220, 120, 0).stroke_width(2)));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .border_style(RGBColor(200, 200, 200))
            .background_style(WHITE.mix(0.9))
            .draw()
            .map_err(err)?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(buf)
}
