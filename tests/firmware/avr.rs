//! The AVR toolchain for the firmware tests (tests/firmware.rs) and the bench tests
//! (tests/bench.rs): the Arduino core built once, a design's firmware built with
//! snakec and compiled with avr-g++, the simavr harness (tests/firmware/harness.c)
//! built once, and the harness command for a firmware with the plant's settings.
#![allow(dead_code)]

use super::common::{self, build, have_cmd, root, scratch};
use snakec_core::design::checks::sensor::sensor_range;
use snakec_core::diag::Sources;
use snakec_core::model::waveform::Drive;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

pub const CORE: &str = "/usr/share/arduino/hardware/arduino/avr/cores/arduino";
pub const VARIANT: &str = "/usr/share/arduino/hardware/arduino/avr/variants/mega";
pub const DEFS: &[&str] = &[
    "-mmcu=atmega2560",
    "-DF_CPU=16000000L",
    "-DARDUINO=10807",
    "-DARDUINO_AVR_MEGA2560",
    "-DARDUINO_ARCH_AVR",
    // gcc-avr 5.4's float.h lacks DECIMAL_DIG, which the core's WString.cpp needs.
    "-DDECIMAL_DIG=__DECIMAL_DIG__",
];
pub const SUPPLY_KPA: f64 = 344.7;
pub const TAU_MS: f64 = 50.0;

pub fn toolchain() -> bool {
    ["avr-gcc", "avr-g++", "avr-gcc-ar", "avr-nm", "avr-size", "gcc"].iter().all(|c| have_cmd(c))
        && common::have("arduino-core-avr", Command::new("test").args(["-f", &format!("{CORE}/Arduino.h")]))
        && common::have("libsimavr-dev", Command::new("test").args(["-f", "/usr/include/simavr/sim_avr.h"]))
}

pub fn run(cmd: &mut Command) -> String {
    let o = cmd.output().unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
    assert!(
        o.status.success(),
        "{cmd:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn cflags(cxx: bool) -> Vec<String> {
    let mut v: Vec<String> =
        ["-c", "-g", "-Os", "-ffunction-sections", "-fdata-sections"].iter().map(|s| s.to_string()).collect();
    if cxx {
        v.extend(
            ["-std=gnu++11", "-fpermissive", "-fno-exceptions", "-fno-threadsafe-statics"]
                .iter()
                .map(|s| s.to_string()),
        );
    } else {
        v.push("-std=gnu11".into());
    }
    v.extend(DEFS.iter().map(|s| s.to_string()));
    v.push(format!("-I{CORE}"));
    v.push(format!("-I{VARIANT}"));
    v
}

/// The Arduino core as a static library, built once per test run.
pub fn core_lib() -> &'static PathBuf {
    static LIB: OnceLock<PathBuf> = OnceLock::new();
    LIB.get_or_init(|| {
        let dir = scratch("arduino-core");
        let mut objs = Vec::new();
        for e in std::fs::read_dir(CORE).expect("core dir") {
            let p = e.expect("entry").path();
            let ext = p.extension().and_then(|x| x.to_str()).unwrap_or("").to_string();
            let obj = dir.join(format!("{}.o", p.file_name().unwrap().to_string_lossy()));
            let mut c = match ext.as_str() {
                "c" => {
                    let mut c = Command::new("avr-gcc");
                    c.args(cflags(false)).arg("-w");
                    c
                }
                "cpp" => {
                    let mut c = Command::new("avr-g++");
                    c.args(cflags(true)).arg("-w");
                    c
                }
                "S" => {
                    let mut c = Command::new("avr-gcc");
                    c.args(["-c", "-g", "-x", "assembler-with-cpp"])
                        .args(DEFS)
                        .arg(format!("-I{CORE}"))
                        .arg(format!("-I{VARIANT}"));
                    c
                }
                _ => continue,
            };
            run(c.arg(&p).arg("-o").arg(&obj));
            objs.push(obj);
        }
        let lib = dir.join("core.a");
        run(Command::new("avr-gcc-ar").arg("rcs").arg(&lib).args(&objs));
        lib
    })
}

/// The simavr harness, built once per test run.
pub fn harness() -> &'static PathBuf {
    static BIN: OnceLock<PathBuf> = OnceLock::new();
    BIN.get_or_init(|| {
        let out = scratch("simavr-harness").join("harness");
        run(Command::new("gcc")
            .args(["-O2", "-Wall", "-Werror", "-o"])
            .arg(&out)
            .arg(root().join("tests/firmware/harness.c"))
            .args(["-lsimavr", "-lm"]));
        out
    })
}

pub struct Firmware {
    pub elf: PathBuf,
    pub drive: Drive,
    pub max_kpa: f64,
    pub fs_kpa: f64,
    pub samples: usize,
    pub channels: usize,
}

/// Builds a design with snakec, compiles its firmware (warnings are errors in the
/// sketch), links it against the core, and returns the ELF with the model instance.
pub fn compile_design(design: &str, sets: &[&str]) -> (PathBuf, snakec_core::model::Instance) {
    compile_design_with(design, sets, &[])
}

/// [`compile_design`] with extra compiler flags (`-DSNAKEC_TEST_HOOKS`).
pub fn compile_design_with(design: &str, sets: &[&str], flags: &[&str]) -> (PathBuf, snakec_core::model::Instance) {
    let path = root().join("designs").join(format!("{design}.toml"));
    // A folder per call: tests of one design run in parallel, and each compiles its
    // objects beside its own build.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let out = if sets.is_empty() {
        build(&path, &format!("fw-{design}-{n}"))
    } else {
        let out = common::scratch(&format!("fw-{design}-{n}"));
        let mut c = common::snakec();
        c.arg("build").arg(&path).arg("-o").arg(&out);
        for s in sets {
            c.args(["--set", s]);
        }
        let o = c.output().expect("run snakec");
        assert!(o.status.success(), "build failed: {}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let dir = out.join("firmware").join(design);
    for f in [format!("{design}.ino"), "waveform.h".into(), "config.h".into()] {
        assert!(dir.join(&f).is_file(), "missing firmware/{design}/{f}");
    }
    let obj = out.join(format!("{design}.o"));
    run(Command::new("avr-g++")
        .args(cflags(true))
        .args(["-Wall", "-Wextra", "-Werror", "-x", "c++"])
        .args(flags)
        .arg(dir.join(format!("{design}.ino")))
        .arg("-o")
        .arg(&obj));
    let elf = out.join(format!("{design}.elf"));
    run(Command::new("avr-gcc")
        .args(["-Os", "-g", "-Wl,--gc-sections", "-mmcu=atmega2560", "-o"])
        .arg(&elf)
        .arg(&obj)
        .arg(core_lib())
        .arg("-lm"));

    let mut sources = Sources::default();
    let id = sources.add(path.display().to_string(), std::fs::read_to_string(&path).unwrap());
    let o: Vec<_> = sets.iter().map(|s| sources.add("--set", s.to_string())).collect();
    let (inst, diags) = snakec_core::check(&sources, id, &o);
    (elf, inst.unwrap_or_else(|| panic!("{design}: {diags:?}")))
}

pub fn firmware(design: &str) -> Firmware {
    firmware_with(design, &[])
}

/// The firmware of a design with `--set` overrides.
pub fn firmware_with(design: &str, sets: &[&str]) -> Firmware {
    firmware_flags(design, sets, &[])
}

/// The firmware of a design with `--set` overrides and extra compiler flags.
pub fn firmware_flags(design: &str, sets: &[&str], flags: &[&str]) -> Firmware {
    let (elf, inst) = compile_design_with(design, sets, flags);
    firmware_of(elf, &inst)
}

/// A pressure robot's compiled firmware with what the tests need of its instance.
pub fn firmware_of(elf: PathBuf, inst: &snakec_core::model::Instance) -> Firmware {
    let fw = inst.design.firmware.clone().expect("firmware section");
    let drive = inst.drive.clone().expect("pressure drive");
    Firmware {
        elf,
        channels: drive.channels(),
        drive,
        max_kpa: fw.max_pressure.unwrap() / 1e3,
        fs_kpa: sensor_range(&fw.sensor).unwrap() / 1e3,
        samples: fw.samples,
    }
}

/// Symbol (address, size, type) from avr-nm.
pub fn symbol(elf: &Path, name: &str) -> Option<(u64, u64, char)> {
    let nm = run(Command::new("avr-nm").args(["-S", "-C"]).arg(elf));
    nm.lines().find_map(|l| {
        let f: Vec<&str> = l.split_whitespace().collect();
        (f.len() == 4 && f[3] == name).then(|| {
            (
                u64::from_str_radix(f[0], 16).unwrap(),
                u64::from_str_radix(f[1], 16).unwrap(),
                f[2].chars().next().unwrap(),
            )
        })
    })
}

/// Flash (.text + .data) and RAM (.data + .bss + .noinit) from `avr-size -A`.
pub fn sizes(elf: &Path) -> (u64, u64) {
    let out = run(Command::new("avr-size").arg("-A").arg(elf));
    let sec = |name: &str| -> u64 {
        out.lines()
            .find_map(|l| {
                let f: Vec<&str> = l.split_whitespace().collect();
                (f.len() >= 2 && f[0] == name).then(|| f[1].parse().unwrap())
            })
            .unwrap_or(0)
    };
    (sec(".text") + sec(".data"), sec(".data") + sec(".bss") + sec(".noinit"))
}

/// The harness running a firmware against the pneumatic plant (supply SUPPLY_KPA, time
/// constant TAU_MS) for up to `ms` of simulated time, its duties and longest tick
/// watched in RAM; more options (commands, faults, a pty) are added by the caller.
pub fn harness_cmd(fw: &Firmware, ms: f64) -> Command {
    let (duty, _, _) = symbol(&fw.elf, "g_duty").expect("g_duty symbol");
    let (busy, _, _) = symbol(&fw.elf, "g_busy_max_us").expect("g_busy_max_us symbol");
    let adc: Vec<String> = (0..fw.channels).map(|c| c.to_string()).collect();
    let mut c = Command::new(harness());
    c.arg(&fw.elf)
        .args(["--ms", &ms.to_string(), "--duty-addr", &format!("{duty:x}"), "--busy-addr", &format!("{busy:x}")])
        .args(["--adc", &adc.join(",")])
        .args([
            "--fs-kpa",
            &fw.fs_kpa.to_string(),
            "--supply-kpa",
            &SUPPLY_KPA.to_string(),
            "--tau-ms",
            &TAU_MS.to_string(),
        ]);
    c
}
