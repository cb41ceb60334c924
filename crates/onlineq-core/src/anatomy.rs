//! Crash and time-out anatomy: why a frozen robot fails in its test rooms (issue 10 item 2).
//!
//! Every failed trial gets one *kind* and two independent flags, computed from the room and the
//! poses of the rollout (the crash step's own geometry is recomputed with the plain functions of
//! [`crate::world::geometry`], so the hot path is untouched):
//!
//! - a **crash** is `head_on` when one of the rays, cast from the pose the robot last sensed at
//!   (the pose before the crashing action), saw the object it then hit (the object is that ray's
//!   first hit); otherwise it is `outside_arc` when the contact point's bearing from that pose,
//!   relative to that heading, lies outside the rays' arc [min ray angle, max ray angle], else
//!   `between_rays`. Flags: `wall` (the object hit is a wall) and `early` (the crash came within
//!   the first `early_steps` steps of the trial).
//! - a **time-out** is `loop` when its final pose revisits an earlier pose of the trial (within
//!   `loop_distance` in position and `loop_heading_deg` in heading, by default half a move and
//!   half a turn, i.e. the same heading index), else `no_loop`; the loop's period is the number
//!   of steps back to the latest such pose.
//!
//! The definitions and their reasons are in `docs/world.md`.
//!
//! # References
//! §5.1 (five rays from −30° to +30°), §5.4 (a deterministic robot "caught in a loop").

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::learn::QNet;
use crate::rng::Rng;
use crate::train::{rollout, RolloutBuffers};
use crate::world::geometry::{
    closest_point_obstacle, dist, dist_point_obstacle, ray_obstacle, wrap_pi,
};
use crate::world::{Outcome, Pose, Room, RoomSequence, World, WorldConfig, N_ACTIONS};

/// Slack on the arc's edges, in radians: a contact exactly on the outermost ray is inside.
const ARC_SLACK: f64 = 1e-9;

/// Parameters of the classification.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AnatomyConfig {
    /// A crash at step ≤ this is `early` (issue 10: "within the first 2 steps").
    pub early_steps: u32,
    /// Largest position difference of a revisited pose; `None` = `move_distance / 2`.
    pub loop_distance: Option<f64>,
    /// Largest heading difference of a revisited pose, degrees; `None` = `turn_deg / 2`.
    pub loop_heading_deg: Option<f64>,
}

impl Default for AnatomyConfig {
    fn default() -> Self {
        AnatomyConfig {
            early_steps: 2,
            loop_distance: None,
            loop_heading_deg: None,
        }
    }
}

impl AnatomyConfig {
    /// Checks the fields; errors name them.
    pub fn validate(&self) -> Result<()> {
        if let Some(d) = self.loop_distance {
            if !(d.is_finite() && d >= 0.0) {
                return Err(Error::config(
                    "anatomy.loop_distance",
                    d,
                    "must be finite and >= 0",
                ));
            }
        }
        if let Some(h) = self.loop_heading_deg {
            if !(h.is_finite() && (0.0..=180.0).contains(&h)) {
                return Err(Error::config(
                    "anatomy.loop_heading_deg",
                    h,
                    "must be in [0, 180]",
                ));
            }
        }
        Ok(())
    }

    /// The position and heading (radians) tolerances of a revisit in `world`.
    pub fn tolerances(&self, world: &WorldConfig) -> (f64, f64) {
        (
            self.loop_distance.unwrap_or(world.move_distance / 2.0),
            self.loop_heading_deg
                .unwrap_or(world.turn_deg / 2.0)
                .to_radians(),
        )
    }
}

/// The kind of a trial's end (one per trial).
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// Not a failure: the goal was reached.
    Goal = 0,
    /// A crash into an object that a ray saw from the last sensed pose.
    HeadOn = 1,
    /// A crash into an unseen object, the contact point outside the rays' arc.
    OutsideArc = 2,
    /// A crash into an unseen object, the contact point inside the arc (between two rays).
    BetweenRays = 3,
    /// A time-out whose final pose revisits an earlier one.
    Loop = 4,
    /// A time-out without such a revisit.
    NoLoop = 5,
}

/// Names of the kinds, by code.
pub const KIND_NAMES: [&str; 6] = [
    "goal",
    "head_on",
    "outside_arc",
    "between_rays",
    "loop",
    "no_loop",
];

/// Something the robot can touch or a ray can see.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Object {
    /// Wall 0 (x = 0), 1 (x = L), 2 (y = 0) or 3 (y = L).
    Wall(u8),
    /// Obstacle `i` of the room.
    Obstacle(usize),
}

/// How one trial ended, classified.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Failure {
    /// The trial's outcome.
    pub outcome: Outcome,
    /// Its kind.
    pub kind: Kind,
    /// A crash into a wall.
    pub wall: bool,
    /// A crash within the first `early_steps` steps.
    pub early: bool,
    /// A crash's contact bearing from the last sensed pose, radians relative to its heading,
    /// in (−π, π]; NaN for other outcomes.
    pub bearing: f64,
    /// The first ray (config order) that saw the object hit (head-on crashes).
    pub seen_by: Option<usize>,
    /// Steps back to the revisited pose (loops); 0 otherwise.
    pub loop_period: u32,
}

/// The four walls at distance from `c`, with the wall point closest to `c`.
fn walls_from(c: [f64; 2], size: f64) -> [(f64, [f64; 2]); 4] {
    [
        (c[0], [0.0, c[1]]),
        (size - c[0], [size, c[1]]),
        (c[1], [c[0], 0.0]),
        (size - c[1], [c[0], size]),
    ]
}

/// The object nearest to the robot's centre `c` and its point closest to `c` (at a crash, the
/// object touched and the contact point). Ties go to the first in the order walls 0–3, then
/// obstacles in room order.
pub fn touched_object(room: &Room, c: [f64; 2]) -> (Object, [f64; 2]) {
    let mut best = (f64::INFINITY, Object::Wall(0), c);
    for (k, (d, q)) in walls_from(c, room.size).into_iter().enumerate() {
        if d < best.0 {
            best = (d, Object::Wall(k as u8), q);
        }
    }
    for (i, o) in room.obstacles.iter().enumerate() {
        let d = dist_point_obstacle(c, o);
        if d < best.0 {
            best = (d, Object::Obstacle(i), closest_point_obstacle(c, o));
        }
    }
    (best.1, best.2)
}

/// The object a ray from `o` along the absolute `angle` sees first, as
/// [`cast_ray`](crate::world::cast_ray) measures it: `None` when the reading is capped by
/// `max_range` before any wall or obstacle.
pub fn ray_sees(room: &Room, o: [f64; 2], angle: f64, max_range: f64) -> Option<Object> {
    let d = [angle.cos(), angle.sin()];
    let mut best = (max_range, None);
    for k in 0..2 {
        let (t, wall) = if d[k] > 0.0 {
            ((room.size - o[k]) / d[k], 2 * k + 1)
        } else if d[k] < 0.0 {
            (o[k] / -d[k], 2 * k)
        } else {
            continue;
        };
        let t = t.max(0.0);
        if t <= best.0 {
            best = (t, Some(Object::Wall(wall as u8)));
        }
    }
    for (i, obs) in room.obstacles.iter().enumerate() {
        if let Some(t) = ray_obstacle(o, d, obs, best.0) {
            best = (t, Some(Object::Obstacle(i)));
        }
    }
    best.1
}

/// Classifies a crash: the robot sensed at `before`, then its action ended `at` the contact.
/// Returns the kind, the object hit, the contact bearing and the ray that saw the object.
///
/// # References
/// §5.1, Fig. 3 (the rays' arc).
pub fn classify_crash(
    cfg: &WorldConfig,
    room: &Room,
    before: &Pose,
    at: &Pose,
) -> (Kind, Object, f64, Option<usize>) {
    let p = before.position();
    let (object, contact) = touched_object(room, at.position());
    let max_range = cfg.effective_max_range();
    let seen_by = cfg.ray_angles_deg.iter().position(|a| {
        ray_sees(room, p, before.heading + a.to_radians(), max_range) == Some(object)
    });
    let bearing = if contact == p {
        wrap_pi(at.heading - before.heading)
    } else {
        wrap_pi((contact[1] - p[1]).atan2(contact[0] - p[0]) - before.heading)
    };
    let arc = cfg
        .ray_angles_deg
        .iter()
        .map(|a| wrap_pi(a.to_radians()))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), a| {
            (lo.min(a), hi.max(a))
        });
    let kind = if seen_by.is_some() {
        Kind::HeadOn
    } else if bearing < arc.0 - ARC_SLACK || bearing > arc.1 + ARC_SLACK {
        Kind::OutsideArc
    } else {
        Kind::BetweenRays
    };
    (kind, object, bearing, seen_by)
}

/// Steps back from the last pose of `poses` to the latest earlier pose it revisits (within
/// `distance` in position and `heading` radians in heading), or `None`.
///
/// # References
/// §5.4 ("leads it back to the same state, it will get caught in a loop").
pub fn loop_period(poses: &[Pose], distance: f64, heading: f64) -> Option<u32> {
    let (last, earlier) = poses.split_last()?;
    let n = earlier.len();
    (0..n).rev().find_map(|i| {
        let q = &earlier[i];
        let close = dist(last.position(), q.position()) <= distance
            && wrap_pi(last.heading - q.heading).abs() <= heading;
        close.then_some((n - i) as u32)
    })
}

/// Classifies the trial of `poses` (the start pose, then the pose after each step) in `room`,
/// which ended with `outcome`.
///
/// # Panics
/// If a crash or a time-out has fewer than two poses.
pub fn classify(
    cfg: &WorldConfig,
    acfg: &AnatomyConfig,
    room: &Room,
    poses: &[Pose],
    outcome: Outcome,
) -> Failure {
    let mut f = Failure {
        outcome,
        kind: Kind::Goal,
        wall: false,
        early: false,
        bearing: f64::NAN,
        seen_by: None,
        loop_period: 0,
    };
    let steps = poses.len().saturating_sub(1);
    match outcome {
        Outcome::Goal | Outcome::Running => {}
        Outcome::Crash => {
            assert!(steps >= 1, "a crash needs the poses before and after it");
            let (kind, object, bearing, seen_by) =
                classify_crash(cfg, room, &poses[steps - 1], &poses[steps]);
            f.kind = kind;
            f.wall = matches!(object, Object::Wall(_));
            f.early = steps <= acfg.early_steps as usize;
            f.bearing = bearing;
            f.seen_by = seen_by;
        }
        Outcome::Timeout => {
            let (d, h) = acfg.tolerances(cfg);
            match loop_period(poses, d, h) {
                Some(p) => {
                    f.kind = Kind::Loop;
                    f.loop_period = p;
                }
                None => f.kind = Kind::NoLoop,
            }
        }
    }
    f
}

/// The rooms of an anatomy: `count` rooms of the `"test-rooms"` stream (as
/// [`crate::train::evaluate`]), or given rooms.
#[derive(Clone, Debug, PartialEq)]
pub enum Rooms {
    /// Rooms 0..count of the `"test-rooms"` stream of the seed.
    Stream(u64),
    /// These rooms, in order.
    List(Vec<Room>),
}

/// Per-room record of an anatomy (one entry per room).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AnatomyLog {
    /// Outcome code (1 goal, 2 crash, 3 time-out).
    pub outcome: Vec<u8>,
    /// Steps taken.
    pub steps: Vec<u32>,
    /// Final payoff.
    pub payoff: Vec<f64>,
    /// [`Kind`] code.
    pub kind: Vec<u8>,
    /// Crash into a wall.
    pub wall: Vec<bool>,
    /// Crash within the first `early_steps` steps.
    pub early: Vec<bool>,
    /// Contact bearing of a crash (radians, NaN otherwise).
    pub bearing: Vec<f64>,
    /// Ray that saw the object hit, −1 for none.
    pub seen_by: Vec<i32>,
    /// Period of a loop, 0 otherwise.
    pub loop_period: Vec<u32>,
}

impl AnatomyLog {
    fn push(&mut self, f: &Failure, steps: u32, payoff: f64) {
        self.outcome.push(f.outcome as u8);
        self.steps.push(steps);
        self.payoff.push(payoff);
        self.kind.push(f.kind as u8);
        self.wall.push(f.wall);
        self.early.push(f.early);
        self.bearing.push(f.bearing);
        self.seen_by.push(f.seen_by.map_or(-1, |i| i as i32));
        self.loop_period.push(f.loop_period);
    }
}

/// Tests a fixed Q-function without learning, as [`crate::train::evaluate`] does (same rooms,
/// same exploration stream, so the same outcomes), and classifies every trial.
///
/// # References
/// §5.4, Table 3 (the failures of a trained robot).
pub fn anatomy(
    net: &QNet,
    world_cfg: &WorldConfig,
    rooms: &Rooms,
    seed: u64,
    temperature: f64,
    acfg: &AnatomyConfig,
) -> Result<AnatomyLog> {
    world_cfg.validate()?;
    acfg.validate()?;
    if net.n_inputs() != world_cfg.n_inputs() || net.n_actions() != N_ACTIONS {
        return Err(Error::argument(
            "world",
            format!("{} inputs", world_cfg.n_inputs()),
            &format!("the agent was built for {} inputs", net.n_inputs()),
        ));
    }
    if !(temperature.is_finite() && temperature >= 0.0) {
        return Err(Error::argument("temperature", temperature, "must be >= 0"));
    }
    let seq = RoomSequence::with_stream(seed, "test-rooms");
    let room_at = |k: u64| -> Result<Room> {
        match rooms {
            Rooms::Stream(_) => seq.room(world_cfg, k),
            Rooms::List(list) => {
                let room = list[k as usize].clone();
                room.validate(world_cfg).map_err(|e| match e {
                    Error::Config {
                        field,
                        value,
                        expected,
                    } => Error::argument(&format!("rooms[{k}].{field}"), value, &expected),
                    other => other,
                })?;
                Ok(room)
            }
        }
    };
    let count = match rooms {
        Rooms::Stream(n) => *n,
        Rooms::List(list) => list.len() as u64,
    };
    if count == 0 {
        return Err(Error::argument("rooms", 0, "must be >= 1"));
    }
    let mut net = net.clone();
    let mut rng = Rng::stream(seed, "test-exploration");
    let mut buf = RolloutBuffers::new(world_cfg.n_inputs(), N_ACTIONS);
    let mut world = World::new(world_cfg.clone(), room_at(0)?)?;
    let mut poses = Vec::with_capacity(world_cfg.max_steps as usize + 1);
    let mut log = AnatomyLog::default();
    for k in 0..count {
        if k > 0 {
            world.reset(room_at(k)?);
        }
        poses.clear();
        let tr = rollout(
            &mut net,
            &mut world,
            temperature,
            &mut rng,
            &mut buf,
            Some(&mut poses),
        )?;
        let f = classify(world_cfg, acfg, world.room(), &poses, tr.outcome);
        log.push(&f, tr.steps, tr.payoff);
    }
    Ok(log)
}
