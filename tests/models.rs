//! Model predictions against the dissertation's claims and independent facts: trends of
//! Fig 5.17-5.18, the midpoint property, P5.1-P5.3, closed forms from Webster & Jones
//! (2010), finite-difference Jacobians, the K_c → ∞ limit, and §3.2.3's directions.

mod common;

use nalgebra::{Matrix4, Rotation3, Vector3};
use snakec_core::design::{Arrangement, Design};
use snakec_core::diag::{Code, Sources};
use snakec_core::model::arm::{self, Kin};
use snakec_core::model::cable::{self, SectionParams};
use snakec_core::model::friction::{self, ScaleFriction, Travel};
use snakec_core::model::spiral;
use snakec_core::model::Instance;
use std::f64::consts::PI;

fn deg(x: f64) -> f64 {
    x.to_radians()
}

/// Loads a design with `--set` overrides; returns the instance and the diagnostic codes.
fn load(path: &str, sets: &[&str]) -> (Option<Instance>, Vec<Code>) {
    let text = std::fs::read_to_string(common::root().join(path)).unwrap();
    let mut s = Sources::default();
    let f = s.add(path, text);
    let o: Vec<_> = sets.iter().map(|x| s.add("--set", x.to_string())).collect();
    let (inst, diags) = snakec_core::check(&s, f, &o);
    (inst, diags.iter().map(|d| d.code).collect())
}

fn design(path: &str) -> Design {
    load(path, &[]).0.expect("design loads").design
}

/// R from the printed construction (eq 5.18-5.24, max over the arcs).
fn r_arcs(theta: f64, gamma: f64) -> f64 {
    let (l, r, n) = (0.04, 0.01, 6);
    let sh = spiral::shape(theta, gamma, l, n);
    spiral::encapsulation(&sh, n, l, r).max_over_arcs
}

#[test]
fn r_grows_with_bend_at_120_deg_twist_fig_5_17() {
    let rs: Vec<f64> = (1..=15).map(|k| r_arcs(deg(10.0 * k as f64), deg(120.0))).collect();
    for w in rs.windows(2) {
        assert!(w[1] > w[0], "R must grow with the bend angle: {rs:?}");
    }
}

#[test]
fn r_falls_with_twist_at_fixed_bend_fig_5_18() {
    // The text fixes the bend at 90°, the caption of Fig 5.18 at 120°: both fall.
    for bend in [90.0, 120.0] {
        let rs: Vec<f64> = (3..=17).map(|k| r_arcs(deg(bend), deg(10.0 * k as f64))).collect();
        for w in rs.windows(2) {
            assert!(w[1] < w[0], "R must fall with the twist at {bend}° bend: {rs:?}");
        }
    }
}

#[test]
fn r_is_reached_at_the_section_midpoints() {
    for bend in [20.0, 60.0, 90.0, 120.0, 150.0] {
        for twist in [40.0, 90.0, 120.0, 170.0] {
            let (th, g) = (deg(bend), deg(twist));
            let sh = spiral::shape(th, g, 0.04, 6);
            let e = spiral::encapsulation(&sh, 6, 0.04, 0.01);
            assert!((e.argmax_fraction - 0.5).abs() < 1e-6, "max at s/l = {} for {bend}/{twist}", e.argmax_fraction);
            assert!((e.max_over_arcs - e.at_midpoint).abs() < 1e-12);
            // The closed-form screw axis gives the same R.
            let c = spiral::encapsulating_radius(th, g, 0.04, 0.01);
            assert!((c - e.at_midpoint).abs() < 1e-12, "{c} vs {}", e.at_midpoint);
        }
    }
}

#[test]
fn central_axis_properties_p5_1_to_p5_3_hold() {
    for (bend, twist) in [(60.0, 120.0), (90.0, 70.0), (150.0, 30.0), (45.0, 179.0)] {
        let sh = spiral::shape(deg(bend), deg(twist), 0.04, 8);
        for (i, (_, spread)) in spiral::properties(&sh, 8).iter().enumerate() {
            assert!(*spread < 1e-12, "P5.{} spread {spread} at {bend}/{twist}", i + 1);
        }
        // Eq 5.21: g is orthonormal and right-handed with g_z = g_x × g_y.
        let f = &sh.frame;
        assert!((f.g_x.dot(&f.g_y)).abs() < 1e-12 && (f.g_x.cross(&f.g_y) - f.g_z).norm() < 1e-12);
        // Every section start is equally far from the axis (the circle of eq 5.21).
        let d: Vec<f64> = sh
            .frames
            .iter()
            .map(|t| {
                let x = f.from_base.transform_point(&snakec_core::model::pcc::translation(t).into());
                x.y.hypot(x.z)
            })
            .collect();
        for x in &d {
            assert!((x - d[0]).abs() < 1e-12, "{d:?}");
        }
    }
}

#[test]
fn axis_is_the_rotation_axis_of_a_section_plus_twist() {
    // Independent: the axis of Rz(θ)·Rx(γ) from nalgebra's own rotation logarithm.
    for (bend, twist) in [(60.0, 120.0), (100.0, 50.0), (170.0, 150.0)] {
        let (th, g) = (deg(bend), deg(twist));
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), th) * Rotation3::from_axis_angle(&Vector3::x_axis(), g);
        let axis = r.axis().unwrap().into_inner();
        let s = spiral::screw(th, g, 0.04);
        let a = Vector3::from(s.axis);
        assert!((a.dot(&axis).abs() - 1.0).abs() < 1e-12);
        assert!((s.omega - r.angle()).abs() < 1e-12);
        let (_, f) = spiral::global_frame(th, g, 0.04);
        assert!((f.g_x - a).norm() < 1e-9, "eq 5.18 {:?} vs screw {:?}", f.g_x, a);
    }
}

#[test]
fn section_statics_match_quadrature_and_symmetry() {
    let st = spiral::SectionStatics { r1: 0.0035, r2: 0.0085, span: deg(120.0), length: 0.065, ei: 5.5e-4 };
    // Midpoint-rule quadrature of eq 5.2-5.3 for chamber 1 at 30 kPa.
    let (n, p) = (400, 30e3);
    let (mut mx, mut my) = (0.0, 0.0);
    for i in 0..n {
        let r = st.r1 + (st.r2 - st.r1) * (i as f64 + 0.5) / n as f64;
        for j in 0..n {
            let psi = st.span * (j as f64 + 0.5) / n as f64;
            let w = (st.r2 - st.r1) / n as f64 * st.span / n as f64;
            mx += p * r * r * psi.sin() * w;
            my += p * r * r * psi.cos() * w;
        }
    }
    let (ax, ay) = st.chamber_moment(0, p);
    assert!((ax - mx).abs() < 1e-5 * mx.abs() && (ay - my).abs() < 1e-5 * my.abs());
    // Equal pressures cancel; one chamber alone bends linearly; chambers are 120° apart.
    assert!(st.bend([1e4, 1e4, 1e4]).0 < 1e-12);
    let (t1, f1) = st.bend([2e4, 0.0, 0.0]);
    let (t2, _) = st.bend([4e4, 0.0, 0.0]);
    assert!((t2 - 2.0 * t1).abs() < 1e-12);
    let (_, f2) = st.bend([0.0, 2e4, 0.0]);
    let dphi = (f2 - f1).rem_euclid(2.0 * PI);
    assert!((dphi - deg(120.0)).abs() < 1e-9 || (dphi - deg(240.0)).abs() < 1e-9, "{dphi}");
    let p1 = st.single_chamber_pressure(t1);
    assert!((p1 - 2e4).abs() < 1e-6);
}

#[test]
fn pipe_speed_is_eq_5_27() {
    let s = spiral::screw(deg(90.0), deg(120.0), 0.065);
    let th = spiral::travel_angle(&s);
    let v = spiral::pipe_speed(&s, 0.01, 6.0, snakec_core::design::Phase::Lag);
    assert!((v - 2.0 * PI * 0.01 / 6.0 * th.cos()).abs() < 1e-15);
    assert!(spiral::pipe_speed(&s, 0.01, 6.0, snakec_core::design::Phase::Lead) < 0.0);
    // A nearly straight robot advances at 2πr/T: its tail tangent is the axis.
    let s0 = spiral::screw(1e-7, deg(120.0), 0.065);
    assert!(spiral::travel_angle(&s0) < 1e-6);
}

#[test]
fn pipe_fit_diagnostics() {
    let (inst, codes) = load("designs/spiral6.toml", &[]);
    let sp = inst.unwrap().spiral.unwrap();
    let pipe = sp.pipe.unwrap();
    assert!(pipe.fits && pipe.touches, "spiral6 should touch its 2-inch pipe: {pipe:?}");
    assert!(codes.is_empty(), "{codes:?}");
    let (_, codes) = load("designs/spiral6.toml", &["waveform.bend=\"20 deg\""]);
    assert!(codes.contains(&Code::PipeNoContact), "{codes:?}");
    let (inst, codes) = load("designs/spiral6.toml", &["environment.pipe_diameter=\"15 mm\""]);
    assert!(inst.is_none() && codes.contains(&Code::PipeTooNarrow), "{codes:?}");
}

/// Webster & Jones (2010), eq 3: the arc of curvature κ and length s in the plane at
/// angle φ about z, starting along +z.
fn webster_jones(kappa: f64, phi: f64, s: f64) -> Matrix4<f64> {
    let (cp, sp) = (phi.cos(), phi.sin());
    let (ck, sk) = ((kappa * s).cos(), (kappa * s).sin());
    Matrix4::new(
        cp * cp * (ck - 1.0) + 1.0,
        sp * cp * (ck - 1.0),
        cp * sk,
        cp * (1.0 - ck) / kappa,
        sp * cp * (ck - 1.0),
        cp * cp * (1.0 - ck) + ck,
        sp * sk,
        sp * (1.0 - ck) / kappa,
        -cp * sk,
        -sp * sk,
        ck,
        sk / kappa,
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

#[test]
fn pcc_transforms_match_webster_and_jones_2010() {
    for (k, phi, s) in [(5.0, 0.3, 0.1), (12.0, 2.5, 0.08), (1.0, -1.2, 0.5), (20.0, PI, 0.1)] {
        let ours = snakec_core::model::pcc::arc_in_plane(k, phi, s);
        let theirs = webster_jones(k, phi, s);
        assert!((ours - theirs).norm() < 1e-12, "κ={k} φ={phi}: {ours} vs {theirs}");
        // Eq 6.22 with h = 0 is the same arc.
        let kin = Kin { sections: 1, length: s, endcap: 0.0 };
        assert!((kin.forward(&[phi, k]) - theirs).norm() < 1e-12);
    }
    // Eq 5.9 is the same arc, seen in a frame where it starts along +x and bends to +y.
    let t = snakec_core::model::pcc::arc_xy(7.0, 0.1);
    let w = webster_jones(7.0, 0.0, 0.1);
    // Map (x, y, z)_WJ → (z, x, y) ours: WJ starts along z and bends toward x.
    assert!((t[(0, 3)] - w[(2, 3)]).abs() < 1e-15 && (t[(1, 3)] - w[(0, 3)]).abs() < 1e-15);
}

fn params(k_c: f64) -> SectionParams {
    SectionParams { length: 0.1, offset: 0.01, cables: 3, k_b: 8e-4, k_c }
}

#[test]
fn cable_statics_tend_to_the_baseline_as_k_c_grows() {
    let (bend, dir) = (deg(60.0), deg(20.0));
    let base = cable::section_baseline(&params(1.0), bend, dir);
    let mut prev = f64::INFINITY;
    for k_c in [1e3, 1e5, 1e7, 1e9, 1e11] {
        let st = cable::section_statics(&params(k_c), bend, dir).unwrap();
        let gap = st.iter().zip(&base).map(|(s, b)| (s.length - b).abs()).fold(0.0, f64::max);
        assert!(gap < prev, "the gap to the baseline must shrink with K_c: {gap} after {prev}");
        prev = gap;
    }
    assert!(prev < 1e-9, "at K_c = 1e11 the statics are the baseline to {prev} m");
}

#[test]
fn immersed_cable_needs_more_contraction_than_the_baseline() {
    // §6.3.2 / Fig 6.9B: for the same bend, the pulled cable shortens more.
    let p = params(5e4);
    for bend in [10.0, 30.0, 60.0, 90.0, 120.0] {
        for dir in [0.0, 30.0, 60.0, 100.0] {
            let st = cable::section_statics(&p, deg(bend), deg(dir)).unwrap();
            let base = cable::section_baseline(&p, deg(bend), deg(dir));
            for (i, (s, b)) in st.iter().zip(&base).enumerate() {
                if s.tension > 0.0 {
                    assert!(p.length - s.length > p.length - b, "cable {i} at {bend}/{dir}: {} vs {}", s.length, b);
                } else {
                    assert_eq!(s.length, *b, "an unloaded cable keeps its baseline length");
                }
            }
        }
    }
}

#[test]
fn cable_statics_never_return_nan() {
    let p = params(5e4);
    for bend in [1e-9, 1e-4, 0.5, 2.0, 3.0, 9.0] {
        for dir in [0.0, 1.0, 2.0, 4.0] {
            match cable::section_statics(&p, bend, dir) {
                Ok(cs) => assert!(cs.iter().all(|c| c.length.is_finite() && c.tension.is_finite() && c.tension >= 0.0)),
                Err(e) => assert!(!e.to_string().is_empty()),
            }
        }
    }
    assert!(cable::section_statics(&p, 10.5, 0.0).is_err(), "κ·d ≥ 1 is an error");
}

#[test]
fn jacobian_matches_finite_differences() {
    let k = Kin { sections: 3, length: 0.1, endcap: 0.005 };
    for q in [vec![0.3, 4.0, 1.5, -6.0, 2.9, 9.0], vec![0.0, 1e-3, 3.0, 12.0, -1.0, 2.0]] {
        let j = k.jacobian(&q);
        let h = 1e-6;
        for c in 0..q.len() {
            let (mut a, mut b) = (q.clone(), q.clone());
            a[c] += h;
            b[c] -= h;
            let fd = (k.tip(&a) - k.tip(&b)) / (2.0 * h);
            for r in 0..3 {
                assert!((j[(r, c)] - fd[r]).abs() < 1e-7, "J[{r},{c}] = {} vs {}", j[(r, c)], fd[r]);
            }
        }
    }
}

#[test]
fn ik_converges_inside_the_workspace_and_reports_unreachable_targets() {
    let k = Kin { sections: 2, length: 0.1, endcap: 0.005 };
    for bd in [[(0.4, 0.2), (0.9, 2.0)], [(1.0, 4.0), (0.3, 1.0)], [(0.7, 0.0), (1.2, PI)]] {
        let target = k.tip(&arm::config(&k, &bd));
        let q = arm::solve_from_guesses(&k, &target, 1e-7).expect("a target from the arm's own FK is reachable");
        assert!((k.tip(&q) - target).norm() < 1e-7);
    }
    // Farther than the straight arm reaches.
    let far = Vector3::new(0.2, 0.1, 0.3);
    let err = arm::solve_from_guesses(&k, &far, 1e-6).expect_err("unreachable");
    assert!(err.1 > far.norm() - 0.22 - 1e-3);
}

#[test]
fn ik_tracks_circles_and_lines_with_cable_timelines() {
    let (inst, codes) = load("designs/arm2.toml", &[]);
    assert!(!codes.contains(&Code::Unreachable), "{codes:?}");
    let a = inst.unwrap().arm.unwrap();
    let t = a.tracking.unwrap();
    assert!(t.start_reached && t.max_error < 1e-3, "circle error {}", t.max_error);
    assert!(t
        .samples
        .iter()
        .all(|s| s.cables.as_ref().is_some_and(|c| c.statics.len() == 2 && c.baseline[0].len() == 3)));
    let line = [
        "arm.trajectory.kind=\"line\"",
        "arm.trajectory.start=[\"20 mm\", \"0 mm\", \"200 mm\"]",
        "arm.trajectory.end=[\"-20 mm\", \"10 mm\", \"195 mm\"]",
    ];
    let (inst, codes) = load("designs/arm2.toml", &line);
    let inst = inst.unwrap_or_else(|| panic!("{codes:?}"));
    let t = inst.arm.unwrap().tracking.unwrap();
    assert!(t.start_reached && t.max_error < 1e-3, "line error {}", t.max_error);
    let (_, codes) = load("designs/arm2.toml", &["arm.trajectory.center=[\"0 mm\", \"0 mm\", \"400 mm\"]"]);
    assert!(codes.contains(&Code::Unreachable), "{codes:?}");
}

#[test]
fn null_space_motion_leaves_the_tip_still() {
    // Moving along (I − J⁺J)·g changes the tip only to second order: the finite
    // difference of the tip over ±ε shrinks like ε², while the motion itself does not.
    let k = Kin { sections: 2, length: 0.1, endcap: 0.005 };
    let q = vec![0.3, 4.0, 1.5, -6.0];
    let g = nalgebra::DVector::from_column_slice(&[0.2, -1.0, 0.5, 3.0]);
    let n = k.null_space_part(&q, &g);
    assert!(n.norm() > 0.1 * g.norm(), "a redundant arm has a null space");
    assert!((k.jacobian(&q) * &n).norm() < 1e-12 * n.norm().max(1.0));
    let moved = |eps: f64| {
        let a: Vec<f64> = q.iter().zip(n.iter()).map(|(x, d)| x + eps * d).collect();
        (k.tip(&a) - k.tip(&q)).norm()
    };
    let (d1, d2) = (moved(1e-2), moved(5e-3));
    assert!(d1 > 0.0 && (d1 / d2 - 4.0).abs() < 0.2, "tip moves by {d1} and {d2}: not second order");
}

#[test]
fn a_tracked_circle_closes_its_lap() {
    // Eq 6.27 alone drifts along the null space, so a lap would end in another
    // configuration (arm2: bend vectors 2.2 rad apart). With the least-bend projection
    // the reported lap ends where it starts, and still on the circle.
    let a = load("designs/arm2.toml", &[]).0.unwrap().arm.unwrap();
    let t = a.tracking.unwrap();
    let vecs = |s: &arm::Sample| s.bends.iter().flat_map(|&(p, g)| [p * g.cos(), p * g.sin()]).collect::<Vec<f64>>();
    let (first, last) = (vecs(&t.samples[0]), vecs(t.samples.last().unwrap()));
    let gap = first.iter().zip(&last).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(gap < 1e-6, "the lap ends {gap} rad of bend away from its start");
    assert!(t.max_error < 1e-4, "tracking error {} m", t.max_error);
}

#[test]
fn poses_report_tips_and_cables_under_both_models() {
    let a = load("designs/arm2.toml", &[]).0.unwrap().arm.unwrap();
    assert_eq!(a.poses.len(), 4);
    let straight = &a.poses[0];
    let tip = snakec_core::model::pcc::translation(&straight.tip);
    assert!((tip - Vector3::new(0.0, 0.0, 2.0 * (0.1 + 2.0 * 0.005))).norm() < 1e-12);
    // A planar C-curve of two 45° sections bends by 90° in all.
    let c = &a.poses[1];
    assert!((c.tip[(2, 2)] - deg(90.0).cos()).abs() < 1e-12);
    let cl = c.cables.as_ref().unwrap();
    assert_eq!((cl.statics.len(), cl.baseline[1].len()), (2, 3));
}

/// A scale table shaped as Fig 3.5C (μ falls from 0° to 90°, rises to 180°, with
/// μ_0 > μ_180), written independently of the shipped placeholder.
fn fig_3_5c() -> ScaleFriction {
    let th: Vec<f64> = (0..=18).map(|k| deg(10.0 * k as f64)).collect();
    let mu: Vec<f64> = th.iter().map(|&t| 0.35 + 0.25 * t.cos().powi(2) + 0.03 * t.cos()).collect();
    ScaleFriction::new(&th, &mu)
}

#[test]
fn ra_ca_oa_directions_match_section_3_2_3() {
    let s = fig_3_5c();
    let predict = |a| {
        let m = |d: f64| friction::skin_mu(&s, a, deg(d));
        friction::predict(m(0.0), m(180.0), m(90.0))
    };
    assert_eq!(predict(Arrangement::Ra), Travel::Opposite);
    assert_eq!(predict(Arrangement::Ca), Travel::With);
    assert_eq!(predict(Arrangement::Oa), Travel::Neither);
    // Largest skin friction at 90° for RA and at 180° for CA (Fig 3.9A-B), over 0..180°
    // (μ^s is mirror-symmetric).
    let argmax = |a| {
        (0..=36)
            .max_by(|&i, &j| {
                friction::skin_mu(&s, a, deg(5.0 * i as f64)).total_cmp(&friction::skin_mu(&s, a, deg(5.0 * j as f64)))
            })
            .unwrap()
            * 5
    };
    assert_eq!(argmax(Arrangement::Ra), 90);
    assert_eq!(argmax(Arrangement::Ca), 180);
    // The anisotropies of eq 3.13-3.14 (our reading) exceed one, as the text wants.
    assert!(friction::skin_anisotropy(&s, Arrangement::Ra) > 1.0);
    assert!(friction::skin_anisotropy(&s, Arrangement::Ca) > 1.0);
}

#[test]
fn snake6_skin_predictions_follow_the_arrangement() {
    let (inst, _) = load("designs/snake6.toml", &[]);
    let k = inst.unwrap().skin.unwrap();
    assert!(k.placeholder, "snake6's friction table is a placeholder and must say so");
    assert_eq!(k.travel, Travel::Opposite);
    assert!(k.mu_t > k.mu_f && (k.mu_f - k.mu_b).abs() < 1e-12, "RA is symmetric fore and aft");
    let (inst, _) = load("designs/snake6.toml", &["skin.arrangement=\"CA\""]);
    assert_eq!(inst.unwrap().skin.unwrap().travel, Travel::With);
    let (inst, _) = load("designs/snake6.toml", &["skin.arrangement=\"OA\""]);
    assert_eq!(inst.unwrap().skin.unwrap().travel, Travel::Neither);
}

#[test]
fn canvas_average_is_eq_3_12() {
    let a = ScaleFriction::new(&[0.0, PI], &[0.6, 0.4]);
    let b = ScaleFriction::new(&[0.0, PI / 2.0, PI], &[0.4, 0.2, 0.2]);
    let m = ScaleFriction::average(&a, &b);
    for t in [0.0, 0.3, PI / 2.0, 2.0, PI] {
        assert!((m.at(t) - 0.5 * (a.at(t) + b.at(t))).abs() < 1e-12);
    }
    // The mirror symmetry of §3.2.1: μ(θ) = μ(360° − θ).
    assert!((a.at(deg(300.0)) - a.at(deg(60.0))).abs() < 1e-12);
}

#[test]
fn model_json_holds_the_predictions() {
    for (d, keys) in [("spiral6", vec!["spiral"]), ("arm2", vec!["arm"]), ("snake6", vec!["skin"])] {
        let out = common::build(&common::root().join(format!("designs/{d}.toml")), &format!("models-{d}"));
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("model.json")).unwrap()).unwrap();
        for k in keys {
            assert!(v.get(k).is_some(), "{d}: model.json has no {k}");
        }
        assert!(std::fs::read_dir(out.join("plots")).unwrap().count() >= 1, "{d}: no plots");
    }
    // Plots and predictions are byte-for-byte deterministic.
    let a = common::build(&common::root().join("designs/spiral6.toml"), "models-det-a");
    let b = common::build(&common::root().join("designs/spiral6.toml"), "models-det-b");
    for f in ["model.json", "plots/spiral_shape.svg", "plots/spiral_r_vs_bend.svg"] {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{f} differs between builds");
    }
    assert_eq!(design("designs/spiral6.toml").name, "spiral6");
}

/// The step tables the arm's firmware plays keep the tip on the path: their miss is
/// small for arm2, grows with the step size (coarser pulleys or fewer microsteps), and
/// shrinks towards the IK's own error as the steps get finer. The expected sizes are
/// from the step length s = 2πr/(steps·microsteps) and the lever of the cables, not
/// from a run of the program: a cable error e moves the tip by about (L_arm/d)·e.
#[test]
fn step_tables_follow_the_trajectory_within_their_quantisation() {
    let miss = |sets: &[&str]| {
        let (inst, codes) = load("designs/arm2.toml", sets);
        let inst = inst.unwrap_or_else(|| panic!("{sets:?}: {codes:?}"));
        let snakec_core::design::Body::Arm(a) = &inst.design.body else { unreachable!() };
        let t = inst.cables.as_ref().expect("arm2 has tables");
        let (m, _) = t.table_error(a).expect("a trajectory timeline").expect("statics");
        (m, 2.0 * PI * a.pulley_radius / (a.steps_per_rev * a.microsteps) as f64)
    };
    let (fine, step) = miss(&[]);
    // Half a step of cable error, levered by arm length / offset (220 mm / 10 mm).
    let lever = 0.22 / 0.01;
    assert!(fine < 1e-3, "arm2's tables miss by {fine}");
    assert!(fine < 0.5 * step * lever + 2e-4, "{fine} vs step {step}");
    let (coarse, coarse_step) = miss(&["arm.microsteps=1", r#"arm.trajectory.tolerance="100 mm""#]);
    assert!(coarse > fine, "coarser steps miss more: {coarse} vs {fine}");
    assert!(coarse < 0.5 * coarse_step * lever * 2.0, "{coarse} vs {coarse_step}");
    let (finer, _) = miss(&["arm.microsteps=256"]);
    assert!(finer <= fine + 1e-9, "finer steps miss no more: {finer} vs {fine}");
}
