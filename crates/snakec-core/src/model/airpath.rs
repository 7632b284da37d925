//! The air-path compiler: which chamber of which module each shared air path feeds,
//! each module's bending mode over the period, and proof that the map makes a
//! traveling wave.
//!
//! Planar (chapter 2): modules come in types that repeat along the body; a type's row
//! of the routing table gives the path feeding each chamber. A segment's pressure
//! difference Δp = p_left − p_right sets its curvature (eq 4.6). Modes are derived from
//! which side of each segment is pressurized; the letters A-D name the four shapes of
//! a two-segment module as in DESIGN §1, by chamber number: A = both segments pushed
//! from the side opposite chamber 1 (chambers 3, 4), B = opposite then chamber 1's
//! side, C = both from chamber 1's side (chambers 1, 2), D = chamber 1's side then
//! opposite (tail side first). The text names modes by chambers, so the letters do not
//! change when a layout is mirrored left for right.
//!
//! Spiral (chapter 5): three paths; section i's chambers sit rotated by i·γ, so its
//! bending plane is the drive's orientation plus i·γ.
//!
//! Phases are delays: a segment's Δp ≈ A·cos(ωt − φ). A positive phase step from module
//! to module means the wave runs from the tail (module 1) towards the head.

use super::waveform::PressureDrive;
use crate::design::{Body, ChamberPos, Design, Handedness, Phase, Planar, Routing, Side, Spiral, WaveKind};
use std::f64::consts::{PI, TAU};

/// Direction in which a wave runs along the body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Propagation {
    TailToHead,
    HeadToTail,
    None,
}

impl Propagation {
    pub fn as_str(self) -> &'static str {
        match self {
            Propagation::TailToHead => "tail-to-head",
            Propagation::HeadToTail => "head-to-tail",
            Propagation::None => "none",
        }
    }
}

/// A module's shape at one quarter of the period.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeAt {
    /// Quarter index 0..4 (t = qT/4).
    pub quarter: usize,
    /// 1-based chambers above half the amplitude.
    pub pressurized: Vec<usize>,
    /// Per segment, tail side first: +1 if pushed from the left (Δp > 0), −1 from the
    /// right, 0 if neither or both.
    pub shape: Vec<i8>,
    /// A-D for two-segment modules, when the shape is one of the four.
    pub letter: Option<char>,
}

/// One planar module in the map.
#[derive(Clone, Debug, PartialEq)]
pub struct Module {
    /// 1-based, from the tail.
    pub index: usize,
    /// 1-based module type (row of the routing table).
    pub kind: usize,
    /// chamber_paths[c] is the 1-based path feeding chamber c+1.
    pub chamber_paths: Vec<usize>,
    pub modes: Vec<ModeAt>,
}

/// The first harmonic of one segment's Δp.
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentWave {
    pub module: usize,
    pub segment: usize,
    /// Pa (planar) or rad (spiral: the bending-plane angle's rotation).
    pub amplitude: f64,
    /// Delay phase in (−π, π], rad.
    pub phase: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct WaveAnalysis {
    pub segments: Vec<SegmentWave>,
    /// Phase step from one module to the next, rad, wrapped to (−π, π].
    pub phase_step: f64,
    /// Modules per wavelength: 2π / |phase step|.
    pub wavelength_modules: f64,
    pub propagation: Propagation,
    pub traveling: bool,
    /// Why the verdict is what it is, in one sentence.
    pub reason: String,
}

#[derive(Clone, Debug, PartialEq)]
pub struct PlanarMap {
    pub paths: usize,
    pub layout: Vec<ChamberPos>,
    /// The routing table in use (synthesized when the design asked for "auto").
    pub routing: Vec<Vec<usize>>,
    pub synthesized: bool,
    pub modules: Vec<Module>,
    pub wave: WaveAnalysis,
}

/// One spiral section: where each path's chamber sits and how the bending plane turns.
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    pub index: usize,
    /// Angle of the chamber fed by path k+1 around the body axis, in the tail frame, rad.
    pub path_angles: Vec<f64>,
    /// Bending-plane orientation at t = qT/4, rad in [0, 2π).
    pub orientation: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SpiralMap {
    pub sections: Vec<Section>,
    pub wave: WaveAnalysis,
}

#[derive(Clone, Debug, PartialEq)]
pub enum AirPathMap {
    Planar(PlanarMap),
    Spiral(SpiralMap),
}

/// Compiles the air-path map of a design; `None` for designs without air paths (the
/// arm, and planar snakes driven by a prescribed curvature). The design has passed
/// the checks, so a planar map exists and makes a traveling wave.
pub fn compile(d: &Design) -> Option<AirPathMap> {
    match &d.body {
        Body::Planar(_) => planar_of(d).and_then(Result::ok).map(AirPathMap::Planar),
        Body::Spiral(s) => Some(AirPathMap::Spiral(spiral(s, d.waveform.phase, d.waveform.kind))),
        Body::Arm(_) => None,
    }
}

/// The routing rows per module type of a planar design: the air-path map's, or, for a
/// design without pressures (a curvature drive), its table or the synthesized one. The
/// module bodies are printed with these channels.
pub fn routing(d: &Design, map: Option<&AirPathMap>) -> Option<Vec<Vec<usize>>> {
    match (map, &d.body) {
        (Some(AirPathMap::Planar(m)), _) => Some(m.routing.clone()),
        (_, Body::Planar(p)) => match &p.routing {
            Routing::Table(rows) => Some(rows.clone()),
            Routing::Auto => synthesize(p).ok(),
        },
        _ => None,
    }
}

/// Why a planar design has no traveling wave.
#[derive(Clone, Debug, PartialEq)]
pub enum NoWave {
    /// `routing = "auto"` found no table; the reason.
    NoTable(String),
    /// The given table's map does not travel; the reason.
    NotTraveling(String),
}

/// The planar air-path map of a pressure-driven planar design, or why it makes no
/// traveling wave; `None` for other designs.
pub fn planar_of(d: &Design) -> Option<Result<PlanarMap, NoWave>> {
    let Body::Planar(p) = &d.body else { return None };
    let drive = PressureDrive::planar(&d.waveform, p.paths)?;
    let (routing, synthesized) = match &p.routing {
        Routing::Table(rows) => (rows.clone(), false),
        Routing::Auto => match synthesize(p) {
            Ok(rows) => (rows, true),
            Err(why) => return Some(Err(NoWave::NoTable(why))),
        },
    };
    let map = planar_map(p, &drive, routing, synthesized);
    Some(if map.wave.traveling { Ok(map) } else { Err(NoWave::NotTraveling(map.wave.reason.clone())) })
}

/// Δp = left − right across half-module `segment` of a module whose chamber c is fed by
/// path `chamber_paths[c]` (1-based), given each path's pressure (eq 4.6).
pub fn delta_p(layout: &[ChamberPos], chamber_paths: &[usize], segment: usize, pressure: impl Fn(usize) -> f64) -> f64 {
    layout
        .iter()
        .zip(chamber_paths)
        .filter(|(c, _)| c.segment == segment)
        .map(|(c, &k)| c.side.sign() * pressure(k))
        .sum()
}

/// Builds the map for a given routing table (rows already validated as permutations).
pub fn planar_map(p: &Planar, drive: &PressureDrive, routing: Vec<Vec<usize>>, synthesized: bool) -> PlanarMap {
    let segs = p.segments();
    let modules: Vec<Module> = (0..p.modules)
        .map(|m| {
            let kind = m % routing.len();
            let chamber_paths = routing[kind].clone();
            let modes = (0..4)
                .map(|q| {
                    let t = q as f64 * drive.period / 4.0;
                    let high: Vec<bool> =
                        chamber_paths.iter().map(|&k| drive.pressure(k, t) > 0.5 * drive.amplitude).collect();
                    let pressurized = (0..high.len()).filter(|&c| high[c]).map(|c| c + 1).collect();
                    let shape: Vec<i8> = (0..segs)
                        .map(|s| {
                            let side_high =
                                |side| p.layout.iter().zip(&high).any(|(c, &h)| h && c.segment == s && c.side == side);
                            side_high(Side::Left) as i8 - side_high(Side::Right) as i8
                        })
                        .collect();
                    // The letters are relative to chamber 1's side (see the module doc).
                    let own = p.layout.first().map_or(1, |c| c.side.sign() as i8);
                    let relative: Vec<i8> = shape.iter().map(|&x| x * own).collect();
                    let letter = match relative.as_slice() {
                        [-1, -1] => Some('A'),
                        [-1, 1] => Some('B'),
                        [1, 1] => Some('C'),
                        [1, -1] => Some('D'),
                        _ => None,
                    };
                    ModeAt { quarter: q, pressurized, shape, letter }
                })
                .collect();
            Module { index: m + 1, kind: kind + 1, chamber_paths, modes }
        })
        .collect();

    // First harmonic of each segment's Δp, sampled finely over one period.
    let n = 64 * p.paths.max(4);
    let mut segments = Vec::new();
    for m in &modules {
        for s in 0..segs {
            let dp = |t: f64| delta_p(&p.layout, &m.chamber_paths, s, |k| drive.pressure(k, t));
            let (amplitude, phase) = first_harmonic(|u| dp(u * drive.period), n);
            segments.push(SegmentWave { module: m.index, segment: s, amplitude, phase });
        }
    }
    let wave = analyse(&segments, segs, p.modules);
    PlanarMap { paths: p.paths, layout: p.layout.clone(), routing, synthesized, modules, wave }
}

/// Amplitude and delay phase of the first harmonic of a 1-periodic function.
fn first_harmonic(f: impl Fn(f64) -> f64, n: usize) -> (f64, f64) {
    let (mut re, mut im) = (0.0, 0.0);
    for j in 0..n {
        let u = j as f64 / n as f64;
        let x = f(u);
        re += x * (TAU * u).cos();
        im += x * (TAU * u).sin();
    }
    let (re, im) = (2.0 * re / n as f64, 2.0 * im / n as f64);
    // x ≈ re·cos(ωt) + im·sin(ωt) = A·cos(ωt − φ) with φ = atan2(im, re).
    ((re * re + im * im).sqrt(), im.atan2(re))
}

fn wrap(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w <= -PI + 1e-12 {
        PI
    } else {
        w
    }
}

/// The traveling-wave verdict over segments laid out module by module.
fn analyse(segments: &[SegmentWave], segs: usize, modules: usize) -> WaveAnalysis {
    let verdict = |step: f64, traveling: bool, reason: String| {
        let propagation = if !traveling {
            Propagation::None
        } else if step > 0.0 {
            Propagation::TailToHead
        } else {
            Propagation::HeadToTail
        };
        WaveAnalysis {
            segments: segments.to_vec(),
            phase_step: step,
            wavelength_modules: if step.abs() > 1e-9 { TAU / step.abs() } else { f64::INFINITY },
            propagation,
            traveling,
            reason,
        }
    };
    if modules < 2 || segs == 0 {
        return verdict(0.0, false, "a single module cannot carry a phase step from module to module".into());
    }
    let max_amp = segments.iter().map(|s| s.amplitude).fold(0.0, f64::max);
    if max_amp <= 0.0 {
        return verdict(0.0, false, "no segment's pressure difference oscillates".into());
    }
    if let Some(flat) = segments.iter().find(|s| s.amplitude < 0.99 * max_amp) {
        return verdict(
            0.0,
            false,
            format!(
                "segment {} of module {} bends with {:.0}% of the largest amplitude, so the wave is uneven",
                flat.segment + 1,
                flat.module,
                100.0 * flat.amplitude / max_amp
            ),
        );
    }
    let step = wrap(segments[segs].phase - segments[0].phase);
    for i in segs..segments.len() {
        let here = wrap(segments[i].phase - segments[i - segs].phase);
        if (wrap(here - step)).abs() > 1e-6 {
            return verdict(
                step,
                false,
                format!(
                    "the phase step into module {} is {:.1}° but into module 2 it is {:.1}°",
                    segments[i].module,
                    here.to_degrees(),
                    step.to_degrees()
                ),
            );
        }
    }
    if step.abs() < 1e-6 {
        return verdict(step, false, "every module bends in phase: a standing, not a traveling, wave".into());
    }
    if (step.abs() - PI).abs() < 1e-6 {
        return verdict(
            step,
            false,
            "neighbouring modules bend in antiphase: a standing wave with no direction".into(),
        );
    }
    verdict(
        step,
        true,
        format!("every segment bends with equal amplitude and the phase steps by {:.1}° per module", step.to_degrees()),
    )
}

/// Synthesizes a routing table that makes a traveling wave under the lag drive.
///
/// With P paths whose drives are spaced by T/P, pairing path a with the opposite path
/// a + P/2 on the two sides of a segment gives that segment the full-amplitude phase of
/// path a (or of a + P/2, swapped). Giving segment j of module m the phase of lattice
/// point m + j (times −2π/P) uses, in each module, K consecutive points that span half a
/// turn, so they hit each opposite pair exactly once: every row is a permutation and
/// every module steps the phase by −2π/P. P types repeat along the body. For P = 4 this
/// reproduces Table 2.1.
pub fn synthesize(p: &Planar) -> Result<Vec<Vec<usize>>, String> {
    let chambers = p.layout.len();
    let segs = p.segments();
    let paths = p.paths;
    if paths < 3 {
        return Err(format!(
            "with {paths} air path(s) every module bends in phase or in antiphase; a traveling wave needs at least 3 paths"
        ));
    }
    if paths != chambers {
        return Err(format!(
            "each path must feed exactly one chamber of every module, so a module with {chambers} chambers needs exactly {chambers} paths, not {paths}"
        ));
    }
    if chambers != 2 * segs {
        return Err("every segment needs one left and one right chamber".into());
    }
    if p.modules < 2 {
        return Err("a single module cannot carry a phase step; use at least 2 modules".into());
    }
    let half = paths / 2;
    // Chamber 1's side is the reference, as for the mode letters: the table does not
    // change when the layout is mirrored left for right, only the bending does.
    let own = p.layout[0].side;
    // Path k (1-based) has lattice index k-1; the table starts from path half+1 so
    // that P = 4 gives Table 2.1 exactly.
    let rows = (0..paths)
        .map(|t| {
            let mut row = vec![0; chambers];
            for j in 0..segs {
                let lattice = (half + paths * 2 - (t + j) % paths) % paths;
                let own_path = lattice + 1;
                let other_path = (lattice + half) % paths + 1;
                for (c, pos) in p.layout.iter().enumerate() {
                    if pos.segment == j {
                        row[c] = if pos.side == own { own_path } else { other_path };
                    }
                }
            }
            row
        })
        .collect();
    Ok(rows)
}

fn spiral(s: &Spiral, phase: Phase, kind: WaveKind) -> SpiralMap {
    let h = match s.handedness {
        Handedness::Right => 1.0,
        Handedness::Left => -1.0,
    };
    // eq 5.28: orientation φ = 2πt/T forward (lag), −2πt/T backward (lead).
    let sgn = phase.sign();
    let active = kind == WaveKind::Spiral;
    let sections: Vec<Section> = (0..s.sections)
        .map(|i| {
            let twist = h * i as f64 * s.twist;
            Section {
                index: i + 1,
                path_angles: (0..3).map(|k| (TAU * k as f64 / 3.0 + twist).rem_euclid(TAU)).collect(),
                orientation: (0..4).map(|q| (sgn * TAU * q as f64 / 4.0 + twist).rem_euclid(TAU)).collect(),
            }
        })
        .collect();
    // The bending plane of section i turns as cos(ωt·sgn + i·h·γ): a delay of −sgn·h·iγ.
    let segments: Vec<SegmentWave> = (0..s.sections)
        .map(|i| SegmentWave {
            module: i + 1,
            segment: 0,
            amplitude: if active { 1.0 } else { 0.0 },
            phase: wrap(-sgn * h * i as f64 * s.twist),
        })
        .collect();
    SpiralMap { sections, wave: analyse(&segments, 1, s.sections) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::Steer;

    fn snake(modules: usize, paths: usize, layout: &[&str], routing: Routing) -> Planar {
        Planar {
            modules,
            paths,
            layout: layout
                .iter()
                .map(|s| {
                    let (side, segment) = crate::design::read::chamber(s).unwrap();
                    ChamberPos { side, segment }
                })
                .collect(),
            routing,
            module_length: 0.083,
            module_width: 0.024,
            module_height: 0.02,
            wall_thickness: 0.0012,
            bellows: 5,
            channel_diameter: 0.002,
            link_length: 0.004,
            k_b: 5.8e-5,
            line_density: None,
        }
    }

    const LAYOUT: &[&str] = &["left-proximal", "left-distal", "right-proximal", "right-distal"];

    fn table_2_1() -> Vec<Vec<usize>> {
        vec![vec![3, 2, 1, 4], vec![2, 1, 4, 3], vec![1, 4, 3, 2], vec![4, 3, 2, 1]]
    }

    fn drive(paths: usize, phase: Phase) -> PressureDrive {
        PressureDrive {
            kind: WaveKind::PiecewiseLinear,
            paths,
            amplitude: 172e3,
            period: 1.0,
            phase,
            steer: Steer::None,
            bias: 0.0,
        }
    }

    /// The default layout: LAYOUT's mirror image, left for right (§3.3's steering).
    const MIRRORED: &[&str] = &["right-proximal", "right-distal", "left-proximal", "left-distal"];

    #[test]
    fn synthesis_reproduces_table_2_1() {
        // Table 2.1 does not pin the left/right mirror: both layouts give it.
        for layout in [LAYOUT, MIRRORED] {
            let p = snake(6, 4, layout, Routing::Auto);
            assert_eq!(synthesize(&p).unwrap(), table_2_1(), "{layout:?}");
        }
    }

    #[test]
    fn synthesized_tables_are_permutations_and_travel() {
        for segs in 2..=4 {
            let mut layout = Vec::new();
            for side in ["left", "right"] {
                for j in 1..=segs {
                    layout.push(format!("{side}-{j}"));
                }
            }
            let layout: Vec<&str> = layout.iter().map(String::as_str).collect();
            for modules in [2, 3, 5, 9] {
                let p = snake(modules, 2 * segs, &layout, Routing::Auto);
                let rows = synthesize(&p).unwrap();
                for row in &rows {
                    let mut sorted = row.clone();
                    sorted.sort();
                    assert_eq!(sorted, (1..=2 * segs).collect::<Vec<_>>());
                }
                let map = planar_map(&p, &drive(2 * segs, Phase::Lag), rows, true);
                assert!(map.wave.traveling, "{segs} segments, {modules} modules: {}", map.wave.reason);
            }
        }
    }

    #[test]
    fn impossible_synthesis_explains_why() {
        assert!(synthesize(&snake(6, 3, LAYOUT, Routing::Auto)).unwrap_err().contains("exactly 4 paths"));
        assert!(synthesize(&snake(6, 2, &["left-1", "right-1"], Routing::Auto)).unwrap_err().contains("at least 3"));
        assert!(synthesize(&snake(1, 4, LAYOUT, Routing::Auto)).unwrap_err().contains("single module"));
    }

    #[test]
    fn identical_rows_make_no_traveling_wave() {
        let p = snake(6, 4, LAYOUT, Routing::Auto);
        let map = planar_map(&p, &drive(4, Phase::Lag), vec![vec![3, 2, 1, 4]], false);
        assert!(!map.wave.traveling);
    }
}
