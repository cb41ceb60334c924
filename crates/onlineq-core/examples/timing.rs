//! Wall time of the world and training workloads as the **minimum over many short batches**: on
//! a machine shared with other jobs a batch that is not interrupted shows the code's own speed,
//! so the minimum is far steadier than a mean (criterion's). `cargo build --release --example
//! timing`, then `target/release/examples/timing WORKLOAD [rule] [mode]` with WORKLOAD one of
//!
//! - `observe`: `World::observe` (the coding) at a fixed pose, per call;
//! - `world` / `world8`: `World::step` + `observe` with uniform actions / 80 % "straight + move"
//!   (the criterion workloads `world/step+observe[/uniform]`), per step;
//! - `train`: a whole `train` run of 100 trials (η = 2, λ = 0.25, the paper's world), per step;
//! - `replay`: the world part of that run alone (`bench::replay_world`), per step;
//! - `gen`: one room generation, per room.
//!
//! Prints the minimum and the median over the batches, in ns.

use onlineq_core::bench::{record_actions, replay_world, workload_config};
use onlineq_core::rng::Rng;
use onlineq_core::train::train;
use onlineq_core::world::{Outcome, Room, RoomSequence, World, WorldConfig};
use std::hint::black_box;
use std::time::Instant;

/// `batches` timings of `per_batch` operations of `op`, in ns per operation.
fn batches(batches: usize, per_batch: usize, mut op: impl FnMut()) -> Vec<f64> {
    (0..batches)
        .map(|_| {
            let t0 = Instant::now();
            for _ in 0..per_batch {
                op();
            }
            t0.elapsed().as_nanos() as f64 / per_batch as f64
        })
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let what = args.first().map_or("observe", String::as_str);
    let cfg = WorldConfig::paper();
    let seq = RoomSequence::new(1);
    let rooms: Vec<Room> = (0..64).map(|k| seq.room(&cfg, k).expect("room")).collect();
    let mut world = World::new(cfg.clone(), rooms[0].clone()).expect("world");
    let mut inputs = vec![0.0; cfg.n_inputs()];
    let mut ts = match what {
        "observe" => batches(400, 2000, || {
            black_box(&world).observe(&mut inputs);
            black_box(&inputs);
        }),
        "world" | "world8" => {
            let p = if what == "world8" { 0.8 } else { 0.0 };
            let mut rng = Rng::from_seed(7);
            let mut k = 0;
            batches(400, 2000, || {
                let a = if rng.uniform() < p {
                    1
                } else {
                    (rng.next_u64() % 6) as usize
                };
                let r = world.step(a).expect("step");
                world.observe(&mut inputs);
                black_box(&inputs);
                if r.outcome != Outcome::Running {
                    k += 1;
                    world.reset(rooms[k % rooms.len()].clone());
                }
            })
        }
        "train" | "replay" => {
            let arg = |i: usize, default: &'static str| args.get(i).map_or(default, String::as_str);
            let tc = workload_config(
                arg(1, "mcql").parse().expect("rule"),
                arg(2, "online").parse().expect("mode"),
                100,
            );
            let (actions, _) = record_actions(&tc, tc.trials).expect("record");
            let n = actions.len() as f64;
            batches(60, 1, || {
                if what == "replay" {
                    black_box(replay_world(&tc, tc.trials, &actions).expect("replay"));
                } else {
                    black_box(train(&tc, &mut |_, _| true, 1000).expect("train").log.len());
                }
            })
            .into_iter()
            .map(|t| t / n)
            .collect()
        }
        "gen" => {
            let mut k = 0;
            batches(200, 200, || {
                k += 1;
                black_box(seq.room(&cfg, k).expect("room"));
            })
        }
        other => panic!("unknown workload {other}: observe, world, world8, train, replay, gen"),
    };
    ts.sort_by(f64::total_cmp);
    println!(
        "{what}: min {:.1} ns, median {:.1} ns",
        ts[0],
        ts[ts.len() / 2]
    );
}
