//! Action selection: the Boltzmann distribution of eq. 15, ε-greedy selection, and the greedy
//! action; [`Policy`] names the rule a selection follows.

use crate::error::{Error, Result};
use crate::rng::Rng;

/// How an action is selected at one step (Fig. 1/2 step 3).
///
/// # References
/// eq. 15 (`Boltzmann`); ε-greedy (`EpsilonGreedy`) is beyond the paper (Watkins 1989; Sutton &
/// Barto 2018 §2.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Policy {
    /// The Boltzmann distribution of eq. 15 at temperature T ≥ 0 (T = 0: greedy).
    Boltzmann(f64),
    /// With probability ε a uniformly random action, otherwise the greedy one ([`greedy_action`]).
    EpsilonGreedy(f64),
    /// No policy was given: allowed only when the action is forced and the rule does not need
    /// the probabilities π (every rule but `expected`); nothing can be drawn from it.
    Unknown,
}

impl From<f64> for Policy {
    /// A temperature is the Boltzmann policy at that temperature (today's calls).
    fn from(temperature: f64) -> Policy {
        Policy::Boltzmann(temperature)
    }
}

impl Policy {
    /// The policy of a call that takes `temperature` or `epsilon` (at most one): Boltzmann,
    /// ε-greedy, or [`Policy::Unknown`] if neither is given.
    ///
    /// # Errors
    /// Both given ([`Error::Argument`] naming `temperature, epsilon`).
    pub fn from_parts(temperature: Option<f64>, epsilon: Option<f64>) -> Result<Policy> {
        match (temperature, epsilon) {
            (Some(t), None) => Ok(Policy::Boltzmann(t)),
            (None, Some(e)) => Ok(Policy::EpsilonGreedy(e)),
            (None, None) => Ok(Policy::Unknown),
            (Some(t), Some(e)) => Err(Error::argument(
                "temperature, epsilon",
                format!("{t}, {e}"),
                "give exactly one: temperature (Boltzmann, eq. 15) or epsilon (ε-greedy)",
            )),
        }
    }

    /// Checks the parameter: T ≥ 0 and not NaN (`{prefix}temperature`), ε in [0, 1]
    /// (`{prefix}epsilon`).
    #[inline]
    pub fn validate(&self, prefix: &str) -> Result<()> {
        match *self {
            Policy::Boltzmann(t) if t >= 0.0 => Ok(()),
            Policy::EpsilonGreedy(e) if (0.0..=1.0).contains(&e) => Ok(()),
            Policy::Unknown => Ok(()),
            _ => Err(self.range_error(prefix)),
        }
    }

    /// The error of an out-of-range parameter (kept out of the hot path).
    #[cold]
    #[inline(never)]
    fn range_error(&self, prefix: &str) -> Error {
        match *self {
            Policy::EpsilonGreedy(e) => Error::argument(
                &format!("{prefix}epsilon"),
                e,
                "must be in [0, 1] (0 = greedy)",
            ),
            Policy::Boltzmann(t) => Error::argument(
                &format!("{prefix}temperature"),
                t,
                "must be >= 0 and not NaN (0 = greedy)",
            ),
            Policy::Unknown => unreachable!("an unknown policy has no parameter"),
        }
    }

    /// Draws an action for Q row `q`, from `rng`; `scratch` (length |A|) may be overwritten.
    /// Draws: Boltzmann as [`select_action`]; ε-greedy as [`select_epsilon_greedy`].
    ///
    /// # Panics
    /// For [`Policy::Unknown`] (the agent rejects it first), or as [`select_action`].
    #[inline]
    pub fn select(&self, q: &[f64], rng: &mut Rng, scratch: &mut [f64]) -> usize {
        match *self {
            Policy::Boltzmann(t) => select_action(q, t, rng, scratch),
            Policy::EpsilonGreedy(e) => select_epsilon_greedy(q, e, rng),
            Policy::Unknown => panic!("Policy::select: no policy to draw from"),
        }
    }

    /// Writes π(a | x) for every action: eq. 15 ([`boltzmann_probabilities`]) or
    /// [`epsilon_greedy_probabilities`]; the probabilities with which [`Policy::select`] draws.
    ///
    /// # Panics
    /// For [`Policy::Unknown`], or if `out.len() != q.len()`.
    pub fn probabilities(&self, q: &[f64], out: &mut [f64]) {
        match *self {
            Policy::Boltzmann(t) => boltzmann_probabilities(q, t, out),
            Policy::EpsilonGreedy(e) => epsilon_greedy_probabilities(q, e, out),
            Policy::Unknown => panic!("Policy::probabilities: no policy"),
        }
    }
}

/// ε-greedy probabilities: `π(a) = ε/|A|` for every action, plus `1 − ε` on [`greedy_action`]
/// (ties go to the lowest index, the action [`select_epsilon_greedy`] takes).
///
/// # Panics
/// If `q` is empty or `out.len() != q.len()`.
pub fn epsilon_greedy_probabilities(q: &[f64], epsilon: f64, out: &mut [f64]) {
    assert_eq!(
        q.len(),
        out.len(),
        "epsilon_greedy_probabilities: length mismatch"
    );
    out.fill(epsilon / q.len() as f64);
    out[greedy_action(q)] += 1.0 - epsilon;
}

/// ε-greedy selection. `ε == 0` returns [`greedy_action`] without drawing; otherwise exactly one
/// `rng.uniform()` draw `u`: if `u < ε` the action is `⌊|A| · (u / ε)⌋` (capped at |A| − 1; given
/// `u < ε`, `u / ε` is uniform in [0, 1), so every action has probability ε/|A|), else the greedy
/// action.
///
/// # Panics
/// If `q` is empty.
pub fn select_epsilon_greedy(q: &[f64], epsilon: f64, rng: &mut Rng) -> usize {
    if epsilon == 0.0 {
        return greedy_action(q);
    }
    let u = rng.uniform();
    if u < epsilon {
        let n = q.len();
        (((u / epsilon) * n as f64) as usize).min(n - 1)
    } else {
        greedy_action(q)
    }
}

/// The greedy action: the first index of the largest Q value (ties go to the lowest index; NaN
/// values are never chosen unless every value is NaN, then 0).
///
/// # Panics
/// If `q` is empty.
///
/// # References
/// §2.1 (the greedy policy takes the action with the highest predicted return), eq. 3.
pub fn greedy_action(q: &[f64]) -> usize {
    assert!(!q.is_empty(), "greedy_action: no actions");
    let mut best = 0;
    for (a, &v) in q.iter().enumerate().skip(1) {
        // `!(v <= q[best])` would prefer NaN; `v > q[best]` keeps the first maximum.
        if v > q[best] || (q[best].is_nan() && !v.is_nan()) {
            best = a;
        }
    }
    best
}

/// Writes the Boltzmann probabilities `P(a|x) = e^{Q_a/T} / Σ_b e^{Q_b/T}` into `out`, computed
/// stably by subtracting `max Q` first; `T == 0` gives the one-hot distribution on
/// [`greedy_action`].
///
/// # Panics
/// If `q` is empty or `out.len() != q.len()`.
///
/// # References
/// eq. 15.
pub fn boltzmann_probabilities(q: &[f64], temperature: f64, out: &mut [f64]) {
    boltzmann_into(q, temperature, out);
}

/// The body of [`boltzmann_probabilities`], inlined into [`select_action`].
#[inline(always)]
fn boltzmann_into(q: &[f64], temperature: f64, out: &mut [f64]) {
    assert_eq!(
        q.len(),
        out.len(),
        "boltzmann_probabilities: length mismatch"
    );
    let best = greedy_action(q);
    if temperature == 0.0 {
        out.fill(0.0);
        out[best] = 1.0;
        return;
    }
    let m = q[best];
    let mut sum = 0.0;
    for (p, &v) in out.iter_mut().zip(q) {
        *p = ((v - m) / temperature).exp(); // eq. 15 numerator, scaled by e^{−max/T}
        sum += *p;
    }
    for p in out.iter_mut() {
        *p /= sum; // eq. 15 denominator (sum >= 1: the maximum contributes e^0)
    }
}

/// Selects an action from the Boltzmann distribution at `temperature` (eq. 15).
///
/// `T == 0` returns [`greedy_action`] without drawing from `rng`; otherwise exactly one
/// `rng.uniform()` draw `u` is made and the first action whose cumulative probability exceeds `u`
/// is returned (on rounding, the last action with positive probability). `scratch` (length |A|)
/// receives the probabilities.
///
/// # Panics
/// If `q` is empty or `scratch.len() != q.len()`.
///
/// # References
/// eq. 15, §5.2 (T reduced from 0.05 to 0.01).
pub fn select_action(q: &[f64], temperature: f64, rng: &mut Rng, scratch: &mut [f64]) -> usize {
    if temperature == 0.0 {
        assert_eq!(q.len(), scratch.len(), "select_action: length mismatch");
        return greedy_action(q);
    }
    boltzmann_into(q, temperature, scratch);
    pick_by_uniform(q, scratch, rng.uniform())
}

/// The inverse-CDF step of [`select_action`] for a given draw `u` (in use, `rng.uniform()` in
/// [0, 1)): the first action whose cumulative probability in `probs` exceeds `u`; if none does
/// (rounding left the sum ≤ u), the last action with positive probability, else the greedy one.
fn pick_by_uniform(q: &[f64], probs: &[f64], u: f64) -> usize {
    let mut cum = 0.0;
    let mut last_positive = None;
    for (a, &p) in probs.iter().enumerate() {
        cum += p;
        if cum > u {
            return a;
        }
        if p > 0.0 {
            last_positive = Some(a);
        }
    }
    last_positive.unwrap_or_else(|| greedy_action(q))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_draw_equal_to_a_cumulative_probability_takes_the_next_action() {
        // equal values: p = [1/2, 1/2] exactly; u = 1/2 is not below the first cumulative
        // probability (eq. 15 sampled by "first cumulative probability > u")
        let q = [0.3, 0.3];
        let mut p = [0.0; 2];
        boltzmann_into(&q, 0.05, &mut p);
        assert_eq!(p, [0.5, 0.5]);
        assert_eq!(pick_by_uniform(&q, &p, 0.5), 1);
        assert_eq!(pick_by_uniform(&q, &p, 0.5 - f64::EPSILON), 0);
    }

    #[test]
    fn past_the_sum_the_last_positive_action_is_taken_not_the_greedy_one() {
        // p[2] underflows to 0; a draw past the sum (rounding) falls back to action 1, the last
        // with positive probability, which is not the greedy action 0
        let q = [1.0, 0.9, -1000.0];
        let mut p = [0.0; 3];
        boltzmann_into(&q, 0.1, &mut p);
        assert!(p[0] > p[1] && p[1] > 0.0 && p[2] == 0.0, "{p:?}");
        assert_eq!(pick_by_uniform(&q, &p, 2.0), 1);
        // no positive probability at all (not reachable from eq. 15): the greedy action
        assert_eq!(pick_by_uniform(&q, &[0.0; 3], 2.0), 0);
    }

    #[test]
    fn greedy_takes_the_first_maximum() {
        assert_eq!(greedy_action(&[0.1, 0.5, 0.5, 0.2]), 1);
        assert_eq!(greedy_action(&[0.7]), 0);
        assert_eq!(greedy_action(&[f64::NAN, 0.2, 0.3]), 2);
    }

    #[test]
    fn zero_temperature_is_one_hot_and_draws_nothing() {
        let q = [0.2, 0.9, 0.9];
        let mut p = [0.0; 3];
        boltzmann_probabilities(&q, 0.0, &mut p);
        assert_eq!(p, [0.0, 1.0, 0.0]);
        let mut rng = Rng::from_seed(1);
        let before = rng.clone();
        assert_eq!(select_action(&q, 0.0, &mut rng, &mut p), 1);
        assert_eq!(rng, before);
    }

    #[test]
    fn probabilities_sum_to_one_and_match_eq_15() {
        let q = [0.1, 0.4, 0.35, 0.0];
        let t = 0.05;
        let mut p = [0.0; 4];
        boltzmann_probabilities(&q, t, &mut p);
        let z: f64 = q.iter().map(|v| (v / t).exp()).sum();
        for a in 0..4 {
            assert!((p[a] - (q[a] / t).exp() / z).abs() < 1e-14);
        }
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-14);
    }

    #[test]
    fn stable_for_huge_values_and_tiny_temperatures() {
        let q = [1e300, 1e300 - 1e290, -1e300];
        let mut p = [0.0; 3];
        boltzmann_probabilities(&q, 1e-300, &mut p);
        assert!(p.iter().all(|v| v.is_finite()));
        assert_eq!(p, [1.0, 0.0, 0.0]);
        boltzmann_probabilities(&[800.0, 800.0], 0.5, &mut p[..2]);
        assert_eq!(&p[..2], &[0.5, 0.5]);
    }

    #[test]
    fn one_draw_per_selection() {
        let q = [0.3, 0.1, 0.2];
        let mut p = [0.0; 3];
        let mut rng = Rng::from_seed(9);
        let mut shadow = Rng::from_seed(9);
        for _ in 0..100 {
            let a = select_action(&q, 0.1, &mut rng, &mut p);
            let u = shadow.uniform();
            let mut cum = 0.0;
            let expect = p.iter().position(|&pi| {
                cum += pi;
                cum > u
            });
            assert_eq!(Some(a), expect);
        }
        assert_eq!(rng, shadow);
    }

    #[test]
    fn epsilon_greedy_draws_once_and_matches_its_probabilities() {
        let q = [0.2, 0.7, 0.7, 0.1];
        let mut p = [0.0; 4];
        epsilon_greedy_probabilities(&q, 0.2, &mut p);
        assert_eq!(p, [0.05, 0.05 + (1.0 - 0.2), 0.05, 0.05]);
        let mut rng = Rng::from_seed(3);
        let before = rng.clone();
        assert_eq!(select_epsilon_greedy(&q, 0.0, &mut rng), 1);
        assert_eq!(rng, before, "ε = 0 draws nothing");
        let n = 200_000;
        let mut counts = [0usize; 4];
        let mut shadow = Rng::from_seed(3);
        for _ in 0..n {
            counts[select_epsilon_greedy(&q, 0.2, &mut rng)] += 1;
            shadow.uniform();
        }
        assert_eq!(rng, shadow, "one draw per selection");
        for a in 0..4 {
            let f = counts[a] as f64 / n as f64;
            let sd = (p[a] * (1.0 - p[a]) / n as f64).sqrt();
            assert!((f - p[a]).abs() < 5.0 * sd, "a={a} f={f} p={}", p[a]);
        }
        // ε = 1: uniform, and u just below 1 still gives a valid action.
        let mut counts = [0usize; 4];
        for _ in 0..40_000 {
            counts[select_epsilon_greedy(&q, 1.0, &mut rng)] += 1;
        }
        assert!(counts.iter().all(|&c| c > 9_000), "{counts:?}");
    }

    #[test]
    fn policies_from_parts_and_their_checks() {
        assert_eq!(
            Policy::from_parts(Some(0.1), None).unwrap(),
            Policy::Boltzmann(0.1)
        );
        assert_eq!(
            Policy::from_parts(None, Some(0.3)).unwrap(),
            Policy::EpsilonGreedy(0.3)
        );
        assert_eq!(Policy::from_parts(None, None).unwrap(), Policy::Unknown);
        let e = Policy::from_parts(Some(0.1), Some(0.1)).unwrap_err();
        assert!(e.to_string().contains("temperature, epsilon"), "{e}");
        for bad in [-0.01, 1.01, f64::NAN] {
            let e = Policy::EpsilonGreedy(bad).validate("").unwrap_err();
            assert!(e.to_string().contains("epsilon"), "{e}");
        }
        let e = Policy::Boltzmann(-1.0).validate("bootstrap.").unwrap_err();
        assert!(e.to_string().contains("bootstrap.temperature"), "{e}");
        Policy::EpsilonGreedy(1.0).validate("").unwrap();
        Policy::Unknown.validate("").unwrap();
        assert_eq!(Policy::from(0.05), Policy::Boltzmann(0.05));
    }

    #[test]
    fn empirical_frequencies_match_probabilities() {
        let q = [0.5, 0.45, 0.3, 0.52];
        let t = 0.05;
        let mut p = [0.0; 4];
        boltzmann_probabilities(&q, t, &mut p);
        let mut rng = Rng::from_seed(2024);
        let n = 200_000;
        let mut counts = [0usize; 4];
        let mut scratch = [0.0; 4];
        for _ in 0..n {
            counts[select_action(&q, t, &mut rng, &mut scratch)] += 1;
        }
        for a in 0..4 {
            let f = counts[a] as f64 / n as f64;
            // 5 binomial standard deviations.
            let sd = (p[a] * (1.0 - p[a]) / n as f64).sqrt();
            assert!(
                (f - p[a]).abs() < 5.0 * sd + 1e-12,
                "a={a} f={f} p={}",
                p[a]
            );
        }
    }
}
