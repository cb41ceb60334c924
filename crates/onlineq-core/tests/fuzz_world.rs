//! Fuzzing of room generation, stepping and training (issue 6): proptest over arbitrary seeds and
//! arbitrary — including invalid and extreme — configs and rooms. Whatever the input, nothing
//! panics; invalid input is refused with an error naming a field; a valid world never lets the
//! robot tunnel through an obstacle (checked exactly, segment against obstacle, not by sampling),
//! every reading is finite and within range, and training never produces NaN unless it reports
//! the divergence.
//!
//! `world_props.rs` checks exact placement and ray readings over the paper's range of configs;
//! this file goes wider and wilder. The fixed `CORPUS` below (edge configs found by hand and by
//! earlier runs) runs first on every `cargo test`; proptest's own failures are kept in
//! `fuzz_world.proptest-regressions` (commit it).
//!
//! Budget: `CASES_*` below; the whole file runs in a few seconds at the test profile's opt-level 2.

use onlineq_core::error::Error;
use onlineq_core::learn::{AgentConfig, Architecture, Mode, Rule};
use onlineq_core::train::{train, TrainConfig};
use onlineq_core::world::{
    CodingConfig, Obstacle, ObstacleConfig, Outcome, Pose, Room, RoomSequence, World, WorldConfig,
    N_ACTIONS,
};
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, TestRunner};
use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;
use std::f64::consts::{PI, TAU};

const CASES_CONFIG: u32 = 3000;
const CASES_ROOM: u32 = 3000;
const CASES_TRAIN: u32 = 500;
const STEPS: usize = 120;

// ---- exact, independent geometry (no `world::geometry`) ----

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn norm(a: [f64; 2]) -> f64 {
    a[0].hypot(a[1])
}

/// Distance from `p` to the segment a–b (a point if a == b).
fn point_seg(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let e = sub(b, a);
    let l2 = e[0] * e[0] + e[1] * e[1];
    if l2 == 0.0 {
        return norm(sub(p, a));
    }
    let s = ((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / l2;
    let s = s.clamp(0.0, 1.0);
    norm([p[0] - a[0] - s * e[0], p[1] - a[1] - s * e[1]])
}

/// Whether the closed segments p–q and a–b intersect (proper or touching).
fn segs_intersect(p: [f64; 2], q: [f64; 2], a: [f64; 2], b: [f64; 2]) -> bool {
    let d1 = cross(sub(q, p), sub(a, p));
    let d2 = cross(sub(q, p), sub(b, p));
    let d3 = cross(sub(b, a), sub(p, a));
    let d4 = cross(sub(b, a), sub(q, a));
    (d1 * d2 < 0.0) && (d3 * d4 < 0.0)
}

/// Distance between the segments p–q and a–b (0 if they cross).
fn seg_seg(p: [f64; 2], q: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    if segs_intersect(p, q, a, b) {
        return 0.0;
    }
    point_seg(p, a, b)
        .min(point_seg(q, a, b))
        .min(point_seg(a, p, q))
        .min(point_seg(b, p, q))
}

fn inside_convex(p: [f64; 2], v: &[[f64; 2]]) -> bool {
    (0..v.len()).all(|i| cross(sub(v[(i + 1) % v.len()], v[i]), sub(p, v[i])) >= 0.0)
}

/// Distance from the segment p–q (the path of the robot's centre) to an obstacle's region.
fn path_obstacle(p: [f64; 2], q: [f64; 2], o: &Obstacle) -> f64 {
    match o {
        Obstacle::Circle { centre, radius } => (point_seg(*centre, p, q) - radius).max(0.0),
        Obstacle::Polygon { vertices: v, .. } => {
            if inside_convex(p, v) || inside_convex(q, v) {
                return 0.0;
            }
            (0..v.len())
                .map(|i| seg_seg(p, q, v[i], v[(i + 1) % v.len()]))
                .fold(f64::INFINITY, f64::min)
        }
    }
}

// ---- the invariants of one world, checked after every step ----

/// Everything that must hold at the world's current pose.
fn check_state(w: &World, raw: &mut [f64], coded: &mut [f64]) -> Result<(), TestCaseError> {
    let cfg = w.config();
    let p = w.pose();
    let (r, l) = (cfg.robot_radius, cfg.room_size);
    let tol = 1e-9 * l.max(1.0);
    prop_assert!(
        p.x.is_finite() && p.y.is_finite() && p.heading.is_finite(),
        "{p:?}"
    );
    prop_assert!(
        p.x >= r - tol && p.x <= l - r + tol && p.y >= r - tol && p.y <= l - r + tol,
        "disc outside the room: {p:?}, r = {r}, L = {l}"
    );
    w.sense(raw);
    w.observe(coded);
    let n = cfg.ray_angles_deg.len();
    let max_range = cfg.effective_max_range();
    for (i, v) in raw[..n].iter().enumerate() {
        prop_assert!(
            v.is_finite() && *v >= 0.0 && *v <= max_range,
            "ray {i}: {v}"
        );
    }
    prop_assert!(
        raw[n].is_finite() && raw[n] >= 0.0,
        "goal distance {}",
        raw[n]
    );
    prop_assert!(
        raw[n + 1] > -PI - 1e-12 && raw[n + 1] <= PI + 1e-12,
        "angle {}",
        raw[n + 1]
    );
    for v in coded.iter() {
        prop_assert!((0.0..=1.0).contains(v), "coded input {v}");
    }
    Ok(())
}

/// Steps `actions` through `w` from its start, checking the state and the swept path each step.
/// `next_room` gives the room after a trial ends (None: stop).
fn drive(
    w: &mut World,
    actions: &[usize],
    mut next_room: impl FnMut() -> Option<Room>,
) -> Result<u64, TestCaseError> {
    let cfg = w.config().clone();
    let mut raw = vec![0.0; cfg.n_raw()];
    let mut coded = vec![0.0; cfg.n_inputs()];
    let tol = 1e-9 * cfg.room_size.max(1.0);
    check_state(w, &mut raw, &mut coded)?;
    let mut steps = 0;
    for &a in actions {
        let before = w.pose();
        let res = w
            .step(a)
            .map_err(|e| TestCaseError::fail(format!("step: {e}")))?;
        steps += 1;
        let after = w.pose();
        prop_assert!(res.payoff.is_finite(), "payoff {}", res.payoff);
        check_state(w, &mut raw, &mut coded)?;
        // No tunnelling: the disc swept along the whole move overlaps no obstacle.
        let (p, q) = ([before.x, before.y], [after.x, after.y]);
        for (i, o) in w.room().obstacles.iter().enumerate() {
            let d = path_obstacle(p, q, o);
            prop_assert!(
                d >= cfg.robot_radius - tol,
                "move {p:?} -> {q:?} passes within {d} of obstacle {i} (robot_radius {}): {o:?}",
                cfg.robot_radius
            );
        }
        prop_assert!(
            (0.0..TAU).contains(&after.heading),
            "heading {}",
            after.heading
        );
        if a >= 3 {
            prop_assert_eq!(
                (after.x, after.y),
                (before.x, before.y),
                "a turn in place moved"
            );
        }
        if res.outcome != Outcome::Running {
            prop_assert!(w.step(a).is_err(), "stepping an ended trial must fail");
            match next_room() {
                Some(room) => w.reset(room),
                None => return Ok(steps),
            }
            check_state(w, &mut raw, &mut coded)?;
        }
    }
    Ok(steps)
}

// ---- strategies ----

/// Any f64, weighted towards the values that break code: NaN, ±inf, 0, −0, subnormal, huge.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => Just(f64::NAN),
        2 => Just(f64::INFINITY),
        2 => Just(f64::NEG_INFINITY),
        2 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(5e-324),
        1 => Just(f64::MIN_POSITIVE),
        2 => Just(-1.0),
        1 => Just(1e300),
        1 => Just(f64::MAX),
        4 => any::<f64>(),
    ]
}

/// `normal` most of the time, a wild value sometimes.
fn mostly(normal: impl Strategy<Value = f64>) -> impl Strategy<Value = f64> {
    prop_oneof![50 => normal, 1 => wild()]
}

fn count() -> impl Strategy<Value = u32> {
    prop_oneof![40 => 0u32..40, 1 => Just(100_001u32), 1 => Just(u32::MAX)]
}

/// A world config with every field drawn from a plausible range, or wild; tries are kept small
/// so a valid but unplaceable config fails fast.
fn arbitrary_world() -> impl Strategy<Value = WorldConfig> {
    // Rooms beyond `MAX_ROOM_SIZE` (1e6) are refused by `WorldConfig::validate` (at 1e308 the
    // diagonal is inf); the wild draws below still reach that refusal.
    let size = (
        mostly(3.0..60.0f64),
        mostly(0.01..1.0f64),
        mostly(0.01..1.5f64),
        mostly(0.0..4.0f64),
        mostly(0.0..180.0f64),
        mostly(0.001..6.0f64),
        prop_oneof![30 => 1u32..80, 1 => Just(0u32)],
    );
    let sensors = (
        prop_oneof![
            30 => prop::collection::vec(mostly(-360.0..360.0f64), 1..7),
            1 => Just(vec![]),
        ],
        prop::option::of(mostly(0.01..100.0f64)),
        prop::collection::vec(mostly(0.01..20.0f64), 0..5),
        mostly(0.01..2.0f64),
        prop_oneof![
            30 => prop::collection::vec(mostly(-200.0..200.0f64), 1..7),
            1 => Just(vec![]),
        ],
        mostly(0.1..90.0f64),
    );
    let obstacles = (
        any::<bool>(),
        count(),
        count(),
        prop_oneof![30 => 3u32..12, 1 => 0u32..3, 1 => Just(1_001u32)],
        mostly(0.005..2.0f64),
        prop_oneof![20 => mostly(0.0..1.5f64), 1 => Just(-0.1)],
        prop_oneof![3 => Just(true), 1 => Just(false)],
        prop_oneof![3 => Just(true), 1 => Just(false)],
    );
    let clearances = (
        prop_oneof![2 => Just(0.0f64), 1 => mostly(0.0..1.0f64)],
        prop_oneof![2 => Just(None), 1 => mostly(0.0..1.5f64).prop_map(Some)],
    );
    // crash_scale and crash_decay are drawn >= 0 here: `WorldConfig::validate` refuses negative
    // ones (a negative decay's exp() overflows to an inf/NaN crash payoff).
    let payoffs = (
        mostly(-10.0..10.0f64),
        0.0..10.0f64,
        0.0..10.0f64,
        mostly(-10.0..10.0f64),
        prop_oneof![30 => 1u32..60, 1 => Just(0u32)],
        prop_oneof![30 => 1u32..8, 1 => Just(0u32)],
    );
    (size, sensors, obstacles, payoffs, clearances).prop_map(
        |(
            (l, r, g, msg, turn, mv, max_steps),
            (rays, max_range, rc, rr, ac, asd),
            (circles, c0, c1, points, r0, dr, overlap, overlap_walls),
            (gp, cs, cd, tb, ptries, rtries),
            (start_clearance, goal_clearance),
        )| {
            let (count_min, count_max) = (c0.min(c1), c0.max(c1));
            let r1 = r0 + dr; // NaN, inf or below r0 when r0 or dr is wild
                              // Polygons below MIN_POLYGON_RADIUS · L collapse to zero area; `WorldConfig::validate`
                              // refuses them, and the wild draws of r0 still reach that refusal.
            let obstacles = if circles {
                ObstacleConfig::circles(count_min, count_max, r0, r1)
            } else {
                ObstacleConfig::polygons(count_min, count_max, points, r0, r1)
            }
            .with_overlap(overlap, overlap_walls);
            let base = CodingConfig::default();
            WorldConfig {
                room_size: l,
                robot_radius: r,
                goal_radius: g,
                min_start_goal: msg,
                start_clearance,
                goal_clearance,
                turn_deg: turn,
                move_distance: mv,
                max_steps,
                ray_angles_deg: rays,
                max_range,
                obstacles,
                coding: CodingConfig {
                    range_centres: if rc.is_empty() {
                        base.range_centres
                    } else {
                        rc
                    },
                    range_scale_ratio: rr,
                    angle_centres_deg: ac,
                    angle_scale_deg: asd,
                    ..base
                },
                goal_payoff: gp,
                crash_scale: cs,
                crash_decay: cd,
                timeout_bonus: tb,
                placement_tries: ptries,
                room_tries: rtries,
            }
        },
    )
}

/// A valid world (no wild values) in which the robot moves far relative to small, thin
/// obstacles: the setting where a sampled collision check would let the robot tunnel.
fn tunnelling_world() -> impl Strategy<Value = WorldConfig> {
    (
        4.0..30.0f64,
        0.01..0.3f64,
        0.5..5.0f64,
        any::<bool>(),
        5u32..60,
        3u32..5,
        0.01..0.3f64,
        0.0..180.0f64,
    )
        .prop_map(|(l, r, mv, circles, n, points, rho, turn)| WorldConfig {
            room_size: l,
            robot_radius: r,
            goal_radius: 0.2,
            min_start_goal: 0.0,
            turn_deg: turn,
            move_distance: mv,
            max_steps: 100,
            obstacles: if circles {
                ObstacleConfig::circles(n, n, rho, rho)
            } else {
                ObstacleConfig::polygons(n, n, points, rho, rho)
            },
            room_tries: 20,
            placement_tries: 200,
            ..WorldConfig::paper()
        })
}

/// A hand-written room: arbitrary circles and polygons (convex or not, degenerate, repeated
/// vertices, NaN), an arbitrary start and goal, in the paper's 10 × 10 room.
fn arbitrary_room() -> impl Strategy<Value = Room> {
    let point = || (mostly(-2.0..12.0f64), mostly(-2.0..12.0f64)).prop_map(|(x, y)| [x, y]);
    let circle = (point(), mostly(0.001..3.0f64))
        .prop_map(|(centre, radius)| Obstacle::Circle { centre, radius });
    let polygon = (
        point(),
        prop::collection::vec((0.0..TAU, 0.0..2.0f64), 3..9),
        any::<bool>(),
        any::<bool>(),
        0usize..8,
    )
        .prop_map(|(c, polar, sorted, dup, which)| {
            let mut polar = polar;
            if sorted {
                // sorted by angle around the centre: convex when radii are equal, else maybe not
                polar.sort_by(|a, b| a.0.total_cmp(&b.0));
            }
            let mut vertices: Vec<[f64; 2]> = polar
                .iter()
                .map(|(phi, rho)| [c[0] + rho * phi.cos(), c[1] + rho * phi.sin()])
                .collect();
            if dup {
                let k = which % vertices.len();
                vertices.insert(k, vertices[k]); // a zero-length edge
            }
            let bound_radius = vertices
                .iter()
                .map(|v| norm(sub(*v, c)))
                .fold(0.0, f64::max);
            Obstacle::Polygon {
                vertices,
                centre: c,
                bound_radius,
            }
        });
    let regular = (point(), 0.01..2.0f64, 3usize..9, 0.0..TAU).prop_map(|(c, rho, n, phase)| {
        let vertices: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let phi = phase + TAU * k as f64 / n as f64;
                [c[0] + rho * phi.cos(), c[1] + rho * phi.sin()]
            })
            .collect();
        Obstacle::Polygon {
            vertices,
            centre: c,
            bound_radius: rho,
        }
    });
    let obstacle = prop_oneof![3 => circle, 1 => polygon, 3 => regular];
    let inside = || (mostly(0.2..9.8f64), mostly(0.2..9.8f64)).prop_map(|(x, y)| [x, y]);
    (
        prop::collection::vec(obstacle, 0..6),
        prop_oneof![4 => inside(), 1 => point()],
        mostly(-1.0..7.0f64),
        prop_oneof![4 => inside(), 1 => point()],
        prop_oneof![30 => Just(10.0f64), 1 => wild()],
    )
        .prop_map(|(obstacles, s, heading, goal, size)| Room {
            size,
            obstacles,
            start: Pose {
                x: s[0],
                y: s[1],
                heading,
            },
            goal,
        })
}

fn config_field(e: &Error) -> Option<&str> {
    match e {
        Error::Config { field, .. } => Some(field),
        _ => None,
    }
}

// ---- the corpus: edge configs that always run first ----

fn corpus() -> Vec<WorldConfig> {
    let p = WorldConfig::paper();
    vec![
        p.clone(),
        WorldConfig::circle_world(),
        // the robot barely fits: start and goal squeezed into the middle of the room
        WorldConfig {
            robot_radius: 4.9,
            goal_radius: 0.1,
            min_start_goal: 0.0,
            obstacles: ObstacleConfig::circles(0, 0, 0.5, 0.5),
            ..p.clone()
        },
        // moves longer than the room
        WorldConfig {
            move_distance: 25.0,
            ..p.clone()
        },
        // no turning at all, and a U-turn per action
        WorldConfig {
            turn_deg: 0.0,
            ..p.clone()
        },
        WorldConfig {
            turn_deg: 180.0,
            ..p.clone()
        },
        // one backwards ray, a short range finder
        WorldConfig {
            ray_angles_deg: vec![180.0],
            max_range: Some(0.01),
            ..p.clone()
        },
        // a tiny room and a huge one
        WorldConfig {
            room_size: 0.5,
            robot_radius: 0.01,
            goal_radius: 0.01,
            min_start_goal: 0.1,
            move_distance: 0.01,
            obstacles: ObstacleConfig::circles(0, 3, 0.01, 0.05),
            ..p.clone()
        },
        WorldConfig {
            room_size: 1e6,
            min_start_goal: 0.0,
            move_distance: 1e5,
            ..p.clone()
        },
        // needle-thin obstacles (tiny discs for the points) and long moves
        WorldConfig {
            move_distance: 3.0,
            obstacles: ObstacleConfig::polygons(40, 40, 3, 0.01, 0.02),
            ..p
        },
    ]
}

#[test]
fn corpus_worlds_generate_and_step_safely() {
    let mut rng = onlineq_core::rng::Rng::from_seed(6);
    for (k, cfg) in corpus().into_iter().enumerate() {
        cfg.validate().unwrap_or_else(|e| panic!("corpus {k}: {e}"));
        for seed in 0..8u64 {
            let seq = RoomSequence::new(seed);
            let room = seq
                .room(&cfg, 0)
                .unwrap_or_else(|e| panic!("corpus {k}: {e}"));
            let mut w = World::new(cfg.clone(), room).unwrap();
            let actions: Vec<usize> = (0..300)
                .map(|_| rng.int_inclusive(0, N_ACTIONS as u32 - 1) as usize)
                .collect();
            let mut next = 1;
            drive(&mut w, &actions, || {
                next += 1;
                seq.room(&cfg, next).ok()
            })
            .unwrap_or_else(|e| panic!("corpus {k}, seed {seed}: {e}"));
        }
    }
}

/// Multiplier of every case count: `ONLINEQ_FUZZ_SCALE=50 cargo test --test fuzz_world` fuzzes
/// 50 times longer (the minimum-coverage assertions scale with it).
fn scale() -> u32 {
    std::env::var("ONLINEQ_FUZZ_SCALE")
        .ok()
        .and_then(|v| v.parse().ok())
        .filter(|&k| k >= 1)
        .unwrap_or(1)
}

/// What one fuzz case reached, for the tally.
type Reached = Result<(&'static str, u64), TestCaseError>;

/// Runs `cases` cases of `strategy` through `test` (which says what each case reached and how
/// many steps it took), prints the tally, and returns it. Failures are shrunk and saved in
/// `tests/fuzz_world.proptest-regressions`, which later runs replay first.
fn fuzz<S: Strategy>(
    name: &str,
    cases: u32,
    strategy: S,
    test: impl Fn(S::Value) -> Reached,
) -> (BTreeMap<&'static str, u64>, u64) {
    let cases = cases * scale();
    let tally = RefCell::new(BTreeMap::new());
    let steps = Cell::new(0u64);
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "tests/fuzz_world.proptest-regressions",
        ))),
        ..Config::default()
    });
    let result = runner.run(&strategy, |v| {
        let (what, n) = test(v)?;
        *tally.borrow_mut().entry(what).or_insert(0) += 1;
        steps.set(steps.get() + n);
        Ok(())
    });
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
    let tally = tally.into_inner();
    eprintln!("{name}: {cases} cases {tally:?}, {} steps", steps.get());
    (tally, steps.get())
}

/// Any config: refused with a `world.` field named, or it generates rooms (or fails with a
/// bounded `Generation` error) that pass their own validation and step safely.
#[test]
fn fuzz_any_world_config() {
    let strategy = (
        arbitrary_world(),
        any::<u64>(),
        0u64..1000,
        prop::collection::vec(0usize..N_ACTIONS, 1..STEPS),
    );
    let (tally, _) = fuzz(
        "fuzz_any_world_config",
        CASES_CONFIG,
        strategy,
        |(cfg, seed, index, actions)| {
            if let Err(e) = cfg.validate() {
                let field = config_field(&e);
                prop_assert!(field.is_some_and(|f| f.starts_with("world.")), "{e:?}");
                // the message names the field
                prop_assert!(e.to_string().contains(field.unwrap()), "{e}");
                let room = Room {
                    size: 10.0,
                    obstacles: vec![],
                    start: Pose {
                        x: 5.0,
                        y: 5.0,
                        heading: 0.0,
                    },
                    goal: [1.0, 1.0],
                };
                prop_assert!(
                    World::new(cfg.clone(), room).is_err(),
                    "World::new took a bad config"
                );
                return Ok(("refused", 0));
            }
            let seq = RoomSequence::new(seed);
            match seq.room(&cfg, index) {
                Err(e) => {
                    prop_assert!(matches!(e, Error::Generation(_)), "{e:?}");
                    Ok(("generation error", 0))
                }
                Ok(room) => {
                    prop_assert!(room.validate(&cfg).is_ok(), "{:?}", room.validate(&cfg));
                    prop_assert_eq!(&seq.room(&cfg, index).unwrap(), &room);
                    let mut w = World::new(cfg.clone(), room).unwrap();
                    let mut k = index;
                    let n = drive(&mut w, &actions, || {
                        k += 1;
                        seq.room(&cfg, k).ok()
                    })?;
                    Ok(("stepped", n))
                }
            }
        },
    );
    // not vacuous: both refusals and real stepping are exercised
    assert!(tally.get("refused").copied().unwrap_or(0) >= u64::from(CASES_CONFIG * scale()) / 10);
    assert!(tally.get("stepped").copied().unwrap_or(0) >= u64::from(CASES_CONFIG * scale()) / 5);
}

/// Long moves past small, thin obstacles: the exact swept-disc check never finds an overlap.
#[test]
fn fuzz_no_tunnelling_with_long_moves() {
    let strategy = (
        tunnelling_world(),
        any::<u64>(),
        prop::collection::vec(0usize..3, 1..STEPS),
    );
    let (tally, _) = fuzz(
        "fuzz_no_tunnelling_with_long_moves",
        CASES_CONFIG,
        strategy,
        |(cfg, seed, actions)| {
            prop_assert!(cfg.validate().is_ok());
            let seq = RoomSequence::with_stream(seed, "test-rooms");
            let Ok(room) = seq.room(&cfg, 0) else {
                return Ok(("generation error", 0));
            };
            let mut w = World::new(cfg.clone(), room).unwrap();
            let mut k = 0;
            let n = drive(&mut w, &actions, || {
                k += 1;
                seq.room(&cfg, k).ok()
            })?;
            Ok(("stepped", n))
        },
    );
    assert!(
        tally.get("stepped").copied().unwrap_or(0) >= u64::from(CASES_CONFIG * scale()) * 3 / 4
    );
}

/// Any hand-written room: refused with a `room.` field named, or it steps safely.
#[test]
fn fuzz_any_room() {
    let strategy = (
        arbitrary_room(),
        prop::collection::vec(0usize..N_ACTIONS, 1..STEPS),
    );
    let (tally, _) = fuzz("fuzz_any_room", CASES_ROOM, strategy, |(room, actions)| {
        let cfg = WorldConfig::v0_1(); // arbitrary_room draws rooms for its 10 x 10 room
        match World::new(cfg.clone(), room.clone()) {
            Err(e) => {
                let field = config_field(&e);
                prop_assert!(field.is_some_and(|f| f.starts_with("room.")), "{e:?}");
                Ok(("refused", 0))
            }
            Ok(mut w) => {
                prop_assert!(room.validate(&cfg).is_ok());
                let start = room.clone();
                let n = drive(&mut w, &actions, || Some(start.clone()))?;
                Ok(("stepped", n))
            }
        }
    });
    assert!(tally.get("refused").copied().unwrap_or(0) >= u64::from(CASES_ROOM * scale()) / 10);
    assert!(tally.get("stepped").copied().unwrap_or(0) >= u64::from(CASES_ROOM * scale()) / 5);
}

fn train_config() -> impl Strategy<Value = TrainConfig> {
    let learner = (
        prop_oneof![Just(Rule::Standard), Just(Rule::Mcql), Just(Rule::Qlambda)],
        prop_oneof![Just(Mode::Online), Just(Mode::Replay)],
        prop_oneof![Just(Architecture::Separate), Just(Architecture::Shared)],
        prop_oneof![-3.0..6.0f64, Just(6.0)].prop_map(|e| 10f64.powf(e)),
        prop_oneof![0.0..=1.0f64, Just(0.0), Just(1.0)],
        prop_oneof![0.0..=1.0f64, Just(0.0), Just(1.0)],
        1usize..6,
        prop_oneof![0.0..2.0f64, Just(0.0), Just(100.0)],
    );
    let schedule = (
        1u64..5,
        any::<u64>(),
        prop_oneof![0.0..5.0f64, Just(0.0), Just(1e6)],
        prop_oneof![0.0..5.0f64, Just(0.0)],
        0u64..6,
        any::<bool>(),
    );
    let world = (
        prop_oneof![
            Just(WorldConfig::paper()),
            Just(WorldConfig::circle_world()),
            tunnelling_world()
        ],
        1u32..40,
        prop_oneof![3 => Just(1.0f64), 1 => Just(1e308), 1 => -5.0..5.0f64],
    );
    (learner, schedule, world).prop_map(
        |(
            (rule, mode, architecture, eta, lam, gamma, n_hidden, init_range),
            (trials, seed, t_start, t_end, t_trials, bootstrap_timeout),
            (world, max_steps, goal_payoff),
        )| TrainConfig {
            learner: AgentConfig {
                rule,
                mode,
                architecture,
                eta,
                lam,
                gamma,
                n_hidden,
                init_range,
                ..AgentConfig::default()
            },
            trials,
            seed,
            t_start,
            t_end,
            t_trials,
            bootstrap_timeout,
            world: WorldConfig {
                max_steps,
                goal_payoff,
                ..world
            },
            ..TrainConfig::default()
        },
    )
}

/// Random valid training runs (every rule, mode and architecture, η up to 10⁶, payoffs up to
/// 10³⁰⁸): no panic, a consistent log, and weights that are finite unless the run reports
/// where it diverged (and stopped there). Two runs give the same bits.
#[test]
fn fuzz_training_runs() {
    let (tally, _) = fuzz("fuzz_training_runs", CASES_TRAIN, train_config(), |cfg| {
        prop_assert!(cfg.validate().is_ok(), "{:?}", cfg.validate());
        let res = match train(&cfg, &mut |_, _| true, 1) {
            Err(Error::Generation(_)) => return Ok(("generation error", 0)),
            Err(e) => return Err(TestCaseError::fail(format!("train: {e}"))),
            Ok(r) => r,
        };
        let log = &res.log;
        let n = log.len();
        prop_assert!(n >= 1 && n as u64 <= cfg.trials);
        for v in [
            log.outcome.len(),
            log.steps.len(),
            log.updates.len(),
            log.temperature.len(),
        ] {
            prop_assert_eq!(v, n);
        }
        for k in 0..n {
            prop_assert!(
                (1..=3).contains(&log.outcome[k]),
                "outcome {}",
                log.outcome[k]
            );
            prop_assert!(log.steps[k] >= 1 && log.steps[k] <= cfg.world.max_steps);
            prop_assert_eq!(log.updates[k], log.steps[k]);
            prop_assert_eq!(
                log.temperature[k].to_bits(),
                cfg.temperature(k as u64).to_bits()
            );
            prop_assert!(log.payoff[k].is_finite());
            if log.outcome[k] == Outcome::Timeout as u8 {
                prop_assert_eq!(log.steps[k], cfg.world.max_steps);
            }
        }
        let finite = res.agent.net().params().iter().all(|w| w.is_finite());
        match res.diverged_at {
            None => {
                prop_assert!(finite, "NaN/inf weights without a divergence report");
                prop_assert_eq!(n as u64, cfg.trials);
            }
            Some(t) => {
                prop_assert!(!finite, "diverged_at {} but the weights are finite", t);
                prop_assert_eq!(t, n as u64 - 1, "training must stop at the diverged trial");
            }
        }
        let again = train(&cfg, &mut |_, _| true, 1).unwrap();
        prop_assert_eq!(
            &again
                .log
                .payoff
                .iter()
                .map(|v| v.to_bits())
                .collect::<Vec<_>>(),
            &log.payoff.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
        prop_assert_eq!(&again.log.steps, &log.steps);
        let bits = |p: &[f64]| p.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        prop_assert_eq!(
            bits(again.agent.net().params()),
            bits(res.agent.net().params())
        );
        let diverged = if res.diverged_at.is_some() {
            "diverged"
        } else {
            "trained"
        };
        Ok((diverged, log.steps.iter().map(|&s| u64::from(s)).sum()))
    });
    assert!(tally.get("trained").copied().unwrap_or(0) >= u64::from(CASES_TRAIN * scale()) / 2);
}
