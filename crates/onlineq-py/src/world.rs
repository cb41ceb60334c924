//! `World`: the robot world of §5 driven one step at a time (for Gymnasium and tests).

use numpy::{PyArray1, PyArrayMethods};
use onlineq_core::world::{self as w, Outcome, Pose, Room, RoomSequence, WorldConfig};
use onlineq_core::Error;
use pyo3::prelude::*;
use serde::{Deserialize, Serialize};

use crate::errors::{guard, parse_json, to_py};

/// The robot world with its own seeded room sequence. Rooms and configs cross as JSON text.
#[pyclass(module = "onlineq._core")]
pub struct World {
    world: w::World,
    seq: RoomSequence,
    stream: String,
    raw: Vec<f64>,
    coded: Vec<f64>,
}

#[derive(Serialize, Deserialize)]
struct State {
    config: WorldConfig,
    seq: RoomSequence,
    stream: String,
    room: Room,
    pose: Pose,
    steps: u32,
    outcome: Outcome,
}

#[pymethods]
impl World {
    /// `World(config_json, seed=0, stream="rooms")`: validates the config and draws room 0.
    #[new]
    #[pyo3(signature = (config_json, seed = 0, stream = "rooms"))]
    fn new(config_json: &str, seed: u64, stream: &str) -> PyResult<Self> {
        let cfg: WorldConfig = parse_json("world config", config_json)?;
        guard(|| {
            cfg.validate()?;
            let mut seq = RoomSequence::with_stream(seed, stream);
            let room = seq.next(&cfg)?;
            let (nr, ni) = (cfg.n_raw(), cfg.n_inputs());
            Ok(World {
                world: w::World::new(cfg, room)?,
                seq,
                stream: stream.to_string(),
                raw: vec![0.0; nr],
                coded: vec![0.0; ni],
            })
        })
    }

    /// Draws the next room of the sequence (restarting the sequence at `seed` if given).
    #[pyo3(signature = (seed = None))]
    fn reset(&mut self, seed: Option<u64>) -> PyResult<()> {
        let cfg = self.world.config().clone();
        let mut seq = match seed {
            Some(s) => RoomSequence::with_stream(s, &self.stream),
            None => self.seq.clone(),
        };
        let room = guard(|| seq.next(&cfg))?;
        self.seq = seq;
        self.world.reset(room);
        Ok(())
    }

    /// Replaces the current room by an explicit one (JSON), after validating it.
    fn set_room(&mut self, room_json: &str) -> PyResult<()> {
        let room: Room = parse_json("room", room_json)?;
        guard(|| room.validate(self.world.config()))?;
        self.world.reset(room);
        Ok(())
    }

    /// Places the robot (for tests and scripted rollouts).
    fn set_pose(&mut self, x: f64, y: f64, heading: f64) -> PyResult<()> {
        if !(x.is_finite() && y.is_finite() && heading.is_finite()) {
            return Err(to_py(Error::argument(
                "pose",
                format!("({x}, {y}, {heading})"),
                "must be finite",
            )));
        }
        self.world.set_pose(Pose { x, y, heading });
        Ok(())
    }

    /// One action (0..N_ACTIONS): returns `(outcome, payoff)` with outcome 0 running, 1 goal, 2 crash,
    /// 3 timeout.
    fn step(&mut self, action: i64) -> PyResult<(u8, f64)> {
        let a = action_index(action)?;
        let r = guard(|| self.world.step(a))?;
        Ok((r.outcome as u8, r.payoff))
    }

    /// The coded inputs (26 by default), as a new float64 array.
    fn observe<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.world.observe(&mut self.coded);
        PyArray1::from_slice(py, &self.coded)
    }

    /// The raw sensor values: ranges, goal distance, goal angle.
    fn sense<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.world.sense(&mut self.raw);
        PyArray1::from_slice(py, &self.raw)
    }

    /// Writes the coded inputs into a preallocated float64 array (no allocation).
    fn observe_into(&mut self, out: &Bound<'_, PyArray1<f64>>) -> PyResult<()> {
        observe_into(&self.world, out)
    }

    /// The robot's pose `(x, y, heading)`.
    #[getter]
    fn pose(&self) -> (f64, f64, f64) {
        let p = self.world.pose();
        (p.x, p.y, p.heading)
    }

    /// Steps taken in this trial.
    #[getter]
    fn steps(&self) -> u32 {
        self.world.steps()
    }

    /// Outcome code of the trial so far (0 running, 1 goal, 2 crash, 3 timeout).
    #[getter]
    fn outcome(&self) -> u8 {
        self.world.outcome() as u8
    }

    /// Index of the current room in the sequence (None for an explicit room).
    #[getter]
    fn room_index(&self) -> u64 {
        self.seq.next_index().saturating_sub(1)
    }

    /// The current room as JSON.
    fn room_json(&self) -> String {
        serde_json::to_string(self.world.room()).expect("room serialises")
    }

    /// The config as JSON.
    fn config_json(&self) -> String {
        serde_json::to_string(self.world.config()).expect("config serialises")
    }

    /// Everything needed to rebuild this world exactly (for pickling).
    fn state_json(&self) -> String {
        let s = State {
            config: self.world.config().clone(),
            seq: self.seq.clone(),
            stream: self.stream.clone(),
            room: self.world.room().clone(),
            pose: self.world.pose(),
            steps: self.world.steps(),
            outcome: self.world.outcome(),
        };
        serde_json::to_string(&s).expect("state serialises")
    }

    /// Rebuilds a world from `state_json()`.
    #[staticmethod]
    fn from_state_json(text: &str) -> PyResult<Self> {
        let s: State = parse_json("world state", text)?;
        guard(|| {
            let (nr, ni) = (s.config.n_raw(), s.config.n_inputs());
            let mut world = w::World::new(s.config, s.room)?;
            world.restore(s.pose, s.steps, s.outcome);
            Ok(World {
                world,
                seq: s.seq,
                stream: s.stream,
                raw: vec![0.0; nr],
                coded: vec![0.0; ni],
            })
        })
    }
}

/// An action from Python as an index, or a `ValueError` naming it.
pub fn action_index(action: i64) -> PyResult<usize> {
    usize::try_from(action).map_err(|_| {
        to_py(Error::argument(
            "action",
            action,
            &format!("must be an integer in 0..{}", w::N_ACTIONS),
        ))
    })
}

/// Writes `world`'s coded inputs into a preallocated float64 array of `n_inputs()` entries.
pub fn observe_into(world: &w::World, out: &Bound<'_, PyArray1<f64>>) -> PyResult<()> {
    let mut rw = out.readwrite();
    let s = rw.as_slice_mut()?;
    let n = world.config().n_inputs();
    if s.len() != n {
        return Err(to_py(Error::argument(
            "out",
            s.len(),
            &format!("must have length {n}"),
        )));
    }
    world.observe(s);
    Ok(())
}

/// Room `index` of the sequence `stream` of `seed`, as JSON.
#[pyfunction]
#[pyo3(signature = (config_json, seed, index = 0, stream = "rooms"))]
pub fn generate_room(config_json: &str, seed: u64, index: u64, stream: &str) -> PyResult<String> {
    let cfg: WorldConfig = parse_json("world config", config_json)?;
    let room = guard(|| {
        cfg.validate()?;
        RoomSequence::with_stream(seed, stream).room(&cfg, index)
    })?;
    Ok(serde_json::to_string(&room).expect("room serialises"))
}

/// The core's default world config as JSON (to check the Python defaults against).
#[pyfunction]
pub fn default_world_config() -> String {
    serde_json::to_string(&WorldConfig::default()).expect("config serialises")
}

/// The named world `name` (`"paper"`, `"v0.1"`, `"circle"`, `"circle-v0.1"`) as JSON.
#[pyfunction]
pub fn world_preset(name: &str) -> PyResult<String> {
    let cfg = guard(|| WorldConfig::preset(name))?;
    Ok(serde_json::to_string(&cfg).expect("config serialises"))
}

/// The names `world_preset` knows, the default first.
#[pyfunction]
pub fn world_preset_names() -> Vec<&'static str> {
    w::PRESET_NAMES.to_vec()
}
