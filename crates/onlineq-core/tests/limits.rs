//! The limits `validate` enforces (issue 15), each at its boundary: the largest value accepted,
//! the next one refused with the field named. They are the same limits as `onlineq.TrainConfig`
//! and `onlineq.WorldConfig` (`python/onlineq/config.py`), so a config the Python edge accepts is
//! never refused by the core, and the schedule's arithmetic stays finite.

use onlineq_core::error::Error;
use onlineq_core::train::{TrainConfig, MAX_TEMPERATURE, MAX_TRIALS};
use onlineq_core::world::config::{MAX_PLACEMENT_TRIES, MAX_ROOM_DRAWS, MAX_ROOM_TRIES, MAX_STEPS};

fn field(r: Result<(), Error>) -> Option<String> {
    match r {
        Ok(()) => None,
        Err(Error::Config { field, .. }) => Some(field),
        Err(other) => panic!("expected a config error, got {other:?}"),
    }
}

fn train(edit: impl Fn(&mut TrainConfig)) -> Option<String> {
    let mut c = TrainConfig::default();
    edit(&mut c);
    field(c.validate())
}

#[test]
fn run_and_schedule_limits_are_enforced_at_their_boundaries() {
    assert_eq!(train(|c| c.trials = MAX_TRIALS), None);
    assert_eq!(
        train(|c| c.trials = MAX_TRIALS + 1).as_deref(),
        Some("trials")
    );
    assert_eq!(train(|c| c.t_trials = MAX_TRIALS), None);
    assert_eq!(
        train(|c| c.t_trials = MAX_TRIALS + 1).as_deref(),
        Some("t_trials")
    );
    assert_eq!(
        train(|c| c.t_trials = u64::MAX).as_deref(),
        Some("t_trials")
    );
    for name in ["t_start", "t_end"] {
        let set = |c: &mut TrainConfig, v: f64| match name {
            "t_start" => c.t_start = v,
            _ => c.t_end = v,
        };
        assert_eq!(train(|c| set(c, MAX_TEMPERATURE)), None);
        for bad in [
            MAX_TEMPERATURE * 1.000001,
            1e308,
            f64::INFINITY,
            f64::NAN,
            -0.1,
        ] {
            assert_eq!(
                train(|c| set(c, bad)).as_deref(),
                Some(name),
                "{name} = {bad}"
            );
        }
    }
}

#[test]
fn the_hottest_longest_schedule_stays_finite_and_in_range() {
    let c = TrainConfig {
        t_start: MAX_TEMPERATURE,
        t_end: 0.0,
        t_trials: MAX_TRIALS,
        trials: MAX_TRIALS,
        ..TrainConfig::default()
    };
    c.validate().unwrap();
    for trial in [0, 1, 2, MAX_TRIALS / 2, MAX_TRIALS - 1, MAX_TRIALS] {
        let t = c.temperature(trial);
        assert!(
            t.is_finite() && (0.0..=MAX_TEMPERATURE).contains(&t),
            "T({trial}) = {t}"
        );
    }
    let rising = TrainConfig {
        t_start: 0.0,
        t_end: MAX_TEMPERATURE,
        ..c
    };
    assert!(rising.temperature(MAX_TRIALS - 1) <= MAX_TEMPERATURE);
}

#[test]
fn world_step_and_generator_limits_are_enforced_at_their_boundaries() {
    let world = |edit: &dyn Fn(&mut TrainConfig)| train(edit);
    assert_eq!(world(&|c| c.world.max_steps = MAX_STEPS), None);
    assert_eq!(
        world(&|c| c.world.max_steps = MAX_STEPS + 1).as_deref(),
        Some("world.max_steps")
    );
    let tries = |p: u32, r: u32| {
        world(&|c| {
            c.world.placement_tries = p;
            c.world.room_tries = r;
        })
    };
    assert_eq!(tries(MAX_PLACEMENT_TRIES, 1), None);
    assert_eq!(
        tries(MAX_PLACEMENT_TRIES + 1, 1).as_deref(),
        Some("world.placement_tries")
    );
    assert_eq!(tries(1, MAX_ROOM_TRIES), None);
    assert_eq!(
        tries(1, MAX_ROOM_TRIES + 1).as_deref(),
        Some("world.room_tries")
    );
    // the product: each count in range, their product just at and just over the cap
    let p = 10_000;
    let r = u32::try_from(MAX_ROOM_DRAWS / u64::from(p)).unwrap();
    assert_eq!(tries(p, r), None);
    assert_eq!(tries(p, r + 1).as_deref(), Some("world.room_tries"));
    let e = TrainConfig {
        world: onlineq_core::world::WorldConfig {
            placement_tries: MAX_PLACEMENT_TRIES,
            room_tries: MAX_ROOM_TRIES,
            ..Default::default()
        },
        ..TrainConfig::default()
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("placement_tries x room_tries") && e.contains("10000000"),
        "{e}"
    );
}
