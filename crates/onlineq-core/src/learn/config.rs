//! The learner's typed configuration: update rule, mode, network architecture, output unit and
//! parameters, and the options beyond the paper (momentum, ObGD steps, `prev_q`, replay targets,
//! summed or repeated replay).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::learn::fields::{at, beyond, names, FieldKind, FieldSpec, FieldValue};

/// The update rule that turns a transition into a temporal-difference error.
///
/// # References
/// §3.1 eq. 5 (`Standard`, with λ cut on non-greedy actions), §3.2 eq. 9 (`Mcql`, MCQ-L / SARSA),
/// §3.3 eq. 12 (`Qlambda`, Peng & Williams' Q(λ)); eq. 10 and Sutton & Barto (2018) §12.9
/// (`Expected`, Expected SARSA(λ), Rummery's "summation Q-learning").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Rule {
    /// Standard connectionist Q-learning: target `max_a Q(x_{t+1}, a)`, eligibilities reset
    /// whenever a non-greedy action is taken.
    Standard,
    /// Modified Connectionist Q-Learning (SARSA): target `Q(x_{t+1}, a_{t+1})` of the action taken.
    Mcql,
    /// Q(λ): one-step Q-learning error on `∇Q_t` plus greedy-difference error on the traces.
    Qlambda,
    /// Expected SARSA(λ): target `Σ_a π(a|x_{t+1}) Q(x_{t+1}, a)` with π the probabilities with
    /// which `a_{t+1}` was drawn; the trace is never cut.
    Expected,
}

/// When the weights are updated: at every step, or backwards at the end of each trial.
///
/// # References
/// §4 Figs. 1–2 (`Online`), §3.1 eqs. 6–7 (`Replay`, Lin's backward replay).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// On-line updates with eligibility traces during the trial (Fig. 1 / Fig. 2).
    Online,
    /// Store the trial's state-action pairs and replay them backwards at its end (eqs. 6–7).
    Replay,
}

/// How the Q-function is represented by networks.
///
/// # References
/// §3 (one network per action, following Lin 1992, or one network with |A| outputs) and §5.2
/// (6 networks of 26-3-1 in the experiments); `Linear` is beyond the paper (no hidden layer).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Architecture {
    /// One single-output network per action (the paper's choice; the default).
    Separate,
    /// One network whose hidden layer is shared by |A| outputs.
    Shared,
    /// No hidden layer: `Q(x, a) = f(w_a · x + b_a)` (`n_hidden` is ignored). With one-hot inputs,
    /// no bias and a linear output this is exactly a table.
    Linear,
}

/// The output unit of every network: the paper's sigmoid, or the identity.
///
/// # References
/// eq. 16 and §5.2 (sigmoid outputs, Q in (0, 1)); `Linear` is beyond the paper (Q in ℝ, as
/// returns of −1 per step need).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Output {
    /// `Q = f(σ)`, f(σ) = 1/(1 + e^(−σ)) (the paper's; the default).
    Sigmoid,
    /// `Q = σ`.
    Linear,
}

/// The step size of an on-line update (Fig. 1 step 4).
///
/// # References
/// Fig. 1 step 4 (`Fixed`: η); Elsayed, Vasan & Mahmood (2024), "Streaming deep reinforcement
/// learning finally works", Algorithm 1 (`Obgd`, the overshooting-bounded step).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StepSize {
    /// α = η at every update (the paper's; the default).
    Fixed,
    /// α = min(η, 1 / (κ · max(|δ|, 1) · ‖e‖₁)) for the trace e the update multiplies.
    Obgd,
}

/// Which `Q_{t−1}` is subtracted in Fig. 1 step 4 (and `Q_{t−1}`, `max_a Q_{t−1}` in Fig. 2 step 4).
///
/// # References
/// Fig. 1 step 4, Fig. 2 step 4, §4 ("the last Q-function value Q_t ... stored").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PrevQ {
    /// The value stored when `a_{t−1}` was selected, computed with w_{t−2} (as printed; the
    /// default).
    Selection,
    /// The same `Q(x_{t−1}, a_{t−1})` recomputed with w_{t−1}, after the update of step t − 1.
    Updated,
}

/// Which weights the values inside eq. 7 come from during backward replay.
///
/// # References
/// §3.1 eqs. 6–7 (open: the replay's current weights, or the trial's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReplayTargets {
    /// `V_{t+1}` with the weights as the replay has already updated them (the default).
    Current,
    /// `V_{t+1}` with the weights the trial ended with, before any replayed update.
    Frozen,
}

/// How the replayed updates of eq. 6 are applied at the end of a trial.
///
/// # References
/// §3.1 eqs. 6–7 (one update per stored pair, presented backwards); §6.2 ("updated using
/// supervised learning based on the final reward": one step on the trial's summed squared
/// error, issue 30).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReplayUpdates {
    /// One eq. 6 update per pair, t = T−1 … 0, each applied at once (the default).
    Sequential,
    /// Every Q'_t (eq. 7), Q_t and ∇Q_t from the trial's end weights; the T updates of eq. 6
    /// summed and applied once: `Δw = η Σ_t (Q'_t − Q_t) ∇Q_t`.
    Summed,
}

/// Generates [`AgentConfig`], its [`Default`], its field table [`AGENT_FIELDS`] and
/// [`AgentConfig::value_of`] from one list: each field once, with its rustdoc, its type, its
/// default, its values and limits, whether a `TrainConfig` has it, and its one-line help.
macro_rules! agent_config {
    (
        $(#[$meta:meta])*
        pub struct AgentConfig {
            $(
                $(#[doc = $doc:literal])*
                $name:ident: $ty:ty = $default:expr, $kind:expr, train: $train:literal, $help:literal;
            )*
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct AgentConfig {
            $( $(#[doc = $doc])* pub $name: $ty, )*
        }

        impl Default for AgentConfig {
            fn default() -> Self {
                AgentConfig { $( $name: $default, )* }
            }
        }

        /// Every field of [`AgentConfig`], in its order: the one table of the learner's
        /// options (names, values, limits, help) that the checks, the Python models, the
        /// command line and the docs take them from.
        pub const AGENT_FIELDS: &[FieldSpec] = &[
            $( FieldSpec { name: stringify!($name), kind: $kind, train: $train, help: $help }, )*
        ];

        impl AgentConfig {
            /// The value of the field `name` (one of [`AGENT_FIELDS`]); None for another name.
            pub fn value_of(&self, name: &str) -> Option<FieldValue> {
                match name {
                    $( stringify!($name) => Some(FieldValue::from(self.$name)), )*
                    _ => None,
                }
            }
        }
    };
}

const UNIT: FieldKind = FieldKind::Float {
    min: at(0.0),
    max: at(1.0),
};
const COUNT: FieldKind = FieldKind::Int { min: 1, max: None };

agent_config! {
    /// The configuration of a learning agent.
    ///
    /// Defaults: on-line MCQ-L, separate 26-3-1 networks for 6 actions with sigmoid units and
    /// biases, η = 1, λ = 0.5, γ = 0.99, initial weights uniform in (−0.1, 0.1); no momentum,
    /// fixed steps, `prev_q` = selection, replay targets = current (the paper's algorithms as
    /// printed). **Adding an option** is one entry here (its type, default, limits and help) and
    /// its use; Python's `LearnerConfig`, `TrainConfig`, `Agent`, the command line and the docs'
    /// table follow from [`AGENT_FIELDS`].
    ///
    /// # References
    /// §5.2 (26 inputs, 3 hidden units, 6 actions, γ = 0.99), Fig. 8 (η = 1.0, λ = 0.5), eqs. 5,
    /// 9, 12.
    pub struct AgentConfig {
        /// Update rule (eq. 5, 9 or 12, or Expected SARSA(λ)).
        rule: Rule = Rule::Mcql, FieldKind::Choice(&RULE_NAMES), train: true,
            "update rule: standard (eq. 5), mcql (eq. 9), qlambda (eq. 12), expected (Expected SARSA(lambda))";
        /// On-line (Figs. 1–2) or backward replay (eqs. 6–7).
        mode: Mode = Mode::Online, FieldKind::Choice(&MODE_NAMES), train: true,
            "online (Fig. 1/2) or replay (Lin, eqs. 6-7)";
        /// Network architecture (§3).
        architecture: Architecture = Architecture::Separate,
            FieldKind::Choice(&ARCHITECTURE_NAMES), train: true,
            "one net per action, one shared net, or linear (no hidden layer)";
        /// Learning constant η (Fig. 1 step 4), in (0, 10⁶].
        eta: f64 = 1.0, FieldKind::Float { min: beyond(0.0), max: at(1e6) }, train: true,
            "learning rate eta";
        /// TD parameter λ in [0, 1] (eq. 13).
        lam: f64 = 0.5, UNIT, train: true, "TD parameter lambda";
        /// Discount factor γ in [0, 1].
        gamma: f64 = 0.99, UNIT, train: true, "discount factor gamma";
        /// Number of network inputs (26 in the robot task; a run takes its world's).
        n_inputs: usize = 26, COUNT, train: false, "inputs of the network (26 in the paper)";
        /// Number of hidden units per network (3 in the robot task), in 1..=4096.
        n_hidden: usize = 3, FieldKind::Int { min: 1, max: Some(4096) }, train: true,
            "hidden units per network";
        /// Number of actions |A| (6 in the robot task; a run has the world's 6).
        n_actions: usize = 6, COUNT, train: false, "actions, one output each (6 in the paper)";
        /// Initial weights are drawn uniformly from (−init_range, init_range), in [0, 100].
        init_range: f64 = 0.1, FieldKind::Float { min: at(0.0), max: at(100.0) }, train: true,
            "initial weights U(-r, r)";
        /// The output unit (eq. 16's sigmoid, or linear).
        output: Output = Output::Sigmoid, FieldKind::Choice(&OUTPUT_NAMES), train: true,
            "output unit: sigmoid (the paper's, Q in (0, 1)) or linear";
        /// Whether every unit has a bias weight (eq. 17's `o_j = 1` input).
        bias: bool = true, FieldKind::Bool, train: true, "every unit has a bias weight";
        /// Momentum μ in [0, 1) of the replayed updates (§6.2); replay only, 0 = eq. 6 as printed.
        momentum: f64 = 0.0, FieldKind::Float { min: at(0.0), max: beyond(1.0) }, train: true,
            "momentum mu of the replayed updates (replay only, 6.2)";
        /// Step size of the on-line single-trace rules (Fig. 1 step 4): η, or ObGD's bound.
        step_size: StepSize = StepSize::Fixed, FieldKind::Choice(&STEP_SIZE_NAMES), train: true,
            "on-line step: fixed eta, or obgd (overshooting-bounded, Elsayed et al. 2024; standard/mcql/expected)";
        /// κ of the ObGD step (used with `step_size = obgd`), in (0, 10¹²].
        kappa: f64 = DEFAULT_KAPPA, FieldKind::Float { min: beyond(0.0), max: at(1e12) },
            train: true, "kappa of the obgd step";
        /// Which `Q_{t−1}` enters Fig. 1/2 step 4 (on-line only).
        prev_q: PrevQ = PrevQ::Selection, FieldKind::Choice(&PREV_Q_NAMES), train: true,
            "Q_{t-1} in Fig. 1/2 step 4: as stored at selection, or updated (recomputed with w_{t-1}); on-line only";
        /// Which weights give the values inside eq. 7 (replay only).
        replay_targets: ReplayTargets = ReplayTargets::Current,
            FieldKind::Choice(&REPLAY_TARGET_NAMES), train: true,
            "eq. 7's values from the replay's current weights, or frozen at the trial's end; replay only";
        /// How eq. 6's replayed updates are applied (replay only): one per pair in backward order,
        /// or summed over the trial at its end weights and applied once.
        replay_updates: ReplayUpdates = ReplayUpdates::Sequential,
            FieldKind::Choice(&REPLAY_UPDATE_NAMES), train: true,
            "eq. 6 per pair in backward order (sequential), or summed over the trial at its end weights and applied once (summed); replay only";
        /// How many times the sequential replay walks the trial (replay only), in 1..=100.
        replay_passes: usize = 1, FieldKind::Int { min: 1, max: Some(MAX_REPLAY_PASSES as u64) },
            train: true, "sequential backward replays of each trial (Lin's lessons replayed N times); replay only";
    }
}

/// [`AGENT_FIELDS`] as JSON (see [`crate::learn::fields::FieldSpec::to_json`]), each default
/// read from `AgentConfig::default()`: what `onlineq._core.learner_fields_json()` returns.
pub fn agent_fields_json() -> serde_json::Value {
    let defaults = serde_json::to_value(AgentConfig::default()).expect("a config serialises");
    crate::learn::fields::fields_json(AGENT_FIELDS, &defaults)
}

/// The default κ of the ObGD step: 2, the value of Elsayed, Vasan & Mahmood (2024) for their
/// stream Q(λ) and stream AC.
pub const DEFAULT_KAPPA: f64 = 2.0;

/// Largest `replay_passes`: each pass is a full backward replay of the trial.
pub const MAX_REPLAY_PASSES: usize = 100;

/// Largest number of network parameters a config may ask for (1 GiB of f64 per vector).
pub const MAX_PARAMS: usize = 1 << 27;

/// Number of parameters of a network, or `None` if it overflows `usize`.
///
/// # References
/// Appendix A (eqs. 16–17: one weight per connection, biases on hidden and output units unless
/// `bias` is false); `Linear` has no hidden layer (`n_hidden` is ignored).
pub fn checked_n_params(
    arch: Architecture,
    bias: bool,
    n_inputs: usize,
    n_hidden: usize,
    n_actions: usize,
) -> Option<usize> {
    let b = usize::from(bias);
    if arch == Architecture::Linear {
        return n_actions.checked_mul(n_inputs.checked_add(b)?);
    }
    let nets = match arch {
        Architecture::Shared => 1,
        _ => n_actions,
    };
    let hidden = nets
        .checked_mul(n_hidden)?
        .checked_mul(n_inputs.checked_add(b)?)?;
    let out = n_actions.checked_mul(n_hidden.checked_add(b)?)?;
    hidden.checked_add(out)
}

impl AgentConfig {
    /// Checks every field; the error names the field (`agent.eta`, ...) and its allowed range.
    ///
    /// # References
    /// eqs. 5, 9, 12 (η, λ, γ), §5.2 (network sizes).
    pub fn validate(&self) -> Result<()> {
        for f in AGENT_FIELDS {
            let v = self
                .value_of(f.name)
                .expect("every field of the table has a value");
            f.check("agent.", v)?;
        }
        self.validate_options()?;
        match checked_n_params(
            self.architecture,
            self.bias,
            self.n_inputs,
            self.n_hidden,
            self.n_actions,
        ) {
            Some(n) if n <= MAX_PARAMS => Ok(()),
            _ => Err(Error::config(
                "agent.n_hidden",
                self.n_hidden,
                &format!("network too large: the number of parameters must be <= {MAX_PARAMS}"),
            )),
        }
    }
}

impl AgentConfig {
    /// The cross-field rules: the combinations the options are defined for (each field's own
    /// range is in [`AGENT_FIELDS`]). An option that has no effect in the chosen mode is an error
    /// unless it is at its default, and ObGD needs a single trace.
    fn validate_options(&self) -> Result<()> {
        let online = self.mode == Mode::Online;
        if self.momentum != 0.0 && online {
            return Err(Error::config(
                "agent.momentum",
                self.momentum,
                "momentum applies to the replayed updates (mode = replay); it must be 0 on-line",
            ));
        }
        if self.replay_targets != ReplayTargets::Current && online {
            return Err(Error::config(
                "agent.replay_targets",
                self.replay_targets,
                "replay_targets applies to backward replay (mode = replay); it must be 'current' on-line",
            ));
        }
        if self.replay_updates != ReplayUpdates::Sequential && online {
            return Err(Error::config(
                "agent.replay_updates",
                self.replay_updates,
                "replay_updates applies to backward replay (mode = replay); it must be 'sequential' on-line",
            ));
        }
        if self.replay_passes != 1 && online {
            return Err(Error::config(
                "agent.replay_passes",
                self.replay_passes,
                "replay_passes applies to backward replay (mode = replay); it must be 1 on-line",
            ));
        }
        if self.replay_updates == ReplayUpdates::Summed {
            if self.replay_passes != 1 {
                return Err(Error::config(
                    "agent.replay_passes",
                    self.replay_passes,
                    "replay_passes repeats the sequential replay; with replay_updates = 'summed' it must be 1",
                ));
            }
            if self.replay_targets != ReplayTargets::Current {
                return Err(Error::config(
                    "agent.replay_targets",
                    self.replay_targets,
                    "with replay_updates = 'summed' every value comes from the trial's end weights already; it must be 'current'",
                ));
            }
        }
        if self.prev_q != PrevQ::Selection && !online {
            return Err(Error::config(
                "agent.prev_q",
                self.prev_q,
                "prev_q applies to the on-line algorithms (mode = online); replay recomputes Q_t (eq. 6), so it must be 'selection'",
            ));
        }
        if self.step_size == StepSize::Obgd {
            if !online {
                return Err(Error::config(
                    "agent.step_size",
                    self.step_size,
                    "obgd bounds the on-line step of Fig. 1 (mode = online); replay takes 'fixed'",
                ));
            }
            if self.rule == Rule::Qlambda {
                return Err(Error::config(
                    "agent.step_size",
                    self.step_size,
                    "obgd is defined for the single-trace rules (standard, mcql, expected); Q(λ)'s update has two error terms (eq. 12): use 'fixed'",
                ));
            }
        }
        Ok(())
    }
}

/// Parses `s` (ASCII case-insensitive) as one of `names`, or names the allowed values.
fn parse_named<T: Copy>(field: &str, what: &str, s: &str, names: &[(&str, T)]) -> Result<T> {
    for &(name, v) in names {
        if s.eq_ignore_ascii_case(name) {
            return Ok(v);
        }
    }
    let allowed: Vec<&str> = names.iter().map(|&(n, _)| n).collect();
    Err(Error::config(
        field,
        s,
        &format!(
            "unknown {what} '{s}': expected one of {}",
            allowed.join(", ")
        ),
    ))
}

const RULES: [(&str, Rule); 4] = [
    ("standard", Rule::Standard),
    ("mcql", Rule::Mcql),
    ("qlambda", Rule::Qlambda),
    ("expected", Rule::Expected),
];
const MODES: [(&str, Mode); 2] = [("online", Mode::Online), ("replay", Mode::Replay)];
const ARCHITECTURES: [(&str, Architecture); 3] = [
    ("separate", Architecture::Separate),
    ("shared", Architecture::Shared),
    ("linear", Architecture::Linear),
];
const OUTPUTS: [(&str, Output); 2] = [("sigmoid", Output::Sigmoid), ("linear", Output::Linear)];
const STEP_SIZES: [(&str, StepSize); 2] = [("fixed", StepSize::Fixed), ("obgd", StepSize::Obgd)];
const PREV_QS: [(&str, PrevQ); 2] = [("selection", PrevQ::Selection), ("updated", PrevQ::Updated)];
const REPLAY_TARGETS: [(&str, ReplayTargets); 2] = [
    ("current", ReplayTargets::Current),
    ("frozen", ReplayTargets::Frozen),
];

const RULE_NAMES: [&str; 4] = names(&RULES);
const MODE_NAMES: [&str; 2] = names(&MODES);
const ARCHITECTURE_NAMES: [&str; 3] = names(&ARCHITECTURES);
const OUTPUT_NAMES: [&str; 2] = names(&OUTPUTS);
const STEP_SIZE_NAMES: [&str; 2] = names(&STEP_SIZES);
const PREV_Q_NAMES: [&str; 2] = names(&PREV_QS);
const REPLAY_TARGET_NAMES: [&str; 2] = names(&REPLAY_TARGETS);
const REPLAY_UPDATES: [(&str, ReplayUpdates); 2] = [
    ("sequential", ReplayUpdates::Sequential),
    ("summed", ReplayUpdates::Summed),
];
const REPLAY_UPDATE_NAMES: [&str; 2] = names(&REPLAY_UPDATES);

fn name_of<T: PartialEq + Copy>(v: T, names: &[(&'static str, T)]) -> &'static str {
    names
        .iter()
        .find(|&&(_, x)| x == v)
        .map_or("?", |&(n, _)| n)
}

/// `FromStr` (case-insensitive, naming the field on error) and `Display` from a name table.
macro_rules! named_enum {
    ($t:ty, $table:expr, $field:literal, $what:literal) => {
        impl FromStr for $t {
            type Err = Error;
            fn from_str(s: &str) -> Result<Self> {
                parse_named($field, $what, s, &$table)
            }
        }

        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(name_of(*self, &$table))
            }
        }

        impl From<$t> for FieldValue {
            fn from(v: $t) -> Self {
                FieldValue::Name(name_of(v, &$table))
            }
        }
    };
}

named_enum!(Rule, RULES, "agent.rule", "rule");
named_enum!(Mode, MODES, "agent.mode", "mode");
named_enum!(
    Architecture,
    ARCHITECTURES,
    "agent.architecture",
    "architecture"
);
named_enum!(Output, OUTPUTS, "agent.output", "output");
named_enum!(StepSize, STEP_SIZES, "agent.step_size", "step_size");
named_enum!(PrevQ, PREV_QS, "agent.prev_q", "prev_q");
named_enum!(
    ReplayTargets,
    REPLAY_TARGETS,
    "agent.replay_targets",
    "replay_targets"
);
named_enum!(
    ReplayUpdates,
    REPLAY_UPDATES,
    "agent.replay_updates",
    "replay_updates"
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_field_table_is_the_configs_fields_in_order_with_their_defaults() {
        let json = serde_json::to_value(AgentConfig::default()).unwrap();
        let keys: Vec<&str> = json
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        let mut sorted: Vec<&str> = AGENT_FIELDS.iter().map(|f| f.name).collect();
        sorted.sort_unstable();
        assert_eq!(
            keys, sorted,
            "serde_json's map is sorted; the table has every field once"
        );
        let table = agent_fields_json();
        let rows = table.as_array().unwrap();
        assert_eq!(rows.len(), AGENT_FIELDS.len());
        assert_eq!(rows[3]["name"], "eta");
        assert_eq!(rows[3]["default"], 1.0);
        assert_eq!(rows[3]["min_inclusive"], false);
        assert_eq!(rows[14]["name"], "kappa");
        assert_eq!(rows[14]["default"], DEFAULT_KAPPA);
        assert_eq!(rows[0]["choices"], serde_json::json!(RULE_NAMES));
        let shape: Vec<&str> = AGENT_FIELDS
            .iter()
            .filter(|f| !f.train)
            .map(|f| f.name)
            .collect();
        assert_eq!(shape, ["n_inputs", "n_actions"]);
        let c = AgentConfig::default();
        assert_eq!(c.value_of("kappa"), Some(FieldValue::Float(DEFAULT_KAPPA)));
        assert_eq!(c.value_of("rule"), Some(FieldValue::Name("mcql")));
        assert_eq!(c.value_of("nope"), None);
    }

    #[test]
    fn the_tables_limits_are_checked() {
        for (field, c) in [
            (
                "agent.eta",
                AgentConfig {
                    eta: 2e6,
                    ..Default::default()
                },
            ),
            (
                "agent.n_hidden",
                AgentConfig {
                    n_hidden: 4097,
                    ..Default::default()
                },
            ),
            (
                "agent.init_range",
                AgentConfig {
                    init_range: 100.5,
                    ..Default::default()
                },
            ),
            (
                "agent.kappa",
                AgentConfig {
                    kappa: 2e12,
                    ..Default::default()
                },
            ),
        ] {
            match c.validate() {
                Err(Error::Config { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: expected a config error, got {other:?}"),
            }
        }
        AgentConfig {
            eta: 1e6,
            n_hidden: 4096,
            init_range: 100.0,
            kappa: 1e12,
            ..Default::default()
        }
        .validate()
        .unwrap();
    }

    #[test]
    fn defaults_are_the_papers_and_valid() {
        let c = AgentConfig::default();
        assert_eq!(c.rule, Rule::Mcql);
        assert_eq!((c.n_inputs, c.n_hidden, c.n_actions), (26, 3, 6));
        assert_eq!(c.gamma, 0.99);
        c.validate().unwrap();
    }

    #[test]
    fn each_bad_field_is_named() {
        let cases: Vec<(&str, AgentConfig)> = vec![
            (
                "agent.eta",
                AgentConfig {
                    eta: 0.0,
                    ..Default::default()
                },
            ),
            (
                "agent.eta",
                AgentConfig {
                    eta: f64::INFINITY,
                    ..Default::default()
                },
            ),
            (
                "agent.lam",
                AgentConfig {
                    lam: 1.5,
                    ..Default::default()
                },
            ),
            (
                "agent.lam",
                AgentConfig {
                    lam: f64::NAN,
                    ..Default::default()
                },
            ),
            (
                "agent.gamma",
                AgentConfig {
                    gamma: -0.1,
                    ..Default::default()
                },
            ),
            (
                "agent.n_inputs",
                AgentConfig {
                    n_inputs: 0,
                    ..Default::default()
                },
            ),
            (
                "agent.n_hidden",
                AgentConfig {
                    n_hidden: 0,
                    ..Default::default()
                },
            ),
            (
                "agent.n_actions",
                AgentConfig {
                    n_actions: 0,
                    ..Default::default()
                },
            ),
            (
                "agent.init_range",
                AgentConfig {
                    init_range: -1.0,
                    ..Default::default()
                },
            ),
            (
                "agent.n_hidden",
                AgentConfig {
                    n_hidden: usize::MAX / 2,
                    ..Default::default()
                },
            ),
        ];
        for (field, c) in cases {
            match c.validate() {
                Err(Error::Config { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: expected a config error, got {other:?}"),
            }
        }
    }

    #[test]
    fn names_round_trip_and_unknown_names_list_the_allowed() {
        for (n, r) in RULES {
            assert_eq!(n.parse::<Rule>().unwrap(), r);
            assert_eq!(r.to_string(), n);
            assert_eq!(serde_json::to_string(&r).unwrap(), format!("\"{n}\""));
        }
        for (n, m) in MODES {
            assert_eq!(n.parse::<Mode>().unwrap(), m);
            assert_eq!(m.to_string(), n);
        }
        for (n, a) in ARCHITECTURES {
            assert_eq!(n.parse::<Architecture>().unwrap(), a);
            assert_eq!(a.to_string(), n);
        }
        let msg = "foo".parse::<Rule>().unwrap_err().to_string();
        assert!(
            msg.contains("unknown rule 'foo': expected one of standard, mcql, qlambda, expected"),
            "{msg}"
        );
        let msg = "x".parse::<Mode>().unwrap_err().to_string();
        assert!(msg.contains("expected one of online, replay"), "{msg}");
        let msg = "x".parse::<Architecture>().unwrap_err().to_string();
        assert!(
            msg.contains("expected one of separate, shared, linear"),
            "{msg}"
        );
        for (n, v) in OUTPUTS {
            assert_eq!(n.parse::<Output>().unwrap(), v);
            assert_eq!(v.to_string(), n);
        }
        for (n, v) in STEP_SIZES {
            assert_eq!(n.parse::<StepSize>().unwrap(), v);
            assert_eq!(v.to_string(), n);
        }
        for (n, v) in PREV_QS {
            assert_eq!(n.parse::<PrevQ>().unwrap(), v);
            assert_eq!(v.to_string(), n);
        }
        for (n, v) in REPLAY_TARGETS {
            assert_eq!(n.parse::<ReplayTargets>().unwrap(), v);
            assert_eq!(v.to_string(), n);
        }
        for (n, v) in REPLAY_UPDATES {
            assert_eq!(n.parse::<ReplayUpdates>().unwrap(), v);
            assert_eq!(v.to_string(), n);
        }
        assert_eq!("EXPECTED".parse::<Rule>().unwrap(), Rule::Expected);
        for (bad, field) in [
            ("x".parse::<Output>().unwrap_err(), "agent.output"),
            ("x".parse::<StepSize>().unwrap_err(), "agent.step_size"),
            ("x".parse::<PrevQ>().unwrap_err(), "agent.prev_q"),
            (
                "x".parse::<ReplayTargets>().unwrap_err(),
                "agent.replay_targets",
            ),
            (
                "x".parse::<ReplayUpdates>().unwrap_err(),
                "agent.replay_updates",
            ),
        ] {
            assert!(
                matches!(&bad, Error::Config { field: f, .. } if f == field),
                "{bad}"
            );
        }
    }

    #[test]
    fn options_beyond_the_paper_are_checked_and_tied_to_their_mode() {
        let online = AgentConfig::default();
        let replay = AgentConfig {
            mode: Mode::Replay,
            ..AgentConfig::default()
        };
        let cases: Vec<(&str, AgentConfig)> = vec![
            (
                "agent.momentum",
                AgentConfig {
                    momentum: 1.0,
                    ..replay.clone()
                },
            ),
            (
                "agent.momentum",
                AgentConfig {
                    momentum: -0.1,
                    ..replay.clone()
                },
            ),
            (
                "agent.momentum",
                AgentConfig {
                    momentum: f64::NAN,
                    ..replay.clone()
                },
            ),
            (
                "agent.momentum",
                AgentConfig {
                    momentum: 0.5,
                    ..online.clone()
                },
            ),
            (
                "agent.kappa",
                AgentConfig {
                    kappa: 0.0,
                    ..online.clone()
                },
            ),
            (
                "agent.kappa",
                AgentConfig {
                    kappa: -2.0,
                    ..online.clone()
                },
            ),
            (
                "agent.kappa",
                AgentConfig {
                    kappa: f64::INFINITY,
                    ..online.clone()
                },
            ),
            (
                "agent.step_size",
                AgentConfig {
                    step_size: StepSize::Obgd,
                    ..replay.clone()
                },
            ),
            (
                "agent.step_size",
                AgentConfig {
                    step_size: StepSize::Obgd,
                    rule: Rule::Qlambda,
                    ..online.clone()
                },
            ),
            (
                "agent.replay_targets",
                AgentConfig {
                    replay_targets: ReplayTargets::Frozen,
                    ..online.clone()
                },
            ),
            (
                "agent.prev_q",
                AgentConfig {
                    prev_q: PrevQ::Updated,
                    ..replay.clone()
                },
            ),
            (
                "agent.replay_updates",
                AgentConfig {
                    replay_updates: ReplayUpdates::Summed,
                    ..online.clone()
                },
            ),
            (
                "agent.replay_passes",
                AgentConfig {
                    replay_passes: 2,
                    ..online.clone()
                },
            ),
            (
                "agent.replay_passes",
                AgentConfig {
                    replay_passes: 0,
                    ..replay.clone()
                },
            ),
            (
                "agent.replay_passes",
                AgentConfig {
                    replay_passes: MAX_REPLAY_PASSES + 1,
                    ..replay.clone()
                },
            ),
            (
                "agent.replay_passes",
                AgentConfig {
                    replay_updates: ReplayUpdates::Summed,
                    replay_passes: 3,
                    ..replay.clone()
                },
            ),
            (
                "agent.replay_targets",
                AgentConfig {
                    replay_updates: ReplayUpdates::Summed,
                    replay_targets: ReplayTargets::Frozen,
                    ..replay.clone()
                },
            ),
        ];
        for (field, c) in cases {
            match c.validate() {
                Err(Error::Config { field: f, .. }) => assert_eq!(f, field, "{c:?}"),
                other => panic!("{field}: expected a config error, got {other:?}"),
            }
        }
        for ok in [
            AgentConfig {
                momentum: 0.9,
                replay_targets: ReplayTargets::Frozen,
                ..replay.clone()
            },
            AgentConfig {
                momentum: 0.9,
                replay_updates: ReplayUpdates::Summed,
                ..replay.clone()
            },
            AgentConfig {
                replay_targets: ReplayTargets::Frozen,
                replay_passes: MAX_REPLAY_PASSES,
                ..replay.clone()
            },
            AgentConfig {
                step_size: StepSize::Obgd,
                prev_q: PrevQ::Updated,
                rule: Rule::Expected,
                ..online.clone()
            },
            AgentConfig {
                architecture: Architecture::Linear,
                output: Output::Linear,
                bias: false,
                init_range: 0.0,
                ..online.clone()
            },
        ] {
            ok.validate().unwrap();
        }
    }

    #[test]
    fn serde_fills_defaults_and_rejects_unknown_fields() {
        let c: AgentConfig = serde_json::from_str(r#"{"rule":"qlambda","eta":2.0}"#).unwrap();
        assert_eq!(c.rule, Rule::Qlambda);
        assert_eq!(c.eta, 2.0);
        assert_eq!(c.lam, 0.5);
        assert!(serde_json::from_str::<AgentConfig>(r#"{"etaa":2.0}"#).is_err());
        assert!(serde_json::from_str::<AgentConfig>(r#"{"rule":"Sarsa"}"#).is_err());
    }
}
