//! Edges of ε-greedy selection that random draws almost never reach, set up exactly: a draw
//! equal to ε is not exploratory (the rule is `u < ε`), found by mutation testing (issue 16).

use onlineq_core::learn::select_epsilon_greedy;
use onlineq_core::rng::Rng;

#[test]
fn a_draw_equal_to_epsilon_takes_the_greedy_action() {
    let q = [0.0, 1.0, 0.5, 0.2, 0.1, 0.3]; // greedy: action 1
    for seed in 0..20 {
        let mut rng = Rng::from_seed(seed);
        let u = rng.clone().uniform(); // the draw the selection will make
        assert!(u > 0.0);
        // ε = u exactly: not u < ε, so greedy (`u <= ε` would pick ⌊6 · u/ε⌋ capped = 5)
        assert_eq!(select_epsilon_greedy(&q, u, &mut rng), 1, "seed {seed}");
        // ε just above u: exploratory, action ⌊6 · u/ε⌋ (the last one, 5, as u/ε → 1)
        let mut rng = Rng::from_seed(seed);
        let eps = f64::min(1.0, u * (1.0 + 1e-12));
        if u < eps {
            assert_eq!(select_epsilon_greedy(&q, eps, &mut rng), 5, "seed {seed}");
        }
    }
}
