//! Fig 4.2 from scratch: DQN against DQN+BER on the n-bit flipping game (§4.1.2.1) for
//! n = 4, 6, 8 and several seeds. Writes `bitflip.csv` (the greedy test success rate
//! and the windowed training return at every test point of every run) and
//! `fig4_2.svg` (returns and success rates, mean ± one standard deviation over seeds).
//!
//! usage: cargo run --release --example fig4_2 -- [--epochs 1500] [--seeds 3] [--bits 4,6,8] [-o docs/rl]

use rayon::prelude::*;
use snakec_emit::learning_svg::{moving_average, svg, Panel, Series};
use snakec_rl::bitflip::Study;
use std::fmt::Write;
use std::time::Instant;

/// One finished run: its game size, learner, seed, windowed returns by epoch, and
/// (epoch, greedy success rate) at every test point.
struct Run {
    n: usize,
    ber: bool,
    returns: Vec<f64>,
    tests: Vec<(usize, f64)>,
    seed: u64,
}

fn arg<T: std::str::FromStr>(args: &[String], name: &str, default: T) -> T {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let epochs: usize = arg(&args, "--epochs", 1500);
    let seeds: u64 = arg(&args, "--seeds", 3);
    let bits: Vec<usize> =
        arg(&args, "--bits", "4,6,8".to_string()).split(',').filter_map(|v| v.parse().ok()).collect();
    let out = std::path::PathBuf::from(arg(&args, "-o", "docs/rl".to_string()));
    std::fs::create_dir_all(&out).expect("the output folder can be made");
    let jobs: Vec<(usize, bool, u64)> = bits
        .iter()
        .flat_map(|&n| [false, true].into_iter().flat_map(move |ber| (0..seeds).map(move |s| (n, ber, s))))
        .collect();
    let t0 = Instant::now();
    let results: Vec<_> = jobs
        .par_iter()
        .map(|&(n, ber, seed)| {
            let study = Study::new(n, ber, epochs, seed);
            let (logs, tests) = study.train();
            let returns = moving_average(&logs.iter().map(|l| l.ret).collect::<Vec<_>>(), 50);
            eprintln!(
                "n = {n} {} seed {seed}: final greedy success {:.2} ({:.0} s)",
                if ber { "DQN+BER" } else { "DQN" },
                tests.last().map_or(0.0, |t| t.1),
                t0.elapsed().as_secs_f64()
            );
            Run { n, ber, returns, tests, seed }
        })
        .collect();
    let mut csv = String::from("n,algo,seed,epoch,test_success,train_return_window50\n");
    for r in &results {
        for (e, s) in &r.tests {
            writeln!(csv, "{},{},{},{e},{s},{}", r.n, if r.ber { "DQN+BER" } else { "DQN" }, r.seed, r.returns[e - 1])
                .unwrap();
        }
    }
    std::fs::write(out.join("bitflip.csv"), csv).expect("bitflip.csv is written");
    let series = |f: &dyn Fn(&Run) -> Vec<(f64, f64)>| -> Vec<Series> {
        bits.iter()
            .flat_map(|&n| [false, true].map(|ber| (n, ber)))
            .map(|(n, ber)| Series {
                label: format!("{} n={n}", if ber { "DQN+BER" } else { "DQN" }),
                runs: results.iter().filter(|r| r.n == n && r.ber == ber).map(f).collect(),
            })
            .collect()
    };
    let panels = [
        Panel {
            y_label: "return (window 50)".into(),
            series: series(&|r| r.tests.iter().map(|(e, _)| (*e as f64, r.returns[e - 1])).collect()),
        },
        Panel {
            y_label: "greedy success rate".into(),
            series: series(&|r| r.tests.iter().map(|(e, s)| (*e as f64, *s)).collect()),
        },
    ];
    let title = format!("Fig 4.2 reproduced: bit flip, DQN vs DQN+BER, {seeds} seeds (BER stops after epoch 1000)");
    std::fs::write(out.join("fig4_2.svg"), svg(&title, "epoch", &panels).expect("the plot renders"))
        .expect("fig4_2.svg is written");
    eprintln!(
        "wrote {} and {} in {:.0} s",
        out.join("bitflip.csv").display(),
        out.join("fig4_2.svg").display(),
        t0.elapsed().as_secs_f64()
    );
}
