//! Rooms: the checks of obstacles and rooms (the shapes of [`super::shapes`]), their seeded
//! generation and the reproducible sequence of training rooms (one new room per trial).
//!
//! # References
//! §5.1: "a square room, with randomly placed convex polygonal obstacles"; "the robot starts at a
//! random position with a random orientation"; "the layout of the room is then randomised";
//! §5: "each used for only a single trial".

use super::config::{ObstacleConfig, WorldConfig};
use super::geometry::{
    convex_hull, cross, dist, dist_point_obstacle, obstacle_inside_room, obstacles_overlap, orient,
    sub,
};
use crate::error::{Error, Result};
use crate::rng::{derive_index, derive_seed, Rng};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

pub use super::shapes::{Obstacle, Pose, Room};

/// Redraws of a polygon's points allowed when their hull is degenerate (< 3 vertices).
const MAX_HULL_REDRAWS: u32 = 100;
/// Draws of one obstacle allowed when it breaks the overlap rules (`obstacles.overlap = false`
/// or `obstacles.overlap_walls = false`); then the whole layout is abandoned.
pub const MAX_OBSTACLE_REDRAWS: u32 = 100;

fn bad_room(field: &str, value: impl std::fmt::Display, expected: &str) -> Error {
    Error::config(&format!("room.{field}"), value, expected)
}

fn check_finite(field: &str, vals: &[f64]) -> Result<()> {
    match vals.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(bad_room(field, v, "must be finite")),
        None => Ok(()),
    }
}

impl Obstacle {
    fn validate(&self, i: usize) -> Result<()> {
        match self {
            Obstacle::Circle { centre, radius } => {
                check_finite(&format!("obstacles[{i}].centre"), centre)?;
                if !(radius.is_finite() && *radius > 0.0) {
                    return Err(bad_room(
                        &format!("obstacles[{i}].radius"),
                        radius,
                        "must be finite and > 0",
                    ));
                }
            }
            Obstacle::Polygon {
                vertices,
                centre,
                bound_radius,
            } => {
                let f = format!("obstacles[{i}].vertices");
                let n = vertices.len();
                if n < 3 {
                    return Err(bad_room(&f, n, "must have at least 3 vertices"));
                }
                for v in vertices {
                    check_finite(&f, v)?;
                }
                check_finite(&format!("obstacles[{i}].centre"), centre)?;
                let scale = vertices
                    .iter()
                    .map(|v| dist(*v, *centre))
                    .fold(0.0, f64::max);
                // Tested on the vertices relative to the centre in units of `scale`, so that
                // huge coordinates cannot overflow the products.
                let unit: Vec<[f64; 2]> = vertices
                    .iter()
                    .map(|v| {
                        let w = sub(*v, *centre);
                        if scale > 0.0 {
                            [w[0] / scale, w[1] / scale]
                        } else {
                            w
                        }
                    })
                    .collect();
                // Convex and counter-clockwise: every vertex on or left of every edge. (Testing
                // only consecutive turns misses a polygon that revisits a vertex and winds twice.)
                for k in 0..n {
                    let (a, b) = (unit[k], unit[(k + 1) % n]);
                    if let Some(j) = (0..n).find(|&j| orient(a, b, unit[j]) < -1e-12) {
                        return Err(bad_room(
                            &f,
                            format!("vertex {j}"),
                            &format!(
                                "must be a convex polygon in counter-clockwise order (vertex {j} \
                                 is right of edge {k})"
                            ),
                        ));
                    }
                }
                let area2: f64 = (0..n).map(|k| cross(unit[k], unit[(k + 1) % n])).sum();
                if area2 <= 0.0 {
                    let area = area2 / 2.0 * scale * scale;
                    return Err(bad_room(&f, area, "must have positive (CCW) area"));
                }
                if !(bound_radius.is_finite() && *bound_radius >= scale * (1.0 - 1e-12)) {
                    return Err(bad_room(
                        &format!("obstacles[{i}].bound_radius"),
                        bound_radius,
                        &format!("must be >= the largest vertex distance from centre = {scale}"),
                    ));
                }
            }
        }
        Ok(())
    }
}

impl Room {
    /// Checks a user-supplied room against `cfg`: finite numbers, `size == cfg.room_size`, polygons
    /// with ≥ 3 vertices, convex and counter-clockwise, bounding circles containing the vertices,
    /// the start disc inside the room touching no obstacle, and the goal inside the room.
    pub fn validate(&self, cfg: &WorldConfig) -> Result<()> {
        if self.size != cfg.room_size {
            return Err(bad_room(
                "size",
                self.size,
                &format!("must equal world.room_size = {}", cfg.room_size),
            ));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            o.validate(i)?;
        }
        let s = &self.start;
        check_finite("start", &[s.x, s.y, s.heading])?;
        let r = cfg.robot_radius;
        let (lo, hi) = (r, self.size - r);
        if !(lo..=hi).contains(&s.x) || !(lo..=hi).contains(&s.y) {
            return Err(bad_room(
                "start",
                format!("({}, {})", s.x, s.y),
                &format!("robot disc must be inside the room: x, y in [{lo}, {hi}]"),
            ));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let d = dist_point_obstacle(s.position(), o);
            if d <= r {
                return Err(bad_room(
                    "start",
                    format!("({}, {})", s.x, s.y),
                    &format!("robot disc touches obstacle {i} (distance {d} <= robot_radius {r})"),
                ));
            }
        }
        check_finite("goal", &self.goal)?;
        if !self.goal.iter().all(|g| (0.0..=self.size).contains(g)) {
            return Err(bad_room(
                "goal",
                format!("({}, {})", self.goal[0], self.goal[1]),
                &format!("must be inside the room [0, {}]²", self.size),
            ));
        }
        Ok(())
    }
}

/// Draws one polygon obstacle around `c` with disc radius `rho` (see `docs/world.md`).
fn draw_polygon(rng: &mut Rng, c: [f64; 2], rho: f64, points: u32) -> Result<Obstacle> {
    let mut pts = Vec::with_capacity(points as usize);
    for _ in 0..MAX_HULL_REDRAWS {
        pts.clear();
        for _ in 0..points {
            let r = rho * rng.uniform().sqrt();
            let phi = TAU * rng.uniform();
            pts.push([c[0] + r * phi.cos(), c[1] + r * phi.sin()]);
        }
        let vertices = convex_hull(&pts);
        if vertices.len() >= 3 {
            let bound_radius = vertices.iter().map(|v| dist(*v, c)).fold(0.0, f64::max);
            return Ok(Obstacle::Polygon {
                vertices,
                centre: c,
                bound_radius,
            });
        }
    }
    Err(Error::Generation(format!(
        "{MAX_HULL_REDRAWS} draws of {points} points in a disc of radius {rho} all gave a degenerate hull"
    )))
}

/// Draws one obstacle: its centre, radius and shape.
fn draw_obstacle(cfg: &WorldConfig, rng: &mut Rng) -> Result<Obstacle> {
    let l = cfg.room_size;
    let c = [rng.range(0.0, l), rng.range(0.0, l)];
    Ok(match cfg.obstacles {
        ObstacleConfig::Polygons {
            points,
            radius_min,
            radius_max,
            ..
        } => {
            let rho = rng.range(radius_min, radius_max);
            draw_polygon(rng, c, rho, points)?
        }
        ObstacleConfig::Circles {
            radius_min,
            radius_max,
            ..
        } => Obstacle::Circle {
            centre: c,
            radius: rng.range(radius_min, radius_max),
        },
    })
}

/// Draws one obstacle layout: the count, then each obstacle, redrawn (at most
/// [`MAX_OBSTACLE_REDRAWS`] times) while it breaks the overlap rules. `None` when an obstacle
/// could not be placed: the layout is abandoned.
fn draw_obstacles(cfg: &WorldConfig, rng: &mut Rng) -> Result<Option<Vec<Obstacle>>> {
    let (count_min, count_max) = cfg.obstacles.count_range();
    let count = rng.int_inclusive(count_min, count_max);
    let may_overlap = cfg.obstacles.overlap();
    let may_cross_walls = cfg.obstacles.overlap_walls();
    let mut obstacles: Vec<Obstacle> = Vec::with_capacity(count as usize);
    for _ in 0..count {
        let mut placed = false;
        for _ in 0..MAX_OBSTACLE_REDRAWS {
            let o = draw_obstacle(cfg, rng)?;
            if (may_cross_walls || obstacle_inside_room(&o, cfg.room_size))
                && (may_overlap || !obstacles.iter().any(|p| obstacles_overlap(p, &o)))
            {
                obstacles.push(o);
                placed = true;
                break;
            }
        }
        if !placed {
            return Ok(None);
        }
    }
    Ok(Some(obstacles))
}

/// Whether a disc of `radius` at `p` touches no obstacle (distance > radius to every one).
fn clear_of(obstacles: &[Obstacle], p: [f64; 2], radius: f64) -> bool {
    obstacles.iter().all(|o| dist_point_obstacle(p, o) > radius)
}

/// One draw of a goal centre: uniform in [q, L − q]², q the goal clearance.
fn draw_goal_point(cfg: &WorldConfig, rng: &mut Rng) -> [f64; 2] {
    let (l, q) = (cfg.room_size, cfg.effective_goal_clearance());
    [rng.range(q, l - q), rng.range(q, l - q)]
}

/// One draw of a start centre: uniform in [s, L − s]², s = robot_radius + start_clearance.
fn draw_start_point(cfg: &WorldConfig, rng: &mut Rng) -> [f64; 2] {
    let (l, s) = (cfg.room_size, cfg.start_free_radius());
    [rng.range(s, l - s), rng.range(s, l - s)]
}

/// The goal rule: farther than the goal clearance from every obstacle.
fn goal_ok(cfg: &WorldConfig, obstacles: &[Obstacle], goal: [f64; 2]) -> bool {
    clear_of(obstacles, goal, cfg.effective_goal_clearance())
}

/// The start rule: farther than `robot_radius + start_clearance` from every obstacle.
fn start_ok(cfg: &WorldConfig, obstacles: &[Obstacle], start: [f64; 2]) -> bool {
    clear_of(obstacles, start, cfg.start_free_radius())
}

/// Draws a random room: up to `room_tries` obstacle layouts, each with up to `placement_tries`
/// goal/start draws, then the start heading. The exact draw order is in `docs/world.md`.
///
/// The goal centre lies in [q, L − q]² farther than q from every obstacle (q the goal
/// clearance, `goal_radius` by default); the start centre in [s, L − s]² farther than s from
/// every obstacle (s = `robot_radius + start_clearance`); they are at least `min_start_goal`
/// apart.
///
/// Fails with [`Error::Generation`] when no layout admits a start and goal; it never loops forever.
/// `cfg` should be valid ([`WorldConfig::validate`]).
///
/// # References
/// §5.1: random convex polygonal obstacles, random start position and orientation, random goal.
pub fn generate_room(cfg: &WorldConfig, rng: &mut Rng) -> Result<Room> {
    let l = cfg.room_size;
    for _ in 0..cfg.room_tries {
        let Some(obstacles) = draw_obstacles(cfg, rng)? else {
            continue;
        };
        for _ in 0..cfg.placement_tries {
            let goal = draw_goal_point(cfg, rng);
            let start = draw_start_point(cfg, rng);
            if dist(start, goal) >= cfg.min_start_goal
                && goal_ok(cfg, &obstacles, goal)
                && start_ok(cfg, &obstacles, start)
            {
                let heading = rng.range(0.0, TAU);
                return Ok(Room {
                    size: l,
                    obstacles,
                    start: Pose {
                        x: start[0],
                        y: start[1],
                        heading,
                    },
                    goal,
                });
            }
        }
    }
    Err(Error::Generation(format!(
        "no start and goal fit after {} obstacle layouts x {} placements: obstacles {:?} in a room of \
         side {l} are too dense for robot_radius {}, start_clearance {}, goal_radius {}, goal \
         clearance {}, min_start_goal {}",
        cfg.room_tries,
        cfg.placement_tries,
        cfg.obstacles,
        cfg.robot_radius,
        cfg.start_clearance,
        cfg.goal_radius,
        cfg.effective_goal_clearance(),
        cfg.min_start_goal
    )))
}

/// A new goal in `room` for a robot at `robot` (the continuing world): up to `placement_tries`
/// draws of a goal centre, accepted by the goal rule of [`generate_room`] and at least
/// `min_start_goal` from the robot. `None` when every draw failed.
///
/// # References
/// §7 ("continuously operating systems"), §5.1 (a goal "at a random position").
pub fn place_goal(
    cfg: &WorldConfig,
    room: &Room,
    robot: [f64; 2],
    rng: &mut Rng,
) -> Option<[f64; 2]> {
    (0..cfg.placement_tries).find_map(|_| {
        let goal = draw_goal_point(cfg, rng);
        (dist(robot, goal) >= cfg.min_start_goal && goal_ok(cfg, &room.obstacles, goal))
            .then_some(goal)
    })
}

/// A new free pose in `room` for its goal (the continuing world's relocation): up to
/// `placement_tries` draws of a centre, accepted by the start rule of [`generate_room`] and at
/// least `min_start_goal` from the goal, then the heading. `None` when every draw failed.
///
/// # References
/// §5.1 ("the robot starts at a random position with a random orientation").
pub fn place_start(cfg: &WorldConfig, room: &Room, rng: &mut Rng) -> Option<Pose> {
    let s = (0..cfg.placement_tries).find_map(|_| {
        let s = draw_start_point(cfg, rng);
        (dist(s, room.goal) >= cfg.min_start_goal && start_ok(cfg, &room.obstacles, s)).then_some(s)
    })?;
    Some(Pose {
        x: s[0],
        y: s[1],
        heading: rng.range(0.0, TAU),
    })
}

/// The reproducible sequence of rooms of a run: room k is
/// `generate_room(cfg, &mut Rng::from_seed(derive_index(derive_seed(seed, stream), k)))`, so any
/// room can be regenerated on its own.
///
/// # References
/// §5: "trained on a sequence of randomly generated environments, with each used for only a single
/// trial".
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RoomSequence {
    seed: u64,
    next_index: u64,
}

impl RoomSequence {
    /// The training rooms of run `seed` (stream `"rooms"`).
    pub fn new(seed: u64) -> Self {
        Self::with_stream(seed, "rooms")
    }

    /// The rooms of stream `stream` of run `seed` (e.g. `"test-rooms"`), starting at room 0.
    pub fn with_stream(seed: u64, stream: &str) -> Self {
        RoomSequence {
            seed: derive_seed(seed, stream),
            next_index: 0,
        }
    }

    /// Room `next_index`, then advances the index (it is not advanced on error).
    pub fn next(&mut self, cfg: &WorldConfig) -> Result<Room> {
        let room = self.room(cfg, self.next_index)?;
        self.next_index += 1;
        Ok(room)
    }

    /// Room `index` of the sequence (random access, no state change).
    pub fn room(&self, cfg: &WorldConfig, index: u64) -> Result<Room> {
        generate_room(cfg, &mut Rng::from_seed(derive_index(self.seed, index)))
    }

    /// Index of the room [`RoomSequence::next`] returns next.
    pub fn next_index(&self) -> u64 {
        self.next_index
    }

    /// Sets the index of the next room (to resume a run).
    pub fn set_next_index(&mut self, i: u64) {
        self.next_index = i;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sequence_is_random_access_and_reproducible() {
        let cfg = WorldConfig::v0_1();
        let mut s = RoomSequence::new(42);
        let r0 = s.next(&cfg).unwrap();
        let r1 = s.next(&cfg).unwrap();
        assert_eq!(s.next_index(), 2);
        assert_ne!(r0, r1);
        assert_eq!(s.room(&cfg, 1).unwrap(), r1);
        let direct = generate_room(
            &cfg,
            &mut Rng::from_seed(derive_index(derive_seed(42, "rooms"), 0)),
        )
        .unwrap();
        assert_eq!(direct, r0);
        let mut t = RoomSequence::with_stream(42, "test-rooms");
        assert_ne!(t.next(&cfg).unwrap(), r0);
        s.set_next_index(1);
        assert_eq!(s.next(&cfg).unwrap(), r1);
    }

    #[test]
    fn generated_room_validates_and_bad_rooms_are_rejected() {
        let cfg = WorldConfig::v0_1();
        let room = RoomSequence::new(3).next(&cfg).unwrap();
        room.validate(&cfg).unwrap();
        let mut bad = room.clone();
        bad.start.x = 0.1;
        assert!(bad.validate(&cfg).is_err());
        let mut bad = room.clone();
        bad.goal = [f64::NAN, 1.0];
        assert!(bad.validate(&cfg).is_err());
        let mut bad = room.clone();
        bad.obstacles = vec![Obstacle::Polygon {
            // Clockwise square.
            vertices: vec![[1.0, 1.0], [1.0, 2.0], [2.0, 2.0], [2.0, 1.0]],
            centre: [1.5, 1.5],
            bound_radius: 1.0,
        }];
        bad.start = Pose {
            x: 8.0,
            y: 8.0,
            heading: 0.0,
        };
        let e = bad.validate(&cfg).unwrap_err();
        assert!(e.to_string().contains("convex"), "{e}");
        let mut bad = room;
        bad.obstacles = vec![Obstacle::Circle {
            centre: [bad.start.x + 0.3, bad.start.y],
            radius: 0.1,
        }];
        let e = bad.validate(&cfg).unwrap_err();
        assert!(e.to_string().contains("touches obstacle 0"), "{e}");
    }

    #[test]
    fn too_dense_config_fails_with_generation_error() {
        let mut cfg = WorldConfig::v0_1();
        cfg.obstacles = ObstacleConfig::polygons(200, 200, 6, 2.0, 3.0);
        cfg.validate().unwrap();
        let e = generate_room(&cfg, &mut Rng::from_seed(1)).unwrap_err();
        assert!(matches!(e, Error::Generation(_)), "{e:?}");
        assert!(e.to_string().contains("too dense"), "{e}");
    }
}
