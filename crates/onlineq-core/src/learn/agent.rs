//! The step-level learning agent: validates every call, selects actions (Fig. 1/2 step 3, eq. 15
//! or ε-greedy) and drives the configured learner (on-line Fig. 1 / Fig. 2, or backward replay).

use crate::error::{Error, Result};
use crate::learn::config::{AgentConfig, Mode, Rule};
use crate::learn::exploration::Policy;
use crate::learn::net::QNet;
use crate::learn::online::{expected_q, max_q, Fig1, Fig2, Selection};
use crate::learn::replay::Replay;
use crate::rng::Rng;

/// The learner behind an [`Agent`], chosen by rule and mode.
#[derive(Clone, Debug, PartialEq)]
enum Learner {
    /// Fig. 1: standard Q-learning, MCQ-L or Expected SARSA(λ) on-line.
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
/// Each selection follows a [`Policy`]: `begin` and `step` take anything that converts into one
/// (a temperature `f64` is the Boltzmann policy of eq. 15, as before).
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
    /// Scratch: the selection's probabilities (π(·|x_t) for the `expected` rule).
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
        let mut net = QNet::with_units(
            cfg.architecture,
            cfg.output,
            cfg.bias,
            cfg.n_inputs,
            cfg.n_hidden,
            cfg.n_actions,
        );
        net.init_uniform(&mut Rng::stream(seed, "weights"), cfg.init_range);
        let learner = match (cfg.mode, cfg.rule) {
            (Mode::Replay, _) => Learner::Replay(Replay::new(&cfg, &net)),
            (Mode::Online, Rule::Qlambda) => Learner::Fig2(Fig2::new(&cfg, &net)),
            // standard, mcql, expected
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
    /// t = 0). `action = Some(a)` forces `a` (no random draw); otherwise `a_0` is drawn from
    /// `policy` (Boltzmann at a temperature, greedy without a draw at T = 0; or ε-greedy, greedy
    /// without a draw at ε = 0). A trial still in progress is abandoned.
    ///
    /// [`Policy::Unknown`] is allowed only with a forced action, and not for the `expected` rule
    /// (which needs the probabilities π the action was drawn with).
    ///
    /// # References
    /// Fig. 1 steps 1–6, Fig. 2 steps 1–6, eq. 15.
    pub fn begin(
        &mut self,
        obs: &[f64],
        policy: impl Into<Policy>,
        action: Option<usize>,
    ) -> Result<usize> {
        let policy = policy.into();
        self.check_obs("obs", obs)?;
        self.check_action(action)?;
        self.check_policy(policy, action)?;
        let (a, greedy) = self.select(obs, policy, action); // Fig. 1/2 step 3
        let sel = selection(self.cfg.rule, obs, a, &self.q, greedy, &self.probs);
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
        policy: impl Into<Policy>,
        action: Option<usize>,
    ) -> Result<usize> {
        let policy = policy.into();
        self.check_in_trial("step")?;
        check_reward(reward)?;
        self.check_obs("obs", obs)?;
        self.check_action(action)?;
        self.check_policy(policy, action)?;
        Ok(self.step_trusted(reward, obs, policy, action))
    }

    /// [`Agent::step`] without its checks, for the core's own training loops (`train`,
    /// `continuing`), whose arguments are valid by construction: a trial begun by the checked
    /// [`Agent::begin`] (which checked the observation's length and the policy), observations of
    /// `World::observe` (sigmoids, finite), payoffs of a validated `WorldConfig` (finite), and
    /// temperatures of a validated schedule (finite, ≥ 0). Debug builds (the test suite) still
    /// check every call; release builds skip the per-step checks (≈ 2 % of a training step).
    ///
    /// # References
    /// Fig. 1 steps 3–7, Fig. 2 steps 3–7.
    pub(crate) fn step_trusted(
        &mut self,
        reward: f64,
        obs: &[f64],
        policy: Policy,
        action: Option<usize>,
    ) -> usize {
        debug_assert!(
            self.check_in_trial("step").is_ok(),
            "step_trusted: no trial"
        );
        debug_assert!(
            check_reward(reward).is_ok(),
            "step_trusted: reward {reward}"
        );
        debug_assert!(self.check_obs("obs", obs).is_ok(), "step_trusted: obs");
        debug_assert!(self.check_action(action).is_ok(), "step_trusted: action");
        debug_assert!(
            self.check_policy(policy, action).is_ok(),
            "step_trusted: policy {policy:?}"
        );
        let (a, greedy) = self.select(obs, policy, action); // Fig. 1/2 step 3
        let sel = selection(self.cfg.rule, obs, a, &self.q, greedy, &self.probs);
        self.updates += match &mut self.learner {
            Learner::Fig1(l) => l.step(&mut self.net, reward, &sel),
            Learner::Fig2(l) => l.step(&mut self.net, reward, &sel),
            Learner::Replay(l) => l.step(reward, &sel),
        };
        self.last_greedy = greedy;
        a
    }

    /// The terminal transition with the final payoff `reward`; ends the trial. The value of the
    /// next state is 0 (terminal), unless `bootstrap = Some((obs, policy))` (e.g. a timeout):
    /// then it is `max_a Q(obs, a)` for standard and Q(λ), `Q(obs, a')` with `a'` drawn from
    /// `policy` (exploration stream) for MCQ-L, and `Σ_a π(a|obs) Q(obs, a)` with π of `policy`
    /// (no draw) for expected. On-line this is the last step-4 update; in replay mode the whole
    /// trial is replayed backwards now.
    ///
    /// # References
    /// Fig. 1 step 4, Fig. 2 step 4 (terminal), eqs. 6–7 (replay), eqs. 9, 12.
    pub fn end(&mut self, reward: f64, bootstrap: Option<(&[f64], Policy)>) -> Result<()> {
        self.check_in_trial("end")?;
        check_reward(reward)?;
        if let Some((x, p)) = bootstrap {
            self.check_obs("bootstrap.obs", x)?;
            p.validate("bootstrap.")?;
            if p == Policy::Unknown && matches!(self.cfg.rule, Rule::Mcql | Rule::Expected) {
                return Err(Error::argument(
                    "bootstrap.temperature, bootstrap.epsilon",
                    "none",
                    &format!(
                        "rule '{}' bootstraps from the policy (a draw, or π): give a temperature or an epsilon",
                        self.cfg.rule
                    ),
                ));
            }
        }
        let v_next = match bootstrap {
            None => 0.0, // terminal state: Q = 0
            Some((x, p)) => self.bootstrap_value(x, p),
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
    /// the action (forced, or drawn from `policy`); returns it and whether it is greedy. For the
    /// `expected` rule, π(·|obs) of `policy` is left in `self.probs`.
    fn select(&mut self, obs: &[f64], policy: Policy, action: Option<usize>) -> (usize, bool) {
        self.net.forward(obs, &mut self.q);
        let a = match action {
            Some(a) => a,
            None => policy.select(&self.q, &mut self.exploration, &mut self.probs),
        };
        if self.cfg.rule == Rule::Expected {
            policy.probabilities(&self.q, &mut self.probs);
        }
        // Greedy = achieves max_a Q(x_t, a) at selection time; with ties every maximiser is
        // greedy (the TD errors of eq. 8 add up along any of them).
        (a, self.q[a] >= max_q(&self.q))
    }

    /// V(x) for a bootstrapped end: max_a Q(x, a) (standard, Q(λ)), Q(x, a') with a' drawn from
    /// `policy` (MCQ-L), or Σ_a π(a|x) Q(x, a) (expected).
    fn bootstrap_value(&mut self, x: &[f64], policy: Policy) -> f64 {
        self.net.forward(x, &mut self.q);
        match self.cfg.rule {
            Rule::Mcql => {
                let a = policy.select(&self.q, &mut self.exploration, &mut self.probs);
                self.q[a]
            }
            Rule::Expected => {
                policy.probabilities(&self.q, &mut self.probs);
                expected_q(&self.probs, &self.q)
            }
            Rule::Standard | Rule::Qlambda => max_q(&self.q),
        }
    }

    /// The policy of a selection: its parameter in range, and known unless the action is forced
    /// and the rule does not need π.
    #[inline(always)]
    fn check_policy(&self, policy: Policy, action: Option<usize>) -> Result<()> {
        match policy {
            Policy::Boltzmann(t) if t >= 0.0 => Ok(()),
            Policy::EpsilonGreedy(e) if (0.0..=1.0).contains(&e) => Ok(()),
            Policy::Unknown if action.is_some() && self.cfg.rule != Rule::Expected => Ok(()),
            _ => Err(self.policy_error(policy, action)),
        }
    }

    /// The error of a policy [`Agent::check_policy`] refuses (kept out of the hot path).
    #[cold]
    #[inline(never)]
    fn policy_error(&self, policy: Policy, action: Option<usize>) -> Error {
        match (policy, action) {
            (Policy::Unknown, None) => Error::argument(
                "temperature, epsilon",
                "none",
                "give a temperature (Boltzmann, eq. 15) or an epsilon (ε-greedy) to draw the action from, or force the action",
            ),
            (Policy::Unknown, Some(_)) => Error::argument(
                "temperature, epsilon",
                "none",
                "rule 'expected' needs the probabilities π(·|x_t) of the policy a forced action stands for: give a temperature or an epsilon",
            ),
            _ => policy
                .validate("")
                .expect_err("a policy out of range"),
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
        if crate::fastmath::all_finite(obs) {
            return Ok(()); // every step: the vectorised check first, the position only for the error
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

/// The [`Selection`] made by [`Agent::select`] (field borrows, so the learner can be borrowed
/// mutably beside it).
fn selection<'a>(
    rule: Rule,
    x: &'a [f64],
    action: usize,
    q: &'a [f64],
    greedy: bool,
    probs: &'a [f64],
) -> Selection<'a> {
    Selection {
        x,
        action,
        q,
        greedy,
        pi: (rule == Rule::Expected).then_some(probs),
    }
}

fn check_reward(r: f64) -> Result<()> {
    if r.is_finite() {
        Ok(())
    } else {
        Err(Error::argument("reward", r, "must be finite"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::config::{AgentConfig, Mode, Rule};

    fn agent(rule: Rule, mode: Mode) -> Agent {
        let cfg = AgentConfig {
            rule,
            mode,
            ..AgentConfig::default()
        };
        Agent::new(cfg, 7).expect("a valid config")
    }

    /// Observations of the default width, varied by step (deterministic, in (0, 1)).
    fn obs(n: usize, t: usize) -> Vec<f64> {
        (0..n)
            .map(|i| 0.5 + 0.4 * ((i * 7 + t * 3) as f64).sin())
            .collect()
    }

    /// The trusted step is the checked step without its checks: on valid arguments the same
    /// actions and the same agent, bit for bit, for every rule and mode.
    #[test]
    fn step_trusted_is_step_on_valid_arguments() {
        for rule in [Rule::Standard, Rule::Mcql, Rule::Qlambda, Rule::Expected] {
            for mode in [Mode::Online, Mode::Replay] {
                let (mut a, mut b) = (agent(rule, mode), agent(rule, mode));
                let n = a.config().n_inputs;
                let t = Policy::Boltzmann(0.3);
                assert_eq!(a.begin(&obs(n, 0), t, None), b.begin(&obs(n, 0), t, None));
                for s in 1..40 {
                    let r = if s % 9 == 0 { -0.25 } else { 0.0 };
                    let x = obs(n, s);
                    let checked = a.step(r, &x, t, None).expect("valid arguments");
                    assert_eq!(
                        checked,
                        b.step_trusted(r, &x, t, None),
                        "{rule} {mode:?} {s}"
                    );
                }
                a.end(1.0, None).unwrap();
                b.end(1.0, None).unwrap();
                assert_eq!(a, b, "{rule} {mode:?}");
            }
        }
    }

    /// Debug builds (the test suite) still check the trusted step's arguments.
    #[test]
    #[cfg(debug_assertions)]
    #[should_panic(expected = "step_trusted: obs")]
    fn step_trusted_checks_in_debug_builds() {
        let mut a = agent(Rule::Mcql, Mode::Online);
        let n = a.config().n_inputs;
        a.begin(&obs(n, 0), 0.3, None).unwrap();
        let mut x = obs(n, 1);
        x[3] = f64::NAN;
        a.step_trusted(0.0, &x, Policy::Boltzmann(0.3), None);
    }
}
