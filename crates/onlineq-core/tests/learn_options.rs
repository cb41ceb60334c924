//! The options beyond the paper worked out by hand on the tiny net of `common/mod.rs` (closed-form
//! Q and ∇Q, not the library's network code): Expected SARSA(λ) on-line and in replay, replay with
//! momentum, replay with frozen targets, summed and repeated replay, ObGD steps, and
//! `prev_q = updated`.

use onlineq_core::learn::{
    AgentConfig, Mode, Policy, PrevQ, ReplayTargets, ReplayUpdates, Rule, StepSize,
};

mod common;

use common::*;

/// Boltzmann probabilities of eq. 15 for the tiny net's two actions.
fn boltzmann(p: &[f64; 8], x: f64, t: f64) -> [f64; 2] {
    let (a, b) = ((q(p, x, 0) / t).exp(), (q(p, x, 1) / t).exp());
    [a / (a + b), b / (a + b)]
}

/// ε-greedy probabilities: ε/2 each, plus 1 − ε on the greedy action.
fn eps_greedy(p: &[f64; 8], x: f64, eps: f64) -> [f64; 2] {
    let mut pi = [eps / 2.0; 2];
    pi[greedy(p, x)] += 1.0 - eps;
    pi
}

fn expected_v(p: &[f64; 8], x: f64, pi: [f64; 2]) -> f64 {
    pi[0] * q(p, x, 0) + pi[1] * q(p, x, 1)
}

fn l1(e: &[f64; 8]) -> f64 {
    e.iter().map(|v| v.abs()).sum()
}

fn close(got: &[f64], want: &[f64], tol: f64, what: &str) {
    for j in 0..got.len() {
        assert!(
            (got[j] - want[j]).abs() <= tol,
            "{what}[{j}]: got {} want {}",
            got[j],
            want[j]
        );
    }
}

const T: f64 = 0.5;

/// Feeds the scripted trial (forced actions) at temperature `T`, ending it with `end`.
fn play(cfg: AgentConfig, end: Option<(f64, Policy)>) -> onlineq_core::learn::Agent {
    let mut agent = tiny_agent_with(cfg);
    agent.begin(&[XS[0]], T, Some(AS[0])).unwrap();
    for t in 1..3 {
        agent.step(RS[t - 1], &[XS[t]], T, Some(AS[t])).unwrap();
    }
    let x_end = end.map(|(x, _)| [x]);
    let boot = end.map(|(_, p)| p);
    agent
        .end(RS[2], x_end.as_ref().map(|x| (&x[..], boot.unwrap())))
        .unwrap();
    agent
}

#[test]
fn expected_sarsa_online_by_hand() {
    let x_last = -0.4;
    let agent = play(
        tiny_config(Rule::Expected, Mode::Online),
        Some((x_last, Policy::EpsilonGreedy(0.3))),
    );
    // Fig. 1 with V_t = Σ_a π(a|x_t) Q(x_t, a), π = eq. 15 at T with w_{t−1}; never cut.
    let mut w = P0;
    let mut e = grad(&w, XS[0], AS[0]);
    let mut q_prev = q(&w, XS[0], AS[0]);
    for t in 1..3 {
        let v = expected_v(&w, XS[t], boltzmann(&w, XS[t], T));
        let q_t = q(&w, XS[t], AS[t]);
        axpy(&mut w, ETA * (RS[t - 1] + GAMMA * v - q_prev), &e);
        e = scaled_sum(1.0, &grad(&w, XS[t], AS[t]), GAMMA * LAM, &e);
        q_prev = q_t;
    }
    // bootstrapped end: V(x) = Σ_a π_ε(a|x) Q(x, a), no draw
    let v_end = expected_v(&w, x_last, eps_greedy(&w, x_last, 0.3));
    axpy(&mut w, ETA * (RS[2] + GAMMA * v_end - q_prev), &e);
    assert_close(agent.net().params(), &w, "expected on-line");
    // ... and it is neither MCQ-L's nor standard's update on this script.
    for rule in [Rule::Mcql, Rule::Standard] {
        let other = play(
            tiny_config(rule, Mode::Online),
            Some((x_last, Policy::Boltzmann(0.0))),
        );
        assert!(
            (other.net().params()[4] - w[4]).abs() > 1e-6,
            "{rule} coincides with expected"
        );
    }
}

#[test]
fn expected_sarsa_replay_by_hand() {
    let agent = play(tiny_config(Rule::Expected, Mode::Replay), None);
    // π_t stored at selection (weights P0 throughout the trial: nothing is learnt before end).
    let pis: Vec<[f64; 2]> = XS.iter().map(|&x| boltzmann(&P0, x, T)).collect();
    let mut w = P0;
    let mut target = RS[2];
    for t in (0..3).rev() {
        if t < 2 {
            // eq. 7 with V_{t+1} = Σ_a π_{t+1}(a) Q(x_{t+1}, a), current weights, λ_t = λ
            let v1 = expected_v(&w, XS[t + 1], pis[t + 1]);
            target = RS[t] + GAMMA * ((1.0 - LAM) * v1 + LAM * target);
        }
        let c = ETA * (target - q(&w, XS[t], AS[t]));
        let g = grad(&w, XS[t], AS[t]);
        axpy(&mut w, c, &g); // eq. 6
    }
    assert_close(agent.net().params(), &w, "expected replay");
}

#[test]
fn replay_with_momentum_by_hand() {
    let mu = 0.5;
    for rule in [Rule::Mcql, Rule::Qlambda] {
        let cfg = AgentConfig {
            momentum: mu,
            ..tiny_config(rule, Mode::Replay)
        };
        // Two trials: the velocity starts at 0 in each.
        let mut agent = tiny_agent_with(cfg);
        let mut w = P0;
        for _trial in 0..2 {
            agent.begin(&[XS[0]], T, Some(AS[0])).unwrap();
            for t in 1..3 {
                agent.step(RS[t - 1], &[XS[t]], T, Some(AS[t])).unwrap();
            }
            agent.end(RS[2], None).unwrap();
            let mut v = [0.0; 8];
            let mut target = RS[2];
            for t in (0..3).rev() {
                if t < 2 {
                    let v1 = match rule {
                        Rule::Mcql => q(&w, XS[t + 1], AS[t + 1]),
                        _ => max_q(&w, XS[t + 1]),
                    };
                    target = RS[t] + GAMMA * ((1.0 - LAM) * v1 + LAM * target);
                }
                let c = ETA * (target - q(&w, XS[t], AS[t]));
                v = scaled_sum(mu, &v, c, &grad(&w, XS[t], AS[t])); // v ← μ v + η δ ∇Q
                axpy(&mut w, 1.0, &v); // w ← w + v
            }
            close(agent.net().params(), &w, 1e-13, &format!("{rule} momentum"));
        }
    }
}

#[test]
fn replay_with_frozen_targets_by_hand() {
    for rule in [Rule::Standard, Rule::Mcql, Rule::Qlambda] {
        let cfg = AgentConfig {
            replay_targets: ReplayTargets::Frozen,
            ..tiny_config(rule, Mode::Replay)
        };
        let agent = play(cfg, None);
        let greedy_at: Vec<bool> = (0..3).map(|t| greedy(&P0, XS[t]) == AS[t]).collect();
        let mut w = P0;
        let mut target = RS[2];
        for t in (0..3).rev() {
            if t < 2 {
                // every value inside eq. 7 from the trial's final weights P0
                let v1 = match rule {
                    Rule::Mcql => q(&P0, XS[t + 1], AS[t + 1]),
                    _ => max_q(&P0, XS[t + 1]),
                };
                let lam_t = if rule == Rule::Standard && !greedy_at[t + 1] {
                    0.0
                } else {
                    LAM
                };
                target = RS[t] + GAMMA * ((1.0 - lam_t) * v1 + lam_t * target);
            }
            let c = ETA * (target - q(&w, XS[t], AS[t])); // Q_t, ∇Q_t: current weights
            let g = grad(&w, XS[t], AS[t]);
            axpy(&mut w, c, &g);
        }
        assert_close(agent.net().params(), &w, &format!("{rule} frozen"));
    }
}

/// One backward walk of eqs. 6–7 by hand on the scripted trial from weights `w`: the values of
/// eq. 7 from `values` (the walk's current weights when None), each update applied at once.
fn walk_by_hand(rule: Rule, w: &mut [f64; 8], values: Option<[f64; 8]>) {
    let greedy_at: Vec<bool> = (0..3).map(|t| greedy(&P0, XS[t]) == AS[t]).collect();
    let mut target = RS[2];
    for t in (0..3).rev() {
        if t < 2 {
            let p = values.unwrap_or(*w);
            let v1 = match rule {
                Rule::Mcql => q(&p, XS[t + 1], AS[t + 1]),
                _ => max_q(&p, XS[t + 1]),
            };
            let lam_t = if rule == Rule::Standard && !greedy_at[t + 1] {
                0.0
            } else {
                LAM
            };
            target = RS[t] + GAMMA * ((1.0 - lam_t) * v1 + lam_t * target);
        }
        let c = ETA * (target - q(w, XS[t], AS[t]));
        let g = grad(w, XS[t], AS[t]);
        axpy(w, c, &g);
    }
}

/// The summed update of the scripted trial by hand: every Q'_t (eq. 7), Q_t and ∇Q_t at `w`,
/// `Σ_t η (Q'_t − Q_t) ∇Q_t`.
fn summed_by_hand(rule: Rule, w: &[f64; 8]) -> [f64; 8] {
    let greedy_at: Vec<bool> = (0..3).map(|t| greedy(w, XS[t]) == AS[t]).collect();
    let mut d = [0.0; 8];
    let mut target = RS[2];
    for t in (0..3).rev() {
        if t < 2 {
            let v1 = match rule {
                Rule::Mcql => q(w, XS[t + 1], AS[t + 1]),
                _ => max_q(w, XS[t + 1]),
            };
            let lam_t = if rule == Rule::Standard && !greedy_at[t + 1] {
                0.0
            } else {
                LAM
            };
            target = RS[t] + GAMMA * ((1.0 - lam_t) * v1 + lam_t * target);
        }
        axpy(
            &mut d,
            ETA * (target - q(w, XS[t], AS[t])),
            &grad(w, XS[t], AS[t]),
        );
    }
    d
}

#[test]
fn summed_replay_by_hand_with_and_without_momentum() {
    for rule in [Rule::Standard, Rule::Mcql, Rule::Qlambda] {
        for mu in [0.0, 0.6] {
            let cfg = AgentConfig {
                replay_updates: ReplayUpdates::Summed,
                momentum: mu,
                ..tiny_config(rule, Mode::Replay)
            };
            // Two trials: the velocity carries over from the first to the second.
            let mut agent = tiny_agent_with(cfg);
            let mut w = P0;
            let mut v = [0.0; 8];
            for trial in 0..2 {
                agent.begin(&[XS[0]], T, Some(AS[0])).unwrap();
                for t in 1..3 {
                    agent.step(RS[t - 1], &[XS[t]], T, Some(AS[t])).unwrap();
                }
                let before = agent.updates();
                agent.end(RS[2], None).unwrap();
                assert_eq!(
                    agent.updates() - before,
                    3,
                    "one application of eq. 6 per pair"
                );
                v = scaled_sum(mu, &v, 1.0, &summed_by_hand(rule, &w)); // v ← μ v + Σ Δw
                axpy(&mut w, 1.0, &v); // w ← w + v
                close(
                    agent.net().params(),
                    &w,
                    1e-13,
                    &format!("{rule} summed μ = {mu}, trial {trial}"),
                );
            }
        }
    }
}

#[test]
fn repeated_replay_by_hand() {
    for rule in [Rule::Standard, Rule::Mcql, Rule::Qlambda] {
        for targets in [ReplayTargets::Current, ReplayTargets::Frozen] {
            let cfg = AgentConfig {
                replay_passes: 3,
                replay_targets: targets,
                ..tiny_config(rule, Mode::Replay)
            };
            let agent = play(cfg, None);
            assert_eq!(agent.updates(), 9, "3 passes of 3 pairs");
            let mut w = P0;
            for _pass in 0..3 {
                let frozen = (targets == ReplayTargets::Frozen).then_some(w);
                walk_by_hand(rule, &mut w, frozen);
            }
            close(
                agent.net().params(),
                &w,
                1e-13,
                &format!("{rule} 3 passes {targets}"),
            );
        }
    }
}

#[test]
fn obgd_steps_by_hand() {
    let eta = 40.0; // large, so that the bound binds
    let kappa = 2.0;
    let cfg = AgentConfig {
        eta,
        kappa,
        step_size: StepSize::Obgd,
        ..tiny_config(Rule::Mcql, Mode::Online)
    };
    let agent = play(cfg, None);
    let mut w = P0;
    let mut e = grad(&w, XS[0], AS[0]);
    let mut q_prev = q(&w, XS[0], AS[0]);
    let mut bound_bound = 0;
    let mut step = |w: &mut [f64; 8], e: &[f64; 8], delta: f64| {
        let alpha = eta.min(1.0 / (kappa * delta.abs().max(1.0) * l1(e)));
        assert!(alpha <= eta);
        bound_bound += usize::from(alpha < eta);
        axpy(w, alpha * delta, e);
    };
    for t in 1..3 {
        let q_t = q(&w, XS[t], AS[t]);
        step(&mut w, &e, RS[t - 1] + GAMMA * q_t - q_prev);
        e = scaled_sum(1.0, &grad(&w, XS[t], AS[t]), GAMMA * LAM, &e);
        q_prev = q_t;
    }
    step(&mut w, &e, RS[2] - q_prev);
    assert_eq!(bound_bound, 3, "the ObGD bound must bind on this script");
    close(agent.net().params(), &w, 1e-12, "obgd");
}

#[test]
fn prev_q_updated_by_hand() {
    // MCQ-L (Fig. 1) and Q(λ) (Fig. 2): Q_{t−1} (and M_{t−1}) recomputed with w_{t−1}.
    let cfg = |rule| AgentConfig {
        prev_q: PrevQ::Updated,
        ..tiny_config(rule, Mode::Online)
    };
    let agent = play(cfg(Rule::Mcql), None);
    let mut w = P0;
    let mut e = grad(&w, XS[0], AS[0]);
    let mut q_prev = q(&w, XS[0], AS[0]);
    for t in 1..3 {
        let q_t = q(&w, XS[t], AS[t]); // selection-time Q_t (w_{t−1}), eq. 9's target
        axpy(&mut w, ETA * (RS[t - 1] + GAMMA * q_t - q_prev), &e);
        e = scaled_sum(1.0, &grad(&w, XS[t], AS[t]), GAMMA * LAM, &e);
        q_prev = q(&w, XS[t], AS[t]); // the same Q_t with w_t
    }
    axpy(&mut w, ETA * (RS[2] - q_prev), &e);
    assert_close(agent.net().params(), &w, "mcql updated");

    let agent = play(cfg(Rule::Qlambda), None);
    let mut w = P0;
    let mut e = [0.0; 8];
    let mut g_prev = grad(&w, XS[0], AS[0]);
    let (mut q_prev, mut m_prev) = (q(&w, XS[0], AS[0]), max_q(&w, XS[0]));
    for t in 1..3 {
        let m_t = max_q(&w, XS[t]);
        let target = RS[t - 1] + GAMMA * m_t;
        let dw = scaled_sum(target - q_prev, &g_prev, target - m_prev, &e);
        axpy(&mut w, ETA, &dw);
        e = scaled_sum(GAMMA * LAM, &e, GAMMA * LAM, &g_prev);
        g_prev = grad(&w, XS[t], AS[t]);
        q_prev = q(&w, XS[t], AS[t]); // with w_t
        m_prev = max_q(&w, XS[t]); // with w_t
    }
    let dw = scaled_sum(RS[2] - q_prev, &g_prev, RS[2] - m_prev, &e);
    axpy(&mut w, ETA, &dw);
    assert_close(agent.net().params(), &w, "qlambda updated");
    // and it differs from the printed algorithm
    let printed = play(tiny_config(Rule::Qlambda, Mode::Online), None);
    assert!((printed.net().params()[4] - w[4]).abs() > 1e-9);
}
