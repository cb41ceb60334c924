//! The ObGD step (Elsayed, Vasan & Mahmood 2024): α = min(η, 1 / (κ · max(|δ|, 1) · ‖e‖₁)).
//!
//! Properties over random trials: the update applied is exactly `α δ e` with that α (so the
//! ‖e‖₁ carried along the fused trace pass is right, and α never exceeds η), for every
//! architecture and output; and on linear networks with inputs in [0, 1] and κ ≥ 1 it never
//! overshoots: re-evaluating the updated prediction against the same target keeps the sign of δ
//! and shrinks |δ|, where a fixed large η flips it.

use onlineq_core::learn::{Agent, AgentConfig, Architecture, Mode, Output, PrevQ, Rule, StepSize};
use proptest::prelude::*;

const N_IN: usize = 4;
const N_ACT: usize = 3;

fn config(
    rule: Rule,
    arch: Architecture,
    output: Output,
    bias: bool,
    eta: f64,
    kappa: f64,
) -> AgentConfig {
    AgentConfig {
        rule,
        mode: Mode::Online,
        architecture: arch,
        output,
        bias,
        eta,
        kappa,
        lam: 0.7,
        gamma: 0.9,
        n_inputs: N_IN,
        n_hidden: 3,
        n_actions: N_ACT,
        init_range: 0.5,
        step_size: StepSize::Obgd,
        prev_q: PrevQ::Updated,
        ..AgentConfig::default()
    }
}

/// Plays `xs` with forced `acts` up to the last state (no end); returns the agent mid-trial.
fn play_to_last(cfg: AgentConfig, xs: &[Vec<f64>], acts: &[usize]) -> Agent {
    let mut agent = Agent::new(cfg, 7).unwrap();
    agent.begin(&xs[0], 0.3, Some(acts[0])).unwrap();
    for t in 1..xs.len() {
        agent.step(0.05, &xs[t], 0.3, Some(acts[t])).unwrap();
    }
    agent
}

fn q_of(agent: &mut Agent, x: &[f64], a: usize) -> f64 {
    let mut q = [0.0; N_ACT];
    agent.q_values(x, &mut q).unwrap();
    q[a]
}

fn trial() -> impl Strategy<Value = (Vec<Vec<f64>>, Vec<usize>, f64)> {
    (1usize..8).prop_flat_map(|n| {
        (
            prop::collection::vec(prop::collection::vec(0.0..=1.0f64, N_IN), n),
            prop::collection::vec(0..N_ACT, n),
            -3.0..3.0f64,
        )
    })
}

fn architectures() -> impl Strategy<Value = (Architecture, Output, bool)> {
    (
        prop_oneof![
            Just(Architecture::Separate),
            Just(Architecture::Shared),
            Just(Architecture::Linear)
        ],
        prop_oneof![Just(Output::Sigmoid), Just(Output::Linear)],
        any::<bool>(),
    )
}

fn rules() -> impl Strategy<Value = Rule> {
    prop_oneof![Just(Rule::Standard), Just(Rule::Mcql), Just(Rule::Expected)]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The terminal update is w + α δ e with α = min(η, 1/(κ max(|δ|, 1) ‖e‖₁)) ≤ η.
    #[test]
    fn the_step_is_the_obgd_bound_and_never_exceeds_eta(
        (xs, acts, r) in trial(),
        (arch, output, bias) in architectures(),
        rule in rules(),
        eta in prop_oneof![0.001..1.0f64, 1.0..200.0f64],
        kappa in 0.1..10.0f64,
    ) {
        let cfg = config(rule, arch, output, bias, eta, kappa);
        let mut agent = play_to_last(cfg, &xs, &acts);
        let (x, a) = (xs.last().unwrap().clone(), *acts.last().unwrap());
        let q_prev = q_of(&mut agent, &x, a); // prev_q = updated: Q(x_{T−1}, a_{T−1}; w_{T−1})
        let delta = r - q_prev;
        let e = agent.eligibility().to_vec();
        let w0 = agent.net().params().to_vec();
        agent.end(r, None).unwrap();
        let l1: f64 = e.iter().map(|v| v.abs()).sum();
        let alpha = if l1 == 0.0 { eta } else { eta.min(1.0 / (kappa * delta.abs().max(1.0) * l1)) };
        prop_assert!(alpha <= eta);
        for (j, (&w1, (&w, &ej))) in agent.net().params().iter().zip(w0.iter().zip(&e)).enumerate() {
            let want = w + alpha * delta * ej;
            prop_assert!((w1 - want).abs() <= 1e-12 * (1.0 + want.abs()), "w[{}]: {} vs {}", j, w1, want);
        }
    }

    /// Linear nets, inputs in [0, 1], κ ≥ 1: δ keeps its sign and |δ| does not grow.
    #[test]
    fn no_overshoot_on_linear_nets(
        (xs, acts, r) in trial(),
        output_bias in any::<bool>(),
        rule in rules(),
        eta in 0.1..1000.0f64,
        kappa in 1.0..10.0f64,
    ) {
        let cfg = config(rule, Architecture::Linear, Output::Linear, output_bias, eta, kappa);
        let mut agent = play_to_last(cfg, &xs, &acts);
        let (x, a) = (xs.last().unwrap().clone(), *acts.last().unwrap());
        let before = r - q_of(&mut agent, &x, a);
        agent.end(r, None).unwrap();
        let after = r - q_of(&mut agent, &x, a);
        let tol = 1e-12 * (1.0 + r.abs());
        prop_assert!(after * before >= -tol * tol, "sign flipped: {} -> {}", before, after);
        prop_assert!(after.abs() <= before.abs() + tol, "|δ| grew: {} -> {}", before, after);
    }
}

#[test]
fn a_fixed_large_step_overshoots_where_obgd_does_not() {
    // One-step trials re-applied: Q = w·x + b on x = (1, 1, 1, 1), ‖∇Q‖² = 5.
    let x = [1.0; N_IN];
    for (step_size, flips) in [(StepSize::Fixed, true), (StepSize::Obgd, false)] {
        let cfg = AgentConfig {
            step_size,
            ..config(
                Rule::Mcql,
                Architecture::Linear,
                Output::Linear,
                true,
                1.0,
                1.0,
            )
        };
        let mut agent = Agent::new(cfg, 1).unwrap();
        let mut deltas = Vec::new();
        for _ in 0..4 {
            deltas.push(2.0 - q_of(&mut agent, &x, 0));
            agent.begin(&x, 0.0, Some(0)).unwrap();
            agent.end(2.0, None).unwrap();
        }
        let flipped = deltas.windows(2).any(|d| d[0] * d[1] < 0.0);
        assert_eq!(
            flipped, flips,
            "{step_size}: δ over re-applications {deltas:?}"
        );
        if !flips {
            assert!(
                deltas.windows(2).all(|d| d[1].abs() <= d[0].abs()),
                "{deltas:?}"
            );
            assert!(
                deltas[3].abs() < deltas[0].abs(),
                "it still learns: {deltas:?}"
            );
        }
    }
}
