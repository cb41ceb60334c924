//! The step-level agent: argument and state validation (an error changes nothing), update
//! counting, trial restarts, seeding, exploration draws and the replay buffer's reuse.

use onlineq_core::learn::{Agent, AgentConfig, Mode, Rule};
use onlineq_core::rng::Rng;
use onlineq_core::Error;

const RULES: [Rule; 3] = [Rule::Standard, Rule::Mcql, Rule::Qlambda];
const MODES: [Mode; 2] = [Mode::Online, Mode::Replay];

fn obs(rng: &mut Rng) -> Vec<f64> {
    (0..26).map(|_| rng.uniform()).collect()
}

fn agent(rule: Rule, mode: Mode, seed: u64) -> Agent {
    Agent::new(
        AgentConfig {
            rule,
            mode,
            ..AgentConfig::default()
        },
        seed,
    )
    .unwrap()
}

fn field_of(e: &Error) -> &str {
    match e {
        Error::Argument { field, .. } | Error::Config { field, .. } => field,
        other => panic!("expected an argument error, got {other:?}"),
    }
}

#[test]
fn bad_arguments_name_the_field_and_change_nothing() {
    let mut rng = Rng::from_seed(1);
    for rule in RULES {
        for mode in MODES {
            let mut ag = agent(rule, mode, 3);
            ag.begin(&obs(&mut rng), 0.05, None).unwrap();
            for _ in 0..5 {
                ag.step(0.0, &obs(&mut rng), 0.05, None).unwrap();
            }
            let before = ag.clone();
            let good = obs(&mut rng);
            let short = vec![0.5; 25];
            let mut nan = good.clone();
            nan[7] = f64::NAN;
            let mut inf = good.clone();
            inf[3] = f64::INFINITY;

            let e = ag.step(0.0, &short, 0.05, None).unwrap_err();
            assert_eq!(field_of(&e), "obs");
            assert!(
                e.to_string().contains("must have length n_inputs = 26"),
                "{e}"
            );
            assert_eq!(
                field_of(&ag.step(0.0, &nan, 0.05, None).unwrap_err()),
                "obs[7]"
            );
            assert_eq!(
                field_of(&ag.step(0.0, &inf, 0.05, None).unwrap_err()),
                "obs[3]"
            );
            let e = ag.step(0.0, &good, 0.05, Some(6)).unwrap_err();
            assert_eq!(field_of(&e), "action");
            assert!(e.to_string().contains("0..6"), "{e}");
            for t in [-0.1, f64::NAN] {
                let e = ag.step(0.0, &good, t, None).unwrap_err();
                assert_eq!(field_of(&e), "temperature");
            }
            for r in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                assert_eq!(
                    field_of(&ag.step(r, &good, 0.05, None).unwrap_err()),
                    "reward"
                );
                assert_eq!(field_of(&ag.end(r, None).unwrap_err()), "reward");
            }
            let e = ag.end(0.5, Some((&short, 0.05.into()))).unwrap_err();
            assert_eq!(field_of(&e), "bootstrap.obs");
            let e = ag.end(0.5, Some((&nan, 0.05.into()))).unwrap_err();
            assert_eq!(field_of(&e), "bootstrap.obs[7]");
            let e = ag.end(0.5, Some((&good, (-1.0).into()))).unwrap_err();
            assert_eq!(field_of(&e), "bootstrap.temperature");
            assert_eq!(field_of(&ag.begin(&nan, 0.05, None).unwrap_err()), "obs[7]");
            assert_eq!(
                field_of(&ag.begin(&good, 0.05, Some(9)).unwrap_err()),
                "action"
            );
            let mut out = [0.0; 5];
            assert_eq!(field_of(&ag.q_values(&good, &mut out).unwrap_err()), "out");
            assert!(ag.set_params(&[0.0; 3]).is_err());

            // Weights, traces, replay buffer, counters, rng: all exactly as before.
            assert_eq!(ag, before, "{rule} {mode}");
            assert!(ag.in_trial());
            // ... and the trial goes on normally afterwards.
            ag.step(0.0, &good, 0.05, None).unwrap();
            ag.end(0.5, None).unwrap();
        }
    }
}

#[test]
fn step_and_end_outside_a_trial_are_state_errors() {
    let mut rng = Rng::from_seed(2);
    for mode in MODES {
        let mut ag = agent(Rule::Mcql, mode, 1);
        let before = ag.clone();
        let x = obs(&mut rng);
        assert!(
            matches!(ag.step(0.0, &x, 0.05, None), Err(Error::State(m)) if m.contains("step called before begin"))
        );
        assert!(
            matches!(ag.end(0.0, None), Err(Error::State(m)) if m.contains("end called before begin"))
        );
        assert_eq!(ag, before);
        ag.begin(&x, 0.05, None).unwrap();
        ag.end(1.0, None).unwrap();
        assert!(!ag.in_trial());
        let after = ag.clone();
        assert!(matches!(ag.step(0.0, &x, 0.05, None), Err(Error::State(_))));
        assert!(matches!(ag.end(0.0, None), Err(Error::State(_))));
        assert_eq!(ag, after);
    }
}

#[test]
fn updates_count_online_steps_and_replayed_pairs() {
    let mut rng = Rng::from_seed(3);
    for rule in RULES {
        for mode in MODES {
            let mut ag = agent(rule, mode, 5);
            let mut expect = 0;
            for len in [1usize, 4, 9] {
                ag.begin(&obs(&mut rng), 0.05, None).unwrap();
                for _ in 1..len {
                    ag.step(0.0, &obs(&mut rng), 0.05, None).unwrap();
                }
                ag.end(0.7, None).unwrap();
                // On-line: (len − 1) step updates + the final one; replay: len pairs.
                expect += len as u64;
                assert_eq!(ag.updates(), expect, "{rule} {mode} len={len}");
            }
        }
    }
}

#[test]
fn same_seed_same_bits_and_weights_come_from_the_weights_stream() {
    let mut a = agent(Rule::Qlambda, Mode::Online, 42);
    let mut b = agent(Rule::Qlambda, Mode::Online, 42);
    assert_eq!(a, b);
    let mut w = Rng::stream(42, "weights");
    for &p in a.net().params() {
        assert_eq!(p, w.range(-0.1, 0.1));
    }
    assert_eq!(a.exploration_rng(), &Rng::stream(42, "exploration"));
    let mut rng = Rng::from_seed(4);
    let xs: Vec<Vec<f64>> = (0..30).map(|_| obs(&mut rng)).collect();
    for ag in [&mut a, &mut b] {
        ag.begin(&xs[0], 0.05, None).unwrap();
        for x in &xs[1..] {
            ag.step(0.0, x, 0.05, None).unwrap();
        }
        ag.end(1.0, None).unwrap();
    }
    assert_eq!(a, b);
    assert_ne!(a, agent(Rule::Qlambda, Mode::Online, 43));
}

#[test]
fn exploration_draws_once_per_selection_and_never_when_forced_or_greedy() {
    let mut rng = Rng::from_seed(5);
    let mut ag = agent(Rule::Mcql, Mode::Online, 6);
    let x = obs(&mut rng);
    let r0 = ag.exploration_rng().clone();
    ag.begin(&x, 0.05, Some(2)).unwrap();
    ag.step(0.0, &x, 0.0, None).unwrap();
    assert_eq!(
        ag.exploration_rng(),
        &r0,
        "forced and T = 0 selections draw nothing"
    );
    ag.step(0.0, &x, 0.05, None).unwrap();
    let mut shadow = r0.clone();
    shadow.uniform();
    assert_eq!(
        ag.exploration_rng(),
        &shadow,
        "one draw per Boltzmann selection"
    );
    // MCQ-L's bootstrapped end draws a' (one more draw); the others do not draw.
    ag.end(0.5, Some((&x, 0.05.into()))).unwrap();
    shadow.uniform();
    assert_eq!(ag.exploration_rng(), &shadow);
    let mut q = agent(Rule::Qlambda, Mode::Online, 6);
    q.begin(&x, 0.0, None).unwrap();
    q.end(0.5, Some((&x, 0.05.into()))).unwrap();
    assert_eq!(q.exploration_rng(), &r0);
    // Save/restore of the stream.
    ag.set_exploration_rng(r0.clone());
    assert_eq!(ag.exploration_rng(), &r0);
}

#[test]
fn begin_during_a_trial_starts_afresh() {
    let mut rng = Rng::from_seed(6);
    for mode in MODES {
        let mut ag = agent(Rule::Mcql, mode, 8);
        let x0 = obs(&mut rng);
        let x1 = obs(&mut rng);
        let mut fresh = ag.clone();
        ag.begin(&obs(&mut rng), 0.0, Some(1)).unwrap();
        ag.step(0.0, &obs(&mut rng), 0.0, Some(2)).unwrap();
        // The abandoned trial's update (on-line) stays; replay never learnt it.
        fresh.set_params(ag.net().params()).unwrap();
        let n0 = ag.updates();
        ag.begin(&x0, 0.0, Some(3)).unwrap();
        fresh.begin(&x0, 0.0, Some(3)).unwrap();
        assert_eq!(
            ag.eligibility(),
            fresh.eligibility(),
            "{mode}: traces reset"
        );
        ag.step(0.1, &x1, 0.0, Some(0)).unwrap();
        fresh.step(0.1, &x1, 0.0, Some(0)).unwrap();
        ag.end(0.9, None).unwrap();
        fresh.end(0.9, None).unwrap();
        assert_eq!(ag.net().params(), fresh.net().params(), "{mode}");
        assert_eq!(ag.updates() - n0, fresh.updates(), "{mode}");
        if mode == Mode::Replay {
            assert_eq!(
                ag.updates(),
                2,
                "only the new trial's two pairs are replayed"
            );
        }
    }
}

#[test]
fn replay_buffer_holds_exactly_the_current_trial() {
    let mut rng = Rng::from_seed(7);
    let mut ag = agent(Rule::Standard, Mode::Replay, 9);
    for len in [50usize, 3, 300, 10] {
        ag.begin(&obs(&mut rng), 0.05, None).unwrap();
        for t in 1..len {
            ag.step(0.0, &obs(&mut rng), 0.05, None).unwrap();
            assert_eq!(ag.stored_pairs(), t + 1);
        }
        ag.end(0.4, None).unwrap();
    }
    assert_eq!(ag.updates(), 50 + 3 + 300 + 10);
}

#[test]
fn policies_are_checked_before_anything_changes() {
    use onlineq_core::learn::Policy;
    let mut rng = Rng::from_seed(8);
    for rule in [Rule::Standard, Rule::Mcql, Rule::Qlambda, Rule::Expected] {
        for mode in MODES {
            let mut ag = agent(rule, mode, 4);
            ag.begin(&obs(&mut rng), Policy::EpsilonGreedy(0.2), None)
                .unwrap();
            ag.step(0.0, &obs(&mut rng), 0.05, None).unwrap();
            let before = ag.clone();
            let x = obs(&mut rng);
            for bad in [-0.1, 1.5, f64::NAN] {
                let e = ag
                    .step(0.0, &x, Policy::EpsilonGreedy(bad), None)
                    .unwrap_err();
                assert_eq!(field_of(&e), "epsilon");
                assert!(e.to_string().contains("[0, 1]"), "{e}");
                let e = ag
                    .begin(&x, Policy::EpsilonGreedy(bad), Some(1))
                    .unwrap_err();
                assert_eq!(field_of(&e), "epsilon");
                let e = ag
                    .end(0.5, Some((&x, Policy::EpsilonGreedy(bad))))
                    .unwrap_err();
                assert_eq!(field_of(&e), "bootstrap.epsilon");
            }
            // neither temperature nor epsilon: only with a forced action, never for expected
            let e = ag.step(0.0, &x, Policy::Unknown, None).unwrap_err();
            assert_eq!(field_of(&e), "temperature, epsilon");
            let forced = ag.clone().step(0.0, &x, Policy::Unknown, Some(2));
            assert_eq!(forced.is_err(), rule == Rule::Expected, "{rule}");
            if let Err(e) = forced {
                assert!(e.to_string().contains("expected"), "{e}");
            }
            let boot = ag.clone().end(0.5, Some((&x, Policy::Unknown)));
            let needs_policy = matches!(rule, Rule::Mcql | Rule::Expected);
            assert_eq!(boot.is_err(), needs_policy, "{rule} bootstrap");
            assert_eq!(ag, before, "{rule} {mode}: unchanged");
        }
    }
}

#[test]
fn epsilon_greedy_draws_once_per_selection_and_expected_never_draws_to_bootstrap() {
    use onlineq_core::learn::{select_epsilon_greedy, Policy};
    let mut rng = Rng::from_seed(9);
    let mut ag = agent(Rule::Expected, Mode::Online, 6);
    let r0 = ag.exploration_rng().clone();
    let mut shadow = r0.clone();
    let x = obs(&mut rng);
    ag.begin(&x, Policy::EpsilonGreedy(0.0), None).unwrap();
    ag.step(0.0, &x, Policy::EpsilonGreedy(0.5), Some(3))
        .unwrap();
    assert_eq!(ag.exploration_rng(), &r0, "ε = 0 and forced draw nothing");
    let mut q = [0.0; 6];
    let mut drawn = Vec::new();
    for _ in 0..50 {
        let x = obs(&mut rng);
        ag.q_values(&x, &mut q).unwrap();
        let want = select_epsilon_greedy(&q, 0.5, &mut shadow);
        drawn.push(ag.step(0.0, &x, Policy::EpsilonGreedy(0.5), None).unwrap());
        assert_eq!(drawn.last(), Some(&want));
        assert_eq!(
            ag.exploration_rng(),
            &shadow,
            "one draw per ε-greedy selection"
        );
    }
    assert!(drawn.iter().any(|&a| a != drawn[0]), "exploration happened");
    // Expected SARSA bootstraps with the expectation: no draw.
    ag.end(0.5, Some((&x, Policy::EpsilonGreedy(0.5)))).unwrap();
    assert_eq!(ag.exploration_rng(), &shadow);
    // MCQ-L draws a' (one draw) under ε-greedy too.
    let mut m = agent(Rule::Mcql, Mode::Online, 6);
    m.begin(&x, 0.0, None).unwrap();
    let mut s = m.exploration_rng().clone();
    m.end(0.5, Some((&x, Policy::EpsilonGreedy(0.5)))).unwrap();
    s.uniform();
    assert_eq!(m.exploration_rng(), &s);
}
