//! The learners: Q-function networks, eligibility traces, the three update rules (standard
//! Q-learning eq. 5, MCQ-L eq. 9, Q(λ) eq. 12), the on-line algorithms of Figs. 1–2, Lin's
//! backward replay (eqs. 6–7) and Boltzmann exploration (eq. 15), behind the step-level [`Agent`].
//!
//! See `docs/algorithms.md` for the map from every equation and step to the code.

pub mod agent;
pub mod config;
pub mod exploration;
pub mod net;
mod online;
mod replay;
mod traces;

pub use agent::Agent;
pub use config::{AgentConfig, Architecture, Mode, Rule};
pub use exploration::{boltzmann_probabilities, greedy_action, select_action};
pub use net::QNet;
