//! Eligibility-trace and weight-update arithmetic on flat parameter vectors.
//!
//! Every function works in place on slices of length `n_params` and allocates nothing.

/// `e ← g + decay · e`, the eligibility recursion with `decay = γλ` (use `decay = 0` for the λ cut
/// of standard Q-learning).
///
/// # References
/// eq. 13, Fig. 1 step 6, eq. 14 (networks of other actions: `g = 0`, so `e ← γλ e`).
#[inline]
pub fn accumulate(e: &mut [f64], g: &[f64], decay: f64) {
    debug_assert_eq!(e.len(), g.len());
    for (ei, gi) in e.iter_mut().zip(g) {
        *ei = gi + decay * *ei;
    }
}

/// `w ← w + c · e`, the TD update with `c = η δ`.
///
/// # References
/// eqs. 5 and 9, Fig. 1 step 4; eq. 6 (with `e = ∇Q_t`).
#[inline]
pub fn add_scaled(w: &mut [f64], c: f64, e: &[f64]) {
    debug_assert_eq!(w.len(), e.len());
    for (wi, ei) in w.iter_mut().zip(e) {
        *wi += c * ei;
    }
}

/// `w ← w + c_g · g + c_e · e`, the two-error Q(λ) update.
///
/// # References
/// eq. 12, Fig. 2 step 4.
#[inline]
pub fn add_scaled2(w: &mut [f64], c_g: f64, g: &[f64], c_e: f64, e: &[f64]) {
    debug_assert_eq!(w.len(), g.len());
    debug_assert_eq!(w.len(), e.len());
    for ((wi, gi), ei) in w.iter_mut().zip(g).zip(e) {
        *wi += c_g * gi + c_e * ei;
    }
}

/// `e ← decay · (e + g)`, the Q(λ) trace that lags one step behind the gradient.
///
/// # References
/// Fig. 2 step 5, eq. 11 (sum only up to t − 1).
#[inline]
pub fn decay_sum(e: &mut [f64], g: &[f64], decay: f64) {
    debug_assert_eq!(e.len(), g.len());
    for (ei, gi) in e.iter_mut().zip(g) {
        *ei = decay * (*ei + gi);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_is_elementwise() {
        let mut e = [1.0, 2.0];
        accumulate(&mut e, &[0.5, -1.0], 0.5);
        assert_eq!(e, [1.0, 0.0]);
        let mut w = [0.0, 1.0];
        add_scaled(&mut w, 2.0, &[1.0, -1.0]);
        assert_eq!(w, [2.0, -1.0]);
        add_scaled2(&mut w, 1.0, &[1.0, 1.0], -1.0, &[0.5, 0.5]);
        assert_eq!(w, [2.5, -0.5]);
        let mut e = [1.0, 3.0];
        decay_sum(&mut e, &[1.0, 1.0], 0.25);
        assert_eq!(e, [0.5, 1.0]);
    }
}
