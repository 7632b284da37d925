//! Top-down RGB frames of a body (tiny-skia): what the environments' `render()` shows.
//!
//! The view is fitted around the body, the start, the COM trail and the target, with a
//! margin, at one scale on both axes, +y up. A 0.1 m grid gives the scale.

use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Stroke, Transform};

/// A navigation frame: body polyline (head marked), COM trail, the target and its ε
/// neighbourhood; `width × height × 3` bytes, row-major from the top.
pub fn navigation(
    body: &[[f64; 2]],
    trail: &[[f64; 2]],
    target: [f64; 2],
    radius: f64,
    width: usize,
    height: usize,
) -> Vec<u8> {
    let mut pts: Vec<[f64; 2]> = body.iter().chain(trail).copied().collect();
    pts.push(target);
    pts.push([0.0, 0.0]);
    let view = View::fit(&pts, width, height);
    let Some(mut pm) = Pixmap::new(width as u32, height as u32) else { return vec![255; width * height * 3] };
    pm.fill(Color::WHITE);
    view.grid(&mut pm, 0.1);
    // The target and its neighbourhood.
    view.disc(&mut pm, target, radius.max(view.metres(3.0)), Color::from_rgba8(230, 80, 60, 90));
    view.disc(&mut pm, target, view.metres(3.0), Color::from_rgba8(200, 40, 30, 255));
    view.polyline(&mut pm, trail, 1.5, Color::from_rgba8(120, 120, 120, 255));
    view.polyline(&mut pm, body, 5.0, Color::from_rgba8(30, 110, 60, 255));
    if let Some(&head) = body.last() {
        view.disc(&mut pm, head, view.metres(4.0), Color::from_rgba8(20, 60, 160, 255));
    }
    pm.pixels().iter().flat_map(|p| [p.red(), p.green(), p.blue()]).collect()
}

/// World (m) to pixels.
struct View {
    scale: f64,
    cx: f64,
    cy: f64,
    w: f64,
    h: f64,
}

impl View {
    fn fit(pts: &[[f64; 2]], width: usize, height: usize) -> View {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in pts.iter().filter(|p| p[0].is_finite() && p[1].is_finite()) {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if !lo[0].is_finite() {
            (lo, hi) = ([-0.5; 2], [0.5; 2]);
        }
        let margin = 0.1;
        let span = [(hi[0] - lo[0] + 2.0 * margin).max(0.3), (hi[1] - lo[1] + 2.0 * margin).max(0.3)];
        let (w, h) = (width as f64, height as f64);
        View { scale: (w / span[0]).min(h / span[1]), cx: 0.5 * (lo[0] + hi[0]), cy: 0.5 * (lo[1] + hi[1]), w, h }
    }

    fn px(&self, p: [f64; 2]) -> (f32, f32) {
        ((0.5 * self.w + (p[0] - self.cx) * self.scale) as f32, (0.5 * self.h - (p[1] - self.cy) * self.scale) as f32)
    }

    /// The length in metres of `pixels` pixels.
    fn metres(&self, pixels: f64) -> f64 {
        pixels / self.scale
    }

    fn paint(color: Color) -> Paint<'static> {
        let mut p = Paint::default();
        p.set_color(color);
        p.anti_alias = true;
        p
    }

    fn polyline(&self, pm: &mut Pixmap, pts: &[[f64; 2]], width: f32, color: Color) {
        let mut pb = PathBuilder::new();
        for (i, &p) in pts.iter().enumerate() {
            let (x, y) = self.px(p);
            if i == 0 {
                pb.move_to(x, y);
            } else {
                pb.line_to(x, y);
            }
        }
        if let Some(path) = pb.finish() {
            let stroke = Stroke { width, line_cap: tiny_skia::LineCap::Round, ..Stroke::default() };
            pm.stroke_path(&path, &Self::paint(color), &stroke, Transform::identity(), None);
        }
    }

    fn disc(&self, pm: &mut Pixmap, c: [f64; 2], r: f64, color: Color) {
        let (x, y) = self.px(c);
        if let Some(path) = PathBuilder::from_circle(x, y, (r * self.scale) as f32) {
            pm.fill_path(&path, &Self::paint(color), FillRule::Winding, Transform::identity(), None);
        }
    }

    fn grid(&self, pm: &mut Pixmap, step: f64) {
        let color = Color::from_rgba8(225, 225, 225, 255);
        let (x0, x1) = (self.cx - 0.5 * self.w / self.scale, self.cx + 0.5 * self.w / self.scale);
        let (y0, y1) = (self.cy - 0.5 * self.h / self.scale, self.cy + 0.5 * self.h / self.scale);
        let lines = ((x1 - x0) / step + (y1 - y0) / step) as usize;
        if lines > 400 {
            return;
        }
        let mut x = (x0 / step).ceil() * step;
        while x <= x1 {
            self.polyline(pm, &[[x, y0], [x, y1]], 1.0, color);
            x += step;
        }
        let mut y = (y0 / step).ceil() * step;
        while y <= y1 {
            self.polyline(pm, &[[x0, y], [x1, y]], 1.0, color);
            y += step;
        }
    }
}
/// An arm frame seen from above (x right, y up): the sections' centre lines projected
/// on the base plane, the tip and the goal; `width × height × 3` bytes.
pub fn arm(points: &[[f64; 3]], goal: [f64; 3], radius: f64, width: usize, height: usize) -> Vec<u8> {
    let flat: Vec<[f64; 2]> = points.iter().map(|p| [p[0], p[1]]).collect();
    let mut all = flat.clone();
    all.push([goal[0], goal[1]]);
    all.push([0.0, 0.0]);
    let view = View::fit(&all, width, height);
    let Some(mut pm) = Pixmap::new(width as u32, height as u32) else { return vec![255; width * height * 3] };
    pm.fill(Color::WHITE);
    view.grid(&mut pm, 0.05);
    view.disc(&mut pm, [goal[0], goal[1]], radius.max(view.metres(3.0)), Color::from_rgba8(230, 80, 60, 90));
    view.disc(&mut pm, [goal[0], goal[1]], view.metres(3.0), Color::from_rgba8(200, 40, 30, 255));
    view.disc(&mut pm, [0.0, 0.0], view.metres(5.0), Color::from_rgba8(90, 90, 90, 255));
    view.polyline(&mut pm, &flat, 5.0, Color::from_rgba8(30, 110, 60, 255));
    if let Some(tip) = flat.last() {
        view.disc(&mut pm, *tip, view.metres(4.0), Color::from_rgba8(20, 60, 160, 255));
    }
    pm.pixels().iter().flat_map(|p| [p.red(), p.green(), p.blue()]).collect()
}
