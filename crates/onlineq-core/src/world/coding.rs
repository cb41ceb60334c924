//! Coarse coding of the raw readings into the network inputs: each reading is spread across
//! several sigmoidal units with different centres, so each input is in [0, 1].
//!
//! # References
//! §5.2: "a range value was spread across 3 input nodes as if it were activating 3 single-input
//! sigmoidal units, each with a different bias value. These were chosen so that as the range
//! decreased, the inputs increased one after the other until at very close range they were all
//! 'on'." Activation f(σ) = 1/(1 + e^(−σ)).

use super::config::CodingConfig;

/// The logistic sigmoid 1/(1 + e^(−z)) by the libm formula (§5.2), the reference the fast
/// coding sigmoid is checked against.
pub use crate::fastmath::sigmoid_libm as sigmoid;

pub(crate) use crate::fastmath::sigmoid_in_place;

/// Codes the raw readings `raw` (`n_rays` ranges, goal distance, goal angle in radians) into
/// `out` (`c.n_inputs(n_rays)` values in [0, 1]), in this order:
/// for each ray i, for each range centre c_j: σ((c_j − `raw[i]`) / (c_j · range_scale_ratio));
/// for each distance centre: σ((c_j − d) / (c_j · distance_scale_ratio));
/// for each angle centre (radians): σ((θ − c_j) / s), s = angle_scale_deg in radians.
/// σ is [`crate::fastmath::sigmoid`] (within a few ulp of [`sigmoid`]; see `docs/performance.md`).
///
/// # Panics
/// If `raw.len() != n_rays + 2` or `out.len() != c.n_inputs(n_rays)`.
///
/// # References
/// §5.2: 3 inputs per range, 5 for the goal distance, 6 for the goal angle (26 in all).
pub fn code(c: &CodingConfig, n_rays: usize, raw: &[f64], out: &mut [f64]) {
    assert_eq!(
        raw.len(),
        n_rays + 2,
        "code: raw must have n_rays + 2 entries"
    );
    assert_eq!(
        out.len(),
        c.n_inputs(n_rays),
        "code: out must have n_inputs entries"
    );
    let mut k = 0;
    for &range in &raw[..n_rays] {
        for &cj in &c.range_centres {
            out[k] = (cj - range) / (cj * c.range_scale_ratio);
            k += 1;
        }
    }
    let d = raw[n_rays];
    for &cj in &c.distance_centres {
        out[k] = (cj - d) / (cj * c.distance_scale_ratio);
        k += 1;
    }
    let theta = raw[n_rays + 1];
    let s = c.angle_scale_deg.to_radians();
    for &cj in &c.angle_centres_deg {
        out[k] = (theta - cj.to_radians()) / s;
        k += 1;
    }
    sigmoid_in_place(out);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_at_each_centre_is_one_half() {
        let c = CodingConfig::default();
        // One ray at range 1 (the second range centre), goal distance 4 (fourth distance centre),
        // goal angle 20° (fourth angle centre).
        let raw = [1.0, 4.0, 20f64.to_radians()];
        let mut out = [0.0; 3 + 5 + 6];
        code(&c, 1, &raw, &mut out);
        assert_eq!(out[1], 0.5);
        assert_eq!(out[3 + 3], 0.5);
        assert!((out[8 + 3] - 0.5).abs() < 1e-15);
        // The closer centre is "off" at range 1, the farther one "on": σ((0.5 − 1)/0.125) and
        // σ((2 − 1)/0.5).
        assert!((out[0] - sigmoid(-4.0)).abs() < 1e-15);
        assert!((out[2] - sigmoid(2.0)).abs() < 1e-15);
        // Goal angle units rise with θ: σ((20 − (−120))/10) ... σ((20 − 120)/10).
        assert!((out[8] - sigmoid(14.0)).abs() < 1e-12);
        assert!((out[13] - sigmoid(-10.0)).abs() < 1e-12);
        assert!(out.windows(2).skip(8).all(|w| w[0] >= w[1]));
    }

    #[test]
    fn range_units_switch_on_as_range_decreases_and_stay_in_unit_interval() {
        let c = CodingConfig::default();
        let mut prev = [0.0; 14];
        for (i, &r) in [20.0, 4.0, 2.0, 1.0, 0.5, 0.1, 0.0].iter().enumerate() {
            let mut out = [0.0; 14];
            code(&c, 1, &[r, 1e9, -1e9], &mut out);
            assert!(out.iter().all(|v| (0.0..=1.0).contains(v)));
            if i > 0 {
                assert!(out[..3].iter().zip(&prev[..3]).all(|(a, b)| a > b));
            }
            prev = out;
        }
        assert!(prev[..3].iter().all(|&v| v > 0.98), "all on at range 0");
    }
}
