//! The learning curves and the Table 4.1 rows of several `snakec train` runs: each
//! algorithm's return, success rate, average distance and deflection by epoch (window
//! of 50, mean ± one standard deviation over its seeds, as in Figs 4.6 and 4.8), and
//! its `snakec evaluate` scores averaged over every episode of every seed, and each
//! run's learning speed and stability from its training log.
//!
//! usage: cargo run --release --example rl_curves -- RUN... -o PREFIX
//! writes PREFIX-curves.svg and PREFIX-table.md.

use snakec_core::model::evaluation::TABLE_4_1;
use snakec_emit::learning_svg::{moving_average, svg, Panel, Series};
use snakec_emit::training::curve_columns;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::PathBuf;

fn field<'a>(config: &'a str, key: &str) -> &'a str {
    config.lines().find_map(|l| l.strip_prefix(&format!("{key} = "))).unwrap_or("?").trim_matches('"')
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let o = args.iter().position(|a| a == "-o").expect("-o PREFIX");
    let prefix = PathBuf::from(&args[o + 1]);
    let runs: Vec<PathBuf> =
        args.iter().enumerate().filter(|(i, _)| *i != o && *i != o + 1).map(|(_, a)| a.into()).collect();
    // algo → per seed: log columns (epoch, return, success, distance, deflection).
    let mut logs: BTreeMap<String, Vec<Vec<[f64; 5]>>> = BTreeMap::new();
    // algo → evaluation episodes (success, v_avg, distance, deflection).
    let mut evals: BTreeMap<String, Vec<[f64; 4]>> = BTreeMap::new();
    // algo → each run's success rate, so the spread between seeds shows.
    let mut by_run: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    // algo → each run's seed, in the order of `logs`.
    let mut seeds: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut task = String::new();
    for r in &runs {
        let Ok(config) = std::fs::read_to_string(r.join("config.toml")) else { continue };
        let algo = field(&config, "algo").to_uppercase();
        task = field(&config, "task").to_string();
        let log = std::fs::read_to_string(r.join("log.csv")).unwrap_or_default();
        let rows = curve_columns(&log.lines().skip(1).map(str::to_string).collect::<Vec<_>>());
        logs.entry(algo.clone()).or_default().push(rows);
        seeds.entry(algo.clone()).or_default().push(field(&config, "seed").to_string());
        if let Ok(csv) = std::fs::read_to_string(r.join("evaluate.csv")) {
            let (mut hits, mut n) = (0.0, 0.0);
            for l in csv.lines().skip(1) {
                let v: Vec<&str> = l.split(',').collect();
                let num = |i: usize| v.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(f64::NAN);
                evals.entry(algo.clone()).or_default().push([num(5), num(7), num(8), num(9)]);
                hits += num(5);
                n += 1.0;
            }
            by_run.entry(algo.clone()).or_default().push(100.0 * hits / n);
        }
    }
    let panel = |k: usize, label: &str| Panel {
        y_label: label.into(),
        series: logs
            .iter()
            .map(|(algo, seeds)| Series {
                label: format!("{algo} ({} seed{})", seeds.len(), if seeds.len() == 1 { "" } else { "s" }),
                runs: seeds
                    .iter()
                    .map(|rows| {
                        let ys = moving_average(&rows.iter().map(|c| c[k]).collect::<Vec<_>>(), 50);
                        rows.iter().map(|c| c[0]).zip(ys).collect()
                    })
                    .collect(),
            })
            .collect(),
    };
    let panels = [
        panel(1, "return"),
        panel(2, "success rate"),
        panel(3, "average distance (m/m)"),
        panel(4, "average deflection (rad)"),
    ];
    let title = format!("snakec train on nav2023, {task} target(s): window of 50 epochs, mean ± sd over seeds");
    let curves = prefix.with_file_name(format!("{}-curves.svg", prefix.file_name().unwrap().to_string_lossy()));
    if let Some(d) = curves.parent() {
        std::fs::create_dir_all(d).expect("the output folder can be made");
    }
    std::fs::write(&curves, svg(&title, "epoch", &panels).expect("the curves render")).expect("the curves are written");
    let mut t = String::from(
        "| algorithm | runs | episodes | success (%) | by run (%) | v_avg (m/s) | distance (m/m) | deflection (rad) | Table 4.1 success (%) | Table 4.1 v_avg (m/s) |\n|---|---:|---:|---:|---|---:|---:|---:|---:|---:|\n",
    );
    for (algo, eps) in &evals {
        let n = eps.len() as f64;
        let mean = |k: usize| eps.iter().map(|e| e[k]).sum::<f64>() / n;
        let paper =
            TABLE_4_1.iter().find(|p| p.0 == algo).map_or("| |".into(), |p| format!("| {:.2} | {:.4} |", p.4, p.1));
        writeln!(
            t,
            "| {algo} | {} | {} | {:.2} | {} | {:.4} | {:.4} | {:.4} {paper}",
            logs.get(algo).map_or(0, Vec::len),
            eps.len(),
            100.0 * mean(0),
            by_run[algo].iter().map(|v| format!("{v:.0}")).collect::<Vec<_>>().join(", "),
            mean(1),
            mean(2),
            mean(3)
        )
        .unwrap();
    }
    t += "\nLearning speed and stability, from each run's training log (success with exploration on, window of 50 epochs):\n\n| algorithm | seed | first epoch at 0.9 | lowest after that | last 50 epochs |\n|---|---:|---:|---:|---:|\n";
    for (algo, runs) in &logs {
        for (rows, seed) in runs.iter().zip(&seeds[algo]) {
            let w = moving_average(&rows.iter().map(|c| c[2]).collect::<Vec<_>>(), 50);
            // Full windows only, so that one early success is not a rate of 1.
            let first = (49..w.len()).find(|&i| w[i] >= 0.9);
            let (at, low) = match first {
                Some(i) => (format!("{:.0}", rows[i][0]), format!("{:.2}", w[i..].iter().cloned().fold(1.0, f64::min))),
                None => ("never".into(), "".into()),
            };
            writeln!(t, "| {algo} | {seed} | {at} | {low} | {:.2} |", w.last().copied().unwrap_or(f64::NAN)).unwrap();
        }
    }
    let table = prefix.with_file_name(format!("{}-table.md", prefix.file_name().unwrap().to_string_lossy()));
    std::fs::write(&table, &t).expect("the table is written");
    print!("{t}");
    eprintln!("wrote {} and {}", curves.display(), table.display());
}
