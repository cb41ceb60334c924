//! The continuing world of §7: `ContinuingWorld` one step at a time (for Gymnasium), and
//! `train_continuing` / `evaluate_continuing`, whole runs in one crossing with the GIL released.

use numpy::PyArray1;
use onlineq_core::continuing::{self as c, ContinuingRun, WindowLog};
use onlineq_core::train::TrainConfig;
use onlineq_core::world::continuing::ContinuingState;
use onlineq_core::world::{self as w, ContinuingConfig, WorldConfig};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::{Deserialize, Serialize};

use crate::agent::Agent;
use crate::errors::{guard, parse_json};
use crate::world::{action_index, observe_into};

/// The continuing world of `seed`, stepped from Python. Configs cross as JSON text.
#[pyclass(module = "onlineq._core")]
pub struct ContinuingWorld {
    inner: w::ContinuingWorld,
    seed: u64,
    raw: Vec<f64>,
    coded: Vec<f64>,
}

#[derive(Serialize, Deserialize)]
struct State {
    world: WorldConfig,
    continuing: ContinuingConfig,
    seed: u64,
    state: ContinuingState,
}

impl ContinuingWorld {
    fn wrap(inner: w::ContinuingWorld, seed: u64) -> Self {
        let cfg = inner.world().config();
        let (nr, ni) = (cfg.n_raw(), cfg.n_inputs());
        ContinuingWorld {
            inner,
            seed,
            raw: vec![0.0; nr],
            coded: vec![0.0; ni],
        }
    }
}

#[pymethods]
impl ContinuingWorld {
    /// `ContinuingWorld(world_json, continuing_json="{}", seed=0)`: validates, enters room 0.
    #[new]
    #[pyo3(signature = (world_json, continuing_json = "{}", seed = 0))]
    fn new(world_json: &str, continuing_json: &str, seed: u64) -> PyResult<Self> {
        let world: WorldConfig = parse_json("world config", world_json)?;
        let cont: ContinuingConfig = parse_json("continuing config", continuing_json)?;
        guard(|| w::ContinuingWorld::new(world, cont, seed)).map(|i| Self::wrap(i, seed))
    }

    /// With `seed`: the continuing world of that seed from its room 0; without: the next room.
    #[pyo3(signature = (seed = None))]
    fn reset(&mut self, seed: Option<u64>) -> PyResult<()> {
        match seed {
            Some(s) => {
                let world = self.inner.world().config().clone();
                let cont = self.inner.config().clone();
                self.inner = guard(|| w::ContinuingWorld::new(world, cont, s))?;
                self.seed = s;
                Ok(())
            }
            None => guard(|| self.inner.next_room()),
        }
    }

    /// One action (0..6): `(event, payoff, new_room)` with event 0 none, 1 goal, 2 crash,
    /// 3 time-out.
    fn step(&mut self, action: i64) -> PyResult<(u8, f64, bool)> {
        let a = action_index(action)?;
        let s = guard(|| self.inner.step(a))?;
        Ok((s.event as u8, s.payoff, s.new_room))
    }

    /// The coded inputs, as a new float64 array.
    fn observe<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.observe(&mut self.coded);
        PyArray1::from_slice(py, &self.coded)
    }

    /// The raw sensor values: ranges, goal distance, goal angle.
    fn sense<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.world().sense(&mut self.raw);
        PyArray1::from_slice(py, &self.raw)
    }

    /// Writes the coded inputs into a preallocated float64 array (no allocation).
    fn observe_into(&mut self, out: &Bound<'_, PyArray1<f64>>) -> PyResult<()> {
        observe_into(self.inner.world(), out)
    }

    /// The robot's pose `(x, y, heading)`.
    #[getter]
    fn pose(&self) -> (f64, f64, f64) {
        let p = self.inner.world().pose();
        (p.x, p.y, p.heading)
    }

    /// Steps since the last event (goal, crash, time-out) or room change.
    #[getter]
    fn steps(&self) -> u32 {
        self.inner.world().steps()
    }

    /// Index of the current room in the stream "continuing-rooms".
    #[getter]
    fn room_index(&self) -> u64 {
        self.inner.room_index()
    }

    /// Goals reached in the current room.
    #[getter]
    fn goals_in_room(&self) -> u32 {
        self.inner.goals_in_room()
    }

    /// The seed of the stream.
    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }

    /// The current room as JSON (its `start` and `goal` are the current ones).
    fn room_json(&self) -> String {
        serde_json::to_string(self.inner.world().room()).expect("room serialises")
    }

    /// The world config as JSON.
    fn config_json(&self) -> String {
        serde_json::to_string(self.inner.world().config()).expect("config serialises")
    }

    /// The continuing rules as JSON.
    fn continuing_json(&self) -> String {
        serde_json::to_string(self.inner.config()).expect("config serialises")
    }

    /// Everything needed to rebuild this world exactly (for pickling).
    fn state_json(&self) -> String {
        let s = State {
            world: self.inner.world().config().clone(),
            continuing: self.inner.config().clone(),
            seed: self.seed,
            state: self.inner.state(),
        };
        serde_json::to_string(&s).expect("state serialises")
    }

    /// Rebuilds a world from `state_json()`.
    #[staticmethod]
    fn from_state_json(text: &str) -> PyResult<Self> {
        let s: State = parse_json("continuing world state", text)?;
        let seed = s.seed;
        guard(|| w::ContinuingWorld::from_state(s.world, s.continuing, seed, s.state))
            .map(|i| Self::wrap(i, seed))
    }
}

/// The window counts of a continuing run as a dict of arrays.
fn window_dict<'py>(py: Python<'py>, log: WindowLog) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    crate::columns::put_all(&d, &log.columns())?;
    Ok(d)
}

/// Trains an on-line learner in the continuing world (all steps in Rust, GIL released).
/// `progress(done)` is called every `every` steps with the GIL held; if it raises, the run stops
/// and the error propagates. Returns the window arrays plus `agent`, `diverged_at`, `completed`.
#[pyfunction]
#[pyo3(signature = (train_json, run_json, progress = None, every = 100_000))]
pub fn train_continuing<'py>(
    py: Python<'py>,
    train_json: &str,
    run_json: &str,
    progress: Option<Py<PyAny>>,
    every: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg: TrainConfig = parse_json("train config", train_json)?;
    let run: ContinuingRun = parse_json("continuing run", run_json)?;
    let mut err: Option<PyErr> = None;
    let result = py.detach(|| {
        let mut cb = |done: u64| -> bool {
            let Some(f) = progress.as_ref() else {
                return true;
            };
            Python::attach(
                |py| match py.check_signals().and_then(|_| f.call1(py, (done,))) {
                    Ok(_) => true,
                    Err(e) => {
                        err = Some(e);
                        false
                    }
                },
            )
        };
        guard(|| c::train(&cfg, &run, &mut cb, every))
    });
    if let Some(e) = err {
        return Err(e);
    }
    let r = result?;
    let d = window_dict(py, r.log)?;
    d.set_item("diverged_at", r.diverged_at)?;
    d.set_item("completed", r.completed)?;
    d.set_item("agent", Agent::wrap(r.agent))?;
    Ok(d)
}

/// Runs `agent` frozen (no learning) in the continuing world of `seed`.
#[pyfunction]
#[pyo3(signature = (agent, world_json, run_json, seed = 0, temperature = 0.0))]
pub fn evaluate_continuing<'py>(
    py: Python<'py>,
    agent: PyRef<'_, Agent>,
    world_json: &str,
    run_json: &str,
    seed: u64,
    temperature: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg: WorldConfig = parse_json("world config", world_json)?;
    let run: ContinuingRun = parse_json("continuing run", run_json)?;
    let net = agent.inner.net().clone();
    let log = py.detach(|| guard(|| c::evaluate(&net, &cfg, &run, seed, temperature)))?;
    window_dict(py, log)
}
