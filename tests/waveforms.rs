//! The waveform artifacts through the whole pipeline: which designs get firmware and
//! plots, that the output is deterministic, and that the limits are enforced.

mod common;

use common::{root, snakec};
use snakec_core::diag::Sources;

fn compile(design: &str) -> Vec<snakec_emit::Artifact> {
    let path = root().join("designs").join(format!("{design}.toml"));
    let mut sources = Sources::default();
    let id = sources.add(path.display().to_string(), std::fs::read_to_string(&path).unwrap());
    let (arts, diags) = snakec_emit::compile(&sources, id, &[]);
    arts.unwrap_or_else(|| panic!("{design}: {diags:?}"))
}

#[test]
fn pneumatic_designs_get_firmware_and_a_waveform_plot() {
    for (design, channels) in [("snake6", 4), ("spiral6", 3)] {
        let arts = compile(design);
        let find = |p: &str| arts.iter().find(|a| a.path == p).unwrap_or_else(|| panic!("{design}: no {p}"));
        for f in [
            format!("firmware/{design}/{design}.ino"),
            format!("firmware/{design}/waveform.h"),
            format!("firmware/{design}/config.h"),
        ] {
            find(&f);
        }
        let svg = String::from_utf8(find("plots/waveforms.svg").bytes.clone()).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        for ch in 0..channels {
            assert!(svg.contains(&format!("channel {ch} (path {})", ch + 1)), "{design}: legend of channel {ch}");
        }
        let config = String::from_utf8(find(&format!("firmware/{design}/config.h")).bytes.clone()).unwrap();
        assert!(config.contains(&format!("#define CHANNELS {channels}")));
        // Same input, same bytes.
        assert_eq!(arts, compile(design), "{design}: output is not deterministic");
    }
}

#[test]
fn the_arm_gets_stepper_firmware_and_a_cable_plot() {
    let arts = compile("arm2");
    let text = |p: &str| {
        String::from_utf8(arts.iter().find(|a| a.path == p).unwrap_or_else(|| panic!("no {p}")).bytes.clone()).unwrap()
    };
    assert!(text("firmware/arm2/waveform.h").contains("STEP_TABLE[CABLES][SAMPLES] PROGMEM"));
    assert!(text("firmware/arm2/config.h").contains("#define CABLES 6"));
    assert!(text("firmware/arm2/arm2.ino").contains("STEP_PIN"));
    let svg = text("plots/waveforms.svg");
    for c in 0..6 {
        assert!(svg.contains(&format!("cable {c} (section {}, cable {})", c / 3 + 1, c % 3 + 1)));
    }
    assert_eq!(arts, compile("arm2"), "output is not deterministic");
}

#[test]
fn a_spiral_bend_above_the_pressure_limit_is_an_error() {
    // 60° over 40 mm sections needs up to 50.4 kPa in one chamber (eq 5.28 with the
    // design's EI): 7 psi (48.3 kPa) is too little, 8 psi (55.2 kPa) enough.
    let pin = ["--set", "waveform.bend=\"60 deg\"", "--set", "spiral.section_length=\"40 mm\""];
    let o = snakec()
        .args(["check", "designs/spiral6.toml", "--set", "firmware.max_pressure=\"7 psi\""])
        .args(pin)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("error[E0020]") && err.contains("eq 5.28"), "{err}");
    let ok = snakec()
        .args(["check", "designs/spiral6.toml", "--set", "firmware.max_pressure=\"8 psi\""])
        .args(pin)
        .output()
        .unwrap();
    assert_eq!(ok.status.code(), Some(0), "{}", String::from_utf8_lossy(&ok.stderr));
}

#[test]
fn a_loop_rate_the_mega_cannot_keep_is_an_error() {
    // 4 channels take up to ~3.4 ms per tick in simavr (tests/firmware.rs): a 400 Hz
    // loop (2.5 ms) would overrun, a 250 Hz loop (4 ms) keeps its period.
    let o = snakec().args(["check", "designs/snake6.toml", "--set", "firmware.loop_rate=\"400 Hz\""]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("error[E0022]"), "{err}");
    let ok =
        snakec().args(["check", "designs/snake6.toml", "--set", "firmware.loop_rate=\"250 Hz\""]).output().unwrap();
    assert_eq!(ok.status.code(), Some(0), "{}", String::from_utf8_lossy(&ok.stderr));
}
