//! `begin`, `step` and `end` allocate nothing after construction, for every rule and mode: all
//! buffers are preallocated, and the replay buffer is reused across trials (§4: on-line learning
//! keeps only weights, eligibilities and the last Q).
//!
//! The counting global allocator of `counting_alloc` (this test binary only) records the
//! allocations made by this thread.
mod counting_alloc;

use counting_alloc::allocations;
use onlineq_core::learn::{Agent, AgentConfig, Architecture, Mode, Policy, Rule};
use onlineq_core::rng::Rng;

#[test]
fn begin_step_end_do_not_allocate() {
    let mut rng = Rng::from_seed(1);
    let xs: Vec<Vec<f64>> = (0..200)
        .map(|_| (0..26).map(|_| rng.uniform()).collect())
        .collect();
    for arch in [Architecture::Separate, Architecture::Shared] {
        for rule in [Rule::Standard, Rule::Mcql, Rule::Qlambda] {
            for mode in [Mode::Online, Mode::Replay] {
                let cfg = AgentConfig {
                    rule,
                    mode,
                    architecture: arch,
                    ..AgentConfig::default()
                };
                let mut agent = Agent::new(cfg, 3).unwrap();
                let before = allocations();
                // Three 200-step trials (the paper's timeout), with Boltzmann selection and a
                // bootstrapped end in the last one.
                for trial in 0..3 {
                    agent.begin(&xs[0], 0.05, None).unwrap();
                    for x in &xs[1..] {
                        agent.step(0.0, x, 0.05, None).unwrap();
                    }
                    let boot = (trial == 2).then_some((&xs[7][..], Policy::Boltzmann(0.05)));
                    agent.end(0.5, boot).unwrap();
                }
                let n = allocations() - before;
                assert_eq!(n, 0, "{arch} {rule} {mode}: {n} allocations");
                assert_eq!(agent.updates(), 600);
            }
        }
    }
}

#[test]
fn the_options_beyond_the_paper_do_not_allocate_either() {
    use onlineq_core::learn::{Output, PrevQ, ReplayTargets, StepSize};
    let mut rng = Rng::from_seed(2);
    let xs: Vec<Vec<f64>> = (0..200)
        .map(|_| (0..26).map(|_| rng.uniform()).collect())
        .collect();
    let base = AgentConfig::default();
    let online = [
        AgentConfig {
            rule: Rule::Expected,
            ..base.clone()
        },
        AgentConfig {
            step_size: StepSize::Obgd,
            rule: Rule::Standard,
            ..base.clone()
        },
        AgentConfig {
            prev_q: PrevQ::Updated,
            rule: Rule::Qlambda,
            ..base.clone()
        },
        AgentConfig {
            architecture: Architecture::Linear,
            output: Output::Linear,
            bias: false,
            eta: 0.01,
            ..base.clone()
        },
    ];
    let replay = AgentConfig {
        mode: Mode::Replay,
        ..base.clone()
    };
    let replays = [
        AgentConfig {
            rule: Rule::Expected,
            ..replay.clone()
        },
        AgentConfig {
            momentum: 0.5,
            ..replay.clone()
        },
        AgentConfig {
            replay_targets: ReplayTargets::Frozen,
            ..replay.clone()
        },
    ];
    for cfg in online.into_iter().chain(replays) {
        let what = format!("{cfg:?}");
        let mut agent = Agent::new(cfg, 3).unwrap();
        let before = allocations();
        for trial in 0..3 {
            let p = Policy::EpsilonGreedy(0.1);
            agent.begin(&xs[0], p, None).unwrap();
            for x in &xs[1..] {
                agent.step(0.0, x, p, None).unwrap();
            }
            agent
                .end(0.5, (trial == 2).then_some((&xs[7][..], p)))
                .unwrap();
        }
        let n = allocations() - before;
        assert_eq!(n, 0, "{what}: {n} allocations");
    }
}
