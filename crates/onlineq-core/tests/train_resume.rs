//! `train_from` (issue 14): a run stopped at a trial boundary and continued from its agent gives
//! the trials and the agent of the uninterrupted run, bit for bit, for on-line and replay
//! learners under Boltzmann and ε-greedy exploration; and it refuses an agent of another config
//! or trials outside the run.

use onlineq_core::learn::{Agent, AgentConfig, Mode, Rule};
use onlineq_core::train::{train, train_from, Exploration, TrainConfig, TrialLog};
use onlineq_core::world::WorldConfig;

fn small(trials: u64, rule: Rule, mode: Mode, exploration: Exploration) -> TrainConfig {
    TrainConfig {
        trials,
        t_trials: trials / 2,
        epsilon_trials: trials / 2,
        seed: 11,
        learner: AgentConfig {
            rule,
            mode,
            ..AgentConfig::default()
        },
        exploration,
        world: WorldConfig {
            max_steps: 40,
            ..WorldConfig::default()
        },
        ..TrainConfig::default()
    }
}

/// An agent restored as `onlineq.Agent.load` does: a new learner of the same config and another
/// seed, given only the saved weights, exploration stream and update count.
fn restored(a: &Agent) -> Agent {
    let mut b = Agent::new(a.config().clone(), 999).unwrap();
    b.set_params(a.net().params()).unwrap();
    b.set_exploration_rng(a.exploration_rng().clone());
    b.set_updates(a.updates());
    b
}

fn concat(a: &TrialLog, b: &TrialLog) -> TrialLog {
    let mut out = a.clone();
    out.payoff.extend_from_slice(&b.payoff);
    out.outcome.extend_from_slice(&b.outcome);
    out.steps.extend_from_slice(&b.steps);
    out.updates.extend_from_slice(&b.updates);
    out.temperature.extend_from_slice(&b.temperature);
    out
}

#[test]
fn a_continued_run_is_the_uninterrupted_run() {
    for (rule, mode) in [
        (Rule::Mcql, Mode::Online),
        (Rule::Qlambda, Mode::Online),
        (Rule::Mcql, Mode::Replay),
        (Rule::Expected, Mode::Replay),
    ] {
        for exploration in [Exploration::Boltzmann, Exploration::Epsilon] {
            let cfg = small(300, rule, mode, exploration);
            let full = train(&cfg, &mut |_, _| true, 1000).unwrap();
            // stopped by its callback after trial 120, then continued from a restored agent
            let mut n = 0;
            let head = train(
                &cfg,
                &mut |_, _| {
                    n += 1;
                    n < 3
                },
                40,
            )
            .unwrap();
            assert_eq!(head.log.len(), 120);
            assert!(!head.completed);
            let tail = train_from(
                &cfg,
                restored(&head.agent),
                120..300,
                &mut |_, _| true,
                1000,
            )
            .unwrap();
            assert!(tail.completed, "{rule:?} {mode:?} {exploration:?}");
            assert_eq!(tail.log.len(), 180);
            let what = format!("{rule:?} {mode:?} {exploration:?}");
            assert_eq!(concat(&head.log, &tail.log), full.log, "{what}");
            assert_eq!(
                tail.agent.net().params(),
                full.agent.net().params(),
                "{what}"
            );
            assert_eq!(tail.agent.updates(), full.agent.updates(), "{what}");
            assert_eq!(
                tail.agent.exploration_rng(),
                full.agent.exploration_rng(),
                "{what}"
            );
        }
    }
}

#[test]
fn a_run_in_chunks_is_the_run_and_its_batches_end_at_multiples_of_every() {
    let cfg = small(250, Rule::Mcql, Mode::Online, Exploration::Boltzmann);
    let full = train(&cfg, &mut |_, _| true, 1000).unwrap();
    let mut agent = Agent::new(cfg.agent_config(), cfg.seed).unwrap();
    let mut log = TrialLog::default();
    let mut ends = Vec::new();
    for (start, end) in [(0, 70), (70, 140), (140, 250)] {
        let mut on_batch = |_: &TrialLog, new: std::ops::Range<usize>| {
            ends.push(start + new.end as u64);
            true
        };
        let r = train_from(&cfg, agent, start..end, &mut on_batch, 50).unwrap();
        assert!(r.completed);
        log = concat(&log, &r.log);
        agent = r.agent;
    }
    assert_eq!(log, full.log);
    assert_eq!(agent.net().params(), full.agent.net().params());
    // every 50 trials from trial 0, and at the end of each chunk
    assert_eq!(ends, [50, 70, 100, 140, 150, 200, 250]);
}

#[test]
fn train_from_refuses_another_learner_and_trials_outside_the_run() {
    let cfg = small(100, Rule::Mcql, Mode::Online, Exploration::Boltzmann);
    let other = small(100, Rule::Standard, Mode::Online, Exploration::Boltzmann);
    let agent = || Agent::new(cfg.agent_config(), 0).unwrap();
    let foreign = Agent::new(other.agent_config(), 0).unwrap();
    let e = train_from(&cfg, foreign, 0..10, &mut |_, _| true, 10).unwrap_err();
    assert!(e.to_string().contains("agent"), "{e}");
    #[allow(clippy::reversed_empty_ranges)] // a reversed range is one of the inputs refused
    let bads = [0..101, 10..10, 50..20];
    for bad in bads {
        let e = train_from(&cfg, agent(), bad.clone(), &mut |_, _| true, 10).unwrap_err();
        assert!(e.to_string().contains("trials"), "{bad:?}: {e}");
    }
    // the last trial alone is a valid continuation
    let r = train_from(&cfg, agent(), 99..100, &mut |_, _| true, 10).unwrap();
    assert_eq!(r.log.len(), 1);
}
