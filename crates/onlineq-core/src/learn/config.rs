//! The learner's typed configuration: update rule, mode, network architecture, output unit and
//! parameters, and the options beyond the paper (momentum, ObGD steps, `prev_q`, replay targets).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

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

/// The configuration of a learning agent.
///
/// Defaults: on-line MCQ-L, separate 26-3-1 networks for 6 actions with sigmoid units and biases,
/// η = 1, λ = 0.5, γ = 0.99, initial weights uniform in (−0.1, 0.1); no momentum, fixed steps,
/// `prev_q` = selection, replay targets = current (the paper's algorithms as printed).
///
/// # References
/// §5.2 (26 inputs, 3 hidden units, 6 actions, γ = 0.99), Fig. 8 (η = 1.0, λ = 0.5), eqs. 5, 9, 12.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AgentConfig {
    /// Update rule (eq. 5, 9 or 12).
    pub rule: Rule,
    /// On-line (Figs. 1–2) or backward replay (eqs. 6–7).
    pub mode: Mode,
    /// Network architecture (§3).
    pub architecture: Architecture,
    /// Learning constant η, finite and > 0.
    pub eta: f64,
    /// TD parameter λ in [0, 1].
    pub lam: f64,
    /// Discount factor γ in [0, 1].
    pub gamma: f64,
    /// Number of network inputs (26 in the robot task).
    pub n_inputs: usize,
    /// Number of hidden units per network (3 in the robot task).
    pub n_hidden: usize,
    /// Number of actions |A| (6 in the robot task).
    pub n_actions: usize,
    /// Initial weights are drawn uniformly from (−init_range, init_range); finite, >= 0.
    pub init_range: f64,
    /// The output unit (eq. 16's sigmoid, or linear).
    pub output: Output,
    /// Whether every unit has a bias weight (eq. 17's `o_j = 1` input).
    pub bias: bool,
    /// Momentum μ in [0, 1) of the replayed updates (§6.2); replay only, 0 = eq. 6 as printed.
    pub momentum: f64,
    /// Step size of the on-line single-trace rules (Fig. 1 step 4): η, or ObGD's bound.
    pub step_size: StepSize,
    /// κ > 0 of the ObGD step (used with `step_size = obgd`).
    pub kappa: f64,
    /// Which `Q_{t−1}` enters Fig. 1/2 step 4 (on-line only).
    pub prev_q: PrevQ,
    /// Which weights give the values inside eq. 7 (replay only).
    pub replay_targets: ReplayTargets,
}

impl Default for AgentConfig {
    fn default() -> Self {
        AgentConfig {
            rule: Rule::Mcql,
            mode: Mode::Online,
            architecture: Architecture::Separate,
            eta: 1.0,
            lam: 0.5,
            gamma: 0.99,
            n_inputs: 26,
            n_hidden: 3,
            n_actions: 6,
            init_range: 0.1,
            output: Output::Sigmoid,
            bias: true,
            momentum: 0.0,
            step_size: StepSize::Fixed,
            kappa: DEFAULT_KAPPA,
            prev_q: PrevQ::Selection,
            replay_targets: ReplayTargets::Current,
        }
    }
}

/// The default κ of the ObGD step: 2, the value of Elsayed, Vasan & Mahmood (2024) for their
/// stream Q(λ) and stream AC.
pub const DEFAULT_KAPPA: f64 = 2.0;

/// Largest number of network parameters a config may ask for (1 GiB of f64 per vector).
const MAX_PARAMS: usize = 1 << 27;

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
        if !(self.eta.is_finite() && self.eta > 0.0) {
            return Err(Error::config(
                "agent.eta",
                self.eta,
                "must be finite and > 0",
            ));
        }
        unit_interval("agent.lam", self.lam)?;
        unit_interval("agent.gamma", self.gamma)?;
        at_least_one("agent.n_inputs", self.n_inputs)?;
        at_least_one("agent.n_hidden", self.n_hidden)?;
        at_least_one("agent.n_actions", self.n_actions)?;
        if !(self.init_range.is_finite() && self.init_range >= 0.0) {
            return Err(Error::config(
                "agent.init_range",
                self.init_range,
                "must be finite and >= 0",
            ));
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
    /// The options beyond the paper: ranges, and the combinations they are defined for. An
    /// option that has no effect in the chosen mode is an error unless it is at its default.
    fn validate_options(&self) -> Result<()> {
        if !(0.0..1.0).contains(&self.momentum) {
            return Err(Error::config(
                "agent.momentum",
                self.momentum,
                "must be in [0, 1)",
            ));
        }
        if !(self.kappa.is_finite() && self.kappa > 0.0) {
            return Err(Error::config(
                "agent.kappa",
                self.kappa,
                "must be finite and > 0",
            ));
        }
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

fn unit_interval(field: &str, v: f64) -> Result<()> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(Error::config(field, v, "must be in [0, 1]"))
    }
}

fn at_least_one(field: &str, v: usize) -> Result<()> {
    if v >= 1 {
        Ok(())
    } else {
        Err(Error::config(field, v, "must be >= 1"))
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

#[cfg(test)]
mod tests {
    use super::*;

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
        assert_eq!("EXPECTED".parse::<Rule>().unwrap(), Rule::Expected);
        for (bad, field) in [
            ("x".parse::<Output>().unwrap_err(), "agent.output"),
            ("x".parse::<StepSize>().unwrap_err(), "agent.step_size"),
            ("x".parse::<PrevQ>().unwrap_err(), "agent.prev_q"),
            (
                "x".parse::<ReplayTargets>().unwrap_err(),
                "agent.replay_targets",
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
