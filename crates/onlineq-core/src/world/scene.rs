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
use super::shapes::{Obstacle, Room};
use crate::fastmath::exact_reciprocal;

/// Relative margin for deciding `hypot(x, y) <= r` from `x² + y²` without the `hypot` call; far
/// above the few-ulp error of both, so the decision is the same as with `hypot`.
const SQ_MARGIN: f64 = 1e-9;

/// Relative and absolute slack of the per-pose cull of [`Scene::sense`], on top of the
/// bounding radii already widened for the per-ray rejects: far above the rounding of the cross
/// and dot products it compares, so it only drops obstacles that no ray can reach.
const CULL_SLACK: f64 = 1e-9;

/// One obstacle of the current room, ready for ray casts and swept-disc tests.
#[derive(Clone, Copy, Debug)]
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
/// vertex order (the last edge of a polygon runs back to its vertex 0). The capsule side is only
/// built when the swept-disc test first reaches the polygon (it costs a `hypot`, and most
/// polygons of a room are never approached).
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
    /// Edge a → b, its capsule side not built yet.
    fn new(a: [f64; 2], b: [f64; 2]) -> Edge {
        let e = [b[0] - a[0], b[1] - a[1]];
        Edge {
            a,
            e,
            oa: a,
            oe: e,
            has_side: false,
        }
    }

    /// This edge (ending at `b`) with its capsule side of radius `r`, as
    /// `geometry::ray_capsule` builds it.
    fn with_side(self, b: [f64; 2], r: f64) -> Edge {
        let (a, e) = (self.a, self.e);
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

/// Coding constants, one entry per coded input k: its position in the output, the reading it
/// codes, `raw[idx]`, and c_k, s_k with z_k = (c_k − raw[idx]) / s_k, computed once exactly as
/// [`code`](super::coding::code) computes them per call. The angle units' (θ − c)/s is written as
/// (c − θ)/(−s), the same value bit for bit (both are exact sign flips). The units whose s_k is a
/// power of two (the paper's range and distance units) multiply by its exact reciprocal instead
/// ([`exact_reciprocal`]: the same bits, and a division costs several multiplies).
#[derive(Clone, Debug, Default)]
struct Coding {
    /// (output position, idx, c_k, 1/s_k) of the units that multiply.
    by_reciprocal: Vec<(usize, usize, f64, f64)>,
    /// (output position, idx, c_k, s_k) of the units that divide.
    by_division: Vec<(usize, usize, f64, f64)>,
}

impl Coding {
    fn new(c: &super::config::CodingConfig, n_rays: usize) -> Coding {
        let mut k = Coding::default();
        let mut out = 0;
        let mut unit = |i: usize, c: f64, s: f64| {
            match exact_reciprocal(s) {
                Some(r) => k.by_reciprocal.push((out, i, c, r)),
                None => k.by_division.push((out, i, c, s)),
            }
            out += 1;
        };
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

    fn len(&self) -> usize {
        self.by_reciprocal.len() + self.by_division.len()
    }
}

/// log2 of the number of entries of [`TrigCache`].
const TRIG_BITS: u32 = 7;

/// `[cos a, sin a]` of recently used angles a, keyed by the bits of a: a direct-mapped cache
/// (one entry per slot, the newest wins). The value is a pure function of the key, computed by
/// the same `cos`/`sin` calls as without the cache, so a hit gives the same bits as the calls.
///
/// It pays because headings recur bit for bit: the heading only changes by ±`turn_deg`, and
/// after a turn of 15° the new heading is bit for bit the old heading + 15° (the +15° ray's
/// angle), after turning back often the old heading again. In the paper's world most ray
/// directions after a turn are found here (see `docs/performance.md`).
#[derive(Clone, Debug)]
struct TrigCache {
    /// (angle bits, [cos, sin]); every slot starts as the angle 0 with its true cosine and sine.
    slots: Vec<(u64, [f64; 2])>,
}

impl TrigCache {
    fn new() -> TrigCache {
        let zero = 0.0f64;
        TrigCache {
            slots: vec![(zero.to_bits(), [zero.cos(), zero.sin()]); 1 << TRIG_BITS],
        }
    }

    /// `[angle.cos(), angle.sin()]`.
    #[inline(always)]
    fn cos_sin(&mut self, angle: f64) -> [f64; 2] {
        let key = angle.to_bits();
        // Fibonacci hashing: the top bits of key · 2^64/φ.
        let i = (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - TRIG_BITS)) as usize;
        let slot = &mut self.slots[i];
        if slot.0 != key {
            *slot = (key, [angle.cos(), angle.sin()]);
        }
        slot.1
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
    /// Unit direction of each ray at the current pose.
    ray_dirs: Vec<[f64; 2]>,
    /// Heading the directions in `ray_dirs` were computed for (NaN: none yet).
    dirs_heading: f64,
    trig: TrigCache,
    /// The rays with the smallest and the largest angle when all angles lie within a span below
    /// 180° (a fan that a half-plane test can bound); `None` otherwise.
    fan: Option<(usize, usize)>,
    coding: Coding,
    obstacles: Vec<Prep>,
    /// Per obstacle: its bounding disc for the per-pose cull (centre, widened radius).
    discs: Vec<([f64; 2], f64)>,
    /// The obstacles the rays of the current pose may reach (indices into `obstacles`).
    candidates: Vec<usize>,
    edges: Vec<Edge>,
    /// Per obstacle: whether its edges' capsule sides are built (see [`Edge`]).
    sided: Vec<bool>,
    /// The position and the goal of the last goal reading (NaN: none in this room), its goal
    /// distance and `atan2` of the goal direction: a turn without a move needs neither call
    /// again. Keyed by the goal too, since `World::restart` moves the goal in the same room.
    goal_from: ([f64; 2], [f64; 2], f64, f64),
}

/// The indices of the rays with the smallest and the largest angle (radians, relative to the
/// heading) if their span is below 179° (then every ray lies between the two, on the inner side
/// of both), else `None`.
fn fan(ray_rad: &[f64]) -> Option<(usize, usize)> {
    let by = |f: fn(&f64, &f64) -> std::cmp::Ordering| {
        (0..ray_rad.len()).min_by(|&i, &j| f(&ray_rad[i], &ray_rad[j]))
    };
    let lo = by(f64::total_cmp)?;
    let hi = by(|a, b| b.total_cmp(a))?;
    (ray_rad[hi] - ray_rad[lo] < 179f64.to_radians()).then_some((lo, hi))
}

impl Scene {
    /// The config part; call [`Scene::set_room`] before use.
    pub(crate) fn new(cfg: &WorldConfig) -> Scene {
        let c = &cfg.coding;
        let ray_rad: Vec<f64> = cfg.ray_angles_deg.iter().map(|a| a.to_radians()).collect();
        Scene {
            size: cfg.room_size,
            robot_radius: cfg.robot_radius,
            max_range: cfg.effective_max_range(),
            ray_dirs: vec![[0.0; 2]; ray_rad.len()],
            dirs_heading: f64::NAN,
            trig: TrigCache::new(),
            fan: fan(&ray_rad),
            ray_rad,
            coding: Coding::new(c, cfg.ray_angles_deg.len()),
            obstacles: Vec::new(),
            discs: Vec::new(),
            candidates: Vec::new(),
            edges: Vec::new(),
            sided: Vec::new(),
            goal_from: ([f64::NAN; 2], [f64::NAN; 2], 0.0, 0.0),
        }
    }

    /// Lays out `room`'s obstacles, reusing the buffers' capacity.
    pub(crate) fn set_room(&mut self, room: &Room) {
        self.obstacles.clear();
        self.discs.clear();
        self.edges.clear();
        self.sided.clear();
        self.sided.resize(room.obstacles.len(), false);
        self.goal_from.0 = [f64::NAN; 2];
        let rr = self.robot_radius;
        for obs in &room.obstacles {
            let (c, r) = match obs {
                Obstacle::Circle { centre, radius } => (*centre, *radius),
                Obstacle::Polygon {
                    centre,
                    bound_radius,
                    ..
                } => (*centre, *bound_radius),
            };
            let r = may_reach_radius(may_reach_radius(r));
            self.discs.push((c, r));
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
                        self.edges.push(Edge::new(vertices[i], b));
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

    /// `sensors::cast_ray` from `o` along the unit direction `d`, testing the obstacles in
    /// `candidates` (a superset of those the ray can reach).
    #[inline]
    fn cast(&self, o: [f64; 2], d: [f64; 2]) -> f64 {
        let mut best = ray_walls(o, d, self.size).min(self.max_range);
        for &j in &self.candidates {
            let t = match self.obstacles[j] {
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

    /// Fills `candidates` with the obstacles some ray from `p` may reach: with the rays in a fan
    /// ([`fan`]), an obstacle whose bounding disc lies wholly beyond the fan's outer rays, or
    /// wholly behind both of them, is left out (no ray can meet it, and so no ray's reading can
    /// change: the readings are minima over the obstacles met); otherwise every obstacle.
    fn cull(&mut self, p: [f64; 2]) {
        self.candidates.clear();
        let Some((lo, hi)) = self.fan else {
            self.candidates.extend(0..self.obstacles.len());
            return;
        };
        let (dl, dh) = (self.ray_dirs[lo], self.ray_dirs[hi]);
        for (j, &(c, r)) in self.discs.iter().enumerate() {
            let w = [c[0] - p[0], c[1] - p[1]];
            let m = r + CULL_SLACK * (w[0].abs() + w[1].abs() + r);
            // Left of the leftmost ray, right of the rightmost one, or behind both.
            let left = dh[0] * w[1] - dh[1] * w[0];
            let right = w[0] * dl[1] - w[1] * dl[0];
            let behind_l = w[0] * dl[0] + w[1] * dl[1];
            let behind_h = w[0] * dh[0] + w[1] * dh[1];
            if !(left > m || right > m || (behind_l < -m && behind_h < -m)) {
                self.candidates.push(j);
            }
        }
    }

    /// Writes the raw readings (`sensors::sense`) at position `p`, heading `heading` into `out`,
    /// and remembers each ray's direction (kept as they are while the heading does not change, so
    /// a step without a turn needs no `sin`/`cos`; after a turn most are found in the cache).
    pub(crate) fn sense(&mut self, room: &Room, p: [f64; 2], heading: f64, out: &mut [f64]) {
        let n = self.ray_rad.len();
        assert_eq!(out.len(), n + 2, "sense: out must have n_raw() entries");
        if heading.to_bits() != self.dirs_heading.to_bits() {
            for (dir, &a) in self.ray_dirs.iter_mut().zip(&self.ray_rad) {
                *dir = self.trig.cos_sin(heading + a);
            }
            self.dirs_heading = heading;
        }
        self.cull(p);
        for i in 0..n {
            out[i] = self.cast(p, self.ray_dirs[i]);
        }
        let (at, to, dist, angle) = &mut self.goal_from;
        let g = room.goal;
        let bits = |v: [f64; 2]| v.map(f64::to_bits);
        if bits(p) != bits(*at) || bits(g) != bits(*to) {
            (*at, *to) = (p, g);
            *dist = (g[0] - p[0]).hypot(g[1] - p[1]);
            *angle = (g[1] - p[1]).atan2(g[0] - p[0]);
        }
        out[n] = *dist;
        out[n + 1] = wrap_pi(*angle - heading);
    }

    /// `[cos, sin]` of `heading` (through the cache: after a turn by a ray angle, the direction
    /// of that ray at the last pose).
    #[inline]
    pub(crate) fn direction(&mut self, heading: f64) -> [f64; 2] {
        self.trig.cos_sin(heading)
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

    /// Builds the capsule sides of the edges `start..start + len` of obstacle `j` (once).
    fn build_sides(&mut self, j: usize, start: usize, len: usize) {
        if self.sided[j] {
            return;
        }
        for k in start..start + len {
            let b = self.edges[if k + 1 == start + len { start } else { k + 1 }].a;
            self.edges[k] = self.edges[k].with_side(b, self.robot_radius);
        }
        self.sided[j] = true;
    }

    /// `geometry::first_contact(room, p, dir, length, robot_radius)`.
    pub(crate) fn first_contact(&mut self, p: [f64; 2], dir: [f64; 2], length: f64) -> Option<f64> {
        let radius = self.robot_radius;
        let mut best = geometry::wall_contact(self.size, radius, p, dir)?;
        if best == 0.0 {
            return Some(0.0);
        }
        for j in 0..self.obstacles.len() {
            let limit = best.min(length);
            let hit = match self.obstacles[j] {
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
                    self.build_sides(j, start, len);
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
        assert_eq!(out.len(), k.len(), "code: out must have n_inputs entries");
        for &(o, i, c, r) in &k.by_reciprocal {
            out[o] = (c - raw[i]) * r;
        }
        for &(o, i, c, s) in &k.by_division {
            out[o] = (c - raw[i]) / s;
        }
        sigmoid_in_place(out);
    }
}
