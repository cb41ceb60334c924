//! The rules as tables: with one-hot inputs, a linear, bias-free network with a linear output is
//! exactly a lookup table, and the rules become tabular SARSA(λ) (MCQ-L), Watkins' Q(λ)
//! (standard), Expected SARSA(λ) and Peng's Q(λ).
//!
//! A 5-state chain: action 1 moves right, action 0 left (state 0 stays put); moving right from
//! state 4 ends the trial with payoff 1, every step costs −0.05. The agent draws its own actions
//! ε-greedily from its exploration stream (ties to the lowest index). With a fixed ε, MCQ-L and
//! expected converge to Q of the ε-greedy policy (eq. 10; here greedy is "right" everywhere), and
//! standard converges to Q*, whatever the exploration; Q(λ) (Peng's) converges to Q* when the
//! exploration is annealed towards greedy.

use onlineq_core::learn::{Agent, AgentConfig, Architecture, Mode, Output, Policy, Rule};
use onlineq_core::rng::Rng;

mod common;

use common::{max_error, q_table};

/// The one-hot input of state `s`.
fn one_hot(s: usize) -> [f64; N] {
    common::one_hot::<N>(s)
}

const N: usize = 5;
const GAMMA: f64 = 0.9;
const STEP: f64 = -0.05;
const GOAL: f64 = 1.0;

/// Next state and payoff of (s, a); `None` when the trial ends.
fn transition(s: usize, a: usize) -> Option<usize> {
    match (s, a) {
        (s, 1) if s == N - 1 => None,
        (s, 1) => Some(s + 1),
        (s, _) => Some(s.saturating_sub(1)),
    }
}

fn payoff(s: usize, a: usize) -> f64 {
    if transition(s, a).is_none() {
        GOAL
    } else {
        STEP
    }
}

/// The exact Q of the policy that moves right with probability `p_right`, by iterating eq. 10
/// (`p_right = 1`: Q*, since right is optimal in every state).
fn exact_q(p_right: f64) -> [[f64; 2]; N] {
    let mut q = [[0.0; 2]; N];
    for _ in 0..10_000 {
        let v: Vec<f64> = (0..N)
            .map(|s| (1.0 - p_right) * q[s][0] + p_right * q[s][1])
            .collect();
        for s in 0..N {
            for a in 0..2 {
                q[s][a] = payoff(s, a) + transition(s, a).map_or(0.0, |s1| GAMMA * v[s1]);
            }
        }
    }
    q
}

/// Q* by iterating the Bellman optimality equation (eq. 3).
fn q_star() -> [[f64; 2]; N] {
    let mut q = [[0.0f64; 2]; N];
    for _ in 0..10_000 {
        let v: Vec<f64> = (0..N).map(|s| q[s][0].max(q[s][1])).collect();
        for s in 0..N {
            for a in 0..2 {
                q[s][a] = payoff(s, a) + transition(s, a).map_or(0.0, |s1| GAMMA * v[s1]);
            }
        }
    }
    q
}

fn table(rule: Rule, eta: f64, lam: f64) -> AgentConfig {
    AgentConfig {
        rule,
        mode: Mode::Online,
        architecture: Architecture::Linear,
        output: Output::Linear,
        bias: false,
        eta,
        lam,
        gamma: GAMMA,
        n_inputs: N,
        n_actions: 2,
        init_range: 0.0,
        ..AgentConfig::default()
    }
}

/// `trials` trials from uniformly random start states, ε-greedy at `eps(k)` for trial k.
fn train(agent: &mut Agent, starts: &mut Rng, trials: usize, eps: impl Fn(usize) -> f64) {
    for k in 0..trials {
        let policy = Policy::EpsilonGreedy(eps(k));
        let mut s = starts.int_inclusive(0, N as u32 - 1) as usize;
        let mut a = agent.begin(&one_hot(s), policy, None).unwrap();
        loop {
            let r = payoff(s, a);
            match transition(s, a) {
                None => {
                    agent.end(r, None).unwrap();
                    break;
                }
                Some(s1) => {
                    s = s1;
                    a = agent.step(r, &one_hot(s), policy, None).unwrap();
                }
            }
        }
    }
}

/// Trains `rule` for 4000 trials with η = 0.2, then `fine` trials with η = `eta_fine` (an
/// annealed η averages out MCQ-L's sampled targets); returns the learnt table.
fn learn_with(
    rule: Rule,
    lam: f64,
    eps: impl Fn(usize) -> f64 + Copy,
    eta_fine: f64,
    fine: usize,
) -> [[f64; 2]; N] {
    let mut agent = Agent::new(table(rule, 0.2, lam), 3).unwrap();
    let mut starts = Rng::from_seed(4);
    train(&mut agent, &mut starts, 4000, eps);
    let mut annealed = Agent::new(table(rule, eta_fine, lam), 3).unwrap();
    annealed.set_params(agent.net().params()).unwrap();
    annealed.set_exploration_rng(agent.exploration_rng().clone());
    train(&mut annealed, &mut starts, fine, |k| eps(4000 + k));
    q_table(&mut annealed)
}

fn learn(rule: Rule, lam: f64, eps: impl Fn(usize) -> f64 + Copy) -> [[f64; 2]; N] {
    learn_with(rule, lam, eps, 0.01, 4000)
}

const EPS: f64 = 0.2;

#[test]
fn the_tables_start_far_from_the_answers() {
    // The premise that makes the convergence checks meaningful.
    assert!(max_error(&[[0.0; 2]; N], &exact_q(1.0 - EPS / 2.0)) > 0.3);
    assert!(max_error(&exact_q(1.0 - EPS / 2.0), &q_star()) > 0.05);
}

#[test]
fn mcql_and_expected_learn_q_of_the_epsilon_greedy_policy() {
    let want = exact_q(1.0 - EPS / 2.0); // ε-greedy around "right": P(right) = 1 − ε + ε/2
    for (rule, lam) in [(Rule::Mcql, 0.0), (Rule::Mcql, 0.7), (Rule::Expected, 0.5)] {
        let got = learn(rule, lam, |_| EPS);
        let err = max_error(&got, &want);
        assert!(
            err < 0.02,
            "{rule} λ={lam}: |Q − Q^π| = {err}\n got {got:?}\nwant {want:?}"
        );
        assert!(max_error(&got, &q_star()) > 0.05, "{rule}: not Q*");
    }
}

#[test]
fn standard_learns_q_star_under_a_fixed_epsilon() {
    let want = q_star();
    for lam in [0.0, 0.8] {
        let got = learn(Rule::Standard, lam, |_| EPS);
        let err = max_error(&got, &want);
        assert!(
            err < 0.01,
            "standard λ={lam}: |Q − Q*| = {err}\n got {got:?}\nwant {want:?}"
        );
    }
}

#[test]
fn qlambda_approaches_q_star_as_exploration_is_annealed() {
    // Peng's Q(λ) learns a mixture of Q* and Q^π while exploring (its error shrinks with ε);
    // greedy in the limit, Q*.
    let want = q_star();
    let errors: Vec<f64> = [EPS, 0.02]
        .iter()
        .map(|&late| {
            // at a small ε the left actions are rare: a longer, faster second phase
            let eps = |k| if k < 4000 { EPS } else { late };
            let got = learn_with(Rule::Qlambda, 0.6, eps, 0.05, 40_000);
            max_error(&got, &want)
        })
        .collect();
    assert!(
        errors[1] < 0.015,
        "qlambda at ε = 0.02: |Q − Q*| = {}",
        errors[1]
    );
    assert!(
        errors[1] < errors[0] / 2.0,
        "the error shrinks with ε: {errors:?}"
    );
}
