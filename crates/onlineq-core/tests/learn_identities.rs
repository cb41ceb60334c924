//! Identities between the rules: §6.3 (all the rules coincide under purely greedy actions, on-line
//! and in replay; Expected SARSA too when its π is greedy, T = 0 or ε = 0), MCQ-L with λ = 0 is
//! one-step SARSA, and standard Q-learning's trace equals the eq. 5 sum restarted at every
//! non-greedy action.

use onlineq_core::learn::{
    greedy_action, Agent, AgentConfig, Architecture, Mode, Policy, QNet, Rule,
};
use onlineq_core::rng::Rng;

const N_IN: usize = 4;
const N_ACT: usize = 3;

fn config(rule: Rule, mode: Mode, arch: Architecture, lam: f64) -> AgentConfig {
    AgentConfig {
        rule,
        mode,
        architecture: arch,
        eta: 0.8,
        lam,
        gamma: 0.95,
        n_inputs: N_IN,
        n_hidden: 3,
        n_actions: N_ACT,
        init_range: 0.5,
        ..AgentConfig::default()
    }
}

/// A scripted sequence of trials: observations and payoffs (independent of any agent).
struct Script {
    trials: Vec<(Vec<[f64; N_IN]>, Vec<f64>)>,
}

fn script(seed: u64, n_trials: usize, len: usize) -> Script {
    let mut rng = Rng::from_seed(seed);
    let trials = (0..n_trials)
        .map(|_| {
            let obs = (0..len)
                .map(|_| std::array::from_fn(|_| rng.range(-1.0, 1.0)))
                .collect();
            let rewards = (0..len).map(|_| rng.range(-0.2, 0.8)).collect();
            (obs, rewards)
        })
        .collect();
    Script { trials }
}

fn greedy_of(agent: &mut Agent, x: &[f64]) -> usize {
    let mut q = [0.0; N_ACT];
    agent.q_values(x, &mut q).unwrap();
    greedy_action(&q)
}

/// Runs `agents` side by side through the script, forcing the greedy action of the first agent
/// at every step, and checks that it is greedy for all of them.
fn run_greedy(agents: &mut [Agent], s: &Script) {
    run_greedy_with(agents, s, Policy::Boltzmann(0.05));
}

/// [`run_greedy`] with the selections' policy `policy` (the expected rule's π).
fn run_greedy_with(agents: &mut [Agent], s: &Script, policy: Policy) {
    for (obs, rewards) in &s.trials {
        let a = greedy_of(&mut agents[0], &obs[0]);
        for ag in agents.iter_mut() {
            ag.begin(&obs[0], policy, Some(a)).unwrap();
            assert!(ag.last_greedy());
        }
        for t in 1..obs.len() {
            let a = greedy_of(&mut agents[0], &obs[t]);
            for ag in agents.iter_mut() {
                ag.step(rewards[t - 1], &obs[t], policy, Some(a)).unwrap();
                assert!(ag.last_greedy(), "premise: a_t greedy for every rule");
            }
        }
        for ag in agents.iter_mut() {
            ag.end(*rewards.last().unwrap(), None).unwrap();
        }
    }
}

fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / x.abs().max(y.abs()).max(1e-3))
        .fold(0.0, f64::max)
}

#[test]
fn section_6_3_rules_coincide_under_greedy_actions_online() {
    for arch in [Architecture::Separate, Architecture::Shared] {
        let s = script(1, 6, 12);
        let mut agents: Vec<Agent> = [Rule::Mcql, Rule::Standard, Rule::Qlambda]
            .iter()
            .map(|&r| Agent::new(config(r, Mode::Online, arch, 0.7), 9).unwrap())
            .collect();
        let start = agents[0].net().params().to_vec();
        run_greedy(&mut agents, &s);
        let p: Vec<&[f64]> = agents.iter().map(|a| a.net().params()).collect();
        assert_ne!(p[0], &start[..], "learning happened");
        // Fig. 1 with a_t greedy: max_a Q_t == Q_t and no cut, so bit-identical.
        assert_eq!(p[0], p[1], "{arch}: mcql vs standard");
        // Fig. 2 regroups the same sums (g + e of Fig. 2 is e of Fig. 1): equal up to rounding.
        let d = max_rel_diff(p[0], p[2]);
        assert!(d < 1e-10, "{arch}: mcql vs qlambda rel diff {d}");
    }
}

#[test]
fn section_6_3_rules_coincide_under_greedy_actions_in_replay() {
    for arch in [Architecture::Separate, Architecture::Shared] {
        let s = script(2, 6, 12);
        let mut agents: Vec<Agent> = [Rule::Mcql, Rule::Standard, Rule::Qlambda]
            .iter()
            .map(|&r| Agent::new(config(r, Mode::Replay, arch, 0.7), 9).unwrap())
            .collect();
        run_greedy(&mut agents, &s);
        let p: Vec<&[f64]> = agents.iter().map(|a| a.net().params()).collect();
        assert_eq!(
            p[1], p[2],
            "{arch}: standard vs qlambda (same eq. 7 when no cut)"
        );
        let d = max_rel_diff(p[0], p[1]);
        assert!(d < 1e-12, "{arch}: mcql vs standard rel diff {d}");
    }
}

#[test]
fn section_6_3_extends_to_expected_sarsa_when_pi_is_greedy() {
    // T = 0 or ε = 0: π is one-hot on the greedy action, so V_t = Σ π Q = max_a Q = Q_t exactly.
    let rules = [Rule::Mcql, Rule::Standard, Rule::Expected];
    for mode in [Mode::Online, Mode::Replay] {
        for policy in [Policy::Boltzmann(0.0), Policy::EpsilonGreedy(0.0)] {
            for arch in [Architecture::Separate, Architecture::Shared] {
                let s = script(5, 6, 12);
                let mut agents: Vec<Agent> = rules
                    .iter()
                    .map(|&r| Agent::new(config(r, mode, arch, 0.7), 9).unwrap())
                    .collect();
                run_greedy_with(&mut agents, &s, policy);
                let p: Vec<&[f64]> = agents.iter().map(|a| a.net().params()).collect();
                // Σ π Q with one-hot π is Q of the action taken: bit-identical to MCQ-L.
                assert_eq!(p[0], p[2], "{mode} {policy:?} {arch}: mcql vs expected");
                if mode == Mode::Online {
                    // (in replay, max_a Q with the replay's weights may leave the stored greedy
                    // action; the premise of the replay identity above)
                    assert_eq!(p[1], p[2], "{policy:?} {arch}: standard vs expected");
                }
            }
        }
    }
    // ... and with a soft π the expectation differs from the greedy value (the check can fail).
    let s = script(5, 6, 12);
    let mut soft: Vec<Agent> = [Rule::Mcql, Rule::Expected]
        .iter()
        .map(|&r| Agent::new(config(r, Mode::Online, Architecture::Separate, 0.7), 9).unwrap())
        .collect();
    run_greedy_with(&mut soft, &s, Policy::EpsilonGreedy(0.3));
    assert!(max_rel_diff(soft[0].net().params(), soft[1].net().params()) > 1e-6);
}

#[test]
fn rules_differ_once_an_exploratory_action_is_taken() {
    // The counterpart of §6.3: a single non-greedy action separates the rules.
    let x = [
        [0.3, -0.2, 0.9, 0.1],
        [-0.5, 0.4, 0.2, -0.8],
        [0.7, 0.7, -0.1, 0.0],
    ];
    let mut finals = Vec::new();
    for rule in [Rule::Mcql, Rule::Standard, Rule::Qlambda] {
        let mut ag =
            Agent::new(config(rule, Mode::Online, Architecture::Separate, 0.7), 4).unwrap();
        let a0 = greedy_of(&mut ag, &x[0]);
        ag.begin(&x[0], 0.0, Some(a0)).unwrap();
        let a1 = (greedy_of(&mut ag, &x[1]) + 1) % N_ACT;
        ag.step(0.1, &x[1], 0.0, Some(a1)).unwrap();
        assert!(!ag.last_greedy());
        let a2 = greedy_of(&mut ag, &x[2]);
        ag.step(0.2, &x[2], 0.0, Some(a2)).unwrap();
        ag.end(0.9, None).unwrap();
        finals.push(ag.net().params().to_vec());
    }
    assert!(max_rel_diff(&finals[0], &finals[1]) > 1e-6);
    assert!(max_rel_diff(&finals[0], &finals[2]) > 1e-6);
    assert!(max_rel_diff(&finals[1], &finals[2]) > 1e-6);
}

#[test]
fn mcql_with_lambda_zero_is_one_step_sarsa() {
    let s = script(3, 5, 15);
    let cfg = config(Rule::Mcql, Mode::Online, Architecture::Separate, 0.0);
    let mut agent = Agent::new(cfg.clone(), 21).unwrap();
    // One-step SARSA (eq. 9 with λ = 0) written directly on a copy of the network.
    let mut net: QNet = agent.net().clone();
    let mut g = vec![0.0; net.n_params()];
    let mut q = [0.0; N_ACT];
    let mut pick = Rng::from_seed(77);
    for (obs, rewards) in &s.trials {
        let mut a = pick.int_inclusive(0, N_ACT as u32 - 1) as usize;
        agent.begin(&obs[0], 1.0, Some(a)).unwrap();
        net.forward(&obs[0], &mut q);
        let mut q_prev = q[a];
        net.gradient(&obs[0], a, &mut g);
        for t in 1..obs.len() {
            a = pick.int_inclusive(0, N_ACT as u32 - 1) as usize;
            agent.step(rewards[t - 1], &obs[t], 1.0, Some(a)).unwrap();
            net.forward(&obs[t], &mut q);
            let delta = rewards[t - 1] + cfg.gamma * q[a] - q_prev;
            for (w, gj) in net.params_mut().iter_mut().zip(&g) {
                *w += cfg.eta * delta * gj;
            }
            q_prev = q[a];
            net.gradient(&obs[t], a, &mut g);
        }
        let r = *rewards.last().unwrap();
        agent.end(r, None).unwrap();
        let delta = r - q_prev;
        for (w, gj) in net.params_mut().iter_mut().zip(&g) {
            *w += cfg.eta * delta * gj;
        }
    }
    let d = max_rel_diff(agent.net().params(), net.params());
    assert!(d < 1e-13, "rel diff {d}");
    assert_eq!(agent.updates(), 5 * 15);
}

#[test]
fn standard_trace_is_the_eq_5_sum_restarted_at_non_greedy_actions() {
    let s = script(4, 3, 20);
    let cfg = config(Rule::Standard, Mode::Online, Architecture::Shared, 0.8);
    let gl = cfg.gamma * cfg.lam;
    let mut agent = Agent::new(cfg.clone(), 5).unwrap();
    let mut net = agent.net().clone();
    let n = net.n_params();
    let mut q = [0.0; N_ACT];
    let mut pick = Rng::from_seed(8);
    let mut non_greedy_seen = 0;
    for (obs, rewards) in &s.trials {
        // Gradients since the last non-greedy action (inclusive), for eq. 5's sum.
        let mut grads: Vec<Vec<f64>> = Vec::new();
        let mut e = vec![0.0; n];
        let mut q_prev = 0.0;
        for t in 0..obs.len() {
            net.forward(&obs[t], &mut q);
            let greedy = greedy_action(&q);
            // Mostly greedy, sometimes exploratory.
            let a = if pick.uniform() < 0.3 {
                (greedy + 1) % N_ACT
            } else {
                greedy
            };
            if t == 0 {
                agent.begin(&obs[0], 0.0, Some(a)).unwrap();
            } else {
                agent.step(rewards[t - 1], &obs[t], 0.0, Some(a)).unwrap();
                // eq. 5 with target max_a Q_t, applied to e_{t−1}.
                let delta = rewards[t - 1] + cfg.gamma * q[greedy] - q_prev;
                for (w, ej) in net.params_mut().iter_mut().zip(&e) {
                    *w += cfg.eta * delta * ej;
                }
            }
            let mut g = vec![0.0; n];
            net.gradient(&obs[t], a, &mut g);
            if a != greedy {
                grads.clear(); // λ = 0 on a non-greedy action (§3.1)
                non_greedy_seen += 1;
            }
            grads.push(g);
            // e_t = Σ_k (γλ)^{t−k} ∇Q_k over the greedy run.
            let m = grads.len();
            for j in 0..n {
                e[j] = (0..m)
                    .map(|k| gl.powi((m - 1 - k) as i32) * grads[k][j])
                    .sum();
            }
            q_prev = q[a];
            let d = max_rel_diff(agent.eligibility(), &e);
            assert!(d < 1e-12, "trace at t={t}: rel diff {d}");
        }
        let r = *rewards.last().unwrap();
        agent.end(r, None).unwrap();
        for (w, ej) in net.params_mut().iter_mut().zip(&e) {
            *w += cfg.eta * (r - q_prev) * ej;
        }
        let d = max_rel_diff(agent.net().params(), net.params());
        assert!(d < 1e-12, "weights: rel diff {d}");
    }
    assert!(non_greedy_seen >= 3, "the script must exercise the cut");
}
