//! Benchmarks of the learners on the paper's network size (6 separate nets of 26-3-1, §5.2):
//! forward pass, gradient (Appendix A), one on-line step per rule (Figs. 1–2) and one replayed
//! pair (eqs. 6–7, a 100-step trial replayed, reported per pair); and the options beyond the
//! paper (`options/...`: Expected SARSA, ObGD, ε-greedy, prev_q, momentum, frozen targets).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use onlineq_core::learn::{
    Agent, AgentConfig, Architecture, Mode, Policy, PrevQ, QNet, ReplayTargets, Rule, StepSize,
};
use onlineq_core::rng::Rng;

const N_OBS: usize = 64;

/// A pool of random observations in [0, 1) (the coarse-coded inputs lie in [0, 1], §5.2).
fn observations(n_inputs: usize) -> Vec<Vec<f64>> {
    let mut rng = Rng::from_seed(42);
    (0..N_OBS)
        .map(|_| (0..n_inputs).map(|_| rng.uniform()).collect())
        .collect()
}

fn bench_net(c: &mut Criterion) {
    let obs = observations(26);
    for arch in [Architecture::Separate, Architecture::Shared] {
        let mut net = QNet::new(arch, 26, 3, 6);
        net.init_uniform(&mut Rng::from_seed(1), 0.1);
        let mut q = [0.0; 6];
        let mut g = vec![0.0; net.support_len()];
        let mut k = 0;
        c.bench_function(&format!("net/forward/{arch}"), |b| {
            b.iter(|| {
                k = (k + 1) % N_OBS;
                net.forward(black_box(&obs[k]), &mut q);
                black_box(q[0])
            })
        });
        c.bench_function(&format!("net/gradient/{arch}"), |b| {
            b.iter(|| {
                k = (k + 1) % N_OBS;
                net.value_and_gradient_compact(black_box(&obs[k]), k % 6, &mut g);
                black_box(g[0])
            })
        });
    }
}

fn agent(rule: Rule, mode: Mode) -> Agent {
    let cfg = AgentConfig {
        rule,
        mode,
        ..AgentConfig::default()
    };
    Agent::new(cfg, 7).expect("valid config")
}

fn bench_online_step(c: &mut Criterion) {
    let obs = observations(26);
    for rule in [Rule::Standard, Rule::Mcql, Rule::Qlambda] {
        let mut a = agent(rule, Mode::Online);
        a.begin(&obs[0], 0.05, None).expect("begin");
        let mut k = 0;
        c.bench_function(&format!("online/step/{rule}"), |b| {
            b.iter(|| {
                k = (k + 1) % N_OBS;
                black_box(a.step(0.0, black_box(&obs[k]), 0.05, None).expect("step"))
            })
        });
    }
}

/// Steps of the trial replayed by the replay benches.
const STEPS: usize = 100;

fn bench_replay_pair(c: &mut Criterion) {
    let obs = observations(26);
    let mut group = c.benchmark_group("replay");
    group.throughput(Throughput::Elements(STEPS as u64));
    for rule in [Rule::Standard, Rule::Mcql, Rule::Qlambda] {
        bench_pair(
            &mut group,
            &format!("pair/{rule}"),
            agent(rule, Mode::Replay),
            &obs,
        );
    }
    group.finish();
}

/// One replayed pair of a `STEPS`-step trial: `end` on a fresh copy of the filled agent.
fn bench_pair(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    mut filled: Agent,
    obs: &[Vec<f64>],
) {
    filled.begin(&obs[0], 0.05, None).expect("begin");
    for t in 1..STEPS {
        filled.step(0.0, &obs[t % N_OBS], 0.05, None).expect("step");
    }
    group.bench_function(name, |b| {
        b.iter_batched(
            || filled.clone(),
            |mut a| {
                a.end(black_box(0.7), None).expect("end");
                a
            },
            BatchSize::SmallInput,
        )
    });
}

fn bench_options(c: &mut Criterion) {
    let obs = observations(26);
    let base = AgentConfig::default();
    let online = [
        (
            "expected",
            AgentConfig {
                rule: Rule::Expected,
                ..base.clone()
            },
        ),
        (
            "obgd-standard",
            AgentConfig {
                rule: Rule::Standard,
                step_size: StepSize::Obgd,
                ..base.clone()
            },
        ),
        (
            "prev-q-updated-qlambda",
            AgentConfig {
                rule: Rule::Qlambda,
                prev_q: PrevQ::Updated,
                ..base.clone()
            },
        ),
    ];
    for (name, cfg) in online {
        let mut a = Agent::new(cfg, 7).expect("valid config");
        a.begin(&obs[0], 0.05, None).expect("begin");
        let mut k = 0;
        c.bench_function(&format!("options/online-step/{name}"), |b| {
            b.iter(|| {
                k = (k + 1) % N_OBS;
                black_box(a.step(0.0, black_box(&obs[k]), 0.05, None).expect("step"))
            })
        });
    }
    let mut a = agent(Rule::Mcql, Mode::Online);
    let eps = Policy::EpsilonGreedy(0.1);
    a.begin(&obs[0], eps, None).expect("begin");
    let mut k = 0;
    c.bench_function("options/online-step/mcql-epsilon", |b| {
        b.iter(|| {
            k = (k + 1) % N_OBS;
            black_box(a.step(0.0, black_box(&obs[k]), eps, None).expect("step"))
        })
    });
    let replay = AgentConfig {
        mode: Mode::Replay,
        ..base
    };
    let mut group = c.benchmark_group("options/replay");
    group.throughput(Throughput::Elements(STEPS as u64));
    for (name, cfg) in [
        (
            "momentum",
            AgentConfig {
                momentum: 0.5,
                ..replay.clone()
            },
        ),
        (
            "frozen",
            AgentConfig {
                replay_targets: ReplayTargets::Frozen,
                ..replay.clone()
            },
        ),
        (
            "expected",
            AgentConfig {
                rule: Rule::Expected,
                ..replay.clone()
            },
        ),
    ] {
        let filled = Agent::new(cfg, 7).expect("valid config");
        bench_pair(&mut group, &format!("pair/{name}"), filled, &obs);
    }
    group.finish();
}

criterion_group!(
    benches,
    bench_net,
    bench_online_step,
    bench_replay_pair,
    bench_options
);
criterion_main!(benches);
