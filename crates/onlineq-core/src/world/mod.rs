//! The simulated mobile robot of §5.1–5.2: a square walled room with random convex obstacles, five
//! range finders, goal distance and angle, coarse-coded into the 26 network inputs, and the six
//! actions (turn left / straight / right × move / stay) with goal, crash and timeout payoffs.
//!
//! The modules, one per concept:
//! - [`config`]: every world parameter, and validation;
//! - [`presets`]: the named worlds (`"paper"`, the default; `"v0.1"`, frozen; `"circle"`);
//! - [`shapes`]: the plain data of a room: poses, obstacles, rooms;
//! - [`geometry`]: 2-D functions (hull, distances, ray casts, swept-disc contact) on points and
//!   those shapes;
//! - [`room`]: the checks of rooms and obstacles, their seeded generation, the room sequence;
//! - [`sensors`]: the raw sensor readings (ranges, goal distance, goal angle);
//! - [`coding`]: the sigmoidal coarse coding of the readings into network inputs;
//! - [`sim`]: actions, payoffs and the [`World`] state machine of one trial;
//! - [`continuing`]: the continuing world of §7 (no trial end: new goals, relocation);
//! - `scene` (private): the room and coding constants laid out once per room for `World`'s hot
//!   path, bit-for-bit equal to the plain functions above.
//!
//! The full specification is in `docs/world.md`.
//!
//! # References
//! Rummery & Niranjan (1994), §5.1 "The Robot Environment", §5.2 "Experimental Details", Fig. 3.

pub mod coding;
pub mod config;
pub mod continuing;
pub mod geometry;
pub mod presets;
pub mod room;
mod scene;
pub mod sensors;
pub mod shapes;
pub mod sim;

pub use coding::code;
pub use config::{CodingConfig, ObstacleConfig, WorldConfig};
pub use continuing::{ContinuingConfig, ContinuingStep, ContinuingWorld, Relocation};
pub use presets::PRESET_NAMES;
pub use room::{generate_room, Obstacle, Pose, Room, RoomSequence};
pub use sensors::{cast_ray, sense};
pub use sim::{payoff, step_pose, Outcome, StepResult, World, N_ACTIONS};
