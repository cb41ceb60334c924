//! The learner's typed configuration: update rule, mode, network architecture and parameters.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::learn::net;

/// The update rule that turns a transition into a temporal-difference error.
///
/// # References
/// §3.1 eq. 5 (`Standard`, with λ cut on non-greedy actions), §3.2 eq. 9 (`Mcql`, MCQ-L / SARSA),
/// §3.3 eq. 12 (`Qlambda`, Peng & Williams' Q(λ)).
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
/// (6 networks of 26-3-1 in the experiments).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Architecture {
    /// One single-output network per action (the paper's choice; the default).
    Separate,
    /// One network whose hidden layer is shared by |A| outputs.
    Shared,
}

/// The configuration of a learning agent.
///
/// Defaults: on-line MCQ-L, separate 26-3-1 networks for 6 actions, η = 1, λ = 0.5, γ = 0.99,
/// initial weights uniform in (−0.1, 0.1).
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
        }
    }
}

/// Largest number of network parameters a config may ask for (1 GiB of f64 per vector).
const MAX_PARAMS: usize = 1 << 27;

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
        match net::checked_n_params(
            self.architecture,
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

const RULES: [(&str, Rule); 3] = [
    ("standard", Rule::Standard),
    ("mcql", Rule::Mcql),
    ("qlambda", Rule::Qlambda),
];
const MODES: [(&str, Mode); 2] = [("online", Mode::Online), ("replay", Mode::Replay)];
const ARCHITECTURES: [(&str, Architecture); 2] = [
    ("separate", Architecture::Separate),
    ("shared", Architecture::Shared),
];

fn name_of<T: PartialEq + Copy>(v: T, names: &[(&'static str, T)]) -> &'static str {
    names
        .iter()
        .find(|&&(_, x)| x == v)
        .map_or("?", |&(n, _)| n)
}

impl FromStr for Rule {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        parse_named("agent.rule", "rule", s, &RULES)
    }
}

impl FromStr for Mode {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        parse_named("agent.mode", "mode", s, &MODES)
    }
}

impl FromStr for Architecture {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        parse_named("agent.architecture", "architecture", s, &ARCHITECTURES)
    }
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(name_of(*self, &RULES))
    }
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(name_of(*self, &MODES))
    }
}

impl fmt::Display for Architecture {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(name_of(*self, &ARCHITECTURES))
    }
}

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
            msg.contains("unknown rule 'foo': expected one of standard, mcql, qlambda"),
            "{msg}"
        );
        let msg = "x".parse::<Mode>().unwrap_err().to_string();
        assert!(msg.contains("expected one of online, replay"), "{msg}");
        let msg = "x".parse::<Architecture>().unwrap_err().to_string();
        assert!(msg.contains("expected one of separate, shared"), "{msg}");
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
