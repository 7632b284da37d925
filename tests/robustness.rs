//! No input may panic snakec: arbitrary bytes, arbitrary TOML over the language's own
//! keys, random edits of a real design, and arbitrary `--set` overrides all come back
//! as diagnostics (or a build), and render.

use proptest::prelude::*;
use snakec_core::diag::{render, Sources};

fn run(text: &str, sets: &[String]) {
    let mut sources = Sources::default();
    let file = sources.add("fuzz.toml", text);
    let overrides: Vec<_> = sets.iter().map(|s| sources.add("--set", s.clone())).collect();
    let (artifacts, diags) = snakec_emit::compile(&sources, file, &overrides);
    let _ = render::text(&sources, &diags);
    let _ = render::json(&sources, &diags);
    // A design either builds or says why not.
    assert!(artifacts.is_some() || snakec_core::diag::has_errors(&diags));
}

const KEYS: &[&str] = &[
    "robot",
    "name",
    "family",
    "planar",
    "spiral",
    "arm",
    "modules",
    "paths",
    "layout",
    "routing",
    "module_length",
    "k_b",
    "waveform",
    "kind",
    "amplitude",
    "period",
    "phase",
    "steer",
    "bias",
    "bend",
    "firmware",
    "valve_pins",
    "sensor_pins",
    "max_pressure",
    "skin",
    "friction",
    "substrate",
    "theta",
    "mu",
    "sections",
    "twist",
    "section_length",
    "radius",
    "chamber_inner_radius",
    "chamber_outer_radius",
    "cable_offset",
    "endcap_thickness",
    "k_c",
    "poses",
    "trajectory",
    "center",
    "pid",
    "kp",
];

const WORDS: &[&str] = &[
    "planar",
    "spiral",
    "arm",
    "auto",
    "lag",
    "lead",
    "left",
    "right",
    "piecewise-linear",
    "sinusoidal",
    "cable",
    "curvature",
    "25 psi",
    "80 mm",
    "120 deg",
    "1 s",
    "0.058 1/(kPa m)",
    "-3 mm",
    "1e308 kPa",
    "nan kPa",
    "A0",
    "A15",
    "left-proximal",
    "right-9",
    "../x",
    "",
    "RA",
    "trapezoidal",
    "canvas",
];

fn value() -> impl Strategy<Value = toml::Value> {
    let leaf = prop_oneof![
        any::<i64>().prop_map(toml::Value::Integer),
        (-1e6f64..1e6).prop_map(toml::Value::Float),
        any::<bool>().prop_map(toml::Value::Boolean),
        prop::sample::select(WORDS).prop_map(|s| toml::Value::String(s.to_string())),
        "\\PC{0,12}".prop_map(toml::Value::String),
    ];
    leaf.prop_recursive(3, 24, 6, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..6).prop_map(toml::Value::Array),
            prop::collection::vec((prop::sample::select(KEYS), inner), 0..6)
                .prop_map(|kv| { toml::Value::Table(kv.into_iter().map(|(k, v)| (k.to_string(), v)).collect()) }),
        ]
    })
}

fn document() -> impl Strategy<Value = String> {
    prop::collection::vec((prop::sample::select(KEYS), value()), 0..8).prop_map(|kv| {
        let t: toml::Table = kv.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
        toml::to_string(&t).unwrap_or_default()
    })
}

const SNAKE6: &str = include_str!("../designs/snake6.toml");

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
        run(&String::from_utf8_lossy(&bytes), &[]);
    }

    #[test]
    fn arbitrary_toml(doc in document()) {
        run(&doc, &[]);
    }

    #[test]
    fn edited_real_design(edits in prop::collection::vec((0usize..4000, 0u8..3, "\\PC{0,3}"), 1..6)) {
        let mut s: Vec<char> = SNAKE6.chars().collect();
        for (pos, op, text) in edits {
            let pos = pos % (s.len() + 1);
            match op {
                0 => { if pos < s.len() { s.remove(pos); } }
                1 => { for (i, c) in text.chars().enumerate() { s.insert((pos + i).min(s.len()), c); } }
                _ => { if pos < s.len() { if let Some(c) = text.chars().next() { s[pos] = c; } } }
            }
        }
        run(&s.into_iter().collect::<String>(), &[]);
    }

    #[test]
    fn arbitrary_overrides(sets in prop::collection::vec(("[a-z_.0-9\\[\\]]{0,24}", "\\PC{0,16}"), 0..4)) {
        let sets: Vec<String> = sets.into_iter().map(|(p, v)| format!("{p}={v}")).collect();
        run(SNAKE6, &sets);
    }

    #[test]
    fn overrides_of_real_fields(
        key in prop::sample::select(&["planar.modules", "planar.paths", "waveform.amplitude", "planar.routing",
            "firmware.valve_pins", "planar.layout", "waveform.phase", "skin.substrate", "robot.name", "poses"][..]),
        v in value(),
    ) {
        let text = toml::to_string(&toml::Table::from_iter([("v".to_string(), v)])).unwrap_or_default();
        let raw = text.trim_start_matches("v = ").trim_end().to_string();
        run(SNAKE6, &[format!("{key}={raw}")]);
    }
}

/// Compiles running at the same time give the same bytes as one alone (the mesh
/// kernel keeps process-wide state, see emit::meshes).
#[test]
fn concurrent_compiles_are_deterministic() {
    let build = || {
        let mut sources = Sources::default();
        let file = sources.add("designs/snake6.toml", SNAKE6);
        snakec_emit::compile(&sources, file, &[]).0.expect("snake6 builds")
    };
    let reference = build();
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..4).map(|_| s.spawn(|| (0..3).map(|_| build()).collect::<Vec<_>>())).collect();
        for h in handles {
            for arts in h.join().unwrap() {
                for (a, b) in arts.iter().zip(&reference) {
                    assert!(a == b, "{} differs between concurrent compiles", a.path);
                }
            }
        }
    });
}
