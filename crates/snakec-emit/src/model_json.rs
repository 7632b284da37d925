//! model.json: the model instances of the design and their predictions.
//!
//! It records the design in SI, the air-path facts and every analytic prediction: the
//! spiral's shape, axis, encapsulating radius, in-pipe speed and pipe fit (ch. 5); the
//! arm's poses, tip poses, cable lengths under both models and its IK tracking with
//! cable-length timelines (ch. 6); the skin's friction and predicted travel (ch. 3).

use super::num::{self, r};
use super::Artifact;
use nalgebra::{Matrix4, Vector3};
use serde_json::{json, Map, Value};
use snakec_core::design::{Body, Design};
use snakec_core::model::airpath::AirPathMap;
use snakec_core::model::arm::{ArmModel, CableLengths};
use snakec_core::model::friction::SkinModel;
use snakec_core::model::serpentine::Summary;
use snakec_core::model::spiral::SpiralModel;
use snakec_core::model::Instance;

fn body(d: &Design) -> Value {
    match &d.body {
        Body::Planar(p) => json!({
            "modules": p.modules,
            "paths": p.paths,
            "segments_per_module": p.segments(),
            "body_length_m": r(p.length()),
            "k_b_per_pa_m": r(p.k_b),
        }),
        Body::Spiral(s) => json!({
            "sections": s.sections,
            "twist_deg": num::deg(s.twist),
            "handedness": s.handedness.as_str(),
            "section_length_m": r(s.section_length),
            "radius_m": r(s.radius),
        }),
        Body::Arm(a) => json!({
            "sections": a.sections,
            "cables_per_section": a.cables,
            "section_length_m": r(a.section_length),
            "cable_offset_m": r(a.cable_offset),
        }),
    }
}

pub fn emit(inst: &Instance, out: &mut Vec<Artifact>) {
    let d = &inst.design;
    let mut m = Map::new();
    m.insert("robot".into(), json!(d.name));
    m.insert("family".into(), json!(d.family.as_str()));
    if !d.description.is_empty() {
        m.insert("description".into(), json!(d.description));
    }
    m.insert("body".into(), body(d));
    m.insert(
        "drive".into(),
        json!({
            "period_s": r(d.waveform.period),
            "amplitude_pa": r(d.waveform.amplitude),
        }),
    );
    if let Some(map) = &inst.airpaths {
        let w = match map {
            AirPathMap::Planar(p) => &p.wave,
            AirPathMap::Spiral(s) => &s.wave,
        };
        m.insert(
            "airpaths".into(),
            json!({
                "traveling_wave": w.traveling,
                "propagation": w.propagation.as_str(),
                "phase_step_deg": num::deg(w.phase_step),
                "wavelength_modules": if w.wavelength_modules.is_finite() { json!(r(w.wavelength_modules)) } else { Value::Null },
            }),
        );
    }
    if let Some(sp) = &inst.serpentine {
        // Serpentine COM dynamics (eq 4.3-4.8) over `simulation.periods`.
        m.insert("serpentine".into(), Value::Object(serpentine(inst, sp)));
    }
    if let Some(sp) = &inst.spiral {
        m.insert("spiral".into(), spiral(sp));
    }
    if let Some(a) = &inst.arm {
        m.insert("arm".into(), arm(a));
    }
    if let Some(sk) = &inst.skin {
        m.insert("skin".into(), skin(sk));
    }
    out.push(Artifact::text("model.json", num::json(&Value::Object(m))));
}

fn v3(v: &Vector3<f64>) -> Value {
    json!([r(v.x), r(v.y), r(v.z)])
}

fn rows(t: &Matrix4<f64>) -> Value {
    Value::Array((0..4).map(|i| json!((0..4).map(|j| r(t[(i, j)])).collect::<Vec<_>>())).collect())
}

fn spiral(s: &SpiralModel) -> Value {
    let f = &s.shape.frame;
    let [(c1, s1), (c2, s2), (c3, s3)] = s.properties;
    let statics = s.statics.map(|st| {
        json!({
            "ei_n_m2": r(st.ei),
            "single_chamber_pressure_for_bend_pa": r(st.single_chamber_pressure(s.bend)),
            "note": "eq 5.1-5.7: pressure one chamber alone needs for the drive's bend angle",
        })
    });
    let pipe = s.pipe.map(|p| {
        json!({
            "diameter_m": r(p.diameter),
            "fits": p.fits,
            "touches_wall": p.touches,
            "interference_m": r(p.interference),
        })
    });
    let contacts: Vec<Value> = s.contact_points.iter().map(v3).collect();
    json!({
        "bend_rad": r(s.bend),
        "twist_signed_rad": r(s.twist),
        "curvature_per_m": r(s.shape.kappa),
        "statics": statics.unwrap_or(Value::Null),
        "section_starts_m": s.shape.frames.iter().map(|t| v3(&snakec_core::model::pcc::translation(t))).collect::<Vec<_>>(),
        "start_tangents": s.shape.tangents.iter().map(v3).collect::<Vec<_>>(),
        "global_frame": {
            "g_x": v3(&f.g_x),
            "g_y": v3(&f.g_y),
            "g_z": v3(&f.g_z),
            "origin_m": v3(&f.origin),
            "h_g_from_base": rows(&f.from_base),
        },
        "screw": {
            "rotation_per_section_rad": r(s.screw.omega),
            "advance_per_section_m": r(s.screw.advance),
            "pitch_m": r(s.pitch),
        },
        "properties": {
            "p5_1_z_dot_gx": {"value": r(c1), "spread": r(s1)},
            "p5_2_t_dot_gx": {"value": r(c2), "spread": r(s2)},
            "p5_3_t_dot_tnext": {"value": r(c3), "spread": r(s3)},
        },
        "encapsulating_radius_m": {
            "max_over_arcs": r(s.encapsulation.max_over_arcs),
            "at_midpoints": r(s.encapsulation.at_midpoint),
            "closed_form": r(s.radius_closed_form),
            "argmax_fraction_of_section": r(s.encapsulation.argmax_fraction),
        },
        "contact_points_g_m": contacts,
        "travel_angle_rad": r(s.travel_angle),
        "pipe_speed_m_per_s": r(s.pipe_speed),
        "pipe": pipe.unwrap_or(Value::Null),
        "r_vs_bend": s.r_vs_bend.iter().map(|&(b, rr)| json!({"bend_deg": num::deg(b), "r_m": r(rr)})).collect::<Vec<_>>(),
    })
}

/// A serpentine run's summary, as model.json and `snakec simulate` print it.
pub fn serpentine(inst: &Instance, sp: &Summary) -> serde_json::Map<String, Value> {
    let g = &inst.ground;
    let fields = json!({
        "periods": sp.periods,
        "inertia": inst.design.simulation.inertia.as_str(),
        "froude": r(sp.froude),
        "speed_m_per_s": r(sp.speed),
        // Below 1e-9 rad/s a turn is round-off, not physics; keep it out of goldens.
        "turning_rate_rad_per_s": if sp.turning_rate.abs() < 1e-9 { 0.0 } else { r(sp.turning_rate) },
        "travel_vs_heading_deg": num::deg(sp.travel_vs_heading),
        // The ground friction the locomotion models use, and where it comes from.
        "friction": json!({"source": g.source, "mu_f": r(g.mu_f), "mu_b": r(g.mu_b), "mu_t": r(g.mu_t), "placeholder_data": g.placeholder}),
    });
    match fields {
        Value::Object(m) => m,
        _ => serde_json::Map::new(),
    }
}

fn cables(c: &CableLengths, length: f64) -> Value {
    json!({
        "statics_m": c.statics.iter().map(|sec| sec.iter().map(|x| r(x.length)).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "statics_tension_n": c.statics.iter().map(|sec| sec.iter().map(|x| r(x.tension)).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "baseline_m": c.baseline.iter().map(|sec| sec.iter().map(|&x| r(x)).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "max_contraction_statics_m": r(c.statics.iter().flatten().map(|x| length - x.length).fold(0.0, f64::max)),
        "max_contraction_baseline_m": r(c.baseline.iter().flatten().map(|&x| length - x).fold(0.0, f64::max)),
    })
}

fn arm(a: &ArmModel) -> Value {
    let l = a.kin.length;
    let poses: Vec<Value> = a
        .poses
        .iter()
        .map(|p| {
            json!({
                "name": p.name,
                "bend_deg": p.bends.iter().map(|b| num::deg(b.0)).collect::<Vec<_>>(),
                "direction_deg": p.bends.iter().map(|b| num::deg(b.1)).collect::<Vec<_>>(),
                "tip_position_m": v3(&snakec_core::model::pcc::translation(&p.tip)),
                "tip_transform": rows(&p.tip),
                "cables": p.cables.as_ref().map(|c| cables(c, l)).unwrap_or(Value::Null),
            })
        })
        .collect();
    let tracking = a.tracking.as_ref().map(|t| {
        json!({
            "kind": t.kind,
            "start_reached": t.start_reached,
            "max_error_m": r(t.max_error),
            "samples": t.samples.iter().map(|s| json!({
                "t_s": r(s.t),
                "target_m": v3(&s.target),
                "tip_m": v3(&s.tip),
                "bend_deg": s.bends.iter().map(|b| num::deg(b.0)).collect::<Vec<_>>(),
                "direction_deg": s.bends.iter().map(|b| num::deg(b.1)).collect::<Vec<_>>(),
                "cables_statics_m": s.cables.as_ref().map(|c| json!(c.statics.iter().map(|sec| sec.iter().map(|x| r(x.length)).collect::<Vec<_>>()).collect::<Vec<_>>())).unwrap_or(Value::Null),
                "cables_baseline_m": s.cables.as_ref().map(|c| json!(c.baseline.iter().map(|sec| sec.iter().map(|&x| r(x)).collect::<Vec<_>>()).collect::<Vec<_>>())).unwrap_or(Value::Null),
            })).collect::<Vec<_>>(),
        })
    });
    json!({
        "model": "immersed-cable statics eq 6.13-6.21 and geometric baseline eq 6.28; FK eq 6.22-6.23",
        "k_b_n_m2": r(a.params.k_b),
        "k_c_n_per_m2": r(a.params.k_c),
        "max_bend_deg": num::deg(snakec_core::model::arm::MAX_BEND),
        "poses": poses,
        "tracking": tracking.unwrap_or(Value::Null),
    })
}

fn skin(s: &SkinModel) -> Value {
    json!({
        "arrangement": s.arrangement.as_str(),
        "substrate": s.substrate,
        "placeholder_data": s.placeholder,
        "canvas_average_eq_3_12": s.averaged,
        "scale_fa_orthotropic": r(s.scale_fa.0),
        "scale_fa_reversed": r(s.scale_fa.1),
        "skin_fa_orthotropic": r(s.skin_fa),
        "skin_mu180_over_mu0": r(s.reversed),
        "mu_f": r(s.mu_f),
        "mu_b": r(s.mu_b),
        "mu_t": r(s.mu_t),
        "predicted_travel": s.travel.as_str(),
        "mu_skin": s.polar.iter().map(|&(t, m)| json!({"theta_deg": num::deg(t), "mu": r(m)})).collect::<Vec<_>>(),
    })
}
