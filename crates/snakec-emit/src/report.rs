//! report.html: one self-contained page per build, for a person to look at: the
//! robot in 3D (robot.glb, gzipped and inline, shown by the vendored three.js viewer
//! of templates/report/), the air-path map, the waveforms, the model predictions with
//! their units, the parts with their sizes, volumes and materials, the firmware's pins
//! and tables, the simulator limitations and the manifest of the other files.
//!
//! It is made from the other artifacts, so it shows exactly what the build wrote, and
//! it needs nothing beyond the folder: no network, works from file://.

use super::meshes::Parts;
use super::{manifest, Artifact};
use base64::Engine;
use flate2::write::GzEncoder;
use minijinja::value::Serde;
use minijinja::{context, Environment, Value};
use serde::Serialize;
use snakec_core::design::Body;
use snakec_core::model::Instance;
use std::io::Write;

const TEMPLATE: &str = include_str!("../../../templates/report/report.html.j2");
const VIEWER: &str = include_str!("../../../templates/report/viewer.bundle.js");
/// The three.js release bundled in VIEWER (package-lock.json pins it).
const THREE_VERSION: &str = "0.187.0";

#[derive(Serialize)]
struct Prediction {
    key: String,
    value: String,
    unit: &'static str,
}

#[derive(Serialize)]
struct PartRow {
    name: String,
    what: String,
    count: usize,
    material: String,
    size: String,
    volume: String,
}

#[derive(Serialize)]
struct PinRow {
    channel: String,
    pins: Vec<String>,
}

#[derive(Serialize)]
struct Firmware {
    what: &'static str,
    board: String,
    channel: &'static str,
    pin_names: Vec<&'static str>,
    pins: Vec<PinRow>,
    facts: Vec<(String, String)>,
}

#[derive(Serialize)]
struct ManifestRow<'a> {
    path: &'a str,
    bytes: usize,
    sha: String,
}

/// The unit a model.json key's suffix states (the file's naming rule), longest first.
const UNITS: &[(&str, &str)] = &[
    ("_m_per_s", "m/s"),
    ("_rad_per_s", "rad/s"),
    ("_per_pa_m", "1/(Pa·m)"),
    ("_n_per_m2", "N/m²"),
    ("_n_m2", "N·m²"),
    ("_per_m", "1/m"),
    ("_pa", "Pa"),
    ("_deg", "°"),
    ("_rad", "rad"),
    ("_m", "m"),
    ("_s", "s"),
    ("_n", "N"),
];

fn unit_of(key: &str) -> &'static str {
    UNITS.iter().find(|(suffix, _)| key.ends_with(suffix)).map_or("", |&(_, u)| u)
}

/// The scalars of model.json as rows, with dotted keys; long lists are summarised.
fn predictions(model: &serde_json::Value) -> Vec<Prediction> {
    fn walk(v: &serde_json::Value, key: String, out: &mut Vec<Prediction>) {
        use serde_json::Value as J;
        let leaf = key.rsplit('.').next().unwrap_or("").to_string();
        match v {
            J::Object(m) => {
                for (k, v) in m {
                    walk(v, if key.is_empty() { k.clone() } else { format!("{key}.{k}") }, out);
                }
            }
            J::Array(a) if a.len() <= 6 && a.iter().all(|x| x.is_number()) => out.push(Prediction {
                value: a.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(", "),
                unit: unit_of(&leaf),
                key,
            }),
            J::Array(a) => out.push(Prediction {
                value: format!("{} values (see model.json)", a.len()),
                unit: unit_of(&leaf),
                key,
            }),
            J::String(s) => out.push(Prediction { value: s.clone(), unit: "", key }),
            other => out.push(Prediction { value: other.to_string(), unit: unit_of(&leaf), key }),
        }
    }
    let mut out = Vec::new();
    if let serde_json::Value::Object(m) = model {
        for (k, v) in m {
            // Already in the page's header.
            if !matches!(k.as_str(), "robot" | "family" | "description") {
                walk(v, k.clone(), &mut out);
            }
        }
    }
    out
}

fn firmware(inst: &Instance) -> Option<Firmware> {
    let d = &inst.design;
    let fw = d.firmware.as_ref()?;
    let pins = |list: &[u8], k: usize| list.get(k).map_or("-".to_string(), |p| pin_name(*p));
    let mut facts = vec![
        ("control loop".to_string(), format!("{} Hz", fw.loop_rate)),
        ("table samples per period".into(), fw.samples.to_string()),
        ("Serial".into(), format!("{} baud", fw.baud)),
    ];
    let (what, channel, pin_names, rows) = match &d.body {
        Body::Arm(a) => {
            let rows: Vec<PinRow> = (0..a.cables * a.sections)
                .map(|k| PinRow {
                    channel: format!("cable {}", k + 1),
                    pins: vec![pins(&fw.step_pins, k), pins(&fw.dir_pins, k)],
                })
                .collect();
            ("Stepper firmware for the cables", "cable", vec!["STEP pin", "DIR pin"], rows)
        }
        _ => {
            let n = inst.drive.as_ref().map_or(0, |dr| dr.channels());
            let rows: Vec<PinRow> = (0..n)
                .map(|k| PinRow {
                    channel: format!("path {}", k + 1),
                    pins: vec![pins(&fw.valve_pins, k), pins(&fw.sensor_pins, k)],
                })
                .collect();
            if let Some(max) = fw.max_pressure {
                facts.push(("pressure limit".into(), format!("{:.1} kPa", max / 1e3)));
            }
            facts.push(("sensor".into(), fw.sensor.clone()));
            ("Pressure-control firmware (PID per air path)", "air path", vec!["valve pin (PWM)", "sensor pin"], rows)
        }
    };
    if let Some(bytes) = table_bytes(inst) {
        facts.push(("tables in flash (PROGMEM)".into(), format!("{bytes} bytes")));
    }
    if let Some(total) = flash_estimate(inst) {
        facts.push((
            "flash estimate (program and tables)".into(),
            format!("{:.1} kB of the Mega's 256 kB", total as f64 / 1024.0),
        ));
    }
    if let Some(s) = fw.deadman {
        facts.push(("dead-man timeout".into(), format!("{:.0} ms", s * 1e3)));
    }
    Some(Firmware { what, board: fw.board.clone(), channel, pin_names, pins: rows, facts })
}

/// Flash the sketches take besides their tables, bytes: avr-gcc -Os with
/// --gc-sections against Debian's Arduino core, measured with avr-size on snake6 and
/// arm2. tests/firmware.rs holds the estimate to avr-size within 10 % for those and
/// for spiral6, whose three-path sketch it was not measured on (4.5 % off).
const PROGRAM_FLASH_PNEUMATIC: usize = 13_964;
const PROGRAM_FLASH_ARM: usize = 9_424;

/// The bytes of the firmware's tables: forward and backward uint16 ADC counts per
/// path and sample, or one int32 step target per cable and sample.
fn table_bytes(inst: &Instance) -> Option<usize> {
    let fw = inst.design.firmware.as_ref()?;
    match &inst.design.body {
        Body::Arm(a) => Some(a.cables * a.sections * fw.samples * 4),
        _ => inst.drive.as_ref().map(|dr| 2 * dr.channels() * fw.samples * 2),
    }
}

/// The firmware's flash, bytes: its program plus its tables.
pub fn flash_estimate(inst: &Instance) -> Option<usize> {
    let program = match inst.design.body {
        Body::Arm(_) => PROGRAM_FLASH_ARM,
        _ => PROGRAM_FLASH_PNEUMATIC,
    };
    table_bytes(inst).map(|t| program + t)
}

/// A Mega 2560 pin as the sketch writes it (A0 is pin 54).
fn pin_name(p: u8) -> String {
    if p >= 54 {
        format!("A{}", p - 54)
    } else {
        p.to_string()
    }
}

/// An SVG artifact as inline markup (without its XML declaration).
fn inline_svg(artifacts: &[Artifact], path: &str) -> Option<Value> {
    let a = artifacts.iter().find(|a| a.path == path)?;
    let text = String::from_utf8_lossy(&a.bytes);
    let body = match text.find("<svg") {
        Some(i) => &text[i..],
        None => &text,
    };
    Some(Value::from_safe_string(body.to_string()))
}

/// Bytes gzipped and in base64, wrapped at 120 columns, for the page to inflate.
fn packed(glb: &[u8]) -> String {
    let mut gz = GzEncoder::new(Vec::new(), flate2::Compression::default());
    // Writing to memory cannot fail.
    let _ = gz.write_all(glb);
    let packed = gz.finish().unwrap_or_default();
    let b64 = base64::engine::general_purpose::STANDARD.encode(packed);
    let mut out = String::with_capacity(b64.len() + b64.len() / 120 + 1);
    for chunk in b64.as_bytes().chunks(120) {
        out.push_str(std::str::from_utf8(chunk).unwrap_or(""));
        out.push('\n');
    }
    out
}

/// The packed viewer, the same for every build: packed once per process.
fn viewer() -> &'static str {
    static PACKED: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    PACKED.get_or_init(|| packed(VIEWER.as_bytes()))
}

/// The report over the artifacts written so far (everything but the manifest).
pub fn html(inst: &Instance, parts: &Parts, artifacts: &[Artifact]) -> Artifact {
    let d = &inst.design;
    let model = artifacts
        .iter()
        .find(|a| a.path == "model.json")
        .and_then(|a| serde_json::from_slice(&a.bytes).ok())
        .unwrap_or(serde_json::Value::Null);
    let glb = artifacts.iter().find(|a| a.path == "robot.glb").map(|a| a.bytes.as_slice()).unwrap_or(&[]);
    let part_rows: Vec<PartRow> = parts
        .printed
        .iter()
        .map(|p| {
            let (lo, hi) = p.mesh.bbox();
            PartRow {
                name: p.name.clone(),
                what: p.what.clone(),
                count: p.count,
                material: p.material.clone(),
                size: format!("{:.1} × {:.1} × {:.1}", hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]),
                volume: format!("{:.0}", p.mesh.check().volume),
            }
        })
        .collect();
    let plots: Vec<&str> = artifacts
        .iter()
        .map(|a| a.path.as_str())
        .filter(|p| p.starts_with("plots/") && *p != "plots/waveforms.svg")
        .filter(|p| !parts.printed.iter().any(|part| *p == format!("plots/{}.svg", part.name)))
        .collect();
    let manifest: Vec<ManifestRow> = artifacts
        .iter()
        .map(|a| ManifestRow {
            path: &a.path,
            bytes: a.bytes.len(),
            sha: manifest::sha256_hex(&a.bytes)[..16].to_string(),
        })
        .collect();
    let clips: Vec<&str> = inst.chain.drives().iter().map(|(n, _)| *n).collect();
    let ctx = context! {
        name => d.name.clone(),
        version => env!("CARGO_PKG_VERSION"),
        family => d.family.as_str(),
        description => d.description.clone(),
        clips => if clips.is_empty() { "it has no drive".to_string() } else { clips.join(", ") },
        airpaths_svg => inline_svg(artifacts, "airpaths.svg"),
        waveforms_svg => inline_svg(artifacts, "plots/waveforms.svg"),
        plots => Value::from(Serde(plots)),
        predictions => Value::from(Serde(predictions(&model))),
        parts => Value::from(Serde(part_rows)),
        casts => Value::from(Serde(&parts.cast)),
        firmware => Value::from(Serde(firmware(inst))),
        limitations => inst.chain.limitations.clone(),
        manifest => Value::from(Serde(manifest)),
        glb => Value::from_safe_string(packed(glb)),
        viewer => Value::from_safe_string(viewer().to_string()),
        three_version => THREE_VERSION,
    };
    let mut env = Environment::new();
    // HTML escaping for everything not marked safe; the template is fixed and tested.
    env.set_auto_escape_callback(|_| minijinja::AutoEscape::Html);
    let text = env.template_from_str(TEMPLATE).and_then(|t| t.render(&ctx)).unwrap_or_else(|e| {
        format!("<!DOCTYPE html><title>snakec report error</title><p>report template error: {e}</p>\n")
    });
    Artifact::text("report.html", text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_follow_the_model_json_suffixes() {
        assert_eq!(unit_of("speed_m_per_s"), "m/s");
        assert_eq!(unit_of("k_b_per_pa_m"), "1/(Pa·m)");
        assert_eq!(unit_of("amplitude_pa"), "Pa");
        assert_eq!(unit_of("body_length_m"), "m");
        assert_eq!(unit_of("travel_vs_heading_deg"), "°");
        assert_eq!(unit_of("froude"), "");
    }

    #[test]
    fn nested_scalars_become_dotted_rows_and_long_lists_a_count() {
        let mu = vec![0.1; 40];
        let v = serde_json::json!({"robot": "x", "a": {"speed_m_per_s": 0.5, "tip_m": [1, 2, 3]}, "mu": mu});
        let rows = predictions(&v);
        let keys: Vec<&str> = rows.iter().map(|r| r.key.as_str()).collect();
        assert_eq!(keys, ["a.speed_m_per_s", "a.tip_m", "mu"]);
        assert_eq!(rows[0].unit, "m/s");
        assert_eq!(rows[1].value, "1, 2, 3");
        assert_eq!(rows[2].value, "40 values (see model.json)");
    }
}
