//! The continuing world: the robot world without trial ends, for the "continuously operating
//! systems where no end of trial conditions occur" of §7 (issue 12).
//!
//! The robot lives in one room of a seeded room stream at a time. At the goal it receives the
//! goal payoff and a new goal is placed in the same room (after `goals_per_room` goals it moves on
//! to the next room); at a crash it receives the crash payoff of §5.2 and is relocated; after
//! `max_steps` steps without a goal or a crash (a time-out) it is relocated too, with payoff 0
//! (or §5.2's time-out payoff if `timeout_payoff`). Relocation puts it at the start of the next
//! room (`"new_room"`) or at a new free pose in the same room (`"same_room"`). Every other step
//! pays 0. The full rules are in `docs/world.md`.
//!
//! # References
//! §7 (continuing operation), §5.1 (rooms, start and goal), §5.2 (payoffs at the events).

use super::config::WorldConfig;
use super::room::{place_goal, place_start, Pose, Room, RoomSequence};
use super::sim::{Outcome, World};
use crate::error::{Error, Result};
use crate::rng::{derive_index, derive_seed, Rng};
use serde::{Deserialize, Serialize};

/// Name of the continuing world's room stream (room k of it is the k-th room the robot lives in).
pub const ROOM_STREAM: &str = "continuing-rooms";
/// Name of the stream of new goals and relocation poses (one sub-stream per room).
pub const PLACEMENT_STREAM: &str = "continuing-placements";

/// Where a crashed or timed-out robot is put back.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Relocation {
    /// At the start of the next room of the stream (with that room's goal).
    NewRoom,
    /// At a new free pose in the same room (the start rule of room generation), same goal.
    SameRoom,
}

/// The rules of the continuing world (the room, robot and payoffs are the [`WorldConfig`]'s).
///
/// # References
/// §7; §5.2 (payoffs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContinuingConfig {
    /// Goals reached in one room before the robot moves on to the next room of the stream.
    pub goals_per_room: u32,
    /// Where the robot is put back after a crash or a time-out.
    pub relocation: Relocation,
    /// Whether a time-out (`max_steps` steps without a goal or a crash) pays §5.2's time-out
    /// payoff (crash payoff + `timeout_bonus`); otherwise it pays 0.
    pub timeout_payoff: bool,
}

/// Largest `goals_per_room` accepted.
pub const MAX_GOALS_PER_ROOM: u32 = 1_000_000_000;

impl Default for ContinuingConfig {
    fn default() -> Self {
        ContinuingConfig {
            goals_per_room: 5,
            relocation: Relocation::NewRoom,
            timeout_payoff: false,
        }
    }
}

impl ContinuingConfig {
    /// Checks every field; errors name the field (`continuing.goals_per_room`) and the range.
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_GOALS_PER_ROOM).contains(&self.goals_per_room) {
            return Err(Error::config(
                "continuing.goals_per_room",
                self.goals_per_room,
                &format!("must be in 1..={MAX_GOALS_PER_ROOM}"),
            ));
        }
        Ok(())
    }
}

/// What one step of the continuing world did: the event (Running = none) and its payoff.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContinuingStep {
    /// Goal, Crash, Timeout (`max_steps` steps without an event), or Running (no event).
    pub event: Outcome,
    /// The payoff of the step: the goal or crash payoff of §5.2 at those events, 0 otherwise
    /// (a time-out pays §5.2's time-out payoff only with `timeout_payoff`).
    pub payoff: f64,
    /// Whether the robot moved on to a new room after this step.
    pub new_room: bool,
}

/// The state of the continuing world beyond the current room and pose (for saving it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContinuingState {
    /// Index of the current room in the stream.
    pub room_index: u64,
    /// Goals reached in the current room.
    pub goals_in_room: u32,
    /// The placement generator of the current room.
    pub placements: Rng,
    /// The current room (its `start` and `goal` are the current trial's).
    pub room: Room,
    /// The robot's pose.
    pub pose: Pose,
    /// Steps since the last event.
    pub steps: u32,
}

/// The continuing world: one endless stream of steps in the rooms of a seeded stream.
///
/// Random draws: room k is room k of the stream [`ROOM_STREAM`] of the seed (as
/// [`RoomSequence`]); the new goals and relocation poses in room k come from the generator
/// `Rng::from_seed(derive_index(derive_seed(seed, PLACEMENT_STREAM), k))`, started afresh when the
/// robot enters room k. So a robot that behaves differently still meets the same rooms.
///
/// # References
/// §7 (continuing operation), §5.1–5.2.
#[derive(Clone, Debug)]
pub struct ContinuingWorld {
    cfg: ContinuingConfig,
    world: World,
    rooms: RoomSequence,
    placement_seed: u64,
    placements: Rng,
    room_index: u64,
    goals_in_room: u32,
}

impl ContinuingWorld {
    /// The continuing world of `seed` at the start of its room 0; validates both configs.
    pub fn new(world: WorldConfig, cfg: ContinuingConfig, seed: u64) -> Result<Self> {
        world.validate()?;
        cfg.validate()?;
        let rooms = RoomSequence::with_stream(seed, ROOM_STREAM);
        let placement_seed = derive_seed(seed, PLACEMENT_STREAM);
        let room = rooms.room(&world, 0)?;
        Ok(ContinuingWorld {
            cfg,
            world: World::new(world, room)?,
            rooms,
            placement_seed,
            placements: Rng::from_seed(derive_index(placement_seed, 0)),
            room_index: 0,
            goals_in_room: 0,
        })
    }

    /// Takes `action` and handles the event it led to (see the module docs). Errors as
    /// [`World::step`] (nothing changes), or [`Error::Generation`] when the next room of the stream
    /// cannot be generated (the robot then stays where the event left it).
    ///
    /// # References
    /// §7; §5.2 (payoffs at the goal and at a crash).
    pub fn step(&mut self, action: usize) -> Result<ContinuingStep> {
        let r = self.world.step(action)?;
        let before = self.room_index;
        let payoff = match r.outcome {
            Outcome::Running => 0.0,
            Outcome::Goal => {
                self.goals_in_room += 1;
                if self.goals_in_room >= self.cfg.goals_per_room {
                    self.enter_room(self.room_index + 1)?;
                } else {
                    self.new_goal()?;
                }
                r.payoff
            }
            Outcome::Crash => {
                self.relocate()?;
                r.payoff
            }
            Outcome::Timeout => {
                self.relocate()?;
                if self.cfg.timeout_payoff {
                    r.payoff
                } else {
                    0.0
                }
            }
        };
        Ok(ContinuingStep {
            event: r.outcome,
            payoff,
            new_room: self.room_index != before,
        })
    }

    /// Moves the robot on to the start of the next room of the stream (a fresh start, e.g. a
    /// Gymnasium `reset`); on error nothing changes.
    pub fn next_room(&mut self) -> Result<()> {
        self.enter_room(self.room_index + 1)
    }

    /// Moves the robot to the start of room `index` of the stream; on error nothing changes.
    fn enter_room(&mut self, index: u64) -> Result<()> {
        let room = self.rooms.room(self.world.config(), index)?;
        self.world.reset(room);
        self.placements = Rng::from_seed(derive_index(self.placement_seed, index));
        self.room_index = index;
        self.goals_in_room = 0;
        Ok(())
    }

    /// A new goal in the current room; the next room if none can be placed.
    fn new_goal(&mut self) -> Result<()> {
        let pose = self.world.pose();
        let cfg = self.world.config();
        match place_goal(
            cfg,
            self.world.room(),
            pose.position(),
            &mut self.placements,
        ) {
            Some(goal) => {
                self.world.restart(pose, goal);
                Ok(())
            }
            None => self.enter_room(self.room_index + 1),
        }
    }

    /// Puts the robot back after a crash or a time-out (see [`Relocation`]).
    fn relocate(&mut self) -> Result<()> {
        if self.cfg.relocation == Relocation::SameRoom {
            let room = self.world.room();
            if let Some(pose) = place_start(self.world.config(), room, &mut self.placements) {
                let goal = room.goal;
                self.world.restart(pose, goal);
                return Ok(());
            }
        }
        self.enter_room(self.room_index + 1)
    }

    /// The episodic world underneath: the current room, pose, sensors and steps since the last
    /// event.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The continuing rules.
    pub fn config(&self) -> &ContinuingConfig {
        &self.cfg
    }

    /// Writes the coded inputs at the current pose (see [`World::observe`]).
    pub fn observe(&self, out: &mut [f64]) {
        self.world.observe(out);
    }

    /// Index of the current room in the stream.
    pub fn room_index(&self) -> u64 {
        self.room_index
    }

    /// Goals reached in the current room.
    pub fn goals_in_room(&self) -> u32 {
        self.goals_in_room
    }

    /// Everything beyond the configs and the seed needed to resume this world exactly.
    pub fn state(&self) -> ContinuingState {
        ContinuingState {
            room_index: self.room_index,
            goals_in_room: self.goals_in_room,
            placements: self.placements.clone(),
            room: self.world.room().clone(),
            pose: self.world.pose(),
            steps: self.world.steps(),
        }
    }

    /// The continuing world of `seed` resumed at `state` (validated like a user room).
    pub fn from_state(
        world: WorldConfig,
        cfg: ContinuingConfig,
        seed: u64,
        state: ContinuingState,
    ) -> Result<Self> {
        cfg.validate()?;
        let mut w = World::new(world, state.room)?;
        w.restore(state.pose, state.steps, Outcome::Running);
        Ok(ContinuingWorld {
            cfg,
            world: w,
            rooms: RoomSequence::with_stream(seed, ROOM_STREAM),
            placement_seed: derive_seed(seed, PLACEMENT_STREAM),
            placements: state.placements,
            room_index: state.room_index,
            goals_in_room: state.goals_in_room,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::room::Obstacle;

    fn cfg() -> WorldConfig {
        WorldConfig::v0_1()
    }

    #[test]
    fn starts_in_room_0_of_its_stream() {
        let w = ContinuingWorld::new(cfg(), ContinuingConfig::default(), 3).unwrap();
        let room = RoomSequence::with_stream(3, ROOM_STREAM)
            .room(&cfg(), 0)
            .unwrap();
        assert_eq!(w.world().room(), &room);
        assert_eq!((w.room_index(), w.goals_in_room()), (0, 0));
    }

    #[test]
    fn goal_places_a_new_goal_and_the_robot_carries_on() {
        let mut w = ContinuingWorld::new(cfg(), ContinuingConfig::default(), 1).unwrap();
        // Put the goal just ahead of the robot in an empty stretch.
        let start = Pose {
            x: 5.0,
            y: 5.0,
            heading: 0.0,
        };
        let mut room = w.world().room().clone();
        room.obstacles.clear();
        room.start = start;
        room.goal = [5.5, 5.0];
        w.world.reset(room);
        let s = w.step(1).unwrap();
        assert_eq!((s.event, s.payoff, s.new_room), (Outcome::Goal, 1.0, false));
        let p = w.world().pose();
        assert_eq!(
            (p.x, p.y),
            (5.25, 5.0),
            "the robot carries on from where it is"
        );
        let g = w.world().room().goal;
        assert_ne!(g, [5.5, 5.0]);
        let d = ((g[0] - p.x).powi(2) + (g[1] - p.y).powi(2)).sqrt();
        assert!(d >= cfg().min_start_goal);
        assert_eq!((w.goals_in_room(), w.world().steps()), (1, 0));
    }

    #[test]
    fn crash_relocates_to_the_next_room_or_in_the_same_room() {
        for relocation in [Relocation::NewRoom, Relocation::SameRoom] {
            let c = ContinuingConfig {
                relocation,
                ..ContinuingConfig::default()
            };
            let mut w = ContinuingWorld::new(cfg(), c, 2).unwrap();
            let mut room = w.world().room().clone();
            room.obstacles = vec![Obstacle::Circle {
                centre: [5.5, 5.0],
                radius: 0.1,
            }];
            room.start = Pose {
                x: 5.0,
                y: 5.0,
                heading: 0.0,
            };
            let goal = room.goal;
            w.world.reset(room.clone());
            let s = w.step(1).unwrap();
            assert_eq!(s.event, Outcome::Crash);
            assert!(s.payoff > 0.0 && s.payoff <= 0.5);
            match relocation {
                Relocation::NewRoom => {
                    assert!(s.new_room);
                    assert_eq!(w.room_index(), 1);
                    let next = RoomSequence::with_stream(2, ROOM_STREAM)
                        .room(&cfg(), 1)
                        .unwrap();
                    assert_eq!(w.world().room(), &next);
                }
                Relocation::SameRoom => {
                    assert!(!s.new_room);
                    assert_eq!(w.world().room().obstacles, room.obstacles);
                    assert_eq!(w.world().room().goal, goal);
                    assert_ne!(w.world().pose(), room.start);
                }
            }
            assert_eq!(w.world().outcome(), Outcome::Running);
        }
    }

    #[test]
    fn timeout_pays_nothing_unless_asked() {
        let mut world = cfg();
        world.max_steps = 3;
        for timeout_payoff in [false, true] {
            let c = ContinuingConfig {
                timeout_payoff,
                ..ContinuingConfig::default()
            };
            let mut w = ContinuingWorld::new(world.clone(), c, 4).unwrap();
            assert_eq!(w.step(4).unwrap().event, Outcome::Running);
            assert_eq!(w.step(4).unwrap().event, Outcome::Running);
            let s = w.step(4).unwrap();
            assert_eq!(s.event, Outcome::Timeout);
            assert_eq!(s.payoff > 0.3, timeout_payoff, "{}", s.payoff);
            assert_eq!(w.room_index(), 1);
        }
    }

    #[test]
    fn bad_config_names_the_field() {
        let c = ContinuingConfig {
            goals_per_room: 0,
            ..ContinuingConfig::default()
        };
        let e = ContinuingWorld::new(cfg(), c, 0).unwrap_err();
        assert!(e.to_string().contains("continuing.goals_per_room"), "{e}");
        let json = r#"{"goals_per_room": 2, "relocation": "same_room"}"#;
        let c: ContinuingConfig = serde_json::from_str(json).unwrap();
        assert_eq!(c.relocation, Relocation::SameRoom);
        assert!(serde_json::from_str::<ContinuingConfig>(r#"{"relocation": "x"}"#).is_err());
        assert!(serde_json::from_str::<ContinuingConfig>(r#"{"goals": 2}"#).is_err());
    }
}
