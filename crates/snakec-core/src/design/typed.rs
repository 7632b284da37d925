//! Typed extraction: the checked tree becomes a [`Design`].
//!
//! Types, units and ranges were checked by `read`, and defaults were filled in, so the
//! lookups here only fail where a field depends on the family (a `[spiral]` table on a
//! planar robot, a spiral drive without a bend angle). Those are reported here.

use super::read::{chamber, CTable, C, V};
use super::*;
use crate::diag::{Code, Diagnostic};

struct Get<'a> {
    t: &'a CTable,
}

impl<'a> Get<'a> {
    fn of(c: &'a C) -> Get<'a> {
        static EMPTY: CTable = CTable { fields: Vec::new() };
        match &c.v {
            V::Table(t) => Get { t },
            _ => Get { t: &EMPTY },
        }
    }
    fn num(&self, k: &str) -> f64 {
        self.opt_num(k).unwrap_or(0.0)
    }
    fn opt_num(&self, k: &str) -> Option<f64> {
        match self.t.get(k).map(|c| &c.v) {
            Some(V::Num(x)) => Some(*x),
            Some(V::Int(n)) => Some(*n as f64),
            _ => None,
        }
    }
    fn int(&self, k: &str) -> usize {
        self.opt_int(k).unwrap_or(0)
    }
    fn opt_int(&self, k: &str) -> Option<usize> {
        match self.t.get(k).map(|c| &c.v) {
            Some(V::Int(n)) => Some((*n).max(0) as usize),
            _ => None,
        }
    }
    fn str(&self, k: &str) -> &'a str {
        match self.t.get(k).map(|c| &c.v) {
            Some(V::Str(s)) => s,
            _ => "",
        }
    }
    fn bool(&self, k: &str) -> bool {
        matches!(self.t.get(k).map(|c| &c.v), Some(V::Bool(true)))
    }
    fn list(&self, k: &str) -> &'a [C] {
        match self.t.get(k).map(|c| &c.v) {
            Some(V::List(items)) => items,
            _ => &[],
        }
    }
    fn nums(&self, k: &str) -> Vec<f64> {
        self.list(k)
            .iter()
            .filter_map(|c| match c.v {
                V::Num(x) => Some(x),
                V::Int(n) => Some(n as f64),
                _ => None,
            })
            .collect()
    }
    fn pins(&self, k: &str) -> Vec<u8> {
        self.nums(k).into_iter().map(|x| x as u8).collect()
    }
    fn vec3(&self, k: &str) -> Option<[f64; 3]> {
        let v = self.nums(k);
        (v.len() == 3).then(|| [v[0], v[1], v[2]])
    }
    fn sub(&self, k: &str) -> Option<Get<'a>> {
        self.t.get(k).map(Get::of)
    }
    fn has(&self, k: &str) -> bool {
        self.t.get(k).is_some()
    }
}

pub fn extract(tree: C, diags: &mut Vec<Diagnostic>) -> Option<Design> {
    let root = Get::of(&tree);
    let robot = root.sub("robot")?;
    // The reader has checked every word against the spec, which lists these words.
    let family = Family::parse(robot.str("family")).unwrap_or(Family::Planar);
    let before = diags.len();
    for &other in Family::WORDS {
        if other != family.as_str() {
            if let Some(e) = root.t.get(other) {
                diags.push(
                    Diagnostic::error(
                        Code::FamilyMismatch,
                        format!("[{other}] is given, but the robot's family is \"{}\"", family.as_str()),
                    )
                    .at(e.span.clone(), format!("not used by a {} robot", family.as_str()))
                    .hint(format!("remove [{other}], or set `robot.family = \"{other}\"` if that is what you meant")),
                );
            }
        }
    }
    let family_span = robot.t.get("family").map(|c| c.span.clone()).unwrap_or(tree.span.clone());
    let Some(b) = root.sub(family.as_str()) else {
        diags.push(
            Diagnostic::error(
                Code::FamilyMismatch,
                format!("a {} robot needs a [{}] table", family.as_str(), family.as_str()),
            )
            .at(family_span, "family chosen here")
            .hint(format!("add a [{}] table; see docs/design-language.md", family.as_str())),
        );
        return None;
    };
    let body = match family {
        Family::Planar => Body::Planar(Planar {
            modules: b.int("modules"),
            paths: b.int("paths"),
            layout: b
                .list("layout")
                .iter()
                .filter_map(|c| match &c.v {
                    V::Str(s) => chamber(s),
                    _ => None,
                })
                .map(|(side, segment)| ChamberPos { side, segment })
                .collect(),
            routing: match b.t.get("routing").map(|c| &c.v) {
                Some(V::List(rows)) => Routing::Table(
                    rows.iter()
                        .map(|r| Get::of(&wrap(r)).nums("r").into_iter().map(|x| x as usize).collect())
                        .collect(),
                ),
                _ => Routing::Auto,
            },
            module_length: 0.0,
            module_width: 0.0,
            module_height: 0.0,
            wall_thickness: 0.0,
            bellows: b.int("bellows"),
            channel_diameter: 0.0,
            link_length: 0.0,
            k_b: 0.0,
            line_density: None,
        }),
        Family::Spiral => Body::Spiral(Spiral {
            sections: b.int("sections"),
            twist: 0.0,
            handedness: Handedness::parse(b.str("handedness")).unwrap_or(Handedness::Right),
            section_length: 0.0,
            radius: 0.0,
            chamber_inner_radius: 0.0,
            chamber_outer_radius: 0.0,
            chamber_span: 0.0,
            ei: None,
            tube_radius: 0.0,
            bellows: b.int("bellows"),
            wall_thickness: 0.0,
            draft: 0.0,
            fit_clearance: 0.0,
        }),
        Family::Arm => Body::Arm(Arm {
            sections: b.int("sections"),
            section_length: 0.0,
            radius: 0.0,
            cables: b.int("cables"),
            cable_offset: 0.0,
            endcap_thickness: 0.0,
            backbone_diameter: 0.0,
            cavity_diameter: 0.0,
            k_b: 0.0,
            k_c: 0.0,
            pulley_radius: 0.0,
            steps_per_rev: b.int("steps_per_rev") as u32,
            microsteps: b.int("microsteps") as u32,
            fit_clearance: 0.0,
            trajectory: b.sub("trajectory").and_then(|t| trajectory(&t, diags)),
            tolerance: b.sub("trajectory").map_or(1e-3, |t| t.num("tolerance")),
        }),
    };

    let w = root.sub("waveform")?;
    let kind = WaveKind::parse(w.str("kind")).unwrap_or(WaveKind::Cable);
    let kind_span = w.t.get("kind").map(|c| c.span.clone()).unwrap_or(tree.span.clone());
    let allowed = family.drives();
    if !allowed.contains(&kind) {
        diags.push(
            Diagnostic::error(
                Code::FamilyMismatch,
                format!("a {} robot cannot be driven by a \"{}\" waveform", family.as_str(), w.str("kind")),
            )
            .at(kind_span.clone(), "wrong drive for this family")
            .hint(format!("use one of: {}", allowed.iter().map(|k| k.as_str()).collect::<Vec<_>>().join(", "))),
        );
    }
    let needs = |field: &str, why: &str, example: &str, diags: &mut Vec<Diagnostic>| {
        if !w.has(field) {
            diags.push(
                Diagnostic::error(Code::MissingField, format!("missing field `waveform.{field}`"))
                    .at(kind_span.clone(), why.to_string())
                    .hint(format!("add `{field} = {example}` to [waveform]")),
            );
        }
    };
    match kind {
        WaveKind::PiecewiseLinear | WaveKind::Sinusoidal => {
            needs("amplitude", "a pressure wave needs its amplitude p_m", "\"25 psi\"", diags)
        }
        WaveKind::Spiral => needs("bend", "the eq 5.28 allocation needs the target bend angle", "\"90 deg\"", diags),
        WaveKind::Curvature => {
            needs("epsilon", "a curvature wave needs its amplitude ε", "5.7", diags);
            needs("wavenumber", "a curvature wave needs its wavenumber k", "1.0", diags);
        }
        WaveKind::Cable => {}
    }
    let waveform = Waveform {
        kind,
        amplitude: 0.0,
        period: 0.0,
        phase: Phase::parse(w.str("phase")).unwrap_or(Phase::Lag),
        steer: Steer::parse(w.str("steer")).unwrap_or(Steer::None),
        bias: 0.0,
        bend: None,
        epsilon: None,
        wavenumber: None,
    };

    let m = root.sub("material")?;
    let material = Material { name: m.str("name").to_string(), youngs_modulus: None, density: None, poisson: 0.0 };
    // Plain numbers are filled in from [`NUMBERS`] below; the tables must exist.
    root.sub("friction")?;
    let friction = Friction { mu_f: 0.0, mu_b: 0.0, mu_t: 0.0 };
    let skin = root.sub("skin").map(|s| Skin {
        shape: ScaleShape::parse(s.str("shape")).unwrap_or(ScaleShape::Triangular),
        width: s.num("width"),
        length: s.num("length"),
        opening_angle: s.num("opening_angle"),
        arrangement: Arrangement::parse(s.str("arrangement")).unwrap_or(Arrangement::Ra),
        rows: s.int("rows"),
        pitch: s.num("pitch"),
        base_thickness: s.num("base_thickness"),
        scale_thickness: s.num("scale_thickness"),
        substrate: s.str("substrate").to_string(),
        friction: s
            .sub("friction")
            .map(|ft| {
                ft.t.fields
                    .iter()
                    .map(|(name, c)| {
                        let g = Get::of(c);
                        (
                            name.clone(),
                            FrictionTable {
                                theta: g.nums("theta"),
                                mu: g.nums("mu"),
                                placeholder: g.bool("placeholder"),
                                source: g.str("source").to_string(),
                            },
                        )
                    })
                    .collect()
            })
            .unwrap_or_default(),
    });
    root.sub("environment")?;
    let environment = Environment { pipe_diameter: None, gravity: 0.0 };
    let firmware = root.sub("firmware").map(|f| {
        let pid = f.sub("pid");
        let gain = |k: &str| pid.as_ref().map_or(0.0, |p| p.num(k));
        Firmware {
            board: f.str("board").to_string(),
            sensor: f.str("sensor").to_string(),
            valve_pins: f.pins("valve_pins"),
            sensor_pins: f.pins("sensor_pins"),
            step_pins: f.pins("step_pins"),
            dir_pins: f.pins("dir_pins"),
            pid: Pid { kp: gain("kp"), ki: gain("ki"), kd: gain("kd") },
            loop_rate: f.num("loop_rate"),
            samples: f.int("samples"),
            max_pressure: f.opt_num("max_pressure"),
            baud: f.int("baud") as u32,
            deadman: f.opt_num("deadman"),
            telemetry_rate: f.opt_num("telemetry_rate"),
            leak_time: f.num("leak_time"),
            leak_margin: f.num("leak_margin"),
        }
    });
    let sim = root.sub("simulation")?;
    let simulation = Simulation {
        body_points: sim.int("body_points"),
        steps_per_period: sim.int("steps_per_period"),
        inertia: Inertia::parse(sim.str("inertia")).unwrap_or(Inertia::Full),
        friction_law: FrictionLaw::parse(sim.str("friction_law")).unwrap_or(FrictionLaw::Hu),
        periods: sim.int("periods"),
        restart_steps: sim.int("restart_steps"),
    };
    let ex = root.sub("export")?;
    let export = Export {
        links_per_half_module: ex.opt_int("links_per_half_module"),
        shape_tolerance: ex.num("shape_tolerance"),
        actuators: Actuators::parse(ex.str("actuators")).unwrap_or(Actuators::AirPaths),
    };
    let poses = root
        .list("poses")
        .iter()
        .map(|c| {
            let g = Get::of(c);
            let bend = g.nums("bend");
            let direction = if g.has("direction") { g.nums("direction") } else { vec![0.0; bend.len()] };
            Pose { name: g.str("name").to_string(), bend, direction }
        })
        .collect();
    let name = robot.str("name").to_string();
    let description = robot.str("description").to_string();
    if diags[before..].iter().any(Diagnostic::is_error) {
        return None;
    }
    let mut design = Design {
        name,
        description,
        family,
        body,
        material,
        waveform,
        friction,
        skin,
        environment,
        firmware,
        simulation,
        export,
        poses,
        tree,
    };
    for (path, set) in NUMBERS {
        if let Some(v) = number_at(&design.tree, path) {
            set(&mut design, v);
        }
    }
    Some(design)
}

/// Wraps a list value in a one-field table so the list helpers apply to it.
/// Writes a number into a typed design; false when the design has no such field (a
/// spiral field on a planar robot).
pub type Setter = fn(&mut Design, f64) -> bool;

/// Where each plain number of the language lands in the typed design, by dotted path.
/// [`extract`] fills these fields through this table and a sweep writes its points
/// through it, so the reader and the sweep cannot put a value in different places.
pub const NUMBERS: &[(&str, Setter)] = &[
    ("planar.module_length", |d, v| put(planar(d).map(|x| &mut x.module_length), v)),
    ("planar.module_width", |d, v| put(planar(d).map(|x| &mut x.module_width), v)),
    ("planar.module_height", |d, v| put(planar(d).map(|x| &mut x.module_height), v)),
    ("planar.wall_thickness", |d, v| put(planar(d).map(|x| &mut x.wall_thickness), v)),
    ("planar.channel_diameter", |d, v| put(planar(d).map(|x| &mut x.channel_diameter), v)),
    ("planar.link_length", |d, v| put(planar(d).map(|x| &mut x.link_length), v)),
    ("planar.k_b", |d, v| put(planar(d).map(|x| &mut x.k_b), v)),
    ("planar.line_density", |d, v| put_opt(planar(d).map(|x| &mut x.line_density), v)),
    ("spiral.twist", |d, v| put(spiral(d).map(|x| &mut x.twist), v)),
    ("spiral.section_length", |d, v| put(spiral(d).map(|x| &mut x.section_length), v)),
    ("spiral.radius", |d, v| put(spiral(d).map(|x| &mut x.radius), v)),
    ("spiral.chamber_inner_radius", |d, v| put(spiral(d).map(|x| &mut x.chamber_inner_radius), v)),
    ("spiral.chamber_outer_radius", |d, v| put(spiral(d).map(|x| &mut x.chamber_outer_radius), v)),
    ("spiral.chamber_span", |d, v| put(spiral(d).map(|x| &mut x.chamber_span), v)),
    ("spiral.ei", |d, v| put_opt(spiral(d).map(|x| &mut x.ei), v)),
    ("spiral.tube_radius", |d, v| put(spiral(d).map(|x| &mut x.tube_radius), v)),
    ("spiral.wall_thickness", |d, v| put(spiral(d).map(|x| &mut x.wall_thickness), v)),
    ("spiral.draft", |d, v| put(spiral(d).map(|x| &mut x.draft), v)),
    ("spiral.fit_clearance", |d, v| put(spiral(d).map(|x| &mut x.fit_clearance), v)),
    ("arm.section_length", |d, v| put(arm(d).map(|x| &mut x.section_length), v)),
    ("arm.radius", |d, v| put(arm(d).map(|x| &mut x.radius), v)),
    ("arm.cable_offset", |d, v| put(arm(d).map(|x| &mut x.cable_offset), v)),
    ("arm.endcap_thickness", |d, v| put(arm(d).map(|x| &mut x.endcap_thickness), v)),
    ("arm.backbone_diameter", |d, v| put(arm(d).map(|x| &mut x.backbone_diameter), v)),
    ("arm.cavity_diameter", |d, v| put(arm(d).map(|x| &mut x.cavity_diameter), v)),
    ("arm.k_b", |d, v| put(arm(d).map(|x| &mut x.k_b), v)),
    ("arm.k_c", |d, v| put(arm(d).map(|x| &mut x.k_c), v)),
    ("arm.pulley_radius", |d, v| put(arm(d).map(|x| &mut x.pulley_radius), v)),
    ("arm.fit_clearance", |d, v| put(arm(d).map(|x| &mut x.fit_clearance), v)),
    ("waveform.amplitude", |d, v| put(Some(&mut d.waveform).map(|x| &mut x.amplitude), v)),
    ("waveform.period", |d, v| put(Some(&mut d.waveform).map(|x| &mut x.period), v)),
    ("waveform.bias", |d, v| put(Some(&mut d.waveform).map(|x| &mut x.bias), v)),
    ("waveform.bend", |d, v| put_opt(Some(&mut d.waveform).map(|x| &mut x.bend), v)),
    ("waveform.epsilon", |d, v| put_opt(Some(&mut d.waveform).map(|x| &mut x.epsilon), v)),
    ("waveform.wavenumber", |d, v| put_opt(Some(&mut d.waveform).map(|x| &mut x.wavenumber), v)),
    ("material.youngs_modulus", |d, v| put_opt(Some(&mut d.material).map(|x| &mut x.youngs_modulus), v)),
    ("material.density", |d, v| put_opt(Some(&mut d.material).map(|x| &mut x.density), v)),
    ("material.poisson", |d, v| put(Some(&mut d.material).map(|x| &mut x.poisson), v)),
    ("friction.mu_f", |d, v| put(Some(&mut d.friction).map(|x| &mut x.mu_f), v)),
    ("friction.mu_b", |d, v| put(Some(&mut d.friction).map(|x| &mut x.mu_b), v)),
    ("friction.mu_t", |d, v| put(Some(&mut d.friction).map(|x| &mut x.mu_t), v)),
    ("environment.pipe_diameter", |d, v| put_opt(Some(&mut d.environment).map(|x| &mut x.pipe_diameter), v)),
    ("environment.gravity", |d, v| put(Some(&mut d.environment).map(|x| &mut x.gravity), v)),
];

/// The setter of a plain number, by dotted path.
pub fn setter(path: &str) -> Option<Setter> {
    NUMBERS.iter().find(|(p, _)| *p == path).map(|&(_, s)| s)
}

fn put(slot: Option<&mut f64>, v: f64) -> bool {
    slot.map(|x| *x = v).is_some()
}

fn put_opt(slot: Option<&mut Option<f64>>, v: f64) -> bool {
    slot.map(|x| *x = Some(v)).is_some()
}

fn planar(d: &mut Design) -> Option<&mut Planar> {
    match &mut d.body {
        Body::Planar(p) => Some(p),
        _ => None,
    }
}

fn spiral(d: &mut Design) -> Option<&mut Spiral> {
    match &mut d.body {
        Body::Spiral(s) => Some(s),
        _ => None,
    }
}

fn arm(d: &mut Design) -> Option<&mut Arm> {
    match &mut d.body {
        Body::Arm(a) => Some(a),
        _ => None,
    }
}

/// The number at a dotted path of the checked tree, if the design has one.
pub fn number_at(tree: &C, path: &str) -> Option<f64> {
    let mut node = tree;
    for key in path.split('.') {
        match &node.v {
            V::Table(t) => node = t.get(key)?,
            _ => return None,
        }
    }
    match node.v {
        V::Num(x) => Some(x),
        V::Int(n) => Some(n as f64),
        _ => None,
    }
}

fn wrap(c: &C) -> C {
    C { v: V::Table(CTable { fields: vec![("r".into(), c.clone())] }), span: c.span.clone(), given: c.given }
}

fn trajectory(t: &Get<'_>, diags: &mut Vec<Diagnostic>) -> Option<Trajectory> {
    let period = t.num("period");
    let samples = t.int("samples");
    let missing = |field: &str, diags: &mut Vec<Diagnostic>| {
        let span = t.t.get("kind").map(|c| c.span.clone());
        let mut d = Diagnostic::error(Code::MissingField, format!("missing field `arm.trajectory.{field}`"));
        if let Some(s) = span {
            d = d.at(s, format!("this kind of path needs `{field}`"));
        }
        diags.push(d.hint(format!("add `{field}` to [arm.trajectory]")));
    };
    if t.str("kind") == Trajectory::CIRCLE {
        let (Some(center), Some(radius)) = (t.vec3("center"), t.opt_num("radius")) else {
            if t.vec3("center").is_none() {
                missing("center", diags);
            }
            if t.opt_num("radius").is_none() {
                missing("radius", diags);
            }
            return None;
        };
        let normal = t.vec3("normal").unwrap_or([0.0, 0.0, 1.0]);
        Some(Trajectory::Circle { center, radius, normal, period, samples })
    } else {
        let (Some(start), Some(end)) = (t.vec3("start"), t.vec3("end")) else {
            if t.vec3("start").is_none() {
                missing("start", diags);
            }
            if t.vec3("end").is_none() {
                missing("end", diags);
            }
            return None;
        };
        Some(Trajectory::Line { start, end, period, samples })
    }
}
