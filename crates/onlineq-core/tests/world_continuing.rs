//! The continuing world (§7, issue 12): its event rules on arbitrary configs, the learning run
//! (no trial end: `begin` once, the traces never reset), the frozen run, determinism, and bad
//! input.

use onlineq_core::continuing::{evaluate, temperature, train, ContinuingRun};
use onlineq_core::learn::{Architecture, Mode, QNet, Rule};
use onlineq_core::rng::Rng;
use onlineq_core::train::TrainConfig;
use onlineq_core::world::continuing::ROOM_STREAM;
use onlineq_core::world::{
    ContinuingConfig, ContinuingWorld, Obstacle, ObstacleConfig, Outcome, Relocation, RoomSequence,
    WorldConfig,
};
use proptest::prelude::*;

fn obstacle_dist(p: [f64; 2], o: &Obstacle) -> f64 {
    onlineq_core::world::geometry::dist_point_obstacle(p, o)
}

fn run(steps: u64) -> ContinuingRun {
    ContinuingRun {
        steps,
        window: 500,
        t_steps: steps / 2,
        continuing: ContinuingConfig::default(),
    }
}

fn small() -> TrainConfig {
    TrainConfig {
        seed: 3,
        ..TrainConfig::default()
    }
}

#[test]
fn learning_never_ends_a_trial_and_counts_add_up() {
    let r = train(&small(), &run(4_200), &mut |_| true, 1000).unwrap();
    assert!(r.completed && r.diverged_at.is_none());
    let log = &r.log;
    assert_eq!(log.len(), 9, "⌈4200 / 500⌉ windows");
    assert_eq!(log.steps[..8], [500; 8]);
    assert_eq!(log.steps[8], 200);
    // One on-line update per step, and the trial begun at step 0 is still open.
    assert_eq!(log.updates.iter().sum::<u64>(), 4_200);
    assert_eq!(r.agent.updates(), 4_200);
    assert!(
        r.agent.in_trial(),
        "the continuing world never ends the trial"
    );
    assert!(r.agent.eligibility().iter().any(|e| *e != 0.0));
    let events: u32 = log
        .goals
        .iter()
        .chain(&log.crashes)
        .chain(&log.timeouts)
        .sum();
    assert!(events > 20, "{events} events in 4,200 steps");
    assert!(
        log.rooms.iter().sum::<u32>() > 10,
        "the robot sees many rooms"
    );
    for (k, t) in log.temperature.iter().enumerate() {
        assert_eq!(*t, temperature(0.05, 0.01, 2_100, 500 * k as u64));
    }
    assert_eq!(log.temperature[8], 0.01);
}

#[test]
fn same_seed_same_bits_other_seed_other_stream() {
    let a = train(&small(), &run(3_000), &mut |_| true, 1000).unwrap();
    let b = train(&small(), &run(3_000), &mut |_| true, 1000).unwrap();
    assert_eq!(a.log, b.log);
    assert_eq!(a.agent.net().params(), b.agent.net().params());
    let other = TrainConfig { seed: 4, ..small() };
    let c = train(&other, &run(3_000), &mut |_| true, 1000).unwrap();
    assert_ne!(a.log, c.log);
    let e1 = evaluate(a.agent.net(), &small().world, &run(2_000), 7, 0.02).unwrap();
    let e2 = evaluate(a.agent.net(), &small().world, &run(2_000), 7, 0.02).unwrap();
    assert_eq!(e1, e2);
    assert!(
        e1.updates.iter().all(|&u| u == 0),
        "a frozen robot does not learn"
    );
}

#[test]
fn progress_can_stop_the_run() {
    let mut calls = Vec::new();
    let r = train(
        &small(),
        &run(5_000),
        &mut |done| {
            calls.push(done);
            done < 2_000
        },
        1_000,
    )
    .unwrap();
    assert!(!r.completed);
    assert_eq!(
        r.log.steps.iter().map(|&s| u64::from(s)).sum::<u64>(),
        2_000
    );
    assert_eq!(calls, vec![1_000, 2_000]);
}

#[test]
fn frozen_run_is_the_continuing_world_stepped_by_the_greedy_net() {
    let world = WorldConfig {
        max_steps: 40,
        ..WorldConfig::v0_1()
    };
    let mut net = QNet::new(Architecture::Separate, world.n_inputs(), 3, 6);
    net.init_uniform(&mut Rng::from_seed(5), 2.0);
    let r = run(3_000);
    let log = evaluate(&net, &world, &r, 11, 0.0).unwrap();
    let mut w = ContinuingWorld::new(world.clone(), r.continuing.clone(), 11).unwrap();
    let (mut obs, mut q) = (vec![0.0; 26], vec![0.0; 6]);
    let mut counts = [0u32; 4];
    let mut payoff = 0.0;
    for _ in 0..3_000 {
        w.observe(&mut obs);
        net.forward(&obs, &mut q);
        let a = onlineq_core::learn::greedy_action(&q);
        let s = w.step(a).unwrap();
        counts[s.event as usize] += 1;
        payoff += s.payoff;
    }
    assert_eq!(log.goals.iter().sum::<u32>(), counts[1]);
    assert_eq!(log.crashes.iter().sum::<u32>(), counts[2]);
    assert_eq!(log.timeouts.iter().sum::<u32>(), counts[3]);
    assert!((log.payoff.iter().sum::<f64>() - payoff).abs() < 1e-9);
    assert!(counts[2] + counts[3] > 0);
}

#[test]
fn bad_input_names_the_field() {
    let mut replay = small();
    replay.learner.mode = Mode::Replay;
    let e = train(&replay, &run(10), &mut |_| true, 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("mode") && e.contains("backward replay"), "{e}");
    let e = train(&small(), &run(0), &mut |_| true, 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("steps"), "{e}");
    let zero_window = ContinuingRun {
        window: 0,
        ..run(10)
    };
    let e = train(&small(), &zero_window, &mut |_| true, 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("window"), "{e}");
    let bad = ContinuingRun {
        continuing: ContinuingConfig {
            goals_per_room: 0,
            ..ContinuingConfig::default()
        },
        ..run(10)
    };
    let e = train(&small(), &bad, &mut |_| true, 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("continuing.goals_per_room"), "{e}");
    let net = QNet::new(Architecture::Separate, 26, 3, 6);
    let e = evaluate(&net, &WorldConfig::v0_1(), &run(10), 0, -1.0).unwrap_err();
    assert!(e.to_string().contains("temperature"));
    let e = evaluate(&net, &WorldConfig::circle_world(), &run(10), 0, f64::NAN).unwrap_err();
    assert!(e.to_string().contains("temperature"));
    let mut q_lambda = small();
    q_lambda.learner.rule = Rule::Qlambda;
    assert!(train(&q_lambda, &run(600), &mut |_| true, 1)
        .unwrap()
        .agent
        .in_trial());
}

fn continuing_world() -> impl Strategy<Value = (WorldConfig, ContinuingConfig)> {
    (
        (
            0.0..0.4f64,
            0.2..0.8f64,
            0.05..1.0f64,
            5u32..80,
            0.0..0.5f64,
        ),
        (
            1u32..4,
            any::<bool>(),
            any::<bool>(),
            any::<bool>(),
            0u32..7,
        ),
    )
        .prop_map(
            |((r, g, mv, max_steps, sc), (goals, same, pays, circles, n))| {
                let obstacles = if circles {
                    ObstacleConfig::circles(n, n, 0.3, 1.2)
                } else {
                    ObstacleConfig::polygons(n, n, 6, 0.3, 1.2)
                };
                (
                    WorldConfig {
                        robot_radius: r,
                        goal_radius: g,
                        move_distance: mv,
                        max_steps,
                        start_clearance: sc,
                        min_start_goal: 1.0,
                        obstacles,
                        ..WorldConfig::v0_1()
                    },
                    ContinuingConfig {
                        goals_per_room: goals,
                        relocation: if same {
                            Relocation::SameRoom
                        } else {
                            Relocation::NewRoom
                        },
                        timeout_payoff: pays,
                    },
                )
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// The event rules, checked after every step of arbitrary actions: payoffs are §5.2's at
    /// the events and 0 otherwise; after a goal the robot carries on from where it stopped with a
    /// new goal (or enters the next room after `goals_per_room` goals); after a crash or a
    /// time-out it is at a free pose (the next room's start, or a new pose in the same room);
    /// the robot's disc never overlaps an obstacle and never leaves the room.
    #[test]
    fn events_follow_the_rules(
        (world, cont) in continuing_world(),
        seed in any::<u64>(),
        actions in prop::collection::vec(prop_oneof![3 => Just(1usize), 1 => 0usize..6], 1..400),
    ) {
        prop_assume!(world.validate().is_ok());
        let Ok(mut w) = ContinuingWorld::new(world.clone(), cont.clone(), seed) else {
            return Ok(());
        };
        let rooms = RoomSequence::with_stream(seed, ROOM_STREAM);
        let mut goals_here = 0;
        for &a in &actions {
            let (before_room, before_goal) = (w.room_index(), w.world().room().goal);
            let Ok(s) = w.step(a) else { return Ok(()) };
            let p = w.world().pose();
            let room = w.world().room();
            let r = world.robot_radius;
            prop_assert!(room.obstacles.iter().all(|o| obstacle_dist(p.position(), o) >= r - 1e-9));
            prop_assert!(p.x >= r - 1e-9 && p.x <= world.room_size - r + 1e-9);
            prop_assert_eq!(w.world().outcome(), Outcome::Running, "never an ended trial");
            prop_assert_eq!(s.new_room, w.room_index() != before_room);
            if s.new_room {
                prop_assert_eq!(w.room_index(), before_room + 1);
                let expect = rooms.room(&world, w.room_index()).unwrap();
                prop_assert_eq!(room, &expect);
                prop_assert_eq!(p, expect.start);
            }
            match s.event {
                Outcome::Running => {
                    prop_assert_eq!(s.payoff, 0.0);
                    prop_assert!(!s.new_room);
                }
                Outcome::Goal => {
                    prop_assert_eq!(s.payoff, world.goal_payoff);
                    goals_here += 1;
                    if !s.new_room {
                        prop_assert!(goals_here < cont.goals_per_room);
                        prop_assert_ne!(room.goal, before_goal, "a new goal");
                        prop_assert_eq!(w.world().steps(), 0);
                        let g = room.goal;
                        let d = ((g[0] - p.x).powi(2) + (g[1] - p.y).powi(2)).sqrt();
                        prop_assert!(d >= world.min_start_goal);
                    }
                }
                Outcome::Crash => {
                    prop_assert!(s.payoff > 0.0 && s.payoff <= world.crash_scale);
                    let s_free = world.robot_radius + world.start_clearance;
                    prop_assert!(room.obstacles.iter().all(|o| obstacle_dist(p.position(), o) > s_free));
                    if !s.new_room {
                        prop_assert_eq!(cont.relocation, Relocation::SameRoom);
                        prop_assert_eq!(room.goal, before_goal);
                    }
                }
                Outcome::Timeout => {
                    prop_assert_eq!(s.payoff > 0.0, cont.timeout_payoff);
                    if !cont.timeout_payoff {
                        prop_assert_eq!(s.payoff, 0.0);
                    }
                }
            }
            if s.new_room {
                goals_here = 0;
            }
        }
        // Saving and resuming continues bit for bit.
        let mut copy = ContinuingWorld::from_state(world, cont, seed, w.state()).unwrap();
        for &a in actions.iter().take(50) {
            let (x, y) = (w.step(a), copy.step(a));
            match (x, y) {
                (Ok(x), Ok(y)) => prop_assert_eq!(x, y),
                (x, y) => prop_assert_eq!(x.is_err(), y.is_err()),
            }
            prop_assert_eq!(w.world().pose(), copy.world().pose());
        }
    }
}

/// `train` is `Agent::begin` once, then `Agent::step(payoff, obs, T(step + 1))` after every
/// action of the continuing world, the temperature of the step about to be selected: the same
/// agent, bit for bit, as that loop written out with the public API (a fast-falling schedule, so
/// a temperature one step off changes the draws).
#[test]
fn learning_is_the_agent_stepped_through_the_continuing_world() {
    let cfg = TrainConfig {
        t_start: 1.0,
        t_end: 0.01,
        ..small()
    };
    let r = ContinuingRun {
        steps: 600,
        window: 100,
        t_steps: 600,
        continuing: ContinuingConfig::default(),
    };
    let got = train(&cfg, &r, &mut |_| true, 1000).unwrap();
    let t = |step: u64| temperature(cfg.t_start, cfg.t_end, r.t_steps, step);
    let mut world =
        ContinuingWorld::new(cfg.world.clone(), r.continuing.clone(), cfg.seed).unwrap();
    let mut agent = onlineq_core::learn::Agent::new(cfg.agent_config(), cfg.seed).unwrap();
    let mut obs = vec![0.0; cfg.world.n_inputs()];
    world.observe(&mut obs);
    let mut action = agent.begin(&obs, t(0), None).unwrap();
    for step in 0..r.steps {
        let s = world.step(action).unwrap();
        world.observe(&mut obs);
        action = agent.step(s.payoff, &obs, t(step + 1), None).unwrap();
    }
    assert_eq!(got.agent, agent);
}
