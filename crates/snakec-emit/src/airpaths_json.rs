//! airpaths.json: the air-path map and its wave analysis, for tools and tests.

use super::num::{self, r};
use super::Artifact;
use serde::Serialize;
use snakec_core::model::airpath::{AirPathMap, WaveAnalysis};
use snakec_core::model::Instance;

#[derive(Serialize)]
struct Wave {
    traveling: bool,
    propagation: &'static str,
    phase_step_deg: f64,
    wavelength_modules: Option<f64>,
    reason: String,
    segments: Vec<Seg>,
}

#[derive(Serialize)]
struct Seg {
    module: usize,
    segment: usize,
    amplitude: f64,
    phase_deg: f64,
}

fn wave(w: &WaveAnalysis) -> Wave {
    Wave {
        traveling: w.traveling,
        propagation: w.propagation.as_str(),
        phase_step_deg: num::deg(w.phase_step),
        wavelength_modules: w.wavelength_modules.is_finite().then(|| r(w.wavelength_modules)),
        reason: w.reason.clone(),
        segments: w
            .segments
            .iter()
            .map(|s| Seg {
                module: s.module,
                segment: s.segment + 1,
                amplitude: r(s.amplitude),
                phase_deg: num::deg(s.phase),
            })
            .collect(),
    }
}

#[derive(Serialize)]
struct Chamber {
    chamber: usize,
    side: &'static str,
    segment: usize,
}

#[derive(Serialize)]
struct Mode {
    quarter: usize,
    t_over_period: f64,
    pressurized_chambers: Vec<usize>,
    shape: String,
    mode: Option<String>,
}

#[derive(Serialize)]
struct Module {
    index: usize,
    #[serde(rename = "type")]
    kind: String,
    chamber_paths: Vec<usize>,
    modes: Vec<Mode>,
}

#[derive(Serialize)]
struct Planar {
    family: &'static str,
    robot: String,
    paths: usize,
    drive_phase: &'static str,
    routing_synthesized: bool,
    routing: Vec<Vec<usize>>,
    layout: Vec<Chamber>,
    modules: Vec<Module>,
    wave: Wave,
}

#[derive(Serialize)]
struct Section {
    index: usize,
    path_angles_deg: Vec<f64>,
    orientation_deg: Vec<f64>,
}

#[derive(Serialize)]
struct Spiral {
    family: &'static str,
    robot: String,
    paths: usize,
    drive_phase: &'static str,
    sections: Vec<Section>,
    wave: Wave,
}

/// "1st", "2nd", "3rd", "4th", ...
pub fn ordinal(n: usize) -> String {
    let suffix = match (n % 10, n % 100) {
        (1, 11) | (2, 12) | (3, 13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}

pub fn shape_string(shape: &[i8]) -> String {
    shape
        .iter()
        .map(|s| match s {
            1 => 'L',
            -1 => 'R',
            _ => '0',
        })
        .collect()
}

pub fn emit(inst: &Instance, out: &mut Vec<Artifact>) {
    let Some(map) = &inst.airpaths else { return };
    let robot = inst.design.name.clone();
    let drive_phase = inst.design.waveform.phase.as_str();
    let text = match map {
        AirPathMap::Planar(p) => num::json(&Planar {
            family: "planar",
            robot,
            paths: p.paths,
            drive_phase,
            routing_synthesized: p.synthesized,
            routing: p.routing.clone(),
            layout: p
                .layout
                .iter()
                .enumerate()
                .map(|(i, c)| Chamber { chamber: i + 1, side: c.side.as_str(), segment: c.segment + 1 })
                .collect(),
            modules: p
                .modules
                .iter()
                .map(|m| Module {
                    index: m.index,
                    kind: ordinal(m.kind),
                    chamber_paths: m.chamber_paths.clone(),
                    modes: m
                        .modes
                        .iter()
                        .map(|q| Mode {
                            quarter: q.quarter,
                            t_over_period: q.quarter as f64 / 4.0,
                            pressurized_chambers: q.pressurized.clone(),
                            shape: shape_string(&q.shape),
                            mode: q.letter.map(|c| c.to_string()),
                        })
                        .collect(),
                })
                .collect(),
            wave: wave(&p.wave),
        }),
        AirPathMap::Spiral(s) => num::json(&Spiral {
            family: "spiral",
            robot,
            paths: 3,
            drive_phase,
            sections: s
                .sections
                .iter()
                .map(|x| Section {
                    index: x.index,
                    path_angles_deg: x.path_angles.iter().map(|&a| num::deg(a)).collect(),
                    orientation_deg: x.orientation.iter().map(|&a| num::deg(a)).collect(),
                })
                .collect(),
            wave: wave(&s.wave),
        }),
    };
    out.push(Artifact::text("airpaths.json", text));
}
