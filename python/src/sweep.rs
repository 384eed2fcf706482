//! The cases of `ergon.sweep`, run by `ergon-sweep` on worker threads with the GIL released.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use ergon_engine::RunOptions;
use ergon_sweep::{Case, CaseReport, SweepSpec};

use crate::model::{run_dict, Model};

/// Run `cases` and return one dict per case, in case order (the fields of a `summary.csv`
/// row, and the run itself when `keep_runs`).
pub(crate) fn run_cases<'py>(
    py: Python<'py>,
    model: &Model,
    cases: Vec<crate::CaseValues>,
    base: &RunOptions,
    threads: usize,
    keep_runs: bool,
) -> PyResult<Bound<'py, PyList>> {
    let cases: Vec<Case> = cases
        .into_iter()
        .map(|(number, values)| Case { number, values })
        .collect();
    let reports = py.detach(|| {
        let compiled = model.read();
        // Settings shared by every case are checked once, as `ergon sweep` does.
        compiled.prepare(base).map_err(Err)?;
        let spec = SweepSpec {
            compiled: &compiled,
            cases: &cases,
            base,
            response: None,
            threads,
            keep_runs,
        };
        ergon_sweep::run_sweep(&spec, |_| {}).map_err(Ok)
    });
    let reports = match reports {
        Ok(r) => r,
        Err(Err(e)) => return Err(model.error(py, &e)),
        Err(Ok(e)) => return Err(crate::plain_model_error(py, e.to_string(), &model.path)),
    };
    let out = PyList::empty(py);
    for r in &reports {
        out.append(report_dict(py, model, r)?)?;
    }
    Ok(out)
}

fn report_dict<'py>(
    py: Python<'py>,
    model: &Model,
    r: &CaseReport,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("case", r.case.number)?;
    d.set_item("values", r.case.values.clone())?;
    d.set_item("status", r.status.as_str())?;
    d.set_item("message", r.message.clone())?;
    d.set_item("wall_s", r.wall.as_secs_f64())?;
    d.set_item("steps", r.stats.steps)?;
    d.set_item("rhs_evals", r.stats.rhs_evals)?;
    d.set_item("t_end", r.t_end)?;
    d.set_item("final_outputs", r.final_outputs.clone())?;
    match &r.run {
        Some(run) => d.set_item("run", run_dict(py, model, run)?)?,
        None => d.set_item("run", py.None())?,
    }
    Ok(d)
}
