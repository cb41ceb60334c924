//! Timed workloads for `onlineq bench`, run with the GIL released.

use onlineq_core::bench;
use onlineq_core::learn::AgentConfig;
use onlineq_core::train::TrainConfig;
use onlineq_core::world::WorldConfig;
use pyo3::prelude::*;

use crate::errors::{guard, parse_json};

/// `(elapsed_ns, steps)` of `steps` world steps with sensing and coding.
#[pyfunction]
#[pyo3(signature = (world_json, steps, seed = 0))]
pub fn bench_world(
    py: Python<'_>,
    world_json: &str,
    steps: u64,
    seed: u64,
) -> PyResult<(u64, u64)> {
    let cfg: WorldConfig = parse_json("world config", world_json)?;
    py.detach(|| guard(|| bench::world_steps(&cfg, steps, seed)))
}

/// `(elapsed_ns, updates)` of `steps` learner transitions on random inputs.
#[pyfunction]
#[pyo3(signature = (agent_json, steps, trial_len = 50, seed = 0))]
pub fn bench_learner(
    py: Python<'_>,
    agent_json: &str,
    steps: u64,
    trial_len: u64,
    seed: u64,
) -> PyResult<(u64, u64)> {
    let cfg: AgentConfig = parse_json("agent config", agent_json)?;
    py.detach(|| guard(|| bench::learner_steps(&cfg, steps, trial_len, seed)))
}

/// `(train_ns, world_ns, trials, steps, updates)` of a whole `train` run and of its world part
/// replayed alone (`onlineq_core::bench::train_steps`).
#[pyfunction]
pub fn bench_train(py: Python<'_>, train_json: &str) -> PyResult<(u64, u64, u64, u64, u64)> {
    let cfg: TrainConfig = parse_json("train config", train_json)?;
    py.detach(|| {
        guard(|| {
            let t = bench::train_steps(&cfg)?;
            Ok((t.train_ns, t.world_ns, t.trials, t.steps, t.updates))
        })
    })
}
