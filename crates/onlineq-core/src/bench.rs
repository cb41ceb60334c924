//! Timed workloads for `onlineq bench` (issues 5 and 13): each runs a fixed amount of work
//! entirely in Rust and returns the elapsed nanoseconds, so the Python/Rust boundary is crossed
//! once per measurement. Criterion benchmarks (`benches/`) measure the same kernels in isolation;
//! `examples/profile.rs` runs them under callgrind.

use std::time::Instant;

use crate::error::{Error, Result};
use crate::learn::{Agent, AgentConfig};
use crate::rng::Rng;
use crate::train::{train, TrainConfig};
use crate::world::{Outcome, RoomSequence, World, WorldConfig, N_ACTIONS};

/// Pre-generated rooms so that room generation is not timed.
fn rooms(cfg: &WorldConfig, seed: u64, n: u64) -> Result<Vec<crate::world::Room>> {
    let seq = RoomSequence::new(seed);
    (0..n).map(|k| seq.room(cfg, k)).collect()
}

/// `steps` world steps with sensing and coding (uniform random actions), in ns; returns
/// `(elapsed_ns, steps)`. A trial that ends is restarted in the next pre-generated room.
pub fn world_steps(cfg: &WorldConfig, steps: u64, seed: u64) -> Result<(u64, u64)> {
    let rooms = rooms(cfg, seed, 64)?;
    let mut world = World::new(cfg.clone(), rooms[0].clone())?;
    let mut rng = Rng::stream(seed, "bench-actions");
    let mut obs = vec![0.0; cfg.n_inputs()];
    let mut k = 0;
    let t0 = Instant::now();
    for _ in 0..steps {
        let a = (rng.next_u64() % N_ACTIONS as u64) as usize;
        let r = world.step(a)?;
        world.observe(&mut obs);
        if r.outcome != Outcome::Running {
            k = (k + 1) % rooms.len();
            world.reset(rooms[k].clone());
        }
    }
    let ns = t0.elapsed().as_nanos() as u64;
    std::hint::black_box(&obs);
    Ok((ns, steps))
}

/// `steps` learner transitions (`step`, with `end` every `trial_len` steps) on random inputs, in
/// ns; returns `(elapsed_ns, updates applied)`.
pub fn learner_steps(
    cfg: &AgentConfig,
    steps: u64,
    trial_len: u64,
    seed: u64,
) -> Result<(u64, u64)> {
    let mut agent = Agent::new(cfg.clone(), seed)?;
    let mut rng = Rng::stream(seed, "bench-inputs");
    let n_obs = 64;
    let inputs: Vec<Vec<f64>> = (0..n_obs)
        .map(|_| (0..cfg.n_inputs).map(|_| rng.uniform()).collect())
        .collect();
    let trial_len = trial_len.max(1);
    let t0 = Instant::now();
    agent.begin(&inputs[0], 0.05, None)?;
    for s in 1..=steps {
        let x = &inputs[(s % n_obs as u64) as usize];
        if s % trial_len == 0 {
            agent.end(0.9, None)?;
            agent.begin(x, 0.05, None)?;
        } else {
            agent.step(0.0, x, 0.05, None)?;
        }
    }
    agent.end(0.5, None)?;
    let ns = t0.elapsed().as_nanos() as u64;
    Ok((ns, agent.updates()))
}

/// The training run of the profiling and timing workloads (`examples/profile.rs`,
/// `examples/timing.rs`, `benches/train.rs`): `rule` and `mode` with η = 2, λ = 0.25 (a
/// successful MCQ-L robot's), the paper's world, `trials` trials over which T falls to its end
/// value in the first half, run seed 1.
pub fn workload_config(
    rule: crate::learn::Rule,
    mode: crate::learn::Mode,
    trials: u64,
) -> TrainConfig {
    TrainConfig {
        learner: crate::learn::AgentConfig {
            rule,
            mode,
            eta: 2.0,
            lam: 0.25,
            ..Default::default()
        },
        trials,
        t_trials: trials / 2,
        seed: 1,
        ..TrainConfig::default()
    }
}

/// A training run timed as a whole and split into its world part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrainTiming {
    /// Wall time of [`train`] (world, learner, room generation and the per-trial log), ns.
    pub train_ns: u64,
    /// Wall time of the world's part of the same run, replayed alone: a new room per trial
    /// (generated, as in training), [`World::reset`], then the run's actions with
    /// [`World::step`] and [`World::observe`] exactly where training calls them, ns.
    pub world_ns: u64,
    /// Trials run.
    pub trials: u64,
    /// Actions taken (world steps).
    pub steps: u64,
    /// Weight updates applied.
    pub updates: u64,
}

/// The actions of the first `trials` trials of the training run `cfg`, recorded by the same calls
/// as [`train`]'s trial loop ([`run_trial`](crate::train::run_trial)), without timing: all
/// actions, trial after trial, and each trial's length.
pub fn record_actions(cfg: &TrainConfig, trials: u64) -> Result<(Vec<u8>, Vec<u32>)> {
    let mut agent = Agent::new(cfg.agent_config(), cfg.seed)?;
    let mut rooms = RoomSequence::new(cfg.seed);
    let mut world = World::new(cfg.world.clone(), rooms.next(&cfg.world)?)?;
    let mut obs = vec![0.0; cfg.world.n_inputs()];
    let (mut actions, mut lengths) = (Vec::new(), Vec::new());
    for trial in 0..trials {
        if trial > 0 {
            world.reset(rooms.next(&cfg.world)?);
        }
        let t = cfg.policy(trial);
        world.observe(&mut obs);
        let mut a = agent.begin(&obs, t, None)?;
        loop {
            actions.push(a as u8);
            let r = world.step(a)?;
            if r.outcome != Outcome::Running {
                if cfg.bootstrap_timeout && r.outcome == Outcome::Timeout {
                    world.observe(&mut obs);
                    agent.end(r.payoff, Some((&obs, t)))?;
                } else {
                    agent.end(r.payoff, None)?;
                }
                break;
            }
            world.observe(&mut obs);
            a = agent.step(0.0, &obs, t, None)?;
        }
        lengths.push(world.steps());
    }
    Ok((actions, lengths))
}

/// Replays the world part of `trials` trials of the run `cfg` with the recorded `actions`
/// (see [`TrainTiming::world_ns`]); returns `(elapsed_ns, steps)`. Errors unless the trials
/// end exactly where the recorded ones did (every action used, none left).
pub fn replay_world(cfg: &TrainConfig, trials: u64, actions: &[u8]) -> Result<(u64, u64)> {
    let w = &cfg.world;
    let mut obs = vec![0.0; w.n_inputs()];
    let t0 = Instant::now();
    let mut rooms = RoomSequence::new(cfg.seed);
    let mut world = World::new(w.clone(), rooms.next(w)?)?;
    let mut next = actions.iter();
    for trial in 0..trials {
        if trial > 0 {
            world.reset(rooms.next(w)?);
        }
        world.observe(&mut obs);
        loop {
            let Some(&a) = next.next() else {
                return Err(Error::State("replay_world: ran out of actions".into()));
            };
            let r = world.step(usize::from(a))?;
            if r.outcome != Outcome::Running {
                if cfg.bootstrap_timeout && r.outcome == Outcome::Timeout {
                    world.observe(&mut obs);
                }
                break;
            }
            world.observe(&mut obs);
        }
        std::hint::black_box(&obs);
    }
    let ns = t0.elapsed().as_nanos() as u64;
    if next.len() != 0 {
        return Err(Error::State(format!(
            "replay_world: {} actions left after {trials} trials",
            next.len()
        )));
    }
    Ok((ns, actions.len() as u64))
}

/// Times [`train`] on `cfg`, then replays its world part alone ([`TrainTiming`]). Errors if the
/// recorded trials do not have the lengths `train` logged (the replay would not be the same
/// work).
pub fn train_steps(cfg: &TrainConfig) -> Result<TrainTiming> {
    let t0 = Instant::now();
    let r = train(cfg, &mut |_, _| true, u64::MAX)?;
    let train_ns = t0.elapsed().as_nanos() as u64;
    let trials = r.log.len() as u64;
    let steps: u64 = r.log.steps.iter().map(|&s| u64::from(s)).sum();
    let (actions, lengths) = record_actions(cfg, trials)?;
    if lengths != r.log.steps {
        return Err(Error::State(
            "train_steps: the recorded trials differ from train's".into(),
        ));
    }
    let (world_ns, _) = replay_world(cfg, trials, &actions)?;
    Ok(TrainTiming {
        train_ns,
        world_ns,
        trials,
        steps,
        updates: r.agent.updates(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::{Mode, Rule};

    fn small(rule: Rule, mode: Mode, bootstrap_timeout: bool) -> TrainConfig {
        let mut cfg = TrainConfig {
            learner: crate::learn::AgentConfig {
                rule,
                mode,
                eta: 2.0,
                lam: 0.25,
                ..Default::default()
            },
            trials: 40,
            t_trials: 20,
            seed: 4,
            bootstrap_timeout,
            ..TrainConfig::default()
        };
        cfg.world.max_steps = 30;
        cfg
    }

    #[test]
    fn recorded_trials_are_the_trials_train_runs() {
        for rule in [Rule::Standard, Rule::Mcql, Rule::Qlambda] {
            for mode in [Mode::Online, Mode::Replay] {
                let cfg = small(rule, mode, rule == Rule::Mcql);
                let log = train(&cfg, &mut |_, _| true, 10).unwrap().log;
                let (actions, lengths) = record_actions(&cfg, cfg.trials).unwrap();
                assert_eq!(lengths, log.steps, "{rule:?} {mode:?}");
                assert_eq!(actions.len() as u32, lengths.iter().sum::<u32>());
                let t = train_steps(&cfg).unwrap();
                assert_eq!((t.trials, t.steps), (40, actions.len() as u64));
                // The replay is that world work: its trials end where the recorded ones did, so
                // one action fewer runs out and one more is left over.
                let cut = &actions[..actions.len() - 1];
                assert!(replay_world(&cfg, cfg.trials, cut).is_err());
                let mut more = actions.clone();
                more.push(1);
                assert!(replay_world(&cfg, cfg.trials, &more).is_err());
                assert!(replay_world(&cfg, cfg.trials, &actions).is_ok());
            }
        }
    }
}
