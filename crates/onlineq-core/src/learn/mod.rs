//! The learners: Q-function networks, eligibility traces, the three update rules of the paper
//! (standard Q-learning eq. 5, MCQ-L eq. 9, Q(λ) eq. 12) and Expected SARSA(λ), the on-line
//! algorithms of Figs. 1–2, Lin's backward replay (eqs. 6–7), Boltzmann exploration (eq. 15) and
//! ε-greedy, behind the step-level [`Agent`].
//!
//! See `docs/algorithms.md` for the map from every equation and step to the code.

pub mod agent;
pub mod config;
pub mod exploration;
pub mod fields;
pub mod net;
mod online;
mod replay;
mod traces;

pub use agent::Agent;
pub use config::{
    AgentConfig, Architecture, Mode, Output, PrevQ, ReplayTargets, ReplayUpdates, Rule, StepSize,
    AGENT_FIELDS,
};
pub use exploration::{
    boltzmann_probabilities, epsilon_greedy_probabilities, greedy_action, select_action,
    select_epsilon_greedy, Policy,
};
pub use net::QNet;
