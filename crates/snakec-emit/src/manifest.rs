//! manifest.json: every artifact with its sha256, the snakec version and a hash of the
//! design, so that a lab can tell which source produced which files.

use super::{num, Artifact};
use serde::Serialize;
use sha2::{Digest, Sha256};
use snakec_core::model::Instance;

#[derive(Serialize)]
struct Manifest<'a> {
    snakec_version: &'static str,
    robot: &'a str,
    family: &'static str,
    design_sha256: String,
    artifacts: Vec<Entry<'a>>,
    /// The bill of parts for the whole robot (meshes/parts.json), when there are meshes.
    #[serde(skip_serializing_if = "Option::is_none")]
    parts: Option<serde_json::Value>,
    /// What robot.urdf / robot.mjcf.xml cannot express of the design (for example a
    /// forward/backward friction asymmetry); the details are in simulator.json.
    simulator_limitations: &'a [String],
}

#[derive(Serialize)]
struct Entry<'a> {
    path: &'a str,
    bytes: usize,
    sha256: String,
}

pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

pub fn build(inst: &Instance, design_source: &str, artifacts: &[Artifact]) -> Artifact {
    let m = Manifest {
        snakec_version: env!("CARGO_PKG_VERSION"),
        robot: &inst.design.name,
        family: inst.design.family.as_str(),
        design_sha256: sha256_hex(design_source.as_bytes()),
        artifacts: artifacts
            .iter()
            .map(|a| Entry { path: &a.path, bytes: a.bytes.len(), sha256: sha256_hex(&a.bytes) })
            .collect(),
        parts: artifacts
            .iter()
            .find(|a| a.path == "meshes/parts.json")
            .and_then(|a| serde_json::from_slice(&a.bytes).ok()),
        simulator_limitations: &inst.chain.limitations,
    };
    Artifact::text("manifest.json", num::json(&m))
}
