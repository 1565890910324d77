//! The policy's bases beyond the thesis's kernels (the linear state, whitened principal
//! components of visited states) and the KL trust-region step: what `robust` is built from.
use aibo_nav::rl::{ACTIONS, Nac, NacParams, Projection, RbfBasis, SoftmaxPolicy, StepRule};
use nalgebra::DVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// States spread mostly along two directions of R^6, as views that differ in a few ways.
fn states(n: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let (a, b): (f64, f64) = (rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            let noise: Vec<f64> = (0..6).map(|_| rng.random_range(-0.01..0.01)).collect();
            vec![
                0.5 + 3.0 * a + noise[0],
                0.2 - 3.0 * a + noise[1],
                1.0 * b + noise[2],
                0.3 + 1.0 * b + noise[3],
                noise[4],
                0.7 + noise[5],
            ]
        })
        .collect()
}

#[test]
fn principal_components_are_whitened_uncorrelated_and_deterministic() {
    let s = states(400, 1);
    let p = Projection::fit(&s, 3);
    // Two directions carry the variance; a third has only the noise's, still whitened.
    assert_eq!(p.len(), 3);
    let z: Vec<Vec<f64>> = s.iter().map(|x| p.project(x).collect()).collect();
    for i in 0..2 {
        let mean = z.iter().map(|v| v[i]).sum::<f64>() / z.len() as f64;
        let var = z.iter().map(|v| (v[i] - mean).powi(2)).sum::<f64>() / z.len() as f64;
        assert!(mean.abs() < 1e-9, "component {i} is centred: {mean}");
        assert!(
            (var - 1.0).abs() < 1e-6,
            "component {i} has unit variance: {var}"
        );
        for j in 0..i {
            let c = z.iter().map(|v| v[i] * v[j]).sum::<f64>() / z.len() as f64;
            assert!(
                c.abs() < 1e-6,
                "components {i} and {j} are uncorrelated: {c}"
            );
        }
    }
    // The first axis is the large direction (x0 − x1), the second the small one (x2 + x3).
    let a0 = &p.axes[0];
    assert!(a0[0].abs() > 5.0 * a0[2].abs() && a0[0] * a0[1] < 0.0);
    let a1 = &p.axes[1];
    assert!(a1[2].abs() > 5.0 * a1[0].abs() && a1[2] * a1[3] > 0.0);
    assert_eq!(
        Projection::fit(&s, 3),
        p,
        "the same states give the same projection"
    );
}

#[test]
fn the_bases_features_are_the_bias_the_state_and_the_components() {
    let s = states(50, 2);
    let linear = RbfBasis::linear(6);
    assert_eq!(linear.len(), 7);
    let f = linear.features(&s[3]);
    assert_eq!(f[0], 1.0);
    for i in 0..6 {
        assert_eq!(f[1 + i], s[3][i]);
    }
    let principal = RbfBasis::principal(&s, 2);
    assert_eq!(principal.len(), 3);
    let f = principal.features(&s[3]);
    let z: Vec<f64> = principal
        .projection
        .as_ref()
        .expect("a projection")
        .project(&s[3])
        .collect();
    assert_eq!((f[0], f[1], f[2]), (1.0, z[0], z[1]));
    assert!(!principal.is_empty() && RbfBasis::linear(0).is_empty());
}

/// KL(π_old(·|x) ‖ π_new(·|x)) averaged over `fs`.
fn mean_kl(old: &SoftmaxPolicy, new: &SoftmaxPolicy, fs: &[DVector<f64>]) -> f64 {
    fs.iter()
        .map(|f| {
            let (p, q) = (old.probabilities(f), new.probabilities(f));
            (0..ACTIONS).map(|a| p[a] * (p[a] / q[a]).ln()).sum::<f64>()
        })
        .sum::<f64>()
        / fs.len() as f64
}

#[test]
fn the_kl_step_moves_the_policy_by_its_bound_whatever_the_reward_scale() {
    let s = states(300, 3);
    for reward_scale in [0.01, 1.0, 100.0] {
        let basis = RbfBasis::principal(&s, 2);
        let mut policy = SoftmaxPolicy::new(basis);
        let n = policy.basis.len();
        let params = NacParams {
            lambda: 0.0,
            gamma: 0.5,
            alpha: 0.01,
            epsilon_rad: 1.0,
            beta: 0.0,
            ridge: 1e-6,
            min_samples_factor: 1.0,
            max_samples_factor: 2.0,
            step: StepRule::Kl,
        };
        let mut critic = Nac::new(params, n, policy.parameter_len()).with_action_blocks(ACTIONS);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let fs: Vec<DVector<f64>> = s.iter().map(|x| policy.basis.features(x)).collect();
        let mut step = None;
        for (i, f) in fs.iter().enumerate() {
            let u = policy.sample_with(f, rng.random());
            // FORWARD is good where the first component is positive, LEFT elsewhere.
            let good = if f[1] > 0.0 { 0 } else { 2 };
            let r = reward_scale * if u == good { 1.0 } else { 0.0 };
            let next = &fs[(i + 1) % fs.len()];
            critic.observe(f, &policy.score(f, u), r, Some(next));
            if let Some((st, _)) = critic.actor_step() {
                step = Some(st);
                break;
            }
        }
        let step = step.expect("an update within the samples");
        let old = policy.clone();
        policy.add(&step);
        let kl = mean_kl(&old, &policy, &fs);
        assert!(
            (0.5 * params.alpha..=2.0 * params.alpha).contains(&kl),
            "reward ×{reward_scale}: KL {kl} of a step bounded by {}",
            params.alpha
        );
        // And the step goes the right way: FORWARD more likely where it pays.
        let f = fs.iter().find(|f| f[1] > 1.0).expect("such a state");
        assert!(policy.probabilities(f)[0] > old.probabilities(f)[0]);
    }
}

#[test]
fn a_fixed_bias_keeps_the_policy_uniform_on_average_over_centred_features() {
    let s = states(200, 5);
    let mut policy = SoftmaxPolicy::new(RbfBasis::principal(&s, 2)).without_bias();
    let n = policy.basis.len();
    let fs: Vec<DVector<f64>> = s.iter().map(|x| policy.basis.features(x)).collect();
    for f in &fs {
        for u in 0..ACTIONS {
            let psi = policy.score(f, u);
            assert!(
                (0..ACTIONS).all(|j| psi[j * n] == 0.0),
                "no score on a bias"
            );
        }
    }
    // Any step, even one that pushes every bias: the biases stay 0, and the mean preference of
    // each action over the fitted states stays 0 (the components are centred).
    policy.add(&DVector::from_element(policy.parameter_len(), 0.7));
    assert!((0..ACTIONS).all(|j| policy.theta[j * n] == 0.0));
    for k in 0..ACTIONS {
        let mean = fs.iter().map(|f| policy.preferences(f)[k]).sum::<f64>() / fs.len() as f64;
        assert!(mean.abs() < 1e-9, "action {k}'s mean preference {mean}");
    }
}
