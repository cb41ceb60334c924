//! Eligibility-trace and weight-update arithmetic on flat parameter vectors.
//!
//! Every function works in place on slices of length `n_params` and allocates nothing. The
//! dense passes are compiled for AVX2 too and chosen at run time (`multiversion`); lane-wise
//! arithmetic without FMA contraction gives the same bits on every path.

/// `w ← w + c · e`, the TD update with `c = η δ`.
///
/// # References
/// eqs. 5 and 9, Fig. 1 step 4; eq. 6 (with `e = ∇Q_t`).
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))]
pub fn add_scaled(w: &mut [f64], c: f64, e: &[f64]) {
    debug_assert_eq!(w.len(), e.len());
    for (wi, ei) in w.iter_mut().zip(e) {
        *wi += c * ei;
    }
}

/// Index ranges of a compact gradient inside the flat parameter vector ([`QNet::support`]):
/// ascending and disjoint; the last (the output bias) holds at most one index.
///
/// [`QNet::support`]: crate::learn::QNet::support
pub type Support = [std::ops::Range<usize>; 4];

/// Fig. 1 steps 4 and the decay half of step 6 in one pass: `w ← w + c·e`, then `e ← decay·e`.
/// Adding the new gradient ([`add_compact`]) afterwards gives exactly `e ← ∇Q + decay·e`.
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))]
pub fn update_then_decay(w: &mut [f64], e: &mut [f64], c: f64, decay: f64) {
    debug_assert_eq!(w.len(), e.len());
    for (wi, ei) in w.iter_mut().zip(e.iter_mut()) {
        *wi += c * *ei;
        *ei *= decay;
    }
}

/// `e[support] ← g + e[support]` for a compact gradient `g` (eq. 13's `∇Q_t + γλ e_{t−1}` once
/// `e` holds `γλ e_{t−1}`).
#[inline]
pub fn add_compact(e: &mut [f64], support: &Support, g: &[f64]) {
    let mut k = 0;
    for r in &support[..3] {
        for (ei, gi) in e[r.clone()].iter_mut().zip(&g[k..k + r.len()]) {
            *ei += gi; // = g + e: IEEE addition commutes exactly
        }
        k += r.len();
    }
    if !support[3].is_empty() {
        e[support[3].start] += g[k]; // the output bias: one index
    }
}

/// [`update_then_decay`] that also returns `Σ_{i ∉ support} |e_i|` after the decay: with
/// [`add_compact_l1`] on the same support, `‖e_t‖₁` without a pass of its own (ObGD).
///
/// # References
/// Fig. 1 steps 4 and 6; Elsayed, Vasan & Mahmood (2024), Algorithm 1 (‖z‖₁).
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))]
pub fn update_then_decay_l1(
    w: &mut [f64],
    e: &mut [f64],
    c: f64,
    decay: f64,
    support: &Support,
) -> f64 {
    debug_assert_eq!(w.len(), e.len());
    let mut l1 = 0.0;
    let mut start = 0;
    for r in support.iter().chain(std::iter::once(&(w.len()..w.len()))) {
        for (wi, ei) in w[start..r.start]
            .iter_mut()
            .zip(e[start..r.start].iter_mut())
        {
            *wi += c * *ei;
            *ei *= decay;
            l1 += ei.abs();
        }
        for (wi, ei) in w[r.clone()].iter_mut().zip(e[r.clone()].iter_mut()) {
            *wi += c * *ei;
            *ei *= decay;
        }
        start = r.end;
    }
    l1
}

/// [`add_compact`] that returns `Σ_{i ∈ support} |e_i|` after the addition.
#[inline]
pub fn add_compact_l1(e: &mut [f64], support: &Support, g: &[f64]) -> f64 {
    let mut l1 = 0.0;
    let mut k = 0;
    for r in support {
        for (ei, gi) in e[r.clone()].iter_mut().zip(&g[k..k + r.len()]) {
            *ei += gi;
            l1 += ei.abs();
        }
        k += r.len();
    }
    l1
}

/// One replayed update with classical momentum, in one pass: `v ← μ v + c g` (g compact on
/// `support`, 0 elsewhere), then `w ← w + v`.
///
/// # References
/// §6.2 ("providing a momentum term for the updates performed during backward replay"), eq. 6.
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))]
pub fn momentum_update(
    w: &mut [f64],
    v: &mut [f64],
    mu: f64,
    c: f64,
    support: &Support,
    g: &[f64],
) {
    debug_assert_eq!(w.len(), v.len());
    let mut start = 0;
    let mut k = 0;
    for r in support {
        for (wi, vi) in w[start..r.start]
            .iter_mut()
            .zip(v[start..r.start].iter_mut())
        {
            *vi *= mu;
            *wi += *vi;
        }
        let gr = &g[k..k + r.len()];
        for ((wi, vi), gi) in w[r.clone()].iter_mut().zip(v[r.clone()].iter_mut()).zip(gr) {
            *vi = mu * *vi + c * gi;
            *wi += *vi;
        }
        k += r.len();
        start = r.end;
    }
    let n = w.len();
    for (wi, vi) in w[start..n].iter_mut().zip(v[start..n].iter_mut()) {
        *vi *= mu;
        *wi += *vi;
    }
}

/// One momentum step with a dense update `d`: `v ← μ v + d`, then `w ← w + v`.
///
/// # References
/// §6.2 ("as it does in normal supervised learning tasks"): the summed replay's step across
/// trials.
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))]
pub fn momentum_step(w: &mut [f64], v: &mut [f64], mu: f64, d: &[f64]) {
    debug_assert_eq!(w.len(), v.len());
    debug_assert_eq!(w.len(), d.len());
    for ((wi, vi), di) in w.iter_mut().zip(v.iter_mut()).zip(d) {
        *vi = mu * *vi + di;
        *wi += *vi;
    }
}

/// `w[support] ← w[support] + c·g` for a compact gradient `g` (eq. 6, one replayed pair).
#[inline]
pub fn add_scaled_compact(w: &mut [f64], support: &Support, c: f64, g: &[f64]) {
    let mut k = 0;
    for r in &support[..3] {
        for (wi, gi) in w[r.clone()].iter_mut().zip(&g[k..k + r.len()]) {
            *wi += c * gi;
        }
        k += r.len();
    }
    if !support[3].is_empty() {
        w[support[3].start] += c * g[k]; // the output bias: one index
    }
}

/// Fig. 2 steps 4 and 5 in one pass, with a compact `∇Q_{t−1}` on `support`:
/// `w ← w + c_g·∇Q_{t−1} + c_e·e`, then `e ← decay·(e + ∇Q_{t−1})` (eq. 12, eq. 11's trace).
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))]
pub fn fig2_update(
    w: &mut [f64],
    e: &mut [f64],
    c_g: f64,
    c_e: f64,
    decay: f64,
    support: &Support,
    g: &[f64],
) {
    let mut start = 0;
    let mut k = 0;
    for r in support {
        // outside the support ∇Q_{t−1} = 0
        for (wi, ei) in w[start..r.start]
            .iter_mut()
            .zip(e[start..r.start].iter_mut())
        {
            *wi += c_e * *ei;
            *ei *= decay;
        }
        let gr = &g[k..k + r.len()];
        for ((wi, ei), gi) in w[r.clone()].iter_mut().zip(e[r.clone()].iter_mut()).zip(gr) {
            *wi += c_g * gi + c_e * *ei;
            *ei = decay * (*ei + gi);
        }
        k += r.len();
        start = r.end;
    }
    let n = w.len();
    for (wi, ei) in w[start..n].iter_mut().zip(e[start..n].iter_mut()) {
        *wi += c_e * *ei;
        *ei *= decay;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    fn random(rng: &mut Rng, n: usize) -> Vec<f64> {
        (0..n).map(|_| rng.range(-1.0, 1.0)).collect()
    }

    /// A full-length vector with the compact `g` scattered onto `support`, zeros elsewhere.
    fn scatter(n: usize, support: &Support, g: &[f64]) -> Vec<f64> {
        let mut full = vec![0.0; n];
        let mut k = 0;
        for r in support {
            full[r.clone()].copy_from_slice(&g[k..k + r.len()]);
            k += r.len();
        }
        full
    }

    /// The fused, compact passes give exactly the bits of the dense textbook formulas
    /// (eq. 13, Fig. 1 steps 4 and 6, Fig. 2 steps 4 and 5, eq. 6).
    #[test]
    fn fused_compact_passes_equal_the_dense_formulas_bit_for_bit() {
        let mut rng = Rng::from_seed(3);
        let n = 40;
        let support: Support = [3..11, 17..19, 25..27, 33..34];
        let m: usize = support.iter().map(|r| r.len()).sum();
        for _ in 0..50 {
            let (w0, e0, g) = (
                random(&mut rng, n),
                random(&mut rng, n),
                random(&mut rng, m),
            );
            let gf = scatter(n, &support, &g);
            let (c, c_g, c_e, d) = (rng.range(-2.0, 2.0), rng.uniform(), rng.uniform(), 0.6);
            // Fig. 1: w += c e; e = g + d e
            let (mut w, mut e) = (w0.clone(), e0.clone());
            update_then_decay(&mut w, &mut e, c, d);
            add_compact(&mut e, &support, &g);
            for i in 0..n {
                assert_eq!(w[i], w0[i] + c * e0[i]);
                assert_eq!(e[i], gf[i] + d * e0[i]);
            }
            // Fig. 2: w += c_g g + c_e e; e = d (e + g)
            let (mut w, mut e) = (w0.clone(), e0.clone());
            fig2_update(&mut w, &mut e, c_g, c_e, d, &support, &g);
            for i in 0..n {
                assert_eq!(w[i], w0[i] + (c_g * gf[i] + c_e * e0[i]));
                assert_eq!(e[i], d * (e0[i] + gf[i]));
            }
            // eq. 6: w += c g
            let mut w = w0.clone();
            add_scaled_compact(&mut w, &support, c, &g);
            for i in 0..n {
                assert_eq!(w[i], w0[i] + c * gf[i]);
            }
            let mut w = w0.clone();
            add_scaled(&mut w, c, &e0);
            for i in 0..n {
                assert_eq!(w[i], w0[i] + c * e0[i]);
            }
            // ObGD's Fig. 1 pass: the same bits as update_then_decay + add_compact, and ‖e‖₁.
            let (mut w, mut e) = (w0.clone(), e0.clone());
            let off = update_then_decay_l1(&mut w, &mut e, c, d, &support);
            let on = add_compact_l1(&mut e, &support, &g);
            let l1: f64 = (0..n).map(|i| (gf[i] + d * e0[i]).abs()).sum();
            for i in 0..n {
                assert_eq!(w[i], w0[i] + c * e0[i]);
                assert_eq!(e[i], gf[i] + d * e0[i]);
            }
            assert!((off + on - l1).abs() <= 1e-14 * l1, "{} vs {l1}", off + on);
            // momentum: v = μ v + c g; w += v
            let (mut w, mut v) = (w0.clone(), e0.clone());
            momentum_update(&mut w, &mut v, 0.7, c, &support, &g);
            for i in 0..n {
                assert_eq!(v[i], 0.7 * e0[i] + c * gf[i]);
                assert_eq!(w[i], w0[i] + (0.7 * e0[i] + c * gf[i]));
            }
        }
    }
}
