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
            module_length: b.num("module_length"),
            module_width: b.num("module_width"),
            module_height: b.num("module_height"),
            wall_thickness: b.num("wall_thickness"),
            bellows: b.int("bellows"),
            channel_diameter: b.num("channel_diameter"),
            link_length: b.num("link_length"),
            k_b: b.num("k_b"),
            line_density: b.opt_num("line_density"),
        }),
        Family::Spiral => Body::Spiral(Spiral {
            sections: b.int("sections"),
            twist: b.num("twist"),
            handedness: Handedness::parse(b.str("handedness")).unwrap_or(Handedness::Right),
            section_length: b.num("section_length"),
            radius: b.num("radius"),
            chamber_inner_radius: b.num("chamber_inner_radius"),
            chamber_outer_radius: b.num("chamber_outer_radius"),
            chamber_span: b.num("chamber_span"),
            ei: b.opt_num("ei"),
            tube_radius: b.num("tube_radius"),
            bellows: b.int("bellows"),
            wall_thickness: b.num("wall_thickness"),
            draft: b.num("draft"),
            fit_clearance: b.num("fit_clearance"),
        }),
        Family::Arm => Body::Arm(Arm {
            sections: b.int("sections"),
            section_length: b.num("section_length"),
            radius: b.num("radius"),
            cables: b.int("cables"),
            cable_offset: b.num("cable_offset"),
            endcap_thickness: b.num("endcap_thickness"),
            backbone_diameter: b.num("backbone_diameter"),
            cavity_diameter: b.num("cavity_diameter"),
            k_b: b.num("k_b"),
            k_c: b.num("k_c"),
            pulley_radius: b.num("pulley_radius"),
            steps_per_rev: b.int("steps_per_rev") as u32,
            microsteps: b.int("microsteps") as u32,
            fit_clearance: b.num("fit_clearance"),
            trajectory: b.sub("trajectory").and_then(|t| trajectory(&t, diags)),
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
        amplitude: w.num("amplitude"),
        period: w.num("period"),
        phase: Phase::parse(w.str("phase")).unwrap_or(Phase::Lag),
        steer: Steer::parse(w.str("steer")).unwrap_or(Steer::None),
        bias: w.num("bias"),
        bend: w.opt_num("bend"),
        epsilon: w.opt_num("epsilon"),
        wavenumber: w.opt_num("wavenumber"),
    };

    let m = root.sub("material")?;
    let material = Material {
        name: m.str("name").to_string(),
        youngs_modulus: m.opt_num("youngs_modulus"),
        density: m.opt_num("density"),
        poisson: m.num("poisson"),
    };
    let fr = root.sub("friction")?;
    let friction = Friction { mu_f: fr.num("mu_f"), mu_b: fr.num("mu_b"), mu_t: fr.num("mu_t") };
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
    let env = root.sub("environment")?;
    let environment = Environment { pipe_diameter: env.opt_num("pipe_diameter"), gravity: env.num("gravity") };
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
        }
    });
    let sim = root.sub("simulation")?;
    let simulation = Simulation {
        body_points: sim.int("body_points"),
        steps_per_period: sim.int("steps_per_period"),
        inertia: Inertia::parse(sim.str("inertia")).unwrap_or(Inertia::Full),
        friction_law: FrictionLaw::parse(sim.str("friction_law")).unwrap_or(FrictionLaw::Hu),
        periods: sim.int("periods"),
    };
    let ex = root.sub("export")?;
    let export = Export {
        links_per_half_module: ex.opt_int("links_per_half_module"),
        shape_tolerance: ex.num("shape_tolerance"),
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
    Some(Design {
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
    })
}

/// Wraps a list value in a one-field table so the list helpers apply to it.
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
