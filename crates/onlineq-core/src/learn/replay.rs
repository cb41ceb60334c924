//! Lin's backward replay (eqs. 6–7): store the trial's state-action pairs, then at the end of the
//! trial replay them in reverse order, each as a supervised update towards its return estimate.
//!
//! Nothing is learnt during the trial. The buffers are reused across trials (cleared, never
//! freed); they are preallocated for [`INITIAL_STEPS`] steps and grow only when a trial is
//! longer than every trial before it.
//!
//! Beyond the paper: momentum on the replayed updates (§6.2's proposal), eq. 7's values from the
//! weights the trial ended with (`replay_targets = frozen`), Expected SARSA's target, the trial's
//! updates summed and applied once (`replay_updates = summed`, §6.2's "supervised learning") and
//! the backward replay repeated (`replay_passes`, Lin's lessons replayed more than once).

use crate::learn::config::{AgentConfig, ReplayTargets, ReplayUpdates, Rule};
use crate::learn::net::QNet;
use crate::learn::online::{expected_q, max_q, Selection};
use crate::learn::traces;

/// Number of steps the replay buffers hold before they first need to grow (the robot's trials
/// time out after 200 steps, §5.2).
pub(crate) const INITIAL_STEPS: usize = 256;

/// The backward-replay learner.
///
/// # References
/// §3.1 eqs. 6–7; §3.1 (λ zeroed after non-greedy actions for standard Q-learning); §6.2
/// (momentum).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Replay {
    rule: Rule,
    eta: f64,
    gamma: f64,
    lam: f64,
    n_inputs: usize,
    n_actions: usize,
    targets: ReplayTargets,
    /// Sequential (eq. 6 per pair) or summed (one step on the trial's summed error).
    updates: ReplayUpdates,
    /// Backward replays per trial (sequential only).
    passes: usize,
    /// Σ_t η (Q'_t − Q_t) ∇Q_t of the trial (`summed` only; empty otherwise).
    sum: Vec<f64>,
    /// μ of the momentum, and the velocity v (empty when μ = 0: eq. 6 as printed). Sequential:
    /// v = 0 at the start of each backward pass; summed: v carries over from trial to trial
    /// (the momentum of supervised learning across epochs, §6.2).
    momentum: f64,
    velocity: Vec<f64>,
    /// States x_0 … x_{T−1}, one row of `n_inputs` each.
    xs: Vec<f64>,
    /// Actions a_0 … a_{T−1}.
    actions: Vec<usize>,
    /// Payoffs r_0 … r_{T−1} (r_t follows x_t; filled one step behind `actions`).
    rewards: Vec<f64>,
    /// Whether a_t was greedy at its selection.
    greedy: Vec<bool>,
    /// π(· | x_t) a_t was drawn with, one row of `n_actions` each (`expected` only).
    pis: Vec<f64>,
    /// V(x_t) with the trial's final weights (`replay_targets = frozen`), t = 0 … T−1.
    frozen: Vec<f64>,
    /// Scratch for ∇Q_t.
    g: Vec<f64>,
    /// Scratch for Q(x_{t+1}, ·).
    q: Vec<f64>,
}

impl Replay {
    /// A learner for a network of `n_params` weights.
    pub(crate) fn new(cfg: &AgentConfig, net: &QNet) -> Replay {
        let expected = cfg.rule == Rule::Expected;
        let frozen = cfg.replay_targets == ReplayTargets::Frozen;
        Replay {
            rule: cfg.rule,
            eta: cfg.eta,
            gamma: cfg.gamma,
            lam: cfg.lam,
            n_inputs: cfg.n_inputs,
            n_actions: cfg.n_actions,
            targets: cfg.replay_targets,
            updates: cfg.replay_updates,
            passes: cfg.replay_passes,
            sum: if cfg.replay_updates == ReplayUpdates::Summed {
                vec![0.0; net.n_params()]
            } else {
                Vec::new()
            },
            momentum: cfg.momentum,
            velocity: if cfg.momentum > 0.0 {
                vec![0.0; net.n_params()]
            } else {
                Vec::new()
            },
            xs: Vec::with_capacity(INITIAL_STEPS * cfg.n_inputs),
            actions: Vec::with_capacity(INITIAL_STEPS),
            rewards: Vec::with_capacity(INITIAL_STEPS),
            greedy: Vec::with_capacity(INITIAL_STEPS),
            pis: Vec::with_capacity(if expected {
                INITIAL_STEPS * cfg.n_actions
            } else {
                0
            }),
            frozen: Vec::with_capacity(if frozen { INITIAL_STEPS } else { 0 }),
            g: vec![0.0; net.support_len()],
            q: vec![0.0; cfg.n_actions],
        }
    }

    /// Number of state-action pairs stored in the current trial.
    pub(crate) fn len(&self) -> usize {
        self.actions.len()
    }

    #[inline(always)]
    fn record(&mut self, sel: &Selection) {
        self.xs.extend_from_slice(sel.x);
        self.actions.push(sel.action);
        self.greedy.push(sel.greedy);
        if self.rule == Rule::Expected {
            self.pis
                .extend_from_slice(sel.pi.expect("expected: π of the selection"));
        }
    }

    /// The first state of a trial: forget the previous trial and store (x_0, a_0).
    pub(crate) fn begin(&mut self, sel: &Selection) {
        self.xs.clear();
        self.actions.clear();
        self.rewards.clear();
        self.greedy.clear();
        self.pis.clear();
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
    ///
    /// Sequential: `replay_passes` backward walks of eqs. 6–7, each exactly the walk of one
    /// replay (v = 0 and, with frozen targets, the values of eq. 7 taken at the weights the
    /// pass starts from). Summed: one walk at the trial's end weights, its updates summed and
    /// applied once (T updates counted: one application of eq. 6 per pair).
    pub(crate) fn end(&mut self, net: &mut QNet, reward: f64, v_next: f64) -> u64 {
        self.rewards.push(reward);
        if self.updates == ReplayUpdates::Summed {
            self.sum.fill(0.0);
            self.walk(net, v_next);
            if self.velocity.is_empty() {
                traces::add_scaled(net.params_mut(), 1.0, &self.sum); // w ← w + Σ_t Δw_t
            } else {
                // Supervised momentum across trials (the trial is one epoch of its training
                // set): v ← μ v + Σ_t Δw_t, w ← w + v; v is never reset between trials.
                traces::momentum_step(
                    net.params_mut(),
                    &mut self.velocity,
                    self.momentum,
                    &self.sum,
                );
            }
            return self.len() as u64;
        }
        for _ in 0..self.passes {
            self.velocity.fill(0.0); // momentum: v = 0 at the start of each backward pass
            self.walk(net, v_next);
        }
        (self.len() * self.passes) as u64
    }

    /// One backward walk t = T−1 … 0 of eqs. 6–7: each pair's update applied at once
    /// (sequential), or added to `sum` with the weights left as they are (summed: every Q'_t,
    /// Q_t and ∇Q_t then comes from the trial's end weights, so the frozen and current targets
    /// coincide).
    fn walk(&mut self, net: &mut QNet, v_next: f64) {
        let Replay {
            rule,
            eta,
            gamma,
            lam,
            n_inputs,
            n_actions,
            targets,
            updates,
            passes: _,
            sum,
            momentum,
            velocity,
            xs,
            actions,
            rewards,
            greedy,
            pis,
            frozen,
            g,
            q,
        } = self;
        let (rule, eta, gamma, lam, mu) = (*rule, *eta, *gamma, *lam, *momentum);
        let (n_in, n_a) = (*n_inputs, *n_actions);
        let n = actions.len();
        let stored = |t: usize| StoredState {
            x: &xs[t * n_in..(t + 1) * n_in],
            action: actions[t],
            pi: if rule == Rule::Expected {
                &pis[t * n_a..(t + 1) * n_a]
            } else {
                &[]
            },
        };
        let frozen_targets = *targets == ReplayTargets::Frozen;
        if frozen_targets {
            // Every value inside eq. 7 from the weights the trial ended with.
            frozen.clear();
            frozen.push(0.0); // V(x_0) never enters eq. 7
            for t in 1..n {
                frozen.push(stored(t).value(rule, net, q));
            }
        }
        // eq. 7 at t = T − 1: Q'_{T−1} = r_{T−1} + γ V(x_T), V(x_T) = 0 at a terminal state.
        let mut target = rewards[n - 1] + gamma * v_next;
        for t in (0..n).rev() {
            if t + 1 < n {
                // eq. 7: V_{t+1} with the current weights (already updated by pair t + 1), or
                // with the trial's final weights (frozen).
                let v1 = if frozen_targets {
                    frozen[t + 1]
                } else {
                    stored(t + 1).value(rule, net, q)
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
            let c = eta * (target - q_t);
            if *updates == ReplayUpdates::Summed {
                // eq. 6 at the end weights, summed: Σ_t η (Q'_t − Q_t) ∇Q_t
                traces::add_scaled_compact(sum, &support, c, g);
            } else if velocity.is_empty() {
                traces::add_scaled_compact(net.params_mut(), &support, c, g); // eq. 6
            } else {
                // eq. 6 with momentum: v ← μ v + η (Q'_t − Q_t) ∇Q_t, w ← w + v (§6.2)
                traces::momentum_update(net.params_mut(), velocity, mu, c, &support, g);
            }
        }
    }
}

/// One stored step of the trial: its state, action and (expected) the π the action was drawn
/// with.
struct StoredState<'a> {
    x: &'a [f64],
    action: usize,
    pi: &'a [f64],
}

impl StoredState<'_> {
    /// `V(x_t)` with the current weights of `net`: `Q(x_t, a_t)` (MCQ-L, eq. 9),
    /// `Σ_a π_t(a) Q(x_t, a)` with the stored π (expected), `max_a Q(x_t, a)` (standard, Q(λ),
    /// eq. 7). `q` is scratch for `Q(x_t, ·)`.
    #[inline(always)]
    fn value(&self, rule: Rule, net: &QNet, q: &mut [f64]) -> f64 {
        match rule {
            Rule::Mcql => net.value(self.x, self.action), // eq. 9's Q_{t+1}
            Rule::Expected => {
                net.forward(self.x, q);
                expected_q(self.pi, q)
            }
            Rule::Standard | Rule::Qlambda => {
                net.forward(self.x, q);
                max_q(q) // eq. 7: max_a Q_{t+1}
            }
        }
    }
}
