//! One step of NAC's critic and actor at 53 features: the RBF features and the score of a state,
//! LSTD-Q(λ)'s rank-one update, and the regularised solve with the angle test (`nac_update`).

use aibo_nav::rl::{Nac, RbfBasis, SoftmaxPolicy, preset};
use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn nac_update(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for (name, d) in [("robust", 12usize), ("1", 20)] {
        let config = preset(name).expect("a preset");
        let policy = SoftmaxPolicy::new(RbfBasis::random(d, 53, 1.06, &mut rng));
        let states: Vec<Vec<f64>> = (0..64)
            .map(|_| (0..53).map(|_| rng.random::<f64>() / 7.3).collect())
            .collect();
        let mut nac = Nac::new(config.nac, policy.basis.len(), policy.parameter_len());
        let mut k = 0usize;
        c.bench_function(
            &format!("nac_update/{name} (d = {d}, critic {})", nac.dim()),
            |b| {
                b.iter(|| {
                    let (x, x2) = (&states[k % 64], &states[(k + 1) % 64]);
                    k += 1;
                    let f = policy.basis.features(x);
                    let psi = policy.score(&f, k % 4);
                    let f2 = policy.basis.features(x2);
                    nac.observe(&f, &psi, 0.01, Some(&f2));
                    // Keep the statistics from being forgotten so every iteration solves.
                    nac.samples = nac.min_samples();
                    std::hint::black_box(nac.solve());
                })
            },
        );
    }
}

criterion_group!(benches, nac_update);
criterion_main!(benches);
