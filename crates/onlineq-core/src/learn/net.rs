//! The Q-function networks: sigmoid multi-layer perceptrons with one hidden layer (or none), their
//! forward pass and the back-propagated output gradient ∇_w Q_t of Appendix A.
//!
//! All parameters live in one flat vector, in the order `w_hidden, b_hidden, w_out, b_out`, each
//! row-major:
//!
//! | block      | `Separate` shape | `Shared` shape | `Linear` shape |
//! |------------|------------------|----------------|----------------|
//! | `w_hidden` | (A, H, I)        | (H, I)         | —              |
//! | `b_hidden` | (A, H)           | (H)            | —              |
//! | `w_out`    | (A, H)           | (A, H)         | (A, I)         |
//! | `b_out`    | (A)              | (A)            | (A)            |
//!
//! Without biases (`bias = false`) the `b_hidden` and `b_out` blocks are absent (length 0). The
//! hidden units are always sigmoids; the output unit is a sigmoid or the identity ([`Output`]).

use crate::error::{Error, Result};
use crate::fastmath::sigmoid_in_place;
/// The parameter count of a network (defined beside the config it checks).
pub use crate::learn::config::checked_n_params;
use crate::learn::config::{Architecture, Output};
use crate::rng::Rng;

/// The logistic sigmoid f(s) = 1 / (1 + e^(−s)) used by every unit
/// ([`crate::fastmath::sigmoid`]: within a few ulp of libm's formula, vectorisable).
///
/// # References
/// eq. 16, §5.2 (f(σ) = 1/(1 + e^(−σ))).
pub use crate::fastmath::sigmoid;

/// `Σ_i w_i x_i` with four interleaved partial sums (a fixed order, so the same bits on every
/// platform and every SIMD width: lane `l` sums the elements `i ≡ l (mod 4)`, then
/// `(l0 + l1) + (l2 + l3) + tail`).
#[inline(always)]
fn dot(w: &[f64], x: &[f64]) -> f64 {
    debug_assert_eq!(w.len(), x.len());
    let mut acc = [0.0; 4];
    let (wc, xc) = (w.chunks_exact(4), x.chunks_exact(4));
    let (wr, xr) = (wc.remainder(), xc.remainder());
    for (wq, xq) in wc.zip(xc) {
        for j in 0..4 {
            acc[j] += wq[j] * xq[j];
        }
    }
    finish(acc, wr, xr)
}

/// The end of [`dot`]: `(l0 + l1) + (l2 + l3) + Σ tail`.
#[inline(always)]
fn finish(acc: [f64; 4], wr: &[f64], xr: &[f64]) -> f64 {
    let mut tail = 0.0;
    for (wi, xi) in wr.iter().zip(xr) {
        tail += wi * xi;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// Hidden units (over all networks) up to which [`QNet::forward`] batches its sigmoids.
const FAST_HIDDEN: usize = 64;

/// `o_j = b_j + w_j · x` for every hidden unit j (eq. 17), `w` row-major (len(o), len(x)).
/// Rows go in blocks of 4 (then 2, then 1) that share each load of `x`; every row keeps exactly
/// the lanes and order of [`dot`], so the bits equal `b_j + dot(w_j, x)`. Dispatched like
/// [`sigmoid_in_place`].
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))]
fn pre_activations(w: &[f64], b: &[f64], x: &[f64], o: &mut [f64]) {
    pre_activations_body(w, b, x, o);
}

/// The body of [`pre_activations`], for callers that are dispatched themselves.
#[inline(always)]
fn pre_activations_body(w: &[f64], b: &[f64], x: &[f64], o: &mut [f64]) {
    // The paper's input size gets a copy with the length known at compile time (fully unrolled);
    // the arithmetic is the same.
    if let Ok(x26) = <&[f64; 26]>::try_from(x) {
        rows_fixed::<26>(w, b, x26, o);
        return;
    }
    let n = x.len();
    let mut j = 0;
    while j + 4 <= o.len() {
        row_block::<4>(&w[j * n..(j + 4) * n], &b[j..j + 4], x, &mut o[j..j + 4]);
        j += 4;
    }
    if j + 2 <= o.len() {
        row_block::<2>(&w[j * n..(j + 2) * n], &b[j..j + 2], x, &mut o[j..j + 2]);
        j += 2;
    }
    if j < o.len() {
        row_block::<1>(&w[j * n..(j + 1) * n], &b[j..j + 1], x, &mut o[j..j + 1]);
    }
}

/// [`pre_activations`] for inputs of a length `N` known at compile time, one row at a time.
#[inline(always)]
fn rows_fixed<const N: usize>(w: &[f64], b: &[f64], x: &[f64; N], o: &mut [f64]) {
    let m4 = N - N % 4;
    for (j, (oj, row)) in o.iter_mut().zip(w.chunks_exact(N)).enumerate() {
        let row: &[f64; N] = row.try_into().expect("rows of N weights");
        let mut acc = [0.0; 4];
        let mut k = 0;
        while k < m4 {
            for l in 0..4 {
                acc[l] += row[k + l] * x[k + l];
            }
            k += 4;
        }
        *oj = b[j] + finish(acc, &row[m4..], &x[m4..]);
    }
}

/// Where the blocks of the flat parameter vector start, for [`forward_dispatched`].
#[derive(Clone, Copy)]
struct Shape {
    h_n: usize,
    separate: bool,
    off_bh: usize,
    off_wo: usize,
    off_bo: usize,
}

/// The whole batched forward pass (eqs. 16–17) as one dispatched call: every hidden
/// pre-activation, one sigmoid loop, the outputs, their sigmoids. Same numbers as the
/// unit-by-unit path.
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))]
fn forward_dispatched(params: &[f64], s: Shape, x: &[f64], q: &mut [f64]) {
    let m = s.off_wo - s.off_bh; // hidden units in all (nets × H)
    let mut o = [0.0; FAST_HIDDEN];
    let o = &mut o[..m];
    let (w_h, b_h) = (&params[..s.off_bh], &params[s.off_bh..s.off_wo]);
    pre_activations_body(w_h, b_h, x, o); // eq. 17
    crate::fastmath::sigmoid_slice(o); // eq. 16
    for (a, qa) in q.iter_mut().enumerate() {
        let k = if s.separate { a } else { 0 };
        let mut sum = params[s.off_bo + a];
        for h in 0..s.h_n {
            sum += params[s.off_wo + a * s.h_n + h] * o[k * s.h_n + h];
        }
        *qa = sum;
    }
    crate::fastmath::sigmoid_slice(q);
}

/// `R` rows of [`pre_activations`] at once: `R` four-lane accumulators, one pass over `x`.
#[inline(always)]
fn row_block<const R: usize>(w: &[f64], b: &[f64], x: &[f64], o: &mut [f64]) {
    let n = x.len();
    let m4 = n - n % 4;
    let mut acc = [[0.0; 4]; R];
    for k in (0..m4).step_by(4) {
        let xq = &x[k..k + 4];
        for (r, acc_r) in acc.iter_mut().enumerate() {
            let wq = &w[r * n + k..r * n + k + 4];
            for l in 0..4 {
                acc_r[l] += wq[l] * xq[l];
            }
        }
    }
    for (r, acc_r) in acc.into_iter().enumerate() {
        o[r] = b[r] + finish(acc_r, &w[r * n + m4..(r + 1) * n], &x[m4..]);
    }
}

/// The Q-function approximator: `A` single-output networks (`Separate`), one network with `A`
/// outputs (`Shared`), or `A` linear units on the inputs (`Linear`); sigmoid hidden units, a
/// sigmoid or linear output unit, biases or none, all weights in one flat vector.
///
/// `Q_a(x) = f_o(b_out[a] + Σ_h w_out[a,h] · f(b_hidden[·,h] + Σ_i w_hidden[·,h,i] x_i))`, where
/// `·` is `a` for `Separate` and absent for `Shared`; `Q_a(x) = f_o(b_out[a] + Σ_i w_out[a,i] x_i)`
/// for `Linear`. `f_o` is f (sigmoid) or the identity; absent biases are 0.
///
/// # References
/// §3 (one network per action or one with |A| outputs), eqs. 16–17, Appendix A.
#[derive(Clone, Debug, PartialEq)]
pub struct QNet {
    arch: Architecture,
    output: Output,
    bias: bool,
    n_inputs: usize,
    /// Hidden units per hidden layer (0 for `Linear`).
    n_hidden: usize,
    n_actions: usize,
    /// Offsets of `b_hidden`, `w_out` and `b_out` in `params` (`w_hidden` starts at 0).
    off_bh: usize,
    off_wo: usize,
    off_bo: usize,
    /// Length of a row of `w_out` (H, or I for `Linear`) and of a compact gradient.
    row: usize,
    support_len: usize,
    /// The paper's kind of network (hidden layer, biases, sigmoid output, at most
    /// [`FAST_HIDDEN`] hidden units): [`QNet::forward`] takes the batched, dispatched path.
    batched: bool,
    /// Zeros standing in for absent biases (empty when `bias`).
    zeros: Vec<f64>,
    params: Vec<f64>,
}

impl QNet {
    /// A network of the paper's kind (sigmoid output, biases) with all parameters zero.
    ///
    /// # Panics
    /// If the number of parameters overflows `usize` ([`crate::learn::AgentConfig::validate`]
    /// rejects such sizes first).
    ///
    /// # References
    /// §3, eqs. 16–17.
    pub fn new(arch: Architecture, n_inputs: usize, n_hidden: usize, n_actions: usize) -> QNet {
        QNet::with_units(arch, Output::Sigmoid, true, n_inputs, n_hidden, n_actions)
    }

    /// A network with the given output unit and biases (or none), all parameters zero.
    ///
    /// # Panics
    /// As [`QNet::new`].
    ///
    /// # References
    /// §3, eqs. 16–17; `Output::Linear`, `bias = false` and `Linear` are beyond the paper.
    pub fn with_units(
        arch: Architecture,
        output: Output,
        bias: bool,
        n_inputs: usize,
        n_hidden: usize,
        n_actions: usize,
    ) -> QNet {
        let n = checked_n_params(arch, bias, n_inputs, n_hidden, n_actions)
            .expect("network size overflows usize");
        let (nets, h) = match arch {
            Architecture::Separate => (n_actions, n_hidden),
            Architecture::Shared => (1, n_hidden),
            Architecture::Linear => (0, 0),
        };
        let b = usize::from(bias);
        let row = if arch == Architecture::Linear {
            n_inputs
        } else {
            h
        };
        let off_bh = nets * h * n_inputs;
        let off_wo = off_bh + b * nets * h;
        let off_bo = off_wo + n_actions * row;
        debug_assert_eq!(off_bo + b * n_actions, n);
        let zeros = if bias {
            Vec::new()
        } else {
            vec![0.0; (nets * h).max(n_actions)]
        };
        QNet {
            arch,
            output,
            bias,
            n_inputs,
            n_hidden: h,
            n_actions,
            off_bh,
            off_wo,
            off_bo,
            row,
            support_len: h * n_inputs + b * h + row + b,
            batched: arch != Architecture::Linear
                && bias
                && output == Output::Sigmoid
                && nets * h <= FAST_HIDDEN,
            zeros,
            params: vec![0.0; n],
        }
    }

    /// The architecture.
    ///
    /// # References
    /// §3.
    pub fn architecture(&self) -> Architecture {
        self.arch
    }

    /// Number of inputs I.
    ///
    /// # References
    /// §5.2 (26 coarse-coded inputs).
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    /// Number of hidden units H per hidden layer (0 for `Linear`).
    ///
    /// # References
    /// §5.2 (3 hidden nodes).
    pub fn n_hidden(&self) -> usize {
        self.n_hidden
    }

    /// Number of actions (outputs) A.
    ///
    /// # References
    /// §5.2 (6 actions).
    pub fn n_actions(&self) -> usize {
        self.n_actions
    }

    /// The output unit.
    ///
    /// # References
    /// eq. 16.
    pub fn output(&self) -> Output {
        self.output
    }

    /// Whether the units have biases.
    ///
    /// # References
    /// eq. 17.
    pub fn bias(&self) -> bool {
        self.bias
    }

    /// Total number of parameters (length of [`QNet::params`]).
    ///
    /// # References
    /// Appendix A.
    pub fn n_params(&self) -> usize {
        self.params.len()
    }

    /// The flat parameter vector `w_hidden, b_hidden, w_out, b_out`.
    ///
    /// # References
    /// Appendix A (eq. 17 weights w_ij).
    pub fn params(&self) -> &[f64] {
        &self.params
    }

    /// Mutable access to the flat parameter vector (same layout as [`QNet::params`]).
    ///
    /// # References
    /// Appendix A.
    pub fn params_mut(&mut self) -> &mut [f64] {
        &mut self.params
    }

    /// Replaces all parameters; the length must be [`QNet::n_params`].
    ///
    /// # References
    /// Appendix A.
    pub fn set_params(&mut self, p: &[f64]) -> Result<()> {
        if p.len() != self.params.len() {
            return Err(Error::argument(
                "params",
                p.len(),
                &format!("must have length n_params = {}", self.params.len()),
            ));
        }
        self.params.copy_from_slice(p);
        Ok(())
    }

    /// Draws every parameter from U(−range, range), one `rng.range` call each, in flat order.
    ///
    /// # References
    /// Not given in the paper; the project default is U(−0.1, 0.1) from the `"weights"` stream.
    pub fn init_uniform(&mut self, rng: &mut Rng, range: f64) {
        for p in &mut self.params {
            *p = rng.range(-range, range);
        }
    }

    /// Index of the hidden layer that computes `Q_a` (0 for `Linear`, which has none).
    #[inline]
    fn hidden_of(&self, action: usize) -> usize {
        match self.arch {
            Architecture::Separate => action,
            Architecture::Shared | Architecture::Linear => 0,
        }
    }

    /// Activation o_h = f(σ_h) of hidden unit `h` of hidden layer `k` (eqs. 16–17).
    #[inline(always)]
    fn hidden_unit(&self, k: usize, h: usize, x: &[f64]) -> f64 {
        if self.bias {
            self.unit::<true>(k, h, x)
        } else {
            self.unit::<false>(k, h, x)
        }
    }

    /// [`QNet::hidden_unit`] with (`BIAS`) or without a bias.
    #[inline(always)]
    fn unit<const BIAS: bool>(&self, k: usize, h: usize, x: &[f64]) -> f64 {
        let row = (k * self.n_hidden + h) * self.n_inputs;
        let w = &self.params[row..row + self.n_inputs];
        if BIAS {
            sigmoid(self.params[self.off_bh + k * self.n_hidden + h] + dot(w, x))
        } else {
            sigmoid(0.0 + dot(w, x))
        }
    }

    /// The bias of output `a` (0 without biases).
    #[inline(always)]
    fn out_bias(&self, a: usize) -> f64 {
        if self.bias {
            self.params[self.off_bo + a]
        } else {
            0.0
        }
    }

    /// The output unit on its net input σ: `(Q, f_o'(σ))`, f_o the sigmoid (f' = f(1 − f)) or the
    /// identity (f' = 1).
    #[inline(always)]
    fn out(&self, s: f64) -> (f64, f64) {
        match self.output {
            Output::Sigmoid => {
                let q = sigmoid(s);
                (q, q * (1.0 - q))
            }
            Output::Linear => (s, 1.0),
        }
    }

    /// The output biases, or zeros without biases.
    fn out_biases(&self) -> &[f64] {
        if self.bias {
            &self.params[self.off_bo..self.off_bo + self.n_actions]
        } else {
            &self.zeros[..self.n_actions]
        }
    }

    /// Writes `Q(x, a)` for every action into `q` (the forward pass).
    ///
    /// # Panics
    /// If `x.len() != n_inputs` or `q.len() != n_actions`.
    ///
    /// # References
    /// eqs. 16–17.
    pub fn forward(&self, x: &[f64], q: &mut [f64]) {
        assert_eq!(x.len(), self.n_inputs, "forward: x has the wrong length");
        assert_eq!(q.len(), self.n_actions, "forward: q has the wrong length");
        if self.batched {
            self.forward_batched(x, q);
            return;
        }
        let h_n = self.n_hidden;
        match self.arch {
            Architecture::Linear => {
                // σ_a = b_a + w_a · x for every action (eq. 17 at the output units).
                let w = &self.params[self.off_wo..self.off_bo];
                pre_activations(w, self.out_biases(), x, q);
                for qa in q.iter_mut() {
                    *qa = self.out(*qa).0;
                }
            }
            Architecture::Separate => {
                for (a, qa) in q.iter_mut().enumerate() {
                    let mut s = self.out_bias(a);
                    for h in 0..h_n {
                        s += self.params[self.off_wo + a * h_n + h] * self.hidden_unit(a, h, x);
                    }
                    *qa = self.out(s).0;
                }
            }
            Architecture::Shared => {
                for (a, qa) in q.iter_mut().enumerate() {
                    *qa = self.out_bias(a);
                }
                for h in 0..h_n {
                    let o = self.hidden_unit(0, h, x);
                    for (a, qa) in q.iter_mut().enumerate() {
                        *qa += self.params[self.off_wo + a * h_n + h] * o;
                    }
                }
                for qa in q.iter_mut() {
                    *qa = self.out(*qa).0;
                }
            }
        }
    }

    /// [`QNet::forward`] for networks with at most [`FAST_HIDDEN`] hidden units in all: every
    /// hidden pre-activation first (the same sums as [`QNet::hidden_unit`]), then the sigmoids
    /// in one loop the compiler vectorises, then the outputs. Same numbers as the unit-by-unit
    /// path.
    fn forward_batched(&self, x: &[f64], q: &mut [f64]) {
        let shape = Shape {
            h_n: self.n_hidden,
            separate: self.arch == Architecture::Separate,
            off_bh: self.off_bh,
            off_wo: self.off_wo,
            off_bo: self.off_bo,
        };
        forward_dispatched(&self.params, shape, x, q);
    }

    /// `Q(x, action)` alone.
    ///
    /// # Panics
    /// If `x.len() != n_inputs` or `action >= n_actions`.
    ///
    /// # References
    /// eqs. 16–17.
    #[inline]
    pub fn value(&self, x: &[f64], action: usize) -> f64 {
        assert_eq!(x.len(), self.n_inputs, "value: x has the wrong length");
        assert!(action < self.n_actions, "value: action out of range");
        match (self.arch, self.bias, self.output) {
            (Architecture::Linear, _, _) => {
                let row = self.off_wo + action * self.n_inputs;
                let w = &self.params[row..row + self.n_inputs];
                self.out(self.out_bias(action) + dot(w, x)).0
            }
            (_, true, Output::Sigmoid) => self.hidden_value::<true, true>(x, action),
            (_, true, Output::Linear) => self.hidden_value::<true, false>(x, action),
            (_, false, Output::Sigmoid) => self.hidden_value::<false, true>(x, action),
            (_, false, Output::Linear) => self.hidden_value::<false, false>(x, action),
        }
    }

    /// [`QNet::value`] of a network with a hidden layer, with (`BIAS`) or without biases and a
    /// sigmoid (`SIGMOID`) or linear output unit. Up to [`FAST_HIDDEN`] hidden units the hidden
    /// layer goes through the dispatched [`pre_activations`] and one sigmoid loop, as in
    /// [`QNet::value_and_gradient_compact`] (the same bits as unit by unit).
    #[inline(always)]
    fn hidden_value<const BIAS: bool, const SIGMOID: bool>(&self, x: &[f64], action: usize) -> f64 {
        let k = self.hidden_of(action);
        let (i_n, h_n, wo) = (self.n_inputs, self.n_hidden, self.off_wo);
        let mut s = if BIAS {
            self.params[self.off_bo + action]
        } else {
            0.0
        };
        if h_n <= FAST_HIDDEN {
            let mut o = [0.0; FAST_HIDDEN];
            let o = &mut o[..h_n];
            let biases = if BIAS {
                &self.params[self.off_bh + k * h_n..self.off_bh + (k + 1) * h_n]
            } else {
                &self.zeros[..h_n]
            };
            pre_activations(
                &self.params[k * h_n * i_n..(k + 1) * h_n * i_n],
                biases,
                x,
                o,
            );
            sigmoid_in_place(o);
            for h in 0..h_n {
                s += self.params[wo + action * h_n + h] * o[h];
            }
        } else {
            for h in 0..h_n {
                s += self.params[wo + action * h_n + h] * self.unit::<BIAS>(k, h, x);
            }
        }
        if SIGMOID {
            sigmoid(s)
        } else {
            s
        }
    }

    /// The parameters `Q_action` depends on, as four ascending, disjoint index ranges: its
    /// hidden weights, hidden biases, output weights and output bias (empty where absent). For
    /// `Separate` that is network `action` alone (eq. 14: every other gradient is zero); for
    /// `Shared`, the whole hidden layer plus row `action` of the output layer; for `Linear`, row
    /// `action` of the output layer.
    ///
    /// # References
    /// §4 (∇_w Q_t only for the selected action), eq. 14, Appendix A.
    #[inline]
    pub fn support(&self, action: usize) -> [std::ops::Range<usize>; 4] {
        let (i_n, h_n) = (self.n_inputs, self.n_hidden);
        let k = self.hidden_of(action);
        let wh = k * h_n * i_n;
        let nb = usize::from(self.bias);
        let bh_len = nb * h_n;
        let bh = self.off_bh + k * bh_len;
        let wo = self.off_wo + action * self.row;
        let bo = self.off_bo + action * nb;
        [
            wh..wh + h_n * i_n,
            bh..bh + bh_len,
            wo..wo + self.row,
            bo..bo + nb,
        ]
    }

    /// Length of a compact gradient: the total length of [`QNet::support`] (H·I + 2H + 1 for the
    /// paper's nets, I + 1 for `Linear`, less the biases without them).
    ///
    /// # References
    /// Appendix A.
    #[inline]
    pub fn support_len(&self) -> usize {
        self.support_len
    }

    /// Returns `Q(x, action)` and writes ∇_w Q(x, action) restricted to
    /// [`QNet::support`]`(action)`, concatenated, into `g` (length [`QNet::support_len`]). The
    /// same numbers as [`QNet::value_and_gradient`], without touching the zero entries.
    ///
    /// # Panics
    /// If `x.len() != n_inputs`, `action >= n_actions` or `g.len() != support_len()`.
    ///
    /// # References
    /// Appendix A eqs. 16–19.
    pub fn value_and_gradient_compact(&self, x: &[f64], action: usize, g: &mut [f64]) -> f64 {
        assert_eq!(x.len(), self.n_inputs, "gradient: x has the wrong length");
        assert!(action < self.n_actions, "gradient: action out of range");
        assert_eq!(
            g.len(),
            self.support_len(),
            "gradient: g has the wrong length"
        );
        // One instance per kind of unit, chosen here once per call: the paper's kind (biases,
        // sigmoid output) runs code without a branch on either.
        match (self.arch, self.bias, self.output) {
            (Architecture::Linear, _, _) => self.linear_value_and_gradient(x, action, g),
            (_, true, Output::Sigmoid) => {
                self.hidden_value_and_gradient::<true, true>(x, action, g)
            }
            (_, true, Output::Linear) => {
                self.hidden_value_and_gradient::<true, false>(x, action, g)
            }
            (_, false, Output::Sigmoid) => {
                self.hidden_value_and_gradient::<false, true>(x, action, g)
            }
            (_, false, Output::Linear) => {
                self.hidden_value_and_gradient::<false, false>(x, action, g)
            }
        }
    }

    /// [`QNet::value_and_gradient_compact`] for the networks with a hidden layer, with (`BIAS`)
    /// or without biases and a sigmoid (`SIGMOID`) or linear output unit.
    #[inline(always)]
    fn hidden_value_and_gradient<const BIAS: bool, const SIGMOID: bool>(
        &self,
        x: &[f64],
        action: usize,
        g: &mut [f64],
    ) -> f64 {
        let (i_n, h_n) = (self.n_inputs, self.n_hidden);
        let b = usize::from(BIAS);
        let k = self.hidden_of(action);
        let wo_row = self.off_wo + action * h_n;
        // compact layout: [w_hidden (H·I) | b_hidden (H) | w_out (H) | b_out (1)], biases absent
        // without them
        let (gw, rest) = g.split_at_mut(h_n * i_n);
        let (gbh, rest) = rest.split_at_mut(b * h_n);
        let (gwo, gbo) = rest.split_at_mut(h_n);
        // Forward pass for Q_action (eqs. 16–17); o_h is parked in its dQ/dw_out slot.
        let rows = k * h_n * i_n..(k + 1) * h_n * i_n;
        let biases = if BIAS {
            &self.params[self.off_bh + k * h_n..self.off_bh + (k + 1) * h_n]
        } else {
            &self.zeros[..h_n]
        };
        pre_activations(&self.params[rows], biases, x, gwo);
        sigmoid_in_place(gwo);
        let mut s_o = if BIAS {
            self.params[self.off_bo + action]
        } else {
            0.0
        };
        for h in 0..h_n {
            s_o += self.params[wo_row + h] * gwo[h];
        }
        let (q, d_o) = if SIGMOID {
            let q = sigmoid(s_o);
            (q, q * (1.0 - q)) // f'(σ_o) = f(σ_o)(1 − f(σ_o))
        } else {
            (s_o, 1.0) // a linear output: f' = 1
        };
        if BIAS {
            gbo[0] = d_o; // eq. 18 with o_j = 1 (bias)
        }
        for h in 0..h_n {
            let o = gwo[h];
            gwo[h] = d_o * o; // eq. 18: f'(σ_i) o_j
            let d_h = d_o * self.params[wo_row + h] * o * (1.0 - o); // eq. 19
            if BIAS {
                gbh[h] = d_h; // eq. 19 with o_k = 1 (bias)
            }
            for (gi, xi) in gw[h * i_n..(h + 1) * i_n].iter_mut().zip(x) {
                *gi = d_h * xi; // eq. 19: · o_k
            }
        }
        q
    }

    /// [`QNet::value_and_gradient_compact`] for `Linear`: `∂Q/∂w_out[a,i] = f_o'(σ) x_i`,
    /// `∂Q/∂b_out[a] = f_o'(σ)` (eq. 18 with the inputs as the layer below).
    fn linear_value_and_gradient(&self, x: &[f64], action: usize, g: &mut [f64]) -> f64 {
        let i_n = self.n_inputs;
        let row = self.off_wo + action * i_n;
        let (q, d_o) = self.out(self.out_bias(action) + dot(&self.params[row..row + i_n], x));
        let (gw, gb) = g.split_at_mut(i_n);
        for (gi, xi) in gw.iter_mut().zip(x) {
            *gi = d_o * xi; // eq. 18: f'(σ_i) o_j, o_j = x_j
        }
        if let Some(gb) = gb.first_mut() {
            *gb = d_o; // eq. 18 with o_j = 1 (bias)
        }
        q
    }

    /// Writes the full-length gradient ∇_w Q(x, action) into `grad` (zero for every parameter
    /// that `Q_action` does not depend on).
    ///
    /// # Panics
    /// If `x.len() != n_inputs`, `action >= n_actions` or `grad.len() != n_params`.
    ///
    /// # References
    /// Appendix A eqs. 18–19, §4 (∇_w Q_t only w.r.t. the output of the selected action; eq. 14).
    pub fn gradient(&self, x: &[f64], action: usize, grad: &mut [f64]) {
        self.value_and_gradient(x, action, grad);
    }

    /// Like [`QNet::gradient`], and returns `Q(x, action)` computed in the same pass. A
    /// convenience (it allocates a scratch): the learners use
    /// [`QNet::value_and_gradient_compact`], of which this is the scattered form.
    ///
    /// # Panics
    /// As [`QNet::gradient`].
    ///
    /// # References
    /// Appendix A eqs. 16–19.
    pub fn value_and_gradient(&self, x: &[f64], action: usize, grad: &mut [f64]) -> f64 {
        assert_eq!(x.len(), self.n_inputs, "gradient: x has the wrong length");
        assert!(action < self.n_actions, "gradient: action out of range");
        assert_eq!(
            grad.len(),
            self.params.len(),
            "gradient: grad has the wrong length"
        );
        // The compact gradient (eqs. 18–19) scattered onto its support; zero elsewhere (eq. 14).
        let mut compact = vec![0.0; self.support_len()];
        let q = self.value_and_gradient_compact(x, action, &mut compact);
        grad.fill(0.0);
        let mut k = 0;
        for r in self.support(action) {
            grad[r.clone()].copy_from_slice(&compact[k..k + r.len()]);
            k += r.len();
        }
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_sizes_match_the_spec() {
        let s = QNet::new(Architecture::Separate, 26, 3, 6);
        assert_eq!(s.n_params(), 6 * 3 * 26 + 6 * 3 + 6 * 3 + 6);
        let h = QNet::new(Architecture::Shared, 26, 3, 6);
        assert_eq!(h.n_params(), 3 * 26 + 3 + 6 * 3 + 6);
    }

    #[test]
    fn value_matches_forward_and_value_and_gradient() {
        for arch in [Architecture::Separate, Architecture::Shared] {
            let mut net = QNet::new(arch, 4, 3, 5);
            net.init_uniform(&mut Rng::from_seed(5), 1.0);
            let x = [0.3, -0.7, 1.1, 0.0];
            let mut q = [0.0; 5];
            net.forward(&x, &mut q);
            let mut g = vec![0.0; net.n_params()];
            for a in 0..5 {
                assert_eq!(net.value(&x, a), q[a]);
                assert_eq!(net.value_and_gradient(&x, a, &mut g), q[a]);
            }
        }
    }

    #[test]
    fn set_params_checks_length() {
        let mut net = QNet::new(Architecture::Separate, 2, 2, 2);
        let before = net.clone();
        let err = net.set_params(&[1.0; 3]).unwrap_err();
        assert!(err.to_string().contains("n_params = 18"), "{err}");
        assert_eq!(net, before);
        net.set_params(&[0.5; 18]).unwrap();
        assert!(net.params().iter().all(|&p| p == 0.5));
    }

    #[test]
    fn init_uniform_stays_in_range_and_uses_the_flat_order() {
        let mut net = QNet::new(Architecture::Separate, 26, 3, 6);
        let mut rng = Rng::from_seed(11);
        net.init_uniform(&mut rng, 0.1);
        let mut again = Rng::from_seed(11);
        for &p in net.params() {
            assert!(p.abs() < 0.1);
            assert_eq!(p, again.range(-0.1, 0.1));
        }
    }
}
