//! The robot's raw sensor readings: the range finders, the distance to the goal and the angle to
//! the goal relative to the heading.
//!
//! # References
//! §5.1: "five range finding inputs which give it accurate distance measurements to obstructions,
//! spaced across the robots forward arc from −30° to +30° at 15° intervals (Fig. 3). It also always
//! knows the distance and angle to the goal relative to its current position and facing."

use super::config::WorldConfig;
use super::geometry::{dist, ray_obstacle, ray_walls, wrap_pi};
use super::shapes::{Pose, Room};

/// Exact distance from `origin` along the absolute direction `angle` (radians) to the first wall or
/// obstacle boundary (polygon edge or circle), at most `max_range`.
///
/// # References
/// §5.1 "accurate distance measurements to obstructions".
pub fn cast_ray(room: &Room, origin: [f64; 2], angle: f64, max_range: f64) -> f64 {
    let d = [angle.cos(), angle.sin()];
    let mut best = ray_walls(origin, d, room.size).min(max_range);
    for obs in &room.obstacles {
        if let Some(t) = ray_obstacle(origin, d, obs, best) {
            best = best.min(t);
        }
    }
    best
}

/// Writes the `cfg.n_raw()` raw readings of the robot at `pose` into `out`: one range per ray
/// angle (in config order, relative to the heading, capped at `cfg.effective_max_range()`), then
/// the goal distance |goal − p|, then the goal angle `atan2(gy − y, gx − x) − heading` wrapped to
/// (−π, π].
///
/// # Panics
/// If `out.len() != cfg.n_raw()`.
///
/// # References
/// §5.1, Fig. 3.
pub fn sense(cfg: &WorldConfig, room: &Room, pose: &Pose, out: &mut [f64]) {
    let n = cfg.ray_angles_deg.len();
    assert_eq!(out.len(), n + 2, "sense: out must have n_raw() entries");
    let p = pose.position();
    let max_range = cfg.effective_max_range();
    for (o, a) in out.iter_mut().zip(&cfg.ray_angles_deg) {
        *o = cast_ray(room, p, pose.heading + a.to_radians(), max_range);
    }
    out[n] = dist(room.goal, p);
    out[n + 1] = wrap_pi((room.goal[1] - p[1]).atan2(room.goal[0] - p[0]) - pose.heading);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::room::Obstacle;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn room(obstacles: Vec<Obstacle>) -> Room {
        Room {
            size: 10.0,
            obstacles,
            start: Pose {
                x: 2.0,
                y: 5.0,
                heading: 0.0,
            },
            goal: [2.0, 8.0],
        }
    }

    #[test]
    fn ray_straight_at_wall() {
        let r = room(vec![]);
        assert!((cast_ray(&r, [2.0, 5.0], 0.0, 100.0) - 8.0).abs() < 1e-12);
        assert!((cast_ray(&r, [2.0, 5.0], PI, 100.0) - 2.0).abs() < 1e-12);
        assert!((cast_ray(&r, [2.0, 5.0], FRAC_PI_2, 100.0) - 5.0).abs() < 1e-12);
        assert_eq!(cast_ray(&r, [2.0, 5.0], 0.0, 3.0), 3.0);
        // 45° into the corner region: hits the top wall at y = 10 after 5·√2.
        let t = cast_ray(&r, [2.0, 5.0], PI / 4.0, 100.0);
        assert!((t - 5.0 * 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn ray_hits_square_and_circle() {
        let sq = Obstacle::Polygon {
            vertices: vec![[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]],
            centre: [5.0, 5.0],
            bound_radius: 2f64.sqrt(),
        };
        let r = room(vec![sq]);
        assert!((cast_ray(&r, [2.0, 5.0], 0.0, 100.0) - 2.0).abs() < 1e-12);
        // Aimed at the corner (4, 4) from (2, 2) it hits exactly there.
        let t = cast_ray(&r, [2.0, 2.0], PI / 4.0, 100.0);
        assert!((t - 2.0 * 2f64.sqrt()).abs() < 1e-12);
        // Passing above the square.
        assert!((cast_ray(&r, [2.0, 6.5], 0.0, 100.0) - 8.0).abs() < 1e-12);
        let c = Obstacle::Circle {
            centre: [7.0, 5.0],
            radius: 1.0,
        };
        let r = room(vec![c]);
        assert!((cast_ray(&r, [2.0, 5.0], 0.0, 100.0) - 4.0).abs() < 1e-12);
    }

    #[test]
    fn sense_gives_rays_goal_distance_and_wrapped_angle() {
        let cfg = WorldConfig::v0_1();
        let r = room(vec![]);
        let mut out = [0.0; 7];
        let pose = Pose {
            x: 2.0,
            y: 5.0,
            heading: 0.0,
        };
        sense(&cfg, &r, &pose, &mut out);
        assert!((out[2] - 8.0).abs() < 1e-12, "straight ahead");
        // +30° (counter-clockwise) hits the right wall (8 / cos 30° < 5 / sin 30°).
        assert!((out[4] - 8.0 / (PI / 6.0).cos()).abs() < 1e-12);
        assert!((out[5] - 3.0).abs() < 1e-12);
        assert!((out[6] - FRAC_PI_2).abs() < 1e-12, "goal to the left");
        // Facing +y with the goal straight behind: angle exactly −π maps to +π.
        let behind = Pose {
            x: 2.0,
            y: 9.0,
            heading: FRAC_PI_2,
        };
        sense(&cfg, &r, &behind, &mut out);
        assert_eq!(out[6], PI);
        let right = Pose {
            x: 2.0,
            y: 5.0,
            heading: PI,
        };
        sense(&cfg, &r, &right, &mut out);
        assert!((out[6] + FRAC_PI_2).abs() < 1e-12, "goal to the right");
    }
}
