//! The tiny network of the hand-computed tests (1 input, 1 hidden unit, 2 actions, separate
//! networks) in closed form, and a scripted trial (shared by `learn_rules.rs` and
//! `learn_options.rs`); one-hot chains and their Q tables (`learn_corridor.rs`,
//! `learn_tabular.rs`).
//!
//! Flat layout (see `QNet`): p[a] = w_hidden[a,0,0], p[2+a] = b_hidden[a,0], p[4+a] = w_out[a,0],
//! p[6+a] = b_out[a].
#![allow(dead_code)] // each test binary uses its own part

use onlineq_core::learn::{Agent, AgentConfig, Architecture, Mode, Rule};

pub const ETA: f64 = 0.7;
pub const LAM: f64 = 0.6;
pub const GAMMA: f64 = 0.9;
pub const P0: [f64; 8] = [0.8, -1.3, 0.2, 0.4, 1.5, -0.9, -0.3, 0.6];

pub fn sig(s: f64) -> f64 {
    1.0 / (1.0 + (-s).exp())
}

/// Q(x, a) of the tiny net (eqs. 16–17).
pub fn q(p: &[f64; 8], x: f64, a: usize) -> f64 {
    sig(p[6 + a] + p[4 + a] * sig(p[2 + a] + p[a] * x))
}

pub fn max_q(p: &[f64; 8], x: f64) -> f64 {
    q(p, x, 0).max(q(p, x, 1))
}

pub fn greedy(p: &[f64; 8], x: f64) -> usize {
    usize::from(q(p, x, 1) > q(p, x, 0))
}

/// ∇_w Q(x, a) by eqs. 18–19.
pub fn grad(p: &[f64; 8], x: f64, a: usize) -> [f64; 8] {
    let o = sig(p[2 + a] + p[a] * x);
    let qa = sig(p[6 + a] + p[4 + a] * o);
    let d = qa * (1.0 - qa);
    let dh = d * p[4 + a] * o * (1.0 - o);
    let mut g = [0.0; 8];
    g[a] = dh * x;
    g[2 + a] = dh;
    g[4 + a] = d * o;
    g[6 + a] = d;
    g
}

pub fn axpy(w: &mut [f64; 8], c: f64, e: &[f64; 8]) {
    for j in 0..8 {
        w[j] += c * e[j];
    }
}

pub fn scaled_sum(a: f64, x: &[f64; 8], b: f64, y: &[f64; 8]) -> [f64; 8] {
    let mut out = [0.0; 8];
    for j in 0..8 {
        out[j] = a * x[j] + b * y[j];
    }
    out
}

pub fn tiny_config(rule: Rule, mode: Mode) -> AgentConfig {
    AgentConfig {
        rule,
        mode,
        architecture: Architecture::Separate,
        eta: ETA,
        lam: LAM,
        gamma: GAMMA,
        n_inputs: 1,
        n_hidden: 1,
        n_actions: 2,
        init_range: 0.1,
        ..AgentConfig::default()
    }
}

/// An agent of `cfg` (the tiny net's shape) with the weights `P0`.
pub fn tiny_agent_with(cfg: AgentConfig) -> Agent {
    let mut agent = Agent::new(cfg, 1).unwrap();
    agent.set_params(&P0).unwrap();
    agent
}

pub fn tiny_agent(rule: Rule, mode: Mode) -> Agent {
    tiny_agent_with(tiny_config(rule, mode))
}

pub fn assert_close(got: &[f64], want: &[f64], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for j in 0..got.len() {
        assert!(
            (got[j] - want[j]).abs() <= 1e-13,
            "{what}[{j}]: got {} want {}",
            got[j],
            want[j]
        );
    }
}

// A scripted trial: states, forced actions, payoffs (r_t follows x_t; the last is the final payoff).
pub const XS: [f64; 3] = [0.5, -1.0, 1.7];
pub const AS: [usize; 3] = [0, 1, 0];
pub const RS: [f64; 3] = [0.2, -0.1, 0.9];

// ---------------------------------------------------------------- chains of one-hot states

/// The one-hot input of state `s` of an `N`-state chain.
pub fn one_hot<const N: usize>(s: usize) -> [f64; N] {
    let mut x = [0.0; N];
    x[s] = 1.0;
    x
}

/// The agent's Q(s, ·) for the two actions of every state of an `N`-state chain.
pub fn q_table<const N: usize>(agent: &mut Agent) -> [[f64; 2]; N] {
    let mut out = [[0.0; 2]; N];
    for s in 0..N {
        agent.q_values(&one_hot::<N>(s), &mut out[s]).unwrap();
    }
    out
}

/// The largest |difference| of two Q tables.
pub fn max_error<const N: usize>(a: &[[f64; 2]; N], b: &[[f64; 2]; N]) -> f64 {
    (0..N)
        .flat_map(|s| (0..2).map(move |k| (a[s][k] - b[s][k]).abs()))
        .fold(0.0, f64::max)
}
