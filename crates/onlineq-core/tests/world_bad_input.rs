//! Bad input to the robot world gets a clear error naming the field, and changes nothing.

use onlineq_core::error::Error;
use onlineq_core::rng::Rng;
use onlineq_core::world::{
    generate_room, ObstacleConfig, Outcome, Pose, RoomSequence, World, WorldConfig,
};

fn config_field(e: Error) -> String {
    match e {
        Error::Config { field, .. } => field,
        other => panic!("expected a config error, got {other:?}"),
    }
}

#[test]
fn validate_rejects_negative_nan_and_oversized_values() {
    let mut c = WorldConfig::v0_1();
    c.goal_radius = -1.0;
    assert_eq!(config_field(c.validate().unwrap_err()), "world.goal_radius");
    let mut c = WorldConfig::v0_1();
    c.room_size = f64::NAN;
    assert_eq!(config_field(c.validate().unwrap_err()), "world.room_size");
    let mut c = WorldConfig::v0_1();
    c.coding.angle_scale_deg = f64::NAN;
    assert_eq!(
        config_field(c.validate().unwrap_err()),
        "world.coding.angle_scale_deg"
    );
    let mut c = WorldConfig::v0_1();
    c.robot_radius = 5.0; // 2r = L: the disc does not fit.
    let e = c.validate().unwrap_err();
    let text = e.to_string();
    assert_eq!(config_field(e), "world.robot_radius");
    assert!(text.contains("5") && text.contains("[0, 5)"), "{text}");
    let mut c = WorldConfig::v0_1();
    c.room_tries = 0;
    assert_eq!(config_field(c.validate().unwrap_err()), "world.room_tries");
}

#[test]
fn validate_rejects_count_min_above_count_max() {
    let mut c = WorldConfig::circle_world();
    c.obstacles = ObstacleConfig::circles(21, 20, 0.5, 1.5);
    let e = c.validate().unwrap_err();
    assert!(e.to_string().contains("count_max = 20"), "{e}");
    assert_eq!(config_field(e), "world.obstacles.count_min");
}

#[test]
fn too_dense_obstacles_give_a_generation_error() {
    let mut c = WorldConfig::v0_1();
    c.obstacles = ObstacleConfig::polygons(200, 200, 6, 1.5, 2.5);
    c.validate().unwrap();
    for seed in 0..3 {
        let e = generate_room(&c, &mut Rng::from_seed(seed)).unwrap_err();
        assert!(matches!(e, Error::Generation(_)), "{e:?}");
        assert!(e.to_string().contains("200"), "names the config: {e}");
    }
    // A failed `next` does not advance the sequence.
    let mut seq = RoomSequence::new(1);
    assert!(seq.next(&c).is_err());
    assert_eq!(seq.next_index(), 0);
}

#[test]
fn invalid_action_and_ended_trial_leave_the_world_unchanged() {
    let cfg = WorldConfig::v0_1();
    let room = RoomSequence::new(5).next(&cfg).unwrap();
    let mut w = World::new(cfg.clone(), room).unwrap();
    w.step(3).unwrap();
    let (pose, steps) = (w.pose(), w.steps());
    let mut before = vec![0.0; cfg.n_inputs()];
    w.observe(&mut before);
    for a in [6, 7, usize::MAX] {
        let e = w.step(a).unwrap_err();
        assert!(
            matches!(&e, Error::Argument { field, .. } if field == "action"),
            "{e:?}"
        );
        assert!(e.to_string().contains("0..6"));
    }
    let mut after = vec![0.0; cfg.n_inputs()];
    w.observe(&mut after);
    assert_eq!(
        (w.pose(), w.steps(), w.outcome()),
        (pose, steps, Outcome::Running)
    );
    assert_eq!(before, after);
}

#[test]
fn world_new_rejects_bad_config_and_bad_room() {
    let cfg = WorldConfig::v0_1();
    let room = RoomSequence::new(9).next(&cfg).unwrap();
    let mut bad = cfg.clone();
    bad.max_range = Some(-1.0);
    assert_eq!(
        config_field(World::new(bad, room.clone()).unwrap_err()),
        "world.max_range"
    );
    let mut outside = room.clone();
    outside.start = Pose {
        x: -1.0,
        y: 5.0,
        heading: 0.0,
    };
    assert_eq!(
        config_field(World::new(cfg.clone(), outside).unwrap_err()),
        "room.start"
    );
    let mut wrong_size = room;
    wrong_size.size = 12.0;
    assert_eq!(
        config_field(World::new(cfg, wrong_size).unwrap_err()),
        "room.size"
    );
}

#[test]
#[should_panic(expected = "n_inputs")]
fn observe_with_a_wrong_buffer_length_panics() {
    let cfg = WorldConfig::v0_1();
    let room = RoomSequence::new(2).next(&cfg).unwrap();
    let w = World::new(cfg, room).unwrap();
    let mut short = [0.0; 25];
    w.observe(&mut short);
}

#[test]
fn a_polygon_that_revisits_a_vertex_is_not_convex() {
    // Found by `fuzz_any_room`: consecutive turns are all left, yet the outline winds twice
    // (it returns to its first vertex and sets off again), so the swept test does not apply.
    let cfg = WorldConfig::v0_1();
    let mut room = RoomSequence::new(2).next(&cfg).unwrap();
    let a = [2.95, 5.15];
    room.obstacles = vec![onlineq_core::world::Obstacle::Polygon {
        vertices: vec![a, a, [3.6, 6.0], [3.0, 6.15], [1.86, 6.04], a, [4.8, 4.63]],
        centre: a,
        bound_radius: 2.0,
    }];
    room.start = Pose {
        x: 8.0,
        y: 8.0,
        heading: 0.0,
    };
    let e = room.validate(&cfg).unwrap_err().to_string();
    assert!(
        e.contains("room.obstacles[0].vertices") && e.contains("convex"),
        "{e}"
    );
}

#[test]
fn obstacles_larger_than_any_room_are_refused() {
    let mut c = WorldConfig::v0_1();
    c.obstacles = ObstacleConfig::polygons(1, 2, 3, 1e300, 1e300);
    assert_eq!(
        config_field(c.validate().unwrap_err()),
        "world.obstacles.radius_max"
    );
    c.obstacles = ObstacleConfig::circles(1, 2, 1.0, 2e6);
    assert_eq!(
        config_field(c.validate().unwrap_err()),
        "world.obstacles.radius_max"
    );
}
