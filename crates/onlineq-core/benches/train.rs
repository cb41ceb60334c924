//! Benchmarks of whole training work (issues 5 and 13): the eligibility-trace pass of one on-line
//! step (Fig. 1 steps 4 + 6 over all 510 weights), one full training trial (world + sensing +
//! coding + on-line MCQ-L, Fig. 1), and whole `train` runs of every rule × mode (room generation
//! and the per-trial log included), each reported per step.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use onlineq_core::bench::workload_config;
use onlineq_core::learn::{Agent, AgentConfig, Mode, Rule};
use onlineq_core::rng::Rng;
use onlineq_core::train::{run_trial, train, TrainConfig};
use onlineq_core::world::{RoomSequence, World, WorldConfig};

/// One Fig. 1 trace pass in isolation: the agent's step minus its forward pass is measured
/// by `learn`; here the same dense update `w ← w + c e; e ← γλ e` over the paper's 510 weights.
fn bench_trace_pass(c: &mut Criterion) {
    let mut rng = Rng::from_seed(1);
    let n = 510;
    let mut w: Vec<f64> = (0..n).map(|_| rng.range(-0.1, 0.1)).collect();
    let mut e: Vec<f64> = (0..n).map(|_| rng.range(-0.1, 0.1)).collect();
    c.bench_function("trace/update+decay/510", |b| {
        b.iter(|| {
            let (c, d) = (black_box(1e-3), black_box(0.9999));
            for (wi, ei) in w.iter_mut().zip(e.iter_mut()) {
                *wi += c * *ei;
                *ei *= d;
            }
            black_box(w[0])
        })
    });
}

/// Full trials of on-line MCQ-L in the paper's rooms (η = 2, λ = 0.25, T = 0.01), per step.
fn bench_full_trial(c: &mut Criterion) {
    let cfg = TrainConfig::default();
    let world_cfg = WorldConfig::default();
    let seq = RoomSequence::new(3);
    let rooms: Vec<_> = (0..256)
        .map(|k| seq.room(&world_cfg, k).expect("room"))
        .collect();
    let agent_cfg = AgentConfig {
        rule: Rule::Mcql,
        eta: 2.0,
        lam: 0.25,
        ..cfg.agent_config()
    };
    let mut agent = Agent::new(agent_cfg, 3).expect("agent");
    let mut world = World::new(world_cfg.clone(), rooms[0].clone()).expect("world");
    let mut obs = vec![0.0; world_cfg.n_inputs()];
    // Warm up so the policy is not a random walk that crashes at once.
    for k in 0..2000 {
        world.reset(rooms[k % rooms.len()].clone());
        run_trial(&mut agent, &mut world, &mut obs, 0.05, false).expect("trial");
    }
    // Steps per trial of this policy, to report time per step.
    let mut steps = 0u64;
    for k in 0..256 {
        world.reset(rooms[k].clone());
        steps += u64::from(
            run_trial(&mut agent, &mut world, &mut obs, 0.01, false)
                .expect("t")
                .steps,
        );
    }
    let mut group = c.benchmark_group("train");
    group.throughput(Throughput::Elements(steps / 256));
    let mut k = 0;
    group.bench_function("trial/online-mcql (per step)", |b| {
        b.iter(|| {
            k = (k + 1) % rooms.len();
            world.reset(rooms[k].clone());
            black_box(run_trial(&mut agent, &mut world, &mut obs, 0.01, false).expect("trial"))
        })
    });
    group.finish();
}

/// Whole `train` runs of 100 trials (η = 2, λ = 0.25, the paper's world, one new room per trial),
/// per step, for every rule × mode.
fn bench_train_runs(c: &mut Criterion) {
    let mut group = c.benchmark_group("train/run");
    group.sample_size(20);
    for mode in [Mode::Online, Mode::Replay] {
        for rule in [Rule::Standard, Rule::Mcql, Rule::Qlambda] {
            let cfg = workload_config(rule, mode, 100);
            let steps: u64 = train(&cfg, &mut |_, _| true, 1000)
                .expect("train")
                .log
                .steps
                .iter()
                .map(|&s| u64::from(s))
                .sum();
            group.throughput(Throughput::Elements(steps));
            group.bench_function(format!("{mode:?}-{rule:?} (per step)"), |b| {
                b.iter(|| {
                    black_box(
                        train(&cfg, &mut |_, _| true, 1000)
                            .expect("train")
                            .log
                            .len(),
                    )
                })
            });
        }
    }
    group.finish();
}

criterion_group!(
    benches,
    bench_trace_pass,
    bench_full_trial,
    bench_train_runs
);
criterion_main!(benches);
