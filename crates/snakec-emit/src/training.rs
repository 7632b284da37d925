//! A training run's folder (`snakec train`, `snakec.train`): what each file holds, as
//! bytes, so that the CLI and the Python package write the same files. The inputs
//! (`config.toml`, `design.toml`, `run.json`) are written once; the state files
//! (`checkpoint.safetensors`, `policy.safetensors`, `log.csv`, `curves.svg`) together at
//! every checkpoint, so the log and the checkpoint always agree.

use crate::learning_svg::{moving_average, svg, Panel, Series};
use snakec_rl::nav::Targets;
use snakec_rl::train::{Record, Trainer};

pub const LOG_HEADER: &str = "epoch,return,success,steps,p_b,backward,critic_loss,distance,deflection";

/// One epoch's row of `log.csv`, at full precision.
pub fn log_row(r: &Record) -> String {
    let l = &r.log;
    format!(
        "{},{},{},{},{},{},{},{},{}",
        l.epoch, l.ret, l.success as u8, l.steps, l.p_b, l.backward as u8, l.loss, r.distance, r.deflection
    )
}

/// The inputs of a new run: the config, the design as read, and where it came from.
pub fn inputs(t: &Trainer, design_path: &str, design_text: &str, set: &[String]) -> Vec<(&'static str, Vec<u8>)> {
    let info = serde_json::json!({ "design": design_path, "set": set });
    vec![
        ("config.toml", t.cfg.to_toml().into_bytes()),
        ("design.toml", design_text.as_bytes().to_vec()),
        ("run.json", serde_json::to_string_pretty(&info).expect("json").into_bytes()),
    ]
}

/// The state files at this epoch; `rows` are the log's rows so far.
pub fn state(name: &str, t: &Trainer, rows: &[String]) -> Result<Vec<(&'static str, Vec<u8>)>, String> {
    let mut log = String::from(LOG_HEADER);
    log.push('\n');
    for r in rows {
        log.push_str(r);
        log.push('\n');
    }
    Ok(vec![
        ("checkpoint.safetensors", t.checkpoint().to_bytes()),
        ("policy.safetensors", t.policy().to_bytes()),
        ("log.csv", log.into_bytes()),
        ("curves.svg", curves(name, t, rows)?.into_bytes()),
    ])
}

/// The plotted columns of log rows: (epoch, return, success, distance, deflection).
pub fn curve_columns(rows: &[String]) -> Vec<[f64; 5]> {
    rows.iter()
        .filter_map(|r| {
            let v: Vec<f64> = r.split(',').map(|x| x.parse().unwrap_or(f64::NAN)).collect();
            (v.len() == 9).then(|| [v[0], v[1], v[2], v[7], v[8]])
        })
        .collect()
}

/// The return, success rate, average distance and deflection by epoch, each over a
/// window of 50 epochs as in Figs 4.6 and 4.8.
fn curves(name: &str, t: &Trainer, rows: &[String]) -> Result<String, String> {
    let cols = curve_columns(rows);
    let epochs: Vec<f64> = cols.iter().map(|c| c[0]).collect();
    let cfg = &t.cfg;
    let panel = |k: usize, label: &str| {
        let ys = moving_average(&cols.iter().map(|c| c[k]).collect::<Vec<_>>(), 50);
        Panel {
            y_label: label.into(),
            series: vec![Series {
                label: cfg.algo.name().into(),
                runs: vec![epochs.iter().copied().zip(ys).collect()],
            }],
        }
    };
    let task = match cfg.task {
        Targets::Fixed => "fixed target",
        Targets::Random => "random targets",
    };
    svg(
        &format!("{name}: {} on the {task}, seed {} (window of 50 epochs)", cfg.algo.name(), cfg.seed),
        "epoch",
        &[
            panel(1, "return"),
            panel(2, "success rate"),
            panel(3, "average distance (m/m)"),
            panel(4, "average deflection (rad)"),
        ],
    )
}
