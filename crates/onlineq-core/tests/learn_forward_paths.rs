//! The batched, dispatched forward pass gives exactly the bits of the unit-by-unit path
//! (`QNet::value`), for the paper's shape (26 inputs: the fixed-length loop) and others.

use onlineq_core::learn::{Architecture, QNet};
use onlineq_core::rng::Rng;

#[test]
fn forward_equals_value_bit_for_bit() {
    let mut rng = Rng::from_seed(9);
    for (i, h, a) in [(26, 3, 6), (26, 5, 4), (7, 3, 6), (30, 2, 3)] {
        for arch in [Architecture::Separate, Architecture::Shared] {
            let mut net = QNet::new(arch, i, h, a);
            net.init_uniform(&mut rng, 2.0);
            let mut q = vec![0.0; a];
            for _ in 0..200 {
                let x: Vec<f64> = (0..i).map(|_| rng.range(-1.0, 2.0)).collect();
                net.forward(&x, &mut q);
                let mut g = vec![0.0; net.support_len()];
                for (act, &qa) in q.iter().enumerate() {
                    assert_eq!(
                        qa.to_bits(),
                        net.value(&x, act).to_bits(),
                        "{i}-{h}-{a} {arch:?}"
                    );
                    let qg = net.value_and_gradient_compact(&x, act, &mut g);
                    assert_eq!(
                        qa.to_bits(),
                        qg.to_bits(),
                        "gradient pass {i}-{h}-{a} {arch:?}"
                    );
                }
            }
        }
    }
}
