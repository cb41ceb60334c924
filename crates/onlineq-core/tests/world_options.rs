//! The world's open choices as options (issue 10): a point robot (radius 0) whose swept test is
//! a segment test, start and goal clearances, obstacles that may not overlap each other or the
//! walls, the named worlds, and version 0.1 frozen.

use onlineq_core::world::geometry::first_contact;
use onlineq_core::world::{
    Obstacle, ObstacleConfig, Outcome, Pose, Room, RoomSequence, World, WorldConfig, PRESET_NAMES,
};
use proptest::prelude::*;
use std::f64::consts::{SQRT_2, TAU};

// ---- independent geometry ----

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn point_seg(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let e = sub(b, a);
    let l2 = e[0] * e[0] + e[1] * e[1];
    let s = (((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / l2).clamp(0.0, 1.0);
    ((p[0] - a[0] - s * e[0]).powi(2) + (p[1] - a[1] - s * e[1]).powi(2)).sqrt()
}

fn inside(p: [f64; 2], v: &[[f64; 2]]) -> bool {
    (0..v.len()).all(|i| cross(sub(v[(i + 1) % v.len()], v[i]), sub(p, v[i])) >= 0.0)
}

fn obstacle_dist(p: [f64; 2], o: &Obstacle) -> f64 {
    match o {
        Obstacle::Circle { centre, radius } => {
            (((p[0] - centre[0]).powi(2) + (p[1] - centre[1]).powi(2)).sqrt() - radius).max(0.0)
        }
        Obstacle::Polygon { vertices: v, .. } => {
            if inside(p, v) {
                0.0
            } else {
                (0..v.len())
                    .map(|i| point_seg(p, v[i], v[(i + 1) % v.len()]))
                    .fold(f64::INFINITY, f64::min)
            }
        }
    }
}

/// Parameters t of every crossing of the segment p + t·d (t ∈ [0, len]) with an obstacle's
/// boundary or a wall, by Cramer's rule on each edge and the quadratic for circles.
fn crossings(room: &Room, p: [f64; 2], d: [f64; 2], len: f64) -> Vec<f64> {
    let mut ts = Vec::new();
    let l = room.size;
    let corners = [[0.0, 0.0], [l, 0.0], [l, l], [0.0, l]];
    let mut segs: Vec<([f64; 2], [f64; 2])> =
        (0..4).map(|i| (corners[i], corners[(i + 1) % 4])).collect();
    for o in &room.obstacles {
        match o {
            Obstacle::Polygon { vertices: v, .. } => {
                segs.extend((0..v.len()).map(|i| (v[i], v[(i + 1) % v.len()])));
            }
            Obstacle::Circle { centre, radius } => {
                let w = sub(p, *centre);
                let b = w[0] * d[0] + w[1] * d[1];
                let disc = b * b - (w[0] * w[0] + w[1] * w[1] - radius * radius);
                if disc >= 0.0 {
                    ts.extend([-b - disc.sqrt(), -b + disc.sqrt()]);
                }
            }
        }
    }
    for (a, b) in segs {
        let e = sub(b, a);
        let den = cross(d, e);
        if den.abs() < 1e-300 {
            continue;
        }
        let w = sub(a, p);
        let (t, s) = (cross(w, e) / den, cross(w, d) / den);
        if (0.0..=1.0).contains(&s) {
            ts.push(t);
        }
    }
    ts.into_iter().filter(|t| (0.0..=len).contains(t)).collect()
}

fn regular(c: [f64; 2], rho: f64, n: usize, phase: f64, squash: f64) -> Obstacle {
    // A convex polygon, squashed along y (a sliver when `squash` is small).
    let vertices: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let phi = phase + TAU * k as f64 / n as f64;
            [c[0] + rho * phi.cos(), c[1] + squash * rho * phi.sin()]
        })
        .collect();
    let bound_radius = vertices
        .iter()
        .map(|v| ((v[0] - c[0]).powi(2) + (v[1] - c[1]).powi(2)).sqrt())
        .fold(0.0, f64::max);
    Obstacle::Polygon {
        vertices,
        centre: c,
        bound_radius,
    }
}

fn obstacle() -> impl Strategy<Value = Obstacle> {
    let point = (1.0..9.0f64, 1.0..9.0f64).prop_map(|(x, y)| [x, y]);
    prop_oneof![
        (point.clone(), 0.01..1.0f64)
            .prop_map(|(centre, radius)| Obstacle::Circle { centre, radius }),
        (point, 0.02..1.5f64, 3usize..8, 0.0..TAU, 0.005..1.0f64)
            .prop_map(|(c, rho, n, ph, sq)| regular(c, rho, n, ph, sq)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// A point robot's move is the segment from its centre: it stops at the first crossing of
    /// an obstacle's boundary or a wall (never tunnels through a sliver), else moves the full
    /// distance; the world's precomputed scene and the plain geometry agree bit for bit.
    #[test]
    fn point_robot_stops_at_the_first_crossing_of_its_segment(
        obstacles in prop::collection::vec(obstacle(), 1..6),
        x in 0.5..9.5f64,
        y in 0.5..9.5f64,
        heading in 0.0..TAU,
        len in 0.05..4.0f64,
    ) {
        let cfg = WorldConfig { robot_radius: 0.0, move_distance: len, ..WorldConfig::v0_1() };
        let room = Room {
            size: 10.0,
            obstacles,
            start: Pose { x, y, heading },
            goal: [0.01, 0.01],
        };
        let p = [x, y];
        prop_assume!(room.obstacles.iter().all(|o| obstacle_dist(p, o) > 1e-6));
        let d = [heading.cos(), heading.sin()];
        let ts = crossings(&room, p, d, len);
        let brute = ts.iter().copied().fold(f64::INFINITY, f64::min);
        // Grazing a vertex or a tangent is ambiguous by rounding: keep clear cases only.
        let ahead = [p[0] + len * d[0], p[1] + len * d[1]];
        let far_end = room.obstacles.iter().all(|o| obstacle_dist(ahead, o) > 1e-6);
        prop_assume!(brute.is_finite() || far_end);
        let plain = first_contact(&room, p, d, len, 0.0);
        let mut w = World::new(cfg, room.clone()).unwrap();
        let r = w.step(1).unwrap();
        let q = w.pose();
        match plain {
            Some(t) => {
                prop_assert!((t - brute).abs() <= 1e-9, "contact {t} vs brute force {brute}");
                prop_assert_eq!(r.outcome, Outcome::Crash);
                prop_assert_eq!((q.x, q.y), (p[0] + t * d[0], p[1] + t * d[1]));
            }
            None => {
                prop_assert!(!brute.is_finite(), "missed a crossing at {brute}");
                prop_assert_ne!(r.outcome, Outcome::Crash);
                prop_assert_eq!((q.x, q.y), (p[0] + len * d[0], p[1] + len * d[1]));
            }
        }
    }
}

/// Overlap of two obstacles by an independent test: some point of one lies in the other (each
/// vertex, and points along each edge and circle, against the other's region).
fn overlap_by_sampling(a: &Obstacle, b: &Obstacle) -> bool {
    let boundary = |o: &Obstacle| -> Vec<[f64; 2]> {
        match o {
            Obstacle::Circle { centre, radius } => (0..256)
                .map(|k| {
                    let phi = TAU * f64::from(k) / 256.0;
                    [
                        centre[0] + radius * phi.cos(),
                        centre[1] + radius * phi.sin(),
                    ]
                })
                .collect(),
            Obstacle::Polygon { vertices: v, .. } => (0..v.len())
                .flat_map(|i| {
                    let (s, e) = (v[i], v[(i + 1) % v.len()]);
                    (0..64).map(move |k| {
                        let f = f64::from(k) / 64.0;
                        [s[0] + f * (e[0] - s[0]), s[1] + f * (e[1] - s[1])]
                    })
                })
                .collect(),
        }
    };
    boundary(a).iter().any(|p| obstacle_dist(*p, b) == 0.0)
        || boundary(b).iter().any(|p| obstacle_dist(*p, a) == 0.0)
}

fn options_world() -> impl Strategy<Value = WorldConfig> {
    (
        (5.0..20.0f64, 0.0..0.4f64, 0.1..0.8f64, 0.0..0.6f64),
        (
            prop::option::of(0.0..0.9f64),
            any::<bool>(),
            any::<bool>(),
            any::<bool>(),
        ),
        (0u32..4, 0u32..5, 0.2..1.2f64, 0.0..0.8f64, 3u32..9),
    )
        .prop_map(
            |((l, r, g, sc), (gc, overlap, walls, circles), (cmin, extra, rmin, dr, points))| {
                let obstacles = if circles {
                    ObstacleConfig::circles(cmin, cmin + extra, rmin, rmin + dr)
                } else {
                    ObstacleConfig::polygons(cmin, cmin + extra, points, rmin, rmin + dr)
                };
                WorldConfig {
                    room_size: l,
                    robot_radius: r,
                    goal_radius: g,
                    min_start_goal: l / 5.0,
                    start_clearance: sc,
                    goal_clearance: gc,
                    obstacles: obstacles.with_overlap(overlap, walls),
                    room_tries: 30,
                    placement_tries: 300,
                    ..WorldConfig::v0_1()
                }
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 600, ..ProptestConfig::default() })]

    /// Generated rooms obey the placement rules of every option: the start's free disc
    /// (robot_radius + start_clearance) inside the room and clear of obstacles, the goal's
    /// (the goal clearance) likewise, and the overlap rules.
    #[test]
    fn generated_rooms_obey_clearances_and_overlap_rules(
        cfg in options_world(),
        seed in any::<u64>(),
    ) {
        prop_assume!(cfg.validate().is_ok());
        let Ok(room) = RoomSequence::new(seed).room(&cfg, 3) else { return Ok(()) };
        let l = cfg.room_size;
        let s = cfg.robot_radius + cfg.start_clearance;
        let q = cfg.goal_clearance.unwrap_or(cfg.goal_radius);
        let start = [room.start.x, room.start.y];
        prop_assert!(start.iter().all(|v| (s..=l - s).contains(v)), "start {start:?}");
        prop_assert!(room.goal.iter().all(|v| (q..=l - q).contains(v)), "goal {:?}", room.goal);
        for o in &room.obstacles {
            prop_assert!(obstacle_dist(start, o) > s, "start clearance broken by {o:?}");
            prop_assert!(obstacle_dist(room.goal, o) > q, "goal clearance broken by {o:?}");
            if !cfg.obstacles.overlap_walls() {
                let inside_room = |p: &[f64; 2]| p.iter().all(|v| (0.0..=l).contains(v));
                match o {
                    Obstacle::Circle { centre, radius } => prop_assert!(
                        centre.iter().all(|c| c - radius >= 0.0 && c + radius <= l)
                    ),
                    Obstacle::Polygon { vertices, .. } => {
                        prop_assert!(vertices.iter().all(inside_room));
                    }
                }
            }
        }
        if !cfg.obstacles.overlap() {
            for (i, a) in room.obstacles.iter().enumerate() {
                for b in &room.obstacles[i + 1..] {
                    prop_assert!(!overlap_by_sampling(a, b), "{a:?} overlaps {b:?}");
                }
            }
        }
        room.validate(&cfg).unwrap();
    }
}

#[test]
fn overlapping_layouts_exist_unless_forbidden() {
    // The rules bite: with overlap allowed, dense layouts overlap and cross the walls; with
    // overlap forbidden they never do.
    let dense = WorldConfig {
        obstacles: ObstacleConfig::polygons(8, 8, 6, 0.8, 1.5),
        min_start_goal: 0.5,
        ..WorldConfig::v0_1()
    };
    let (mut overlaps, mut crossings) = (0, 0);
    for seed in 0..50 {
        let room = RoomSequence::new(seed).room(&dense, 0).unwrap();
        let obs = &room.obstacles;
        overlaps += (0..obs.len())
            .flat_map(|i| (i + 1..obs.len()).map(move |j| (i, j)))
            .filter(|&(i, j)| overlap_by_sampling(&obs[i], &obs[j]))
            .count();
        crossings += obs
            .iter()
            .filter(|o| match o {
                Obstacle::Polygon { vertices, .. } => vertices
                    .iter()
                    .any(|v| v.iter().any(|c| !(0.0..=10.0).contains(c))),
                Obstacle::Circle { .. } => false,
            })
            .count();
    }
    assert!(
        overlaps > 20 && crossings > 20,
        "{overlaps} overlaps, {crossings} crossings"
    );
    let apart = WorldConfig {
        obstacles: dense.obstacles.clone().with_overlap(false, false),
        ..dense
    };
    for seed in 0..50 {
        let room = RoomSequence::new(seed).room(&apart, 0).unwrap();
        assert_eq!(room.obstacles.len(), 8);
        for (i, a) in room.obstacles.iter().enumerate() {
            for b in &room.obstacles[i + 1..] {
                assert!(!overlap_by_sampling(a, b));
            }
        }
    }
}

#[test]
fn start_clearance_pushes_the_start_away_from_obstacles_and_walls() {
    let base = WorldConfig {
        obstacles: ObstacleConfig::polygons(6, 6, 6, 0.5, 1.5),
        ..WorldConfig::v0_1()
    };
    let near = |cfg: &WorldConfig| -> f64 {
        (0..300)
            .map(|seed| {
                let room = RoomSequence::new(seed).room(cfg, 0).unwrap();
                let s = [room.start.x, room.start.y];
                let walls = s
                    .iter()
                    .map(|v| v.min(10.0 - v))
                    .fold(f64::INFINITY, f64::min);
                room.obstacles
                    .iter()
                    .map(|o| obstacle_dist(s, o))
                    .fold(walls, f64::min)
            })
            .fold(f64::INFINITY, f64::min)
    };
    // Version 0.1's rule lets the disc start within a hair of an obstacle or a wall.
    assert!(near(&base) < 0.25, "{}", near(&base));
    let clear = WorldConfig {
        start_clearance: 0.5,
        ..base
    };
    assert!(near(&clear) > 0.7, "{}", near(&clear));
}

/// Whether every field of `stored` (recursively) has the same value in `now`.
fn holds(now: &serde_json::Value, stored: &serde_json::Value, path: &str) {
    match stored.as_object() {
        Some(fields) => {
            for (k, v) in fields {
                holds(&now[k], v, &format!("{path}.{k}"));
            }
        }
        None => assert_eq!(now, stored, "{path} changed"),
    }
}

#[test]
fn v0_1_is_frozen_as_the_baseline_file_recorded_it() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/world_baseline.json"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let data: serde_json::Value = serde_json::from_str(&text).unwrap();
    let json = |c: WorldConfig| serde_json::to_value(c).unwrap();
    holds(
        &json(WorldConfig::v0_1()),
        &data["worlds"]["v0.1"]["config"],
        "v0.1",
    );
    let circle = WorldConfig::preset("circle-v0.1").unwrap();
    holds(
        &json(circle),
        &data["worlds"]["circle"]["config"],
        "circle-v0.1",
    );
    // The options added since keep version 0.1's behaviour in v0.1.
    let v = WorldConfig::v0_1();
    assert_eq!((v.start_clearance, v.goal_clearance), (0.0, None));
    assert!(v.obstacles.overlap() && v.obstacles.overlap_walls());
}

#[test]
fn presets_are_named_in_errors_and_default_is_paper() {
    for name in PRESET_NAMES {
        WorldConfig::preset(name).unwrap().validate().unwrap();
    }
    let e = WorldConfig::preset("v9.9").unwrap_err().to_string();
    for name in PRESET_NAMES {
        assert!(e.contains(name), "{e}");
    }
    assert_eq!(
        WorldConfig::default(),
        WorldConfig::preset("paper").unwrap()
    );
    let c = WorldConfig::circle_world();
    assert_eq!(c.room_size, 2.5 * WorldConfig::paper().room_size);
    assert_eq!(c.robot_radius, WorldConfig::paper().robot_radius);
}

#[test]
fn min_start_goal_is_checked_against_the_farthest_placement() {
    // Start box [0.2, 9.8]², goal box [0.5, 9.5]²: at most √2·9.3 apart.
    let reach = SQRT_2 * 9.3;
    let ok = WorldConfig {
        min_start_goal: reach * (1.0 - 1e-12),
        ..WorldConfig::v0_1()
    };
    ok.validate().unwrap();
    let e = WorldConfig {
        min_start_goal: reach,
        ..WorldConfig::v0_1()
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(e.contains("world.min_start_goal"), "{e}");
    // A point robot with a wide start clearance moves the bound.
    let e = WorldConfig {
        robot_radius: 0.0,
        start_clearance: 2.0,
        goal_clearance: Some(0.0),
        min_start_goal: SQRT_2 * 8.0,
        ..WorldConfig::v0_1()
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(e.contains("world.min_start_goal"), "{e}");
}
