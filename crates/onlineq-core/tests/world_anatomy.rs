//! The failure anatomy on hand-built rooms where the class is known: a wall dead ahead, an
//! obstacle just outside the rays' arc, a sliver between two rays, loops by construction (forced
//! actions, and a network whose weights make one action always greedy).

use onlineq_core::anatomy::{anatomy, classify, loop_period, AnatomyConfig, Kind, Rooms};
use onlineq_core::learn::{Architecture, QNet};
use onlineq_core::train::evaluate;
use onlineq_core::world::{Obstacle, Outcome, Pose, Room, World, WorldConfig};

fn room(obstacles: Vec<Obstacle>, start: (f64, f64, f64)) -> Room {
    Room {
        size: 10.0,
        obstacles,
        start: Pose {
            x: start.0,
            y: start.1,
            heading: start.2,
        },
        goal: [1.0, 9.0],
    }
}

/// Steps `actions` from the room's start; returns the poses (start first) and the outcome.
fn drive(cfg: &WorldConfig, room: &Room, actions: &[usize]) -> (Vec<Pose>, Outcome) {
    let mut w = World::new(cfg.clone(), room.clone()).unwrap();
    let mut poses = vec![w.pose()];
    for &a in actions {
        let r = w.step(a).unwrap();
        poses.push(w.pose());
        if r.outcome != Outcome::Running {
            return (poses, r.outcome);
        }
    }
    (poses, Outcome::Running)
}

fn circle(x: f64, y: f64, r: f64) -> Obstacle {
    Obstacle::Circle {
        centre: [x, y],
        radius: r,
    }
}

fn square(c: [f64; 2], half: f64) -> Obstacle {
    let v = vec![
        [c[0] - half, c[1] - half],
        [c[0] + half, c[1] - half],
        [c[0] + half, c[1] + half],
        [c[0] - half, c[1] + half],
    ];
    Obstacle::Polygon {
        vertices: v,
        centre: c,
        bound_radius: half * std::f64::consts::SQRT_2,
    }
}

#[test]
fn wall_dead_ahead_is_a_head_on_early_wall_crash() {
    let cfg = WorldConfig::v0_1();
    let r = room(vec![], (9.5, 5.0, 0.0));
    let (poses, outcome) = drive(&cfg, &r, &[1, 1, 1]);
    assert_eq!(
        (outcome, poses.len()),
        (Outcome::Crash, 3),
        "crashes on step 2"
    );
    let f = classify(&cfg, &AnatomyConfig::default(), &r, &poses, outcome);
    assert_eq!(f.kind, Kind::HeadOn);
    assert!(f.wall && f.early);
    assert_eq!(
        f.seen_by,
        Some(0),
        "every ray sees the wall; the first is reported"
    );
    assert!(
        f.bearing.abs() < 1e-12,
        "contact straight ahead: {}",
        f.bearing
    );
    // Two moves earlier it is not early.
    let r = room(vec![], (9.0, 5.0, 0.0));
    let (poses, outcome) = drive(&cfg, &r, &[1, 1, 1, 1]);
    assert_eq!(poses.len(), 5);
    let f = classify(&cfg, &AnatomyConfig::default(), &r, &poses, outcome);
    assert!(f.wall && !f.early && f.kind == Kind::HeadOn);
}

#[test]
fn obstacle_just_outside_the_arc_is_unseen_outside_arc() {
    let cfg = WorldConfig::v0_1();
    // A small disc at 45° to the left, brushed by the robot's side on its third move.
    let ob = circle(5.2, 5.22, 0.05);
    let r = room(vec![ob.clone()], (4.5, 5.0, 0.0));
    let (poses, outcome) = drive(&cfg, &r, &[1, 1, 1]);
    assert_eq!((outcome, poses.len()), (Outcome::Crash, 4));
    let f = classify(&cfg, &AnatomyConfig::default(), &r, &poses, outcome);
    assert_eq!(f.kind, Kind::OutsideArc, "{f:?}");
    assert!(!f.wall && !f.early && f.seen_by.is_none());
    assert!(
        f.bearing.to_degrees() > 30.0 && f.bearing.to_degrees() < 60.0,
        "{f:?}"
    );
    // Mirrored to the right: the bearing is negative, the class the same.
    let r = room(vec![circle(5.2, 4.78, 0.05)], (4.5, 5.0, 0.0));
    let (poses, outcome) = drive(&cfg, &r, &[1, 1, 1]);
    let f = classify(&cfg, &AnatomyConfig::default(), &r, &poses, outcome);
    assert_eq!(f.kind, Kind::OutsideArc);
    assert!(f.bearing.to_degrees() < -30.0);
    // Widen the arc to ±60°: a ray now sees it.
    let wide = WorldConfig {
        ray_angles_deg: vec![-60.0, -45.0, 0.0, 45.0, 60.0],
        ..cfg
    };
    let f = classify(&wide, &AnatomyConfig::default(), &r, &poses, outcome);
    assert_eq!((f.kind, f.seen_by), (Kind::HeadOn, Some(1)), "{f:?}");
}

#[test]
fn sliver_between_two_rays_is_unseen_between_rays() {
    let cfg = WorldConfig::v0_1();
    let bearing = 7.5f64.to_radians(); // midway between the rays at 0° and 15°
    let c = [5.0 + 0.35 * bearing.cos(), 5.0 + 0.35 * bearing.sin()];
    for ob in [circle(c[0], c[1], 0.02), square(c, 0.012)] {
        let r = room(vec![ob.clone()], (5.0, 5.0, 0.0));
        let (poses, outcome) = drive(&cfg, &r, &[1]);
        assert_eq!(outcome, Outcome::Crash, "{ob:?}");
        let f = classify(&cfg, &AnatomyConfig::default(), &r, &poses, outcome);
        assert_eq!(f.kind, Kind::BetweenRays, "{ob:?}: {f:?}");
        assert!(!f.wall && f.early && f.seen_by.is_none());
        assert!(f.bearing > 0.0 && f.bearing < 15f64.to_radians(), "{f:?}");
    }
    // The same sliver on the straight-ahead ray is seen.
    let r = room(vec![circle(5.35, 5.0, 0.02)], (5.0, 5.0, 0.0));
    let (poses, outcome) = drive(&cfg, &r, &[1]);
    let f = classify(&cfg, &AnatomyConfig::default(), &r, &poses, outcome);
    assert_eq!((f.kind, f.seen_by), (Kind::HeadOn, Some(2)));
}

#[test]
fn loops_by_construction_and_a_walk_without_one() {
    let cfg = WorldConfig {
        max_steps: 60,
        ..WorldConfig::v0_1()
    };
    let a = AnatomyConfig::default();
    let r = room(vec![], (5.0, 5.0, 0.3));
    // Spinning in place: back at the same heading index every 24 turns of 15°.
    let (poses, outcome) = drive(&cfg, &r, &[3; 60]);
    assert_eq!(outcome, Outcome::Timeout);
    let f = classify(&cfg, &a, &r, &poses, outcome);
    assert_eq!((f.kind, f.loop_period), (Kind::Loop, 24));
    // Standing still: period 1. Left-right in place: period 2.
    let (poses, outcome) = drive(&cfg, &r, &[4; 60]);
    assert_eq!(classify(&cfg, &a, &r, &poses, outcome).loop_period, 1);
    let lr: Vec<usize> = (0..60).map(|i| if i % 2 == 0 { 3 } else { 5 }).collect();
    let (poses, outcome) = drive(&cfg, &r, &lr);
    assert_eq!(classify(&cfg, &a, &r, &poses, outcome).loop_period, 2);
    // Driving a 24-gon (turn left + forward): closed in exact arithmetic, so a loop of 24
    // whose rounding drift the tolerance absorbs.
    let (poses, outcome) = drive(&cfg, &r, &[0; 60]);
    assert_eq!(outcome, Outcome::Timeout);
    let f = classify(&cfg, &a, &r, &poses, outcome);
    assert_eq!((f.kind, f.loop_period), (Kind::Loop, 24));
    let exact = loop_period(&poses, 0.0, 0.0);
    assert_ne!(exact, Some(24), "the 24-gon does not close bit for bit");
    // A zigzag that keeps moving on: no revisit.
    let cfg = WorldConfig {
        max_steps: 20,
        ..cfg
    };
    let r = room(vec![], (2.0, 5.0, 0.0));
    let zig: Vec<usize> = (0..20).map(|i| if i % 2 == 0 { 0 } else { 2 }).collect();
    let (poses, outcome) = drive(&cfg, &r, &zig);
    assert_eq!(outcome, Outcome::Timeout);
    let f = classify(&cfg, &a, &r, &poses, outcome);
    assert_eq!((f.kind, f.loop_period), (Kind::NoLoop, 0));
}

/// A network whose greedy action is always `action` (all weights 0, its output bias 5).
fn forced(cfg: &WorldConfig, action: usize) -> QNet {
    let mut net = QNet::new(Architecture::Separate, cfg.n_inputs(), 3, 6);
    let bo = net.support(action)[3].start;
    net.params_mut()[bo] = 5.0;
    net
}

#[test]
fn anatomy_of_forced_robots_on_given_rooms() {
    let cfg = WorldConfig {
        max_steps: 50,
        ..WorldConfig::v0_1()
    };
    let rooms = Rooms::List(vec![
        room(vec![], (9.5, 5.0, 0.0)),
        room(vec![circle(5.2, 5.22, 0.05)], (4.5, 5.0, 0.0)),
    ]);
    let a = AnatomyConfig::default();
    let ahead = anatomy(&forced(&cfg, 1), &cfg, &rooms, 0, 0.0, &a).unwrap();
    assert_eq!(ahead.outcome, vec![2, 2]);
    assert_eq!(ahead.kind, vec![Kind::HeadOn as u8, Kind::OutsideArc as u8]);
    assert_eq!(
        (ahead.wall, ahead.early),
        (vec![true, false], vec![true, false])
    );
    assert_eq!(ahead.steps, vec![2, 3]);
    let spin = anatomy(&forced(&cfg, 5), &cfg, &rooms, 0, 0.0, &a).unwrap();
    assert_eq!(spin.outcome, vec![3, 3]);
    assert_eq!(spin.kind, vec![Kind::Loop as u8; 2]);
    assert_eq!(spin.loop_period, vec![24, 24]);
    assert!(spin.bearing.iter().all(|b| b.is_nan()));
    // A bad room is refused naming it.
    let mut bad = room(vec![], (9.5, 5.0, 0.0));
    bad.start.x = 20.0;
    let e = anatomy(&forced(&cfg, 1), &cfg, &Rooms::List(vec![bad]), 0, 0.0, &a).unwrap_err();
    assert!(e.to_string().contains("rooms[0].room.start"), "{e}");
}

#[test]
fn anatomy_outcomes_are_evaluates_on_the_test_rooms() {
    let cfg = WorldConfig::v0_1();
    let mut net = QNet::new(Architecture::Separate, cfg.n_inputs(), 3, 6);
    net.init_uniform(&mut onlineq_core::rng::Rng::from_seed(9), 1.0);
    for t in [0.0, 0.05] {
        let an = anatomy(
            &net,
            &cfg,
            &Rooms::Stream(60),
            4,
            t,
            &AnatomyConfig::default(),
        )
        .unwrap();
        let ev = evaluate(&net, &cfg, 60, 4, t).unwrap();
        assert_eq!(
            (an.outcome, an.steps, an.payoff),
            (ev.outcome, ev.steps, ev.payoff)
        );
    }
    // Every failure has a failure kind, every goal the goal kind.
    let an = anatomy(
        &net,
        &cfg,
        &Rooms::Stream(60),
        4,
        0.0,
        &AnatomyConfig::default(),
    )
    .unwrap();
    for (o, k) in an.outcome.iter().zip(&an.kind) {
        match o {
            1 => assert_eq!(*k, 0),
            2 => assert!((1..=3).contains(k)),
            _ => assert!((4..=5).contains(k)),
        }
    }
}
