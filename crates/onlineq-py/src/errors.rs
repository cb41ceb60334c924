//! One place that maps core errors to Python exceptions, and turns panics into exceptions.

use onlineq_core::Error;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

create_exception!(
    _core,
    GenerationError,
    PyValueError,
    "The room generator could not place the robot and the goal."
);
create_exception!(
    _core,
    InternalError,
    PyRuntimeError,
    "A bug in onlineq's Rust core (a panic), surfaced as an exception."
);

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("GenerationError", m.py().get_type::<GenerationError>())?;
    m.add("InternalError", m.py().get_type::<InternalError>())?;
    Ok(())
}

/// Core error -> Python exception: config and argument errors are `ValueError`, calls in the wrong
/// state are `RuntimeError`.
pub fn to_py(e: Error) -> PyErr {
    let msg = e.to_string();
    match e {
        Error::Config { .. } | Error::Argument { .. } => PyValueError::new_err(msg),
        Error::Generation(_) => GenerationError::new_err(msg),
        Error::State(_) => PyRuntimeError::new_err(msg),
    }
}

/// Runs `f`, turning a Rust panic into `InternalError` instead of unwinding into Python.
pub fn guard<T>(f: impl FnOnce() -> Result<T, Error>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r.map_err(to_py),
        Err(p) => {
            let what = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            Err(InternalError::new_err(format!("Rust panic: {what}")))
        }
    }
}

/// Parses JSON config text, naming the config in the error.
pub fn parse_json<T: serde::de::DeserializeOwned>(what: &str, text: &str) -> PyResult<T> {
    serde_json::from_str(text).map_err(|e| PyValueError::new_err(format!("invalid {what}: {e}")))
}

/// Test hook: panics inside Rust, to prove a panic surfaces as a Python exception.
#[pyfunction]
pub fn _panic(message: &str) -> PyResult<()> {
    guard(|| -> Result<(), Error> { panic!("{message}") })
}
