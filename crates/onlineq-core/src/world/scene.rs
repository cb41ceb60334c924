//! The hot path of [`World`](super::World): the room's geometry and the coding constants laid out
//! once per room (and once per config) so that a step with sensing and coding does no allocation,
//! no integer division and no repeated set-up work.
//!
//! Everything here computes **bit-for-bit** the same values as the plain functions of
//! [`geometry`](super::geometry), [`sensors`](super::sensors) and [`coding`](super::coding), which
//! stay the readable specification; only the data layout and cheap, provably conservative rejects
//! differ (see `docs/performance.md`).
//!
//! # References
//! §5.1 (range finders, collisions), §5.2 (coarse coding).

use super::coding::sigmoid_in_place;
use super::config::WorldConfig;
use super::geometry::{self, may_reach_radius, ray_circle, ray_walls, wrap_pi};
use super::room::{Obstacle, Room};

/// Relative margin for deciding `hypot(x, y) <= r` from `x² + y²` without the `hypot` call; far
/// above the few-ulp error of both, so the decision is the same as with `hypot`.
const SQ_MARGIN: f64 = 1e-9;

/// One obstacle of the current room, ready for ray casts and swept-disc tests.
#[derive(Clone, Debug)]
enum Prep {
    /// A disc: centre, radius, and radius + robot radius (the swept test's disc).
    Circle { c: [f64; 2], r: f64, big: f64 },
    /// A convex polygon: edges `start..start + len` of the edge arrays.
    Polygon {
        c: [f64; 2],
        /// `bound_radius` widened exactly as `may_reach` widens it (ray casts).
        ray_r: f64,
        /// `bound_radius + robot_radius`, widened likewise (swept-disc test).
        hit_r: f64,
        /// Square of a radius beyond which the robot disc cannot touch the polygon.
        near2: f64,
        start: usize,
        len: usize,
    },
}

/// One polygon edge a → b, with the side of its capsule (the edge offset outwards by the robot
/// radius r) for the swept-disc test. The edges of all polygons of the room sit in one `Vec`, in
/// vertex order (the last edge of a polygon runs back to its vertex 0).
#[derive(Clone, Copy, Debug)]
struct Edge {
    /// Start vertex a.
    a: [f64; 2],
    /// b − a.
    e: [f64; 2],
    /// Start a' = a + n·r of the offset edge.
    oa: [f64; 2],
    /// b' − a' of the offset edge (as `ray_segment` computes it from a' and b').
    oe: [f64; 2],
    /// Whether the edge has a non-zero length (else its capsule is only the end circle).
    has_side: bool,
}

impl Edge {
    /// Edge a → b with its capsule side of radius `r`, as `geometry::ray_capsule` builds it.
    fn new(a: [f64; 2], b: [f64; 2], r: f64) -> Edge {
        let e = [b[0] - a[0], b[1] - a[1]];
        let len = e[0].hypot(e[1]);
        let (oa, ob) = if len > 0.0 {
            let n = [e[1] / len * r, -e[0] / len * r];
            ([a[0] + n[0], a[1] + n[1]], [b[0] + n[0], b[1] + n[1]])
        } else {
            (a, b)
        };
        Edge {
            a,
            e,
            oa,
            oe: [ob[0] - oa[0], ob[1] - oa[1]],
            has_side: len > 0.0,
        }
    }
}

/// `geometry::ray_segment` with the edge given as start `a` and precomputed `e = b − a`: the same
/// arithmetic, written without early returns; `f64::INFINITY` for no crossing.
#[inline(always)]
fn ray_edge(o: [f64; 2], d: [f64; 2], a: [f64; 2], e: [f64; 2]) -> f64 {
    let (ex, ey) = (e[0], e[1]);
    let denom = d[0] * ey - d[1] * ex;
    let w = [a[0] - o[0], a[1] - o[1]];
    let t = (w[0] * ey - w[1] * ex) / denom;
    let s = (w[0] * d[1] - w[1] * d[0]) / denom;
    if denom != 0.0 && t >= 0.0 && (0.0..=1.0).contains(&s) {
        t
    } else {
        f64::INFINITY
    }
}

/// Coding constants, one entry per coded input k: the reading it codes, `raw[idx[k]]`, and c_k,
/// s_k with z_k = (c_k − raw[idx[k]]) / s_k, computed once exactly as
/// [`code`](super::coding::code) computes them per call. The angle units' (θ − c)/s is written as
/// (c − θ)/(−s), the same value bit for bit (both are exact sign flips).
#[derive(Clone, Debug, Default)]
struct Coding {
    /// (idx, c, s) per input.
    units: Vec<(usize, f64, f64)>,
}

impl Coding {
    fn new(c: &super::config::CodingConfig, n_rays: usize) -> Coding {
        let mut k = Coding::default();
        let mut unit = |i: usize, c: f64, s: f64| k.units.push((i, c, s));
        for i in 0..n_rays {
            for &cj in &c.range_centres {
                unit(i, cj, cj * c.range_scale_ratio);
            }
        }
        for &cj in &c.distance_centres {
            unit(n_rays, cj, cj * c.distance_scale_ratio);
        }
        let s = c.angle_scale_deg.to_radians();
        for &cj in &c.angle_centres_deg {
            unit(n_rays + 1, cj.to_radians(), -s);
        }
        k
    }
}

/// Per-config and per-room precomputation of a [`World`](super::World).
#[derive(Clone, Debug)]
pub(crate) struct Scene {
    size: f64,
    robot_radius: f64,
    max_range: f64,
    /// Ray angles relative to the heading, radians (`a.to_radians()`).
    ray_rad: Vec<f64>,
    /// Absolute angle and unit direction of each ray at the current pose.
    ray_dirs: Vec<(f64, [f64; 2])>,
    /// Heading the directions in `ray_dirs` were computed for (NaN: none yet).
    dirs_heading: f64,
    coding: Coding,
    obstacles: Vec<Prep>,
    edges: Vec<Edge>,
}

impl Scene {
    /// The config part; call [`Scene::set_room`] before use.
    pub(crate) fn new(cfg: &WorldConfig) -> Scene {
        let c = &cfg.coding;
        Scene {
            size: cfg.room_size,
            robot_radius: cfg.robot_radius,
            max_range: cfg.effective_max_range(),
            ray_rad: cfg.ray_angles_deg.iter().map(|a| a.to_radians()).collect(),
            ray_dirs: vec![(f64::NAN, [0.0; 2]); cfg.ray_angles_deg.len()],
            dirs_heading: f64::NAN,
            coding: Coding::new(c, cfg.ray_angles_deg.len()),
            obstacles: Vec::new(),
            edges: Vec::new(),
        }
    }

    /// Lays out `room`'s obstacles, reusing the buffers' capacity.
    pub(crate) fn set_room(&mut self, room: &Room) {
        self.obstacles.clear();
        self.edges.clear();
        let rr = self.robot_radius;
        for obs in &room.obstacles {
            self.obstacles.push(match obs {
                Obstacle::Circle { centre, radius } => Prep::Circle {
                    c: *centre,
                    r: *radius,
                    big: radius + rr,
                },
                Obstacle::Polygon {
                    vertices,
                    centre,
                    bound_radius,
                } => {
                    let start = self.edges.len();
                    let n = vertices.len();
                    for i in 0..n {
                        let b = if i + 1 == n {
                            vertices[0]
                        } else {
                            vertices[i + 1]
                        };
                        self.edges.push(Edge::new(vertices[i], b, rr));
                    }
                    let near = (bound_radius + rr) * (1.0 + SQ_MARGIN) + SQ_MARGIN;
                    Prep::Polygon {
                        c: *centre,
                        ray_r: may_reach_radius(*bound_radius),
                        hit_r: may_reach_radius(bound_radius + rr),
                        near2: near * near,
                        start,
                        len: n,
                    }
                }
            });
        }
    }

    /// Whether the ray `o + t·d`, t ∈ [0, limit], can meet the disc (c, r) with `r` already
    /// widened: `geometry::may_reach` without the widening.
    #[inline(always)]
    fn may_reach(o: [f64; 2], d: [f64; 2], c: [f64; 2], r: f64, limit: f64) -> bool {
        let w = [c[0] - o[0], c[1] - o[1]];
        let tc = w[0] * d[0] + w[1] * d[1];
        let perp2 = (w[0] * w[0] + w[1] * w[1]) - tc * tc;
        if perp2 > r * r || tc < -r {
            return false;
        }
        tc - (r * r - perp2).max(0.0).sqrt() <= limit
    }

    /// `sensors::cast_ray` from `o` along the unit direction `d`.
    #[inline]
    fn cast(&self, o: [f64; 2], d: [f64; 2]) -> f64 {
        let mut best = ray_walls(o, d, self.size).min(self.max_range);
        for obs in &self.obstacles {
            let t = match *obs {
                Prep::Circle { c, r, .. } => match ray_circle(o, d, c, r) {
                    Some(t) => t,
                    None => continue,
                },
                Prep::Polygon {
                    c,
                    ray_r,
                    start,
                    len,
                    ..
                } => {
                    if !Self::may_reach(o, d, c, ray_r, best) {
                        continue;
                    }
                    let mut m = f64::INFINITY;
                    for e in &self.edges[start..start + len] {
                        m = m.min(ray_edge(o, d, e.a, e.e));
                    }
                    m
                }
            };
            if t <= best {
                best = best.min(t);
            }
        }
        best
    }

    /// Writes the raw readings (`sensors::sense`) at position `p`, heading `heading` into `out`,
    /// and remembers each ray's direction (kept as they are while the heading does not change, so
    /// a step without a turn needs no `sin`/`cos`).
    pub(crate) fn sense(&mut self, room: &Room, p: [f64; 2], heading: f64, out: &mut [f64]) {
        let n = self.ray_rad.len();
        assert_eq!(out.len(), n + 2, "sense: out must have n_raw() entries");
        if heading.to_bits() != self.dirs_heading.to_bits() {
            for (dir, &a) in self.ray_dirs.iter_mut().zip(&self.ray_rad) {
                let angle = heading + a;
                *dir = (angle, [angle.cos(), angle.sin()]);
            }
            self.dirs_heading = heading;
        }
        for i in 0..n {
            out[i] = self.cast(p, self.ray_dirs[i].1);
        }
        let g = room.goal;
        out[n] = (g[0] - p[0]).hypot(g[1] - p[1]);
        out[n + 1] = wrap_pi((g[1] - p[1]).atan2(g[0] - p[0]) - heading);
    }

    /// `[cos, sin]` of `heading`, reusing a ray direction of the last [`Scene::sense`] when its
    /// angle is bit-for-bit `heading` (the straight-ahead ray and a turn equal to a ray angle).
    #[inline]
    pub(crate) fn direction(&self, heading: f64) -> [f64; 2] {
        for &(a, d) in &self.ray_dirs {
            if a.to_bits() == heading.to_bits() {
                return d;
            }
        }
        [heading.cos(), heading.sin()]
    }

    /// Whether `hypot(x, y) <= r`, deciding from x² + y² unless it is within rounding of r².
    #[inline(always)]
    fn within(x: f64, y: f64, r: f64) -> bool {
        let q = x * x + y * y;
        let r2 = r * r;
        if q > r2 * (1.0 + SQ_MARGIN) {
            false
        } else if q < r2 * (1.0 - SQ_MARGIN) {
            true
        } else {
            x.hypot(y) <= r
        }
    }

    /// `geometry::dist_point_obstacle(p, polygon) <= radius` for the polygon with edges
    /// `start..start + len`.
    fn polygon_touches(&self, p: [f64; 2], start: usize, len: usize, radius: f64) -> bool {
        let edges = &self.edges[start..start + len];
        let inside = edges
            .iter()
            .all(|e| e.e[0] * (p[1] - e.a[1]) - e.e[1] * (p[0] - e.a[0]) >= 0.0);
        if inside {
            return true;
        }
        edges.iter().any(|edge| {
            let (a, e) = (edge.a, edge.e);
            let len2 = e[0] * e[0] + e[1] * e[1];
            let s = if len2 > 0.0 {
                (((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let q = [a[0] + s * e[0], a[1] + s * e[1]];
            Self::within(p[0] - q[0], p[1] - q[1], radius)
        })
    }

    /// `geometry::first_contact(room, p, dir, length, robot_radius)`.
    pub(crate) fn first_contact(&self, p: [f64; 2], dir: [f64; 2], length: f64) -> Option<f64> {
        let radius = self.robot_radius;
        let mut best = geometry::wall_contact(self.size, radius, p, dir)?;
        if best == 0.0 {
            return Some(0.0);
        }
        for obs in &self.obstacles {
            let limit = best.min(length);
            let hit = match *obs {
                Prep::Circle { c, big, .. } => {
                    if Self::within(p[0] - c[0], p[1] - c[1], big) {
                        return Some(0.0);
                    }
                    ray_circle(p, dir, c, big)
                }
                Prep::Polygon {
                    c,
                    hit_r,
                    near2,
                    start,
                    len,
                    ..
                } => {
                    if !Self::may_reach(p, dir, c, hit_r, limit) {
                        continue;
                    }
                    let w = [p[0] - c[0], p[1] - c[1]];
                    if w[0] * w[0] + w[1] * w[1] <= near2
                        && self.polygon_touches(p, start, len, radius)
                    {
                        return Some(0.0);
                    }
                    let mut m = f64::INFINITY;
                    for e in &self.edges[start..start + len] {
                        // The capsule of the edge: the circle at its start vertex and the side.
                        let mut cap = ray_circle(p, dir, e.a, radius).unwrap_or(f64::INFINITY);
                        if e.has_side {
                            cap = cap.min(ray_edge(p, dir, e.oa, e.oe));
                        }
                        m = m.min(cap);
                    }
                    (m < f64::INFINITY).then_some(m)
                }
            };
            if let Some(t) = hit {
                best = best.min(t);
            }
        }
        (best <= length).then_some(best.max(0.0))
    }

    /// Writes the coded inputs of the raw readings `raw` into `out` (`coding::code`).
    pub(crate) fn code(&self, raw: &[f64], out: &mut [f64]) {
        let k = &self.coding;
        assert_eq!(
            raw.len(),
            self.ray_rad.len() + 2,
            "code: raw must have n_rays + 2 entries"
        );
        assert_eq!(
            out.len(),
            k.units.len(),
            "code: out must have n_inputs entries"
        );
        for (o, &(i, c, s)) in out.iter_mut().zip(&k.units) {
            *o = (c - raw[i]) / s;
        }
        sigmoid_in_place(out);
    }
}
