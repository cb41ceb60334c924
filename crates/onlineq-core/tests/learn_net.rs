//! The Q networks: forward pass against the closed form of eqs. 16–17 written out here, and the
//! back-propagated gradient (Appendix A eqs. 18–19) against central finite differences
//! (relative tolerance 1e-6).

use onlineq_core::learn::{Architecture, Output, QNet};
use onlineq_core::rng::Rng;

fn sig(s: f64) -> f64 {
    1.0 / (1.0 + (-s).exp())
}

/// Q_a(x) straight from the documented flat layout `w_hidden, b_hidden, w_out, b_out`.
fn q_closed_form(
    arch: Architecture,
    p: &[f64],
    (i_n, h_n, a_n): (usize, usize, usize),
    x: &[f64],
    a: usize,
) -> f64 {
    let nets = if arch == Architecture::Separate {
        a_n
    } else {
        1
    };
    let k = if arch == Architecture::Separate { a } else { 0 };
    let wh = |k: usize, h: usize, i: usize| p[(k * h_n + h) * i_n + i];
    let bh = |k: usize, h: usize| p[nets * h_n * i_n + k * h_n + h];
    let wo = |a: usize, h: usize| p[nets * h_n * (i_n + 1) + a * h_n + h];
    let bo = |a: usize| p[nets * h_n * (i_n + 1) + a_n * h_n + a];
    let mut s = bo(a);
    for h in 0..h_n {
        let mut sh = bh(k, h);
        for i in 0..i_n {
            sh += wh(k, h, i) * x[i];
        }
        s += wo(a, h) * sig(sh);
    }
    sig(s)
}

fn random_net(arch: Architecture, dims: (usize, usize, usize), rng: &mut Rng) -> QNet {
    let mut net = QNet::new(arch, dims.0, dims.1, dims.2);
    net.init_uniform(rng, 2.0);
    net
}

#[test]
fn forward_matches_the_closed_form_of_eqs_16_17() {
    let mut rng = Rng::from_seed(3);
    for arch in [Architecture::Separate, Architecture::Shared] {
        // the paper's 26-3-1 ×6, and nets on both sides of the batched path's 64 hidden units
        // in all (6 × 10 = 60 and 64 batched; 6 × 12 = 72 and 65 unit by unit)
        for &dims in &[
            (1, 1, 2),
            (3, 2, 4),
            (26, 3, 6),
            (26, 10, 6),
            (26, 12, 6),
            (5, 64, 3),
            (5, 65, 3),
        ] {
            let net = random_net(arch, dims, &mut rng);
            let x: Vec<f64> = (0..dims.0).map(|_| rng.range(-1.0, 1.0)).collect();
            let mut q = vec![0.0; dims.2];
            net.forward(&x, &mut q);
            for a in 0..dims.2 {
                let want = q_closed_form(arch, net.params(), dims, &x, a);
                assert!((q[a] - want).abs() < 1e-14, "{arch} {dims:?} a={a}");
                let one = net.value(&x, a); // Q(x, a) alone, its own path
                assert!((one - want).abs() < 1e-14, "value: {arch} {dims:?} a={a}");
                assert!(q[a] > 0.0 && q[a] < 1.0);
            }
        }
    }
}

/// Every kind of network: the three architectures × both output units × with and without biases.
fn kinds() -> Vec<(Architecture, Output, bool)> {
    let mut out = Vec::new();
    for arch in [
        Architecture::Separate,
        Architecture::Shared,
        Architecture::Linear,
    ] {
        for output in [Output::Sigmoid, Output::Linear] {
            for bias in [true, false] {
                out.push((arch, output, bias));
            }
        }
    }
    out
}

#[test]
fn linear_networks_match_their_closed_form() {
    // Q_a(x) = f_o(b_out[a] + Σ_i w_out[a,i] x_i), layout w_out (A, I) then b_out (A).
    let mut rng = Rng::from_seed(4);
    let (i_n, a_n) = (5, 3);
    for (output, bias) in [
        (Output::Sigmoid, true),
        (Output::Linear, true),
        (Output::Linear, false),
    ] {
        let mut net = QNet::with_units(Architecture::Linear, output, bias, i_n, 7, a_n);
        assert_eq!(net.n_params(), a_n * (i_n + usize::from(bias)));
        net.init_uniform(&mut rng, 2.0);
        let x: Vec<f64> = (0..i_n).map(|_| rng.range(-1.0, 1.0)).collect();
        let mut q = vec![0.0; a_n];
        net.forward(&x, &mut q);
        let p = net.params();
        for a in 0..a_n {
            let mut s = if bias { p[a_n * i_n + a] } else { 0.0 };
            for i in 0..i_n {
                s += p[a * i_n + i] * x[i];
            }
            let want = if output == Output::Sigmoid { sig(s) } else { s };
            assert!((q[a] - want).abs() < 1e-14, "{output} bias={bias} a={a}");
        }
    }
}

#[test]
fn one_hot_inputs_on_a_bias_free_linear_net_read_a_table() {
    // With one-hot x = e_s, Q(x, a) = w_out[a, s]: the network is exactly a lookup table.
    let mut rng = Rng::from_seed(6);
    let (i_n, a_n) = (4, 3);
    let mut net = QNet::with_units(Architecture::Linear, Output::Linear, false, i_n, 1, a_n);
    net.init_uniform(&mut rng, 3.0);
    let mut q = vec![0.0; a_n];
    let mut g = vec![0.0; net.support_len()];
    for s in 0..i_n {
        let mut x = vec![0.0; i_n];
        x[s] = 1.0;
        net.forward(&x, &mut q);
        for a in 0..a_n {
            assert_eq!(q[a], net.params()[a * i_n + s]);
            net.value_and_gradient_compact(&x, a, &mut g);
            assert_eq!(g, x, "∇Q is the indicator of the table entry");
        }
    }
}

#[test]
fn gradient_matches_central_finite_differences() {
    let h = 1e-3;
    let mut rng = Rng::from_seed(17);
    for (arch, output, bias) in kinds() {
        for &dims in &[(1, 1, 2), (4, 3, 3), (26, 3, 6)] {
            for _rep in 0..3 {
                let mut net = QNet::with_units(arch, output, bias, dims.0, dims.1, dims.2);
                net.init_uniform(&mut rng, 2.0);
                let x: Vec<f64> = (0..dims.0).map(|_| rng.range(-1.5, 1.5)).collect();
                let mut g = vec![0.0; net.n_params()];
                for a in 0..dims.2 {
                    net.gradient(&x, a, &mut g);
                    let mut probe = net.clone();
                    let mut nonzero = 0;
                    for j in 0..net.n_params() {
                        let p0 = net.params()[j];
                        let mut at = |d: f64| {
                            probe.params_mut()[j] = p0 + d;
                            probe.value(&x, a)
                        };
                        // Five-point central difference: O(h^4) truncation error.
                        let v = [at(2.0 * h), at(h), at(-h), at(-2.0 * h)];
                        let fd = (-v[0] + 8.0 * v[1] - 8.0 * v[2] + v[3]) / (12.0 * h);
                        probe.params_mut()[j] = p0;
                        if v.iter().all(|&vi| vi == v[0]) {
                            // Q_a does not depend on this parameter at all (eq. 14).
                            assert_eq!(g[j], 0.0, "{arch} {output} {dims:?} a={a} j={j}");
                        } else {
                            nonzero += 1;
                            let tol = 1e-6 * g[j].abs().max(fd.abs()) + 1e-12;
                            assert!(
                                (g[j] - fd).abs() <= tol,
                                "{arch} {output} {dims:?} a={a} j={j}: analytic {} vs fd {fd}",
                                g[j]
                            );
                        }
                    }
                    // Q_a depends on one hidden layer (I+b)·H, its H output weights and bias b;
                    // a linear net's Q_a on its row of I weights and its bias.
                    let b = usize::from(bias);
                    let want = if arch == Architecture::Linear {
                        dims.0 + b
                    } else {
                        (dims.0 + b) * dims.1 + dims.1 + b
                    };
                    assert_eq!(nonzero, want, "{arch} {output} bias={bias} {dims:?}");
                    assert_eq!(net.support_len(), want);
                }
            }
        }
    }
}

#[test]
fn separate_gradient_touches_only_the_selected_actions_network() {
    // §4 / eq. 14: with |A| separate networks ∇Q_t is zero on every other network.
    let mut rng = Rng::from_seed(5);
    let (i_n, h_n, a_n) = (5, 3, 4);
    let net = random_net(Architecture::Separate, (i_n, h_n, a_n), &mut rng);
    let x: Vec<f64> = (0..i_n).map(|_| rng.uniform()).collect();
    let mut g = vec![0.0; net.n_params()];
    let a = 2;
    net.gradient(&x, a, &mut g);
    let off_bh = a_n * h_n * i_n;
    let off_wo = off_bh + a_n * h_n;
    let off_bo = off_wo + a_n * h_n;
    for (j, &gj) in g.iter().enumerate() {
        let mine = (j >= a * h_n * i_n && j < (a + 1) * h_n * i_n)
            || (j >= off_bh + a * h_n && j < off_bh + (a + 1) * h_n)
            || (j >= off_wo + a * h_n && j < off_wo + (a + 1) * h_n)
            || j == off_bo + a;
        assert_eq!(gj != 0.0, mine, "j={j}");
    }
}

#[test]
fn a_network_reports_the_shape_it_was_built_with() {
    for (arch, output, bias) in kinds() {
        for &(i, h, a) in &[(26, 3, 6), (4, 7, 2)] {
            let net = QNet::with_units(arch, output, bias, i, h, a);
            let hidden = if arch == Architecture::Linear { 0 } else { h };
            assert_eq!(
                (net.architecture(), net.output(), net.bias()),
                (arch, output, bias)
            );
            assert_eq!(
                (net.n_inputs(), net.n_hidden(), net.n_actions()),
                (i, hidden, a),
                "{arch}"
            );
        }
    }
}
