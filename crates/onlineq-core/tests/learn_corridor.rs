//! A small learning check: in a 5-state corridor under a fixed stochastic policy, MCQ-L learns the
//! on-policy values of eq. 10, `Q(x, a) = E{r + γ Σ_b P(b|x') Q(x', b)}`, and standard Q-learning
//! and Q(λ) learn the optimal values Q* (eq. 2 with max), both computed exactly here.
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

/// The fixed point of `Q(s, a) = E{r + γ V(s')}` with the state value `v` of a Q row.
fn fixed_point(v: impl Fn(&[f64; 2]) -> f64) -> [[f64; 2]; N] {
    let mut q = [[0.0; 2]; N];
    for _ in 0..10_000 {
        let vs: Vec<f64> = q.iter().map(&v).collect();
        for s in 0..N {
            q[s][0] = GAMMA * vs[s.saturating_sub(1)];
            q[s][1] = if s == N - 1 {
                PAYOFF
            } else {
                GAMMA * vs[s + 1]
            };
        }
    }
    q
}

/// Exact Q^π of the fixed policy (eq. 10: V = Σ_b P(b|x) Q(x, b)).
fn exact_q() -> [[f64; 2]; N] {
    fixed_point(|q| (1.0 - P_RIGHT) * q[0] + P_RIGHT * q[1])
}

/// Exact Q* of the corridor (eq. 2: V = max_b Q(x, b)).
fn exact_q_star() -> [[f64; 2]; N] {
    fixed_point(|q| q[0].max(q[1]))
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

/// Trains `rule` in `mode` with trace decay `lam` (3000 trials at η = 1, then 3000 at η = 0.1
/// to average out the policy's sampling noise) and returns max |Q − want|.
fn learnt_error(rule: Rule, mode: Mode, lam: f64, want: &[[f64; 2]; N]) -> f64 {
    let cfg = AgentConfig {
        rule,
        mode,
        architecture: Architecture::Separate,
        eta: 1.0,
        lam,
        gamma: GAMMA,
        n_inputs: N,
        n_hidden: 8,
        n_actions: 2,
        init_range: 0.1,
        ..AgentConfig::default()
    };
    let mut agent = Agent::new(cfg.clone(), 11).unwrap();
    let start = max_error(&q_table(&mut agent), want);
    assert!(
        start > 0.2,
        "the initial net must be far from the target ({start})"
    );
    let mut rng = Rng::from_seed(12);
    train(&mut agent, &mut rng, 3000);
    let mut fine = Agent::new(AgentConfig { eta: 0.1, ..cfg }, 11).unwrap();
    fine.set_params(agent.net().params()).unwrap();
    train(&mut fine, &mut rng, 3000);
    max_error(&q_table(&mut fine), want)
}

#[test]
fn the_corridor_tells_q_star_from_q_pi() {
    // The premise of the tests below: learning Q^π instead of Q* (or the reverse) is an error
    // far above their tolerance.
    let gap = max_error(&exact_q(), &exact_q_star());
    assert!(gap > 0.1, "max |Q* − Q^π| = {gap}");
}

/// Asserts that `rule` at trace decay `lam` learns `want` (named `what`) to 0.05, on-line and in
/// replay.
fn assert_learns(rule: Rule, lam: f64, want: &[[f64; 2]; N], what: &str) {
    for mode in [Mode::Online, Mode::Replay] {
        let err = learnt_error(rule, mode, lam, want);
        assert!(err < 0.05, "{rule} {mode}: max |Q − {what}| = {err}");
    }
}

#[test]
fn standard_learns_q_star_off_policy() {
    // Watkins's λ cut (§3.1) makes standard Q-learning learn Q* under any behaviour policy.
    assert_learns(Rule::Standard, 0.5, &exact_q_star(), "Q*");
}

#[test]
fn qlambda_at_lambda_0_learns_q_star_off_policy() {
    // Fig. 2 at λ = 0 is one-step Q-learning; with λ > 0 Peng's Q(λ) under a fixed non-greedy
    // policy learns neither Q* nor Q^π exactly (§3.3: "it is not clear what the predictions made
    // by intermediate Q-functions actually represent"), so only λ = 0 has an exact target.
    assert_learns(Rule::Qlambda, 0.0, &exact_q_star(), "Q*");
}

#[test]
fn mcql_learns_the_on_policy_values_of_eq_10() {
    assert_learns(Rule::Mcql, 0.5, &exact_q(), "Q^π");
}
