//! Single transitions of every rule worked out by hand from the equations, on a 1-input,
//! 1-hidden, 2-action net (separate networks) whose Q and ∇Q are written out in closed form
//! (`common/mod.rs`).

use onlineq_core::learn::{Mode, Rule};

mod common;

use common::*;

#[test]
fn script_has_greedy_and_non_greedy_actions() {
    // The premises the hand computations below rely on.
    let g: Vec<bool> = (0..3).map(|t| greedy(&P0, XS[t]) == AS[t]).collect();
    assert!(g.contains(&true) && g.contains(&false), "{g:?}");
}

#[test]
fn mcql_online_first_transitions_by_hand() {
    let mut agent = tiny_agent(Rule::Mcql, Mode::Online);
    agent.begin(&[XS[0]], 0.0, Some(AS[0])).unwrap();
    // Fig. 1 steps 1, 5, 6: e_0 = ∇Q_0.
    let mut w = P0;
    let mut e = grad(&w, XS[0], AS[0]);
    assert_close(agent.eligibility(), &e, "e_0");
    assert_close(agent.net().params(), &P0, "no update at t = 0");
    let mut q_prev = q(&w, XS[0], AS[0]);
    for t in 1..3 {
        agent.step(RS[t - 1], &[XS[t]], 0.0, Some(AS[t])).unwrap();
        // eq. 9 / Fig. 1 step 4 with Q_t computed by w_{t−1}.
        let q_t = q(&w, XS[t], AS[t]);
        axpy(&mut w, ETA * (RS[t - 1] + GAMMA * q_t - q_prev), &e);
        // Fig. 1 steps 5–6 with w_t.
        e = scaled_sum(1.0, &grad(&w, XS[t], AS[t]), GAMMA * LAM, &e);
        q_prev = q_t;
        assert_close(agent.net().params(), &w, &format!("w_{t}"));
        assert_close(agent.eligibility(), &e, &format!("e_{t}"));
    }
    agent.end(RS[2], None).unwrap();
    axpy(&mut w, ETA * (RS[2] - q_prev), &e); // terminal: Q = 0
    assert_close(agent.net().params(), &w, "w_end");
    assert_eq!(agent.updates(), 3);
}

#[test]
fn standard_online_uses_max_and_cuts_the_trace_after_a_non_greedy_action() {
    let mut agent = tiny_agent(Rule::Standard, Mode::Online);
    agent.begin(&[XS[0]], 0.0, Some(AS[0])).unwrap();
    let mut w = P0;
    let mut e = grad(&w, XS[0], AS[0]);
    let mut q_prev = q(&w, XS[0], AS[0]);
    assert_eq!(agent.last_greedy(), greedy(&P0, XS[0]) == AS[0]);
    let mut cuts = 0;
    for t in 1..3 {
        let is_greedy = greedy(&w, XS[t]) == AS[t];
        cuts += usize::from(!is_greedy);
        let v = max_q(&w, XS[t]); // eq. 5: max_a Q_t
        let q_t = q(&w, XS[t], AS[t]);
        agent.step(RS[t - 1], &[XS[t]], 0.0, Some(AS[t])).unwrap();
        assert_eq!(agent.last_greedy(), is_greedy, "t={t}");
        axpy(&mut w, ETA * (RS[t - 1] + GAMMA * v - q_prev), &e);
        let decay = if is_greedy { GAMMA * LAM } else { 0.0 }; // §3.1 λ cut
        e = scaled_sum(1.0, &grad(&w, XS[t], AS[t]), decay, &e);
        q_prev = q_t;
        assert_close(agent.net().params(), &w, &format!("w_{t}"));
        assert_close(agent.eligibility(), &e, &format!("e_{t}"));
    }
    assert!(cuts > 0, "the script must exercise the λ cut");
    agent.end(RS[2], None).unwrap();
    axpy(&mut w, ETA * (RS[2] - q_prev), &e);
    assert_close(agent.net().params(), &w, "w_end");
}

#[test]
fn qlambda_online_fig2_by_hand() {
    let mut agent = tiny_agent(Rule::Qlambda, Mode::Online);
    agent.begin(&[XS[0]], 0.0, Some(AS[0])).unwrap();
    // Fig. 2 steps 1, 5, 6 at t = 0: e_0 = 0, g_0 = ∇Q_0 stored.
    let mut w = P0;
    let mut e = [0.0; 8];
    let mut g_prev = grad(&w, XS[0], AS[0]);
    let mut q_prev = q(&w, XS[0], AS[0]);
    let mut m_prev = max_q(&w, XS[0]);
    assert_close(agent.eligibility(), &e, "e_0");
    for t in 1..3 {
        let m_t = max_q(&w, XS[t]);
        let q_t = q(&w, XS[t], AS[t]);
        agent.step(RS[t - 1], &[XS[t]], 0.0, Some(AS[t])).unwrap();
        // eq. 12 / Fig. 2 step 4.
        let target = RS[t - 1] + GAMMA * m_t;
        let dw = scaled_sum(target - q_prev, &g_prev, target - m_prev, &e);
        axpy(&mut w, ETA, &dw);
        // Fig. 2 step 5, then step 6 with w_t.
        e = scaled_sum(GAMMA * LAM, &e, GAMMA * LAM, &g_prev);
        g_prev = grad(&w, XS[t], AS[t]);
        q_prev = q_t;
        m_prev = m_t;
        assert_close(agent.net().params(), &w, &format!("w_{t}"));
        assert_close(agent.eligibility(), &e, &format!("e_{t}"));
    }
    agent.end(RS[2], None).unwrap();
    let dw = scaled_sum(RS[2] - q_prev, &g_prev, RS[2] - m_prev, &e);
    axpy(&mut w, ETA, &dw);
    assert_close(agent.net().params(), &w, "w_end");
    assert_eq!(agent.updates(), 3);
}

#[test]
fn bootstrap_replaces_the_terminal_zero() {
    // Standard and Q(λ) bootstrap with γ max_a Q(x, ·); MCQ-L at T = 0 picks the greedy a'.
    // In replay, Q'_{T−1} = r + γ V(x) with the weights of the trial (eq. 7).
    for mode in [Mode::Online, Mode::Replay] {
        for rule in [Rule::Standard, Rule::Mcql, Rule::Qlambda] {
            let mut agent = tiny_agent(rule, mode);
            let mut plain = tiny_agent(rule, mode);
            for a in [&mut agent, &mut plain] {
                a.begin(&[XS[0]], 0.0, Some(AS[0])).unwrap();
                a.step(RS[0], &[XS[1]], 0.0, Some(AS[1])).unwrap();
            }
            let w: [f64; 8] = agent.net().params().try_into().unwrap();
            let x_last = -0.4;
            let v = max_q(&w, x_last);
            agent.end(0.3, Some((&[x_last], 0.0.into()))).unwrap();
            plain.end(0.3 + GAMMA * v, None).unwrap();
            let what = format!("{rule} {mode}");
            assert_close(agent.net().params(), plain.net().params(), &what);
        }
    }
}

#[test]
fn mcql_bootstrap_uses_a_boltzmann_drawn_action() {
    use onlineq_core::learn::select_action;
    let temperature = 5.0; // near-uniform: a' is often not the greedy action
    let x_last = 1.1;
    let mut non_greedy = 0;
    for seed in 0..20 {
        for mode in [Mode::Online, Mode::Replay] {
            let mut agent = tiny_agent(Rule::Mcql, mode);
            agent.set_exploration_rng(onlineq_core::rng::Rng::from_seed(seed));
            let mut plain = agent.clone();
            for a in [&mut agent, &mut plain] {
                a.begin(&[XS[0]], 0.0, Some(AS[0])).unwrap();
            }
            let mut qx = [0.0; 2];
            agent.q_values(&[x_last], &mut qx).unwrap();
            let mut shadow = agent.exploration_rng().clone();
            let a_next = select_action(&qx, temperature, &mut shadow, &mut [0.0; 2]);
            non_greedy += usize::from(a_next != greedy(&P0, x_last));
            agent
                .end(0.3, Some((&[x_last], temperature.into())))
                .unwrap();
            plain.end(0.3 + GAMMA * qx[a_next], None).unwrap();
            assert_close(
                agent.net().params(),
                plain.net().params(),
                &format!("{mode}"),
            );
            assert_eq!(agent.exploration_rng(), &shadow, "exactly one draw for a'");
        }
    }
    assert!(non_greedy > 0, "some a' must be non-greedy");
}

/// Backward replay of the scripted trial by eqs. 6–7, written out per rule.
fn replay_by_hand(rule: Rule) -> [f64; 8] {
    let n = XS.len();
    let greedy_at: Vec<bool> = (0..n).map(|t| greedy(&P0, XS[t]) == AS[t]).collect();
    let mut w = P0;
    let mut target = RS[n - 1]; // Q'_{T−1} = r_{T−1} (terminal)
    for t in (0..n).rev() {
        if t + 1 < n {
            let v1 = match rule {
                Rule::Mcql => q(&w, XS[t + 1], AS[t + 1]),
                _ => max_q(&w, XS[t + 1]),
            };
            let lam_t = if rule == Rule::Standard && !greedy_at[t + 1] {
                0.0
            } else {
                LAM
            };
            target = RS[t] + GAMMA * ((1.0 - lam_t) * v1 + lam_t * target); // eq. 7
        }
        let q_t = q(&w, XS[t], AS[t]);
        let g = grad(&w, XS[t], AS[t]);
        axpy(&mut w, ETA * (target - q_t), &g); // eq. 6
    }
    w
}

#[test]
fn replay_by_hand_for_each_rule() {
    let mut finals = Vec::new();
    for rule in [Rule::Standard, Rule::Mcql, Rule::Qlambda] {
        let mut agent = tiny_agent(rule, Mode::Replay);
        agent.begin(&[XS[0]], 0.0, Some(AS[0])).unwrap();
        for t in 1..3 {
            agent.step(RS[t - 1], &[XS[t]], 0.0, Some(AS[t])).unwrap();
            // No learning during the trial.
            assert_eq!(agent.net().params(), &P0[..]);
            assert_eq!(agent.updates(), 0);
        }
        assert_eq!(agent.stored_pairs(), 3);
        agent.end(RS[2], None).unwrap();
        assert_eq!(agent.updates(), 3, "one update per replayed pair");
        let want = replay_by_hand(rule);
        assert_close(agent.net().params(), &want, &format!("replay {rule}"));
        finals.push(want);
    }
    // The script has a non-greedy action, so the three rules must differ here.
    assert_ne!(finals[0], finals[1]);
    assert_ne!(finals[1], finals[2]);
    assert_ne!(finals[0], finals[2]);
}
