//! snakec-emit, the emit stage: each file here turns a model instance into one kind of
//! artifact, as named bytes. Nothing here touches the file system but [`output`], which
//! writes a compiled folder atomically for the binary and the Python package.
//! [`compile`] is the whole pipeline, source in, artifacts out.
//!
//! Output is deterministic: fields in fixed order, floats rounded to fixed
//! significant digits, no timestamps.

pub mod airpaths_json;
pub mod airpaths_svg;
pub mod arm_firmware;
pub mod controls;
pub mod firmware;
pub mod gltf;
pub mod learning_svg;
pub mod manifest;
pub mod meshes;
pub mod mjcf;
pub mod model_json;
pub mod navigation;
pub mod num;
pub mod output;
pub mod part_drawing;
pub mod plots;
pub mod report;
pub mod simulation;
pub mod telemetry_svg;
pub mod training;
pub mod urdf;
pub mod waveforms_svg;

use snakec_core::diag::{Diagnostic, FileId, Sources};
use snakec_core::model::Instance;

/// One output file, with its path relative to the output folder.
#[derive(Clone, Debug, PartialEq)]
pub struct Artifact {
    pub path: String,
    pub bytes: Vec<u8>,
}

impl Artifact {
    pub fn text(path: impl Into<String>, text: String) -> Artifact {
        Artifact { path: path.into(), bytes: text.into_bytes() }
    }
}

/// An emitter: adds the artifacts it is responsible for.
type Emitter = fn(&Instance, &mut Vec<Artifact>);

/// The artifact kinds, in output order. Later stages plug in here.
const EMITTERS: &[Emitter] = &[
    airpaths_json::emit,
    airpaths_svg::emit,
    model_json::emit,
    firmware::emit,
    arm_firmware::emit,
    waveforms_svg::emit,
    mjcf::emit,
    mjcf::emit_sidecar,
    urdf::emit,
    controls::emit,
    plots::emit,
];

/// The artifact kinds made from the robot's parts, which are meshed once for all.
type PartsEmitter = fn(&Instance, &meshes::Parts, &mut Vec<Artifact>);
const PARTS_EMITTERS: &[PartsEmitter] = &[meshes::emit, gltf::emit];

/// Emits every artifact of an instance, then the manifest over them.
pub fn emit_all(inst: &Instance, design_source: &str) -> Vec<Artifact> {
    let mut out = Vec::new();
    for e in EMITTERS {
        e(inst, &mut out);
    }
    let parts = meshes::parts(inst);
    for e in PARTS_EMITTERS {
        e(inst, &parts, &mut out);
    }
    out.sort_by(|a, b| a.path.cmp(&b.path));
    // The report shows the others, so it comes last but for the manifest, which hashes it too.
    let report = report::html(inst, &parts, &out);
    let at = out.partition_point(|a| a.path < report.path);
    out.insert(at, report);
    let manifest = manifest::build(inst, design_source, &out);
    out.push(manifest);
    out
}

/// The whole pipeline: source in, artifacts out (or the reasons why not).
pub fn compile(sources: &Sources, file: FileId, overrides: &[FileId]) -> (Option<Vec<Artifact>>, Vec<Diagnostic>) {
    let (inst, diags) = snakec_core::check(sources, file, overrides);
    let Some(inst) = inst else { return (None, diags) };
    // The manifest hashes the design text together with the overrides applied to it.
    let mut source = sources.text(file).to_string();
    for &o in overrides {
        source.push_str("\n# --set ");
        source.push_str(sources.text(o));
    }
    (Some(emit_all(&inst, &source)), diags)
}
