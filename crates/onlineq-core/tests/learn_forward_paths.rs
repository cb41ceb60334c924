//! The batched, dispatched forward pass gives exactly the bits of the unit-by-unit path
//! (`QNet::value`) and of the gradient pass, for the paper's shape (26 inputs: the fixed-length
//! loop) and others, and for every architecture, output unit and bias setting.

use onlineq_core::learn::{Architecture, Output, QNet};
use onlineq_core::rng::Rng;

#[test]
fn forward_equals_value_bit_for_bit() {
    let mut rng = Rng::from_seed(9);
    for (i, h, a) in [(26, 3, 6), (26, 5, 4), (7, 3, 6), (30, 2, 3)] {
        let kinds = [
            (Architecture::Separate, Output::Sigmoid, true),
            (Architecture::Shared, Output::Sigmoid, true),
            (Architecture::Separate, Output::Linear, false),
            (Architecture::Shared, Output::Linear, true),
            (Architecture::Shared, Output::Sigmoid, false),
            (Architecture::Linear, Output::Sigmoid, true),
            (Architecture::Linear, Output::Linear, false),
        ];
        for (arch, output, bias) in kinds {
            let mut net = QNet::with_units(arch, output, bias, i, h, a);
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
