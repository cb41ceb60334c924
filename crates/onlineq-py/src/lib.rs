//! `onlineq._core`: the private extension module. Thin glue only: every algorithm lives in
//! `onlineq-core`; this crate converts arguments, releases the GIL for whole runs, and maps errors.

use pyo3::prelude::*;

mod agent;
mod anatomy;
mod bench;
mod continuing;
mod errors;
mod train;
mod world;

/// The private extension module of onlineq (use the public `onlineq` package instead).
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("N_ACTIONS", onlineq_core::world::N_ACTIONS)?;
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
    m.add_function(wrap_pyfunction!(errors::_panic, m)?)?;
    Ok(())
}
