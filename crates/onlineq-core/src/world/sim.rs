//! One trial of the robot: the six actions, the goal / crash / timeout rules and their payoffs, and
//! the [`World`] state machine that steps the robot and reports its (coded) sensor readings.
//!
//! # References
//! §5.1: the robot acts "until an action results in a collision with an obstacle, arriving at the
//! goal, or a timeout"; §5.2: the six actions and the final payoffs.

use super::config::WorldConfig;
use super::geometry::{first_contact, wrap_two_pi};
use super::scene::Scene;
use super::shapes::{Pose, Room};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Number of actions: {left, straight, right} × {move forward, stay} (§5.2).
pub const N_ACTIONS: usize = 6;

/// How a trial stands after a step.
///
/// # References
/// §5.2: Goal, Crash, and "Safe" (timeout).
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// The trial goes on.
    Running = 0,
    /// The robot's centre came within `goal_radius` of the goal.
    Goal = 1,
    /// The robot's disc touched an obstacle or a wall.
    Crash = 2,
    /// `max_steps` actions were taken without goal or crash ("Safe" in §5.2).
    Timeout = 3,
}

/// What one step did: the outcome after it and the payoff received (0 while running).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepResult {
    /// Outcome after the step.
    pub outcome: Outcome,
    /// Payoff of the step (the final payoff r_final when the trial ends, else 0).
    pub payoff: f64,
}

/// Applies `action` to `pose`: turn by `[+turn_deg, 0, −turn_deg][action % 3]` (left is
/// counter-clockwise), heading wrapped to [0, 2π), then, iff `action < 3`, move forward by
/// `move_distance`. Returns the new pose and whether the move crashed; a crashing robot stops at
/// the first contact (its disc touches, never overlaps), keeping the new heading. Not moving
/// never crashes.
///
/// # Panics
/// If `action >= N_ACTIONS`.
///
/// # References
/// §5.2: "turn left 15°, turn right 15°, or keep the same heading, and either move forward a fixed
/// distance d, or remain on the same spot".
pub fn step_pose(cfg: &WorldConfig, room: &Room, pose: &Pose, action: usize) -> (Pose, bool) {
    assert!(
        action < N_ACTIONS,
        "action {action} must be in 0..{N_ACTIONS}"
    );
    let turn = [cfg.turn_deg, 0.0, -cfg.turn_deg][action % 3].to_radians();
    let heading = wrap_two_pi(pose.heading + turn);
    let turned = Pose { heading, ..*pose };
    if action >= 3 {
        return (turned, false);
    }
    let dir = [heading.cos(), heading.sin()];
    let p = pose.position();
    let len = cfg.move_distance;
    advance(
        p,
        dir,
        heading,
        len,
        first_contact(room, p, dir, len, cfg.robot_radius),
    )
}

/// The pose after a move of `len` along `dir` from `p` that first touches something at `contact`
/// (the robot then stops there: a crash), and whether it crashed.
#[inline]
fn advance(
    p: [f64; 2],
    dir: [f64; 2],
    heading: f64,
    len: f64,
    contact: Option<f64>,
) -> (Pose, bool) {
    let (t, crashed) = match contact {
        Some(t) => (t, true),
        None => (len, false),
    };
    let moved = Pose {
        x: p[0] + t * dir[0],
        y: p[1] + t * dir[1],
        heading,
    };
    (moved, crashed)
}

/// The payoff of an outcome with the robot's centre at distance `d_goal` from the goal: Running 0,
/// Goal `goal_payoff`, Crash `crash_scale · exp(−crash_decay · d_goal / room_size)`, Timeout the
/// crash payoff + `timeout_bonus`.
///
/// # References
/// §5.2: r_final = 0.5 exp(−2 d_goal / l_room); +0.3 for a timeout; 1 at the goal.
pub fn payoff(cfg: &WorldConfig, outcome: Outcome, d_goal: f64) -> f64 {
    let crash = || cfg.crash_scale * (-cfg.crash_decay * d_goal / cfg.room_size).exp();
    match outcome {
        Outcome::Running => 0.0,
        Outcome::Goal => cfg.goal_payoff,
        Outcome::Crash => crash(),
        Outcome::Timeout => crash() + cfg.timeout_bonus,
    }
}

/// The state of one trial: the room, the robot's pose, the steps taken and the outcome so far.
///
/// The raw sensor readings are kept up to date in a buffer allocated once in [`World::new`], so
/// stepping, sensing and observing never allocate. The room's geometry is laid out for the hot
/// path once per room (`scene.rs`, reusing its buffers); results are bit-for-bit those of
/// [`step_pose`], [`sense`](super::sensors::sense) and [`code`](super::coding::code).
///
/// # References
/// §5.1 (one room per trial), §5.2 (actions, timeout, payoffs).
#[derive(Clone, Debug)]
pub struct World {
    cfg: WorldConfig,
    room: Room,
    pose: Pose,
    steps: u32,
    outcome: Outcome,
    raw: Vec<f64>,
    /// The pose `raw` was read at.
    sensed: Pose,
    scene: Scene,
}

/// A pose that matches no real pose (NaN), so that the next refresh reads the sensors.
fn unsensed() -> Pose {
    Pose {
        x: f64::NAN,
        y: f64::NAN,
        heading: f64::NAN,
    }
}

impl World {
    /// A world at the start of a trial in `room`; validates `cfg` and the room against it.
    pub fn new(cfg: WorldConfig, room: Room) -> Result<World> {
        cfg.validate()?;
        room.validate(&cfg)?;
        let raw = vec![0.0; cfg.n_raw()];
        let mut scene = Scene::new(&cfg);
        scene.set_room(&room);
        let mut w = World {
            pose: room.start,
            cfg,
            room,
            steps: 0,
            outcome: Outcome::Running,
            raw,
            sensed: unsensed(),
            scene,
        };
        w.refresh();
        Ok(w)
    }

    /// Starts a new trial in `room`: pose = `room.start`, 0 steps, Running.
    pub fn reset(&mut self, room: Room) {
        self.pose = room.start;
        self.scene.set_room(&room);
        self.room = room;
        self.sensed = unsensed();
        self.steps = 0;
        self.outcome = Outcome::Running;
        self.refresh();
    }

    /// Starts a new trial in the same room from `start` towards `goal` (the continuing world's
    /// new goal or relocation): 0 steps, Running; the room's obstacles are kept as laid out.
    ///
    /// # References
    /// §7 ("continuously operating systems where no end of trial conditions occur").
    pub fn restart(&mut self, start: Pose, goal: [f64; 2]) {
        self.room.start = start;
        self.room.goal = goal;
        self.pose = start;
        self.sensed = unsensed();
        self.steps = 0;
        self.outcome = Outcome::Running;
        self.refresh();
    }

    /// Re-reads the sensors at the current pose.
    fn refresh(&mut self) {
        let p = self.pose;
        // A "stay" action without a turn leaves the readings as they are.
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        let s = self.sensed;
        if same(p.x, s.x) && same(p.y, s.y) && same(p.heading, s.heading) {
            return;
        }
        self.scene
            .sense(&self.room, p.position(), p.heading, &mut self.raw);
        self.sensed = p;
    }

    /// [`step_pose`] on the precomputed scene.
    fn step_pose(&mut self, action: usize) -> (Pose, bool) {
        let (cfg, pose) = (&self.cfg, &self.pose);
        let turn = [cfg.turn_deg, 0.0, -cfg.turn_deg][action % 3].to_radians();
        let heading = wrap_two_pi(pose.heading + turn);
        let turned = Pose { heading, ..*pose };
        if action >= 3 {
            return (turned, false);
        }
        let dir = self.scene.direction(heading);
        let p = pose.position();
        let len = cfg.move_distance;
        advance(p, dir, heading, len, self.scene.first_contact(p, dir, len))
    }

    /// Takes `action`: moves ([`step_pose`]), counts the step, then ends the trial with Crash (payoff
    /// at the contact position), else Goal (centre within `goal_radius`), else Timeout when
    /// `max_steps` steps have been taken.
    ///
    /// Errors, leaving the world unchanged: [`Error::Argument`] if `action >= N_ACTIONS`,
    /// [`Error::State`] if the trial has already ended.
    ///
    /// # References
    /// §5.1 "until an action results in a collision ..., arriving at the goal, or a timeout";
    /// §5.2 payoffs.
    pub fn step(&mut self, action: usize) -> Result<StepResult> {
        if action >= N_ACTIONS {
            return Err(Error::argument(
                "action",
                action,
                &format!("must be in 0..{N_ACTIONS}"),
            ));
        }
        if self.outcome != Outcome::Running {
            return Err(Error::State(format!(
                "the trial already ended ({:?}) after {} steps; reset the world with a new room",
                self.outcome, self.steps
            )));
        }
        let (pose, crashed) = self.step_pose(action);
        self.pose = pose;
        self.steps += 1;
        self.refresh();
        // |p − goal|: the same hypot as the goal-distance reading just taken.
        let d_goal = self.raw[self.cfg.ray_angles_deg.len()];
        self.outcome = if crashed {
            Outcome::Crash
        } else if d_goal <= self.cfg.goal_radius {
            Outcome::Goal
        } else if self.steps >= self.cfg.max_steps {
            Outcome::Timeout
        } else {
            Outcome::Running
        };
        Ok(StepResult {
            outcome: self.outcome,
            payoff: payoff(&self.cfg, self.outcome, d_goal),
        })
    }

    /// Writes the `n_raw()` raw readings at the current pose (see [`sense`]).
    ///
    /// # Panics
    /// If `out.len() != config().n_raw()`.
    pub fn sense(&self, out: &mut [f64]) {
        out.copy_from_slice(&self.raw);
    }

    /// Writes the `n_inputs()` coded network inputs at the current pose (see [`code`]).
    ///
    /// # Panics
    /// If `out.len() != config().n_inputs()`.
    pub fn observe(&self, out: &mut [f64]) {
        self.scene.code(&self.raw, out);
    }

    /// The robot's pose.
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// The room of this trial.
    pub fn room(&self) -> &Room {
        &self.room
    }

    /// Actions taken in this trial.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// Outcome so far.
    pub fn outcome(&self) -> Outcome {
        self.outcome
    }

    /// The world's configuration.
    pub fn config(&self) -> &WorldConfig {
        &self.cfg
    }

    /// Moves the robot to `pose` (for tests and replays); steps and outcome are unchanged.
    pub fn set_pose(&mut self, pose: Pose) {
        self.pose = pose;
        self.refresh();
    }

    /// Restores a saved trial state (pose, steps taken, outcome so far), e.g. after unpickling.
    pub fn restore(&mut self, pose: Pose, steps: u32, outcome: Outcome) {
        self.steps = steps;
        self.outcome = outcome;
        self.set_pose(pose);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::coding::code;
    use crate::world::geometry::dist;
    use crate::world::room::Obstacle;
    use crate::world::sensors::sense;
    use std::f64::consts::PI;

    fn empty_room(goal: [f64; 2]) -> Room {
        Room {
            size: 10.0,
            obstacles: vec![],
            start: Pose {
                x: 5.0,
                y: 5.0,
                heading: 0.0,
            },
            goal,
        }
    }

    #[test]
    fn action_table_turns_then_moves() {
        let cfg = WorldConfig::v0_1();
        let room = empty_room([9.0, 9.0]);
        let p = room.start;
        let d = 0.25;
        let t = 15f64.to_radians();
        let expect = [
            (t, d * t.cos(), d * t.sin()),
            (0.0, d, 0.0),
            (2.0 * PI - t, d * t.cos(), -d * t.sin()),
            (t, 0.0, 0.0),
            (0.0, 0.0, 0.0),
            (2.0 * PI - t, 0.0, 0.0),
        ];
        for (a, &(h, dx, dy)) in expect.iter().enumerate() {
            let (q, crashed) = step_pose(&cfg, &room, &p, a);
            assert!(!crashed);
            assert!(
                (q.heading - h).abs() < 1e-12,
                "action {a} heading {}",
                q.heading
            );
            assert!(
                (q.x - p.x - dx).abs() < 1e-12 && (q.y - p.y - dy).abs() < 1e-12,
                "action {a}"
            );
        }
    }

    #[test]
    fn payoff_values() {
        let cfg = WorldConfig::v0_1();
        assert_eq!(payoff(&cfg, Outcome::Running, 3.0), 0.0);
        assert_eq!(payoff(&cfg, Outcome::Goal, 3.0), 1.0);
        assert!((payoff(&cfg, Outcome::Crash, 0.0) - 0.5).abs() < 1e-15);
        assert!((payoff(&cfg, Outcome::Crash, 5.0) - 0.5 * (-1f64).exp()).abs() < 1e-15);
        assert!((payoff(&cfg, Outcome::Timeout, 5.0) - (0.5 * (-1f64).exp() + 0.3)).abs() < 1e-15);
    }

    #[test]
    fn thin_obstacle_crashes_instead_of_tunnelling() {
        let mut cfg = WorldConfig::v0_1();
        cfg.robot_radius = 0.05;
        // A 0.02-thick sliver between the start and end discs of a 0.25 move.
        let sliver = Obstacle::Polygon {
            vertices: vec![[5.1, 3.0], [5.12, 3.0], [5.12, 7.0], [5.1, 7.0]],
            centre: [5.11, 5.0],
            bound_radius: (0.01f64 * 0.01 + 4.0).sqrt(),
        };
        let mut room = empty_room([1.0, 1.0]);
        room.obstacles.push(sliver.clone());
        // Checking only the end point would miss it: both end discs are clear.
        let end = [5.0 + cfg.move_distance, 5.0];
        assert!(crate::world::geometry::dist_point_obstacle(end, &sliver) > cfg.robot_radius);
        let mut w = World::new(cfg.clone(), room.clone()).unwrap();
        let r = w.step(1).unwrap();
        assert_eq!(r.outcome, Outcome::Crash);
        let p = w.pose();
        assert!(
            (p.x - (5.1 - 0.05)).abs() < 1e-12,
            "stops touching at x = {}",
            p.x
        );
        let d = dist(p.position(), room.goal);
        assert!((r.payoff - payoff(&cfg, Outcome::Crash, d)).abs() < 1e-15);
        let before = format!("{w:?}");
        assert!(matches!(w.step(1), Err(Error::State(_))));
        assert_eq!(format!("{w:?}"), before);
        assert_eq!(w.steps(), 1);
    }

    #[test]
    fn move_ending_exactly_at_goal_radius_reaches_goal() {
        let cfg = WorldConfig::v0_1();
        let mut w = World::new(cfg.clone(), empty_room([5.75, 5.0])).unwrap();
        let r = w.step(1).unwrap();
        assert_eq!(
            r,
            StepResult {
                outcome: Outcome::Goal,
                payoff: 1.0
            }
        );
        let mut w = World::new(cfg, empty_room([5.7500001, 5.0])).unwrap();
        assert_eq!(w.step(1).unwrap().outcome, Outcome::Running);
    }

    #[test]
    fn timeout_after_max_steps_and_bad_action_changes_nothing() {
        let mut cfg = WorldConfig::v0_1();
        cfg.max_steps = 3;
        let mut w = World::new(cfg.clone(), empty_room([9.0, 9.0])).unwrap();
        let before = format!("{w:?}");
        assert!(matches!(w.step(6), Err(Error::Argument { .. })));
        assert_eq!(format!("{w:?}"), before);
        assert_eq!(w.step(4).unwrap().outcome, Outcome::Running);
        assert_eq!(w.step(3).unwrap().outcome, Outcome::Running);
        let r = w.step(5).unwrap();
        assert_eq!(r.outcome, Outcome::Timeout);
        assert_eq!(w.steps(), 3);
        let d = dist([5.0, 5.0], [9.0, 9.0]);
        assert!((r.payoff - payoff(&cfg, Outcome::Crash, d) - 0.3).abs() < 1e-15);
        w.reset(empty_room([9.0, 9.0]));
        assert_eq!((w.steps(), w.outcome()), (0, Outcome::Running));
    }

    #[test]
    fn observe_matches_sense_then_code() {
        let cfg = WorldConfig::v0_1();
        let mut w = World::new(cfg.clone(), empty_room([9.0, 9.0])).unwrap();
        w.step(0).unwrap();
        let mut raw = [0.0; 7];
        let mut fresh = [0.0; 7];
        w.sense(&mut raw);
        sense(&cfg, w.room(), &w.pose(), &mut fresh);
        assert_eq!(raw, fresh);
        let mut obs = [0.0; 26];
        let mut expect = [0.0; 26];
        w.observe(&mut obs);
        code(&cfg.coding, 5, &raw, &mut expect);
        assert_eq!(obs, expect);
        w.set_pose(Pose {
            x: 1.0,
            y: 1.0,
            heading: PI,
        });
        w.sense(&mut raw);
        assert!((raw[2] - 1.0).abs() < 1e-12);
    }
}
