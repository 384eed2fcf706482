//! `ergon._ergon`: the native module of the `ergon` Python package.
//!
//! A thin layer over `ergon-engine` and `ergon-sweep`: it converts Python values to the
//! engine's (`RunOptions`, cases) and the engine's results to Python objects (numpy arrays,
//! dicts), and maps errors to the package's exceptions (`ergon.ModelError`, raised from the
//! diagnostics with their file, line and column). It holds no logic of its own: every rule
//! is the engine's, so a model behaves here as it does under `ergon run`. Simulations run
//! with the GIL released, and the compiled code of a `Model` is reused by every call.

mod model;
mod sweep;

use pyo3::prelude::*;
use pyo3::types::PyList;

use ergon_syntax::{Diagnostic, Severity};

pub use model::Model;

/// A case as Python sees it: its number and its swept `(name, value)` pairs.
pub(crate) type CaseValues = (usize, Vec<(String, f64)>);

/// Raise `ergon.ModelError` for `diags` (rendered against `text`, named `path`).
pub(crate) fn model_error(py: Python<'_>, diags: &[Diagnostic], text: &str, path: &str) -> PyErr {
    let rendered = ergon_syntax::render(diags, text, path, false);
    let first = diags
        .iter()
        .find(|d| d.severity == Severity::Error)
        .or_else(|| diags.first());
    let (message, line, column) = match first {
        Some(d) => {
            let (line, column) = ergon_syntax::line_col(text, d.primary.span.start);
            (d.message.clone(), Some(line), Some(column))
        }
        None => ("the model could not be loaded".to_string(), None, None),
    };
    raise(py, "ModelError", (message, path, line, column, rendered))
}

/// Raise `ergon.ModelError` with a message that has no place in the model text (a value
/// given from Python, an unknown name).
pub(crate) fn plain_model_error(py: Python<'_>, message: String, path: &str) -> PyErr {
    let rendered = format!("error: {message}\n");
    raise(
        py,
        "ModelError",
        (message, path, None::<usize>, None::<usize>, rendered),
    )
}

/// An instance of the exception class `name` of `ergon.errors`, built from `args`.
pub(crate) fn raise<'py, A>(py: Python<'py>, name: &str, args: A) -> PyErr
where
    A: pyo3::call::PyCallArgs<'py>,
{
    let made = py
        .import("ergon.errors")
        .and_then(|m| m.getattr(name))
        .and_then(|cls| cls.call1(args));
    match made {
        Ok(exc) => PyErr::from_value(exc),
        Err(e) => e,
    }
}

/// Load and compile a model file (`.erg`) or a 1973 card deck (by its `.deck` extension or
/// its first card).
#[pyfunction]
fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Model> {
    let text = std::fs::read_to_string(&path).map_err(|e| {
        pyo3::exceptions::PyOSError::new_err(format!("cannot read `{}`: {e}", path.display()))
    })?;
    let deck = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("deck"));
    Model::build(py, text, path.display().to_string(), deck)
}

/// Load and compile a model from its text; `name` is what messages call it.
#[pyfunction]
#[pyo3(signature = (source, name = "<string>".to_string()))]
fn loads(py: Python<'_>, source: String, name: String) -> PyResult<Model> {
    Model::build(py, source, name, false)
}

/// The cases of a sweep: every combination of the values, the first name varying slowest,
/// as `(number, [(name, value), ...])` (the order and numbering of `ergon sweep`).
#[pyfunction]
fn sweep_cases(py: Python<'_>, specs: Vec<(String, Vec<f64>)>) -> PyResult<Vec<CaseValues>> {
    let specs: Vec<ergon_sweep::ParamSpec> = specs
        .into_iter()
        .map(|(name, values)| ergon_sweep::ParamSpec { name, values })
        .collect();
    let cases =
        ergon_sweep::cases(&specs).map_err(|e| plain_model_error(py, e.to_string(), "<sweep>"))?;
    Ok(cases.into_iter().map(|c| (c.number, c.values)).collect())
}

/// The columns of `summary.csv` for these swept names and outputs.
#[pyfunction]
fn summary_columns<'py>(
    py: Python<'py>,
    swept: Vec<String>,
    outputs: Vec<String>,
) -> PyResult<Bound<'py, PyList>> {
    PyList::new(py, ergon_sweep::summary_header(&swept, &outputs))
}

#[pymodule]
fn _ergon(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(loads, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_cases, m)?)?;
    m.add_function(wrap_pyfunction!(summary_columns, m)?)?;
    m.add_function(wrap_pyfunction!(model::_rebuild, m)?)?;
    Ok(())
}
