//! Learning and testing in the continuing world (§7, issue 12): one endless stream of steps, no
//! trial end, so the on-line learner's eligibility traces are never reset and backward replay
//! cannot run at all.
//!
//! [`train`] drives the step-level [`Agent`]: `begin` once at the first state, then
//! `step(payoff, obs, temperature)` at every further state, for ever (`end` is never called).
//! [`evaluate`] runs a frozen Q-function on the same stream for comparison. Both count the events
//! per window of steps (goals and crashes per 1,000 steps by default).
//!
//! # References
//! §7 ("on-line learning ... could be used in continuously operating systems where no end of
//! trial conditions occur"), Fig. 1, Fig. 2 (the on-line updates), §5.2 (payoffs, Boltzmann
//! exploration).

use serde::{Deserialize, Serialize};

use crate::columns::Column;
use crate::error::{Error, Result};
use crate::learn::{select_action, Agent, Mode, QNet};
use crate::rng::Rng;
use crate::train::TrainConfig;
use crate::world::{
    ContinuingConfig, ContinuingStep, ContinuingWorld, Outcome, WorldConfig, N_ACTIONS,
};

/// Name of the exploration stream of a frozen robot in the continuing world.
pub const EXPLORATION_STREAM: &str = "continuing-exploration";

/// Length and bookkeeping of a continuing run (the learner and the world come from a
/// [`TrainConfig`], whose `trials`, `t_trials` and `bootstrap_timeout` are not used).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContinuingRun {
    /// Steps (actions) of the run.
    pub steps: u64,
    /// Steps per counting window (1,000: events "per 1,000 steps").
    pub window: u64,
    /// Steps over which the temperature falls linearly from `t_start` to `t_end`.
    pub t_steps: u64,
    /// The continuing world's rules.
    pub continuing: ContinuingConfig,
}

impl Default for ContinuingRun {
    fn default() -> Self {
        ContinuingRun {
            steps: 2_000_000,
            window: 1_000,
            t_steps: 800_000,
            continuing: ContinuingConfig::default(),
        }
    }
}

impl ContinuingRun {
    /// Checks every field; errors name the field and the allowed range.
    pub fn validate(&self) -> Result<()> {
        if self.steps == 0 {
            return Err(Error::config("steps", self.steps, "must be >= 1"));
        }
        if self.window == 0 || self.window > u64::from(u32::MAX) {
            return Err(Error::config(
                "window",
                self.window,
                &format!("must be in 1..={}", u32::MAX),
            ));
        }
        self.continuing.validate()
    }

    /// Number of windows: ⌈steps / window⌉ (the last one may be shorter).
    pub fn windows(&self) -> u64 {
        self.steps.div_ceil(self.window)
    }
}

/// Boltzmann temperature after `step` steps (§5.2's schedule in steps): linear from `t_start` to
/// `t_end` over the first `t_steps` steps, then constant.
pub fn temperature(t_start: f64, t_end: f64, t_steps: u64, step: u64) -> f64 {
    crate::train::linear(t_start, t_end, t_steps, step)
}

/// Event counts per window of a continuing run (one entry per window).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WindowLog {
    /// Steps in the window (`window`, the last one possibly fewer).
    pub steps: Vec<u32>,
    /// Goals reached.
    pub goals: Vec<u32>,
    /// Crashes.
    pub crashes: Vec<u32>,
    /// Time-outs (`max_steps` steps without a goal or a crash).
    pub timeouts: Vec<u32>,
    /// Rooms entered.
    pub rooms: Vec<u32>,
    /// Sum of the payoffs received.
    pub payoff: Vec<f64>,
    /// Weight updates applied (0 for a frozen robot).
    pub updates: Vec<u64>,
    /// Temperature at the window's first step.
    pub temperature: Vec<f64>,
}

impl WindowLog {
    fn with_capacity(n: usize) -> Self {
        WindowLog {
            steps: Vec::with_capacity(n),
            goals: Vec::with_capacity(n),
            crashes: Vec::with_capacity(n),
            timeouts: Vec::with_capacity(n),
            rooms: Vec::with_capacity(n),
            payoff: Vec::with_capacity(n),
            updates: Vec::with_capacity(n),
            temperature: Vec::with_capacity(n),
        }
    }

    /// Starts a window at temperature `t`.
    fn open(&mut self, t: f64) {
        self.steps.push(0);
        self.goals.push(0);
        self.crashes.push(0);
        self.timeouts.push(0);
        self.rooms.push(0);
        self.payoff.push(0.0);
        self.updates.push(0);
        self.temperature.push(t);
    }

    /// Counts one step into the open window.
    fn record(&mut self, s: &ContinuingStep, updates: u64) {
        let i = self.steps.len() - 1;
        self.steps[i] += 1;
        match s.event {
            Outcome::Goal => self.goals[i] += 1,
            Outcome::Crash => self.crashes[i] += 1,
            Outcome::Timeout => self.timeouts[i] += 1,
            Outcome::Running => {}
        }
        self.rooms[i] += u32::from(s.new_room);
        self.payoff[i] += s.payoff;
        self.updates[i] += updates;
    }

    /// Number of windows recorded.
    pub fn len(&self) -> usize {
        self.steps.len()
    }

    /// The columns, in order ([`crate::columns`]).
    pub fn columns(&self) -> [(&'static str, Column<'_>); 8] {
        [
            ("steps", Column::U32(&self.steps)),
            ("goals", Column::U32(&self.goals)),
            ("crashes", Column::U32(&self.crashes)),
            ("timeouts", Column::U32(&self.timeouts)),
            ("rooms", Column::U32(&self.rooms)),
            ("payoff", Column::F64(&self.payoff)),
            ("updates", Column::U64(&self.updates)),
            ("temperature", Column::F64(&self.temperature)),
        ]
    }

    /// True when no window is recorded.
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }
}

/// The result of [`train`]: the window counts, the agent, and where it diverged (if it did).
#[derive(Clone, Debug)]
pub struct ContinuingResult {
    /// Counts per window.
    pub log: WindowLog,
    /// The learner after the run.
    pub agent: Agent,
    /// Step at the end of which NaN or inf was found in the weights (checked at the end of each
    /// window); the run stopped there.
    pub diverged_at: Option<u64>,
    /// False when the progress callback asked to stop early.
    pub completed: bool,
}

/// Checks that `cfg` can learn on-line (the continuing world has no trial end to replay).
fn check_online(cfg: &TrainConfig) -> Result<()> {
    if cfg.learner.mode != Mode::Online {
        return Err(Error::config(
            "mode",
            "replay",
            "must be online: the continuing world has no trial end, so backward replay cannot run",
        ));
    }
    Ok(())
}

/// Trains an on-line learner for `run.steps` steps of the continuing world of `cfg.seed`:
/// `Agent::begin` at the first state, then `Agent::step(payoff, obs, T)` after every action, the
/// payoff being the event's (§5.2) or 0. The temperature falls from `cfg.t_start` to `cfg.t_end`
/// over `run.t_steps` steps. `progress(done)` is called every `every` steps and at the end;
/// returning `false` stops the run early (and skips the call at the end).
///
/// # References
/// §7; Fig. 1, Fig. 2 (on-line updates, traces never reset); eq. 15 (exploration).
pub fn train(
    cfg: &TrainConfig,
    run: &ContinuingRun,
    progress: &mut dyn FnMut(u64) -> bool,
    every: u64,
) -> Result<ContinuingResult> {
    cfg.validate()?;
    check_online(cfg)?;
    run.validate()?;
    let t_at = |step: u64| temperature(cfg.t_start, cfg.t_end, run.t_steps, step);
    let mut agent = Agent::new(cfg.agent_config(), cfg.seed)?;
    let mut world = ContinuingWorld::new(cfg.world.clone(), run.continuing.clone(), cfg.seed)?;
    let mut obs = vec![0.0; cfg.world.n_inputs()];
    world.observe(&mut obs);
    let mut action = agent.begin(&obs, t_at(0), None)?;
    let cap = usize::try_from(run.windows())
        .unwrap_or(usize::MAX)
        .min(1 << 26);
    let mut log = WindowLog::with_capacity(cap);
    let every = every.max(1);
    let (mut diverged_at, mut completed) = (None, true);
    for step in 0..run.steps {
        if step % run.window == 0 {
            log.open(t_at(step));
        }
        let s = world.step(action)?;
        world.observe(&mut obs);
        let before = agent.updates();
        // A validated config's payoffs and temperatures, the world's observations: valid by
        // construction, the first call (`begin`) checked (Agent::step_trusted).
        action = agent.step_trusted(s.payoff, &obs, t_at(step + 1).into(), None);
        log.record(&s, agent.updates() - before);
        let done = step + 1;
        if (done % run.window == 0 || done == run.steps)
            && !crate::fastmath::all_finite(agent.net().params())
        {
            diverged_at = Some(done);
            break;
        }
        if done % every == 0 && done < run.steps && !progress(done) {
            completed = false;
            break;
        }
    }
    if completed {
        progress(log.steps.iter().map(|&s| u64::from(s)).sum());
    }
    Ok(ContinuingResult {
        log,
        agent,
        diverged_at,
        completed,
    })
}

/// Runs a fixed Q-function without learning for `run.steps` steps of the continuing world of
/// `seed` (the same rooms as [`train`] with that seed), at `temperature` (0 = greedy), drawing
/// its Boltzmann choices from the stream [`EXPLORATION_STREAM`] of `seed`.
///
/// # References
/// §7; eq. 15.
pub fn evaluate(
    net: &QNet,
    world_cfg: &WorldConfig,
    run: &ContinuingRun,
    seed: u64,
    temperature: f64,
) -> Result<WindowLog> {
    run.validate()?;
    world_cfg.validate()?;
    if net.n_inputs() != world_cfg.n_inputs() || net.n_actions() != N_ACTIONS {
        return Err(Error::argument(
            "world",
            format!("{} inputs", world_cfg.n_inputs()),
            &format!("the agent was built for {} inputs", net.n_inputs()),
        ));
    }
    if !(temperature.is_finite() && temperature >= 0.0) {
        return Err(Error::argument("temperature", temperature, "must be >= 0"));
    }
    let mut world = ContinuingWorld::new(world_cfg.clone(), run.continuing.clone(), seed)?;
    let mut rng = Rng::stream(seed, EXPLORATION_STREAM);
    let (mut obs, mut q, mut probs) = (
        vec![0.0; world_cfg.n_inputs()],
        vec![0.0; N_ACTIONS],
        vec![0.0; N_ACTIONS],
    );
    let cap = usize::try_from(run.windows())
        .unwrap_or(usize::MAX)
        .min(1 << 26);
    let mut log = WindowLog::with_capacity(cap);
    for step in 0..run.steps {
        if step % run.window == 0 {
            log.open(temperature);
        }
        world.observe(&mut obs);
        net.forward(&obs, &mut q);
        let a = select_action(&q, temperature, &mut rng, &mut probs);
        let s = world.step(a)?;
        log.record(&s, 0);
    }
    Ok(log)
}
