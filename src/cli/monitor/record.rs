//! Telemetry in SI and the recording in DIR: telemetry.csv and events.csv are written as
//! the session goes, to hidden temporary siblings that are renamed into place at the
//! end ([`super::super::staged`]), and telemetry.svg is drawn from the rows at the end.

use super::super::staged::Staged;
use snakec_emit::telemetry_svg::{self, Marker, Quantity, Row};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A column of the firmware's telemetry header, and what it becomes in SI.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    /// `t_ms` → `time_s`.
    Time,
    /// `set_<i>` kPa → `set_<i>_pa`.
    Set(usize),
    /// `meas_<i>` kPa → `meas_<i>_pa`.
    Meas(usize),
    /// `pwm_<i>` 0–255 → `duty_<i>` 0–1.
    Pwm(usize),
    /// `target_<i>` → `target_<i>_steps`.
    Target(usize),
    /// `pos_<i>` → `pos_<i>_steps`.
    Pos(usize),
    /// Anything else, kept as it is.
    Raw(String),
}

impl Column {
    fn parse(name: &str) -> Column {
        let n = name.trim();
        let idx = |p: &str| n.strip_prefix(p).and_then(|i| i.parse::<usize>().ok());
        if n == "t_ms" {
            Column::Time
        } else if let Some(i) = idx("set_") {
            Column::Set(i)
        } else if let Some(i) = idx("meas_") {
            Column::Meas(i)
        } else if let Some(i) = idx("pwm_") {
            Column::Pwm(i)
        } else if let Some(i) = idx("target_") {
            Column::Target(i)
        } else if let Some(i) = idx("pos_") {
            Column::Pos(i)
        } else {
            Column::Raw(n.to_string())
        }
    }

    pub fn si_name(&self) -> String {
        match self {
            Column::Time => "time_s".into(),
            Column::Set(i) => format!("set_{i}_pa"),
            Column::Meas(i) => format!("meas_{i}_pa"),
            Column::Pwm(i) => format!("duty_{i}"),
            Column::Target(i) => format!("target_{i}_steps"),
            Column::Pos(i) => format!("pos_{i}_steps"),
            Column::Raw(s) => s.clone(),
        }
    }

    /// The firmware's value in SI.
    pub fn to_si(&self, v: f64) -> f64 {
        match self {
            Column::Time => v / 1e3,
            Column::Set(_) | Column::Meas(_) => v * 1e3,
            Column::Pwm(_) => v / 255.0,
            _ => v,
        }
    }
}

/// The telemetry's columns, from the header line (or made up from the design).
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    pub columns: Vec<Column>,
}

impl Layout {
    pub fn from_header(header: &str) -> Layout {
        Layout { columns: header.trim().split(',').map(Column::parse).collect() }
    }

    /// The header a firmware of `channels` channels sends (arm: cables).
    pub fn of(arm: bool, channels: usize) -> Layout {
        let mut h = String::from("t_ms");
        let groups: &[&str] = if arm { &["target_", "pos_"] } else { &["set_", "meas_", "pwm_"] };
        for g in groups {
            for i in 0..channels {
                h.push_str(&format!(",{g}{i}"));
            }
        }
        Layout::from_header(&h)
    }

    /// A guess from a telemetry line's width when no header was heard and no design
    /// given: 1 + 3n fields is a pressure robot, else 1 + 2n an arm.
    pub fn guess(fields: usize) -> Option<Layout> {
        let n = fields.checked_sub(1)?;
        if n > 0 && n % 3 == 0 {
            Some(Layout::of(false, n / 3))
        } else if n > 0 && n % 2 == 0 {
            Some(Layout::of(true, n / 2))
        } else {
            None
        }
    }

    pub fn arm(&self) -> bool {
        self.columns.iter().any(|c| matches!(c, Column::Target(_) | Column::Pos(_)))
    }

    pub fn channels(&self) -> usize {
        self.columns
            .iter()
            .filter_map(|c| match c {
                Column::Set(i) | Column::Meas(i) | Column::Pwm(i) | Column::Target(i) | Column::Pos(i) => Some(i + 1),
                _ => None,
            })
            .max()
            .unwrap_or(0)
    }

    pub fn csv_header(&self) -> String {
        self.columns.iter().map(Column::si_name).collect::<Vec<_>>().join(",")
    }

    /// A telemetry line in SI, in the header's order; None when it does not fit.
    pub fn convert(&self, line: &str) -> Option<Vec<f64>> {
        let fields: Vec<&str> = line.trim().split(',').collect();
        if fields.len() != self.columns.len() {
            return None;
        }
        fields.iter().zip(&self.columns).map(|(f, c)| f.trim().parse::<f64>().ok().map(|v| c.to_si(v))).collect()
    }

    /// A converted line as the plot's row (setpoint or target, measurement or position).
    pub fn row(&self, si: &[f64]) -> Row {
        let n = self.channels();
        let (mut set, mut meas) = (vec![f64::NAN; n], vec![f64::NAN; n]);
        let mut time_s = f64::NAN;
        for (c, &v) in self.columns.iter().zip(si) {
            match c {
                Column::Time => time_s = v,
                Column::Set(i) | Column::Target(i) => set[*i] = v,
                Column::Meas(i) | Column::Pos(i) => meas[*i] = v,
                _ => {}
            }
        }
        Row { time_s, set, meas }
    }

    /// The duty of each channel, 0–1, where the header has one.
    pub fn duties(&self, si: &[f64]) -> Vec<(usize, f64)> {
        self.columns
            .iter()
            .zip(si)
            .filter_map(|(c, &v)| match c {
                Column::Pwm(i) => Some((*i, v)),
                _ => None,
            })
            .collect()
    }
}

/// A number as the CSV holds it: shortest text, 9 significant digits at most.
pub fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{}", snakec_emit::num::r(v))
    } else {
        String::new()
    }
}

/// A CSV field, quoted.
fn quote(s: &str) -> String {
    format!("\"{}\"", s.replace('"', "\"\""))
}

/// One file of the recording, written as the session goes.
struct Stream {
    staged: Staged,
    out: BufWriter<File>,
    path: PathBuf,
}

impl Stream {
    fn create(path: PathBuf) -> Result<Stream, String> {
        let (staged, f) = Staged::create(&path).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        Ok(Stream { staged, out: BufWriter::new(f), path })
    }

    fn finish(self) -> Result<(), String> {
        let Stream { staged, mut out, path } = self;
        out.flush().map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        drop(out);
        staged.commit().map_err(|e| format!("cannot write {}: {e}", path.display()))
    }
}

/// The recording in DIR.
pub struct Recorder {
    pub dir: PathBuf,
    telemetry: Stream,
    events: Stream,
    header: bool,
    failed: Option<String>,
}

impl Recorder {
    /// Creates DIR and the two streams (so that a folder that cannot be written is found
    /// before the robot moves).
    pub fn create(dir: &Path) -> Result<Recorder, String> {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        let telemetry = Stream::create(dir.join("telemetry.csv"))?;
        let mut events = Stream::create(dir.join("events.csv"))?;
        let _ = writeln!(events.out, "time_s,kind,text");
        Ok(Recorder { dir: dir.to_path_buf(), telemetry, events, header: false, failed: None })
    }

    fn note(&mut self, r: std::io::Result<()>, which: &str) {
        if let (Err(e), None) = (r, &self.failed) {
            self.failed = Some(format!("cannot write {}: {e}", self.dir.join(which).display()));
        }
    }

    pub fn event(&mut self, time_s: f64, kind: &str, text: &str) {
        let r = writeln!(self.events.out, "{},{kind},{}", num(time_s), quote(text));
        self.note(r, "events.csv");
    }

    pub fn telemetry(&mut self, layout: &Layout, si: &[f64]) {
        if !self.header {
            self.header = true;
            let r = writeln!(self.telemetry.out, "{}", layout.csv_header());
            self.note(r, "telemetry.csv");
        }
        let line = si.iter().map(|&v| num(v)).collect::<Vec<_>>().join(",");
        let r = writeln!(self.telemetry.out, "{line}");
        self.note(r, "telemetry.csv");
    }

    /// Puts telemetry.csv and events.csv in place and draws telemetry.svg.
    pub fn finish(
        mut self,
        title: &str,
        layout: Option<&Layout>,
        rows: &[Row],
        faults: &[Marker],
    ) -> Result<(), String> {
        if !self.header {
            let h = layout.map_or_else(|| "time_s".to_string(), Layout::csv_header);
            let r = writeln!(self.telemetry.out, "{h}");
            self.note(r, "telemetry.csv");
        }
        if let Some(e) = self.failed.take() {
            return Err(e);
        }
        self.telemetry.finish()?;
        self.events.finish()?;
        let quantity = if layout.is_some_and(Layout::arm) { Quantity::Steps } else { Quantity::Pressure };
        let svg =
            telemetry_svg::svg(title, quantity, rows, faults).map_err(|e| format!("cannot draw the plot: {e}"))?;
        let path = self.dir.join("telemetry.svg");
        let (staged, mut f) = Staged::create(&path).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        f.write_all(svg.as_bytes()).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        drop(f);
        staged.commit().map_err(|e| format!("cannot write {}: {e}", path.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pressure_telemetry_becomes_si() {
        let l = Layout::from_header("t_ms,set_0,set_1,meas_0,meas_1,pwm_0,pwm_1");
        assert_eq!(l.csv_header(), "time_s,set_0_pa,set_1_pa,meas_0_pa,meas_1_pa,duty_0,duty_1");
        assert_eq!((l.channels(), l.arm()), (2, false));
        let si = l.convert("1500,20.00,0.00,19.87,-0.25,255,51").unwrap();
        let shown: Vec<String> = si.iter().map(|&v| num(v)).collect();
        assert_eq!(shown, ["1.5", "20000", "0", "19870", "-250", "1", "0.2"]);
        let row = l.row(&si);
        assert_eq!((row.time_s, row.set.clone(), row.meas.clone()), (1.5, vec![20000.0, 0.0], vec![19870.0, -250.0]));
        assert_eq!(l.duties(&si), vec![(0, 1.0), (1, 0.2)]);
        assert!(l.convert("1500,20.00").is_none());
        assert!(l.convert("1500,a,0,0,0,0,0").is_none());
        assert_eq!(Layout::of(false, 2), l);
    }

    #[test]
    fn arm_telemetry_keeps_its_steps() {
        let l = Layout::from_header("t_ms,target_0,target_1,pos_0,pos_1");
        assert_eq!(l.csv_header(), "time_s,target_0_steps,target_1_steps,pos_0_steps,pos_1_steps");
        assert!(l.arm());
        assert_eq!(l.convert("20,-120,40,-118,40").unwrap(), vec![0.02, -120.0, 40.0, -118.0, 40.0]);
        assert_eq!(Layout::guess(5), Some(l));
        assert_eq!(Layout::guess(7).map(|g| (g.arm(), g.channels())), Some((false, 2)));
    }

    #[test]
    fn the_recording_appears_whole_at_the_end() {
        let dir = std::env::temp_dir().join(format!("snakec-monitor-rec-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut r = Recorder::create(&dir).unwrap();
        let l = Layout::of(false, 1);
        r.event(0.0, "sent", "N0 ?*173");
        r.event(0.1, "ok", "OK \"quoted\"");
        r.telemetry(&l, &l.convert("100,1.00,0.50,128").unwrap());
        assert!(!dir.join("telemetry.csv").exists(), "written before the end");
        r.finish("t", Some(&l), &[], &[]).unwrap();
        let t = std::fs::read_to_string(dir.join("telemetry.csv")).unwrap();
        assert_eq!(t, "time_s,set_0_pa,meas_0_pa,duty_0\n0.1,1000,500,0.501960784\n");
        let e = std::fs::read_to_string(dir.join("events.csv")).unwrap();
        assert_eq!(e, "time_s,kind,text\n0,sent,\"N0 ?*173\"\n0.1,ok,\"OK \"\"quoted\"\"\"\n");
        assert!(std::fs::read_to_string(dir.join("telemetry.svg")).unwrap().contains("</svg>"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
