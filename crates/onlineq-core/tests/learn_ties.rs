//! Ties count as greedy (§3.1: λ is set to 0 only after a *non-greedy* action): an action that
//! achieves max_a Q(x_t, a) is greedy even if another action ties with it and comes first, so
//! standard Q-learning cuts no trace there. On a tiny net whose two action networks are equal,
//! every Q ties; standard's target max_a Q then equals the chosen action's Q, and with no cut
//! standard and MCQ-L must learn the same weights. Were greedy "the first argmax"
//! (`greedy_action`), forcing action 1 would cut standard's trace and the weights would differ.

use onlineq_core::learn::{Mode, Rule};

mod common;

use common::*;

/// Both action networks equal: Q(x, 0) == Q(x, 1) for every x.
const TIED: [f64; 8] = [0.8, 0.8, 0.2, 0.2, 1.5, 1.5, -0.3, -0.3];

/// A trial of `xs` with action 1 forced throughout; returns the final weights and whether each
/// selection was reported greedy.
fn run(rule: Rule, mode: Mode, xs: &[f64]) -> (Vec<f64>, Vec<bool>) {
    let mut agent = tiny_agent(rule, mode);
    agent.set_params(&TIED).unwrap();
    let mut greedy = vec![];
    agent.begin(&[xs[0]], 0.0, Some(1)).unwrap();
    greedy.push(agent.last_greedy());
    for &x in &xs[1..] {
        agent.step(0.0, &[x], 0.0, Some(1)).unwrap();
        greedy.push(agent.last_greedy());
    }
    agent.end(1.0, None).unwrap();
    (agent.net().params().to_vec(), greedy)
}

#[test]
fn a_tied_maximiser_that_is_not_the_first_is_greedy_and_cuts_no_trace() {
    assert_eq!(q(&TIED, 0.5, 0), q(&TIED, 0.5, 1), "the premise: Q ties");
    // On-line, the weights of action 1 move after the first update, so only the selections at
    // t = 0 and t = 1 (both made with w_0) are sure ties: a two-step trial.
    let xs_online = [0.5, -1.0];
    // In replay the weights stay w_0 throughout the trial: every selection ties.
    let xs_replay = [0.5, -1.0, 1.7, 0.3];
    for (mode, xs) in [
        (Mode::Online, &xs_online[..]),
        (Mode::Replay, &xs_replay[..]),
    ] {
        let (standard, greedy) = run(Rule::Standard, mode, xs);
        assert!(
            greedy.iter().all(|&g| g),
            "{mode}: ties are greedy: {greedy:?}"
        );
        let (mcql, _) = run(Rule::Mcql, mode, xs);
        assert_close(&standard, &mcql, &format!("{mode}: standard == mcql"));
        // The run learned something, and the second step's trace reached w_0's action-1 weights.
        assert!((standard[5] - TIED[5]).abs() > 1e-3, "{mode}: {standard:?}");
    }
}
