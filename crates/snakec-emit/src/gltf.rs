//! robot.glb: the assembled robot as one glTF 2.0 binary, in metres and Y-up, played
//! by the same drive as the firmware.
//!
//! The node tree is the simulators' chain ([`Chain`]): a node per link, named as the
//! URDF/MJCF link, nested from the tail (or the arm's base) under a `robot` node that
//! turns the chain's Z-up world into glTF's Y-up. Every part that goes into the robot
//! (the meshes' [`Placement`]s, plus the cast soft bodies, which have no STL) is a
//! mesh skinned to the links along it: a vertex follows the link it lies on, blended
//! with the neighbour across the nearer joint, so a bending module body bends with
//! its links instead of breaking at them. The arm's cables are thin skinned tubes
//! through their guide sites.
//!
//! Each drive is an animation of the link rotations over one period, sampled at the
//! firmware's table instants (the instants of controls.csv): planar forward and
//! backward from the air-path pressures through κ = K_b·Δp, spiral forward and
//! backward as the eq 5.28 orientation turns, the arm's IK trajectory. The nodes rest
//! at t = 0 of the first drive, which is the simulators' start pose.
//!
//! Vertices are shared between copies of a part and carry no normals (viewers shade
//! flat), which keeps the file small enough to embed in report.html.

use super::meshes::{Part, Parts, Placement};
use super::Artifact;
use gltf_json as json;
use json::validation::{Checked::Valid, USize64};
use json::{accessor, animation, buffer, mesh, scene, Index};
use nalgebra::{Isometry3, Matrix4, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use snakec_core::design::Body;
use snakec_core::model::chain::{Chain, Piece};
use snakec_core::model::Instance;
use snakec_geometry::Mesh;
use std::collections::BTreeMap;
use std::f64::consts::FRAC_PI_2;

/// Sides of the tubes drawn for the cast soft bodies.
const TUBE_SIDES: u32 = 32;
/// Rings per link along those tubes, so that they bend smoothly.
const TUBE_RINGS_PER_LINK: usize = 4;
/// Sides of the thin tubes drawn for the arm's cables.
const CABLE_SIDES: u32 = 6;

/// What each part is made of, as a colour (linear RGBA) and a roughness.
struct Look {
    name: String,
    rgba: [f32; 4],
    roughness: f32,
}

pub fn emit(inst: &Instance, parts: &Parts, out: &mut Vec<Artifact>) {
    out.push(Artifact { path: "robot.glb".into(), bytes: glb(inst, &parts.printed) });
}

/// The robot.glb bytes.
pub fn glb(inst: &Instance, parts: &[Part]) -> Vec<u8> {
    let mut doc = Doc::default();
    let chain = &inst.chain;
    let nodes = doc.skeleton(inst);
    let material = inst.design.material.name.clone();
    for p in parts.iter().filter(|p| !p.placements.is_empty()) {
        let look = match p.name.as_str() {
            "skin-base" => Look { name: "skin base (soft)".into(), rgba: [0.12, 0.12, 0.13, 1.0], roughness: 0.9 },
            "skin-scales" => Look { name: "scales (rigid)".into(), rgba: [0.55, 0.35, 0.08, 1.0], roughness: 0.5 },
            n if n.starts_with("endcap") => {
                Look { name: "endcap (rigid)".into(), rgba: [0.85, 0.85, 0.82, 1.0], roughness: 0.5 }
            }
            _ => Look { name: format!("module body ({material})"), rgba: [0.20, 0.45, 0.75, 1.0], roughness: 0.6 },
        };
        let m = doc.material(look);
        doc.part(chain, &nodes, &p.name, &p.mesh, &p.placements, m);
    }
    // The cast soft bodies, as tubes: the chain's arcs, which are the spiral's sections
    // and the arm's sections between their endcaps.
    let radius = match &inst.design.body {
        Body::Spiral(s) => Some(s.radius),
        Body::Arm(a) => Some(a.radius),
        Body::Planar(_) => None,
    };
    if let Some(radius) = radius {
        // The arm's cables run inside its soft body: see-through, so that they show.
        let alpha = if chain.cables.is_empty() { 1.0 } else { 0.45 };
        let soft = doc.material(Look {
            name: format!("soft body ({material})"),
            rgba: [0.80, 0.45, 0.25, alpha],
            roughness: 0.7,
        });
        let mut s = 0.0;
        let mut section = 0;
        for piece in &chain.pieces {
            match *piece {
                Piece::Straight(l) => s += l,
                Piece::Arc { len, .. } => {
                    section += 1;
                    let tube = tube(radius * 1e3, len * 1e3, chain.k * TUBE_RINGS_PER_LINK + 1);
                    let at = [Placement { s, to_backbone: Isometry3::identity() }];
                    doc.part(chain, &nodes, &format!("section {section}"), &tube, &at, soft);
                    s += len;
                }
                Piece::Twist(_) => {}
            }
        }
    }
    if !chain.cables.is_empty() {
        let m = doc.material(Look { name: "cable".into(), rgba: [0.6, 0.05, 0.05, 1.0], roughness: 0.4 });
        doc.cables(chain, &nodes, m);
    }
    doc.animations(inst, &nodes);
    doc.finish()
}

/// The glTF document being built and its binary chunk.
#[derive(Default)]
struct Doc {
    root: json::Root,
    bin: Vec<u8>,
    /// Root-level nodes of the scene.
    top: Vec<Index<scene::Node>>,
    /// Materials by name, so that parts of one look share one.
    materials: BTreeMap<String, Index<json::Material>>,
}

/// The link nodes and the chain's straight (bind) pose, root at the identity.
struct Skeleton {
    links: Vec<Index<scene::Node>>,
    bind: Vec<Isometry3<f64>>,
}

fn quat(q: &UnitQuaternion<f64>) -> [f32; 4] {
    [q.i as f32, q.j as f32, q.k as f32, q.w as f32]
}

fn vec3(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// The rotation of each link relative to its parent for hinge angles `q`: the parent's
/// fixed twist, then the hinges of the joints at the link (as [`Chain::forward`]).
fn local_rotations(chain: &Chain, q: &[f64]) -> Vec<UnitQuaternion<f64>> {
    let mut out = Vec::with_capacity(chain.links.len());
    let mut qi = 0;
    for (i, _) in chain.links.iter().enumerate() {
        let twist = match i {
            0 => 0.0,
            _ => chain.links[i - 1].child_twist,
        };
        let mut r = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), twist);
        for j in chain.joints.iter().filter(|j| j.link == i) {
            for h in &j.hinges {
                let axis = Unit::new_normalize(Vector3::new(h.axis[0], h.axis[1], h.axis[2]));
                r *= UnitQuaternion::from_axis_angle(&axis, q.get(qi).copied().unwrap_or(0.0));
                qi += 1;
            }
        }
        out.push(r);
    }
    out
}

/// The link that arc length `s` lies on (clamped to the chain).
fn link_at(chain: &Chain, s: f64) -> usize {
    chain.links.iter().rposition(|l| l.s <= s).unwrap_or(0)
}

/// The links a point at arc length `s` follows and their weights: its own link,
/// blended linearly with the neighbour across the nearer joint, half and half at the
/// joint and wholly its own at the link's middle.
fn weights(chain: &Chain, s: f64) -> [(usize, f64); 2] {
    let i = link_at(chain, s);
    let l = &chain.links[i];
    let half = (l.length / 2.0).max(1e-12);
    let (d0, d1) = (s - l.s, l.s + l.length - s);
    let neighbour = if d0 < d1 && i > 0 {
        Some((i - 1, d0))
    } else if d1 <= d0 && i + 1 < chain.links.len() {
        Some((i + 1, d1))
    } else {
        None
    };
    match neighbour {
        Some((n, d)) => {
            let own = 0.5 + 0.5 * (d / half).clamp(0.0, 1.0);
            [(i, own), (n, 1.0 - own)]
        }
        None => [(i, 1.0), (i, 0.0)],
    }
}

/// The straight-pose frame at arc length `s`, root at the identity.
fn frame_at(chain: &Chain, bind: &[Isometry3<f64>], s: f64) -> Isometry3<f64> {
    let i = link_at(chain, s);
    bind[i] * Translation3::new(s - chain.links[i].s, 0.0, 0.0)
}

/// A closed tube along +x from 0 to `length`, in mm: `rings` rings of TUBE_SIDES
/// vertices, with a centre vertex closing each end.
fn tube(radius: f64, length: f64, rings: usize) -> Mesh {
    let n = TUBE_SIDES;
    let mut m = Mesh::default();
    for r in 0..rings {
        let x = length * r as f64 / (rings - 1) as f64;
        for k in 0..n {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            m.vertices.push([x, radius * a.cos(), radius * a.sin()]);
        }
    }
    let ring = |r: usize, k: u32| r as u32 * n + k % n;
    for r in 0..rings - 1 {
        for k in 0..n {
            // Counter-clockwise seen from outside.
            m.triangles.push([ring(r, k), ring(r, k + 1), ring(r + 1, k + 1)]);
            m.triangles.push([ring(r, k), ring(r + 1, k + 1), ring(r + 1, k)]);
        }
    }
    let (c0, c1) = (m.vertices.len() as u32, m.vertices.len() as u32 + 1);
    m.vertices.push([0.0, 0.0, 0.0]);
    m.vertices.push([length, 0.0, 0.0]);
    for k in 0..n {
        m.triangles.push([c0, ring(0, k + 1), ring(0, k)]);
        m.triangles.push([c1, ring(rings - 1, k), ring(rings - 1, k + 1)]);
    }
    m
}

/// Sag allowed between a straight edge and the bent surface it spans, m.
const SAG: f64 = 1e-3;

/// The longest edge, along the backbone, that stays within [`SAG`] of the surface at
/// the drives' sharpest bend: an edge of length L on an arc of curvature κ sags by
/// κ·L²/8. Never shorter than a link, whose two ends are blended anyway.
fn longest_edge(chain: &Chain) -> f64 {
    let mut kappa: f64 = 0.0;
    let samples = 32;
    for (_, reverse) in chain.drives() {
        for j in 0..samples {
            let bends = chain.bends_of(j as f64 * chain.period() / samples as f64, reverse);
            for p in &chain.pieces {
                if let Piece::Arc { len, group } = p {
                    kappa = kappa.max((bends[*group].angle / len).abs());
                }
            }
        }
    }
    let link = chain.links.iter().map(|l| l.length).fold(0.0, f64::max);
    if kappa <= 0.0 {
        return f64::INFINITY;
    }
    (8.0 * SAG / kappa).sqrt().max(link)
}

/// The mesh with every edge whose extent along `axis` exceeds `max` cut at its middle,
/// repeatedly, splitting both triangles on an edge at the same new vertex so that the
/// surface stays closed (and its volume the same: the cuts lie on the faces).
fn refine(mesh: &Mesh, axis: &Vector3<f64>, max: f64) -> Mesh {
    let mut m = mesh.clone();
    let extent = |m: &Mesh, a: u32, b: u32| {
        let (p, q) = (m.vertices[a as usize], m.vertices[b as usize]);
        ((p[0] - q[0]) * axis.x + (p[1] - q[1]) * axis.y + (p[2] - q[2]) * axis.z).abs()
    };
    loop {
        let mut mid: BTreeMap<(u32, u32), u32> = BTreeMap::new();
        for t in &m.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let key = (a.min(b), a.max(b));
                if !mid.contains_key(&key) && extent(&m, a, b) > max {
                    let (p, q) = (m.vertices[a as usize], m.vertices[b as usize]);
                    mid.insert(key, m.vertices.len() as u32);
                    m.vertices.push([(p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0, (p[2] + q[2]) / 2.0]);
                }
            }
        }
        if mid.is_empty() {
            return m;
        }
        let cut = |a: u32, b: u32| mid.get(&(a.min(b), a.max(b))).copied();
        let mut out = Vec::with_capacity(m.triangles.len() * 2);
        for &[a, b, c] in &m.triangles {
            // Rotate so that the cut edges come first, keeping the winding.
            let (ab, bc, ca) = (cut(a, b), cut(b, c), cut(c, a));
            match (ab, bc, ca) {
                (None, None, None) => out.push([a, b, c]),
                (Some(x), Some(y), Some(z)) => out.extend([[a, x, z], [x, b, y], [z, y, c], [x, y, z]]),
                _ => {
                    // One or two cut edges: turn the triangle until edge (p, q) is cut and,
                    // with two, (q, r) too.
                    let turns = [(a, b, c, ab, bc, ca), (b, c, a, bc, ca, ab), (c, a, b, ca, ab, bc)];
                    let pick = turns
                        .iter()
                        .find(|t| t.3.is_some() && (t.4.is_some() || t.5.is_none()))
                        .copied()
                        .unwrap_or(turns[0]);
                    let (p, q, r, pq, qr, _) = pick;
                    let x = pq.unwrap_or(p);
                    match qr {
                        Some(y) => out.extend([[p, x, r], [x, y, r], [x, q, y]]),
                        None => out.extend([[p, x, r], [x, q, r]]),
                    }
                }
            }
        }
        m.triangles = out;
    }
}

fn mat4(m: &Matrix4<f64>) -> [f32; 16] {
    // glTF matrices are column-major, as nalgebra stores them.
    std::array::from_fn(|i| m.as_slice()[i] as f32)
}

impl Doc {
    /// Appends bytes to the binary chunk as a buffer view, 4-byte aligned.
    fn view(&mut self, bytes: &[u8], target: Option<buffer::Target>) -> Index<buffer::View> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.root.push(buffer::View {
            buffer: Index::new(0),
            byte_length: USize64(bytes.len() as u64),
            byte_offset: Some(USize64(offset as u64)),
            byte_stride: None,
            name: None,
            target: target.map(Valid),
            extensions: None,
            extras: Default::default(),
        })
    }

    fn accessor(
        &mut self,
        bytes: &[u8],
        count: usize,
        (component, type_, normalized): (accessor::ComponentType, accessor::Type, bool),
        bounds: Option<(Vec<f32>, Vec<f32>)>,
        target: Option<buffer::Target>,
    ) -> Index<accessor::Accessor> {
        let view = self.view(bytes, target);
        let (min, max) = match bounds {
            Some((lo, hi)) => {
                (Some(json::serialize::to_value(lo).unwrap()), Some(json::serialize::to_value(hi).unwrap()))
            }
            None => (None, None),
        };
        self.root.push(accessor::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64(count as u64),
            component_type: Valid(accessor::GenericComponentType(component)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(type_),
            min,
            max,
            name: None,
            normalized,
            sparse: None,
        })
    }

    /// Float data of `width` components per element, with its bounds when asked (glTF
    /// requires them for positions and animation inputs).
    fn floats(&mut self, data: &[f32], type_: accessor::Type, width: usize, bounds: bool) -> Index<accessor::Accessor> {
        let b = bounds.then(|| {
            let mut lo = vec![f32::INFINITY; width];
            let mut hi = vec![f32::NEG_INFINITY; width];
            for e in data.chunks(width) {
                for (k, &v) in e.iter().enumerate() {
                    lo[k] = lo[k].min(v);
                    hi[k] = hi[k].max(v);
                }
            }
            (lo, hi)
        });
        let bytes: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
        // Only vertex positions are vertex buffers; animation and skin data are not.
        let target = (type_ == accessor::Type::Vec3).then_some(buffer::Target::ArrayBuffer);
        self.accessor(&bytes, data.len() / width, (accessor::ComponentType::F32, type_, false), b, target)
    }

    /// The material of a look, made once per name.
    fn material(&mut self, look: Look) -> Index<json::Material> {
        if let Some(&m) = self.materials.get(&look.name) {
            return m;
        }
        let name = look.name.clone();
        let m = self.root.push(json::Material {
            name: Some(look.name),
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor(look.rgba),
                metallic_factor: json::material::StrengthFactor(0.0),
                roughness_factor: json::material::StrengthFactor(look.roughness),
                ..Default::default()
            },
            alpha_mode: Valid(if look.rgba[3] < 1.0 {
                json::material::AlphaMode::Blend
            } else {
                json::material::AlphaMode::Opaque
            }),
            ..Default::default()
        });
        self.materials.insert(name, m);
        m
    }

    fn node(&mut self, node: scene::Node) -> Index<scene::Node> {
        self.root.push(node)
    }

    /// The `robot` node and a node per chain link, at the start pose.
    fn skeleton(&mut self, inst: &Instance) -> Skeleton {
        let chain = &inst.chain;
        let rest = local_rotations(chain, &inst.start_angles);
        // Built head first, so each node's child already exists.
        let mut child: Option<Index<scene::Node>> = None;
        let mut links = Vec::new();
        for (i, l) in chain.links.iter().enumerate().rev() {
            let (t, r) = if i == 0 {
                let p = inst.root_pose.0;
                (Vector3::new(p[0], p[1], p[2]), root_rotation(inst) * rest[0])
            } else {
                (Vector3::new(chain.links[i - 1].length, 0.0, 0.0), rest[i])
            };
            let idx = self.node(scene::Node {
                name: Some(l.name.clone()),
                translation: Some(vec3(&t)),
                rotation: Some(scene::UnitQuaternion(quat(&r))),
                children: child.map(|c| vec![c]),
                ..Default::default()
            });
            links.push(idx);
            child = Some(idx);
        }
        links.reverse();
        // The chain's world is Z-up; glTF's is Y-up: a quarter turn about x.
        let up = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -FRAC_PI_2);
        let robot = self.node(scene::Node {
            name: Some("robot".into()),
            rotation: Some(scene::UnitQuaternion(quat(&up))),
            children: links.first().map(|&c| vec![c]),
            ..Default::default()
        });
        self.top.push(robot);
        let bind = chain.forward(&vec![0.0; inst.start_angles.len()]);
        Skeleton { links, bind }
    }

    /// A mesh node per placement of a part, skinned to the links it lies along.
    fn part(
        &mut self,
        chain: &Chain,
        sk: &Skeleton,
        name: &str,
        m: &Mesh,
        places: &[Placement],
        material: Index<json::Material>,
    ) {
        let Some(first) = places.first() else { return };
        // Skinning moves vertices only, so a triangle longer than a link would stay
        // straight across the joints it spans: such triangles are cut first.
        let along = first.to_backbone.rotation.inverse() * Vector3::x();
        let m = &refine(m, &along, longest_edge(chain) * 1e3);
        let pos: Vec<f32> = m.vertices.iter().flat_map(|v| v.map(|c| (c * 1e-3) as f32)).collect();
        let positions = self.floats(&pos, accessor::Type::Vec3, 3, true);
        let indices = self.indices(m.triangles.iter().flatten().copied(), m.vertices.len());
        for (copy, place) in places.iter().enumerate() {
            // Backbone-frame position of each vertex, metres, straight pose.
            let to = scaled(&place.to_backbone);
            let at: Vec<Point3<f64>> =
                m.vertices.iter().map(|v| to * Point3::new(v[0] * 1e-3, v[1] * 1e-3, v[2] * 1e-3)).collect();
            let blend: Vec<[(usize, f64); 2]> = at.iter().map(|p| weights(chain, place.s + p.x)).collect();
            let mut used: Vec<usize> = blend.iter().flatten().map(|&(l, _)| l).collect();
            used.sort_unstable();
            used.dedup();
            let slot = |l: usize| used.binary_search(&l).unwrap();
            let placing = frame_at(chain, &sk.bind, place.s) * to;
            let ibm: Vec<f32> =
                used.iter().flat_map(|&l| mat4(&(sk.bind[l].inverse() * placing).to_homogeneous())).collect();
            let suffix = if places.len() > 1 { format!(" {}", copy + 1) } else { String::new() };
            self.skinned(&format!("{name}{suffix}"), positions, indices, &blend, &slot, &used, &ibm, sk, material);
        }
    }

    /// Triangle indices, as u16 when the vertices allow.
    fn indices(&mut self, idx: impl Iterator<Item = u32>, vertices: usize) -> Index<accessor::Accessor> {
        let idx: Vec<u32> = idx.collect();
        let target = Some(buffer::Target::ElementArrayBuffer);
        if vertices <= u16::MAX as usize {
            let bytes: Vec<u8> = idx.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect();
            self.accessor(
                &bytes,
                idx.len(),
                (accessor::ComponentType::U16, accessor::Type::Scalar, false),
                None,
                target,
            )
        } else {
            let bytes: Vec<u8> = idx.iter().flat_map(|&i| i.to_le_bytes()).collect();
            self.accessor(
                &bytes,
                idx.len(),
                (accessor::ComponentType::U32, accessor::Type::Scalar, false),
                None,
                target,
            )
        }
    }

    /// A root-level node with a skinned mesh: joints and weights per vertex (two
    /// links each, weights as normalised bytes that sum to exactly 255).
    #[allow(clippy::too_many_arguments)]
    fn skinned(
        &mut self,
        name: &str,
        positions: Index<accessor::Accessor>,
        indices: Index<accessor::Accessor>,
        blend: &[[(usize, f64); 2]],
        slot: &dyn Fn(usize) -> usize,
        used: &[usize],
        ibm: &[f32],
        sk: &Skeleton,
        material: Index<json::Material>,
    ) {
        let mut joints = Vec::with_capacity(blend.len() * 4);
        let mut wts = Vec::with_capacity(blend.len() * 4);
        for &[(a, wa), (b, _)] in blend {
            let wa = (wa * 255.0).round().clamp(0.0, 255.0) as u8;
            let wb = 255 - wa;
            // glTF wants joint 0 wherever the weight is zero.
            let j = |l: usize, w: u8| if w == 0 { 0 } else { slot(l) as u8 };
            joints.extend_from_slice(&[j(a, wa), j(b, wb), 0, 0]);
            wts.extend_from_slice(&[wa, wb, 0, 0]);
        }
        let n = blend.len();
        let target = Some(buffer::Target::ArrayBuffer);
        let j = self.accessor(&joints, n, (accessor::ComponentType::U8, accessor::Type::Vec4, false), None, target);
        let w = self.accessor(&wts, n, (accessor::ComponentType::U8, accessor::Type::Vec4, true), None, target);
        let ibm = self.floats(ibm, accessor::Type::Mat4, 16, false);
        let skin = self.root.push(json::Skin {
            name: Some(name.into()),
            inverse_bind_matrices: Some(ibm),
            joints: used.iter().map(|&l| sk.links[l]).collect(),
            skeleton: None,
            extensions: None,
            extras: Default::default(),
        });
        let mut attributes = BTreeMap::new();
        attributes.insert(Valid(mesh::Semantic::Positions), positions);
        attributes.insert(Valid(mesh::Semantic::Joints(0)), j);
        attributes.insert(Valid(mesh::Semantic::Weights(0)), w);
        let m = self.root.push(json::Mesh {
            name: Some(name.into()),
            primitives: vec![mesh::Primitive {
                attributes,
                indices: Some(indices),
                material: Some(material),
                mode: Valid(mesh::Mode::Triangles),
                targets: None,
                extensions: None,
                extras: Default::default(),
            }],
            weights: None,
            extensions: None,
            extras: Default::default(),
        });
        let node =
            self.node(scene::Node { name: Some(name.into()), mesh: Some(m), skin: Some(skin), ..Default::default() });
        self.top.push(node);
    }

    /// The arm's cables, as thin tubes through their guide sites (viewers skin
    /// triangles, not lines): a ring of vertices at every site, on the site's link.
    fn cables(&mut self, chain: &Chain, sk: &Skeleton, material: Index<json::Material>) {
        let mut m = Mesh::default();
        let mut owner = Vec::new();
        let radius = 0.4e-3;
        for c in &chain.cables {
            let sites: Vec<(usize, Point3<f64>)> = c
                .sites
                .iter()
                .filter_map(|name| {
                    chain.links.iter().enumerate().find_map(|(i, l)| {
                        l.sites.iter().find(|s| &s.name == name).map(|s| (i, sk.bind[i] * Point3::from(s.pos)))
                    })
                })
                .collect();
            // Consecutive sites at one place (the radial hop's start) would make a zero-length piece.
            let mut path: Vec<(usize, Point3<f64>)> = Vec::new();
            for (l, p) in sites {
                if path.last().is_none_or(|(_, q)| (p - q).norm() > 1e-6) {
                    path.push((l, p));
                }
            }
            if path.len() < 2 {
                continue;
            }
            let first = m.vertices.len() as u32;
            for (k, &(l, p)) in path.iter().enumerate() {
                // The ring is square to the cable's local direction.
                let dir = (path[(k + 1).min(path.len() - 1)].1 - path[k.saturating_sub(1)].1).normalize();
                let side = if dir.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
                let u = dir.cross(&side).normalize();
                let v = dir.cross(&u);
                for r in 0..CABLE_SIDES {
                    let a = std::f64::consts::TAU * r as f64 / CABLE_SIDES as f64;
                    let q = p + (u * a.cos() + v * a.sin()) * radius;
                    m.vertices.push([q.x, q.y, q.z]);
                    owner.push(l);
                }
            }
            for k in 0..path.len() as u32 - 1 {
                for r in 0..CABLE_SIDES {
                    let at = |k: u32, r: u32| first + k * CABLE_SIDES + r % CABLE_SIDES;
                    m.triangles.push([at(k, r), at(k, r + 1), at(k + 1, r + 1)]);
                    m.triangles.push([at(k, r), at(k + 1, r + 1), at(k + 1, r)]);
                }
            }
        }
        if m.triangles.is_empty() {
            return;
        }
        let mut used = owner.clone();
        used.sort_unstable();
        used.dedup();
        let slot = |l: usize| used.binary_search(&l).unwrap();
        let pos: Vec<f32> = m.vertices.iter().flat_map(|v| v.map(|c| c as f32)).collect();
        let positions = self.floats(&pos, accessor::Type::Vec3, 3, true);
        let indices = self.indices(m.triangles.iter().flatten().copied(), m.vertices.len());
        let blend: Vec<[(usize, f64); 2]> = owner.iter().map(|&l| [(l, 1.0), (l, 0.0)]).collect();
        let ibm: Vec<f32> = used.iter().flat_map(|&l| mat4(&sk.bind[l].inverse().to_homogeneous())).collect();
        self.skinned("cables", positions, indices, &blend, &slot, &used, &ibm, sk, material);
    }

    /// One animation per drive: every jointed link's rotation at the table instants,
    /// and once more at t = T, which closes the loop.
    fn animations(&mut self, inst: &Instance, sk: &Skeleton) {
        let chain = &inst.chain;
        let samples = inst.samples;
        let period = chain.period();
        let jointed: Vec<usize> =
            (0..chain.links.len()).filter(|&i| chain.joints.iter().any(|j| j.link == i)).collect();
        if jointed.is_empty() {
            return;
        }
        let times: Vec<f32> = (0..=samples).map(|j| (j as f64 * period / samples as f64) as f32).collect();
        for (name, reverse) in chain.drives() {
            let input = self.floats(&times, accessor::Type::Scalar, 1, true);
            let poses: Vec<Vec<UnitQuaternion<f64>>> = (0..=samples)
                .map(|j| {
                    let t = (j % samples) as f64 * period / samples as f64;
                    local_rotations(chain, &chain.hinge_angles(&chain.bends_of(t, reverse)))
                })
                .collect();
            let mut samplers = Vec::new();
            let mut channels = Vec::new();
            for &l in &jointed {
                let mut out: Vec<f32> = Vec::with_capacity(4 * poses.len());
                for pose in &poses {
                    let r = if l == 0 { root_rotation(inst) * pose[0] } else { pose[l] };
                    out.extend(quat(&r));
                }
                let output = self.floats(&out, accessor::Type::Vec4, 4, false);
                let sampler = Index::push(
                    &mut samplers,
                    animation::Sampler {
                        input,
                        interpolation: Valid(animation::Interpolation::Linear),
                        output,
                        extensions: None,
                        extras: Default::default(),
                    },
                );
                channels.push(animation::Channel {
                    sampler,
                    target: animation::Target {
                        node: sk.links[l],
                        path: Valid(animation::Property::Rotation),
                        extensions: None,
                        extras: Default::default(),
                    },
                    extensions: None,
                    extras: Default::default(),
                });
            }
            self.root.push(json::Animation {
                name: Some(name.into()),
                channels,
                samplers,
                extensions: None,
                extras: Default::default(),
            });
        }
    }

    fn finish(mut self) -> Vec<u8> {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        self.root.push(json::Buffer {
            byte_length: USize64(self.bin.len() as u64),
            name: None,
            uri: None,
            extensions: None,
            extras: Default::default(),
        });
        let scene = self.root.push(json::Scene {
            name: Some("snakec".into()),
            nodes: self.top.clone(),
            extensions: None,
            extras: Default::default(),
        });
        self.root.scene = Some(scene);
        self.root.asset = json::Asset {
            generator: Some(format!("snakec {}", env!("CARGO_PKG_VERSION"))),
            version: "2.0".into(),
            ..Default::default()
        };
        let text = json::serialize::to_vec(&self.root).expect("a glTF document serializes");
        let glb = gltf::binary::Glb {
            header: gltf::binary::Header { magic: *b"glTF", version: 2, length: 0 },
            json: std::borrow::Cow::Owned(text),
            bin: Some(std::borrow::Cow::Owned(self.bin)),
        };
        glb.to_vec().expect("a glb writes to memory")
    }
}

/// Where the simulators turn the chain's root (the arm hangs from its base).
fn root_rotation(inst: &Instance) -> UnitQuaternion<f64> {
    let q = inst.root_pose.1;
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// A placement's map from mm to metres.
fn scaled(to: &Isometry3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(to.translation.vector * 1e-3), to.rotation)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refining_keeps_the_solid_and_bounds_the_edges() {
        // A long box: its faces are two triangles each, 100 mm long.
        let mut m = Mesh::default();
        for &(x, y, z) in &[(0., 0., 0.), (100., 0., 0.), (100., 10., 0.), (0., 10., 0.)] {
            m.vertices.push([x, y, z]);
        }
        for &(x, y, z) in &[(0., 0., 5.), (100., 0., 5.), (100., 10., 5.), (0., 10., 5.)] {
            m.vertices.push([x, y, z]);
        }
        m.triangles = vec![
            [0, 2, 1],
            [0, 3, 2],
            [4, 5, 6],
            [4, 6, 7],
            [0, 1, 5],
            [0, 5, 4],
            [1, 2, 6],
            [1, 6, 5],
            [2, 3, 7],
            [2, 7, 6],
            [3, 0, 4],
            [3, 4, 7],
        ];
        let before = m.check();
        let r = refine(&m, &Vector3::x(), 7.0);
        let after = r.check();
        assert!(after.is_sound(), "{after:?}");
        assert!((after.volume - before.volume).abs() < 1e-9 * before.volume, "{} vs {}", after.volume, before.volume);
        for t in &r.triangles {
            for k in 0..3 {
                let (p, q) = (r.vertices[t[k] as usize], r.vertices[t[(k + 1) % 3] as usize]);
                assert!((p[0] - q[0]).abs() <= 7.0, "edge {p:?}-{q:?}");
            }
        }
    }

    #[test]
    fn tube_is_closed_and_has_the_cylinder_volume() {
        let m = tube(10.0, 50.0, 5);
        let r = m.check();
        assert!(r.is_sound(), "{r:?}");
        // A regular polygon's area times the length.
        let n = TUBE_SIDES as f64;
        let area = 0.5 * n * 100.0 * (std::f64::consts::TAU / n).sin();
        assert!((r.volume - area * 50.0).abs() < 1e-6 * r.volume, "{} vs {}", r.volume, area * 50.0);
    }
}
