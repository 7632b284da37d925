//! `snakec monitor --port PORT [--baud N] [--design FILE [--set …]] [--run SCRIPT] [-o DIR]
//! [--duration T]`: drives and records the firmware over the Serial protocol of
//! docs/serial.md.
//!
//! One thread reads the port and splits it into lines, one reads stdin (interactive
//! sessions only); this one runs the session: every command goes out framed
//! (`N<n> <command>*<crc8>`), one at a time, and waits for its reply, resending on `RS`
//! or after 0.5 s. While the robot moves it sends `?` every third of the dead-man's
//! timeout. On the way out (the script's end, `--duration`, stdin closed, Ctrl-C, a lost
//! port) the robot is stopped first and the recording written whole.
//!
//! - [`protocol`]: CRC, frames, what a line from the board is, banner and status;
//! - [`script`]: `--run` and stdin items;
//! - [`record`]: telemetry in SI, the recording's files;
//! - [`display`]: the status line and the printed replies;
//! - [`session`]: the session's loop.

mod display;
mod protocol;
mod record;
mod script;
mod session;

use super::{load_sources, print_diagnostics, usage_error, DesignOpts, Exit};
use script::{Command, Item, Kind};
use snakec_core::design::{Body, Family};
use std::path::PathBuf;
use std::time::Duration;

#[derive(clap::Args, Debug)]
#[command(after_help = "\
Script and stdin items are separated by ';': `wait <n> s`, `wait <n> ms`, or a firmware command \
(f, b, s, l <kPa>, r <kPa>, h, t, ?), e.g. --run \"f; wait 5 s; l 20 kPa; wait 5 s; s\".

With -o DIR: DIR/telemetry.csv (time_s from the firmware's t_ms, then set_<i>_pa, meas_<i>_pa, \
duty_<i> 0-1, or the arm's target_<i>_steps, pos_<i>_steps), DIR/events.csv (time_s,kind,text: \
every command sent and every OK/ERR/FAULT/RS/# line; time_s on the firmware's clock, estimated \
from the latest telemetry line or the banner, and the host's time since the port opened before \
either was heard) and DIR/telemetry.svg.

Exit: 0 done (the robot left stopped), 1 design errors, 2 usage, a port that cannot be opened or \
is lost, or a firmware that does not answer, 130 Ctrl-C (the robot is stopped first).")]
pub struct MonitorArgs {
    /// Serial port of the board, e.g. /dev/ttyACM0 (COM3 on Windows)
    #[arg(long)]
    pub port: String,
    /// Baud rate (default: the design's firmware.baud, else 115200)
    #[arg(long)]
    pub baud: Option<u32>,
    /// The design the board runs: its name, channels and pressure limit are checked against the board's banner and status
    #[arg(long, value_name = "FILE")]
    pub design: Option<PathBuf>,
    #[command(flatten)]
    pub opts: DesignOpts,
    /// Run a script instead of reading commands from the terminal: items separated by ';'
    #[arg(long, value_name = "SCRIPT")]
    pub run: Option<String>,
    /// Record into this folder: telemetry.csv, events.csv, telemetry.svg
    #[arg(short = 'o', long = "out", value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// End the session after this long at the latest, e.g. 30 s or 500 ms
    #[arg(long, value_name = "TIME", value_parser = script::parse_duration)]
    pub duration: Option<Duration>,
}

/// How long a framed line waits for its reply before it is sent again.
const REPLY_TIMEOUT: Duration = Duration::from_millis(500);
/// Sends of one line before the monitor gives up.
const ATTEMPTS: u32 = 5;
/// How long the monitor waits for the banner after opening (an Arduino resets on open).
const BANNER_WAIT: Duration = Duration::from_millis(2500);
/// How long the stop sent on the way out waits for its `OK`.
const STOP_WAIT: Duration = Duration::from_millis(300);
const DEFAULT_BAUD: u32 = 115_200;

/// What the design says the board should be.
struct Expected {
    file: String,
    name: String,
    family: Family,
    channels: usize,
    max_kpa: Option<f64>,
    deadman: Option<f64>,
    baud: u32,
}

pub fn run(a: MonitorArgs) -> i32 {
    match prepare(&a) {
        Ok((items, expected)) => session::session(&a, items, expected),
        Err(exit) => exit as i32,
    }
}

/// Everything checked before the port is opened: the script, the design, the output folder.
fn prepare(a: &MonitorArgs) -> Result<(Option<Vec<Item>>, Option<Expected>), Exit> {
    let items = match &a.run {
        Some(s) => Some(script::parse(s).map_err(usage_error)?),
        None => None,
    };
    if !a.opts.set.is_empty() && a.design.is_none() {
        return Err(usage_error("--set changes a design: give it with --design FILE"));
    }
    let expected = match &a.design {
        Some(path) => Some(load_expected(path, &a.opts)?),
        None => None,
    };
    if let (Some(items), Some(e)) = (&items, &expected) {
        for item in items {
            if let Item::Send(c) = item {
                for w in command_warnings(c, e) {
                    eprintln!("warning: {w}");
                }
            }
        }
    }
    Ok((items, expected))
}

fn load_expected(path: &std::path::Path, opts: &DesignOpts) -> Result<Expected, Exit> {
    let (sources, file, overrides) = load_sources(path, opts).map_err(usage_error)?;
    let (inst, diags) = snakec_core::check(&sources, file, &overrides);
    print_diagnostics(&sources, &diags);
    let Some(inst) = inst else {
        eprintln!("{}: {}; not monitored", path.display(), snakec_core::diag::render::summary(&diags));
        return Err(Exit::DesignErrors);
    };
    let d = &inst.design;
    let Some(fw) = &d.firmware else {
        return Err(usage_error(format!(
            "{} has no [firmware] table, so there is no firmware to monitor\nhelp: monitor without --design, or give the design the board runs",
            path.display()
        )));
    };
    let channels = match (&d.body, &inst.drive) {
        (Body::Arm(arm), _) => arm.sections * arm.cables,
        (_, Some(drive)) => drive.channels(),
        _ => 0,
    };
    Ok(Expected {
        file: path.display().to_string(),
        name: d.name.clone(),
        family: d.family,
        channels,
        max_kpa: fw.max_pressure.map(|p| p / 1e3),
        deadman: fw.deadman,
        baud: fw.baud,
    })
}

/// What the design says about a command: a bias the firmware would clip, a command this
/// family does not take.
fn command_warnings(c: &Command, e: &Expected) -> Vec<String> {
    let mut w = Vec::new();
    match c.kind {
        Kind::Bias { kpa, .. } => {
            if e.family != Family::Planar {
                w.push(format!(
                    "`{}`: a {} robot does not steer by bias; the firmware will refuse it",
                    c.text,
                    e.family.as_str()
                ));
            } else if let Some(max) = e.max_kpa.filter(|m| kpa > *m) {
                w.push(format!(
                    "`{}`: the bias is above {}'s firmware.max_pressure of {max} kPa; the firmware clips it to {max} kPa",
                    c.text, e.name
                ));
            }
        }
        Kind::Home if e.family != Family::Arm => {
            w.push(format!("`{}`: only the arm homes; the firmware will refuse it", c.text));
        }
        _ => {}
    }
    w
}
