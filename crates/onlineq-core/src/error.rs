//! The one error type of the core crate. Messages name the field and the allowed range.

/// Everything that can go wrong in onlineq-core.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum Error {
    /// A configuration value is out of range or inconsistent.
    #[error("invalid config: {field} = {value}: {expected}")]
    Config {
        /// Dotted name of the field, e.g. `world.robot_radius`.
        field: String,
        /// The value given, as text.
        value: String,
        /// What was expected, e.g. `must be in (0, room_size/2)`.
        expected: String,
    },
    /// An argument of a call is invalid (an action out of range, an observation with NaN, ...).
    #[error("invalid argument: {field} = {value}: {expected}")]
    Argument {
        /// Name of the argument.
        field: String,
        /// The value given, as text.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// A call made in the wrong state (e.g. `step` before `begin`).
    #[error("invalid state: {0}")]
    State(String),
    /// The room generator could not place the robot and the goal.
    #[error("room generation failed: {0}")]
    Generation(String),
}

impl Error {
    /// Shorthand for a [`Error::Config`].
    pub fn config(field: &str, value: impl std::fmt::Display, expected: &str) -> Self {
        Error::Config {
            field: field.to_string(),
            value: value.to_string(),
            expected: expected.to_string(),
        }
    }

    /// Shorthand for an [`Error::Argument`].
    pub fn argument(field: &str, value: impl std::fmt::Display, expected: &str) -> Self {
        Error::Argument {
            field: field.to_string(),
            value: value.to_string(),
            expected: expected.to_string(),
        }
    }
}

/// Result with the core [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
