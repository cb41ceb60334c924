//! The column logs as dicts of NumPy arrays, built from the core's one list of each log's columns
//! (`onlineq_core::columns`), and their `(name, dtype)` schemas for Python.

use std::ops::Range;

use numpy::PyArray1;
use onlineq_core::columns::{schema, Column};
use onlineq_core::train::{EvalLog, TrialLog};
use onlineq_core::train_continuing::WindowLog;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The values `range` of `column` as a NumPy array of the column's dtype.
fn array<'py>(py: Python<'py>, column: Column<'_>, range: Range<usize>) -> Bound<'py, PyAny> {
    match column {
        Column::F64(v) => PyArray1::from_slice(py, &v[range]).into_any(),
        Column::U8(v) => PyArray1::from_slice(py, &v[range]).into_any(),
        Column::U32(v) => PyArray1::from_slice(py, &v[range]).into_any(),
        Column::U64(v) => PyArray1::from_slice(py, &v[range]).into_any(),
    }
}

/// Sets `d[name]` to rows `range` of every column of `columns`.
pub fn put_rows(
    d: &Bound<'_, PyDict>,
    columns: &[(&'static str, Column<'_>)],
    range: Range<usize>,
) -> PyResult<()> {
    for &(name, c) in columns {
        d.set_item(name, array(d.py(), c, range.clone()))?;
    }
    Ok(())
}

/// Sets `d[name]` to every row of every column of `columns`.
pub fn put_all(d: &Bound<'_, PyDict>, columns: &[(&'static str, Column<'_>)]) -> PyResult<()> {
    let n = columns.first().map_or(0, |(_, c)| c.len());
    put_rows(d, columns, 0..n)
}

/// `(name, dtype)` of the per-trial log of a training run.
pub fn trial_log() -> Vec<(&'static str, &'static str)> {
    schema(&TrialLog::default().columns())
}

/// `(name, dtype)` of the log of an evaluation.
pub fn eval_log() -> Vec<(&'static str, &'static str)> {
    schema(&EvalLog::default().columns())
}

/// `(name, dtype)` of the per-window log of a continuing run.
pub fn window_log() -> Vec<(&'static str, &'static str)> {
    schema(&WindowLog::default().columns())
}
