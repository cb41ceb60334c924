//! Timed workloads for `onlineq bench` (issue 5): each runs a fixed amount of work entirely in
//! Rust and returns the elapsed nanoseconds, so the Python/Rust boundary is crossed once per
//! measurement. Criterion benchmarks (`benches/`) measure the same kernels in isolation.

use std::time::Instant;

use crate::error::Result;
use crate::learn::{Agent, AgentConfig};
use crate::rng::Rng;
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
