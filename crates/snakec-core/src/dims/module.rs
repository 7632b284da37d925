//! The planar module body (§2.1, Fig 2.7–2.8): a bellowed pneumatic bending actuator
//! printed in one piece, with its chambers, the air-path channels that run its whole
//! length, the windows that connect each channel to the one chamber the routing table
//! gives it, and the bosses that take the link tubes to the next module.
//!
//! Frame (mm): x along the body from the tail end (x = 0) to the head end (x = L), y to
//! the left, z up from the print bed. The body prints lying on its belly: the bellow
//! walls are vertical and carry themselves, channels and windows are teardrop bores
//! that close at 45°, and the chamber ceilings are the only bridges — the one
//! unsupported surface of §2.1.3, no wider than a chamber.

use super::polygon::ccw;
use crate::design::{Planar, Side};

/// Gap left between the bosses of neighbouring modules, mm.
pub const BOSS_CLEARANCE: f64 = 0.2;
/// Wall of the link tubes that plug into the boss sockets, mm (a 2 mm bore tube is
/// then 2.8 mm across).
pub const LINK_TUBE_WALL: f64 = 0.4;

/// All dimensions of one module body, in mm, derived from the design.
#[derive(Clone, Debug, PartialEq)]
pub struct ModuleGeometry {
    pub length: f64,
    pub width: f64,
    pub height: f64,
    pub wall: f64,
    pub segments: usize,
    /// Bellow folds per chamber.
    pub folds: usize,
    pub fold_depth: f64,
    pub channel_radius: f64,
    /// Half-width of the central spine that carries the channels.
    pub spine: f64,
    /// Height of each path's channel axis, path 1 first.
    pub channel_z: Vec<f64>,
    pub boss_length: f64,
    /// Link-tube socket radius in the bosses.
    pub socket_radius: f64,
    /// (side, segment) of each chamber, chamber 1 first.
    pub layout: Vec<(Side, usize)>,
}

/// A window: where path `path`'s channel opens into chamber `chamber` (both 1-based).
#[derive(Clone, Debug, PartialEq)]
pub struct Window {
    pub chamber: usize,
    pub path: usize,
    pub side: Side,
    /// Centre of the window on the channel axis, mm.
    pub at: [f64; 3],
}

impl ModuleGeometry {
    pub fn from_design(p: &Planar) -> ModuleGeometry {
        let mm = 1e3;
        let (width, height, wall) = (p.module_width * mm, p.module_height * mm, p.wall_thickness * mm);
        let r = p.channel_diameter * mm / 2.0;
        let paths = p.paths.max(1);
        // Stack the channels in the spine, teardrops pointing up, a wall and a half
        // clear of the floor and ceiling.
        let z_lo = 1.5 * wall + r;
        let z_hi = height - 1.5 * wall - r * 2f64.sqrt();
        let channel_z = (0..paths)
            .map(|k| if paths == 1 { height / 2.0 } else { z_lo + (z_hi - z_lo) * k as f64 / (paths - 1) as f64 })
            .collect();
        ModuleGeometry {
            length: p.module_length * mm,
            width,
            height,
            wall,
            segments: p.segments().max(1),
            folds: p.bellows.max(1),
            fold_depth: 0.12 * width,
            channel_radius: r,
            spine: r + wall,
            channel_z,
            boss_length: (p.link_length * mm / 2.0 - BOSS_CLEARANCE).max(0.5),
            socket_radius: r + LINK_TUBE_WALL,
            layout: p.layout.iter().map(|c| (c.side, c.segment)).collect(),
        }
    }

    pub fn segment_length(&self) -> f64 {
        self.length / self.segments as f64
    }

    /// Wall material between two stacked channels (or their sockets), mm.
    pub fn channel_gap(&self) -> f64 {
        let pitch = if self.channel_z.len() > 1 { self.channel_z[1] - self.channel_z[0] } else { f64::INFINITY };
        pitch - self.socket_radius * (1.0 + 2f64.sqrt())
    }

    /// Narrowest chamber (at a bellow valley), mm across.
    pub fn chamber_width(&self) -> f64 {
        self.width / 2.0 - self.fold_depth - self.wall / self.flank_cos() - self.spine
    }

    pub fn fold_period(&self) -> f64 {
        self.segment_length() / self.folds as f64
    }

    pub fn flank_cos(&self) -> f64 {
        (self.fold_period() / 2.0).atan2(self.fold_depth).sin()
    }

    /// The outer side line y(x) ≥ 0: crests at the segment ends and between folds,
    /// valleys mid-fold, as (x, y) breakpoints from x0 to x1.
    pub fn side_line(&self, x0: f64, x1: f64, inset: f64) -> Vec<[f64; 2]> {
        let p = self.fold_period();
        let y = |x: f64| {
            let u = (x / p).rem_euclid(1.0);
            let tri = 1.0 - (2.0 * u - 1.0).abs();
            self.width / 2.0 - self.fold_depth * tri - inset
        };
        let mut xs = vec![x0];
        let n = (self.length / p * 2.0).round() as i64;
        for j in 0..=n {
            let x = j as f64 * p / 2.0;
            if x > x0 + 1e-9 && x < x1 - 1e-9 {
                xs.push(x);
            }
        }
        xs.push(x1);
        xs.into_iter().map(|x| [x, y(x)]).collect()
    }

    /// The outline of the body in the xy plane (left side mirrored to the right).
    pub fn outline(&self) -> Vec<[f64; 2]> {
        let left = self.side_line(0.0, self.length, 0.0);
        let mut poly: Vec<[f64; 2]> = left.iter().rev().copied().collect();
        poly.extend(left.iter().map(|q| [q[0], -q[1]]));
        ccw(poly)
    }

    /// A chamber cavity outline in the xy plane.
    pub fn chamber_outline(&self, side: Side, segment: usize) -> Vec<[f64; 2]> {
        let ls = self.segment_length();
        let (x0, x1) = (segment as f64 * ls + self.wall, (segment + 1) as f64 * ls - self.wall);
        // A vertical inset of wall/cos(flank) keeps the normal wall thickness ≥ wall.
        let line = self.side_line(x0, x1, self.wall / self.flank_cos());
        let mut poly = vec![[x0, self.spine]];
        poly.extend(line);
        poly.push([x1, self.spine]);
        if side == Side::Right {
            poly = poly.into_iter().map(|q| [q[0], -q[1]]).collect();
        }
        ccw(poly)
    }

    /// Where each chamber's window sits, given the path feeding each chamber.
    pub fn windows(&self, chamber_paths: &[usize]) -> Vec<Window> {
        let ls = self.segment_length();
        self.layout
            .iter()
            .zip(chamber_paths)
            .enumerate()
            .map(|(c, (&(side, seg), &path))| Window {
                chamber: c + 1,
                path,
                side,
                at: [(seg as f64 + 0.5) * ls, 0.0, self.channel_z[path - 1]],
            })
            .collect()
    }
}
