//! `train`'s callback (issue 17): the batches cover the log exactly once and in order, a `false`
//! answer stops the run where it is (a bit-identical prefix of the full run, `completed ==
//! false`), and the policies of `evaluate` and `trajectory` (Boltzmann or ε-greedy).

use std::ops::Range;

use onlineq_core::learn::Policy;
use onlineq_core::train::{evaluate, train, trajectory, TrainConfig, TrialLog};
use onlineq_core::world::{RoomSequence, World, WorldConfig, N_ACTIONS};
use onlineq_core::Error;

fn small(trials: u64) -> TrainConfig {
    let world = WorldConfig {
        max_steps: 30,
        ..WorldConfig::default()
    };
    TrainConfig {
        trials,
        t_trials: trials / 2,
        seed: 5,
        world,
        ..TrainConfig::default()
    }
}

/// The ranges `train` hands its callback, and the payoffs it saw in them.
fn batches(
    cfg: &TrainConfig,
    every: u64,
    stop_after: usize,
) -> (Vec<Range<usize>>, Vec<f64>, bool) {
    let mut seen = Vec::new();
    let mut payoff = Vec::new();
    let r = train(
        cfg,
        &mut |log: &TrialLog, new: Range<usize>| {
            payoff.extend_from_slice(&log.payoff[new.clone()]);
            seen.push(new);
            seen.len() < stop_after
        },
        every,
    )
    .unwrap();
    assert_eq!(payoff, r.log.payoff, "the batches are the log, once each");
    (seen, payoff, r.completed)
}

#[test]
fn batches_cover_the_log_once_in_order_with_the_remainder_last() {
    let (seen, _, completed) = batches(&small(30), 7, usize::MAX);
    assert_eq!(seen, vec![0..7, 7..14, 14..21, 21..28, 28..30]);
    assert!(completed);
    let (seen, _, _) = batches(&small(30), 10, usize::MAX);
    assert_eq!(
        seen,
        vec![0..10, 10..20, 20..30],
        "no empty call at the end"
    );
    let (seen, _, _) = batches(&small(3), 0, usize::MAX);
    assert_eq!(seen, vec![0..1, 1..2, 2..3], "every = 0 counts as 1");
}

#[test]
fn false_stops_after_exactly_that_batch_with_a_prefix_of_the_full_run() {
    let full = train(&small(40), &mut |_, _| true, 40).unwrap();
    let (seen, payoff, completed) = batches(&small(40), 6, 3);
    assert_eq!(seen, vec![0..6, 6..12, 12..18]);
    assert!(!completed);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&payoff), bits(&full.log.payoff[..18]));
    // stopping at the last batch stops nothing: the run is complete
    let (seen, _, completed) = batches(&small(12), 6, 2);
    assert_eq!(seen.len(), 2);
    assert!(completed);
}

#[test]
fn evaluation_policies_boltzmann_and_epsilon_greedy() {
    let r = train(&small(200), &mut |_, _| true, 1000).unwrap();
    let net = r.agent.net();
    let w = &small(1).world;
    let greedy = evaluate(net, w, 40, 3, 0.0).unwrap();
    let eps0 = evaluate(net, w, 40, 3, Policy::EpsilonGreedy(0.0)).unwrap();
    assert_eq!(greedy, eps0, "epsilon 0 is greedy, as T = 0");
    let eps = evaluate(net, w, 40, 3, Policy::EpsilonGreedy(1.0)).unwrap();
    assert_ne!(eps.steps, greedy.steps, "epsilon 1 acts at random");
    assert_eq!(
        eps,
        evaluate(net, w, 40, 3, Policy::EpsilonGreedy(1.0)).unwrap()
    );
    for (p, field) in [
        (Policy::EpsilonGreedy(1.5), "epsilon"),
        (Policy::Boltzmann(-1.0), "temperature"),
        (Policy::Boltzmann(f64::INFINITY), "temperature"),
        (Policy::Unknown, "temperature, epsilon"),
    ] {
        let e = evaluate(net, w, 3, 0, p).unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
        let e = trajectory(net, w, 0, 0, p).unwrap_err().to_string();
        assert!(e.contains(field), "{e}");
    }
    let (_, poses, tr) = trajectory(net, w, 3, 0, Policy::EpsilonGreedy(0.0)).unwrap();
    let (_, poses_t0, tr_t0) = trajectory(net, w, 3, 0, 0.0).unwrap();
    assert_eq!((poses, tr), (poses_t0, tr_t0));
}

#[test]
fn a_bad_action_names_the_action_range() {
    let cfg = WorldConfig::default();
    let room = RoomSequence::new(0).next(&cfg).unwrap();
    let mut world = World::new(cfg, room).unwrap();
    let e = world.step(N_ACTIONS).unwrap_err();
    assert!(matches!(e, Error::Argument { .. }));
    assert!(e.to_string().contains(&format!("0..{N_ACTIONS}")), "{e}");
}
