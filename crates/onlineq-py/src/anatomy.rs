//! `anatomy`: a frozen robot's crashes and time-outs classified, one crossing, GIL released.

use numpy::PyArray1;
use onlineq_core::anatomy::{self as an, AnatomyConfig, Rooms};
use onlineq_core::world::{Room, WorldConfig};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::agent::Agent;
use crate::errors::{guard, parse_json};

/// Tests `agent` without learning on `rooms` rooms of the "test-rooms" stream of `seed` (or on
/// the rooms of `room_list_json`, a JSON list, when given) and classifies every trial. Returns a
/// dict of per-room arrays.
#[pyfunction]
#[pyo3(signature = (agent, world_json, rooms, room_list_json = None, seed = 0, temperature = 0.0, config_json = "{}"))]
#[allow(clippy::too_many_arguments)]
pub fn anatomy<'py>(
    py: Python<'py>,
    agent: PyRef<'_, Agent>,
    world_json: &str,
    rooms: u64,
    room_list_json: Option<&str>,
    seed: u64,
    temperature: f64,
    config_json: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg: WorldConfig = parse_json("world config", world_json)?;
    let acfg: AnatomyConfig = parse_json("anatomy config", config_json)?;
    let source = match room_list_json {
        Some(text) => Rooms::List(parse_json::<Vec<Room>>("rooms", text)?),
        None => Rooms::Stream(rooms),
    };
    let net = agent.inner.net().clone();
    let log = py.detach(|| guard(|| an::anatomy(&net, &cfg, &source, seed, temperature, &acfg)))?;
    let d = PyDict::new(py);
    d.set_item("outcome", PyArray1::from_vec(py, log.outcome))?;
    d.set_item("steps", PyArray1::from_vec(py, log.steps))?;
    d.set_item("payoff", PyArray1::from_vec(py, log.payoff))?;
    d.set_item("kind", PyArray1::from_vec(py, log.kind))?;
    d.set_item("wall", PyArray1::from_vec(py, log.wall))?;
    d.set_item("early", PyArray1::from_vec(py, log.early))?;
    d.set_item("bearing", PyArray1::from_vec(py, log.bearing))?;
    d.set_item("seen_by", PyArray1::from_vec(py, log.seen_by))?;
    d.set_item("loop_period", PyArray1::from_vec(py, log.loop_period))?;
    Ok(d)
}

/// The kind names, by code.
#[pyfunction]
pub fn anatomy_kinds() -> Vec<&'static str> {
    an::KIND_NAMES.to_vec()
}
