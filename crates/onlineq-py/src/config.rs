//! The learner's field table, its checks, the linear schedule and the core's limits, for the
//! Python package to build its models from (`onlineq.config`): stated once, in the core.

use onlineq_core::learn::config::{agent_fields_json, AgentConfig, MAX_PARAMS};
use onlineq_core::train::{self as t, MAX_TEMPERATURE, MAX_TRIALS};
use onlineq_core::world::config as wc;
use onlineq_core::world::presets::CIRCLE_ROOM_SCALE;
use onlineq_core::world::N_ACTIONS;
use pyo3::prelude::*;
use serde_json::json;

use crate::errors::{guard, parse_json};

/// Every field of the learner's config (the core's `AGENT_FIELDS`) as a JSON array of objects:
/// `name`, `type` (`choice`, `float`, `int`, `bool`), `default`, `choices`, `min`,
/// `min_inclusive`, `max`, `max_inclusive`, `train` (a `TrainConfig` field too), `help`.
#[pyfunction]
pub fn learner_fields_json() -> String {
    agent_fields_json().to_string()
}

/// Checks a learner's config (JSON of the core's `AgentConfig`): every field's range and the
/// cross-field rules; `ValueError` naming the field (`agent.momentum`) otherwise.
#[pyfunction]
pub fn check_agent_config(config_json: &str) -> PyResult<()> {
    let cfg: AgentConfig = parse_json("agent config", config_json)?;
    guard(|| cfg.validate())
}

/// `start` moving linearly to `end` over `trials` trials, then `end`: the core's one linear
/// schedule (§5.2).
#[pyfunction]
pub fn linear_schedule(start: f64, end: f64, trials: u64, trial: u64) -> f64 {
    t::linear(start, end, trials, trial)
}

/// The core's limits and constants as a JSON object (`MAX_TRIALS`, `MAX_TEMPERATURE`,
/// `MAX_PARAMS`, the world's `MAX_*`, `CIRCLE_ROOM_SCALE`, `N_ACTIONS`).
#[pyfunction]
pub fn limits_json() -> String {
    json!({
        "MAX_OBSTACLES": wc::MAX_OBSTACLES,
        "MAX_SEPARATE_OBSTACLES": wc::MAX_SEPARATE_OBSTACLES,
        "MAX_POLYGON_POINTS": wc::MAX_POLYGON_POINTS,
        "MAX_STEPS": wc::MAX_STEPS,
        "MAX_PLACEMENT_TRIES": wc::MAX_PLACEMENT_TRIES,
        "MAX_ROOM_TRIES": wc::MAX_ROOM_TRIES,
        "MAX_ROOM_DRAWS": wc::MAX_ROOM_DRAWS,
        "MAX_ROOM_SIZE": wc::MAX_ROOM_SIZE,
        "MIN_POLYGON_RADIUS": wc::MIN_POLYGON_RADIUS,
        "MAX_PARAMS": MAX_PARAMS,
        "MAX_TRIALS": MAX_TRIALS,
        "MAX_TEMPERATURE": MAX_TEMPERATURE,
        "CIRCLE_ROOM_SCALE": CIRCLE_ROOM_SCALE,
        "N_ACTIONS": N_ACTIONS,
    })
    .to_string()
}

/// The core's default training run (`TrainConfig::default()`) as JSON: the defaults of the run's
/// own fields (`trials`, `t_start`, ...) that `onlineq.TrainConfig` takes.
#[pyfunction]
pub fn default_train_config_json() -> String {
    serde_json::to_string(&t::TrainConfig::default()).expect("a config serialises")
}
