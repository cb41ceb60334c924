//! A small learning check: in a 5-state corridor under a fixed stochastic policy, MCQ-L learns the
//! on-policy values of eq. 10, `Q(x, a) = E{r + γ Σ_b P(b|x') Q(x', b)}`, computed exactly here.
//!
//! States 0..5 with one-hot inputs; action 0 moves left (state 0 stays put), action 1 moves right;
//! moving right from state 4 ends the trial with payoff `PAYOFF`, every other payoff is 0. The
//! behaviour policy is fixed: P(right) = 0.8, forced on the agent step by step.

use onlineq_core::learn::{Agent, AgentConfig, Architecture, Mode, Rule};
use onlineq_core::rng::Rng;

mod common;

use common::{max_error, q_table};

/// The one-hot input of state `s`.
fn one_hot(s: usize) -> [f64; N] {
    common::one_hot::<N>(s)
}

const N: usize = 5;
const P_RIGHT: f64 = 0.8;
const GAMMA: f64 = 0.9;
const PAYOFF: f64 = 0.8;

/// Exact Q^π of the fixed policy, by iterating eq. 10 to its fixed point.
fn exact_q() -> [[f64; 2]; N] {
    let mut q = [[0.0; 2]; N];
    for _ in 0..10_000 {
        let v: Vec<f64> = (0..N)
            .map(|s| (1.0 - P_RIGHT) * q[s][0] + P_RIGHT * q[s][1])
            .collect();
        for s in 0..N {
            q[s][0] = GAMMA * v[s.saturating_sub(1)];
            q[s][1] = if s == N - 1 { PAYOFF } else { GAMMA * v[s + 1] };
        }
    }
    q
}

/// Runs `trials` trials from uniformly random start states; returns the learnt Q table.
fn train(agent: &mut Agent, rng: &mut Rng, trials: usize) {
    let policy = |rng: &mut Rng| usize::from(rng.uniform() < P_RIGHT);
    for _ in 0..trials {
        let mut s = rng.int_inclusive(0, N as u32 - 1) as usize;
        let mut a = policy(rng);
        agent.begin(&one_hot(s), 0.0, Some(a)).unwrap();
        loop {
            if a == 1 && s == N - 1 {
                agent.end(PAYOFF, None).unwrap();
                break;
            }
            s = if a == 1 { s + 1 } else { s.saturating_sub(1) };
            a = policy(rng);
            agent.step(0.0, &one_hot(s), 0.0, Some(a)).unwrap();
        }
    }
}

#[test]
fn mcql_learns_the_on_policy_values_of_eq_10() {
    let want = exact_q();
    for mode in [Mode::Online, Mode::Replay] {
        let cfg = AgentConfig {
            rule: Rule::Mcql,
            mode,
            architecture: Architecture::Separate,
            eta: 1.0,
            lam: 0.5,
            gamma: GAMMA,
            n_inputs: N,
            n_hidden: 8,
            n_actions: 2,
            init_range: 0.1,
            ..AgentConfig::default()
        };
        let mut agent = Agent::new(cfg.clone(), 11).unwrap();
        let start = max_error(&q_table(&mut agent), &want);
        assert!(
            start > 0.2,
            "the initial net must be far from Q^π ({start})"
        );
        let mut rng = Rng::from_seed(12);
        train(&mut agent, &mut rng, 3000);
        // Anneal η to average out the sampling noise of the fixed policy.
        let mut fine = Agent::new(AgentConfig { eta: 0.1, ..cfg }, 11).unwrap();
        fine.set_params(agent.net().params()).unwrap();
        train(&mut fine, &mut rng, 3000);
        let got = q_table(&mut fine);
        let err = max_error(&got, &want);
        assert!(
            err < 0.05,
            "{mode}: max |Q − Q^π| = {err}\n got {got:?}\nwant {want:?}"
        );
    }
}
