//! `train`, `evaluate`, `trajectory`: whole runs, each one crossing of the boundary, GIL released.

use numpy::{PyArray1, PyArray2};
use onlineq_core::train::{self as t, TrainConfig};
use onlineq_core::world::WorldConfig;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::agent::Agent;
use crate::errors::{guard, parse_json};

/// Trains a robot (all trials in Rust, GIL released). `progress(done)` is called every `every`
/// trials with the GIL held; if it raises (e.g. KeyboardInterrupt), training stops and the error
/// propagates. Returns a dict of per-trial arrays plus `agent`, `diverged_at`, `completed`.
#[pyfunction]
#[pyo3(signature = (config_json, progress = None, every = 1000))]
pub fn train<'py>(
    py: Python<'py>,
    config_json: &str,
    progress: Option<Py<PyAny>>,
    every: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg: TrainConfig = parse_json("train config", config_json)?;
    let mut err: Option<PyErr> = None;
    let result = py.detach(|| {
        let mut cb = |done: u64| -> bool {
            let Some(f) = progress.as_ref() else {
                return true;
            };
            Python::attach(|py| {
                let r = py.check_signals().and_then(|_| f.call1(py, (done,)));
                match r {
                    Ok(_) => true,
                    Err(e) => {
                        err = Some(e);
                        false
                    }
                }
            })
        };
        guard(|| t::train(&cfg, &mut cb, every))
    });
    if let Some(e) = err {
        return Err(e);
    }
    let r = result?;
    let d = PyDict::new(py);
    d.set_item("payoff", PyArray1::from_vec(py, r.log.payoff))?;
    d.set_item("outcome", PyArray1::from_vec(py, r.log.outcome))?;
    d.set_item("steps", PyArray1::from_vec(py, r.log.steps))?;
    d.set_item("updates", PyArray1::from_vec(py, r.log.updates))?;
    d.set_item("temperature", PyArray1::from_vec(py, r.log.temperature))?;
    d.set_item("diverged_at", r.diverged_at)?;
    d.set_item("completed", r.completed)?;
    d.set_item("agent", Agent::wrap(r.agent))?;
    Ok(d)
}

/// Tests `agent` without learning on `rooms` rooms of the "test-rooms" stream of `seed`.
#[pyfunction]
#[pyo3(signature = (agent, world_json, rooms, seed = 0, temperature = 0.0))]
pub fn evaluate<'py>(
    py: Python<'py>,
    agent: PyRef<'_, Agent>,
    world_json: &str,
    rooms: u64,
    seed: u64,
    temperature: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg: WorldConfig = parse_json("world config", world_json)?;
    let net = agent.inner.net().clone();
    let log = py.detach(|| guard(|| t::evaluate(&net, &cfg, rooms, seed, temperature)))?;
    let d = PyDict::new(py);
    d.set_item("payoff", PyArray1::from_vec(py, log.payoff))?;
    d.set_item("outcome", PyArray1::from_vec(py, log.outcome))?;
    d.set_item("steps", PyArray1::from_vec(py, log.steps))?;
    Ok(d)
}

/// The path of `agent` in room `index` of the "test-rooms" stream: `(room_json, poses (n, 3),
/// outcome, payoff)`.
#[pyfunction]
#[pyo3(signature = (agent, world_json, seed = 0, index = 0, temperature = 0.0))]
pub fn trajectory<'py>(
    py: Python<'py>,
    agent: PyRef<'_, Agent>,
    world_json: &str,
    seed: u64,
    index: u64,
    temperature: f64,
) -> PyResult<(String, Bound<'py, PyArray2<f64>>, u8, f64)> {
    let cfg: WorldConfig = parse_json("world config", world_json)?;
    let net = agent.inner.net().clone();
    let (room, poses, tr) = guard(|| t::trajectory(&net, &cfg, seed, index, temperature))?;
    let rows: Vec<Vec<f64>> = poses.iter().map(|p| vec![p.x, p.y, p.heading]).collect();
    let arr = PyArray2::from_vec2(py, &rows).expect("rows have equal length");
    let room_json = serde_json::to_string(&room).expect("room serialises");
    Ok((room_json, arr, tr.outcome as u8, tr.payoff))
}
