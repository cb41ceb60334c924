//! The step-level learning agent: validates every call, selects actions (Fig. 1/2 step 3, eq. 15)
//! and drives the configured learner (on-line Fig. 1 / Fig. 2, or backward replay).

use crate::error::{Error, Result};
use crate::learn::config::{AgentConfig, Mode, Rule};
use crate::learn::exploration::select_action;
use crate::learn::net::QNet;
use crate::learn::online::{max_q, Fig1, Fig2, Selection};
use crate::learn::replay::Replay;
use crate::rng::Rng;

/// The learner behind an [`Agent`], chosen by rule and mode.
#[derive(Clone, Debug, PartialEq)]
enum Learner {
    /// Fig. 1: standard Q-learning or MCQ-L on-line.
    Fig1(Fig1),
    /// Fig. 2: Q(λ) on-line.
    Fig2(Fig2),
    /// Backward replay, eqs. 6–7 (any rule).
    Replay(Replay),
}

/// A Q-learning agent driven one transition at a time: `begin` at the first state of a trial,
/// `step` for every further state, `end` at the terminal transition.
///
/// Every call checks all its arguments before changing anything: an error leaves the agent
/// exactly as it was. Calling [`Agent::begin`] while a trial is in progress abandons that trial
/// (no terminal update, nothing replayed) and starts a new one.
///
/// # References
/// Fig. 1, Fig. 2 (on-line), eqs. 6–7 (replay), eqs. 5, 9, 12 (rules), eq. 15 (exploration).
#[derive(Clone, Debug, PartialEq)]
pub struct Agent {
    cfg: AgentConfig,
    net: QNet,
    exploration: Rng,
    learner: Learner,
    /// Scratch: Q(x_t, ·).
    q: Vec<f64>,
    /// Scratch: Boltzmann probabilities.
    probs: Vec<f64>,
    updates: u64,
    in_trial: bool,
    last_greedy: bool,
}

impl Agent {
    /// A new agent: validates `cfg`, draws the initial weights U(−init_range, init_range) from
    /// the `"weights"` stream of `seed` and seeds exploration from its `"exploration"` stream.
    ///
    /// # References
    /// §5.2 (networks, γ), eq. 15 (exploration); the initial weights are not given in the paper.
    pub fn new(cfg: AgentConfig, seed: u64) -> Result<Agent> {
        cfg.validate()?;
        let mut net = QNet::new(cfg.architecture, cfg.n_inputs, cfg.n_hidden, cfg.n_actions);
        net.init_uniform(&mut Rng::stream(seed, "weights"), cfg.init_range);
        let learner = match (cfg.mode, cfg.rule) {
            (Mode::Replay, _) => Learner::Replay(Replay::new(&cfg, &net)),
            (Mode::Online, Rule::Qlambda) => Learner::Fig2(Fig2::new(&cfg, &net)),
            (Mode::Online, _) => Learner::Fig1(Fig1::new(&cfg, &net)),
        };
        Ok(Agent {
            q: vec![0.0; cfg.n_actions],
            probs: vec![0.0; cfg.n_actions],
            cfg,
            net,
            exploration: Rng::stream(seed, "exploration"),
            learner,
            updates: 0,
            in_trial: false,
            last_greedy: false,
        })
    }

    /// The configuration.
    ///
    /// # References
    /// §5.2.
    pub fn config(&self) -> &AgentConfig {
        &self.cfg
    }

    /// The Q-function network.
    ///
    /// # References
    /// §3, Appendix A.
    pub fn net(&self) -> &QNet {
        &self.net
    }

    /// Replaces the network weights (length must be `n_params`); traces are left as they are.
    ///
    /// # References
    /// Appendix A.
    pub fn set_params(&mut self, p: &[f64]) -> Result<()> {
        self.net.set_params(p)
    }

    /// Writes `Q(obs, a)` for every action into `out` (length `n_actions`), with the current
    /// weights.
    ///
    /// # References
    /// eqs. 16–17.
    pub fn q_values(&mut self, obs: &[f64], out: &mut [f64]) -> Result<()> {
        self.check_obs("obs", obs)?;
        if out.len() != self.cfg.n_actions {
            return Err(Error::argument(
                "out",
                out.len(),
                &format!("must have length n_actions = {}", self.cfg.n_actions),
            ));
        }
        self.net.forward(obs, out);
        Ok(())
    }

    /// Starts a trial at state `obs` and returns the first action `a_0` (Fig. 1/2 steps 1–6 at
    /// t = 0). `action = Some(a)` forces `a` (no random draw); otherwise `a_0` is drawn from the
    /// Boltzmann distribution at `temperature` (greedy, without a draw, at T = 0). A trial still
    /// in progress is abandoned.
    ///
    /// # References
    /// Fig. 1 steps 1–6, Fig. 2 steps 1–6, eq. 15.
    pub fn begin(&mut self, obs: &[f64], temperature: f64, action: Option<usize>) -> Result<usize> {
        self.check_obs("obs", obs)?;
        self.check_temperature("temperature", temperature)?;
        self.check_action(action)?;
        let (a, greedy) = self.select(obs, temperature, action); // Fig. 1/2 step 3
        let sel = Selection {
            x: obs,
            action: a,
            q: &self.q,
            greedy,
        };
        match &mut self.learner {
            Learner::Fig1(l) => l.begin(&self.net, &sel),
            Learner::Fig2(l) => l.begin(&self.net, &sel),
            Learner::Replay(l) => l.begin(&sel),
        }
        self.in_trial = true;
        self.last_greedy = greedy;
        Ok(a)
    }

    /// A non-terminal transition: payoff `reward` for the last action, new state `obs`; returns
    /// the next action `a_t` (selected as in [`Agent::begin`]). On-line, this applies one weight
    /// update (Fig. 1/2 step 4) and updates the traces; in replay mode it only stores the pair.
    ///
    /// # References
    /// Fig. 1 steps 3–7, Fig. 2 steps 3–7, eqs. 5, 9, 12, 15.
    pub fn step(
        &mut self,
        reward: f64,
        obs: &[f64],
        temperature: f64,
        action: Option<usize>,
    ) -> Result<usize> {
        self.check_in_trial("step")?;
        check_reward(reward)?;
        self.check_obs("obs", obs)?;
        self.check_temperature("temperature", temperature)?;
        self.check_action(action)?;
        let (a, greedy) = self.select(obs, temperature, action); // Fig. 1/2 step 3
        let sel = Selection {
            x: obs,
            action: a,
            q: &self.q,
            greedy,
        };
        self.updates += match &mut self.learner {
            Learner::Fig1(l) => l.step(&mut self.net, reward, &sel),
            Learner::Fig2(l) => l.step(&mut self.net, reward, &sel),
            Learner::Replay(l) => l.step(reward, &sel),
        };
        self.last_greedy = greedy;
        Ok(a)
    }

    /// The terminal transition with the final payoff `reward`; ends the trial. The value of the
    /// next state is 0 (terminal), unless `bootstrap = Some((obs, temperature))` (e.g. a timeout):
    /// then it is `max_a Q(obs, a)` for standard and Q(λ), and `Q(obs, a')` with `a'` drawn at
    /// `temperature` from the exploration stream for MCQ-L. On-line this is the last step-4
    /// update; in replay mode the whole trial is replayed backwards now.
    ///
    /// # References
    /// Fig. 1 step 4, Fig. 2 step 4 (terminal), eqs. 6–7 (replay), eqs. 9, 12.
    pub fn end(&mut self, reward: f64, bootstrap: Option<(&[f64], f64)>) -> Result<()> {
        self.check_in_trial("end")?;
        check_reward(reward)?;
        if let Some((x, t)) = bootstrap {
            self.check_obs("bootstrap.obs", x)?;
            self.check_temperature("bootstrap.temperature", t)?;
        }
        let v_next = match bootstrap {
            None => 0.0, // terminal state: Q = 0
            Some((x, t)) => self.bootstrap_value(x, t),
        };
        self.updates += match &mut self.learner {
            Learner::Fig1(l) => l.end(&mut self.net, reward, v_next),
            Learner::Fig2(l) => l.end(&mut self.net, reward, v_next),
            Learner::Replay(l) => l.end(&mut self.net, reward, v_next),
        };
        self.in_trial = false;
        Ok(())
    }

    /// Total weight updates so far: one per on-line step-4 application (including the terminal
    /// one) and one per replayed pair.
    ///
    /// # References
    /// §5.3, Table 2, Fig. 6 ("updates taken").
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Sets the update counter (restoring a saved agent; it counts, it does not learn).
    ///
    /// # References
    /// §5.3 ("updates taken").
    pub fn set_updates(&mut self, updates: u64) {
        self.updates = updates;
    }

    /// Whether a trial is in progress (`begin` called, `end` not yet).
    ///
    /// # References
    /// Fig. 1 step 8.
    pub fn in_trial(&self) -> bool {
        self.in_trial
    }

    /// Whether the last action returned by `begin`/`step` (forced or drawn) was greedy, i.e.
    /// `Q(x_t, a_t) == max_a Q(x_t, a)` at selection time (every tied maximiser is greedy).
    ///
    /// # References
    /// §3.1 (λ = 0 after non-greedy actions), §5.2.
    pub fn last_greedy(&self) -> bool {
        self.last_greedy
    }

    /// The eligibilities e_t of the on-line learner (empty in replay mode).
    ///
    /// # References
    /// eq. 13, Fig. 1 step 6, Fig. 2 step 5.
    pub fn eligibility(&self) -> &[f64] {
        match &self.learner {
            Learner::Fig1(l) => l.eligibility(),
            Learner::Fig2(l) => l.eligibility(),
            Learner::Replay(_) => &[],
        }
    }

    /// Number of state-action pairs stored for replay in the current trial (0 on-line).
    ///
    /// # References
    /// §3.1 (backward replay stores all state-action pairs).
    pub fn stored_pairs(&self) -> usize {
        match &self.learner {
            Learner::Replay(l) => l.len(),
            _ => 0,
        }
    }

    /// The exploration generator (for saving a run's state).
    ///
    /// # References
    /// eq. 15.
    pub fn exploration_rng(&self) -> &Rng {
        &self.exploration
    }

    /// Replaces the exploration generator (for restoring a run's state).
    ///
    /// # References
    /// eq. 15.
    pub fn set_exploration_rng(&mut self, rng: Rng) {
        self.exploration = rng;
    }

    /// Fig. 1/2 step 3: computes Q(obs, ·) into `self.q` with the current weights and selects
    /// the action (forced, or by eq. 15); returns it and whether it is greedy.
    fn select(&mut self, obs: &[f64], temperature: f64, action: Option<usize>) -> (usize, bool) {
        self.net.forward(obs, &mut self.q);
        let a = match action {
            Some(a) => a,
            None => select_action(&self.q, temperature, &mut self.exploration, &mut self.probs),
        };
        // Greedy = achieves max_a Q(x_t, a) at selection time; with ties every maximiser is
        // greedy (the TD errors of eq. 8 add up along any of them).
        (a, self.q[a] >= max_q(&self.q))
    }

    /// V(x) for a bootstrapped end: max_a Q(x, a) (standard, Q(λ)) or Q(x, a') with a' drawn by
    /// eq. 15 (MCQ-L).
    fn bootstrap_value(&mut self, x: &[f64], temperature: f64) -> f64 {
        self.net.forward(x, &mut self.q);
        match self.cfg.rule {
            Rule::Mcql => {
                let a = select_action(&self.q, temperature, &mut self.exploration, &mut self.probs);
                self.q[a]
            }
            Rule::Standard | Rule::Qlambda => max_q(&self.q),
        }
    }

    fn check_in_trial(&self, call: &str) -> Result<()> {
        if self.in_trial {
            Ok(())
        } else {
            Err(Error::State(format!(
                "{call} called before begin: no trial in progress (call begin at the first state of each trial)"
            )))
        }
    }

    fn check_obs(&self, field: &str, obs: &[f64]) -> Result<()> {
        let n = self.cfg.n_inputs;
        if obs.len() != n {
            return Err(Error::argument(
                field,
                obs.len(),
                &format!("must have length n_inputs = {n}"),
            ));
        }
        match obs.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(Error::argument(
                &format!("{field}[{i}]"),
                obs[i],
                "must be finite",
            )),
            None => Ok(()),
        }
    }

    fn check_temperature(&self, field: &str, t: f64) -> Result<()> {
        if t >= 0.0 {
            Ok(())
        } else {
            Err(Error::argument(
                field,
                t,
                "must be >= 0 and not NaN (0 = greedy)",
            ))
        }
    }

    fn check_action(&self, action: Option<usize>) -> Result<()> {
        match action {
            Some(a) if a >= self.cfg.n_actions => Err(Error::argument(
                "action",
                a,
                &format!("must be in 0..{} (n_actions)", self.cfg.n_actions),
            )),
            _ => Ok(()),
        }
    }
}

fn check_reward(r: f64) -> Result<()> {
    if r.is_finite() {
        Ok(())
    } else {
        Err(Error::argument("reward", r, "must be finite"))
    }
}
