//! Fixed workloads for profiling (callgrind counts instructions, which are stable on a noisy
//! machine): `cargo build --release --example profile`, then
//!
//! - `valgrind --tool=callgrind --toggle-collect='*run_train*' target/release/examples/profile
//!   [rule] [mode] [trials]`: a training run (on-line MCQ-L by default, η = 2, λ = 0.25, the
//!   paper's world; room generation included, one room per trial);
//! - `... --toggle-collect='*run_replay*' ... profile replay [rule] [mode] [trials]`: the world
//!   part of that same run alone (`bench::replay_world`: its rooms, generated, and its actions;
//!   the recording is not counted);
//! - `... --toggle-collect='*run_world*' ... profile world [steps] [p_straight]`: the criterion
//!   workload `world/step+observe` (64 pre-generated rooms, cloned in when a trial ends;
//!   "straight + move" with probability `p_straight`, default 0.8, else a uniform action).
//!
//! Prints the work done (updates, steps, trials) so that instructions per step can be computed.

use onlineq_core::bench::{record_actions, replay_world, workload_config};
use onlineq_core::learn::{Mode, Rule};
use onlineq_core::rng::Rng;
use onlineq_core::train::{train, TrainConfig};
use onlineq_core::world::{Outcome, Room, RoomSequence, World, WorldConfig};

fn train_config(args: &[String]) -> TrainConfig {
    let rule: Rule = args
        .first()
        .map_or("mcql", String::as_str)
        .parse()
        .expect("rule");
    let mode: Mode = args
        .get(1)
        .map_or("online", String::as_str)
        .parse()
        .expect("mode");
    let trials: u64 = args.get(2).map_or(Ok(300), |s| s.parse()).expect("trials");
    workload_config(rule, mode, trials)
}

#[inline(never)]
fn run_train(cfg: &TrainConfig) -> (u64, u64, u64) {
    let r = train(cfg, &mut |_, _| true, 1000).expect("valid config");
    let steps = r.log.steps.iter().map(|&s| u64::from(s)).sum();
    (r.agent.updates(), steps, r.log.len() as u64)
}

#[inline(never)]
fn run_replay(cfg: &TrainConfig, actions: &[u8]) -> u64 {
    replay_world(cfg, cfg.trials, actions).expect("replay").1
}

#[inline(never)]
fn run_world(world: &mut World, rooms: &[Room], steps: u64, p_straight: f64) -> u64 {
    let mut inputs = vec![0.0; world.config().n_inputs()];
    let mut rng = Rng::from_seed(7);
    let mut trials = 0;
    for _ in 0..steps {
        let a = if rng.uniform() < p_straight {
            1
        } else {
            (rng.next_u64() % 6) as usize
        };
        let r = world.step(a).expect("step");
        world.observe(&mut inputs);
        std::hint::black_box(&inputs);
        if r.outcome != Outcome::Running {
            trials += 1;
            world.reset(rooms[trials as usize % rooms.len()].clone());
        }
    }
    trials
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("world") => {
            let steps: u64 = args
                .get(1)
                .map_or(Ok(200_000), |s| s.parse())
                .expect("steps");
            let p: f64 = args
                .get(2)
                .map_or(Ok(0.8), |s| s.parse())
                .expect("p_straight");
            let cfg = WorldConfig::paper();
            let seq = RoomSequence::new(1);
            let rooms: Vec<Room> = (0..64).map(|k| seq.room(&cfg, k).expect("room")).collect();
            let mut world = World::new(cfg, rooms[0].clone()).expect("world");
            let trials = run_world(&mut world, &rooms, steps, p);
            println!("steps {steps} trials {trials}");
        }
        Some("replay") => {
            let cfg = train_config(&args[1..]);
            let (actions, lengths) = record_actions(&cfg, cfg.trials).expect("record");
            let steps = run_replay(&cfg, &actions);
            println!("steps {steps} trials {}", lengths.len());
        }
        _ => {
            let cfg = train_config(&args);
            let (updates, steps, trials) = run_train(&cfg);
            println!("updates {updates} steps {steps} trials {trials}");
        }
    }
}
