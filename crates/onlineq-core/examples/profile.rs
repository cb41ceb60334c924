//! A fixed training workload for profiling (callgrind counts instructions, which are stable on a
//! noisy machine): `cargo build --release --example profile` then
//! `valgrind --tool=callgrind target/release/examples/profile [rule] [mode] [trials]`.
//! Prints the updates applied, so instructions per update can be computed.

use onlineq_core::learn::{Mode, Rule};
use onlineq_core::train::{train, TrainConfig};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let rule: Rule = args
        .get(1)
        .map_or("mcql", String::as_str)
        .parse()
        .expect("rule");
    let mode: Mode = args
        .get(2)
        .map_or("online", String::as_str)
        .parse()
        .expect("mode");
    let trials: u64 = args.get(3).map_or(Ok(300), |s| s.parse()).expect("trials");
    let cfg = TrainConfig {
        rule,
        mode,
        eta: 2.0,
        lam: 0.25,
        trials,
        t_trials: trials / 2,
        seed: 1,
        ..TrainConfig::default()
    };
    let r = train(&cfg, &mut |_| true, 1000).expect("valid config");
    let updates: u64 = r.log.updates.iter().map(|&u| u64::from(u)).sum();
    println!("updates {updates}");
}
