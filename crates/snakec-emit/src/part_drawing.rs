//! plots/<part>.svg: a technical drawing of each mesh part on an A4-landscape sheet, so
//! that a person can read a part's shape and sizes without a CAD viewer. Three
//! orthographic views (top, side, end; third-angle projection) are drawn from the
//! mesh's crease and silhouette edges, with hidden-line removal against a depth buffer
//! rasterised per view. The overall sizes are dimensioned, a module body's chamber and
//! window positions are dimensioned from its `ModuleGeometry` (not read off the mesh),
//! and a title block says what the part is. The sheet is 297 × 210 mm in SVG user units
//! of 1 mm, so printing at 100 % gives the scale in the title block.

use super::meshes::Part;
use snakec_geometry::bellows::ModuleGeometry;
use snakec_geometry::Mesh;
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;

/// What a drawing dimensions beyond the overall sizes.
#[derive(Clone, Debug)]
pub enum Features {
    /// The overall sizes only.
    Plain,
    /// A planar module body: its chambers, and the windows of its routing row `paths`
    /// (the path feeding each chamber, chamber 1 first).
    Module { geometry: ModuleGeometry, paths: Vec<usize> },
}

const W: f64 = 297.0;
const H: f64 = 210.0;
/// The views keep this far from the sheet's edge; the frame is drawn at half of it.
const MARGIN: f64 = 10.0;
const FRAME: f64 = 5.0;
/// Room for a dimension beside a view.
const DIM: f64 = 14.0;
/// Room for a view's caption under it.
const LABEL: f64 = 8.0;
const GAP: f64 = 6.0;
/// Room under a module's side view for its two rows of ordinate dimensions.
const ORDINATES: f64 = 22.0;
const TITLE: (f64, f64) = (128.0, 35.0);
/// The standard scales, largest first: the first whose layout fits is used.
const SCALES: [(u32, u32); 6] = [(5, 1), (2, 1), (1, 1), (1, 2), (1, 5), (1, 10)];
/// Faces meeting at more than 25° make a drawn edge (cos 25°).
const CREASE_COS: f64 = 0.906_307_787_036_650;
/// Depth-buffer pixel on paper, mm: finer than a line's width.
const PIXEL: f64 = 0.15;
/// Above this size the hidden lines are left out, to keep the file small.
const MAX_BYTES: usize = 190_000;

/// A view direction, as (u right, v up, depth towards the viewer) on the paper: top from
/// +z, side from −y (the part's right), end from +x (the head end). Each frame is
/// right-handed, so a face towards the viewer projects counter-clockwise.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Axis {
    Top,
    Side,
    End,
}

impl Axis {
    fn project(self, p: [f64; 3]) -> [f64; 3] {
        match self {
            Axis::Top => [p[0], p[1], p[2]],
            Axis::Side => [p[0], p[2], -p[1]],
            Axis::End => [p[1], p[2], p[0]],
        }
    }
    /// The (u, v) ranges of a bounding box in this view.
    fn ranges(self, lo: [f64; 3], hi: [f64; 3]) -> ((f64, f64), (f64, f64)) {
        match self {
            Axis::Top => ((lo[0], hi[0]), (lo[1], hi[1])),
            Axis::Side => ((lo[0], hi[0]), (lo[2], hi[2])),
            Axis::End => ((lo[1], hi[1]), (lo[2], hi[2])),
        }
    }
}

/// A view placed on the sheet: model (u, v) in `u` × `v` maps to paper from (x, y).
#[derive(Clone, Debug)]
struct Placed {
    id: &'static str,
    axis: Axis,
    s: f64,
    x: f64,
    y: f64,
    u: (f64, f64),
    v: (f64, f64),
}

impl Placed {
    fn new(id: &'static str, axis: Axis, s: f64, x: f64, y: f64, lo: [f64; 3], hi: [f64; 3]) -> Placed {
        let (u, v) = axis.ranges(lo, hi);
        Placed { id, axis, s, x, y, u, v }
    }
    fn at(&self, u: f64, v: f64) -> [f64; 2] {
        [self.x + (u - self.u.0) * self.s, self.y + (self.v.1 - v) * self.s]
    }
    fn w(&self) -> f64 {
        (self.u.1 - self.u.0) * self.s
    }
    fn h(&self) -> f64 {
        (self.v.1 - self.v.0) * self.s
    }
}

type Rect = [f64; 4];

fn title_rect() -> Rect {
    [W - FRAME - TITLE.0, H - FRAME - TITLE.1, W - FRAME, H - FRAME]
}

/// Whether every rectangle lies inside the margins and clear of the title block.
fn fits(rects: &[Rect]) -> bool {
    let t = title_rect();
    rects.iter().all(|r| {
        let inside = r[0] >= MARGIN - 1e-9 && r[1] >= MARGIN - 1e-9 && r[2] <= W - MARGIN && r[3] <= H - MARGIN;
        let clear = r[2] <= t[0] || r[0] >= t[2] || r[3] <= t[1] || r[1] >= t[3];
        inside && clear
    })
}

fn ratio((a, b): (u32, u32)) -> f64 {
    a as f64 / b as f64
}

/// The sheet's views, the scale of the main views and, for a long part, the detail
/// view's scale and the length it shows.
struct Layout {
    views: Vec<Placed>,
    scale: (u32, u32),
    detail: Option<((u32, u32), f64)>,
}

/// Top above side, end to the right of side (third-angle projection).
fn standard(lo: [f64; 3], hi: [f64; 3], sc: (u32, u32), below: f64) -> Option<Layout> {
    let s = ratio(sc);
    let (x0, y0) = (MARGIN + DIM, MARGIN + DIM);
    let top = Placed::new("view-top", Axis::Top, s, x0, y0, lo, hi);
    let side = Placed::new("view-side", Axis::Side, s, x0, y0 + top.h() + LABEL + GAP, lo, hi);
    let end = Placed::new("view-end", Axis::End, s, x0 + side.w() + 2.0 * GAP, side.y, lo, hi);
    let rects = [
        [x0 - DIM, y0 - DIM, x0 + top.w(), y0 + top.h() + LABEL],
        [x0 - DIM, side.y, x0 + side.w(), side.y + side.h() + below + LABEL],
        [end.x, end.y, end.x + end.w(), end.y + end.h() + LABEL],
    ];
    fits(&rects).then_some(Layout { views: vec![top, side, end], scale: sc, detail: None })
}

/// A part much longer than it is wide: the whole top and side views at a small scale,
/// and below them the tail end's top and side views at a larger scale beside the end
/// view, at that larger scale too.
fn long(lo: [f64; 3], hi: [f64; 3], sc: (u32, u32), below: f64) -> Option<Layout> {
    let s = ratio(sc);
    let (lx, ly, lz) = (hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    let (x0, y0) = (MARGIN + DIM, MARGIN + DIM);
    let top = Placed::new("view-top", Axis::Top, s, x0, y0, lo, hi);
    let side = Placed::new("view-side", Axis::Side, s, x0, y0 + top.h() + LABEL + GAP, lo, hi);
    let y2 = side.y + side.h() + below + LABEL + GAP;
    let main = [
        [x0 - DIM, y0 - DIM, x0 + top.w(), y0 + top.h() + LABEL],
        [x0 - DIM, side.y, x0 + side.w(), side.y + side.h() + below + LABEL],
    ];
    for dc in SCALES.iter().copied().filter(|&d| ratio(d) > s) {
        let sd = ratio(dc);
        let room = (W - MARGIN - x0 - 2.0 * GAP - ly * sd) / sd;
        let win = (room.min(lx / 2.0) / 5.0).floor() * 5.0;
        if win < 2.0 * ly.max(lz) {
            continue;
        }
        let cut = [lo[0] + win, hi[1], hi[2]];
        let dtop = Placed::new("view-detail-top", Axis::Top, sd, x0, y2, lo, cut);
        let dside = Placed::new("view-detail-side", Axis::Side, sd, x0, y2 + dtop.h() + LABEL + GAP, lo, cut);
        let end = Placed::new("view-end", Axis::End, sd, x0 + dside.w() + 2.0 * GAP, dside.y, lo, hi);
        let mut rects = main.to_vec();
        rects.push([x0, dtop.y, x0 + dtop.w(), dtop.y + dtop.h() + LABEL]);
        rects.push([x0, dside.y, x0 + dside.w(), dside.y + dside.h() + LABEL]);
        rects.push([end.x, end.y, end.x + end.w(), end.y + end.h() + LABEL]);
        if fits(&rects) {
            return Some(Layout { views: vec![top, side, end, dtop, dside], scale: sc, detail: Some((dc, win)) });
        }
    }
    None
}

fn layout(lo: [f64; 3], hi: [f64; 3], below: f64) -> Layout {
    let (lx, ly, lz) = (hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    let is_long = lx > 6.0 * ly.max(lz);
    for sc in SCALES {
        let got = if is_long { long(lo, hi, sc, below) } else { None }.or_else(|| standard(lo, hi, sc, below));
        if let Some(l) = got {
            return l;
        }
    }
    // Bigger than a sheet at the smallest scale: drawn at that scale, past the margins.
    let mut l = standard(lo, hi, (1, 10), below).unwrap_or_else(|| {
        let s = ratio((1, 10));
        let (x0, y0) = (MARGIN + DIM, MARGIN + DIM);
        let top = Placed::new("view-top", Axis::Top, s, x0, y0, lo, hi);
        let side = Placed::new("view-side", Axis::Side, s, x0, y0 + top.h() + LABEL + GAP, lo, hi);
        let end = Placed::new("view-end", Axis::End, s, x0 + side.w() + 2.0 * GAP, side.y, lo, hi);
        Layout { views: vec![top, side, end], scale: (1, 10), detail: None }
    });
    l.detail = None;
    l
}

/// A mesh edge: its two vertices, its two faces, and whether those faces meet at a
/// crease (or the edge is not shared by exactly two faces).
struct Edge {
    a: usize,
    b: usize,
    f: [usize; 2],
    crease: bool,
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn edges(mesh: &Mesh, normals: &[[f64; 3]]) -> Vec<Edge> {
    let mut faces: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            faces.entry((a.min(b), a.max(b))).or_default().push(t);
        }
    }
    let mut list: Vec<_> = faces.into_iter().collect();
    list.sort_by_key(|(k, _)| *k);
    list.into_iter()
        .map(|((a, b), fs)| {
            let f = [fs[0], fs.get(1).copied().unwrap_or(fs[0])];
            let crease = fs.len() != 2 || dot(normals[f[0]], normals[f[1]]) < CREASE_COS;
            Edge { a: a as usize, b: b as usize, f, crease }
        })
        .collect()
}

type Seg = [[f64; 2]; 2];

/// The depth buffer of one view: the nearest front face's depth and index per pixel.
struct Depth {
    px: f64,
    u0: f64,
    v0: f64,
    nx: usize,
    ny: usize,
    z: Vec<f64>,
    id: Vec<usize>,
}

impl Depth {
    fn new(pv: &Placed, proj: &[[f64; 3]], mesh: &Mesh, front: &[bool]) -> Depth {
        let (su, sv) = (pv.u.1 - pv.u.0, pv.v.1 - pv.v.0);
        let px = (PIXEL / pv.s).max(su.max(sv) / 4000.0).max(1e-6);
        let (u0, v0) = (pv.u.0 - 2.0 * px, pv.v.0 - 2.0 * px);
        let nx = (su / px).ceil() as usize + 5;
        let ny = (sv / px).ceil() as usize + 5;
        let mut d = Depth { px, u0, v0, nx, ny, z: vec![f64::NEG_INFINITY; nx * ny], id: vec![usize::MAX; nx * ny] };
        for (t, tri) in mesh.triangles.iter().enumerate() {
            if front[t] {
                d.fill(t, tri.map(|i| proj[i as usize]));
            }
        }
        d
    }

    fn fill(&mut self, t: usize, [p0, p1, p2]: [[f64; 3]; 3]) {
        let area = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1]);
        if area <= 1e-12 {
            return;
        }
        let cell = |x: f64, o: f64, n: usize| ((x - o) / self.px).floor().clamp(0.0, n as f64 - 1.0) as usize;
        let i0 = cell(p0[0].min(p1[0]).min(p2[0]), self.u0, self.nx);
        let i1 = cell(p0[0].max(p1[0]).max(p2[0]), self.u0, self.nx);
        let j0 = cell(p0[1].min(p1[1]).min(p2[1]), self.v0, self.ny);
        let j1 = cell(p0[1].max(p1[1]).max(p2[1]), self.v0, self.ny);
        for j in j0..=j1 {
            let cv = self.v0 + (j as f64 + 0.5) * self.px;
            // The row's span inside all three edges, widened by a pixel: long thin
            // triangles would otherwise test their whole bounding box.
            let (mut ulo, mut uhi) = (f64::NEG_INFINITY, f64::INFINITY);
            for (a, b) in [(p1, p2), (p2, p0), (p0, p1)] {
                let (c, d) = ((b[0] - a[0]) * (cv - a[1]) + a[0] * (b[1] - a[1]), b[1] - a[1]);
                if d > 0.0 {
                    uhi = uhi.min(c / d);
                } else if d < 0.0 {
                    ulo = ulo.max(c / d);
                } else if c < 0.0 {
                    uhi = f64::NEG_INFINITY;
                }
            }
            if ulo > uhi {
                continue;
            }
            let i0 = i0.max(cell(ulo - self.px, self.u0, self.nx));
            let i1 = i1.min(cell(uhi + self.px, self.u0, self.nx));
            for i in i0..=i1 {
                let cu = self.u0 + (i as f64 + 0.5) * self.px;
                let e = |a: [f64; 3], b: [f64; 3]| ((b[0] - a[0]) * (cv - a[1]) - (cu - a[0]) * (b[1] - a[1])) / area;
                let (l0, l1, l2) = (e(p1, p2), e(p2, p0), e(p0, p1));
                if l0 < 0.0 || l1 < 0.0 || l2 < 0.0 {
                    continue;
                }
                let z = l0 * p0[2] + l1 * p1[2] + l2 * p2[2];
                let k = j * self.nx + i;
                if z > self.z[k] {
                    self.z[k] = z;
                    self.id[k] = t;
                }
            }
        }
    }

    /// Whether a point of an edge on faces `f` is seen: some pixel next to it is empty,
    /// shows one of the edge's own faces, or lies no nearer than the point (within a
    /// tolerance of a pixel and a half, for faces steep to the view).
    fn sees(&self, p: [f64; 3], f: [usize; 2]) -> bool {
        let i = ((p[0] - self.u0) / self.px).floor() as isize;
        let j = ((p[1] - self.v0) / self.px).floor() as isize;
        let tol = 1.5 * self.px;
        for dj in -1..=1 {
            for di in -1..=1 {
                let (a, b) = (i + di, j + dj);
                if a < 0 || b < 0 || a >= self.nx as isize || b >= self.ny as isize {
                    return true;
                }
                let k = b as usize * self.nx + a as usize;
                let id = self.id[k];
                if id == usize::MAX || id == f[0] || id == f[1] || self.z[k] <= p[2] + tol {
                    return true;
                }
            }
        }
        false
    }
}

/// The visible and hidden edges of one view, in paper mm.
fn view_lines(mesh: &Mesh, normals: &[[f64; 3]], edges: &[Edge], pv: &Placed) -> (Vec<Seg>, Vec<Seg>) {
    let proj: Vec<[f64; 3]> = mesh.vertices.iter().map(|&p| pv.axis.project(p)).collect();
    let facing: Vec<f64> = normals.iter().map(|&n| pv.axis.project(n)[2]).collect();
    let front: Vec<bool> = facing.iter().map(|&c| c > 1e-9).collect();
    let depth = Depth::new(pv, &proj, mesh, &front);
    let (mut vis, mut hid) = (Vec::new(), Vec::new());
    for e in edges {
        let silhouette = front[e.f[0]] != front[e.f[1]];
        if !(e.crease || silhouette) {
            continue;
        }
        let (a, b) = (proj[e.a], proj[e.b]);
        let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        if len < 1e-9 {
            continue;
        }
        // Clip to the view's u range (a detail view shows a window of the part).
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let du = b[0] - a[0];
        for (bound, keep_above) in [(pv.u.0, true), (pv.u.1, false)] {
            if du.abs() < 1e-12 {
                let inside = if keep_above { a[0] >= bound - 1e-9 } else { a[0] <= bound + 1e-9 };
                if !inside {
                    t1 = -1.0;
                }
                continue;
            }
            let t = (bound - a[0]) / du;
            if (du > 0.0) == keep_above {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
        if t1 <= t0 {
            continue;
        }
        let point = |t: f64| [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t];
        let n = ((len * (t1 - t0)) / depth.px).ceil().max(1.0) as usize;
        let step = (t1 - t0) / n as f64;
        let seen: Vec<bool> = (0..n).map(|k| depth.sees(point(t0 + (k as f64 + 0.5) * step), e.f)).collect();
        let mut k = 0;
        while k < n {
            let start = k;
            while k < n && seen[k] == seen[start] {
                k += 1;
            }
            let (p, q) = (point(t0 + start as f64 * step), point(t0 + k as f64 * step));
            let seg = [pv.at(p[0], p[1]), pv.at(q[0], q[1])];
            if seen[start] {
                vis.push(seg);
            } else {
                hid.push(seg);
            }
        }
    }
    merge(vis, hid)
}

/// One straight piece along a line: its parameter range and end points.
#[derive(Clone, Copy)]
struct Piece {
    t0: f64,
    t1: f64,
    p0: [f64; 2],
    p1: [f64; 2],
}

/// Groups segments by the line they lie on, and joins the overlapping and touching
/// pieces of each line into one.
fn by_line(segs: &[Seg]) -> BTreeMap<(i64, i64, i64), Vec<Piece>> {
    let mut lines: BTreeMap<(i64, i64, i64), Vec<Piece>> = BTreeMap::new();
    for s in segs {
        let (mut p, mut q) = (s[0], s[1]);
        let (mut dx, mut dy) = (q[0] - p[0], q[1] - p[1]);
        let l = (dx * dx + dy * dy).sqrt();
        if l < 1e-9 {
            continue;
        }
        if dx < -1e-12 || (dx.abs() <= 1e-12 && dy < 0.0) {
            std::mem::swap(&mut p, &mut q);
            dx = -dx;
            dy = -dy;
        }
        let (ux, uy) = (dx / l, dy / l);
        let off = ux * p[1] - uy * p[0];
        let key = ((ux * 1e3).round() as i64, (uy * 1e3).round() as i64, (off * 50.0).round() as i64);
        let t = ux * p[0] + uy * p[1];
        lines.entry(key).or_default().push(Piece { t0: t, t1: t + l, p0: p, p1: q });
    }
    for pieces in lines.values_mut() {
        pieces.sort_by(|a, b| a.t0.total_cmp(&b.t0).then(a.t1.total_cmp(&b.t1)));
        let mut joined: Vec<Piece> = Vec::new();
        for pc in pieces.drain(..) {
            match joined.last_mut() {
                Some(last) if pc.t0 <= last.t1 + 0.02 => {
                    if pc.t1 > last.t1 {
                        last.t1 = pc.t1;
                        last.p1 = pc.p1;
                    }
                }
                _ => joined.push(pc),
            }
        }
        *pieces = joined;
    }
    lines
}

/// The visible lines joined, and the hidden lines joined less where a visible line
/// covers them; pieces too short to read are dropped.
fn merge(vis: Vec<Seg>, hid: Vec<Seg>) -> (Vec<Seg>, Vec<Seg>) {
    let v = by_line(&vis);
    let h = by_line(&hid);
    let mut out_v = Vec::new();
    for pieces in v.values() {
        out_v.extend(pieces.iter().filter(|p| p.t1 - p.t0 > 0.02).map(|p| [p.p0, p.p1]));
    }
    let mut out_h = Vec::new();
    for (key, pieces) in &h {
        let cover: &[Piece] = v.get(key).map(|c| c.as_slice()).unwrap_or(&[]);
        for p in pieces {
            let at = |t: f64| {
                let f = (t - p.t0) / (p.t1 - p.t0);
                [p.p0[0] + (p.p1[0] - p.p0[0]) * f, p.p0[1] + (p.p1[1] - p.p0[1]) * f]
            };
            let mut t = p.t0;
            for c in cover.iter().filter(|c| c.t1 > p.t0 && c.t0 < p.t1) {
                if c.t0 - t > 0.3 {
                    out_h.push([at(t), at(c.t0)]);
                }
                t = t.max(c.t1);
            }
            if p.t1 - t > 0.3 {
                out_h.push([at(t), at(p.t1)]);
            }
        }
    }
    (out_v, out_h)
}

/// A number on paper: 0.01 mm, no trailing zeros, no "-0".
fn n(x: f64) -> String {
    let s = format!("{:.2}", x);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() {
        "0".into()
    } else {
        s.to_string()
    }
}

/// Segments as one path, chained into polylines where their rounded ends meet.
fn path_d(segs: &[Seg]) -> String {
    let q = |p: [f64; 2]| ((p[0] * 100.0).round() as i64, (p[1] * 100.0).round() as i64);
    let segs: Vec<((i64, i64), (i64, i64))> = segs.iter().map(|s| (q(s[0]), q(s[1]))).filter(|(a, b)| a != b).collect();
    let mut at: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (i, (a, b)) in segs.iter().enumerate() {
        at.entry(*a).or_default().push(i);
        at.entry(*b).or_default().push(i);
    }
    let mut used = vec![false; segs.len()];
    let mut d = String::new();
    let c = |v: i64| n(v as f64 / 100.0);
    for i in 0..segs.len() {
        if used[i] {
            continue;
        }
        used[i] = true;
        let mut chain = vec![segs[i].0, segs[i].1];
        // Walk on from the chain's end while an unused segment starts there.
        loop {
            let end = *chain.last().unwrap_or(&segs[i].1);
            let next = at.get(&end).and_then(|js| js.iter().copied().find(|&j| !used[j]));
            let Some(j) = next else { break };
            used[j] = true;
            chain.push(if segs[j].0 == end { segs[j].1 } else { segs[j].0 });
        }
        let _ = write!(d, "M{} {}", c(chain[0].0), c(chain[0].1));
        for p in &chain[1..] {
            let _ = write!(d, " {} {}", c(p.0), c(p.1));
        }
    }
    d
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// An arrowhead with its tip at `tip`, pointing along the unit vector `dir`.
fn arrow(d: &mut String, tip: [f64; 2], dir: [f64; 2]) {
    let (l, w) = (2.5, 0.6);
    let b = [tip[0] - dir[0] * l, tip[1] - dir[1] * l];
    let _ = write!(
        d,
        "M{} {} {} {} {} {}Z",
        n(tip[0]),
        n(tip[1]),
        n(b[0] - dir[1] * w),
        n(b[1] + dir[0] * w),
        n(b[0] + dir[1] * w),
        n(b[1] - dir[0] * w)
    );
}

fn line(out: &mut String, class: &str, a: [f64; 2], b: [f64; 2]) {
    let _ =
        write!(out, r#"<line class="{class}" x1="{}" y1="{}" x2="{}" y2="{}"/>"#, n(a[0]), n(a[1]), n(b[0]), n(b[1]));
}

/// A size between two feature points, measured along x (`vertical` false) or y of the
/// paper, with its dimension line at `at` (a paper y, or x), extension lines, arrows
/// (outside when the span is short), and the number in mm.
fn dimension(out: &mut String, id: &str, a: [f64; 2], b: [f64; 2], vertical: bool, at: f64, value: f64) {
    let _ = write!(out, r#"<g id="{id}" class="dim">"#);
    let (k, m) = if vertical { (1, 0) } else { (0, 1) };
    let (lo, hi) = (a[k].min(b[k]), a[k].max(b[k]));
    for p in [a, b] {
        let sign = if at > p[m] { 1.0 } else { -1.0 };
        let mut from = p;
        from[m] += sign * 1.0;
        let mut to = p;
        to[m] = at + sign * 1.5;
        line(out, "x", from, to);
    }
    let pt = |along: f64| if vertical { [at, along] } else { [along, at] };
    let dir = |s: f64| if vertical { [0.0, s] } else { [s, 0.0] };
    let mut heads = String::new();
    if hi - lo >= 7.0 {
        line(out, "dl", pt(lo), pt(hi));
        arrow(&mut heads, pt(lo), dir(-1.0));
        arrow(&mut heads, pt(hi), dir(1.0));
    } else {
        line(out, "dl", pt(lo - 4.0), pt(hi + 4.0));
        arrow(&mut heads, pt(lo), dir(1.0));
        arrow(&mut heads, pt(hi), dir(-1.0));
    }
    let _ = write!(out, r#"<path class="ah" d="{heads}"/>"#);
    let mid = (lo + hi) / 2.0;
    if vertical {
        let _ = write!(
            out,
            r#"<text class="dt" transform="translate({} {}) rotate(-90)" text-anchor="middle">{}</text>"#,
            n(at - 1.2),
            n(mid),
            n(value)
        );
    } else {
        let _ = write!(
            out,
            r#"<text class="dt" x="{}" y="{}" text-anchor="middle">{}</text>"#,
            n(mid),
            n(at - 1.2),
            n(value)
        );
    }
    out.push_str("</g>\n");
}

/// An ordinate dimension under a view: an extension line from the view's bottom edge at
/// paper x `x` down to `y1`, and the number written along it below that.
fn ordinate(out: &mut String, id: &str, chambers: &str, x: f64, y0: f64, y1: f64, value: f64) {
    let _ = write!(out, r#"<g id="{id}" class="dim ordinate" data-chambers="{chambers}">"#);
    line(out, "x", [x, y0], [x, y1]);
    let _ = write!(
        out,
        r#"<text class="ot" transform="translate({} {}) rotate(-90)" text-anchor="end">{}</text>"#,
        n(x + 0.9),
        n(y1 + 0.6),
        n(value)
    );
    out.push_str("</g>\n");
}

/// The module's chambers (both ends of each segment's chambers) and windows, as
/// ordinates from the body's tail face (x = 0) under the side view, and each window
/// labelled in the side view with its chamber and path.
fn module_dimensions(out: &mut String, g: &ModuleGeometry, paths: &[usize], side: &Placed) {
    let bottom = side.y + side.h();
    let (row1, row2) = (bottom + 3.0, bottom + 12.0);
    out.push_str(r#"<g id="module-dimensions">"#);
    ordinate(out, "dim-datum", "", side.at(0.0, 0.0)[0], bottom + 1.0, row1, 0.0);
    for seg in 0..g.segments {
        let chambers: Vec<usize> =
            g.layout.iter().enumerate().filter(|(_, c)| c.1 == seg).map(|(i, _)| i + 1).collect();
        let Some(&(sd, _)) = g.layout.iter().find(|c| c.1 == seg) else { continue };
        let xs: Vec<f64> = g.chamber_outline(sd, seg).iter().map(|p| p[0]).collect();
        let (x0, x1) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        let list = chambers.iter().map(|c| c.to_string()).collect::<Vec<_>>().join(" ");
        for (end, x) in [("start", x0), ("end", x1)] {
            let id = format!("dim-chamber-s{}-{end}", seg + 1);
            ordinate(out, &id, &list, side.at(x, 0.0)[0], bottom + 1.0, row1, x);
        }
    }
    let windows = g.windows(paths);
    let mut by_x: BTreeMap<i64, Vec<usize>> = BTreeMap::new();
    for (i, w) in windows.iter().enumerate() {
        by_x.entry((w.at[0] * 1e6).round() as i64).or_default().push(i);
    }
    for (k, idx) in by_x.values().enumerate() {
        let x = windows[idx[0]].at[0];
        let list = idx.iter().map(|&i| windows[i].chamber.to_string()).collect::<Vec<_>>().join(" ");
        ordinate(out, &format!("dim-window-{}", k + 1), &list, side.at(x, 0.0)[0], bottom + 1.0, row2, x);
    }
    for w in &windows {
        let p = side.at(w.at[0], w.at[2]);
        let _ = write!(
            out,
            r#"<text class="wl" x="{}" y="{}">C{}·P{}</text>"#,
            n(p[0] + side.s * g.channel_radius + 0.6),
            n(p[1] - 0.6),
            w.chamber,
            w.path
        );
    }
    out.push_str("</g>\n");
}

fn scale_text((a, b): (u32, u32)) -> String {
    format!("{a}:{b}")
}

/// The title block: rows of labelled cells at the sheet's bottom right.
fn title_block(out: &mut String, cells: &[(&str, &str, &str, f64, f64, f64)]) {
    let t = title_rect();
    out.push_str(r#"<g id="title-block">"#);
    let _ = write!(
        out,
        r#"<rect class="tb" x="{}" y="{}" width="{}" height="{}"/>"#,
        n(t[0]),
        n(t[1]),
        n(TITLE.0),
        n(TITLE.1)
    );
    let rh = 7.0;
    for &(id, key, value, col, row, width) in cells {
        let (x, y) = (t[0] + col, t[1] + row * rh);
        let _ = write!(
            out,
            r#"<rect class="tb" x="{}" y="{}" width="{}" height="{}"/><text class="tk" x="{}" y="{}">{}</text><text id="{id}" class="tv" x="{}" y="{}">{}</text>"#,
            n(x),
            n(y),
            n(width),
            n(rh),
            n(x + 1.0),
            n(y + 2.2),
            key,
            n(x + 1.5),
            n(y + 6.0),
            esc(value)
        );
    }
    out.push_str("</g>\n");
}

/// The drawing of one part of robot `robot`.
pub fn svg(robot: &str, part: &Part) -> String {
    let full = sheet(robot, part, true);
    if full.len() <= MAX_BYTES {
        return full;
    }
    sheet(robot, part, false)
}

fn sheet(robot: &str, part: &Part, hidden: bool) -> String {
    let mesh = &part.mesh;
    let (lo, hi) = mesh.bbox();
    let module = match &part.features {
        Features::Module { geometry, paths } => Some((geometry, paths)),
        Features::Plain => None,
    };
    let lay = layout(lo, hi, if module.is_some() { ORDINATES } else { 0.0 });
    let normals: Vec<[f64; 3]> = (0..mesh.triangles.len()).map(|t| mesh.normal(t)).collect();
    let edges = edges(mesh, &normals);
    let scale = scale_text(lay.scale);

    let mut body = String::new();
    for (k, pv) in lay.views.iter().enumerate() {
        let (vis, hid) = view_lines(mesh, &normals, &edges, pv);
        let caption = match (pv.id, lay.detail) {
            ("view-top", _) => "TOP".to_string(),
            ("view-side", _) => "SIDE".to_string(),
            ("view-end", Some((d, _))) => format!("END ({})", scale_text(d)),
            ("view-end", None) => "END".to_string(),
            ("view-detail-top", Some((d, _))) => format!("DETAIL A, TOP ({})", scale_text(d)),
            ("view-detail-side", Some((d, _))) => format!("DETAIL A, SIDE ({})", scale_text(d)),
            _ => String::new(),
        };
        let _ = write!(body, r#"<g id="{}">"#, pv.id);
        if hidden && !hid.is_empty() {
            let _ = write!(body, r#"<path class="h" d="{}"/>"#, path_d(&hid));
        }
        let _ = write!(body, r#"<path class="v" d="{}"/>"#, path_d(&vis));
        let _ = write!(
            body,
            r#"<text class="cap" x="{}" y="{}" text-anchor="middle">{}</text>"#,
            n(pv.x + pv.w() / 2.0),
            n(pv.y + pv.h() + if k == 1 && module.is_some() { ORDINATES + 3.0 } else { 5.5 }),
            caption
        );
        body.push_str("</g>\n");
    }
    let (top, side) = (&lay.views[0], &lay.views[1]);
    if let Some((_, win)) = lay.detail {
        // Where detail A is, on the whole top view.
        let a = top.at(lo[0], hi[1]);
        let b = top.at(lo[0] + win, lo[1]);
        let _ = write!(
            body,
            r#"<g id="detail-mark"><rect class="dm" x="{}" y="{}" width="{}" height="{}"/><text class="cap" x="{}" y="{}">A</text></g>"#,
            n(a[0] - 1.0),
            n(a[1] - 1.0),
            n(b[0] - a[0] + 2.0),
            n(b[1] - a[1] + 2.0),
            n(b[0] + 1.5),
            n(a[1] - 1.5)
        );
        body.push('\n');
    }
    let (lx, ly, lz) = (hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    dimension(&mut body, "dim-length", top.at(lo[0], hi[1]), top.at(hi[0], hi[1]), false, top.y - 8.0, lx);
    dimension(&mut body, "dim-width", top.at(lo[0], hi[1]), top.at(lo[0], lo[1]), true, top.x - 8.0, ly);
    dimension(&mut body, "dim-height", side.at(lo[0], hi[2]), side.at(lo[0], lo[2]), true, side.x - 8.0, lz);
    if let Some((g, paths)) = module {
        module_dimensions(&mut body, g, paths, side);
    }

    let mut notes = vec![format!(
        "Third-angle projection. Visible edges solid{}.",
        if hidden { ", hidden edges dashed" } else { "" }
    )];
    if let Some((d, win)) = lay.detail {
        notes.push(format!(
            "The part is {} mm long: detail A shows its tail end (x up to {} mm) at {}.",
            n(lx),
            n(lo[0] + win),
            scale_text(d)
        ));
    }
    if module.is_some() {
        notes.push("Ordinates from the body's tail face (x = 0): upper row chamber ends, lower row".into());
        notes.push("windows (centres); Cn·Pm marks chamber n's window on air path m.".into());
    }
    if !hidden {
        notes.push("Hidden edges left out to keep the file small.".into());
    }
    let what = match lay.detail {
        Some((d, win)) => format!(
            " For a part much longer than wide, the whole top and side views at {scale} and detail A, the first {} mm of its length, at {}.",
            n(win),
            scale_text(d)
        ),
        None => String::new(),
    };
    let desc = format!(
        "Technical drawing of meshes/{}.stl on an A4 landscape sheet (297 x 210 mm, 1 user unit = 1 mm; print at 100 % for {scale}). Top, side (from -y) and end (from +x) views in third-angle projection, drawn from the mesh's crease and silhouette edges with depth-buffer hidden-line removal{}. Overall sizes in mm from the mesh's bounding box{}.{what}",
        part.name,
        if hidden { "; hidden edges dashed" } else { "; hidden edges left out to keep the file small" },
        if module.is_some() {
            "; chamber and window positions from the module's dimensions, measured from the body's tail face (x = 0)"
        } else {
            ""
        },
    );

    let mut out = String::new();
    let _ = write!(
        out,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="297mm" height="210mm" viewBox="0 0 297 210">
<title>{}</title>
<desc>{}</desc>
<style>.v{{stroke:#000;stroke-width:0.35;fill:none;stroke-linecap:round;stroke-linejoin:round}}.h{{stroke:#555;stroke-width:0.18;fill:none;stroke-dasharray:1 0.7}}.x,.dl,.tb{{stroke:#000;stroke-width:0.18;fill:none}}.dm{{stroke:#000;stroke-width:0.18;fill:none;stroke-dasharray:4 1 0.6 1}}.frame{{stroke:#000;stroke-width:0.5;fill:none}}.ah{{fill:#000}}text{{font-family:'DejaVu Sans',Arial,sans-serif;fill:#000}}.dt{{font-size:3px}}.ot{{font-size:2.5px}}.wl{{font-size:2px}}.cap{{font-size:3.5px;font-weight:bold}}.tk{{font-size:1.8px}}.tv{{font-size:3px}}.note{{font-size:2.2px}}</style>
<rect width="297" height="210" fill="#fff"/>
<rect class="frame" x="{FRAME}" y="{FRAME}" width="{}" height="{}"/>
"##,
        esc(&part.name),
        esc(&desc),
        n(W - 2.0 * FRAME),
        n(H - 2.0 * FRAME)
    );
    out.push_str(&body);
    let t = title_rect();
    out.push_str(r#"<g id="notes">"#);
    for (k, note) in notes.iter().enumerate() {
        let _ = write!(
            out,
            r#"<text class="note" x="{}" y="{}">{}</text>"#,
            n(MARGIN),
            n(t[3] - 1.5 - 3.0 * (notes.len() - 1 - k) as f64),
            esc(note)
        );
    }
    out.push_str("</g>\n");
    let qty = part.count.to_string();
    title_block(
        &mut out,
        &[
            ("tb-part", "PART", &part.name, 0.0, 0.0, 64.0),
            ("tb-qty", "QTY PER ROBOT", &qty, 64.0, 0.0, 24.0),
            ("tb-scale", "SCALE", &scale, 88.0, 0.0, 40.0),
            ("tb-what", "DESCRIPTION", &part.what, 0.0, 1.0, 128.0),
            ("tb-material", "MATERIAL", &part.material, 0.0, 2.0, 128.0),
            ("tb-robot", "ROBOT", robot, 0.0, 3.0, 64.0),
            ("tb-units", "UNITS", "mm", 64.0, 3.0, 24.0),
            ("tb-projection", "PROJECTION", "third angle", 88.0, 3.0, 40.0),
            ("tb-source", "SOURCE", "snakec", 0.0, 4.0, 64.0),
            ("tb-sheet", "SHEET", "A4 landscape, print at 100 %", 64.0, 4.0, 64.0),
        ],
    );
    out.push_str("</svg>\n");
    out
}
