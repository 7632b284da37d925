//! Dimensions that contradict each other.

use crate::design::{Body, Design};
use crate::diag::{Code, Diagnostic};

fn mm(x: f64) -> String {
    format!("{:.2} mm", x * 1e3)
}

pub fn check(d: &Design, out: &mut Vec<Diagnostic>) {
    let mut bad = |path: &str, other: &str, msg: String, hint: String| {
        out.push(
            Diagnostic::error(Code::Geometry, msg)
                .at(d.span(path), "here")
                .also(d.span(other), "conflicts with this")
                .hint(hint),
        );
    };
    match &d.body {
        Body::Planar(p) => {
            let narrow = p.module_width.min(p.module_height);
            if p.wall_thickness * 4.0 >= narrow {
                bad(
                    "planar.wall_thickness",
                    "planar.module_width",
                    format!("walls of {} leave no room for chambers in a {} module", mm(p.wall_thickness), mm(narrow)),
                    format!("keep the wall below a quarter of the module's width and height ({})", mm(narrow / 4.0)),
                );
            }
            if p.channel_diameter + 2.0 * p.wall_thickness >= narrow / 2.0 {
                bad(
                    "planar.channel_diameter",
                    "planar.module_height",
                    format!("an air-path channel of {} does not fit beside the chambers", mm(p.channel_diameter)),
                    "use a smaller channel_diameter or a larger module".into(),
                );
            }
        }
        Body::Spiral(s) => {
            if s.chamber_inner_radius >= s.chamber_outer_radius {
                bad(
                    "spiral.chamber_inner_radius",
                    "spiral.chamber_outer_radius",
                    format!(
                        "chamber inner radius {} is not below the outer radius {}",
                        mm(s.chamber_inner_radius),
                        mm(s.chamber_outer_radius)
                    ),
                    "r1 < r2: the chamber is the annulus between them (eq 5.2)".into(),
                );
            }
            if s.chamber_outer_radius > s.radius {
                bad(
                    "spiral.chamber_outer_radius",
                    "spiral.radius",
                    format!(
                        "chamber outer radius {} exceeds the actuator radius {}",
                        mm(s.chamber_outer_radius),
                        mm(s.radius)
                    ),
                    "the chambers lie inside the actuator: r2 <= radius".into(),
                );
            }
            if s.tube_radius >= s.chamber_inner_radius {
                bad(
                    "spiral.tube_radius",
                    "spiral.chamber_inner_radius",
                    format!(
                        "the central tube ({}) reaches into the chambers (r1 = {})",
                        mm(s.tube_radius),
                        mm(s.chamber_inner_radius)
                    ),
                    "tube_radius < chamber_inner_radius".into(),
                );
            }
        }
        Body::Arm(a) => {
            if a.cable_offset >= a.radius {
                bad(
                    "arm.cable_offset",
                    "arm.radius",
                    format!("cable offset {} lies outside the body of radius {}", mm(a.cable_offset), mm(a.radius)),
                    "cable_offset < radius".into(),
                );
            }
            if a.backbone_diameter / 2.0 >= a.cable_offset {
                bad(
                    "arm.backbone_diameter",
                    "arm.cable_offset",
                    format!(
                        "the backbone ({} across) reaches the cable guides at {}",
                        mm(a.backbone_diameter),
                        mm(a.cable_offset)
                    ),
                    "backbone_diameter / 2 < cable_offset".into(),
                );
            }
        }
    }
}
