//! `Agent`: the step-level learner API (begin / step / end), for researchers' own loops.

use numpy::{PyArray1, PyReadonlyArray1};
use onlineq_core::learn::{self as l, AgentConfig, Policy};
use onlineq_core::rng::Rng;
use onlineq_core::Error;
use pyo3::prelude::*;

use crate::errors::{guard, parse_json, to_py};

/// A connectionist Q-learner (one rule × one mode), driven one transition at a time.
#[pyclass(module = "onlineq._core")]
#[derive(Clone)]
pub struct Agent {
    pub inner: l::Agent,
    q: Vec<f64>,
    probs: Vec<f64>,
    /// The draws of `act` (stream `ACTING` of the agent's seed): never the learner's
    /// "exploration" stream, so acting does not change what learning draws.
    acting: Rng,
}

/// The stream `act` draws from.
pub const ACTING: &str = "acting";

impl Agent {
    /// A learner from the core, acting from stream `ACTING` of seed 0.
    pub fn wrap(inner: l::Agent) -> Self {
        Self::wrap_seeded(inner, 0)
    }

    /// A learner from the core, acting from stream `ACTING` of `seed` (the seed it was built
    /// with).
    pub fn wrap_seeded(inner: l::Agent, seed: u64) -> Self {
        let n = inner.config().n_actions;
        Agent {
            inner,
            q: vec![0.0; n],
            probs: vec![0.0; n],
            acting: Rng::stream(seed, ACTING),
        }
    }
}

fn action_arg(action: Option<i64>) -> PyResult<Option<usize>> {
    action
        .map(|a| {
            usize::try_from(a)
                .map_err(|_| to_py(Error::argument("action", a, "must be an integer >= 0")))
        })
        .transpose()
}

#[pymethods]
impl Agent {
    /// `Agent(config_json, seed)`: validates the config; weights from the seed's "weights" stream.
    #[new]
    fn new(config_json: &str, seed: u64) -> PyResult<Self> {
        let cfg: AgentConfig = parse_json("agent config", config_json)?;
        guard(|| l::Agent::new(cfg, seed)).map(|a| Agent::wrap_seeded(a, seed))
    }

    /// The config as JSON.
    fn config_json(&self) -> String {
        serde_json::to_string(self.inner.config()).expect("config serialises")
    }

    /// Q(x, a) for every action.
    fn q_values<'py>(
        &mut self,
        py: Python<'py>,
        obs: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = obs.as_slice()?;
        let q = &mut self.q;
        let inner = &mut self.inner;
        guard(|| inner.q_values(x, q))?;
        Ok(PyArray1::from_slice(py, &self.q))
    }

    /// An action for state `obs` without learning and outside any trial: greedy, or drawn at
    /// `temperature` (Boltzmann, eq. 15) or `epsilon` (ε-greedy) from the agent's "acting"
    /// stream (at most one of the two; neither is greedy). Nothing but that stream changes.
    #[pyo3(signature = (obs, temperature = None, epsilon = None))]
    fn act(
        &mut self,
        obs: PyReadonlyArray1<'_, f64>,
        temperature: Option<f64>,
        epsilon: Option<f64>,
    ) -> PyResult<usize> {
        let x = obs.as_slice()?;
        let (inner, q, probs, rng) = (
            &mut self.inner,
            &mut self.q,
            &mut self.probs,
            &mut self.acting,
        );
        guard(|| {
            let p = match Policy::from_parts(temperature, epsilon)? {
                Policy::Unknown => Policy::Boltzmann(0.0),
                p => p,
            };
            p.validate("")?;
            inner.q_values(x, q)?;
            Ok(p.select(q, rng, probs))
        })
    }

    /// Restarts the draws of `act` at stream "acting" of `seed`.
    fn seed_acting(&mut self, seed: u64) {
        self.acting = Rng::stream(seed, ACTING);
    }

    /// First state of a trial: selects and returns a_0 (Fig. 1/2 steps 1-6), drawn at
    /// `temperature` (Boltzmann) or `epsilon` (ε-greedy): at most one; neither only with `action`.
    #[pyo3(signature = (obs, temperature = None, action = None, epsilon = None))]
    fn begin(
        &mut self,
        obs: PyReadonlyArray1<'_, f64>,
        temperature: Option<f64>,
        action: Option<i64>,
        epsilon: Option<f64>,
    ) -> PyResult<usize> {
        let a = action_arg(action)?;
        let x = obs.as_slice()?;
        guard(|| {
            let p = Policy::from_parts(temperature, epsilon)?;
            self.inner.begin(x, p, a)
        })
    }

    /// Non-terminal transition: payoff `reward`, next state `obs`; returns the next action.
    #[pyo3(signature = (reward, obs, temperature = None, action = None, epsilon = None))]
    fn step(
        &mut self,
        reward: f64,
        obs: PyReadonlyArray1<'_, f64>,
        temperature: Option<f64>,
        action: Option<i64>,
        epsilon: Option<f64>,
    ) -> PyResult<usize> {
        let a = action_arg(action)?;
        let x = obs.as_slice()?;
        guard(|| {
            let p = Policy::from_parts(temperature, epsilon)?;
            self.inner.step(reward, x, p, a)
        })
    }

    /// Terminal transition (replay mode learns here). `bootstrap_obs` bootstraps from that state,
    /// with the policy given by `temperature` or `epsilon`.
    #[pyo3(signature = (reward, bootstrap_obs = None, temperature = None, epsilon = None))]
    fn end(
        &mut self,
        reward: f64,
        bootstrap_obs: Option<PyReadonlyArray1<'_, f64>>,
        temperature: Option<f64>,
        epsilon: Option<f64>,
    ) -> PyResult<()> {
        let x = bootstrap_obs.as_ref().map(|o| o.as_slice()).transpose()?;
        guard(|| {
            let boot = match x {
                Some(x) => Some((x, Policy::from_parts(temperature, epsilon)?)),
                None => None,
            };
            self.inner.end(reward, boot)
        })
    }

    /// All weights as one flat float64 array (layout: w_hidden, b_hidden, w_out, b_out).
    fn params<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.net().params())
    }

    /// Replaces all weights (same flat layout); checks length and finiteness.
    fn set_params(&mut self, params: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let p = params.as_slice()?;
        if let Some(i) = p.iter().position(|v| !v.is_finite()) {
            return Err(to_py(Error::argument(
                "weights",
                p[i],
                &format!("every weight must be finite (index {i})"),
            )));
        }
        guard(|| self.inner.set_params(p))
    }

    /// Weight updates applied so far.
    #[getter]
    fn updates(&self) -> u64 {
        self.inner.updates()
    }

    /// Restores the update counter of a saved agent.
    fn set_updates(&mut self, updates: u64) {
        self.inner.set_updates(updates);
    }

    /// Whether a trial is in progress (between begin and end).
    #[getter]
    fn in_trial(&self) -> bool {
        self.inner.in_trial()
    }

    /// Whether the last selected action was greedy.
    #[getter]
    fn last_greedy(&self) -> bool {
        self.inner.last_greedy()
    }

    /// State of the exploration generator, as JSON (to save and restore an agent exactly).
    fn rng_json(&self) -> String {
        serde_json::to_string(self.inner.exploration_rng()).expect("rng serialises")
    }

    /// Restores the exploration generator from `rng_json()`.
    fn set_rng_json(&mut self, text: &str) -> PyResult<()> {
        let rng: Rng = parse_json("rng state", text)?;
        self.inner.set_exploration_rng(rng);
        Ok(())
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }
}
