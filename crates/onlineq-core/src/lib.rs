//! onlineq-core: the robot world and the on-line connectionist Q-learners of
//! Rummery & Niranjan (1994), *On-line Q-learning using connectionist systems*.
//!
//! Pure Rust, no Python: [`world`] is the simulated mobile robot of §5.1–5.2, [`learn`] the
//! Q-function networks, update rules (eqs. 5, 9, 12), on-line algorithms (Figs. 1, 2) and backward
//! replay (eqs. 6, 7), and [`train`] runs a whole training run of many trials; [`anatomy`]
//! classifies a frozen robot's crashes and time-outs, [`train_continuing`] learns and
//! tests in the continuing world of §7 ([`world::continuing`]).
#![deny(unsafe_code)]

pub mod anatomy;
pub mod bench;
pub mod columns;
pub mod error;
pub mod fastmath;
pub mod learn;
pub mod rng;
pub mod train;
pub mod train_continuing;
pub mod world;

pub use error::Error;

/// The continuing run loop under its former name (`onlineq_core::continuing::train`, ...).
pub use train_continuing as continuing;
