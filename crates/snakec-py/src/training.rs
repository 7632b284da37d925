//! `snakec train` for Python ([`snakec_rl::train`]): a run that trains in slices of
//! epochs with the GIL released and answers Ctrl-C between epochs, and hands out its
//! run folder's files as bytes, the same ones the CLI writes
//! ([`snakec_emit::training`]). The Python side writes them.

use crate::api::{instance, Diags};
use crate::interrupt::{guarded, interruptible};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use snakec_rl::config::{Algo, Flags, TrainConfig};
use snakec_rl::nav::Targets;
use snakec_rl::store::Store;
use snakec_rl::train::Trainer;
use std::sync::atomic::Ordering;

#[pyclass(module = "snakec._native")]
pub struct Training {
    trainer: Trainer,
    /// The log's rows so far.
    rows: Vec<String>,
    name: String,
}

/// The keywords beside the config, as strings and numbers from Python.
#[derive(Clone, Debug, Default, FromPyObject)]
#[pyo3(from_item_all)]
pub struct PyFlags {
    algo: Option<String>,
    task: Option<String>,
    epochs: Option<usize>,
    seed: Option<u64>,
    checkpoint_every: Option<usize>,
    elements: Option<usize>,
    steps_per_period: Option<usize>,
}

impl PyFlags {
    fn flags(&self) -> Result<Flags, String> {
        Ok(Flags {
            algo: self.algo.as_deref().map(Algo::from_name).transpose()?,
            task: self.task.as_deref().map(Targets::from_name).transpose()?,
            epochs: self.epochs,
            seed: self.seed,
            checkpoint_every: self.checkpoint_every,
            elements: self.elements,
            steps_per_period: self.steps_per_period,
        })
    }
}

type Files<'py> = Vec<(String, Bound<'py, PyBytes>)>;

fn files<'py>(py: Python<'py>, f: Vec<(&'static str, Vec<u8>)>) -> Files<'py> {
    f.into_iter().map(|(n, b)| (n.to_string(), PyBytes::new(py, &b))).collect()
}

#[pymethods]
impl Training {
    /// A new run: (diagnostics, the run unless the design has errors). Bad settings
    /// and a design that cannot navigate raise ValueError.
    #[staticmethod]
    fn start(
        py: Python<'_>,
        name: &str,
        text: &str,
        overrides: Vec<String>,
        config: &str,
        flags: PyFlags,
        run_name: String,
    ) -> PyResult<(Diags, Option<Training>)> {
        let r = interruptible(py, |_| -> Result<(Diags, Option<Training>), String> {
            let mut cfg =
                if config.trim().is_empty() { TrainConfig::default() } else { TrainConfig::from_toml(config)? };
            flags.flags()?.apply(&mut cfg);
            cfg.check()?;
            let (inst, d) = instance(name, text, &overrides);
            let Some(inst) = inst else { return Ok((d, None)) };
            let trainer = Trainer::new(cfg, &inst)?;
            Ok((d, Some(Training { trainer, rows: Vec::new(), name: run_name })))
        })?;
        r.map_err(PyValueError::new_err)
    }

    /// A run continued from its checkpoint and log rows, with the run's config;
    /// `flags` may only lengthen it or change the checkpoint interval.
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn resume(
        py: Python<'_>,
        name: &str,
        text: &str,
        overrides: Vec<String>,
        config: &str,
        flags: PyFlags,
        checkpoint: &[u8],
        rows: Vec<String>,
        run_name: String,
    ) -> PyResult<(Diags, Option<Training>)> {
        let r = interruptible(py, |_| -> Result<(Diags, Option<Training>), String> {
            let mut cfg = TrainConfig::from_toml(config)?;
            flags.flags()?.apply_to_resumed(&mut cfg)?;
            let (inst, d) = instance(name, text, &overrides);
            let Some(inst) = inst else { return Ok((d, None)) };
            let trainer = Trainer::resume(cfg, &inst, &Store::from_bytes(checkpoint)?)?;
            if rows.len() != trainer.epoch() {
                return Err(format!("the log has {} epochs and the checkpoint {}", rows.len(), trainer.epoch()));
            }
            Ok((d, Some(Training { trainer, rows, name: run_name })))
        })?;
        r.map_err(PyValueError::new_err)
    }

    /// Trains up to `epochs` more epochs (fewer if the run ends); returns how many ran.
    /// Ctrl-C stops it between epochs, with the run intact, and raises KeyboardInterrupt.
    fn run(&mut self, py: Python<'_>, epochs: usize) -> PyResult<usize> {
        let (trainer, rows) = (&mut self.trainer, &mut self.rows);
        interruptible(py, |cancel| {
            let mut n = 0;
            while n < epochs && !trainer.finished() && !cancel.load(Ordering::Relaxed) {
                rows.push(snakec_emit::training::log_row(&trainer.run_epoch()));
                n += 1;
            }
            n
        })
    }

    /// The run folder's inputs (config.toml, design.toml, run.json) as bytes.
    fn inputs<'py>(&self, py: Python<'py>, design_path: &str, design_text: &str, set: Vec<String>) -> Files<'py> {
        files(py, snakec_emit::training::inputs(&self.trainer, design_path, design_text, &set))
    }

    /// The state files (checkpoint, policy, log, curves) as bytes.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Files<'py>> {
        let f = guarded(|| snakec_emit::training::state(&self.name, &self.trainer, &self.rows))?;
        Ok(files(py, f.map_err(PyValueError::new_err)?))
    }

    #[getter]
    fn epoch(&self) -> usize {
        self.trainer.epoch()
    }

    #[getter]
    fn finished(&self) -> bool {
        self.trainer.finished()
    }

    #[getter]
    fn checkpoint_every(&self) -> usize {
        self.trainer.cfg.checkpoint_every
    }

    /// The log so far: its header, then one CSV row per epoch.
    #[getter]
    fn log(&self) -> (String, Vec<String>) {
        (snakec_emit::training::LOG_HEADER.to_string(), self.rows.clone())
    }

    /// The run's full config as TOML.
    #[getter]
    fn config(&self) -> String {
        self.trainer.cfg.to_toml()
    }
}
