//! The planar module body as a solid (§2.1, Fig 2.7–2.8): a bellowed pneumatic bending
//! actuator printed in one piece, from the dimensions in
//! [`snakec_core::dims::module`] (which say where every chamber, channel and window is).

use super::booleans::Solid;
use super::primitives::{prism_x, prism_y, rect, teardrop, SEGMENTS};
use snakec_core::design::Side;
pub use snakec_core::dims::module::{ModuleGeometry, Window, LINK_TUBE_WALL};

/// The solids of [`ModuleGeometry`].
pub trait ModuleSolids {
    /// The printable body of a module type whose chambers are fed by `chamber_paths`.
    fn body(&self, chamber_paths: &[usize]) -> Solid;
    /// The head endcap: a plate whose pins plug the head module's distal sockets, so the
    /// air paths end there (the tail module's sockets take the supply tubes). Printed
    /// plate down, pins up.
    fn head_endcap(&self) -> Solid;
}

impl ModuleSolids for ModuleGeometry {
    fn body(&self, chamber_paths: &[usize]) -> Solid {
        let (l, h, w, b) = (self.length, self.height, self.wall, self.boss_length);
        let mut solid = Solid::prism(&self.outline(), 0.0, h, 1.0);
        // Bosses: a pad at each end, full height so that nothing overhangs.
        let pad_half = self.socket_radius + w;
        let z_top = self.channel_z.last().copied().unwrap_or(h / 2.0) + self.socket_radius * 2f64.sqrt() + w;
        let pad = rect(-pad_half, 0.0, pad_half, z_top.min(h));
        solid = Solid::union_all(vec![solid, prism_x(&pad, -b, 0.0), prism_x(&pad, l, l + b)]);

        let mut voids = Vec::new();
        for &(side, seg) in &self.layout {
            voids.push(Solid::prism(&self.chamber_outline(side, seg), w, h - w, 1.0));
        }
        let r = self.channel_radius;
        for &z in &self.channel_z {
            voids.push(prism_x(&teardrop(0.0, z, r, SEGMENTS), -b - 1.0, l + b + 1.0));
            // Link-tube sockets in both bosses.
            let socket = teardrop(0.0, z, self.socket_radius, SEGMENTS);
            voids.push(prism_x(&socket, -b - 1.0, 0.0));
            voids.push(prism_x(&socket, l, l + b + 1.0));
        }
        // Windows: a teardrop bore across the spine wall into the chamber.
        let reach = self.spine + w;
        for win in self.windows(chamber_paths) {
            let prof = teardrop(win.at[0], win.at[2], r, SEGMENTS);
            voids.push(match win.side {
                Side::Left => prism_y(&prof, 0.0, reach),
                Side::Right => prism_y(&prof, -reach, 0.0),
            });
        }
        solid.difference(&Solid::union_all(voids))
    }
    fn head_endcap(&self) -> Solid {
        let w = self.wall;
        let pad_half = self.socket_radius + w;
        let z_top = self.channel_z.last().copied().unwrap_or(self.height / 2.0) + self.socket_radius * 2f64.sqrt() + w;
        let plate = prism_x(&rect(-pad_half, 0.0, pad_half, z_top.min(self.height)), -w, 0.0);
        // Pins a press fit (0.05 mm under the socket), a little shorter than the socket.
        let pins: Vec<Solid> = self
            .channel_z
            .iter()
            .map(|&z| prism_x(&teardrop(0.0, z, self.socket_radius - 0.05, SEGMENTS), -0.5, self.boss_length - 0.2))
            .collect();
        plate.union(&Solid::union_all(pins)).rotate(0.0, -90.0, 0.0)
    }
}
