//! A whole training run (§5.3): N trials, each in a fresh room, with the temperature schedule of
//! §5.2 (or a linear ε schedule of ε-greedy exploration), plus evaluation without learning
//! (Table 3) and trajectories (Fig. 7).
//!
//! One call of [`train`] is one crossing of the Python/Rust boundary: the per-step loop never leaves
//! Rust.
//!
//! # References
//! Rummery & Niranjan (1994), §5.2 (Boltzmann schedule, payoffs), §5.3 (50,000 rooms).

use std::ops::Range;

use serde::{Deserialize, Serialize};

use crate::columns::Column;
use crate::error::{Error, Result};
use crate::learn::{Agent, AgentConfig, Policy, QNet};
use crate::rng::Rng;
use crate::world::{Outcome, Pose, RoomSequence, World, WorldConfig, N_ACTIONS};

/// How a training run explores: the Boltzmann schedule of §5.2 (`t_*` fields) or ε-greedy with
/// its own linear schedule (`epsilon_*` fields).
///
/// # References
/// §5.2, eq. 15 (Boltzmann); ε-greedy is beyond the paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Exploration {
    /// Boltzmann selection (eq. 15) at T falling linearly from `t_start` to `t_end`.
    Boltzmann,
    /// ε-greedy selection at ε falling linearly from `epsilon_start` to `epsilon_end`.
    Epsilon,
}

/// Most trials of a run, and the longest schedule (`t_trials`, `epsilon_trials`): the same bound
/// as `onlineq.TrainConfig`.
pub const MAX_TRIALS: u64 = 100_000_000;

/// Highest temperature `t_start`/`t_end`: far above any Q scale (eq. 15 is uniform there). With
/// [`MAX_TRIALS`] it keeps the schedule's `(t_end − t_start)·trial` finite (at most 10¹⁴), so a
/// valid config never yields an infinite or negative temperature. The same bound as
/// `onlineq.TrainConfig`.
pub const MAX_TEMPERATURE: f64 = 1e6;

/// Configuration of one training run. Field names match the Python `onlineq.TrainConfig`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// The learner: every field of [`AgentConfig`] but the network's shape (`n_inputs` comes
    /// from the world's coding, `n_actions` is [`N_ACTIONS`]), flattened into the run's JSON
    /// (`{"rule": "mcql", "eta": 1.0, ..., "trials": 50000, ...}`).
    #[serde(flatten)]
    pub learner: AgentConfig,
    /// Number of trials, each in a fresh room.
    pub trials: u64,
    /// Run seed: rooms, weights and exploration derive from it (see [`crate::rng`]).
    pub seed: u64,
    /// Temperature at trial 0.
    pub t_start: f64,
    /// Temperature from trial `t_trials` on.
    pub t_end: f64,
    /// Trials over which T falls linearly from `t_start` to `t_end`.
    pub t_trials: u64,
    /// Boltzmann (the `t_*` schedule) or ε-greedy (the `epsilon_*` schedule).
    pub exploration: Exploration,
    /// ε at trial 0 (ε-greedy exploration).
    pub epsilon_start: f64,
    /// ε from trial `epsilon_trials` on.
    pub epsilon_end: f64,
    /// Trials over which ε falls linearly from `epsilon_start` to `epsilon_end`.
    pub epsilon_trials: u64,
    /// On timeout, bootstrap from the last state instead of ending with the payoff alone.
    pub bootstrap_timeout: bool,
    /// The robot world.
    pub world: WorldConfig,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            learner: AgentConfig::default(),
            trials: 50_000,
            seed: 0,
            t_start: 0.05,
            t_end: 0.01,
            t_trials: 20_000,
            exploration: Exploration::Boltzmann,
            epsilon_start: 0.1,
            epsilon_end: 0.01,
            epsilon_trials: 20_000,
            bootstrap_timeout: false,
            world: WorldConfig::default(),
        }
    }
}

impl TrainConfig {
    /// The learner's configuration: inputs from the world's coding, one output per action.
    pub fn agent_config(&self) -> AgentConfig {
        AgentConfig {
            n_inputs: self.world.n_inputs(),
            n_actions: N_ACTIONS,
            ..self.learner.clone()
        }
    }

    /// Checks every field; errors name the field and the allowed range.
    pub fn validate(&self) -> Result<()> {
        self.world.validate()?;
        let shape = AgentConfig::default();
        for (name, n, of) in [
            ("n_inputs", self.learner.n_inputs, shape.n_inputs),
            ("n_actions", self.learner.n_actions, shape.n_actions),
        ] {
            if n != of {
                let expected = "is the world's (its coding's inputs, its 6 actions): a training \
                                run does not take it";
                return Err(Error::config(name, n, expected));
            }
        }
        self.agent_config().validate()?;
        if !(1..=MAX_TRIALS).contains(&self.trials) {
            let expected = format!("must be in 1..={MAX_TRIALS}");
            return Err(Error::config("trials", self.trials, &expected));
        }
        for (name, n) in [
            ("t_trials", self.t_trials),
            ("epsilon_trials", self.epsilon_trials),
        ] {
            if n > MAX_TRIALS {
                let expected = format!("must be <= {MAX_TRIALS}");
                return Err(Error::config(name, n, &expected));
            }
        }
        for (name, t) in [("t_start", self.t_start), ("t_end", self.t_end)] {
            if !(0.0..=MAX_TEMPERATURE).contains(&t) {
                let expected = format!("must be a temperature in [0, {MAX_TEMPERATURE:e}]");
                return Err(Error::config(name, t, &expected));
            }
        }
        for (name, e) in [
            ("epsilon_start", self.epsilon_start),
            ("epsilon_end", self.epsilon_end),
        ] {
            if !(0.0..=1.0).contains(&e) {
                return Err(Error::config(name, e, "must be in [0, 1]"));
            }
        }
        Ok(())
    }

    /// ε of `trial`: linear from `epsilon_start` to `epsilon_end` over the first
    /// `epsilon_trials` trials, then constant (the shape of §5.2's temperature schedule).
    pub fn epsilon(&self, trial: u64) -> f64 {
        linear(
            self.epsilon_start,
            self.epsilon_end,
            self.epsilon_trials,
            trial,
        )
    }

    /// The exploration parameter of `trial`: T (Boltzmann) or ε (ε-greedy).
    pub fn exploration_value(&self, trial: u64) -> f64 {
        match self.exploration {
            Exploration::Boltzmann => self.temperature(trial),
            Exploration::Epsilon => self.epsilon(trial),
        }
    }

    /// The selection policy of `trial`.
    pub fn policy(&self, trial: u64) -> Policy {
        let v = self.exploration_value(trial);
        match self.exploration {
            Exploration::Boltzmann => Policy::Boltzmann(v),
            Exploration::Epsilon => Policy::EpsilonGreedy(v),
        }
    }

    /// Boltzmann temperature of `trial` (§5.2): linear from `t_start` to `t_end` over the first
    /// `t_trials` trials, then constant.
    pub fn temperature(&self, trial: u64) -> f64 {
        linear(self.t_start, self.t_end, self.t_trials, trial)
    }
}

/// `start` falling (or rising) linearly to `end` over `trials` trials (or steps, or episodes),
/// then `end`: the one linear schedule of the project (§5.2's temperature schedule, in trials; the
/// continuing run's in steps; ε's; Python's `TrainConfig.temperature` and
/// `tasks.linear_schedule` call it through `_core.linear_schedule`).
///
/// # References
/// §5.2 ("the temperature ... was reduced linearly").
pub fn linear(start: f64, end: f64, trials: u64, trial: u64) -> f64 {
    if trials == 0 || trial >= trials {
        end
    } else {
        start + (end - start) * trial as f64 / trials as f64
    }
}

/// Per-trial record of a run (one entry per trial).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrialLog {
    /// Final payoff of the trial.
    pub payoff: Vec<f64>,
    /// Outcome code: 1 goal, 2 crash, 3 timeout (see [`Outcome`]).
    pub outcome: Vec<u8>,
    /// Actions taken in the trial.
    pub steps: Vec<u32>,
    /// Weight updates applied in the trial.
    pub updates: Vec<u32>,
    /// Exploration parameter of the trial: the temperature T (Boltzmann), or ε (ε-greedy).
    pub temperature: Vec<f64>,
}

impl TrialLog {
    fn with_capacity(n: usize) -> Self {
        TrialLog {
            payoff: Vec::with_capacity(n),
            outcome: Vec::with_capacity(n),
            steps: Vec::with_capacity(n),
            updates: Vec::with_capacity(n),
            temperature: Vec::with_capacity(n),
        }
    }

    /// Number of trials recorded.
    pub fn len(&self) -> usize {
        self.payoff.len()
    }

    /// The columns, in the order of the log files and of `onlineq.TrainResult`: the one list of
    /// them ([`crate::columns`]).
    pub fn columns(&self) -> [(&'static str, Column<'_>); 5] {
        [
            ("payoff", Column::F64(&self.payoff)),
            ("outcome", Column::U8(&self.outcome)),
            ("steps", Column::U32(&self.steps)),
            ("updates", Column::U32(&self.updates)),
            ("temperature", Column::F64(&self.temperature)),
        ]
    }

    /// True when no trial is recorded.
    pub fn is_empty(&self) -> bool {
        self.payoff.is_empty()
    }
}

/// The result of [`train`]: the log, the trained agent, and where it diverged (if it did).
#[derive(Clone, Debug)]
pub struct TrainResult {
    /// Per-trial record.
    pub log: TrialLog,
    /// The trained learner.
    pub agent: Agent,
    /// Trial at which NaN or inf appeared in the weights; training stopped there.
    pub diverged_at: Option<u64>,
    /// False when the callback stopped the run before its last trial.
    pub completed: bool,
}

/// Outcome of one trial.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trial {
    /// How the trial ended.
    pub outcome: Outcome,
    /// Its final payoff.
    pub payoff: f64,
    /// Actions taken.
    pub steps: u32,
}

/// Runs one learning trial of `agent` in `world` (already reset to a room), selecting by `policy`
/// (a temperature is the Boltzmann policy).
///
/// The payoff is 0 on every step but the last (§5.2); the last transition goes to `Agent::end`,
/// which bootstraps from the final state only for a timeout with `bootstrap_timeout`.
pub fn run_trial(
    agent: &mut Agent,
    world: &mut World,
    obs: &mut [f64],
    policy: impl Into<Policy>,
    bootstrap_timeout: bool,
) -> Result<Trial> {
    let t = policy.into();
    world.observe(obs);
    let mut action = agent.begin(obs, t, None)?;
    loop {
        let r = world.step(action)?;
        if r.outcome != Outcome::Running {
            let boot = bootstrap_timeout && r.outcome == Outcome::Timeout;
            if boot {
                world.observe(obs);
                agent.end(r.payoff, Some((obs, t)))?;
            } else {
                agent.end(r.payoff, None)?;
            }
            return Ok(Trial {
                outcome: r.outcome,
                payoff: r.payoff,
                steps: world.steps(),
            });
        }
        world.observe(obs);
        // Checked once by `begin` above: the observation's length and the policy; the world's
        // observations and payoffs are finite by construction (Agent::step_trusted).
        action = agent.step_trusted(0.0, obs, t, None);
    }
}

/// Trains a robot: `cfg.trials` trials, each in the next room of the run's room sequence.
///
/// `on_batch(log, new)` sees the log so far and the range `new` of the trials added since its
/// last call: it is called after every `every` trials (`every` = 0 counts as 1), and once more
/// at the end with the trials not yet seen (after a divergence, or when `cfg.trials` is not a
/// multiple of `every`), so the batches cover the log exactly once, in order. Returning `false`
/// stops the run there: the result keeps the trials run so far, with `completed == false` if
/// that was before the last trial. The answer of the final call is moot (nothing is left to run).
pub fn train(
    cfg: &TrainConfig,
    on_batch: &mut dyn FnMut(&TrialLog, Range<usize>) -> bool,
    every: u64,
) -> Result<TrainResult> {
    cfg.validate()?;
    let agent = Agent::new(cfg.agent_config(), cfg.seed)?;
    train_from(cfg, agent, 0..cfg.trials, on_batch, every)
}

/// Continues a training run: trials `trials` (`start..end`, `end <= cfg.trials`) of the run of
/// `cfg`, from `agent` as it was after trial `start − 1` (weights, exploration stream, update
/// count: an agent of a run stopped, or checkpointed, at that trial boundary).
///
/// Between two trials a run carries nothing but its agent: trial `k` is room `k` of the run's
/// room sequence (random access, [`RoomSequence::set_next_index`]) at the schedule's value of
/// trial `k`, and every learner starts a trial afresh (traces, replay buffers and momentum are
/// reset by `begin`/`end`). So `train_from(cfg, a, k..n)` after a run stopped at `k` yields the
/// trials and the agent of an uninterrupted run of `n` trials, bit for bit.
///
/// The log holds the new trials only (`log[i]` is trial `start + i`; `on_batch`'s ranges index
/// it), batches end at trials that are multiples of `every` (counted from trial 0), and
/// `completed` means trial `end − 1` was reached. `train(cfg, ..)` is
/// `train_from(cfg, Agent::new(..), 0..cfg.trials, ..)`.
///
/// # Errors
/// An agent of another configuration than `cfg`'s learner, or trials outside `0..=cfg.trials`.
///
/// # References
/// §5.3 (a run of trials in fresh rooms), §5.2 (the schedule).
pub fn train_from(
    cfg: &TrainConfig,
    mut agent: Agent,
    trials: Range<u64>,
    on_batch: &mut dyn FnMut(&TrialLog, Range<usize>) -> bool,
    every: u64,
) -> Result<TrainResult> {
    cfg.validate()?;
    check_resume(cfg, &agent, &trials)?;
    let start = trials.start;
    let mut rooms = RoomSequence::new(cfg.seed);
    rooms.set_next_index(start);
    let mut world = World::new(cfg.world.clone(), rooms.next(&cfg.world)?)?;
    let mut obs = vec![0.0; cfg.world.n_inputs()];
    let cap = usize::try_from(trials.end - start)
        .unwrap_or(usize::MAX)
        .min(1 << 26);
    let mut log = TrialLog::with_capacity(cap);
    let every = every.max(1);
    let mut diverged_at = None;
    let mut completed = true;
    let mut seen = 0;
    for trial in trials.clone() {
        if trial > start {
            world.reset(rooms.next(&cfg.world)?);
        }
        run_logged_trial(cfg, trial, &mut agent, &mut world, &mut obs, &mut log)?;
        if !crate::fastmath::all_finite(agent.net().params()) {
            diverged_at = Some(trial);
            break;
        }
        if (trial + 1) % every == 0 {
            let go_on = on_batch(&log, seen..log.len());
            seen = log.len();
            if !go_on {
                completed = trial + 1 == trials.end;
                break;
            }
        }
    }
    if seen < log.len() {
        on_batch(&log, seen..log.len());
    }
    Ok(TrainResult {
        log,
        agent,
        diverged_at,
        completed,
    })
}

/// Checks that `agent` is a learner of `cfg` and `trials` a part of its run.
fn check_resume(cfg: &TrainConfig, agent: &Agent, trials: &Range<u64>) -> Result<()> {
    if *agent.config() != cfg.agent_config() {
        return Err(Error::argument(
            "agent",
            "another configuration",
            "must be a learner of this run's config (rule, mode, eta, lam, shape, ...)",
        ));
    }
    if agent.in_trial() {
        return Err(Error::argument(
            "agent",
            "in a trial",
            "must be at a trial boundary (between end and begin)",
        ));
    }
    if trials.start >= trials.end || trials.end > cfg.trials {
        let expected = format!("must be start < end <= trials ({})", cfg.trials);
        return Err(Error::argument(
            "trials",
            format!("{}..{}", trials.start, trials.end),
            &expected,
        ));
    }
    Ok(())
}

/// Runs trial `trial` of a training run (its policy from the schedule) and appends it to `log`.
fn run_logged_trial(
    cfg: &TrainConfig,
    trial: u64,
    agent: &mut Agent,
    world: &mut World,
    obs: &mut [f64],
    log: &mut TrialLog,
) -> Result<()> {
    let before = agent.updates();
    let tr = run_trial(agent, world, obs, cfg.policy(trial), cfg.bootstrap_timeout)?;
    log.payoff.push(tr.payoff);
    log.outcome.push(tr.outcome as u8);
    log.steps.push(tr.steps);
    log.updates.push((agent.updates() - before) as u32);
    log.temperature.push(cfg.exploration_value(trial));
    Ok(())
}

/// Record of an evaluation without learning (Table 3).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EvalLog {
    /// Final payoff per room.
    pub payoff: Vec<f64>,
    /// Outcome code per room.
    pub outcome: Vec<u8>,
    /// Steps per room.
    pub steps: Vec<u32>,
}

impl EvalLog {
    /// The columns, in order ([`crate::columns`]).
    pub fn columns(&self) -> [(&'static str, Column<'_>); 3] {
        [
            ("payoff", Column::F64(&self.payoff)),
            ("outcome", Column::U8(&self.outcome)),
            ("steps", Column::U32(&self.steps)),
        ]
    }
}

/// Rollout of a fixed Q-function in one room, without learning: greedy, Boltzmann (a
/// temperature, eq. 15) or ε-greedy, as `policy` says (a bare `f64` is a temperature).
///
/// Returns the trial and, if `poses` is given, pushes every pose (start included) into it.
///
/// # Panics
/// For [`Policy::Unknown`] (callers check the policy first, [`check_policy`]).
pub fn rollout(
    net: &mut QNet,
    world: &mut World,
    policy: impl Into<Policy>,
    rng: &mut Rng,
    buf: &mut RolloutBuffers,
    mut poses: Option<&mut Vec<Pose>>,
) -> Result<Trial> {
    let policy = policy.into();
    if let Some(p) = poses.as_deref_mut() {
        p.push(world.pose());
    }
    loop {
        world.observe(&mut buf.obs);
        net.forward(&buf.obs, &mut buf.q);
        let a = policy.select(&buf.q, rng, &mut buf.probs);
        let r = world.step(a)?;
        if let Some(p) = poses.as_deref_mut() {
            p.push(world.pose());
        }
        if r.outcome != Outcome::Running {
            return Ok(Trial {
                outcome: r.outcome,
                payoff: r.payoff,
                steps: world.steps(),
            });
        }
    }
}

/// Scratch buffers of [`rollout`], allocated once.
#[derive(Clone, Debug)]
pub struct RolloutBuffers {
    obs: Vec<f64>,
    q: Vec<f64>,
    probs: Vec<f64>,
}

impl RolloutBuffers {
    /// Buffers for `n_inputs` inputs and `n_actions` actions.
    pub fn new(n_inputs: usize, n_actions: usize) -> Self {
        RolloutBuffers {
            obs: vec![0.0; n_inputs],
            q: vec![0.0; n_actions],
            probs: vec![0.0; n_actions],
        }
    }
}

fn check_compatible(net: &QNet, world: &WorldConfig) -> Result<()> {
    if net.n_inputs() != world.n_inputs() || net.n_actions() != N_ACTIONS {
        return Err(Error::argument(
            "world",
            format!("{} inputs", world.n_inputs()),
            &format!(
                "the agent was built for {} inputs and {} actions",
                net.n_inputs(),
                net.n_actions()
            ),
        ));
    }
    Ok(())
}

/// Checks the policy of an evaluation: a finite T ≥ 0 or an ε in [0, 1]; never
/// [`Policy::Unknown`] (a rollout draws every action).
pub fn check_policy(policy: Policy) -> Result<()> {
    match policy {
        Policy::Boltzmann(t) if !t.is_finite() => {
            Err(Error::argument("temperature", t, "must be finite and >= 0"))
        }
        Policy::Unknown => Err(Error::argument(
            "temperature, epsilon",
            "none",
            "give a temperature (0 = greedy) or an epsilon",
        )),
        p => p.validate(""),
    }
}

/// Tests a fixed Q-function on `rooms` rooms of the stream `"test-rooms"` of `seed` (never the
/// training rooms), without learning, selecting by `policy` (a bare `f64` is a temperature;
/// T = 0 or ε = 0 is greedy, "none" in Table 3).
pub fn evaluate(
    net: &QNet,
    world_cfg: &WorldConfig,
    rooms: u64,
    seed: u64,
    policy: impl Into<Policy>,
) -> Result<EvalLog> {
    let policy = policy.into();
    world_cfg.validate()?;
    check_compatible(net, world_cfg)?;
    check_policy(policy)?;
    let mut net = net.clone();
    let seq = RoomSequence::with_stream(seed, "test-rooms");
    let mut rng = Rng::stream(seed, "test-exploration");
    let mut buf = RolloutBuffers::new(world_cfg.n_inputs(), N_ACTIONS);
    let mut world = World::new(world_cfg.clone(), seq.room(world_cfg, 0)?)?;
    let mut log = EvalLog::default();
    for k in 0..rooms {
        if k > 0 {
            world.reset(seq.room(world_cfg, k)?);
        }
        let tr = rollout(&mut net, &mut world, policy, &mut rng, &mut buf, None)?;
        log.payoff.push(tr.payoff);
        log.outcome.push(tr.outcome as u8);
        log.steps.push(tr.steps);
    }
    Ok(log)
}

/// The path of a fixed Q-function in room `index` of the `"test-rooms"` stream of `seed` (Fig. 7),
/// selecting by `policy` as [`evaluate`].
pub fn trajectory(
    net: &QNet,
    world_cfg: &WorldConfig,
    seed: u64,
    index: u64,
    policy: impl Into<Policy>,
) -> Result<(crate::world::Room, Vec<Pose>, Trial)> {
    let policy = policy.into();
    world_cfg.validate()?;
    check_compatible(net, world_cfg)?;
    check_policy(policy)?;
    let mut net = net.clone();
    let room = RoomSequence::with_stream(seed, "test-rooms").room(world_cfg, index)?;
    let mut rng = Rng::stream(seed ^ index, "test-exploration");
    let mut buf = RolloutBuffers::new(world_cfg.n_inputs(), N_ACTIONS);
    let mut world = World::new(world_cfg.clone(), room.clone())?;
    let mut poses = Vec::new();
    let tr = rollout(
        &mut net,
        &mut world,
        policy,
        &mut rng,
        &mut buf,
        Some(&mut poses),
    )?;
    Ok((room, poses, tr))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::{Mode, Rule};

    #[test]
    fn the_learner_is_flattened_into_the_runs_json() {
        let c: TrainConfig =
            serde_json::from_str(r#"{"rule": "qlambda", "eta": 2.0, "trials": 7, "seed": 3}"#)
                .unwrap();
        assert_eq!((c.learner.rule, c.learner.eta), (Rule::Qlambda, 2.0));
        assert_eq!((c.trials, c.seed, c.learner.lam), (7, 3, 0.5));
        let json = serde_json::to_value(&c).unwrap();
        assert_eq!(json["rule"], "qlambda");
        assert!(json.get("learner").is_none(), "no nested object: {json}");
        // a typo is refused, in the learner's fields and in the run's alike
        for bad in [r#"{"etaa": 2.0}"#, r#"{"trialz": 2}"#, r#"{"learner": {}}"#] {
            let e = serde_json::from_str::<TrainConfig>(bad)
                .unwrap_err()
                .to_string();
            assert!(e.contains("unknown field"), "{bad}: {e}");
        }
        assert!(serde_json::from_str::<TrainConfig>(r#"{"mode": "batch"}"#).is_err());
    }

    #[test]
    fn the_networks_shape_comes_from_the_world_not_the_runs_json() {
        let c: TrainConfig = serde_json::from_str(r#"{"trials": 1}"#).unwrap();
        c.validate().unwrap();
        let a = c.agent_config();
        assert_eq!((a.n_inputs, a.n_actions), (c.world.n_inputs(), N_ACTIONS));
        for (text, field) in [
            (r#"{"trials": 1, "n_inputs": 30}"#, "n_inputs"),
            (r#"{"trials": 1, "n_actions": 2}"#, "n_actions"),
        ] {
            let c: TrainConfig = serde_json::from_str(text).unwrap();
            match c.validate() {
                Err(Error::Config { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{text}: {other:?}"),
            }
        }
        let replay = TrainConfig {
            learner: AgentConfig {
                mode: Mode::Replay,
                momentum: 0.5,
                ..AgentConfig::default()
            },
            ..TrainConfig::default()
        };
        replay.validate().unwrap();
    }

    #[test]
    fn the_linear_schedule_falls_then_stays() {
        assert_eq!(linear(1.0, 0.0, 4, 0), 1.0);
        assert_eq!(linear(1.0, 0.0, 4, 1), 0.75);
        assert_eq!(linear(1.0, 0.0, 4, 4), 0.0);
        assert_eq!(linear(1.0, 0.0, 4, 400), 0.0);
        assert_eq!(linear(0.2, 0.4, 0, 0), 0.4, "no schedule: the end value");
        let c = TrainConfig::default();
        assert!((c.temperature(10_000) - 0.03).abs() < 1e-15);
        assert_eq!(
            crate::train_continuing::temperature(0.05, 0.01, 20_000, 10_000),
            c.temperature(10_000)
        );
    }
}
