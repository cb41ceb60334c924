//! The one fast sigmoid of onlineq, shared by the coarse coding (§5.2) and every network unit
//! (eq. 16): branch-free, so that loops over it vectorise, and within a few ulp of the libm
//! formula `1/(1 + exp(−z))`.
//!
//! σ(z) for |z| ≤ [`EXP_DOMAIN`]: −z = k·ln 2 + r, |r| ≤ ln 2 / 2 (Cody–Waite split of ln 2),
//! e^r = (Q(r²) + r·P(r²)) / (Q(r²) − r·P(r²)) with Cephes' `exp` rational approximation
//! (relative error ≤ 2.2·10⁻¹⁶), 2^k built in the exponent bits, and
//! σ = (Q − rP) / ((Q − rP) + 2^k·(Q + rP)): one division. Outside the domain, and for NaN,
//! the libm formula is used. This is the only place where onlineq's arithmetic differs from a
//! libm-based implementation (by ≤ 2ε absolute, 8ε relative; the NumPy cross-checks use a 1e-9
//! tolerance). See `docs/performance.md`.

/// Largest |z| for which the fast path is used (2^k stays a normal number).
pub const EXP_DOMAIN: f64 = 708.0;

/// The logistic sigmoid by the textbook formula with libm's `exp` (the reference).
///
/// # References
/// eq. 16, §5.2 (f(σ) = 1/(1 + e^(−σ))).
#[inline]
pub fn sigmoid_libm(z: f64) -> f64 {
    1.0 / (1.0 + (-z).exp())
}

/// σ(z) on |z| ≤ [`EXP_DOMAIN`] (see the module docs); no branches.
#[inline(always)]
#[allow(clippy::excessive_precision)] // the published digits of the constants
fn sigmoid_core(z: f64) -> f64 {
    const LOG2E: f64 = std::f64::consts::LOG2_E;
    // 1.5·2^52: adding it rounds to an integer, kept in the low mantissa bits.
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    // ln 2 = LN2_HI + LN2_LO, LN2_HI with 21 trailing zero bits so that k·LN2_HI is exact.
    const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-1; // 0x3fe62e42fee00000
    const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10; // 0x3dea39ef35793c76
    const P: [f64; 3] = [
        1.261_771_930_748_105_908_78e-4,
        3.029_944_077_074_419_613_00e-2,
        9.999_999_999_999_999_999_10e-1,
    ];
    const Q: [f64; 4] = [
        3.001_985_051_386_644_550_42e-6,
        2.524_483_403_496_841_041_92e-3,
        2.272_655_482_081_550_287_66e-1,
        2.000_000_000_000_000_000_09e0,
    ];
    let x = -z;
    let t = x * LOG2E + SHIFT;
    let kf = t - SHIFT;
    let r = (x - kf * LN2_HI) - kf * LN2_LO;
    let rr = r * r;
    let rp = r * ((P[0] * rr + P[1]) * rr + P[2]);
    let q = ((Q[0] * rr + Q[1]) * rr + Q[2]) * rr + Q[3];
    let k = t.to_bits().wrapping_sub(SHIFT.to_bits());
    let scale = f64::from_bits(k.wrapping_add(1023) << 52);
    let (num, den) = (q - rp, q + rp);
    num / (num + scale * den)
}

/// The logistic sigmoid f(z) = 1/(1 + e^(−z)) of every unit: the fast path on |z| ≤ 708, the
/// libm formula elsewhere. Gives exactly the values of [`sigmoid_in_place`].
///
/// # References
/// eq. 16, §5.2.
#[inline(always)]
pub fn sigmoid(z: f64) -> f64 {
    if z.abs() <= EXP_DOMAIN {
        sigmoid_core(z)
    } else {
        sigmoid_libm(z)
    }
}

/// Replaces every z in `buf` by [`sigmoid`]`(z)`: one vectorised loop when every |z| ≤ 708 (the
/// usual case), element by element otherwise. Compiled for AVX2 too and chosen at run time;
/// lane-wise arithmetic without FMA contraction gives the same bits on every path.
///
/// # References
/// eq. 16, §5.2.
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx"))]
pub fn sigmoid_in_place(buf: &mut [f64]) {
    sigmoid_slice(buf);
}

/// The body of [`sigmoid_in_place`], inlined into callers that are themselves dispatched (so a
/// whole forward pass is one dispatched call). When the length is not a multiple of 4, the last
/// 4 values are done as one group of lanes (read before the main loop, written after it: the
/// values it shares with the main loop's last group get the same bits twice) instead of a
/// scalar tail.
#[inline(always)]
pub fn sigmoid_slice(buf: &mut [f64]) {
    if !buf.iter().fold(true, |ok, z| ok & (z.abs() <= EXP_DOMAIN)) {
        for z in buf.iter_mut() {
            *z = sigmoid(*z);
        }
        return;
    }
    let n = buf.len();
    if n < 4 || n % 4 == 0 {
        for z in buf.iter_mut() {
            *z = sigmoid_core(*z);
        }
        return;
    }
    let mut last = [0.0; 4];
    last.copy_from_slice(&buf[n - 4..]);
    for z in last.iter_mut() {
        *z = sigmoid_core(*z);
    }
    for z in buf[..n / 4 * 4].iter_mut() {
        *z = sigmoid_core(*z);
    }
    buf[n - 4..].copy_from_slice(&last);
}

/// `1/s` when multiplying by it gives bit for bit the quotient `x / s` for every `x`: when `s`
/// is ± a power of two (zero fraction bits, normal). Then 1/s is a power of two too, exactly
/// representable (2^−1023 is a subnormal), and `x · (1/s)` and `x / s` are the same exact
/// value, each rounded once.
pub fn exact_reciprocal(s: f64) -> Option<f64> {
    let fraction = s.to_bits() & ((1u64 << 52) - 1);
    (s.is_normal() && fraction == 0).then(|| 1.0 / s)
}

/// Whether every value is finite, without an early exit: an integer `|` over the slice of "the
/// exponent bits are all ones" (the IEEE 754 mark of ±∞ and NaN), which the compiler vectorises
/// (the early-exit `iter().all(is_finite)` does not); the same answer. For the checks that run
/// on every step (the observation) and after every trial (divergence).
#[inline]
pub fn all_finite(xs: &[f64]) -> bool {
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    xs.iter().fold(0u64, |bad, v| {
        bad | u64::from(v.to_bits() & EXPONENT == EXPONENT)
    }) == 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_finite_is_iter_all_is_finite() {
        let specials = [0.0, -0.0, 1.5, f64::MAX, f64::MIN_POSITIVE, 5e-324];
        let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        for n in 0..40 {
            let mut xs: Vec<f64> = (0..n).map(|i| specials[i % specials.len()]).collect();
            assert!(all_finite(&xs), "n = {n}");
            for at in 0..n {
                for b in bad {
                    let keep = xs[at];
                    xs[at] = b;
                    assert!(!all_finite(&xs), "n = {n}, {b} at {at}");
                    xs[at] = keep;
                }
            }
        }
    }

    #[test]
    fn fast_sigmoid_is_within_a_few_ulp_of_libm() {
        let mut rng = crate::rng::Rng::from_seed(5);
        let (mut worst_abs, mut worst_rel) = (0.0f64, 0.0f64);
        for i in 0..300_000 {
            let z = match i % 3 {
                0 => rng.range(-EXP_DOMAIN, EXP_DOMAIN),
                1 => rng.range(-40.0, 40.0),
                _ => rng.range(-1.0, 1.0),
            };
            let (a, b) = (sigmoid(z), sigmoid_libm(z));
            worst_abs = worst_abs.max((a - b).abs());
            worst_rel = worst_rel.max(((a - b) / b).abs());
        }
        assert!(
            worst_abs <= 2.0 * f64::EPSILON,
            "max abs error {worst_abs:e}"
        );
        assert!(
            worst_rel <= 8.0 * f64::EPSILON,
            "max rel error {worst_rel:e}"
        );
    }

    #[test]
    fn every_length_of_the_slice_form_gives_the_scalar_bits() {
        // Lengths around the groups of 4 (the overlapping last group) and an out-of-domain value.
        let mut rng = crate::rng::Rng::from_seed(9);
        for n in 0..=19 {
            for wide in [false, true] {
                let zs: Vec<f64> = (0..n)
                    .map(|i| match (wide, i) {
                        (true, 1) => -750.0,
                        _ => rng.range(-40.0, 40.0),
                    })
                    .collect();
                let mut buf = zs.clone();
                sigmoid_in_place(&mut buf);
                let expect: Vec<u64> = zs.iter().map(|&z| sigmoid(z).to_bits()).collect();
                let got: Vec<u64> = buf.iter().map(|v| v.to_bits()).collect();
                assert_eq!(got, expect, "length {n}, out of domain {wide}");
            }
        }
    }

    #[test]
    fn exact_reciprocal_is_exactly_the_division() {
        let mut rng = crate::rng::Rng::from_seed(11);
        for e in [-1022, -1000, -60, -3, -1, 0, 1, 2, 7, 500, 1023] {
            for sign in [1.0, -1.0] {
                let s = sign * 2f64.powi(e);
                let r = exact_reciprocal(s).expect("a power of two");
                for _ in 0..2000 {
                    let x = rng.range(-1.0, 1.0) * 2f64.powi((rng.next_u64() % 600) as i32 - 300);
                    assert_eq!((x * r).to_bits(), (x / s).to_bits(), "x = {x:e}, s = {s:e}");
                }
                let tiny = f64::from_bits(1); // the smallest subnormal: rounding in both forms
                assert_eq!((tiny * r).to_bits(), (tiny / s).to_bits(), "s = {s:e}");
            }
        }
        for s in [
            0.3,
            -0.17453292519943295,
            3.0,
            0.0,
            f64::MIN_POSITIVE / 2.0,
            f64::NAN,
        ] {
            assert_eq!(exact_reciprocal(s), None, "{s}");
        }
    }

    #[test]
    fn edge_cases_and_the_slice_form_agree_with_the_scalar_form() {
        assert_eq!(sigmoid(0.0), 0.5);
        assert_eq!(sigmoid(-0.0), 0.5);
        assert_eq!(sigmoid(800.0), 1.0);
        assert_eq!(sigmoid(-800.0), sigmoid_libm(-800.0));
        assert!(sigmoid(f64::NAN).is_nan());
        let zs = [
            0.0,
            3.0,
            -800.0,
            800.0,
            f64::NAN,
            -3.0,
            707.9,
            -707.9,
            1e-300,
        ];
        let mut buf = zs;
        sigmoid_in_place(&mut buf);
        for (z, s) in zs.iter().zip(buf) {
            assert!(s == sigmoid(*z) || (s.is_nan() && z.is_nan()), "z = {z}");
        }
        let mut small = [0.25, -0.5, 2.0];
        sigmoid_in_place(&mut small);
        assert_eq!(small, [sigmoid(0.25), sigmoid(-0.5), sigmoid(2.0)]);
    }
}
