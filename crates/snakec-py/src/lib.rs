//! `snakec._native`, the Python package's native module (PyO3, abi3 for CPython ≥ 3.10).
//!
//! It is a thin layer over the Rust crates: designs come in as (name, TOML text,
//! `--set` overrides) and go through `snakec_core` exactly as they do in the CLI;
//! diagnostics go out as the CLI's JSON and rustc-style text, which the Python side
//! (`python/snakec/`) turns into `Diagnostic` objects and `DesignError`s. Long calls
//! release the GIL and answer Ctrl-C ([`interrupt`]); a panic becomes `InternalError`.
//!
//! - [`api`]: check, compile, build, simulate;
//! - [`sweep`]: a prepared sweep that evaluates row ranges into NumPy columns;
//! - [`navigation`]: the chapter 4 environment, one or a batch stepped in parallel;
//! - [`planning`]: the model-predictive planner to a target, and the Table 4.1
//!   evaluation of controllers;
//! - [`arm_reach`]: the cable arm's reaching task;
//! - [`render`]: top-down RGB frames of the bodies;
//! - [`training`]: `snakec train`'s runs, in slices of epochs.

mod api;
mod arm_reach;
mod interrupt;
mod navigation;
mod planning;
mod render;
mod sweep;
mod training;

use pyo3::prelude::*;

pyo3::create_exception!(
    _native,
    InternalError,
    pyo3::exceptions::PyRuntimeError,
    "A bug in snakec (a Rust panic caught at the boundary); please report it with the input."
);

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InternalError", m.py().get_type::<InternalError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // The example designs the environments default to, as the repository has them.
    m.add("NAV2023_TOML", include_str!("../../../designs/nav2023.toml"))?;
    m.add("ARM2_TOML", include_str!("../../../designs/arm2.toml"))?;
    m.add_function(wrap_pyfunction!(api::check, m)?)?;
    m.add_function(wrap_pyfunction!(api::compile, m)?)?;
    m.add_function(wrap_pyfunction!(api::build, m)?)?;
    m.add_function(wrap_pyfunction!(api::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(api::metrics, m)?)?;
    m.add_class::<sweep::SweepPlan>()?;
    m.add_class::<navigation::NavEnv>()?;
    m.add_class::<navigation::NavBatch>()?;
    m.add_function(wrap_pyfunction!(planning::navigate, m)?)?;
    m.add_function(wrap_pyfunction!(planning::evaluate, m)?)?;
    m.add_class::<arm_reach::ArmReach>()?;
    m.add_class::<training::Training>()?;
    Ok(())
}
