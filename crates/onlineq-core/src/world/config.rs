//! World parameters: the room, the robot, its actions, sensors, input coding and payoffs.
//!
//! Every default is the paper's value where the paper gives one (§5.1–5.2) and the project's
//! documented choice otherwise (`docs/world.md` lists which is which).
//!
//! # References
//! Rummery & Niranjan (1994), §5.1, §5.2.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Largest obstacle count accepted by [`WorldConfig::validate`] (bounds generation time and memory).
pub const MAX_OBSTACLES: u32 = 100_000;
/// Largest number of random points per polygon accepted by [`WorldConfig::validate`].
pub const MAX_POLYGON_POINTS: u32 = 1_000;
/// Largest obstacle count accepted when obstacles may not overlap (each draw is tested against
/// every obstacle placed before it, so a layout costs O(count²) tests).
pub const MAX_SEPARATE_OBSTACLES: u32 = 1_000;
/// Largest `max_steps` (trial length) accepted (the same bound as `onlineq.WorldConfig`).
pub const MAX_STEPS: u32 = 1_000_000;
/// Largest `placement_tries` accepted (the same bound as `onlineq.WorldConfig`).
pub const MAX_PLACEMENT_TRIES: u32 = 10_000_000;
/// Largest `room_tries` accepted (the same bound as `onlineq.WorldConfig`).
pub const MAX_ROOM_TRIES: u32 = 1_000_000;
/// Largest `placement_tries · room_tries`: start/goal draws before a room fails (100 times the
/// default; each limit alone allowed ~10¹³ draws). The same bound as `onlineq.WorldConfig`.
pub const MAX_ROOM_DRAWS: u64 = 10_000_000;

/// Every parameter of the robot world.
///
/// # References
/// §5.1 (room, five range finders at −30°…+30°, goal distance and angle), §5.2 (actions, payoffs,
/// 200-step timeout, 26 coded inputs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WorldConfig {
    /// Side L of the square walled room [0, L]².
    pub room_size: f64,
    /// Radius of the robot's disc; 0 is a point robot (the paper gives the robot no size).
    pub robot_radius: f64,
    /// The trial ends at the goal when the robot's centre is within this distance of the goal.
    pub goal_radius: f64,
    /// Minimum distance between the start and goal centres of a generated room.
    pub min_start_goal: f64,
    /// Free distance required around a generated start beyond the robot's radius: the disc of
    /// radius `robot_radius + start_clearance` around the start lies in the room and touches no
    /// obstacle (0: the robot's disc may start arbitrarily close to an obstacle or a wall).
    pub start_clearance: f64,
    /// Free radius around a generated goal: the goal centre is at least this far from the walls
    /// and farther than this from every obstacle; `None` means `goal_radius` (the goal disc is
    /// clear). The goal centre is never inside an obstacle.
    pub goal_clearance: Option<f64>,
    /// Turn of the left/right actions, in degrees (§5.2: 15°).
    pub turn_deg: f64,
    /// Forward move d of the moving actions (§5.2 "a fixed distance d").
    pub move_distance: f64,
    /// Timeout: the largest number of actions in a trial (§5.2: 200).
    pub max_steps: u32,
    /// Range-finder directions in degrees relative to the heading, counter-clockwise positive (§5.1).
    pub ray_angles_deg: Vec<f64>,
    /// Range-finder maximum range; `None` means the room diagonal L·√2.
    pub max_range: Option<f64>,
    /// How obstacles are generated.
    pub obstacles: ObstacleConfig,
    /// The coarse coding of the sensor readings into network inputs.
    pub coding: CodingConfig,
    /// Payoff for reaching the goal (§5.2: 1).
    pub goal_payoff: f64,
    /// Crash payoff scale: `crash_scale · exp(−crash_decay · d_goal / L)` (§5.2: 0.5).
    pub crash_scale: f64,
    /// Crash payoff decay (§5.2: 2).
    pub crash_decay: f64,
    /// Timeout payoff = crash payoff + this bonus (§5.2: 0.3).
    pub timeout_bonus: f64,
    /// Start/goal draws tried per obstacle layout.
    pub placement_tries: u32,
    /// Obstacle layouts tried before generation fails with [`Error::Generation`].
    pub room_tries: u32,
}

/// How the obstacles of a room are drawn.
///
/// # References
/// §5.1 "randomly placed convex polygonal obstacles".
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum ObstacleConfig {
    /// Convex hulls of `points` random points in a disc of random radius (the paper's world).
    Polygons {
        /// Fewest obstacles in a room.
        #[serde(default = "default_count_min")]
        count_min: u32,
        /// Most obstacles in a room.
        #[serde(default = "default_count_max")]
        count_max: u32,
        /// Random points whose convex hull is one obstacle (at least 3).
        #[serde(default = "default_points")]
        points: u32,
        /// Smallest radius of the disc the points are drawn in.
        #[serde(default = "default_radius_min")]
        radius_min: f64,
        /// Largest radius of the disc the points are drawn in.
        #[serde(default = "default_radius_max")]
        radius_max: f64,
        /// Whether obstacles may overlap each other (else an overlapping draw is redrawn).
        #[serde(default = "default_true")]
        overlap: bool,
        /// Whether obstacles may extend past the walls (else such a draw is redrawn).
        #[serde(default = "default_true")]
        overlap_walls: bool,
    },
    /// Discs of random radius (a simpler, non-paper world).
    Circles {
        /// Fewest obstacles in a room.
        #[serde(default = "default_count_min")]
        count_min: u32,
        /// Most obstacles in a room.
        #[serde(default = "default_count_max")]
        count_max: u32,
        /// Smallest disc radius.
        #[serde(default = "default_radius_min")]
        radius_min: f64,
        /// Largest disc radius.
        #[serde(default = "default_radius_max")]
        radius_max: f64,
        /// Whether obstacles may overlap each other (else an overlapping draw is redrawn).
        #[serde(default = "default_true")]
        overlap: bool,
        /// Whether obstacles may extend past the walls (else such a draw is redrawn).
        #[serde(default = "default_true")]
        overlap_walls: bool,
    },
}

fn default_count_min() -> u32 {
    3
}
fn default_count_max() -> u32 {
    5
}
fn default_points() -> u32 {
    6
}
fn default_radius_min() -> f64 {
    0.5
}
fn default_radius_max() -> f64 {
    1.5
}
fn default_true() -> bool {
    true
}

impl ObstacleConfig {
    /// Polygon obstacles that may overlap each other and the walls (version 0.1's rule).
    pub fn polygons(
        count_min: u32,
        count_max: u32,
        points: u32,
        radius_min: f64,
        radius_max: f64,
    ) -> Self {
        ObstacleConfig::Polygons {
            count_min,
            count_max,
            points,
            radius_min,
            radius_max,
            overlap: true,
            overlap_walls: true,
        }
    }

    /// Circle obstacles that may overlap each other and the walls (version 0.1's rule).
    pub fn circles(count_min: u32, count_max: u32, radius_min: f64, radius_max: f64) -> Self {
        ObstacleConfig::Circles {
            count_min,
            count_max,
            radius_min,
            radius_max,
            overlap: true,
            overlap_walls: true,
        }
    }

    /// The same shapes with the overlap rules `overlap` (each other) and `overlap_walls`.
    pub fn with_overlap(mut self, may_overlap: bool, may_overlap_walls: bool) -> Self {
        match &mut self {
            ObstacleConfig::Polygons {
                overlap,
                overlap_walls,
                ..
            }
            | ObstacleConfig::Circles {
                overlap,
                overlap_walls,
                ..
            } => {
                *overlap = may_overlap;
                *overlap_walls = may_overlap_walls;
            }
        }
        self
    }
}

impl Default for ObstacleConfig {
    /// Version 0.1's polygons: 3–5 hulls of 6 points in discs of radius 0.5–1.5, overlapping.
    fn default() -> Self {
        ObstacleConfig::polygons(
            default_count_min(),
            default_count_max(),
            default_points(),
            default_radius_min(),
            default_radius_max(),
        )
    }
}

/// Sigmoidal coarse coding of the raw readings (§5.2: 3 inputs per range, 5 for the goal distance,
/// 6 for the goal angle, 26 in all with five rays).
///
/// # References
/// §5.2 "spreading the 7 real valued sensor states across several input nodes".
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CodingConfig {
    /// Centres c_j of the range units; unit j is σ((c_j − range)/(c_j·range_scale_ratio)).
    pub range_centres: Vec<f64>,
    /// Scale of a range unit relative to its centre.
    pub range_scale_ratio: f64,
    /// Centres of the goal-distance units; σ((c_j − d)/(c_j·distance_scale_ratio)).
    pub distance_centres: Vec<f64>,
    /// Scale of a distance unit relative to its centre.
    pub distance_scale_ratio: f64,
    /// Centres of the goal-angle units in degrees; σ((θ − c_j)/s).
    pub angle_centres_deg: Vec<f64>,
    /// Scale s of the goal-angle units in degrees.
    pub angle_scale_deg: f64,
}

impl Default for CodingConfig {
    /// Version 0.1's coding ([`WorldConfig::v0_1`]): 3 range units at 0.5, 1, 2; 5 distance
    /// units at 0.5 … 8; 6 angle units at ±20°, ±60°, ±120°.
    fn default() -> Self {
        WorldConfig::v0_1().coding
    }
}

/// Rejects a non-finite value.
fn finite(field: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::config(field, v, "must be a finite number"))
    }
}

/// Rejects a value that is not finite and > 0.
fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::config(field, v, "must be finite and > 0"))
    }
}

/// Rejects an empty list or a list with an entry that is not finite (and > 0 if `pos`).
fn centres(field: &str, v: &[f64], pos: bool) -> Result<()> {
    if v.is_empty() {
        return Err(Error::config(field, "[]", "must have at least 1 entry"));
    }
    for (i, &c) in v.iter().enumerate() {
        let name = format!("{field}[{i}]");
        if pos {
            positive(&name, c)?;
        } else {
            finite(&name, c)?;
        }
    }
    Ok(())
}

impl ObstacleConfig {
    /// Checks counts and radii; `prefix` is the dotted path of this config (`world.obstacles`).
    pub fn validate(&self, prefix: &str) -> Result<()> {
        if let ObstacleConfig::Polygons { points, .. } = *self {
            if !(3..=MAX_POLYGON_POINTS).contains(&points) {
                return Err(Error::config(
                    &format!("{prefix}.points"),
                    points,
                    &format!("must be in 3..={MAX_POLYGON_POINTS}"),
                ));
            }
        }
        let (count_min, count_max) = self.count_range();
        let (radius_min, radius_max) = self.radius_range();
        if count_max > MAX_OBSTACLES {
            return Err(Error::config(
                &format!("{prefix}.count_max"),
                count_max,
                &format!("must be <= {MAX_OBSTACLES}"),
            ));
        }
        if !self.overlap() && count_max > MAX_SEPARATE_OBSTACLES {
            return Err(Error::config(
                &format!("{prefix}.count_max"),
                count_max,
                &format!(
                    "must be <= {MAX_SEPARATE_OBSTACLES} when {prefix}.overlap is false \
                     (each draw is tested against every obstacle placed before it)"
                ),
            ));
        }
        if count_min > count_max {
            return Err(Error::config(
                &format!("{prefix}.count_min"),
                count_min,
                &format!("must be <= count_max = {count_max}"),
            ));
        }
        positive(&format!("{prefix}.radius_min"), radius_min)?;
        if !(radius_max.is_finite() && radius_max >= radius_min) {
            return Err(Error::config(
                &format!("{prefix}.radius_max"),
                radius_max,
                &format!("must be finite and >= radius_min = {radius_min}"),
            ));
        }
        Ok(())
    }

    /// Fewest and most obstacles in a room.
    pub fn count_range(&self) -> (u32, u32) {
        match *self {
            ObstacleConfig::Polygons {
                count_min,
                count_max,
                ..
            }
            | ObstacleConfig::Circles {
                count_min,
                count_max,
                ..
            } => (count_min, count_max),
        }
    }

    /// Smallest and largest radius (of the points' disc for polygons, of the disc for circles).
    pub fn radius_range(&self) -> (f64, f64) {
        match *self {
            ObstacleConfig::Polygons {
                radius_min,
                radius_max,
                ..
            }
            | ObstacleConfig::Circles {
                radius_min,
                radius_max,
                ..
            } => (radius_min, radius_max),
        }
    }

    /// Whether obstacles may overlap each other.
    pub fn overlap(&self) -> bool {
        match *self {
            ObstacleConfig::Polygons { overlap, .. } | ObstacleConfig::Circles { overlap, .. } => {
                overlap
            }
        }
    }

    /// Whether obstacles may extend past the walls.
    pub fn overlap_walls(&self) -> bool {
        match *self {
            ObstacleConfig::Polygons { overlap_walls, .. }
            | ObstacleConfig::Circles { overlap_walls, .. } => overlap_walls,
        }
    }
}

impl CodingConfig {
    /// Checks centres and scales; `prefix` is the dotted path of this config (`world.coding`).
    pub fn validate(&self, prefix: &str) -> Result<()> {
        centres(
            &format!("{prefix}.range_centres"),
            &self.range_centres,
            true,
        )?;
        positive(
            &format!("{prefix}.range_scale_ratio"),
            self.range_scale_ratio,
        )?;
        centres(
            &format!("{prefix}.distance_centres"),
            &self.distance_centres,
            true,
        )?;
        positive(
            &format!("{prefix}.distance_scale_ratio"),
            self.distance_scale_ratio,
        )?;
        centres(
            &format!("{prefix}.angle_centres_deg"),
            &self.angle_centres_deg,
            false,
        )?;
        positive(&format!("{prefix}.angle_scale_deg"), self.angle_scale_deg)
    }

    /// Number of coded inputs for `n_rays` range finders.
    pub fn n_inputs(&self, n_rays: usize) -> usize {
        n_rays * self.range_centres.len()
            + self.distance_centres.len()
            + self.angle_centres_deg.len()
    }
}

impl WorldConfig {
    /// Checks every field; the error names the field (`world.robot_radius`), the value and the
    /// allowed range.
    pub fn validate(&self) -> Result<()> {
        let l = self.room_size;
        positive("world.room_size", l)?;
        check_finite_payoffs_and_geometry(self)?;
        self.check_fits()?;
        let t = self.turn_deg;
        if !(t.is_finite() && (0.0..=180.0).contains(&t)) {
            return Err(Error::config("world.turn_deg", t, "must be in [0, 180]"));
        }
        positive("world.move_distance", self.move_distance)?;
        if !(1..=MAX_STEPS).contains(&self.max_steps) {
            return Err(Error::config(
                "world.max_steps",
                self.max_steps,
                &format!("must be in 1..={MAX_STEPS}"),
            ));
        }
        centres("world.ray_angles_deg", &self.ray_angles_deg, false)?;
        if let Some(r) = self.max_range {
            positive("world.max_range", r)?;
        }
        self.obstacles.validate("world.obstacles")?;
        self.coding.validate("world.coding")?;
        finite("world.goal_payoff", self.goal_payoff)?;
        finite("world.crash_scale", self.crash_scale)?;
        finite("world.crash_decay", self.crash_decay)?;
        finite("world.timeout_bonus", self.timeout_bonus)?;
        check_tries(self)
    }

    /// Number of raw sensor readings: one per ray, then goal distance and goal angle (7 by default).
    pub fn n_raw(&self) -> usize {
        self.ray_angles_deg.len() + 2
    }

    /// Number of coded network inputs (26 by default, §5.2).
    pub fn n_inputs(&self) -> usize {
        self.coding.n_inputs(self.ray_angles_deg.len())
    }

    /// The free radius around a generated goal: `goal_clearance`, or `goal_radius` if unset.
    pub fn effective_goal_clearance(&self) -> f64 {
        self.goal_clearance.unwrap_or(self.goal_radius)
    }

    /// The free radius around a generated start: `robot_radius + start_clearance`.
    pub fn start_free_radius(&self) -> f64 {
        self.robot_radius + self.start_clearance
    }

    /// The checks that the robot, the goal and their clearances fit the room, and that a start
    /// can be `min_start_goal` from a goal (otherwise generation could never succeed).
    fn check_fits(&self) -> Result<()> {
        let l = self.room_size;
        let half = l / 2.0;
        let r = self.robot_radius;
        if !(r.is_finite() && r >= 0.0 && 2.0 * r < l) {
            return Err(Error::config(
                "world.robot_radius",
                r,
                &format!("must be in [0, room_size/2) = [0, {half}) (0 is a point robot)"),
            ));
        }
        let g = self.goal_radius;
        if !(g.is_finite() && g > 0.0 && 2.0 * g < l) {
            return Err(Error::config(
                "world.goal_radius",
                g,
                &format!("must be in (0, room_size/2) = (0, {half})"),
            ));
        }
        let c = self.start_clearance;
        if !(c.is_finite() && c >= 0.0 && 2.0 * (r + c) < l) {
            return Err(Error::config(
                "world.start_clearance",
                c,
                &format!(
                    "must be >= 0 with robot_radius + start_clearance < room_size/2, i.e. in \
                     [0, {}) (the start disc and its clearance must fit in the room)",
                    half - r
                ),
            ));
        }
        if let Some(gc) = self.goal_clearance {
            if !(gc.is_finite() && gc >= 0.0 && 2.0 * gc < l) {
                return Err(Error::config(
                    "world.goal_clearance",
                    gc,
                    &format!("must be null (= goal_radius) or in [0, room_size/2) = [0, {half})"),
                ));
            }
        }
        // The start lies in [s, L − s]², the goal in [q, L − q]²: they are at most
        // √2·(L − s − q) apart.
        let reach = std::f64::consts::SQRT_2
            * (l - self.start_free_radius() - self.effective_goal_clearance());
        let msg = self.min_start_goal;
        if !(msg.is_finite() && msg >= 0.0 && msg < reach) {
            return Err(Error::config(
                "world.min_start_goal",
                msg,
                &format!(
                    "must be in [0, {reach}): a start at least robot_radius + start_clearance \
                     from the walls and a goal at least the goal clearance from them are at most \
                     sqrt(2)·(room_size − both) apart"
                ),
            ));
        }
        if !self.obstacles.overlap_walls() {
            if let ObstacleConfig::Circles { radius_min, .. } = self.obstacles {
                if 2.0 * radius_min >= l {
                    return Err(Error::config(
                        "world.obstacles.radius_min",
                        radius_min,
                        &format!(
                            "must be < room_size/2 = {half} when world.obstacles.overlap_walls is \
                             false (the circle must fit in the room)"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The range finders' maximum range: `max_range`, or the room diagonal L·√2 if unset.
    pub fn effective_max_range(&self) -> f64 {
        self.max_range
            .unwrap_or(self.room_size * std::f64::consts::SQRT_2)
    }
}

/// The generator's limits: each count of tries in range, and their product (the draws one room
/// may take before `Error::Generation`) at most [`MAX_ROOM_DRAWS`].
fn check_tries(w: &WorldConfig) -> Result<()> {
    for (name, v, max) in [
        (
            "world.placement_tries",
            w.placement_tries,
            MAX_PLACEMENT_TRIES,
        ),
        ("world.room_tries", w.room_tries, MAX_ROOM_TRIES),
    ] {
        if !(1..=max).contains(&v) {
            return Err(Error::config(name, v, &format!("must be in 1..={max}")));
        }
    }
    let draws = u64::from(w.placement_tries) * u64::from(w.room_tries);
    if draws > MAX_ROOM_DRAWS {
        return Err(Error::config(
            "world.room_tries",
            w.room_tries,
            &format!(
                "placement_tries x room_tries = {draws} must be <= {MAX_ROOM_DRAWS} (start/goal draws per room)"
            ),
        ));
    }
    Ok(())
}

/// Largest room side accepted: beyond it the room's diagonal and squared distances
/// lose all precision or overflow (the same bound as `onlineq.WorldConfig.room_size`).
pub const MAX_ROOM_SIZE: f64 = 1e6;

/// Smallest polygon disc radius accepted, relative to the room side: below it the
/// random points of an obstacle coincide in floating point and its hull has zero area.
pub const MIN_POLYGON_RADIUS: f64 = 1e-9;

/// The checks of [`WorldConfig::validate`] that keep every payoff and reading finite (found by
/// the fuzz tests), so that a NaN in a learner's weights can only come from the learner.
///
/// # References
/// §5.2 (payoffs: crash `0.5·exp(−2·d/L)` ≤ 0.5, timeout = crash + 0.3).
fn check_finite_payoffs_and_geometry(w: &WorldConfig) -> Result<()> {
    if w.room_size > MAX_ROOM_SIZE {
        return Err(Error::config(
            "world.room_size",
            w.room_size,
            &format!("must be <= {MAX_ROOM_SIZE:e}"),
        ));
    }
    let (_, radius_max) = w.obstacles.radius_range();
    if radius_max > MAX_ROOM_SIZE {
        return Err(Error::config(
            "world.obstacles.radius_max",
            radius_max,
            &format!("must be <= {MAX_ROOM_SIZE:e} (larger obstacles overflow the geometry)"),
        ));
    }
    if let ObstacleConfig::Polygons { radius_min, .. } = w.obstacles {
        let least = MIN_POLYGON_RADIUS * w.room_size;
        if radius_min < least {
            return Err(Error::config(
                "world.obstacles.radius_min",
                radius_min,
                &format!("must be >= {MIN_POLYGON_RADIUS:e} * room_size = {least:e} (smaller polygons collapse to zero area)"),
            ));
        }
    }
    for (name, v) in [
        ("world.crash_scale", w.crash_scale),
        ("world.crash_decay", w.crash_decay),
    ] {
        if v < 0.0 {
            return Err(Error::config(
                name,
                v,
                "must be >= 0 (the crash payoff must stay in [0, crash_scale])",
            ));
        }
    }
    if !(w.crash_scale + w.timeout_bonus.abs()).is_finite() {
        return Err(Error::config(
            "world.timeout_bonus",
            w.timeout_bonus,
            "crash_scale + |timeout_bonus| must be finite (the timeout payoff overflows)",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field_of(e: Error) -> String {
        match e {
            Error::Config { field, .. } => field,
            other => panic!("expected a config error, got {other:?}"),
        }
    }

    #[test]
    fn defaults_are_valid_and_give_26_inputs() {
        let c = WorldConfig::v0_1();
        c.validate().unwrap();
        assert_eq!(c.n_raw(), 7);
        assert_eq!(c.n_inputs(), 26);
        assert!((c.effective_max_range() - 10.0 * 2f64.sqrt()).abs() < 1e-12);
        WorldConfig::circle_world().validate().unwrap();
    }

    #[test]
    fn rejects_negative_nan_and_too_large() {
        let mut c = WorldConfig::v0_1();
        c.robot_radius = -0.1;
        assert_eq!(field_of(c.validate().unwrap_err()), "world.robot_radius");
        c.robot_radius = f64::NAN;
        assert_eq!(field_of(c.validate().unwrap_err()), "world.robot_radius");
        c.robot_radius = 5.0;
        let e = c.validate().unwrap_err();
        assert!(e.to_string().contains("room_size/2"), "{e}");
        c.robot_radius = 0.0;
        c.validate().unwrap();
        let mut c = WorldConfig::v0_1();
        c.move_distance = f64::INFINITY;
        assert_eq!(field_of(c.validate().unwrap_err()), "world.move_distance");
        let mut c = WorldConfig::v0_1();
        c.coding.range_centres[1] = 0.0;
        assert_eq!(
            field_of(c.validate().unwrap_err()),
            "world.coding.range_centres[1]"
        );
        let mut c = WorldConfig::v0_1();
        c.ray_angles_deg.clear();
        assert_eq!(field_of(c.validate().unwrap_err()), "world.ray_angles_deg");
        let mut c = WorldConfig::v0_1();
        c.max_range = Some(0.0);
        assert_eq!(field_of(c.validate().unwrap_err()), "world.max_range");
        let mut c = WorldConfig::v0_1();
        c.min_start_goal = 15.0;
        assert_eq!(field_of(c.validate().unwrap_err()), "world.min_start_goal");
        let mut c = WorldConfig::v0_1();
        c.max_steps = 0;
        assert_eq!(field_of(c.validate().unwrap_err()), "world.max_steps");
    }

    #[test]
    fn clearances_and_reach_are_checked_against_the_room() {
        let mut c = WorldConfig::v0_1();
        c.start_clearance = -0.1;
        assert_eq!(field_of(c.validate().unwrap_err()), "world.start_clearance");
        c.start_clearance = 4.8; // 0.2 + 4.8 = L/2: the start's free disc does not fit.
        let e = c.validate().unwrap_err();
        assert!(e.to_string().contains("[0, 4.8)"), "{e}");
        c.start_clearance = 4.7;
        c.min_start_goal = 0.0;
        c.validate().unwrap();
        let mut c = WorldConfig::v0_1();
        c.goal_clearance = Some(f64::NAN);
        assert_eq!(field_of(c.validate().unwrap_err()), "world.goal_clearance");
        c.goal_clearance = Some(0.0);
        c.validate().unwrap();
        assert_eq!(c.effective_goal_clearance(), 0.0);
        assert_eq!(WorldConfig::v0_1().effective_goal_clearance(), 0.5);
        // Start in [0.2, 9.8]², goal in [0.5, 9.5]²: at most sqrt(2)·9.3 apart.
        let mut c = WorldConfig::v0_1();
        c.min_start_goal = 2f64.sqrt() * 9.3;
        assert_eq!(field_of(c.validate().unwrap_err()), "world.min_start_goal");
        c.min_start_goal = 2f64.sqrt() * 9.3 - 1e-9;
        c.validate().unwrap();
    }

    #[test]
    fn separate_obstacles_are_bounded_and_must_fit() {
        let mut c = WorldConfig::v0_1();
        c.obstacles = ObstacleConfig::polygons(3, MAX_SEPARATE_OBSTACLES + 1, 6, 0.5, 1.5);
        c.validate().unwrap();
        c.obstacles = c.obstacles.with_overlap(false, true);
        let e = c.validate().unwrap_err();
        assert!(e.to_string().contains("overlap is false"), "{e}");
        assert_eq!(field_of(e), "world.obstacles.count_max");
        c.obstacles = ObstacleConfig::circles(1, 2, 5.0, 6.0).with_overlap(true, false);
        assert_eq!(
            field_of(c.validate().unwrap_err()),
            "world.obstacles.radius_min"
        );
        c.obstacles = ObstacleConfig::circles(1, 2, 5.0, 6.0);
        c.validate().unwrap();
    }

    #[test]
    fn rejects_bad_obstacle_config() {
        let mut c = WorldConfig::v0_1();
        c.obstacles = ObstacleConfig::polygons(6, 5, 6, 0.5, 1.5);
        assert_eq!(
            field_of(c.validate().unwrap_err()),
            "world.obstacles.count_min"
        );
        c.obstacles = ObstacleConfig::polygons(3, 5, 2, 0.5, 1.5);
        assert_eq!(
            field_of(c.validate().unwrap_err()),
            "world.obstacles.points"
        );
        c.obstacles = ObstacleConfig::circles(3, 5, 1.0, 0.5);
        assert_eq!(
            field_of(c.validate().unwrap_err()),
            "world.obstacles.radius_max"
        );
    }

    #[test]
    fn serde_round_trip_and_defaults_and_unknown_fields() {
        let c = WorldConfig::circle_world();
        let s = serde_json::to_string(&c).unwrap();
        let back: WorldConfig = serde_json::from_str(&s).unwrap();
        assert_eq!(back, c);
        let partial: WorldConfig =
            serde_json::from_str(r#"{"room_size": 12.0, "obstacles": {"kind": "circles"}}"#)
                .unwrap();
        assert_eq!(partial.room_size, 12.0);
        assert_eq!(partial.robot_radius, WorldConfig::paper().robot_radius); // serde defaults: paper()
        assert!(matches!(
            partial.obstacles,
            ObstacleConfig::Circles { count_min: 3, .. }
        ));
        assert!(partial.obstacles.overlap() && partial.obstacles.overlap_walls());
        assert_eq!(
            (partial.start_clearance, partial.goal_clearance),
            (0.0, None)
        );
        let flags: WorldConfig = serde_json::from_str(
            r#"{"obstacles": {"kind": "polygons", "overlap": false, "overlap_walls": false}}"#,
        )
        .unwrap();
        assert!(!flags.obstacles.overlap() && !flags.obstacles.overlap_walls());
        assert!(serde_json::from_str::<WorldConfig>(r#"{"room_sise": 12.0}"#).is_err());
        assert!(serde_json::from_str::<WorldConfig>(
            r#"{"obstacles": {"kind": "polygons", "pointz": 4}}"#
        )
        .is_err());
    }
}
