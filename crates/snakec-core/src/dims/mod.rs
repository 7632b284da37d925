//! Part dimensions: the sizes, placements and clearances of every part snakec meshes,
//! in millimetres, derived from a validated design. Pure numbers, no solids: the
//! printability limits ([`printability`]) are checked here, in the core, and
//! `snakec-geometry` builds the solids from these same structs, so a check and a mesh
//! cannot disagree about a wall.

pub mod casting;
pub mod module;
pub mod polygon;
pub mod printability;
pub mod skin;

/// Smallest wall a part may have: two extrusion widths of 0.45 mm (Table 2.2). A
/// thinner wall prints with gaps and leaks, so the design checks reject it.
pub const MIN_WALL_MM: f64 = 0.9;
