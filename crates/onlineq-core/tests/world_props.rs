//! Property tests of the robot world over arbitrary seeds and varied valid configs: room placement
//! rules, no overlap or escape while stepping, exact ray readings against a brute-force
//! intersection, coded inputs in [0, 1], payoffs in their defined set, no NaN.

use onlineq_core::rng::Rng;
use onlineq_core::world::{
    cast_ray, generate_room, payoff, Obstacle, ObstacleConfig, Outcome, Room, RoomSequence, World,
    WorldConfig,
};
use proptest::prelude::*;
use std::f64::consts::TAU;

// ---- brute-force geometry, written independently of `world::geometry` ----

fn seg_dist(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
    let l2 = ex * ex + ey * ey;
    let s = (((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / l2).clamp(0.0, 1.0);
    ((p[0] - a[0] - s * ex).powi(2) + (p[1] - a[1] - s * ey).powi(2)).sqrt()
}

fn inside_polygon(p: [f64; 2], v: &[[f64; 2]]) -> bool {
    (0..v.len()).all(|i| {
        let (a, b) = (v[i], v[(i + 1) % v.len()]);
        (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= 0.0
    })
}

/// Distance from p to the obstacle's region (0 inside).
fn obstacle_dist(p: [f64; 2], o: &Obstacle) -> f64 {
    match o {
        Obstacle::Circle { centre, radius } => {
            (((p[0] - centre[0]).powi(2) + (p[1] - centre[1]).powi(2)).sqrt() - radius).max(0.0)
        }
        Obstacle::Polygon { vertices: v, .. } => {
            if inside_polygon(p, v) {
                0.0
            } else {
                (0..v.len())
                    .map(|i| seg_dist(p, v[i], v[(i + 1) % v.len()]))
                    .fold(f64::INFINITY, f64::min)
            }
        }
    }
}

fn min_obstacle_dist(room: &Room, p: [f64; 2]) -> f64 {
    room.obstacles
        .iter()
        .map(|o| obstacle_dist(p, o))
        .fold(f64::INFINITY, f64::min)
}

/// Ray o + t·d against segment a–b by solving the 2×2 system with Cramer's rule.
fn brute_ray_seg(o: [f64; 2], d: [f64; 2], a: [f64; 2], b: [f64; 2]) -> Option<f64> {
    // o + t d = a + s (b − a)  ⇔  [d, a − b] [t, s]ᵀ = a − o
    let (m00, m01, m10, m11) = (d[0], a[0] - b[0], d[1], a[1] - b[1]);
    let det = m00 * m11 - m01 * m10;
    if det.abs() < 1e-300 {
        return None;
    }
    let (r0, r1) = (a[0] - o[0], a[1] - o[1]);
    let t = (r0 * m11 - m01 * r1) / det;
    let s = (m00 * r1 - r0 * m10) / det;
    (t >= 0.0 && (-1e-12..=1.0 + 1e-12).contains(&s)).then_some(t)
}

/// Reading by brute force over all walls, all polygon edges and all circles.
fn brute_ray(room: &Room, o: [f64; 2], angle: f64, max_range: f64) -> f64 {
    let d = [angle.cos(), angle.sin()];
    let l = room.size;
    let corners = [[0.0, 0.0], [l, 0.0], [l, l], [0.0, l]];
    let mut segs: Vec<([f64; 2], [f64; 2])> =
        (0..4).map(|i| (corners[i], corners[(i + 1) % 4])).collect();
    let mut best = max_range;
    for ob in &room.obstacles {
        match ob {
            Obstacle::Polygon { vertices: v, .. } => {
                segs.extend((0..v.len()).map(|i| (v[i], v[(i + 1) % v.len()])));
            }
            Obstacle::Circle { centre, radius } => {
                // |o + t d − c|² = R²: t² + 2 b t + q = 0 (d is a unit vector).
                let w = [o[0] - centre[0], o[1] - centre[1]];
                let b = w[0] * d[0] + w[1] * d[1];
                let q = w[0] * w[0] + w[1] * w[1] - radius * radius;
                let disc = b * b - q;
                if disc >= 0.0 {
                    for t in [-b - disc.sqrt(), -b + disc.sqrt()] {
                        if t >= 0.0 {
                            best = best.min(t);
                        }
                    }
                }
            }
        }
    }
    for (a, b) in segs {
        if let Some(t) = brute_ray_seg(o, d, a, b) {
            best = best.min(t);
        }
    }
    best
}

// ---- strategies ----

fn config_strategy() -> impl Strategy<Value = WorldConfig> {
    let custom = (
        (
            5.0..30.0f64,
            0.05..0.4f64,
            0.1..0.8f64,
            0.05..0.6f64,
            1.0..45.0f64,
        ),
        (
            proptest::option::of(0.5..20.0f64),
            prop::collection::vec(-180.0..180.0f64, 1..8),
            0u32..12,
            0u32..6,
            any::<bool>(),
            3u32..10,
            (0.1..1.0f64, 0.0..1.5f64),
        ),
    )
        .prop_map(
            |((l, r, g, mv, turn), (max_range, rays, cmin, extra, circles, points, (rmin, dr)))| {
                let (count_min, count_max) = (cmin, cmin + extra);
                let (radius_min, radius_max) = (rmin, rmin + dr);
                WorldConfig {
                    room_size: l,
                    robot_radius: r,
                    goal_radius: g,
                    min_start_goal: l / 5.0,
                    turn_deg: turn,
                    move_distance: mv,
                    max_steps: 60,
                    ray_angles_deg: rays,
                    max_range,
                    obstacles: if circles {
                        ObstacleConfig::circles(count_min, count_max, radius_min, radius_max)
                    } else {
                        ObstacleConfig::polygons(
                            count_min, count_max, points, radius_min, radius_max,
                        )
                    },
                    ..WorldConfig::paper()
                }
            },
        );
    prop_oneof![
        Just(WorldConfig::paper()),
        Just(WorldConfig::circle_world()),
        custom,
    ]
}

/// The room for `seed`, or `None` when a custom (possibly too dense) config cannot be placed.
fn room_for(cfg: &WorldConfig, seed: u64) -> Option<Room> {
    match RoomSequence::new(seed).room(cfg, seed % 7) {
        Ok(r) => Some(r),
        Err(e) => {
            assert!(
                *cfg != WorldConfig::paper() && *cfg != WorldConfig::circle_world(),
                "default worlds must always generate: {e}"
            );
            None
        }
    }
}

fn check_placement(cfg: &WorldConfig, room: &Room) {
    let l = cfg.room_size;
    let (r, g) = (cfg.robot_radius, cfg.goal_radius);
    let s = [room.start.x, room.start.y];
    assert_eq!(room.size, l);
    assert!(s.iter().all(|v| (r..=l - r).contains(v)), "start {s:?}");
    assert!(room.goal.iter().all(|v| (g..=l - g).contains(v)), "goal");
    assert!((0.0..TAU).contains(&room.start.heading));
    let sg = ((s[0] - room.goal[0]).powi(2) + (s[1] - room.goal[1]).powi(2)).sqrt();
    assert!(sg >= cfg.min_start_goal);
    assert!(
        min_obstacle_dist(room, s) > r,
        "start disc touches an obstacle"
    );
    assert!(
        min_obstacle_dist(room, room.goal) > g,
        "goal disc touches an obstacle"
    );
    let (cmin, cmax) = cfg.obstacles.count_range();
    let n = room.obstacles.len() as u32;
    assert!((cmin..=cmax).contains(&n), "count {n}");
    for o in &room.obstacles {
        match (o, &cfg.obstacles) {
            (
                Obstacle::Polygon {
                    vertices: v,
                    centre,
                    bound_radius,
                },
                ObstacleConfig::Polygons { radius_max, .. },
            ) => {
                assert!(v.len() >= 3);
                for i in 0..v.len() {
                    let (a, b, c) = (v[i], v[(i + 1) % v.len()], v[(i + 2) % v.len()]);
                    let turn = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
                    assert!(turn > 0.0, "not strictly convex CCW: {v:?}");
                }
                let far = v
                    .iter()
                    .map(|p| ((p[0] - centre[0]).powi(2) + (p[1] - centre[1]).powi(2)).sqrt())
                    .fold(0.0, f64::max);
                assert!((far - bound_radius).abs() <= 1e-12 * (1.0 + far));
                assert!(far <= *radius_max + 1e-12);
                assert!(centre.iter().all(|c| (0.0..l).contains(c)));
            }
            (
                Obstacle::Circle { centre, radius },
                ObstacleConfig::Circles {
                    radius_min,
                    radius_max,
                    ..
                },
            ) => {
                assert!((*radius_min..=*radius_max).contains(radius));
                assert!(centre.iter().all(|c| (0.0..l).contains(c)));
            }
            _ => panic!("obstacle kind does not match the config"),
        }
    }
    room.validate(cfg).unwrap();
}

/// Checks that every reading is finite and within the range finders' range.
fn check_readings_in_range(w: &World, raw: &mut [f64]) {
    let max_range = w.config().effective_max_range();
    w.sense(raw);
    let rays = &raw[..w.config().ray_angles_deg.len()];
    assert!(
        rays.iter().all(|v| (0.0..=max_range).contains(v)),
        "{raw:?}"
    );
    assert!(raw.iter().all(|v| v.is_finite()), "{raw:?}");
}

/// Checks every reading of the world at its current pose.
fn check_readings(w: &World, raw: &mut [f64], inputs: &mut [f64]) {
    let cfg = w.config();
    let room = w.room();
    let p = w.pose();
    let o = [p.x, p.y];
    let max_range = cfg.effective_max_range();
    w.sense(raw);
    w.observe(inputs);
    assert!(raw.iter().all(|v| v.is_finite()), "NaN/inf in {raw:?}");
    for (i, a) in cfg.ray_angles_deg.iter().enumerate() {
        let angle = p.heading + a.to_radians();
        let reading = raw[i];
        assert!((0.0..=max_range).contains(&reading), "reading {reading}");
        assert_eq!(reading, cast_ray(room, o, angle, max_range));
        let brute = brute_ray(room, o, angle, max_range);
        assert!(
            (reading - brute).abs() <= 1e-9,
            "ray {i}: {reading} vs brute force {brute} at {p:?}"
        );
        // March along the ray: every point before the reading is free space.
        for k in 0..20 {
            let t = reading * f64::from(k) / 20.0;
            let q = [o[0] + t * angle.cos(), o[1] + t * angle.sin()];
            assert!(
                room.obstacles.iter().all(|ob| obstacle_dist(q, ob) > 0.0),
                "ray {i} passes through an obstacle at t = {t}"
            );
        }
    }
    let n = cfg.ray_angles_deg.len();
    let d = ((room.goal[0] - o[0]).powi(2) + (room.goal[1] - o[1]).powi(2)).sqrt();
    assert!((raw[n] - d).abs() <= 1e-12);
    assert!(raw[n + 1] > -std::f64::consts::PI && raw[n + 1] <= std::f64::consts::PI);
    assert!(inputs.iter().all(|v| (0.0..=1.0).contains(v)), "{inputs:?}");
}

/// The disc is inside the room and overlaps no obstacle.
fn check_pose(w: &World) {
    let cfg = w.config();
    let p = w.pose();
    let (r, l) = (cfg.robot_radius, cfg.room_size);
    assert!(p.x >= r - 1e-9 && p.x <= l - r + 1e-9 && p.y >= r - 1e-9 && p.y <= l - r + 1e-9);
    let d = min_obstacle_dist(w.room(), [p.x, p.y]);
    assert!(
        d >= r - 1e-9,
        "disc overlaps an obstacle: distance {d} < {r}"
    );
    assert!((0.0..TAU).contains(&p.heading));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn generated_rooms_satisfy_placement_rules(cfg in config_strategy(), seed in any::<u64>()) {
        prop_assume!(cfg.validate().is_ok());
        if let Some(room) = room_for(&cfg, seed) {
            check_placement(&cfg, &room);
            // Reproducible: the same stream and index give the same room.
            let again = RoomSequence::new(seed).room(&cfg, seed % 7).unwrap();
            prop_assert_eq!(&again, &room);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn stepping_never_overlaps_and_readings_are_exact(
        cfg in config_strategy(),
        seed in any::<u64>(),
        actions in prop::collection::vec(0usize..6, 1..300),
    ) {
        prop_assume!(cfg.validate().is_ok());
        let Some(room) = room_for(&cfg, seed) else { return Ok(()) };
        let mut rooms = RoomSequence::with_stream(seed, "test-rooms");
        let mut w = World::new(cfg.clone(), room).unwrap();
        let mut raw = vec![0.0; cfg.n_raw()];
        let mut inputs = vec![0.0; cfg.n_inputs()];
        check_readings(&w, &mut raw, &mut inputs);
        let diag = cfg.room_size * std::f64::consts::SQRT_2;
        let crash_lo = cfg.crash_scale * (-cfg.crash_decay * diag / cfg.room_size).exp();
        for &a in &actions {
            let before = w.pose();
            let steps = w.steps();
            let r = w.step(a).unwrap();
            let p = w.pose();
            prop_assert_eq!(w.steps(), steps + 1);
            check_pose(&w);
            // The whole swept path is clear, not just the end point.
            for k in 0..=16 {
                let f = f64::from(k) / 16.0;
                let q = [before.x + f * (p.x - before.x), before.y + f * (p.y - before.y)];
                prop_assert!(min_obstacle_dist(w.room(), q) >= cfg.robot_radius - 1e-9);
            }
            // A point robot's crash pose is its contact point, within rounding (1e-7, below) on
            // either side of the boundary it touched: a ray into that obstacle may then see
            // through it. Training never reads this terminal observation (the trial ends;
            // docs/world.md), so there only range and finiteness are checked.
            if r.outcome == Outcome::Crash && cfg.robot_radius == 0.0 {
                check_readings_in_range(&w, &mut raw);
            } else {
                check_readings(&w, &mut raw, &mut inputs);
            }
            let g = w.room().goal;
            let d = ((p.x - g[0]).powi(2) + (p.y - g[1]).powi(2)).sqrt();
            prop_assert!(r.payoff.is_finite());
            match r.outcome {
                Outcome::Running => {
                    prop_assert_eq!(r.payoff, 0.0);
                    prop_assert!(d > cfg.goal_radius);
                    prop_assert!(w.steps() < cfg.max_steps);
                }
                Outcome::Goal => {
                    prop_assert_eq!(r.payoff, cfg.goal_payoff);
                    prop_assert!(d <= cfg.goal_radius);
                }
                Outcome::Crash => {
                    prop_assert!(a < 3, "a non-moving action crashed");
                    prop_assert!(r.payoff >= crash_lo && r.payoff <= cfg.crash_scale);
                    prop_assert!((r.payoff - payoff(&cfg, Outcome::Crash, d)).abs() <= 1e-12);
                    // The robot stopped exactly touching something.
                    let rr = cfg.robot_radius;
                    let l = cfg.room_size;
                    let wall = [p.x - rr, l - rr - p.x, p.y - rr, l - rr - p.y]
                        .into_iter()
                        .fold(f64::INFINITY, f64::min);
                    let gap = (min_obstacle_dist(w.room(), [p.x, p.y]) - rr).min(wall);
                    prop_assert!(gap.abs() <= 1e-7, "crash gap {}", gap);
                }
                Outcome::Timeout => {
                    prop_assert_eq!(w.steps(), cfg.max_steps);
                    let expect = payoff(&cfg, Outcome::Crash, d) + cfg.timeout_bonus;
                    prop_assert!((r.payoff - expect).abs() <= 1e-12);
                }
            }
            if r.outcome != Outcome::Running {
                let ended = format!("{w:?}");
                prop_assert!(w.step(a).is_err());
                prop_assert_eq!(format!("{w:?}"), ended);
                match rooms.next(&cfg) {
                    Ok(next) => w.reset(next),
                    Err(_) => return Ok(()),
                }
                prop_assert_eq!(w.steps(), 0);
                check_readings(&w, &mut raw, &mut inputs);
            }
        }
    }

    #[test]
    fn generation_is_deterministic_per_rng_seed(seed in any::<u64>()) {
        let cfg = WorldConfig::paper();
        let a = generate_room(&cfg, &mut Rng::from_seed(seed)).unwrap();
        let b = generate_room(&cfg, &mut Rng::from_seed(seed)).unwrap();
        prop_assert_eq!(a, b);
    }
}
