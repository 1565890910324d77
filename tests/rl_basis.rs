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
            kl_damping: 0.0,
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

/// φ or ψ with a zero inserted after each block of `n`.
fn padded(v: &DVector<f64>, n: usize) -> DVector<f64> {
    let mut out = Vec::new();
    for block in v.as_slice().chunks(n) {
        out.extend_from_slice(block);
        out.push(0.0);
    }
    DVector::from_vec(out)
}

#[test]
fn a_grown_critic_equals_one_that_always_had_the_feature_at_zero() {
    let basis = RbfBasis::from_visited(&states(50, 4), 5);
    let policy = SoftmaxPolicy::new(basis).with_floor(0.2);
    let n = policy.basis.len();
    let params = NacParams {
        step: StepRule::Kl,
        ..NacParams::thesis(0.5, 0.95, 0.05)
    };
    let mut small = Nac::new(params, n, policy.parameter_len()).with_action_blocks(ACTIONS);
    let mut big = Nac::new(params, n + 1, ACTIONS * (n + 1)).with_action_blocks(ACTIONS);
    let s = states(30, 5);
    for (t, x) in s.windows(2).enumerate() {
        let (f, f2) = (policy.basis.features(&x[0]), policy.basis.features(&x[1]));
        let psi = policy.score(&f, t % ACTIONS);
        let r = 0.1 * t as f64 - 1.0;
        small.observe(&f, &psi, r, Some(&f2));
        big.observe(&padded(&f, n), &padded(&psi, n), r, Some(&padded(&f2, n)));
        if t == 10 {
            small.w_prev = Some((0..small.advantage_len).map(|i| i as f64).collect());
            big.w_prev = Some(
                padded(&DVector::from_vec(small.w_prev.clone().unwrap()), n)
                    .as_slice()
                    .to_vec(),
            );
        }
    }
    small.insert_feature();
    assert_eq!(
        (small.value_len, small.advantage_len),
        (n + 1, ACTIONS * (n + 1))
    );
    assert_eq!(small.a, big.a);
    assert_eq!(
        (&small.b, &small.z, &small.w_prev),
        (&big.b, &big.z, &big.w_prev)
    );
    assert_eq!(small.fisher, big.fisher);
    // And it keeps learning: the next sample lands where the big critic's does.
    let mut grown = policy.clone();
    grown.add_centre(s[29].clone());
    let (f, f2) = (grown.basis.features(&s[3]), grown.basis.features(&s[29]));
    let psi = grown.score(&f, 1);
    small.observe(&f, &psi, 0.5, Some(&f2));
    big.observe(&f, &psi, 0.5, Some(&f2));
    assert_eq!(small.a, big.a);
}

#[test]
fn a_new_centre_leaves_the_policy_unchanged_and_covers_its_state() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let s = states(60, 7);
    let mut policy = SoftmaxPolicy::new(RbfBasis::from_visited(&s[..30], 4));
    policy.theta = (0..policy.parameter_len())
        .map(|_| rng.random_range(-1.0..1.0))
        .collect();
    let before: Vec<[f64; ACTIONS]> = s
        .iter()
        .map(|x| policy.probabilities(&policy.basis.features(x)))
        .collect();
    let n = policy.basis.len();
    let far = vec![9.0; 6];
    assert!(
        policy.basis.kernels(&far).all(|g| g < 1e-6),
        "no kernel covers it"
    );
    policy.add_centre(far.clone());
    assert_eq!(policy.parameter_len(), ACTIONS * (n + 1));
    assert!((policy.basis.kernels(&far).last().unwrap() - 1.0).abs() < 1e-12);
    for (x, p) in s.iter().zip(&before) {
        assert_eq!(&policy.probabilities(&policy.basis.features(x)), p);
    }
}

#[test]
fn a_growing_learner_adds_a_kernel_for_a_new_view_and_stops_at_its_limit() {
    use aibo_nav::rl::{AgentObs, Learner, NacAgent, Transition, preset};
    let config = preset("robust:warmup=10,d=3,grow=5,novelty=0.3,memory=0").unwrap();
    assert_eq!((config.grow, config.novelty), (5, 0.3));
    assert_eq!(
        preset("robust:grow=4").unwrap().novelty,
        aibo_nav::rl::DEFAULT_NOVELTY
    );
    assert!(preset("robust:grow=2.5").is_none() && preset("robust:novelty=1").is_none());
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let mut learner = Learner::Nac(Box::new(NacAgent::new(config, 6, &mut rng)));
    let near = states(12, 9);
    let mut far: Vec<Vec<f32>> = Vec::new();
    for k in 0..6 {
        far.push((0..6).map(|i| if i == k { 40.0 } else { 0.0 }).collect());
    }
    let kernels = |l: &Learner| match l {
        Learner::Nac(a) => a.policy.as_ref().map(|p| p.basis.centres.len()),
        _ => None,
    };
    let as32 = |x: &Vec<f64>| x.iter().map(|&v| v as f32).collect::<Vec<f32>>();
    let step = |l: &mut Learner, a: &[f32], b: &[f32]| {
        l.learn(
            Transition {
                obs: AgentObs {
                    state: a,
                    memory: &[],
                    truth: None,
                },
                action: 0,
                reward: -0.1,
                next: AgentObs {
                    state: b,
                    memory: &[],
                    truth: None,
                },
                terminated: false,
                truncated: false,
            },
            0.5,
            0.5,
        );
    };
    for w in near.windows(2).take(10) {
        step(&mut learner, &as32(&w[0]), &as32(&w[1]));
    }
    assert_eq!(kernels(&learner), Some(3), "the warm-up placed d centres");
    // A view like the warm-up's adds nothing; a view far from every centre adds one.
    step(&mut learner, &as32(&near[10]), &as32(&near[11]));
    assert_eq!(kernels(&learner), Some(3));
    step(&mut learner, &as32(&near[11]), &far[0]);
    assert_eq!(kernels(&learner), Some(4));
    for k in 1..6 {
        step(&mut learner, &far[k - 1], &far[k]);
    }
    assert_eq!(kernels(&learner), Some(5), "never beyond `grow`");
    // sigma_scale narrows the visited kernels: the same warm-up, half the σ.
    let sigma = |spec: &str| {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let mut l = Learner::Nac(Box::new(NacAgent::new(preset(spec).unwrap(), 6, &mut rng)));
        for w in near.windows(2).take(10) {
            step(&mut l, &as32(&w[0]), &as32(&w[1]));
        }
        match &l {
            Learner::Nac(a) => a.policy.as_ref().unwrap().basis.sigma,
            _ => unreachable!(),
        }
    };
    let (wide, narrow) = (
        sigma("robust:warmup=10,d=3"),
        sigma("robust:warmup=10,d=3,sigma_scale=0.5"),
    );
    assert!(
        (narrow - 0.5 * wide).abs() < 1e-12,
        "{narrow} is half of {wide}"
    );
    if let Learner::Nac(a) = &learner {
        let c = a.critic.as_ref().unwrap();
        assert_eq!(c.value_len, 6);
        assert_eq!(c.advantage_len, ACTIONS * 6);
        assert!(c.a.iter().chain(&c.b).all(|v| v.is_finite()));
    }
}

#[test]
fn normalised_kernels_sum_to_one_keep_the_raw_ratios_and_survive_far_from_every_centre() {
    let centres = states(6, 3);
    let narrow = 0.01;
    let raw = RbfBasis {
        sigma: narrow,
        ..RbfBasis::from_visited(&centres, 6)
    };
    let normalised = RbfBasis {
        normalised: true,
        ..raw.clone()
    };
    assert_eq!(normalised.len(), raw.len(), "the same features, rescaled");
    for x in states(20, 4) {
        let (f, g) = (normalised.features(&x), raw.features(&x));
        assert_eq!(f[0], 1.0, "the bias stays");
        let kernels: Vec<f64> = f.iter().skip(1).copied().collect();
        let sum: f64 = kernels.iter().sum();
        assert!((sum - 1.0).abs() < 1e-12, "the kernels sum to {sum}");
        assert!(kernels.iter().all(|k| k.is_finite() && *k >= 0.0));
        // The ratios of the raw kernels, where those have not underflowed.
        let (i, j) = (1, 2);
        if g[i] > 1e-200 && g[j] > 1e-200 {
            assert!((f[i] / f[j] - g[i] / g[j]).abs() <= 1e-9 * (g[i] / g[j]).abs().max(1.0));
        }
    }
    // Far from every centre the raw kernels vanish; the normalised ones still pick the nearest.
    let far = vec![50.0; centres[0].len()];
    assert!(raw.features(&far).iter().skip(1).all(|g| *g == 0.0));
    let f = normalised.features(&far);
    let nearest = (0..centres.len())
        .min_by(|&a, &b| {
            aibo_nav::rl::squared_distance(&far, &centres[a])
                .total_cmp(&aibo_nav::rl::squared_distance(&far, &centres[b]))
        })
        .unwrap();
    let strongest = (1..f.len()).max_by(|&a, &b| f[a].total_cmp(&f[b])).unwrap();
    assert_eq!(
        raw.centres[strongest - 1],
        centres[nearest],
        "the nearest centre's kernel is the strongest"
    );
}

#[test]
fn sensors_enter_the_features_as_they_are_between_the_bias_and_the_kernels() {
    use aibo_nav::rl::{NacAgent, preset};
    let centres = states(4, 5);
    let kernels = RbfBasis::from_visited(&centres, 4);
    let with = RbfBasis {
        sensors: 3,
        ..kernels.clone()
    };
    assert_eq!(with.len(), kernels.len() + 3);
    for x in states(10, 6) {
        let (f, g) = (with.features(&x), kernels.features(&x));
        assert_eq!(f[0], 1.0, "the bias first");
        // The state's last three components, in order, then the same kernels.
        assert_eq!(&f.as_slice()[1..4], &x[x.len() - 3..]);
        assert_eq!(&f.as_slice()[4..], &g.as_slice()[1..]);
    }
    // A state shorter than the sensors pads in front with zeros.
    let short = RbfBasis {
        centres: Vec::new(),
        ..with.clone()
    };
    assert_eq!(
        short.features(&[0.25, 0.5]).as_slice(),
        &[1.0, 0.0, 0.25, 0.5]
    );
    // The preset's option reaches the policy; refused with the linear basis, which has them.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let agent = NacAgent::new(
        preset("robust:basis=random,sensors=3,memory=0").unwrap(),
        6,
        &mut rng,
    );
    let policy = agent.policy.as_ref().unwrap();
    assert_eq!(policy.basis.sensors, 3);
    assert_eq!(policy.basis.len(), 1 + 3 + policy.basis.centres.len());
    assert_eq!(agent.critic.as_ref().unwrap().value_len, policy.basis.len());
    assert!(preset("robust:basis=linear,sensors=3").is_none());
    assert!(preset("robust:sensors=1.5").is_none());
    assert_eq!(preset("robust").unwrap().sensors, 0, "off by default");
}

#[test]
fn the_theta_cap_rescales_a_step_that_goes_beyond_it_onto_the_bound_in_the_same_direction() {
    use aibo_nav::rl::{NacAgent, preset};
    let basis = RbfBasis::from_visited(&states(3, 7), 3);
    let mut policy = SoftmaxPolicy::new(basis);
    policy.theta_cap = 2.0;
    let n = policy.parameter_len();
    let small = DVector::from_fn(n, |i, _| if i == 1 { 0.5 } else { 0.0 });
    policy.add(&small);
    assert_eq!(policy.theta[1], 0.5, "within the bound: the plain step");
    let big = DVector::from_fn(n, |i, _| (i as f64 - 3.0) * 0.7);
    let mut unbounded = policy.clone();
    unbounded.theta_cap = 0.0;
    unbounded.add(&big);
    policy.add(&big);
    let norm = |t: &[f64]| t.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!((norm(&policy.theta) - 2.0).abs() < 1e-12, "onto the bound");
    let ratio = norm(&unbounded.theta) / 2.0;
    for (c, u) in policy.theta.iter().zip(&unbounded.theta) {
        assert!((c * ratio - u).abs() < 1e-9, "the same direction");
    }
    // So the softmax stays away from 0 and 1 in every state of bounded features.
    for x in states(20, 8) {
        let p = policy.probabilities(&policy.basis.features(&x));
        assert!(p.iter().all(|q| *q > 1e-3), "{p:?}");
    }
    // The preset's option reaches the policy; a negative bound is refused.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let agent = NacAgent::new(preset("robust:basis=random,cap=3").unwrap(), 6, &mut rng);
    assert_eq!(agent.policy.as_ref().unwrap().theta_cap, 3.0);
    assert!(preset("robust:cap=-1").is_none());
    assert_eq!(preset("robust").unwrap().theta_cap, 0.0, "off by default");
}

#[test]
fn each_axis_has_its_largest_component_positive_and_the_cut_of_flat_directions_is_scale_free() {
    // The sign convention: whatever sign the eigensolver returns, each axis's component of
    // largest magnitude is positive (so a refit gives the same features, not their negatives).
    for seed in 1..6 {
        for axis in Projection::fit(&states(200, seed), 4).axes {
            let top = axis
                .iter()
                .copied()
                .max_by(|a, b| a.abs().total_cmp(&b.abs()));
            assert!(top.unwrap() > 0.0, "seed {seed}: {axis:?}");
        }
    }
    // A tie between two components goes to the first: states along (1, −1) give the axis
    // (+, −), not (−, +).
    let line: Vec<Vec<f64>> = (-2..=2).map(|t| vec![t as f64, -t as f64]).collect();
    let p = Projection::fit(&line, 2);
    assert_eq!(p.len(), 1, "one direction carries all the variance");
    assert!(p.axes[0][0] > 0.0 && p.axes[0][1] < 0.0, "{:?}", p.axes);
    // The cut of flat directions is relative to the largest variance: states a thousandth
    // the size keep the same components (as many, the same directions up to the scale).
    let s = states(200, 3);
    let tiny: Vec<Vec<f64>> = s
        .iter()
        .map(|x| x.iter().map(|v| v * 1e-3).collect())
        .collect();
    let (big, small) = (Projection::fit(&s, 6), Projection::fit(&tiny, 6));
    assert_eq!(big.len(), small.len());
    assert_eq!(big.len(), 6, "the noise spans every direction");
    for (a, b) in big.axes.iter().zip(&small.axes) {
        for (x, y) in a.iter().zip(b) {
            assert!(
                (x * 1e3 - y).abs() < 1e-6 * y.abs().max(1.0),
                "{a:?} against {b:?}"
            );
        }
    }
}

#[test]
fn the_thesis_centres_are_unit_vectors_of_the_positive_orthant() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let basis = RbfBasis::random(9, 53, 1.06, &mut rng);
    assert_eq!((basis.centres.len(), basis.sigma), (9, 1.06));
    for c in &basis.centres {
        assert_eq!(c.len(), 53);
        let norm = c.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() < 1e-12, "unit length: {norm}");
        assert!(c.iter().all(|v| *v >= 0.0), "drawn in [0, 1]^dim: {c:?}");
    }
    // Different draws: not one centre repeated.
    assert_ne!(basis.centres[0], basis.centres[1]);
}

#[test]
fn farthest_point_centres_break_ties_to_the_earliest_state_and_sigma_is_the_median_pair() {
    // From (0, 0), (1, 0), (0, 1) and (−1, 0) are equally far: the earliest, (1, 0), is chosen.
    let square = vec![
        vec![0.0, 0.0],
        vec![1.0, 0.0],
        vec![0.0, 1.0],
        vec![-1.0, 0.0],
    ];
    let b = RbfBasis::from_visited(&square, 2);
    assert_eq!(b.centres, vec![vec![0.0, 0.0], vec![1.0, 0.0]]);
    // Points 0, 1, 3, 7 on a line: chosen 0, 7, 3, 1; the six distinct pairs' squared
    // distances are 1, 4, 9, 16, 36, 49, and σ is the median, the fourth, 16 (no pair of a
    // centre with itself counted).
    let line: Vec<Vec<f64>> = [0.0, 1.0, 3.0, 7.0].iter().map(|x| vec![*x]).collect();
    let b = RbfBasis::from_visited(&line, 4);
    assert_eq!(b.centres, vec![vec![0.0], vec![7.0], vec![3.0], vec![1.0]]);
    assert_eq!(b.sigma, 16.0);
    // Three of them: pairs 9, 16, 49 (0, 7, 3), median 16.
    assert_eq!(RbfBasis::from_visited(&line, 3).sigma, 16.0);
}

#[test]
fn a_projection_is_empty_only_without_components() {
    assert!(!Projection::fit(&states(50, 6), 2).is_empty());
    let same = vec![vec![1.0, 2.0]; 5];
    let flat = Projection::fit(&same, 2);
    assert!(flat.is_empty(), "{flat:?}");
    assert_eq!(flat.len(), 0);
    assert!(Projection::fit(&[], 2).is_empty());
}

#[test]
fn normalised_kernels_are_the_raw_kernels_divided_by_their_sum() {
    // At the visited σ no raw kernel underflows, so the normalised features are checked
    // against their definition, G_i(x) / Σ_j G_j(x), one by one.
    let raw = RbfBasis::from_visited(&states(6, 3), 6);
    let normalised = RbfBasis {
        normalised: true,
        ..raw.clone()
    };
    for x in states(10, 12) {
        let g: Vec<f64> = raw.kernels(&x).collect();
        let sum: f64 = g.iter().sum();
        assert!(g.iter().all(|v| *v > 1e-100), "no underflow: {g:?}");
        let f = normalised.features(&x);
        for (i, gi) in g.iter().enumerate() {
            let want = gi / sum;
            assert!(
                (f[1 + i] - want).abs() < 1e-12 * want.max(1e-3),
                "{i}: {} against {want}",
                f[1 + i]
            );
        }
    }
}

#[test]
fn the_exploration_floor_mixes_the_softmax_with_the_uniform_choice() {
    let basis = RbfBasis::from_visited(&states(4, 5), 4);
    let mut plain = SoftmaxPolicy::new(basis);
    let n = plain.parameter_len();
    plain.add(&DVector::from_fn(n, |i, _| (i as f64 * 0.37).sin() * 3.0));
    let floored = plain.clone().with_floor(0.2);
    for x in states(10, 13) {
        let f = plain.basis.features(&x);
        let (p, q) = (plain.probabilities(&f), floored.probabilities(&f));
        for u in 0..ACTIONS {
            let want = 0.8 * p[u] + 0.05;
            assert!(
                (q[u] - want).abs() < 1e-12,
                "action {u}: {} against {want}",
                q[u]
            );
            assert!((floored.log_probability(&f, u) - want.ln()).abs() < 1e-12);
        }
        assert!((q.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        // Without a floor, the softmax itself: its largest share may go beyond 0.85.
        let e: Vec<f64> = (0..ACTIONS)
            .map(|u| plain.preferences(&f)[u].exp())
            .collect();
        let total: f64 = e.iter().sum();
        for u in 0..ACTIONS {
            assert!((p[u] - e[u] / total).abs() < 1e-12);
        }
    }
}

#[test]
fn log_pi_and_the_score_stay_finite_at_extreme_scores() {
    // (The score against finite differences, with and without the floor: `rl::policy`'s unit
    // tests.)
    // Scores 2,000 apart, no floor: π of the others underflows to 0 in a plain exponential;
    // their log-probability (≈ −2,000) and score stay finite.
    let mut plain = SoftmaxPolicy::new(RbfBasis::from_visited(&states(4, 5), 4));
    let m = plain.basis.len();
    plain.add(&DVector::from_fn(plain.parameter_len(), |i, _| {
        if i == 0 { 2000.0 } else { 0.0 }
    }));
    let f = plain.basis.features(&states(1, 14)[0]);
    assert_eq!(f[0], 1.0);
    for u in 1..ACTIONS {
        let lp = plain.log_probability(&f, u);
        assert!(
            lp.is_finite() && (lp + 2000.0).abs() < 1e-6,
            "log π({u}) = {lp}"
        );
        let psi = plain.score(&f, u);
        assert!(psi.iter().all(|v| v.is_finite()), "ψ({u}) = {psi}");
        // Block u of ψ is (1 − σ_u) f ≈ f: the score of an action never taken.
        assert!((psi[u * m] - 1.0).abs() < 1e-9);
    }
}

#[test]
fn sampling_maps_the_unit_interval_onto_the_cumulative_shares_and_greedy_takes_the_top_score() {
    let mut policy = SoftmaxPolicy::new(RbfBasis::from_visited(&states(4, 5), 4));
    let f = policy.basis.features(&states(1, 15)[0]);
    // θ = 0: a quarter each, [0, ¼) → 0, [¼, ½) → 1, …; a boundary belongs to the next action.
    for (uniform, want) in [
        (0.0, 0),
        (0.2499, 0),
        (0.25, 1),
        (0.5, 2),
        (0.75, 3),
        (0.9999, 3),
    ] {
        assert_eq!(policy.sample_with(&f, uniform), want, "u = {uniform}");
    }
    // A draw at 1 (or beyond the shares' rounded sum) is the last action, not out of range.
    assert_eq!(policy.sample_with(&f, 1.0), ACTIONS - 1);
    // Greedy: ties to the lowest number at θ = 0; otherwise the action of the top score.
    assert_eq!(policy.greedy(&f), 0);
    let n = policy.basis.len();
    for top in 0..ACTIONS {
        let mut p = policy.clone();
        p.add(&DVector::from_fn(ACTIONS * n, |i, _| {
            if i == top * n { 1.0 } else { 0.0 }
        }));
        assert_eq!(p.greedy(&f), top);
    }
    policy.add(&DVector::from_fn(ACTIONS * n, |i, _| {
        if i == 2 * n || i == 3 * n { 1.0 } else { 0.0 }
    }));
    assert_eq!(policy.greedy(&f), 2, "a tie between 2 and 3 goes to 2");
}

#[test]
fn the_per_state_fisher_matrix_is_the_expected_outer_product_of_the_score() {
    // F(x) = Σ_u π(u|x) ψ(x, u) ψ(x, u)ᵀ, the definition the closed form must equal.
    let mut policy = SoftmaxPolicy::new(RbfBasis::from_visited(&states(4, 5), 4));
    let n = policy.parameter_len();
    policy.add(&DVector::from_fn(n, |i, _| (i as f64 * 0.83).sin() * 1.5));
    for x in states(3, 16) {
        let f = policy.basis.features(&x);
        let pi = policy.probabilities(&f);
        let mut want = nalgebra::DMatrix::zeros(n, n);
        for (u, p) in pi.iter().enumerate() {
            let psi = policy.score(&f, u);
            want += &psi * psi.transpose() * *p;
        }
        let got = aibo_nav::rl::fisher(&policy, &f);
        assert!((&got - &want).norm() < 1e-12, "{}", (&got - &want).norm());
    }
}
