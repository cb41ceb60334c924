//! Small pure 2-D geometry functions: convex hull, point-in-polygon, distances, ray casts and the
//! swept-disc first contact used to detect crashes.
//!
//! Points and vectors are `[f64; 2]`. Polygons are convex with counter-clockwise vertices and no
//! repeated last vertex.
//!
//! # References
//! §5.1: "accurate distance measurements to obstructions"; "an action results in a collision".

use super::shapes::{Obstacle, Room};
use std::f64::consts::{PI, TAU};

/// Relative slack on bounding-circle rejects so that rounding never skips a tangent hit.
const BOUND_SLACK: f64 = 1e-9;

/// A bounding radius `r` widened by [`BOUND_SLACK`] for the rejects.
#[inline]
pub(crate) fn may_reach_radius(r: f64) -> f64 {
    r * (1.0 + BOUND_SLACK) + BOUND_SLACK
}

/// Vertex `i + 1` of a polygon of `n` vertices, wrapping to 0 (a compare, not an integer division).
#[inline(always)]
fn next(verts: &[[f64; 2]], i: usize) -> [f64; 2] {
    if i + 1 == verts.len() {
        verts[0]
    } else {
        verts[i + 1]
    }
}

/// `a − b`.
#[inline]
pub fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

/// Dot product.
#[inline]
pub fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// 2-D cross product (z of a × b).
#[inline]
pub fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Euclidean distance |a − b|.
#[inline]
pub fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = sub(a, b);
    d[0].hypot(d[1])
}

/// Orientation of `o → a → b`: > 0 counter-clockwise, < 0 clockwise, 0 collinear.
#[inline]
pub fn orient(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    cross(sub(a, o), sub(b, o))
}

/// `x.rem_euclid(2π)`, bit for bit, without the `fmod` call for x ∈ (−2π, 4π): there `fmod` is
/// x, x − 2π (exact by Sterbenz's lemma) or x followed by + 2π.
#[inline]
fn rem_tau(x: f64) -> f64 {
    if (0.0..TAU).contains(&x) {
        x
    } else if (TAU..2.0 * TAU).contains(&x) {
        x - TAU
    } else if x < 0.0 && x > -TAU {
        x + TAU
    } else {
        x.rem_euclid(TAU)
    }
}

/// Angle wrapped to (−π, π] (exactly −π maps to +π).
#[inline]
pub fn wrap_pi(a: f64) -> f64 {
    let w = rem_tau(a + PI) - PI;
    if w <= -PI {
        PI
    } else {
        w
    }
}

/// Angle wrapped to [0, 2π).
#[inline]
pub fn wrap_two_pi(a: f64) -> f64 {
    let w = rem_tau(a);
    if w >= TAU {
        0.0
    } else {
        w
    }
}

/// Convex hull by Andrew's monotone chain: counter-clockwise, starting at the lowest-x (then
/// lowest-y) point, collinear and duplicate points dropped. Fewer than 3 vertices are returned when
/// the points are all collinear or coincide. Points must be finite.
pub fn convex_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut pts = points.to_vec();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * pts.len());
    for &p in &pts {
        while hull.len() >= 2 && orient(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(p);
    }
    let lower = hull.len() + 1;
    for &p in pts.iter().rev().skip(1) {
        while hull.len() >= lower && orient(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
            hull.pop();
        }
        hull.push(p);
    }
    hull.pop();
    hull
}

/// Whether `p` is inside or on the boundary of the convex counter-clockwise polygon `verts`.
pub fn point_in_convex_polygon(p: [f64; 2], verts: &[[f64; 2]]) -> bool {
    let n = verts.len();
    (0..n).all(|i| orient(verts[i], next(verts, i), p) >= 0.0)
}

/// Distance from `p` to the segment `a`–`b`.
pub fn dist_point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    dist(p, closest_point_segment(p, a, b))
}

/// Distance from `p` to an obstacle (0 inside it).
pub fn dist_point_obstacle(p: [f64; 2], obs: &Obstacle) -> f64 {
    match obs {
        Obstacle::Circle { centre, radius } => (dist(p, *centre) - radius).max(0.0),
        Obstacle::Polygon { vertices, .. } => {
            if point_in_convex_polygon(p, vertices) {
                return 0.0;
            }
            let n = vertices.len();
            (0..n)
                .map(|i| dist_point_segment(p, vertices[i], next(vertices, i)))
                .fold(f64::INFINITY, f64::min)
        }
    }
}

/// The point of the segment `a`–`b` closest to `p`.
pub fn closest_point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    let e = sub(b, a);
    let len2 = dot(e, e);
    let s = if len2 > 0.0 {
        (dot(sub(p, a), e) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    [a[0] + s * e[0], a[1] + s * e[1]]
}

/// The point of an obstacle's region closest to `p` (`p` itself when `p` is inside or on it).
pub fn closest_point_obstacle(p: [f64; 2], obs: &Obstacle) -> [f64; 2] {
    match obs {
        Obstacle::Circle { centre, radius } => {
            let w = sub(p, *centre);
            let d = w[0].hypot(w[1]);
            if d <= *radius {
                p
            } else {
                [centre[0] + w[0] / d * radius, centre[1] + w[1] / d * radius]
            }
        }
        Obstacle::Polygon { vertices, .. } => {
            if point_in_convex_polygon(p, vertices) {
                return p;
            }
            let n = vertices.len();
            let mut best = (f64::INFINITY, p);
            for i in 0..n {
                let q = closest_point_segment(p, vertices[i], next(vertices, i));
                let d = dist(p, q);
                if d < best.0 {
                    best = (d, q);
                }
            }
            best.1
        }
    }
}

/// Whether two obstacles' closed regions share a point (touching counts as overlapping).
/// Polygons are convex and counter-clockwise: they are apart iff one's edge has all of the
/// other's vertices strictly outside it (the separating axis theorem for convex polygons).
pub fn obstacles_overlap(a: &Obstacle, b: &Obstacle) -> bool {
    match (a, b) {
        (
            Obstacle::Circle {
                centre: c1,
                radius: r1,
            },
            Obstacle::Circle {
                centre: c2,
                radius: r2,
            },
        ) => dist(*c1, *c2) <= r1 + r2,
        (Obstacle::Circle { centre, radius }, poly @ Obstacle::Polygon { .. })
        | (poly @ Obstacle::Polygon { .. }, Obstacle::Circle { centre, radius }) => {
            dist_point_obstacle(*centre, poly) <= *radius
        }
        (
            Obstacle::Polygon {
                vertices: va,
                centre: ca,
                bound_radius: ra,
            },
            Obstacle::Polygon {
                vertices: vb,
                centre: cb,
                bound_radius: rb,
            },
        ) => {
            if dist(*ca, *cb) > may_reach_radius(ra + rb) {
                return false;
            }
            let apart = |p: &[[f64; 2]], q: &[[f64; 2]]| {
                (0..p.len()).any(|i| {
                    let (s, e) = (p[i], next(p, i));
                    q.iter().all(|&v| orient(s, e, v) < 0.0)
                })
            };
            !(apart(va, vb) || apart(vb, va))
        }
    }
}

/// Whether an obstacle lies inside the room [0, size]² (touching a wall is inside).
pub fn obstacle_inside_room(obs: &Obstacle, size: f64) -> bool {
    let within = |v: f64| (0.0..=size).contains(&v);
    match obs {
        Obstacle::Circle { centre, radius } => centre
            .iter()
            .all(|&c| within(c - radius) && within(c + radius)),
        Obstacle::Polygon { vertices, .. } => vertices.iter().all(|v| within(v[0]) && within(v[1])),
    }
}

/// Parameter t ≥ 0 where the ray `o + t·d` crosses the segment `a`–`b` (endpoints included), or
/// `None` (also when parallel; a collinear overlap is found through the adjacent edges).
#[inline]
pub fn ray_segment(o: [f64; 2], d: [f64; 2], a: [f64; 2], b: [f64; 2]) -> Option<f64> {
    let e = sub(b, a);
    let denom = cross(d, e);
    if denom == 0.0 {
        return None;
    }
    let w = sub(a, o);
    let t = cross(w, e) / denom;
    let s = cross(w, d) / denom;
    (t >= 0.0 && (0.0..=1.0).contains(&s)).then_some(t)
}

/// Smallest t ≥ 0 where the ray `o + t·d` (d a unit vector) is on the circle of centre `c` and
/// radius `r` (the entry point from outside, the exit point from inside), or `None`.
#[inline]
pub fn ray_circle(o: [f64; 2], d: [f64; 2], c: [f64; 2], r: f64) -> Option<f64> {
    let w = sub(o, c);
    let b = dot(w, d);
    let q = dot(w, w) - r * r;
    let disc = b * b - q;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    let t1 = -b - sq;
    if t1 >= 0.0 {
        return Some(t1);
    }
    let t2 = -b + sq;
    (t2 >= 0.0).then_some(t2)
}

/// Whether the ray `o + t·d`, t ∈ [0, limit], can meet the disc of centre `c` and radius `r`
/// (a cheap, conservative reject).
#[inline]
fn may_reach(o: [f64; 2], d: [f64; 2], c: [f64; 2], r: f64, limit: f64) -> bool {
    let r = may_reach_radius(r);
    let w = sub(c, o);
    let tc = dot(w, d);
    let perp2 = dot(w, w) - tc * tc;
    if perp2 > r * r || tc < -r {
        return false;
    }
    tc - (r * r - perp2).max(0.0).sqrt() <= limit
}

/// Distance along the ray from `o` in direction `d` (unit) to the first wall of [0, L]², clamped ≥ 0.
#[inline]
pub fn ray_walls(o: [f64; 2], d: [f64; 2], size: f64) -> f64 {
    let mut best = f64::INFINITY;
    for k in 0..2 {
        if d[k] > 0.0 {
            best = best.min((size - o[k]) / d[k]);
        } else if d[k] < 0.0 {
            best = best.min(o[k] / -d[k]);
        }
    }
    best.max(0.0)
}

/// Distance along the ray `o + t·d` (d unit) to the boundary of an obstacle, if at most `limit`.
pub fn ray_obstacle(o: [f64; 2], d: [f64; 2], obs: &Obstacle, limit: f64) -> Option<f64> {
    match obs {
        Obstacle::Circle { centre, radius } => ray_circle(o, d, *centre, *radius),
        Obstacle::Polygon {
            vertices,
            centre,
            bound_radius,
        } => {
            if !may_reach(o, d, *centre, *bound_radius, limit) {
                return None;
            }
            let n = vertices.len();
            (0..n)
                .filter_map(|i| ray_segment(o, d, vertices[i], next(vertices, i)))
                .reduce(f64::min)
        }
    }
    .filter(|&t| t <= limit)
}

/// First contact of the ray with the capsule of edge `a`–`b` of a counter-clockwise polygon: the
/// two end circles of radius `r` and the edge offset outwards by `r`. Assumes `o` is outside.
#[inline]
fn ray_capsule(o: [f64; 2], d: [f64; 2], a: [f64; 2], b: [f64; 2], r: f64) -> Option<f64> {
    let e = sub(b, a);
    let len = e[0].hypot(e[1]);
    let mut best = ray_circle(o, d, a, r);
    if len > 0.0 {
        // Outward normal of a counter-clockwise edge: the right-hand side of a → b.
        let n = [e[1] / len * r, -e[0] / len * r];
        let hit = ray_segment(o, d, [a[0] + n[0], a[1] + n[1]], [b[0] + n[0], b[1] + n[1]]);
        best = match (best, hit) {
            (Some(x), Some(y)) => Some(x.min(y)),
            (x, y) => x.or(y),
        };
    }
    // The circle at `b` is the start circle of the next edge.
    best
}

/// The walls' part of [`first_contact`]: `None` never; `Some(0)` when the disc's centre is already
/// outside `[radius, size − radius]²`, else the distance along `dir` (unit) to that box's boundary
/// (infinite for a zero direction). Shared by the per-room scene.
#[inline]
pub fn wall_contact(size: f64, radius: f64, p: [f64; 2], dir: [f64; 2]) -> Option<f64> {
    let (lo, hi) = (radius, size - radius);
    if p[0] < lo || p[0] > hi || p[1] < lo || p[1] > hi {
        return Some(0.0);
    }
    let mut best = f64::INFINITY;
    for k in 0..2 {
        if dir[k] > 0.0 {
            best = best.min((hi - p[k]) / dir[k]);
        } else if dir[k] < 0.0 {
            best = best.min((p[k] - lo) / -dir[k]);
        }
    }
    Some(best)
}

/// Smallest t ∈ [0, length] where the disc of `radius` centred at `p + t·dir` (dir a unit vector)
/// touches an obstacle or a wall (the centre leaves [radius, L − radius]²), or `None`.
///
/// Returns `Some(0.0)` when the disc already touches an obstacle at t = 0 (distance ≤ radius) or
/// its centre is already outside [radius, L − radius]². A centre exactly on that band's edge only
/// crashes when moving outwards. Polygons are tested as the union of their edge capsules (exact
/// Minkowski sum with the disc) after a bounding-circle reject; circles as circles of radius
/// R + radius.
///
/// # References
/// §5.1 "until an action results in a collision with an obstacle".
pub fn first_contact(
    room: &Room,
    p: [f64; 2],
    dir: [f64; 2],
    length: f64,
    radius: f64,
) -> Option<f64> {
    let mut best = wall_contact(room.size, radius, p, dir)?;
    if best == 0.0 {
        return Some(0.0);
    }
    for obs in &room.obstacles {
        let limit = best.min(length);
        let hit = match obs {
            Obstacle::Circle {
                centre,
                radius: rad,
            } => {
                let big = rad + radius;
                if dist(p, *centre) <= big {
                    return Some(0.0);
                }
                ray_circle(p, dir, *centre, big)
            }
            Obstacle::Polygon {
                vertices,
                centre,
                bound_radius,
            } => {
                if !may_reach(p, dir, *centre, bound_radius + radius, limit) {
                    continue;
                }
                if dist_point_obstacle(p, obs) <= radius {
                    return Some(0.0);
                }
                let n = vertices.len();
                (0..n)
                    .filter_map(|i| ray_capsule(p, dir, vertices[i], next(vertices, i), radius))
                    .reduce(f64::min)
            }
        };
        if let Some(t) = hit {
            best = best.min(t);
        }
    }
    (best <= length).then_some(best.max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::room::Pose;

    #[test]
    fn wall_contact_is_zero_outside_the_box_and_the_distance_on_its_edges() {
        // the box of the disc's centre is [0.5, 9.5]² (size 10, radius 0.5)
        let (size, r) = (10.0, 0.5);
        for p in [[0.2, 5.0], [9.8, 5.0], [5.0, 0.2], [5.0, 9.8]] {
            assert_eq!(
                wall_contact(size, r, p, [1.0, 0.0]),
                Some(0.0),
                "{p:?} is outside"
            );
        }
        // on an edge, inside: the distance to the far side, along the direction
        assert_eq!(wall_contact(size, r, [0.5, 5.0], [1.0, 0.0]), Some(9.0));
        assert_eq!(wall_contact(size, r, [9.5, 5.0], [-1.0, 0.0]), Some(9.0));
        assert_eq!(wall_contact(size, r, [5.0, 0.5], [0.0, 1.0]), Some(9.0));
        assert_eq!(wall_contact(size, r, [5.0, 9.5], [0.0, -1.0]), Some(9.0));
    }

    #[test]
    fn the_bounding_reject_of_ray_obstacle_never_drops_a_hit_within_the_limit() {
        // `may_reach` may only drop polygons the ray cannot meet by `limit`: hits at the limit,
        // just short of it, and grazing a big polygon far off its centre are all kept
        let big = square(6.0, 6.0, 14.0, 14.0); // bounding radius 4√2
        let hit = |o, d, obs: &Obstacle, limit| ray_obstacle(o, d, obs, limit);
        assert_eq!(hit([0.0, 10.0], [1.0, 0.0], &big, 6.5), Some(6.0));
        assert_eq!(hit([0.0, 13.5], [1.0, 0.0], &big, 6.5), Some(6.0)); // 3.5 off the centre
        assert_eq!(hit([0.0, 10.0], [1.0, 0.0], &big, 5.9), None);
        let near = square(1.0, -2.0, 5.0, 2.0); // bounding radius 2√2, centre 3 away
        assert_eq!(hit([0.0, 0.0], [1.0, 0.0], &near, 1.0), Some(1.0)); // exactly at the limit
        assert_eq!(hit([0.0, 0.0], [1.0, 0.0], &near, 0.999), None);
    }

    #[test]
    fn rem_tau_is_rem_euclid_bit_for_bit() {
        // every branch and its edges: [0, 2π), [2π, 4π), (−2π, 0), and beyond both ends
        let mut xs = vec![
            0.0,
            -0.0,
            TAU,
            -TAU,
            2.0 * TAU,
            -2.0 * TAU,
            3.0 * TAU,
            1e3,
            -1e3,
        ];
        for k in -3..=5 {
            let edge = f64::from(k) * TAU;
            // the neighbours of the edge (an ulp or so each side; 5e-324 around 0)
            let (above, below) = if k == 0 {
                (5e-324, -5e-324)
            } else {
                (edge * (1.0 + f64::EPSILON), edge * (1.0 - f64::EPSILON))
            };
            xs.extend([edge, above, below, edge + 0.5, edge - 0.5]);
        }
        let mut rng = crate::rng::Rng::from_seed(11);
        xs.extend((0..2_000).map(|_| rng.range(-40.0, 40.0)));
        for x in xs {
            let (got, want) = (rem_tau(x), x.rem_euclid(TAU));
            assert_eq!(
                got.to_bits(),
                want.to_bits(),
                "x = {x:e}: {got:e}, want {want:e}"
            );
        }
    }

    #[test]
    fn may_reach_radius_widens_every_radius_by_the_slack_and_no_more() {
        // conservative (a tangent hit at exactly r is never rejected), and only just: the
        // rejects keep their use (r (1 + s) + s, within rounding)
        for r in [0.0, 1e-6, 0.25, 0.5, 1.0, 2.0, 7.5, 10.0, 1e3, 1e6] {
            let m = may_reach_radius(r);
            assert!(m > r, "r = {r}: {m} does not widen it");
            let want = r + BOUND_SLACK * (1.0 + r);
            assert!(
                (m - want).abs() <= 4.0 * f64::EPSILON * want,
                "r = {r}: {m}, want {want}"
            );
        }
    }

    fn square(x0: f64, y0: f64, x1: f64, y1: f64) -> Obstacle {
        let vertices = vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
        let centre = [(x0 + x1) / 2.0, (y0 + y1) / 2.0];
        let bound_radius = dist(centre, [x0, y0]);
        Obstacle::Polygon {
            vertices,
            centre,
            bound_radius,
        }
    }

    fn room(obstacles: Vec<Obstacle>) -> Room {
        Room {
            size: 10.0,
            obstacles,
            start: Pose {
                x: 1.0,
                y: 1.0,
                heading: 0.0,
            },
            goal: [9.0, 9.0],
        }
    }

    #[test]
    fn hull_of_known_points_is_ccw_without_interior_or_collinear() {
        let pts = [
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, 0.0], // collinear on the bottom edge
            [2.0, 2.0],
            [0.0, 2.0],
            [1.0, 1.0], // interior
            [2.0, 2.0], // duplicate
        ];
        let h = convex_hull(&pts);
        assert_eq!(h, vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]);
        assert_eq!(convex_hull(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]).len(), 2);
    }

    #[test]
    fn point_in_polygon_and_distances() {
        let sq = square(2.0, 2.0, 4.0, 4.0);
        let Obstacle::Polygon { vertices, .. } = &sq else {
            unreachable!()
        };
        assert!(point_in_convex_polygon([3.0, 3.0], vertices));
        assert!(point_in_convex_polygon([2.0, 3.0], vertices));
        assert!(!point_in_convex_polygon([1.9, 3.0], vertices));
        assert_eq!(dist_point_obstacle([3.0, 3.0], &sq), 0.0);
        assert!((dist_point_obstacle([1.0, 3.0], &sq) - 1.0).abs() < 1e-15);
        assert!((dist_point_obstacle([5.0, 5.0], &sq) - 2f64.sqrt()).abs() < 1e-15);
        let c = Obstacle::Circle {
            centre: [5.0, 5.0],
            radius: 1.0,
        };
        assert!((dist_point_obstacle([8.0, 5.0], &c) - 2.0).abs() < 1e-15);
        assert!((dist_point_segment([0.5, 1.0], [0.0, 0.0], [1.0, 0.0]) - 1.0).abs() < 1e-15);
    }

    #[test]
    fn rays_hit_walls_segments_and_circles_at_known_distances() {
        assert!((ray_walls([3.0, 4.0], [1.0, 0.0], 10.0) - 7.0).abs() < 1e-15);
        assert!((ray_walls([3.0, 4.0], [0.0, -1.0], 10.0) - 4.0).abs() < 1e-15);
        let t = ray_segment([0.0, 0.0], [1.0, 0.0], [2.0, -1.0], [2.0, 1.0]).unwrap();
        assert!((t - 2.0).abs() < 1e-15);
        assert!(ray_segment([0.0, 0.0], [-1.0, 0.0], [2.0, -1.0], [2.0, 1.0]).is_none());
        assert!(ray_segment([0.0, 0.0], [1.0, 0.0], [2.0, 0.5], [2.0, 1.0]).is_none());
        let t = ray_circle([0.0, 0.0], [1.0, 0.0], [5.0, 0.0], 1.0).unwrap();
        assert!((t - 4.0).abs() < 1e-15);
        let t = ray_circle([5.0, 0.0], [1.0, 0.0], [5.0, 0.0], 1.0).unwrap();
        assert!((t - 1.0).abs() < 1e-15, "exit from inside");
        assert!(ray_circle([0.0, 0.0], [0.0, 1.0], [5.0, 0.0], 1.0).is_none());
        // exactly tangent (discriminant 0): the ray touches the circle at t = 5
        assert_eq!(
            ray_circle([0.0, 1.0], [1.0, 0.0], [5.0, 0.0], 1.0),
            Some(5.0)
        );
    }

    #[test]
    fn angle_wrapping() {
        assert!((wrap_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert_eq!(wrap_pi(-PI), PI);
        assert_eq!(wrap_pi(PI), PI);
        assert!((wrap_pi(-5.0 * PI / 2.0) + PI / 2.0).abs() < 1e-14);
        assert_eq!(wrap_two_pi(-0.0), 0.0);
        assert!((wrap_two_pi(-PI / 2.0) - 3.0 * PI / 2.0).abs() < 1e-15);
        assert!((wrap_two_pi(TAU + 0.25) - 0.25).abs() < 1e-14);
        assert!(wrap_two_pi(-1e-300) < TAU);
    }

    #[test]
    fn first_contact_with_walls_square_and_circle() {
        let r = room(vec![]);
        let t = first_contact(&r, [5.0, 5.0], [1.0, 0.0], 10.0, 0.2).unwrap();
        assert!((t - 4.8).abs() < 1e-12);
        assert!(first_contact(&r, [5.0, 5.0], [1.0, 0.0], 1.0, 0.2).is_none());
        assert_eq!(
            first_contact(&r, [0.1, 5.0], [1.0, 0.0], 1.0, 0.2),
            Some(0.0)
        );
        let r = room(vec![square(4.0, 4.0, 6.0, 6.0)]);
        // Face hit: centre stops 0.2 before x = 4.
        let t = first_contact(&r, [2.0, 5.0], [1.0, 0.0], 3.0, 0.2).unwrap();
        assert!((t - 1.8).abs() < 1e-12);
        // Corner hit: passing the corner (4, 4) at height 3.9, the disc touches at
        // x = 4 - sqrt(0.2² - 0.1²).
        let t = first_contact(&r, [2.0, 3.9], [1.0, 0.0], 3.0, 0.2).unwrap();
        assert!((t - (2.0 - (0.04f64 - 0.01).sqrt())).abs() < 1e-12);
        // Passing below at 3.7 misses.
        assert!(first_contact(&r, [2.0, 3.7], [1.0, 0.0], 5.0, 0.2).is_none());
        let r = room(vec![Obstacle::Circle {
            centre: [5.0, 5.0],
            radius: 1.0,
        }]);
        let t = first_contact(&r, [2.0, 5.0], [1.0, 0.0], 3.0, 0.2).unwrap();
        assert!((t - 1.8).abs() < 1e-12);
        assert_eq!(
            first_contact(&r, [3.85, 5.0], [-1.0, 0.0], 1.0, 0.2),
            Some(0.0)
        );
    }

    #[test]
    fn overlap_of_polygons_and_circles_and_the_walls() {
        let a = square(1.0, 1.0, 2.0, 2.0);
        let touching = square(2.0, 1.5, 3.0, 2.5);
        let apart = square(2.01, 1.0, 3.0, 2.0);
        let diagonal_gap = square(2.1, 2.1, 3.0, 3.0);
        assert!(obstacles_overlap(&a, &touching));
        assert!(!obstacles_overlap(&a, &apart));
        assert!(!obstacles_overlap(&a, &diagonal_gap));
        assert!(
            obstacles_overlap(&a, &square(1.5, 1.5, 1.6, 1.6)),
            "contained"
        );
        let c = Obstacle::Circle {
            centre: [2.5, 1.5],
            radius: 0.5,
        };
        assert!(obstacles_overlap(&a, &c) && obstacles_overlap(&c, &a));
        let far = Obstacle::Circle {
            centre: [2.6, 1.5],
            radius: 0.5,
        };
        assert!(!obstacles_overlap(&a, &far));
        assert!(obstacles_overlap(&c, &far));
        assert!(obstacle_inside_room(&a, 10.0));
        assert!(obstacle_inside_room(&square(0.0, 0.0, 1.0, 1.0), 10.0));
        assert!(!obstacle_inside_room(&square(-0.1, 0.0, 1.0, 1.0), 10.0));
        assert!(!obstacle_inside_room(&far, 3.0));
        assert!(obstacle_inside_room(&c, 3.0));
    }

    #[test]
    fn closest_points() {
        let a = square(1.0, 1.0, 2.0, 2.0);
        assert_eq!(closest_point_obstacle([0.0, 1.5], &a), [1.0, 1.5]);
        assert_eq!(closest_point_obstacle([3.0, 3.0], &a), [2.0, 2.0]);
        assert_eq!(closest_point_obstacle([1.5, 1.5], &a), [1.5, 1.5]);
        let c = Obstacle::Circle {
            centre: [5.0, 5.0],
            radius: 1.0,
        };
        let q = closest_point_obstacle([8.0, 5.0], &c);
        assert!((q[0] - 6.0).abs() < 1e-15 && q[1] == 5.0);
        // off both axes (a 3-4-5 triangle): both coordinates move towards the centre
        let big = Obstacle::Circle {
            centre: [5.0, 5.0],
            radius: 2.5,
        };
        let q = closest_point_obstacle([8.0, 9.0], &big);
        assert!(
            (q[0] - 6.5).abs() < 1e-15 && (q[1] - 7.0).abs() < 1e-15,
            "{q:?}"
        );
        // a segment of length zero: its one point, not NaN
        assert_eq!(
            closest_point_segment([3.0, -1.0], [1.0, 2.0], [1.0, 2.0]),
            [1.0, 2.0]
        );
    }

    #[test]
    fn point_robot_contact_is_the_segment_crossing() {
        let r = room(vec![square(4.0, 4.0, 6.0, 6.0)]);
        let t = first_contact(&r, [3.0, 5.0], [1.0, 0.0], 2.0, 0.0).unwrap();
        assert!((t - 1.0).abs() < 1e-12, "{t}");
        assert!(first_contact(&r, [3.0, 5.0], [1.0, 0.0], 0.99, 0.0).is_none());
        // Passing below the square misses it; the wall is reached by the centre itself.
        assert!(first_contact(&r, [3.0, 3.99], [1.0, 0.0], 5.0, 0.0).is_none());
        let t = first_contact(&r, [3.0, 3.99], [1.0, 0.0], 8.0, 0.0).unwrap();
        assert!((t - 7.0).abs() < 1e-12, "{t}");
        // Crossing the left edge at y = 4 + 1/3.
        let t = first_contact(&r, [3.0, 3.0], [0.6, 0.8], 5.0, 0.0).unwrap();
        assert!((t - 1.0 / 0.6).abs() < 1e-12, "{t}");
        let t = first_contact(&r, [9.5, 5.0], [1.0, 0.0], 1.0, 0.0).unwrap();
        assert!((t - 0.5).abs() < 1e-12, "wall at x = 10: {t}");
    }

    #[test]
    fn thin_obstacle_is_not_tunnelled_through() {
        // A 0.01-thick wall between the start and end points of a 0.25 move of a tiny robot.
        let r = room(vec![square(5.1, 2.0, 5.11, 8.0)]);
        let t = first_contact(&r, [5.0, 5.0], [1.0, 0.0], 0.25, 0.01).unwrap();
        assert!((t - 0.09).abs() < 1e-12);
        let t = first_contact(&r, [5.0, 5.0], [1.0, 0.0], 0.25, 0.0).unwrap();
        assert!(
            (t - 0.1).abs() < 1e-12,
            "a point robot stops on the sliver: {t}"
        );
    }
}
