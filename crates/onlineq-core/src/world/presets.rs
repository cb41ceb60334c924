//! The named worlds: `"paper"` (the default), `"v0.1"` (version 0.1's guesses, frozen forever so
//! that old stores still load and re-run), `"v0.2"` (the world calibrated on the paper's task
//! observables, docs/calibration.md; frozen too), and Fig. 7's circle world.
//!
//! **The one table.** [`WorldConfig::paper`] is the only definition of the default world:
//! [`Default`] and the `"circle"` world follow it, and Python reads every preset from here
//! (`_core.world_preset`: `python/onlineq/config.py` derives `V0_1_WORLD`, `PAPER_CHANGES` and
//! every `WorldConfig()` default from them; the NumPy reference takes v0.1's numbers). `v0_1` and
//! `v0_2` must never change; a newly calibrated world is a new preset, and `paper` follows it.
//!
//! # References
//! §5.1–5.2 (the room, robot and payoffs), §5.4 and Fig. 7 (the circle world: "a novel
//! environment consisting of circular objects in a room 2.5 times larger").

use super::config::{CodingConfig, ObstacleConfig, WorldConfig};
use crate::error::{Error, Result};

/// The preset names [`WorldConfig::preset`] knows, in the order error messages list them.
pub const PRESET_NAMES: [&str; 5] = ["paper", "v0.1", "v0.2", "circle", "circle-v0.1"];

/// How much larger than the training room the circle world is (Fig. 7: "2.5 times larger").
pub const CIRCLE_ROOM_SCALE: f64 = 2.5;

impl WorldConfig {
    /// Version 0.1's world: every open choice as version 0.1 guessed it, written out in full.
    /// Frozen: rooms and trajectories of this world are pinned bit for bit by
    /// `tests/test_world_baseline.py`.
    ///
    /// # References
    /// §5.1–5.2.
    pub fn v0_1() -> Self {
        WorldConfig {
            room_size: 10.0,
            robot_radius: 0.2,
            goal_radius: 0.5,
            min_start_goal: 2.0,
            start_clearance: 0.0,
            goal_clearance: None,
            turn_deg: 15.0,
            move_distance: 0.25,
            max_steps: 200,
            ray_angles_deg: vec![-30.0, -15.0, 0.0, 15.0, 30.0],
            max_range: None,
            obstacles: ObstacleConfig::polygons(3, 5, 6, 0.5, 1.5),
            coding: CodingConfig {
                range_centres: vec![0.5, 1.0, 2.0],
                range_scale_ratio: 0.25,
                distance_centres: vec![0.5, 1.0, 2.0, 4.0, 8.0],
                distance_scale_ratio: 0.25,
                angle_centres_deg: vec![-120.0, -60.0, -20.0, 20.0, 60.0, 120.0],
                angle_scale_deg: 10.0,
            },
            goal_payoff: 1.0,
            crash_scale: 0.5,
            crash_decay: 2.0,
            timeout_bonus: 0.3,
            placement_tries: 1000,
            room_tries: 100,
        }
    }

    /// Version 0.2's world: version 0.1's with the changes the calibration chose
    /// (docs/calibration.md): a point robot (radius 0: it crashes when its centre, where the
    /// rays start, enters an obstacle or leaves the room) in a 15 × 15 room. Frozen.
    ///
    /// # References
    /// §5.1–5.2; Table 2's trial lengths and Table 3's failures (the calibration's observables).
    pub fn v0_2() -> Self {
        WorldConfig {
            robot_radius: 0.0,
            room_size: 15.0,
            ..Self::v0_1()
        }
    }

    /// The paper's world, the default: **the one table** of the default world (see the module
    /// docs); today version 0.2's calibrated world.
    ///
    /// # References
    /// §5.1–5.2.
    pub fn paper() -> Self {
        Self::v0_2()
    }

    /// Fig. 7's circle world on `base`: a room [`CIRCLE_ROOM_SCALE`] times larger, with 10–20
    /// circular obstacles of radius 0.5–1.5 (overlapping like `base`'s); robot, sensors, coding
    /// and payoffs are `base`'s, so a robot trained in `base` meets only a new room.
    ///
    /// # References
    /// §5.4, Fig. 7 (right).
    pub fn circle_world_of(base: WorldConfig) -> Self {
        let (overlap, overlap_walls) = (base.obstacles.overlap(), base.obstacles.overlap_walls());
        WorldConfig {
            room_size: CIRCLE_ROOM_SCALE * base.room_size,
            obstacles: ObstacleConfig::circles(10, 20, 0.5, 1.5)
                .with_overlap(overlap, overlap_walls),
            ..base
        }
    }

    /// Fig. 7's circle world on the paper's world (`"circle"`).
    ///
    /// # References
    /// §5.4, Fig. 7 (right).
    pub fn circle_world() -> Self {
        Self::circle_world_of(Self::paper())
    }

    /// The world named `name`: one of [`PRESET_NAMES`] (`"circle-v0.1"` is the circle world on
    /// version 0.1's world). An unknown name is an [`Error::Config`] listing the names.
    ///
    /// # References
    /// §5.1–5.2, Fig. 7.
    pub fn preset(name: &str) -> Result<Self> {
        match name {
            "paper" => Ok(Self::paper()),
            "v0.1" => Ok(Self::v0_1()),
            "v0.2" => Ok(Self::v0_2()),
            "circle" => Ok(Self::circle_world()),
            "circle-v0.1" => Ok(Self::circle_world_of(Self::v0_1())),
            _ => Err(Error::config(
                "world",
                format!("{name:?}"),
                &format!("must be one of {}", PRESET_NAMES.join(", ")),
            )),
        }
    }
}

impl Default for WorldConfig {
    /// The paper's world ([`WorldConfig::paper`]).
    fn default() -> Self {
        Self::paper()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_is_valid_and_unknown_names_are_listed() {
        for name in PRESET_NAMES {
            WorldConfig::preset(name).unwrap().validate().unwrap();
        }
        let e = WorldConfig::preset("papr").unwrap_err().to_string();
        assert!(e.contains("paper, v0.1, v0.2, circle, circle-v0.1"), "{e}");
    }

    #[test]
    fn circle_world_follows_its_base() {
        let c = WorldConfig::circle_world_of(WorldConfig {
            robot_radius: 0.0,
            room_size: 8.0,
            ..WorldConfig::v0_1()
        });
        assert_eq!((c.room_size, c.robot_radius), (20.0, 0.0));
        assert_eq!(c.obstacles, ObstacleConfig::circles(10, 20, 0.5, 1.5));
        // Version 0.1's circle world: L = 25.
        assert_eq!(WorldConfig::preset("circle-v0.1").unwrap().room_size, 25.0);
        assert_eq!(WorldConfig::default(), WorldConfig::paper());
    }
}
