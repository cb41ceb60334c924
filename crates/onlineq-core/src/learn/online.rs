//! On-line updating with eligibility traces: Fig. 1 (standard Q-learning, MCQ-L and Expected
//! SARSA(λ)) and Fig. 2 (Q(λ)), followed step by step.
//!
//! The caller ([`crate::learn::Agent`]) performs Fig. 1/2 step 3: it computes `Q(x_t, ·)` with the
//! current weights `w_{t−1}`, selects `a_t` and hands both over as a [`Selection`]. Steps 1, 4, 5
//! and 6 happen here. Only the weights, the eligibilities, the last Q (and max Q) and, for Q(λ),
//! `∇Q_{t−1}` are kept; nothing grows with the trial length (§4).

use crate::learn::config::{AgentConfig, PrevQ, Rule, StepSize};
use crate::learn::exploration::greedy_action;
use crate::learn::net::QNet;
use crate::learn::traces;

/// One action selection (Fig. 1/2 step 3): the state, the action chosen, `Q(x_t, ·)` computed
/// with the weights at selection time, whether the action was greedy, and the probabilities it
/// was drawn with (when the rule needs them).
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
    /// π(· | x_t), the probabilities `a_t` was drawn with: `Some` for the `expected` rule only.
    pub pi: Option<&'a [f64]>,
}

/// `max_a Q(x, a)` of a row of Q values.
///
/// # References
/// eqs. 3, 5, 12.
#[inline]
pub(crate) fn max_q(q: &[f64]) -> f64 {
    q[greedy_action(q)]
}

/// `V = Σ_a π(a) Q(a)`, summed in action order: the expected value of Expected SARSA.
///
/// # References
/// eq. 10; Sutton & Barto (2018) §6.6, §12.9.
#[inline]
pub(crate) fn expected_q(pi: &[f64], q: &[f64]) -> f64 {
    pi.iter().zip(q).map(|(p, v)| p * v).sum()
}

/// The value `V_t` of the state of a selection that a single-trace rule bootstraps from: `max_a Q`
/// (standard), `Q(x_t, a_t)` (MCQ-L), or `Σ_a π(a|x_t) Q(x_t, a)` (expected).
///
/// # Panics
/// For Q(λ), or for `expected` without `sel.pi`.
#[inline]
fn state_value(rule: Rule, sel: &Selection) -> f64 {
    match rule {
        Rule::Standard => max_q(sel.q),  // eq. 5: max_a Q(x_t, a)
        Rule::Mcql => sel.q[sel.action], // eq. 9: Q_t of the action selected
        Rule::Expected => expected_q(sel.pi.expect("expected: π of the selection"), sel.q),
        Rule::Qlambda => unreachable!("Q(λ) runs Fig. 2"),
    }
}

/// The ObGD step α = min(η, 1 / (κ · max(|δ|, 1) · ‖e‖₁)) (η when ‖e‖₁ = 0).
///
/// # References
/// Elsayed, Vasan & Mahmood (2024), Algorithm 1 (ObGD).
#[inline]
pub(crate) fn obgd_step(eta: f64, kappa: f64, delta: f64, e_l1: f64) -> f64 {
    eta.min(1.0 / (kappa * delta.abs().max(1.0) * e_l1))
}

/// The on-line learner of Fig. 1 for standard Q-learning (eq. 5, λ cut on non-greedy actions),
/// MCQ-L (eq. 9) and Expected SARSA(λ).
///
/// The gradient ∇Q_t is kept compact: only the entries on [`QNet::support`] of `a_t` (the
/// selected action's network, eq. 14), so one step makes a single pass over all the weights
/// (step 4 fused with the decay of step 6) and touches the selected network once more. With
/// ObGD steps that pass also sums `‖e_t‖₁` for the next step's bound.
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
    step_size: StepSize,
    kappa: f64,
    prev_q: PrevQ,
    /// Eligibilities e_t (one per weight, Appendix A).
    e: Vec<f64>,
    /// ‖e_t‖₁ (kept up to date with ObGD steps only).
    e_l1: f64,
    /// Scratch for the compact ∇Q_t.
    g: Vec<f64>,
    /// Q_{t−1} = Q(x_{t−1}, a_{t−1}) as computed at its selection (w_{t−2}) or, with
    /// `prev_q = updated`, recomputed with w_{t−1}.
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
            step_size: cfg.step_size,
            kappa: cfg.kappa,
            prev_q: cfg.prev_q,
            e: vec![0.0; net.n_params()],
            e_l1: 0.0,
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
    /// half of step 6: `e_t = g + γλ e_{t−1}`, where `e` already holds `γλ e_{t−1}`. Returns
    /// `Q(x_t, a_t)` with the current weights.
    #[inline]
    fn add_gradient(&mut self, net: &QNet, sel: &Selection) -> f64 {
        let q = net.value_and_gradient_compact(sel.x, sel.action, &mut self.g); // Fig. 1 step 5
        traces::add_compact(&mut self.e, &net.support(sel.action), &self.g); // step 6, eq. 13
        q
    }

    /// [`Fig1::add_gradient`] for ObGD: also returns Σ|e_t| over the support of ∇Q_t.
    fn add_gradient_l1(&mut self, net: &QNet, sel: &Selection) -> (f64, f64) {
        let q = net.value_and_gradient_compact(sel.x, sel.action, &mut self.g); // Fig. 1 step 5
        let support = net.support(sel.action);
        (q, traces::add_compact_l1(&mut self.e, &support, &self.g)) // step 6, eq. 13
    }

    /// The Q_{t} to keep for the next step 4: selection-time (as printed) or recomputed with the
    /// weights just used for ∇Q_t (`prev_q = updated`).
    fn keep_q(&mut self, sel: &Selection, q_now: f64) {
        self.q_prev = match self.prev_q {
            PrevQ::Selection => sel.q[sel.action],
            PrevQ::Updated => q_now,
        };
    }

    /// The first state of a trial (t = 0): Fig. 1 steps 1, 2, 5, 6 (step 4 is skipped at t = 0).
    pub(crate) fn begin(&mut self, net: &QNet, sel: &Selection) {
        self.e.fill(0.0); // Fig. 1 step 1: e_0 = 0
                          // Fig. 1 steps 5–6: e_0 = ∇Q_0 + γλ·0
        match self.step_size {
            StepSize::Fixed => {
                self.add_gradient(net, sel);
            }
            StepSize::Obgd => self.e_l1 = self.add_gradient_l1(net, sel).1,
        }
        self.q_prev = sel.q[sel.action]; // w_{−1} is the selection's weights: no update yet
    }

    /// The step size of this update: η, or the ObGD bound for δ and ‖e_{t−1}‖₁.
    #[inline]
    fn alpha(&self, delta: f64) -> f64 {
        match self.step_size {
            StepSize::Fixed => self.eta,
            StepSize::Obgd => obgd_step(self.eta, self.kappa, delta, self.e_l1),
        }
    }

    /// A non-terminal transition `(r_{t−1}, x_t, a_t)`: Fig. 1 steps 4, 5, 6. Returns the number
    /// of weight updates applied (1).
    pub(crate) fn step(&mut self, net: &mut QNet, reward: f64, sel: &Selection) -> u64 {
        let v = state_value(self.rule, sel);
        // Fig. 1 step 4, w_t = w_{t−1} + α (r_{t−1} + γ V_t − Q_{t−1}) e_{t−1}, fused with the
        // decay half of step 6 (e ← γλ e_{t−1}, or 0 for a cut): one pass over the weights.
        let delta = reward + self.gamma * v - self.q_prev;
        let decay = self.decay_for(sel);
        let c = self.alpha(delta) * delta;
        let q_now = match self.step_size {
            StepSize::Fixed => {
                traces::update_then_decay(net.params_mut(), &mut self.e, c, decay);
                self.add_gradient(net, sel) // Fig. 1 steps 5–6, with w_t
            }
            StepSize::Obgd => {
                let support = net.support(sel.action);
                let off =
                    traces::update_then_decay_l1(net.params_mut(), &mut self.e, c, decay, &support);
                let (q, on) = self.add_gradient_l1(net, sel);
                self.e_l1 = off + on; // ‖e_t‖₁
                q
            }
        };
        self.keep_q(sel, q_now);
        1
    }

    /// The terminal transition: Fig. 1 step 4 with `Q_t` replaced by `v_next` (0 at a terminal
    /// state, or a bootstrap value). Returns the number of weight updates applied (1).
    pub(crate) fn end(&mut self, net: &mut QNet, reward: f64, v_next: f64) -> u64 {
        let delta = reward + self.gamma * v_next - self.q_prev;
        traces::add_scaled(net.params_mut(), self.alpha(delta) * delta, &self.e); // step 4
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
    prev_q: PrevQ,
    /// Eligibilities e_t = Σ_{k<t} (γλ)^{t−k} ∇Q_k (eq. 11).
    e: Vec<f64>,
    /// ∇Q_{t−1} on its support, stored between steps (§4: "the network output gradients ... are
    /// stored").
    g_prev: Vec<f64>,
    /// Where `g_prev` sits in the flat weight vector.
    supp_prev: traces::Support,
    /// Q_{t−1} as computed at its selection (or with w_{t−1}, `prev_q = updated`).
    q_prev: f64,
    /// max_a Q(x_{t−1}, a) as computed at selection of a_{t−1} (or with w_{t−1}).
    m_prev: f64,
    /// Scratch for Q(x_{t−1}, ·) with w_{t−1} (`prev_q = updated`).
    q_row: Vec<f64>,
}

impl Fig2 {
    /// A learner for `net`.
    pub(crate) fn new(cfg: &AgentConfig, net: &QNet) -> Fig2 {
        Fig2 {
            eta: cfg.eta,
            gamma: cfg.gamma,
            decay: cfg.gamma * cfg.lam,
            prev_q: cfg.prev_q,
            e: vec![0.0; net.n_params()],
            g_prev: vec![0.0; net.support_len()],
            supp_prev: net.support(0),
            q_prev: 0.0,
            m_prev: 0.0,
            q_row: vec![0.0; net.n_actions()],
        }
    }

    /// The eligibilities e_t.
    pub(crate) fn eligibility(&self) -> &[f64] {
        &self.e
    }

    /// Fig. 2 step 6: `∇Q_t` with the current weights, kept for the next step; returns `Q_t`
    /// with the current weights.
    fn store_gradient(&mut self, net: &QNet, sel: &Selection) -> f64 {
        self.supp_prev = net.support(sel.action);
        net.value_and_gradient_compact(sel.x, sel.action, &mut self.g_prev)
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
        let q_now = self.store_gradient(net, sel); // Fig. 2 step 6, with w_t
        match self.prev_q {
            PrevQ::Selection => {
                self.q_prev = sel.q[sel.action];
                self.m_prev = m;
            }
            PrevQ::Updated => {
                // Q_t and max_a Q(x_t, ·) recomputed with w_t, for the next step 4.
                net.forward(sel.x, &mut self.q_row);
                self.q_prev = q_now;
                self.m_prev = max_q(&self.q_row);
            }
        }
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
