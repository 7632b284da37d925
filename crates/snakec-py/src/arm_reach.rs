//! The cable arm's reaching task ([`snakec_core::model::arm_reach`]) for Python.

use crate::api::{instance, Diags};
use crate::interrupt::guarded;
use crate::render;
use numpy::{IntoPyArray, PyArray1, PyArray3, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use snakec_core::model::arm_reach::{self as reach, ReachSettings};

#[pyclass(module = "snakec._native")]
pub struct ArmReach {
    env: reach::ArmReach,
}

#[pymethods]
impl ArmReach {
    /// (diagnostics, the task or None when the design has errors); a design that is
    /// not an arm raises ValueError with why.
    #[staticmethod]
    fn create(
        name: &str,
        text: &str,
        overrides: Vec<String>,
        max_increment: f64,
        tolerance: f64,
        max_steps: usize,
        dense: bool,
    ) -> PyResult<(Diags, Option<ArmReach>)> {
        let (inst, d) = guarded(|| instance(name, text, &overrides))?;
        let Some(inst) = inst else { return Ok((d, None)) };
        let settings = ReachSettings { max_increment, tolerance, max_steps, dense };
        let env = reach::ArmReach::from_instance(&inst, settings).map_err(PyValueError::new_err)?;
        Ok((d, Some(ArmReach { env })))
    }

    /// (sections, cables per section).
    fn shape(&self) -> (usize, usize) {
        (self.env.sections(), self.env.cables())
    }

    fn max_contraction(&self) -> f64 {
        self.env.max_contraction()
    }

    fn reset(&mut self, gx: f64, gy: f64, gz: f64) {
        self.env.reset([gx, gy, gz]);
    }

    /// Adds the increments (one per cable, in [−1, 1]): (reward, success, truncated,
    /// misfit).
    fn step(&mut self, increments: PyReadonlyArray1<'_, f64>) -> PyResult<(f64, bool, bool, f64)> {
        let u = increments.as_array().to_vec();
        let want = self.env.sections() * self.env.cables();
        if u.len() != want {
            return Err(PyValueError::new_err(format!(
                "an action has {want} increments, one per cable, not {}",
                u.len()
            )));
        }
        let r = guarded(|| self.env.step(&u))?.map_err(|e| PyValueError::new_err(format!("cable statics: {e:?}")))?;
        Ok((r.reward, r.success, r.truncated, r.misfit))
    }

    fn tip(&self) -> [f64; 3] {
        self.env.tip()
    }

    fn goal(&self) -> [f64; 3] {
        self.env.goal()
    }

    /// The tip with (bend, direction) per section, rad.
    fn tip_of(&self, bends: Vec<(f64, f64)>) -> PyResult<[f64; 3]> {
        if bends.len() != self.env.sections() {
            return Err(PyValueError::new_err(format!("one (bend, direction) per section: {}", self.env.sections())));
        }
        Ok(self.env.tip_of(&bends))
    }

    /// The contractions that hold (bend, direction) per section, section-major.
    fn contractions_of(&self, bends: Vec<(f64, f64)>) -> PyResult<Vec<f64>> {
        if bends.len() != self.env.sections() {
            return Err(PyValueError::new_err(format!("one (bend, direction) per section: {}", self.env.sections())));
        }
        self.env.contractions_of(&bends).map_err(|e| PyValueError::new_err(format!("cable statics: {e:?}")))
    }

    fn contractions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.env.contractions().to_vec().into_pyarray(py)
    }

    fn bend_vectors<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.env.bend_vectors().iter().flatten().copied().collect::<Vec<_>>().into_pyarray(py)
    }

    fn render<'py>(&self, py: Python<'py>, width: usize, height: usize) -> PyResult<Bound<'py, PyArray3<u8>>> {
        if !(16..=4096).contains(&width) || !(16..=4096).contains(&height) {
            return Err(PyValueError::new_err(format!(
                "render size {width}×{height}: each side must be 16..4096 pixels"
            )));
        }
        let rgb = guarded(|| {
            render::arm(&self.env.centre_line(), self.env.goal(), self.env.settings.tolerance, width, height)
        })?;
        let a = numpy::ndarray::Array3::from_shape_vec((height, width, 3), rgb)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(a.into_pyarray(py))
    }
}
