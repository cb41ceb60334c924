//! The shapes of a room: the robot's pose, the obstacles and the room itself, as plain data (their
//! checks and their generation are in [`super::room`], the 2-D functions on them in
//! [`super::geometry`]).
//!
//! # References
//! §5.1: "a square room, with randomly placed convex polygonal obstacles"; "the robot starts at a
//! random position with a random orientation".

use serde::{Deserialize, Serialize};

/// Position and heading of the robot; heading in radians, counter-clockwise from +x.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// x coordinate of the robot's centre.
    pub x: f64,
    /// y coordinate of the robot's centre.
    pub y: f64,
    /// Heading in radians, counter-clockwise from the +x axis.
    pub heading: f64,
}

impl Pose {
    /// The centre `[x, y]`.
    pub fn position(&self) -> [f64; 2] {
        [self.x, self.y]
    }
}

/// One obstacle of a room.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Obstacle {
    /// A convex polygon.
    Polygon {
        /// Convex hull, counter-clockwise, no repeated last vertex.
        vertices: Vec<[f64; 2]>,
        /// Centre of a circle containing every vertex.
        centre: [f64; 2],
        /// Radius of that circle (max vertex distance from `centre`).
        bound_radius: f64,
    },
    /// A disc.
    Circle {
        /// Centre.
        centre: [f64; 2],
        /// Radius.
        radius: f64,
    },
}

/// A room [0, size]² with its obstacles, the robot's start pose and the goal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Room {
    /// Side L of the square room.
    pub size: f64,
    /// The obstacles (they may overlap each other and the walls unless the config forbids it).
    pub obstacles: Vec<Obstacle>,
    /// The robot's start pose.
    pub start: Pose,
    /// The goal's centre.
    pub goal: [f64; 2],
}
