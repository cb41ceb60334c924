//! `onlineq._core`: the private extension module. Thin glue only: every algorithm lives in
//! `onlineq-core`; this crate converts arguments, releases the GIL for whole runs, and maps errors.

use onlineq_core::world::Outcome;
use pyo3::prelude::*;

mod agent;
mod anatomy;
mod bench;
mod columns;
mod config;
mod continuing;
mod errors;
mod train;
mod world;

/// The private extension module of onlineq (use the public `onlineq` package instead).
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("N_ACTIONS", onlineq_core::world::N_ACTIONS)?;
    m.add("OUTCOMES", outcomes())?;
    m.add("TRIAL_LOG_COLUMNS", columns::trial_log())?;
    m.add("EVAL_LOG_COLUMNS", columns::eval_log())?;
    m.add("WINDOW_LOG_COLUMNS", columns::window_log())?;
    errors::register(m)?;
    m.add_class::<world::World>()?;
    m.add_class::<agent::Agent>()?;
    m.add_class::<continuing::ContinuingWorld>()?;
    m.add_function(wrap_pyfunction!(anatomy::anatomy, m)?)?;
    m.add_function(wrap_pyfunction!(anatomy::anatomy_kinds, m)?)?;
    m.add_function(wrap_pyfunction!(continuing::train_continuing, m)?)?;
    m.add_function(wrap_pyfunction!(continuing::evaluate_continuing, m)?)?;
    m.add_function(wrap_pyfunction!(world::generate_room, m)?)?;
    m.add_function(wrap_pyfunction!(world::default_world_config, m)?)?;
    m.add_function(wrap_pyfunction!(world::world_preset, m)?)?;
    m.add_function(wrap_pyfunction!(world::world_preset_names, m)?)?;
    m.add_function(wrap_pyfunction!(train::train, m)?)?;
    m.add_function(wrap_pyfunction!(train::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(train::trajectory, m)?)?;
    m.add_function(wrap_pyfunction!(bench::bench_world, m)?)?;
    m.add_function(wrap_pyfunction!(bench::bench_learner, m)?)?;
    m.add_function(wrap_pyfunction!(bench::bench_train, m)?)?;
    m.add_function(wrap_pyfunction!(config::learner_fields_json, m)?)?;
    m.add_function(wrap_pyfunction!(config::check_agent_config, m)?)?;
    m.add_function(wrap_pyfunction!(config::linear_schedule, m)?)?;
    m.add_function(wrap_pyfunction!(config::limits_json, m)?)?;
    m.add_function(wrap_pyfunction!(config::default_train_config_json, m)?)?;
    m.add_function(wrap_pyfunction!(errors::_panic, m)?)?;
    Ok(())
}

/// The trial outcomes as `(name, code)` pairs, named as the core serialises them (`"goal"`): the
/// one table `onlineq.Outcome` is built from.
fn outcomes() -> Vec<(String, u8)> {
    // The `match` makes a new outcome of the core a compile error here until it is listed.
    let all = [
        Outcome::Running,
        Outcome::Goal,
        Outcome::Crash,
        Outcome::Timeout,
    ];
    all.iter()
        .map(|&o| {
            match o {
                Outcome::Running | Outcome::Goal | Outcome::Crash | Outcome::Timeout => {}
            }
            let name = serde_json::to_value(o).expect("an outcome serialises");
            (name.as_str().expect("as its name").to_string(), o as u8)
        })
        .collect()
}
