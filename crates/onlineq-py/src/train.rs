//! `train`, `evaluate`, `trajectory`: whole runs, each one crossing of the boundary, GIL released.

use std::ops::Range;

use numpy::{PyArray1, PyArray2};
use onlineq_core::learn::Policy;
use onlineq_core::train::{self as t, TrainConfig, TrialLog};
use onlineq_core::world::WorldConfig;
use onlineq_core::Error;
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::agent::Agent;
use crate::errors::{guard, parse_json, to_py};

/// Trials between two checks for signals (Ctrl-C) during a run, at most.
const SIGNAL_EVERY: u64 = 100;

/// Why a run stopped before its last trial, as `train` reports it (`stopped_by`).
enum Stop {
    /// The callback returned a false value.
    Callback,
    /// Ctrl-C (a `KeyboardInterrupt`, from the signal check or raised by the callback).
    Interrupt,
    /// Any other exception of the callback or a signal handler: re-raised.
    Error(PyErr),
}

impl Stop {
    fn of(py: Python<'_>, e: PyErr) -> Stop {
        if e.is_instance_of::<PyKeyboardInterrupt>(py) {
            Stop::Interrupt
        } else {
            Stop::Error(e)
        }
    }
}

/// The trial interval of the run's signal checks: the largest divisor of `every` up to
/// `SIGNAL_EVERY`, so that the callback's batches still end at multiples of `every`.
fn check_interval(every: u64) -> u64 {
    (1..=SIGNAL_EVERY.min(every))
        .rev()
        .find(|d| every % d == 0)
        .unwrap_or(1)
}

/// Trials `range` of `log` as the dict the callback receives; `log[0]` is trial `first` of the
/// run (0, or where a continued run starts).
fn batch<'py>(
    py: Python<'py>,
    log: &TrialLog,
    range: Range<usize>,
    first: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("start", first + range.start as u64)?;
    crate::columns::put_rows(&d, &log.columns(), range)?;
    Ok(d)
}

/// Hands trials `range` to `callback`; `Ok(false)` if it returned a false value (not None).
fn deliver(
    py: Python<'_>,
    callback: &Py<PyAny>,
    log: &TrialLog,
    range: Range<usize>,
    first: u64,
) -> PyResult<bool> {
    let r = callback.call1(py, (batch(py, log, range, first)?,))?;
    let r = r.bind(py);
    Ok(r.is_none() || r.is_truthy()?)
}

/// Trains a robot (all trials in Rust, GIL released). Between batches of trials the GIL is taken
/// to check for signals (at least every 100 trials) and, every `every` trials, to call
/// `callback(batch)` with the new trials (a dict: `start` and the arrays of the log); the last
/// batch, with the trials not yet delivered, comes when the run ends. A false return value (not
/// None) stops the run (`stopped_by = "callback"`); Ctrl-C, or a `KeyboardInterrupt` raised by
/// the callback, stops it too (`"interrupt"`): either way the partial result is returned, with
/// `completed = False`. Any other exception of the callback stops the run and propagates.
/// Returns a dict of per-trial arrays plus `agent`, `diverged_at`, `completed`, `stopped_by`.
///
/// With `agent` (a learner at a trial boundary, e.g. a stopped run's) the run continues from it:
/// trials `start..end` (`end` defaults to the config's `trials`) of the run, as the core's
/// `train_from`; the arrays hold those trials, the batches' `start` counts from trial 0, and the
/// agent passed is not changed (the run continues from a copy).
#[pyfunction]
#[pyo3(signature = (config_json, callback = None, every = 1000, agent = None, start = 0, end = None))]
pub fn train<'py>(
    py: Python<'py>,
    config_json: &str,
    callback: Option<Py<PyAny>>,
    every: u64,
    agent: Option<PyRef<'_, Agent>>,
    start: u64,
    end: Option<u64>,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg: TrainConfig = parse_json("train config", config_json)?;
    if every == 0 {
        return Err(to_py(Error::argument("every", 0, "must be >= 1")));
    }
    if agent.is_none() && (start != 0 || end.is_some()) {
        return Err(to_py(Error::argument(
            "start, end",
            format!("{start}, {end:?}"),
            "apply with agent= (a run continued from its agent)",
        )));
    }
    let learner = agent.map(|a| a.inner.clone());
    let end = end.unwrap_or(cfg.trials);
    // NumPy's API is loaded now, not first inside a run, where a pending Ctrl-C would fail it.
    PyArray1::<f64>::zeros(py, 0, false);
    let total = end;
    let mut stop: Option<Stop> = None;
    let mut delivered = 0usize;
    let result = py.detach(|| {
        let mut on_batch = |log: &TrialLog, new: Range<usize>| -> bool {
            Python::attach(|py| {
                if let Err(e) = py.check_signals() {
                    stop = Some(Stop::of(py, e));
                    return false;
                }
                let done = start + new.end as u64;
                let due = done % every == 0 || done == total;
                let Some(f) = callback.as_ref().filter(|_| due) else {
                    return true;
                };
                let answer = deliver(py, f, log, delivered..new.end, start);
                delivered = new.end;
                match answer {
                    Ok(true) => true,
                    Ok(false) => {
                        stop = Some(Stop::Callback);
                        false
                    }
                    Err(e) => {
                        stop = Some(Stop::of(py, e));
                        false
                    }
                }
            })
        };
        let interval = check_interval(every);
        guard(|| match learner {
            None => t::train(&cfg, &mut on_batch, interval),
            Some(a) => t::train_from(&cfg, a, start..end, &mut on_batch, interval),
        })
    });
    if let Some(Stop::Error(e)) = stop.take_if(|s| matches!(s, Stop::Error(_))) {
        return Err(e);
    }
    let r = result?;
    if let Some(f) = callback.as_ref().filter(|_| delivered < r.log.len()) {
        // the rest (after a divergence or an interrupt): the batches cover the whole log
        if let Err(e) = deliver(py, f, &r.log, delivered..r.log.len(), start) {
            match Stop::of(py, e) {
                Stop::Error(e) => return Err(e),
                s => stop = stop.or(Some(s)),
            }
        }
    }
    let stopped_by = match stop {
        Some(Stop::Callback) => Some("callback"),
        Some(Stop::Interrupt) => Some("interrupt"),
        _ => None,
    };
    let d = PyDict::new(py);
    crate::columns::put_all(&d, &r.log.columns())?;
    d.set_item("diverged_at", r.diverged_at)?;
    d.set_item("completed", r.completed)?;
    d.set_item("stopped_by", stopped_by.filter(|_| !r.completed))?;
    d.set_item("agent", Agent::wrap_seeded(r.agent, cfg.seed))?;
    Ok(d)
}

/// The policy of an evaluation: `temperature` (Boltzmann) or `epsilon` (ε-greedy), at most one;
/// neither is greedy (T = 0).
fn eval_policy(temperature: Option<f64>, epsilon: Option<f64>) -> PyResult<Policy> {
    match Policy::from_parts(temperature, epsilon).map_err(to_py)? {
        Policy::Unknown => Ok(Policy::Boltzmann(0.0)),
        p => Ok(p),
    }
}

/// Tests `agent` without learning on `rooms` rooms of the "test-rooms" stream of `seed`, greedy
/// or at `temperature` or `epsilon` (at most one).
#[pyfunction]
#[pyo3(signature = (agent, world_json, rooms, seed = 0, temperature = None, epsilon = None))]
pub fn evaluate<'py>(
    py: Python<'py>,
    agent: PyRef<'_, Agent>,
    world_json: &str,
    rooms: u64,
    seed: u64,
    temperature: Option<f64>,
    epsilon: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg: WorldConfig = parse_json("world config", world_json)?;
    let policy = eval_policy(temperature, epsilon)?;
    let net = agent.inner.net().clone();
    let log = py.detach(|| guard(|| t::evaluate(&net, &cfg, rooms, seed, policy)))?;
    let d = PyDict::new(py);
    crate::columns::put_all(&d, &log.columns())?;
    Ok(d)
}

/// The path of `agent` in room `index` of the "test-rooms" stream, greedy or at `temperature` or
/// `epsilon` (at most one): `(room_json, poses (n, 3), outcome, payoff)`.
#[pyfunction]
#[pyo3(signature = (agent, world_json, seed = 0, index = 0, temperature = None, epsilon = None))]
#[allow(clippy::too_many_arguments)]
pub fn trajectory<'py>(
    py: Python<'py>,
    agent: PyRef<'_, Agent>,
    world_json: &str,
    seed: u64,
    index: u64,
    temperature: Option<f64>,
    epsilon: Option<f64>,
) -> PyResult<(String, Bound<'py, PyArray2<f64>>, u8, f64)> {
    let cfg: WorldConfig = parse_json("world config", world_json)?;
    let policy = eval_policy(temperature, epsilon)?;
    let net = agent.inner.net().clone();
    let (room, poses, tr) = guard(|| t::trajectory(&net, &cfg, seed, index, policy))?;
    let rows: Vec<Vec<f64>> = poses.iter().map(|p| vec![p.x, p.y, p.heading]).collect();
    let arr = PyArray2::from_vec2(py, &rows).expect("rows have equal length");
    let room_json = serde_json::to_string(&room).expect("room serialises");
    Ok((room_json, arr, tr.outcome as u8, tr.payoff))
}
