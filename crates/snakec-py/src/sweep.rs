//! A prepared sweep ([`snakec_core::model::sweep::Plan`]) that evaluates row ranges into
//! NumPy columns. The Python side runs it whole (`snakec.sweep`) or by shards on Ray
//! (`snakec.ray.sweep`); the rows of a range are the CLI's CSV rows for that range.

use crate::api::{diags, sources, Diags};
use crate::interrupt::interruptible;
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use snakec_core::model::sweep::{self, Plan};

#[pyclass(module = "snakec._native")]
pub struct SweepPlan {
    plan: Plan,
}

/// (points, invalid, no_value) counters.
type Stats = (u64, u64, u64);

/// A range's columns, counters, and the first invalid point's diagnostics.
type Rows<'py> = (Vec<Bound<'py, PyArray1<f64>>>, Stats, Option<Diags>);

#[pymethods]
impl SweepPlan {
    /// Validates the base design and the grid. Returns the base design's diagnostics and
    /// the plan (`None` when the design has errors); a bad `vary` entry or metric raises
    /// ValueError naming it.
    #[staticmethod]
    fn prepare(
        py: Python<'_>,
        name: &str,
        text: &str,
        overrides: Vec<String>,
        vary: Vec<String>,
        metrics: Vec<String>,
    ) -> PyResult<(Diags, Option<SweepPlan>)> {
        let r = interruptible(py, |_| -> Result<(Diags, Option<SweepPlan>), String> {
            let (s, f, o) = sources(name, text, &overrides);
            let (base, d) = snakec_core::design::load(&s, f, &o);
            let report = diags(&s, &d);
            let Some(base) = base.filter(|_| report.0) else { return Ok((report, None)) };
            let axes = vary
                .iter()
                .map(|v| sweep::parse_axis(v, base.family).map_err(|e| format!("vary: {e}")))
                .collect::<Result<Vec<_>, _>>()?;
            let ms = sweep::metrics_for(&metrics, &base, "metric")?;
            let plan = Plan::new(s, f, o, base, axes, ms);
            if plan.checked_total().is_none() {
                return Err(format!("the grid has more than {} points", sweep::MAX_POINTS));
            }
            Ok((report, Some(SweepPlan { plan })))
        })?;
        r.map_err(PyValueError::new_err)
    }

    /// Number of grid points.
    #[getter]
    fn total(&self) -> u64 {
        self.plan.total()
    }

    /// Column names: the varied fields, then the metrics.
    #[getter]
    fn columns(&self) -> Vec<String> {
        self.plan.columns().into_iter().map(String::from).collect()
    }

    /// The words of each column that is a word axis (`skin.arrangement=RA,CA`), whose
    /// values are indices into them; empty for every other column.
    #[getter]
    fn words(&self) -> Vec<Vec<String>> {
        let mut w: Vec<Vec<String>> =
            self.plan.axes.iter().map(|a| a.words.iter().map(|w| w.to_string()).collect()).collect();
        w.resize(self.plan.columns().len(), Vec::new());
        w
    }

    /// Evaluates grid rows lo..hi: the valid points' columns, the counters, and the
    /// diagnostics of the first invalid point.
    fn run<'py>(&self, py: Python<'py>, lo: u64, hi: u64) -> PyResult<Rows<'py>> {
        let total = self.plan.total();
        if lo > hi || hi > total {
            return Err(PyValueError::new_err(format!("rows {lo}..{hi} are not within the grid's 0..{total}")));
        }
        let plan = &self.plan;
        let table = interruptible(py, |cancel| plan.table(lo..hi, cancel))?;
        let Some(t) = table else { return Err(PyKeyboardInterrupt::new_err("interrupted")) };
        let first = t.first_error.map(|d| diags(plan.sources(), &d));
        // The columns move into NumPy without a copy.
        let cols = t.columns.into_iter().map(|c| c.into_pyarray(py)).collect();
        Ok((cols, (t.stats.points, t.stats.invalid, t.stats.no_value), first))
    }
}
