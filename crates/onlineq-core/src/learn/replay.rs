//! Lin's backward replay (eqs. 6–7): store the trial's state-action pairs, then at the end of the
//! trial replay them in reverse order, each as a supervised update towards its return estimate.
//!
//! Nothing is learnt during the trial. The buffers are reused across trials (cleared, never
//! freed); they are preallocated for [`INITIAL_STEPS`] steps and grow only when a trial is
//! longer than every trial before it.

use crate::learn::config::{AgentConfig, Rule};
use crate::learn::net::QNet;
use crate::learn::online::{max_q, Selection};
use crate::learn::traces;

/// Number of steps the replay buffers hold before they first need to grow (the robot's trials
/// time out after 200 steps, §5.2).
pub(crate) const INITIAL_STEPS: usize = 256;

/// The backward-replay learner.
///
/// # References
/// §3.1 eqs. 6–7; §3.1 (λ zeroed after non-greedy actions for standard Q-learning).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Replay {
    rule: Rule,
    eta: f64,
    gamma: f64,
    lam: f64,
    n_inputs: usize,
    /// States x_0 … x_{T−1}, one row of `n_inputs` each.
    xs: Vec<f64>,
    /// Actions a_0 … a_{T−1}.
    actions: Vec<usize>,
    /// Payoffs r_0 … r_{T−1} (r_t follows x_t; filled one step behind `actions`).
    rewards: Vec<f64>,
    /// Whether a_t was greedy at its selection.
    greedy: Vec<bool>,
    /// Scratch for ∇Q_t.
    g: Vec<f64>,
    /// Scratch for Q(x_{t+1}, ·).
    q: Vec<f64>,
}

impl Replay {
    /// A learner for a network of `n_params` weights.
    pub(crate) fn new(cfg: &AgentConfig, net: &QNet) -> Replay {
        Replay {
            rule: cfg.rule,
            eta: cfg.eta,
            gamma: cfg.gamma,
            lam: cfg.lam,
            n_inputs: cfg.n_inputs,
            xs: Vec::with_capacity(INITIAL_STEPS * cfg.n_inputs),
            actions: Vec::with_capacity(INITIAL_STEPS),
            rewards: Vec::with_capacity(INITIAL_STEPS),
            greedy: Vec::with_capacity(INITIAL_STEPS),
            g: vec![0.0; net.support_len()],
            q: vec![0.0; cfg.n_actions],
        }
    }

    /// Number of state-action pairs stored in the current trial.
    pub(crate) fn len(&self) -> usize {
        self.actions.len()
    }

    fn record(&mut self, sel: &Selection) {
        self.xs.extend_from_slice(sel.x);
        self.actions.push(sel.action);
        self.greedy.push(sel.greedy);
    }

    /// The first state of a trial: forget the previous trial and store (x_0, a_0).
    pub(crate) fn begin(&mut self, sel: &Selection) {
        self.xs.clear();
        self.actions.clear();
        self.rewards.clear();
        self.greedy.clear();
        self.record(sel);
    }

    /// A non-terminal transition: store r_{t−1} and (x_t, a_t). No weight update (0).
    pub(crate) fn step(&mut self, reward: f64, sel: &Selection) -> u64 {
        self.rewards.push(reward);
        self.record(sel);
        0
    }

    /// The terminal transition: store the final payoff r_{T−1} and replay the trial backwards.
    /// `v_next` is the value of the state after the last pair (0 at a terminal state, or a
    /// bootstrap value). Returns the number of weight updates applied (one per pair).
    pub(crate) fn end(&mut self, net: &mut QNet, reward: f64, v_next: f64) -> u64 {
        self.rewards.push(reward);
        let Replay {
            rule,
            eta,
            gamma,
            lam,
            n_inputs,
            xs,
            actions,
            rewards,
            greedy,
            g,
            q,
        } = self;
        let (rule, eta, gamma, lam, n_in) = (*rule, *eta, *gamma, *lam, *n_inputs);
        let n = actions.len();
        // eq. 7 at t = T − 1: Q'_{T−1} = r_{T−1} + γ V(x_T), V(x_T) = 0 at a terminal state.
        let mut target = rewards[n - 1] + gamma * v_next;
        for t in (0..n).rev() {
            if t + 1 < n {
                // eq. 7: V_{t+1} with the current weights (already updated by pair t + 1).
                let x1 = &xs[(t + 1) * n_in..(t + 2) * n_in];
                let v1 = match rule {
                    Rule::Mcql => net.value(x1, actions[t + 1]), // eq. 9's Q_{t+1}
                    Rule::Standard | Rule::Qlambda => {
                        net.forward(x1, q);
                        max_q(q) // eq. 7: max_a Q_{t+1}
                    }
                };
                let lam_t = if rule == Rule::Standard && !greedy[t + 1] {
                    0.0 // §3.1: λ = 0 after a non-greedy action
                } else {
                    lam
                };
                // eq. 7: Q'_t = r_t + γ[(1 − λ_t) V_{t+1} + λ_t Q'_{t+1}]
                target = rewards[t] + gamma * ((1.0 - lam_t) * v1 + lam_t * target);
            }
            let x = &xs[t * n_in..(t + 1) * n_in];
            // Q_t and ∇Q_t (on its support: the action's network) with the current weights
            let q_t = net.value_and_gradient_compact(x, actions[t], g);
            let support = net.support(actions[t]);
            traces::add_scaled_compact(net.params_mut(), &support, eta * (target - q_t), g);
            // eq. 6
        }
        n as u64
    }
}
