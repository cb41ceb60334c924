//! On-line updating with eligibility traces: Fig. 1 (standard Q-learning and MCQ-L) and Fig. 2
//! (Q(λ)), followed step by step.
//!
//! The caller ([`crate::learn::Agent`]) performs Fig. 1/2 step 3: it computes `Q(x_t, ·)` with the
//! current weights `w_{t−1}`, selects `a_t` and hands both over as a [`Selection`]. Steps 1, 4, 5
//! and 6 happen here. Only the weights, the eligibilities, the last Q (and max Q) and, for Q(λ),
//! `∇Q_{t−1}` are kept; nothing grows with the trial length (§4).

use crate::learn::config::{AgentConfig, Rule};
use crate::learn::exploration::greedy_action;
use crate::learn::net::QNet;
use crate::learn::traces;

/// One action selection (Fig. 1/2 step 3): the state, the action chosen, `Q(x_t, ·)` computed
/// with the weights at selection time, and whether the action was greedy.
///
/// # References
/// Fig. 1 step 3, Fig. 2 step 3, eq. 15.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Selection<'a> {
    /// The state `x_t`.
    pub x: &'a [f64],
    /// The selected action `a_t`.
    pub action: usize,
    /// `Q(x_t, a)` for every action, with the weights at selection time.
    pub q: &'a [f64],
    /// `Q(x_t, a_t) == max_a Q(x_t, ·)`: the action is greedy.
    pub greedy: bool,
}

/// `max_a Q(x, a)` of a row of Q values.
///
/// # References
/// eqs. 3, 5, 12.
#[inline]
pub(crate) fn max_q(q: &[f64]) -> f64 {
    q[greedy_action(q)]
}

/// The on-line learner of Fig. 1 for standard Q-learning (eq. 5, λ cut on non-greedy actions)
/// and MCQ-L (eq. 9).
///
/// The gradient ∇Q_t is kept compact: only the entries on [`QNet::support`] of `a_t` (the
/// selected action's network, eq. 14), so one step makes a single pass over all the weights
/// (step 4 fused with the decay of step 6) and touches the selected network once more.
///
/// # References
/// Fig. 1, eqs. 5, 9, 13, 14.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Fig1 {
    rule: Rule,
    eta: f64,
    gamma: f64,
    /// γλ of eq. 13.
    decay: f64,
    /// Eligibilities e_t (one per weight, Appendix A).
    e: Vec<f64>,
    /// Scratch for the compact ∇Q_t.
    g: Vec<f64>,
    /// Q_{t−1} = Q(x_{t−1}, a_{t−1}) as computed at its selection.
    q_prev: f64,
}

impl Fig1 {
    /// A learner for `net`.
    pub(crate) fn new(cfg: &AgentConfig, net: &QNet) -> Fig1 {
        debug_assert!(cfg.rule != Rule::Qlambda);
        Fig1 {
            rule: cfg.rule,
            eta: cfg.eta,
            gamma: cfg.gamma,
            decay: cfg.gamma * cfg.lam,
            e: vec![0.0; net.n_params()],
            g: vec![0.0; net.support_len()],
            q_prev: 0.0,
        }
    }

    /// The eligibilities e_t.
    pub(crate) fn eligibility(&self) -> &[f64] {
        &self.e
    }

    /// The decay of Fig. 1 step 6 for this selection: γλ, or 0 (a cut) for standard Q-learning
    /// after a non-greedy action (§3.1, §5.2).
    fn decay_for(&self, sel: &Selection) -> f64 {
        if self.rule == Rule::Standard && !sel.greedy {
            0.0 // λ = 0 whenever a non-greedy action is performed
        } else {
            self.decay
        }
    }

    /// Fig. 1 step 5 (`g = ∇Q_t` with the current, already updated weights) and the gradient
    /// half of step 6: `e_t = g + γλ e_{t−1}`, where `e` already holds `γλ e_{t−1}`.
    fn add_gradient(&mut self, net: &QNet, sel: &Selection) {
        net.value_and_gradient_compact(sel.x, sel.action, &mut self.g); // Fig. 1 step 5
        traces::add_compact(&mut self.e, &net.support(sel.action), &self.g); // step 6, eq. 13
    }

    /// The first state of a trial (t = 0): Fig. 1 steps 1, 2, 5, 6 (step 4 is skipped at t = 0).
    pub(crate) fn begin(&mut self, net: &QNet, sel: &Selection) {
        self.e.fill(0.0); // Fig. 1 step 1: e_0 = 0
        self.add_gradient(net, sel); // Fig. 1 steps 5–6: e_0 = ∇Q_0 + γλ·0
        self.q_prev = sel.q[sel.action];
    }

    /// A non-terminal transition `(r_{t−1}, x_t, a_t)`: Fig. 1 steps 4, 5, 6. Returns the number
    /// of weight updates applied (1).
    pub(crate) fn step(&mut self, net: &mut QNet, reward: f64, sel: &Selection) -> u64 {
        let v = match self.rule {
            Rule::Standard => max_q(sel.q), // eq. 5: max_a Q(x_t, a)
            _ => sel.q[sel.action],         // eq. 9: Q_t of the action selected
        };
        // Fig. 1 step 4, w_t = w_{t−1} + η (r_{t−1} + γ V_t − Q_{t−1}) e_{t−1}, fused with the
        // decay half of step 6 (e ← γλ e_{t−1}, or 0 for a cut): one pass over the weights.
        let delta = reward + self.gamma * v - self.q_prev;
        let decay = self.decay_for(sel);
        traces::update_then_decay(net.params_mut(), &mut self.e, self.eta * delta, decay);
        self.add_gradient(net, sel); // Fig. 1 steps 5–6, with w_t
        self.q_prev = sel.q[sel.action];
        1
    }

    /// The terminal transition: Fig. 1 step 4 with `Q_t` replaced by `v_next` (0 at a terminal
    /// state, or a bootstrap value). Returns the number of weight updates applied (1).
    pub(crate) fn end(&mut self, net: &mut QNet, reward: f64, v_next: f64) -> u64 {
        let delta = reward + self.gamma * v_next - self.q_prev;
        traces::add_scaled(net.params_mut(), self.eta * delta, &self.e); // Fig. 1 step 4
        1
    }
}

/// The on-line learner of Fig. 2 for Q(λ) (eq. 12).
///
/// `∇Q_{t−1}` is stored compact with its support (the selected action's network), so steps 4
/// and 5 are one pass over the weights.
///
/// # References
/// Fig. 2, eqs. 11, 12.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Fig2 {
    eta: f64,
    gamma: f64,
    /// γλ.
    decay: f64,
    /// Eligibilities e_t = Σ_{k<t} (γλ)^{t−k} ∇Q_k (eq. 11).
    e: Vec<f64>,
    /// ∇Q_{t−1} on its support, stored between steps (§4: "the network output gradients ... are
    /// stored").
    g_prev: Vec<f64>,
    /// Where `g_prev` sits in the flat weight vector.
    supp_prev: traces::Support,
    /// Q_{t−1} as computed at its selection.
    q_prev: f64,
    /// max_a Q(x_{t−1}, a) as computed at selection of a_{t−1}.
    m_prev: f64,
}

impl Fig2 {
    /// A learner for `net`.
    pub(crate) fn new(cfg: &AgentConfig, net: &QNet) -> Fig2 {
        Fig2 {
            eta: cfg.eta,
            gamma: cfg.gamma,
            decay: cfg.gamma * cfg.lam,
            e: vec![0.0; net.n_params()],
            g_prev: vec![0.0; net.support_len()],
            supp_prev: net.support(0),
            q_prev: 0.0,
            m_prev: 0.0,
        }
    }

    /// The eligibilities e_t.
    pub(crate) fn eligibility(&self) -> &[f64] {
        &self.e
    }

    /// Fig. 2 step 6: `∇Q_t` with the current weights, kept for the next step.
    fn store_gradient(&mut self, net: &QNet, sel: &Selection) {
        net.value_and_gradient_compact(sel.x, sel.action, &mut self.g_prev);
        self.supp_prev = net.support(sel.action);
    }

    /// The first state of a trial (t = 0): Fig. 2 steps 1, 2, 5, 6.
    pub(crate) fn begin(&mut self, net: &QNet, sel: &Selection) {
        self.e.fill(0.0); // Fig. 2 step 1: e_0 = 0; step 5 at t = 0 leaves e_0 = 0 (no ∇Q_{−1})
        self.store_gradient(net, sel); // Fig. 2 step 6: ∇Q_0
        self.q_prev = sel.q[sel.action];
        self.m_prev = max_q(sel.q);
    }

    /// A non-terminal transition: Fig. 2 steps 4, 5, 6. Returns the updates applied (1).
    pub(crate) fn step(&mut self, net: &mut QNet, reward: f64, sel: &Selection) -> u64 {
        let m = max_q(sel.q); // max_a Q(x_t, a) with w_{t−1}
        self.update(net, reward, m); // Fig. 2 steps 4 and 5 (one pass)
        self.store_gradient(net, sel); // Fig. 2 step 6, with w_t
        self.q_prev = sel.q[sel.action];
        self.m_prev = m;
        1
    }

    /// The terminal transition: Fig. 2 step 4 with `max_a Q_t` replaced by `m_next` (0 at a
    /// terminal state, or a bootstrap value). Returns the updates applied (1).
    pub(crate) fn end(&mut self, net: &mut QNet, reward: f64, m_next: f64) -> u64 {
        self.update(net, reward, m_next);
        1
    }

    /// Fig. 2 step 4, `w_t = w_{t−1} + η([r + γ M_t − Q_{t−1}] ∇Q_{t−1} + [r + γ M_t − M_{t−1}]
    /// e_{t−1})` (eq. 12), fused with step 5, `e_t = γλ (e_{t−1} + ∇Q_{t−1})`.
    fn update(&mut self, net: &mut QNet, reward: f64, m: f64) {
        let target = reward + self.gamma * m;
        let c_g = self.eta * (target - self.q_prev);
        let c_e = self.eta * (target - self.m_prev);
        traces::fig2_update(
            net.params_mut(),
            &mut self.e,
            c_g,
            c_e,
            self.decay,
            &self.supp_prev,
            &self.g_prev,
        );
    }
}
