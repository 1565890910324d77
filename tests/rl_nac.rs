//! NAC is exact where it should be (nac.md §5.4 item 5: on a deterministic tabular MDP the
//! critic recovers V^π and the advantages) and learns the mini T-maze of nac.md §5.5 quickly.

use aibo_nav::rl::{Nac, NacParams, RbfBasis, SoftmaxPolicy, StepRule};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A softmax policy over one-hot features of `states` states.
fn tabular_policy(states: usize) -> SoftmaxPolicy {
    SoftmaxPolicy::new(RbfBasis {
        centres: vec![vec![0.0]; states - 1],
        sigma: 1.0,
        linear: 0,
        projection: None,
        normalised: false,
        sensors: 0,
        memory: 0,
    })
}

fn one_hot(states: usize, s: usize) -> DVector<f64> {
    let mut f = DVector::zeros(states);
    f[s] = 1.0;
    f
}

/// The chain 0 → 1 → 2 → terminal: FORWARD +1, BACKWARD −1 (clamped), LEFT/RIGHT stay; −0.1 a
/// step, +1 on leaving state 2 forward.
fn chain_step(s: usize, u: usize) -> (Option<usize>, f64) {
    match u {
        0 if s == 2 => (None, 1.0),
        0 => (Some(s + 1), -0.1),
        1 => (Some(s.saturating_sub(1)), -0.1),
        _ => (Some(s), -0.1),
    }
}

#[test]
fn critic_recovers_the_value_function_and_the_advantages_on_a_deterministic_mdp() {
    const S: usize = 3;
    let gamma = 0.9;
    for lambda in [0.0, 0.5, 1.0] {
        let mut policy = tabular_policy(S);
        // A fixed, non-uniform policy: preferences per (action, state).
        for (i, t) in policy.theta.iter_mut().enumerate() {
            *t = [
                0.8, -0.3, 0.1, 0.4, 1.2, 0.0, -0.5, 0.3, 0.9, 0.2, -0.1, 0.6,
            ][i % 12];
        }
        let mut params = NacParams::thesis(lambda, gamma, 0.1);
        params.ridge = 1e-12;
        params.min_samples_factor = f64::INFINITY;
        let mut nac = Nac::new(params, S, 4 * S);
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for episode in 0..200 {
            let mut s = episode % S;
            for _ in 0..200 {
                let f = one_hot(S, s);
                let u = policy.sample_with(&f, rng.random());
                let (next, r) = chain_step(s, u);
                let psi = policy.score(&f, u);
                let next_f = next.map(|n| one_hot(S, n));
                nac.observe(&f, &psi, r, next_f.as_ref());
                match next {
                    Some(n) => s = n,
                    None => break,
                }
            }
            nac.end_episode();
        }
        let (v, w) = nac.solve().expect("a solution");
        // V^π from (I − γ P_π) V = r_π.
        let mut m = DMatrix::<f64>::identity(S, S);
        let mut r = DVector::<f64>::zeros(S);
        for s in 0..S {
            let pi = policy.probabilities(&one_hot(S, s));
            for (u, pu) in pi.iter().enumerate() {
                let (next, ru) = chain_step(s, u);
                r[s] += pu * ru;
                if let Some(n) = next {
                    m[(s, n)] -= gamma * pu;
                }
            }
        }
        let v_true = m.lu().solve(&r).unwrap();
        assert!(
            (&v - &v_true).amax() < 1e-6,
            "λ {lambda}: v {v} vs {v_true}"
        );
        for s in 0..S {
            let f = one_hot(S, s);
            for u in 0..4 {
                let (next, ru) = chain_step(s, u);
                let q = ru + gamma * next.map_or(0.0, |n| v_true[n]);
                let adv = q - v_true[s];
                let fw = policy.score(&f, u).dot(&w);
                assert!(
                    (fw - adv).abs() < 1e-6,
                    "λ {lambda} s {s} u {u}: {fw} vs {adv}"
                );
            }
        }
    }
}

/// The mini T-maze of nac.md §5.5: stem cells 0..3, the junction cell 3; FORWARD +1 (no-op at
/// the junction), BACKWARD −1, LEFT at the junction → goal (+1), RIGHT → wrong arm (−1), both
/// no-ops elsewhere; −0.02 a step.
fn tmaze_step(s: usize, u: usize) -> (Option<usize>, f64) {
    const J: usize = 3;
    match (u, s == J) {
        (2, true) => (None, 1.0),
        (3, true) => (None, -1.0),
        (0, _) => (Some((s + 1).min(J)), -0.02),
        (1, _) => (Some(s.saturating_sub(1)), -0.02),
        _ => (Some(s), -0.02),
    }
}

#[test]
fn nac_learns_the_mini_t_maze_and_beats_a_random_policy() {
    const S: usize = 4;
    let mut policy = tabular_policy(S);
    let params = NacParams {
        lambda: 0.2,
        gamma: 0.95,
        alpha: 0.5,
        epsilon_rad: 1f64.to_radians(),
        beta: 0.0,
        ridge: 1e-6,
        min_samples_factor: 5.0,
        max_samples_factor: 100.0,
        step: StepRule::Normalised,
        kl_damping: 0.0,
    };
    let mut nac = Nac::new(params, S, 4 * S);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let run_episode = |policy: &SoftmaxPolicy, rng: &mut ChaCha8Rng| -> f64 {
        let (mut s, mut ret) = (0, 0.0);
        for _ in 0..100 {
            let u = policy.sample_with(&one_hot(S, s), rng.random());
            let (next, r) = tmaze_step(s, u);
            ret += r;
            match next {
                Some(n) => s = n,
                None => break,
            }
        }
        ret
    };
    let random = tabular_policy(S);
    let random_return: f64 = (0..200)
        .map(|_| run_episode(&random, &mut rng))
        .sum::<f64>()
        / 200.0;
    let mut learned = false;
    for _episode in 0..5000 {
        let mut s = 0;
        for _ in 0..100 {
            let f = one_hot(S, s);
            let u = policy.sample_with(&f, rng.random());
            let (next, r) = tmaze_step(s, u);
            let next_f = next.map(|n| one_hot(S, n));
            nac.observe(&f, &policy.score(&f, u), r, next_f.as_ref());
            if let Some((step, _)) = nac.actor_step() {
                policy.add(&step);
            }
            match next {
                Some(n) => s = n,
                None => break,
            }
        }
        nac.end_episode();
        let left = policy.probabilities(&one_hot(S, 3))[2];
        let forward = (0..3).all(|s| policy.probabilities(&one_hot(S, s))[0] > 0.9);
        if left > 0.95 && forward {
            learned = true;
            break;
        }
    }
    assert!(
        learned,
        "not learned after 5000 episodes ({} updates)",
        nac.updates
    );
    let learned_return: f64 = (0..200)
        .map(|_| run_episode(&policy, &mut rng))
        .sum::<f64>()
        / 200.0;
    assert!(
        learned_return > random_return + 0.5,
        "{learned_return} vs random {random_return}"
    );
}

#[test]
fn the_fisher_quadratic_is_the_mean_of_psi_w_squared_and_none_without_its_statistics() {
    let kl = NacParams {
        step: StepRule::Kl,
        ..NacParams::thesis(0.2, 0.95, 0.05)
    };
    let mut critic = Nac::new(kl, 2, 3);
    let w = DVector::from_vec(vec![1.0, -2.0, 0.5]);
    assert_eq!(critic.fisher_quadratic(&w), None, "no samples yet");
    let phi = DVector::from_vec(vec![1.0, 0.3]);
    let (p1, p2) = (
        DVector::from_vec(vec![0.5, 0.25, -1.0]),
        DVector::from_vec(vec![-0.2, 1.0, 0.4]),
    );
    critic.observe(&phi, &p1, 0.1, Some(&phi));
    critic.observe(&phi, &p2, -0.1, None);
    let expected = (p1.dot(&w).powi(2) + p2.dot(&w).powi(2)) / 2.0;
    let q = critic.fisher_quadratic(&w).expect("two samples");
    assert!((q - expected).abs() < 1e-12, "{q} against {expected}");
    // A w of another length than ψ's, and a critic without the KL statistics: none.
    assert_eq!(critic.fisher_quadratic(&DVector::zeros(2)), None);
    let plain = Nac::new(NacParams::thesis(0.2, 0.95, 0.05), 2, 3);
    assert_eq!(plain.fisher_quadratic(&w), None);
}

#[test]
fn the_projection_removes_each_features_mean_over_the_action_blocks_and_only_that() {
    let params = NacParams::thesis(0.2, 0.95, 0.1);
    let w = DVector::from_vec(vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 9.0]);
    // Four blocks of two features: feature 0's mean is 4, feature 1's 5.25.
    let four = Nac::new(params, 1, 8).with_action_blocks(4);
    let p = four.project(w.clone());
    let expected = [-3.0, -3.25, -1.0, -1.25, 1.0, 0.75, 3.0, 3.75];
    for (got, want) in p.iter().zip(expected) {
        assert!((got - want).abs() < 1e-12, "{p:?}");
    }
    // Projecting twice changes nothing more.
    assert_eq!(four.project(p.clone()), p);
    // One block, no blocks, or a w whose length is not a multiple of the blocks: unchanged.
    assert_eq!(
        Nac::new(params, 1, 8)
            .with_action_blocks(1)
            .project(w.clone()),
        w
    );
    assert_eq!(Nac::new(params, 1, 8).project(w.clone()), w);
    let seven = DVector::from_vec(vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);
    assert_eq!(four.project(seven.clone()), seven);
}

#[test]
fn the_sample_bounds_are_their_factors_times_the_critics_dimension_rounded_up() {
    let params = NacParams {
        min_samples_factor: 0.5,
        max_samples_factor: 1.5,
        ..NacParams::thesis(0.2, 0.95, 0.1)
    };
    // n = 5 + 8 = 13: at least ⌈6.5⌉ = 7 samples before a solve, an update forced at ⌈19.5⌉ = 20.
    let critic = Nac::new(params, 5, 8);
    assert_eq!(critic.dim(), 13);
    assert_eq!(critic.min_samples(), 7);
    assert_eq!(critic.max_samples(), 20);
    let thesis = Nac::new(NacParams::thesis(0.2, 0.99, 0.1), 21, 84);
    assert_eq!(
        (thesis.min_samples(), thesis.max_samples()),
        (105, 525),
        "the thesis presets: one and five times n"
    );
}

#[test]
fn the_solve_adds_the_ridge_scaled_by_the_mean_absolute_diagonal() {
    let params = NacParams {
        ridge: 0.5,
        ..NacParams::thesis(0.2, 0.95, 0.1)
    };
    // A = diag(2, −4): s = mean |diag A| = 3, ridge 1.5, so (A + 1.5 I) x = b is
    // diag(3.5, −2.5) x = (7, 5): v = 2, w = −2.
    let mut critic = Nac::new(params, 1, 1);
    critic.a = vec![2.0, 0.0, 0.0, -4.0];
    critic.b = vec![7.0, 5.0];
    let (v, w) = critic.solve().expect("regular");
    assert!((v[0] - 2.0).abs() < 1e-12, "v = {v}");
    assert!((w[0] + 2.0).abs() < 1e-12, "w = {w}");
}

#[test]
fn the_total_sample_count_counts_every_observation_across_updates() {
    let params = NacParams {
        min_samples_factor: 0.5,
        max_samples_factor: 1.0,
        ..NacParams::thesis(0.2, 0.95, 0.1)
    };
    let mut critic = Nac::new(params, 1, 2);
    let (phi, psi) = (
        DVector::from_vec(vec![1.0]),
        DVector::from_vec(vec![0.5, -0.5]),
    );
    for i in 0..7u64 {
        critic.observe(&phi, &psi, 0.1 * i as f64, Some(&phi));
        assert_eq!(critic.total_samples, i + 1);
        critic.actor_step();
    }
    // An update at max_samples = 3 forgot the statistics' samples (β = 0), not the total.
    assert!(critic.updates >= 1, "{} updates", critic.updates);
    assert!(critic.samples < 7);
    assert_eq!(critic.total_samples, 7);
}

/// Feeds `critic` one-feature value samples of random reward and the ψ that `psi` draws until
/// the actor moves: the critic just before that sample's `actor_step`, the critic after, and
/// the step.
fn first_update(
    mut critic: Nac,
    seed: u64,
    psi: impl Fn(&mut ChaCha8Rng) -> DVector<f64>,
) -> (Nac, Nac, DVector<f64>) {
    let phi = DVector::from_vec(vec![1.0]);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for _ in 0..20 {
        let p = psi(&mut rng);
        critic.observe(&phi, &p, rng.random_range(-1.0..1.0), Some(&phi));
        let before = critic.clone();
        if let Some((step, _)) = critic.actor_step() {
            return (before, critic, step);
        }
    }
    panic!(
        "no update in 20 samples (forced at {})",
        critic.max_samples()
    );
}

/// A KL-step critic that updates after half and at most once its dimension of samples.
fn kl_params(alpha: f64) -> NacParams {
    NacParams {
        step: StepRule::Kl,
        min_samples_factor: 0.5,
        max_samples_factor: 1.0,
        ..NacParams::thesis(0.2, 0.95, alpha)
    }
}

#[test]
fn an_update_forgets_every_statistic_by_beta_the_fisher_estimate_included() {
    let params = NacParams {
        beta: 0.5,
        ..kl_params(0.1)
    };
    let (before, critic, _) = first_update(Nac::new(params, 1, 2), 5, |rng| {
        DVector::from_vec(vec![
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ])
    });
    let halved = |v: &[f64]| v.iter().map(|x| x * 0.5).collect::<Vec<_>>();
    assert_eq!(critic.fisher, halved(&before.fisher));
    assert_eq!(critic.fisher_weight, before.fisher_weight * 0.5);
    assert_eq!(critic.a, halved(&before.a));
    assert_eq!(critic.b, halved(&before.b));
    assert_eq!(critic.z, halved(&before.z));
    assert_eq!((critic.samples, critic.w_prev.clone()), (0, None));
    assert_eq!(critic.updates, before.updates + 1);
}

#[test]
fn the_damped_kl_step_is_the_kl_step_in_the_metric_f_plus_delta_i_and_bounded_by_it() {
    for delta in [0.0, 0.5, 10.0] {
        let params = NacParams {
            kl_damping: delta,
            ..kl_params(0.05)
        };
        // ψ small along its last component: the policy is flat there, F̂ nearly singular.
        let (before, _, step) = first_update(Nac::new(params, 1, 3), 11, |rng| {
            DVector::from_vec(vec![
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1e-3..1e-3),
            ])
        });
        let w = before.project(before.solve().unwrap().1);
        let q = before.fisher_quadratic(&w).unwrap() + delta * w.norm_squared();
        let expected = &w * (2.0 * 0.05 / q).sqrt();
        assert!(
            (&step - &expected).norm() < 1e-9 * expected.norm(),
            "δ = {delta}"
        );
        if delta > 0.0 {
            assert!(
                step.norm() <= (2.0 * 0.05 / delta).sqrt() + 1e-12,
                "δ = {delta}"
            );
        }
    }
    use aibo_nav::rl::preset;
    assert_eq!(preset("robust:damping=0.1").unwrap().nac.kl_damping, 0.1);
    assert_eq!(
        preset("robust").unwrap().nac.kl_damping,
        0.0,
        "off by default"
    );
    assert!(preset("robust:damping=-1").is_none());
}

/// Two-dimensional scores drawn uniformly, rewards scaled by `scale`.
fn updated_with(params: NacParams, seed: u64, scale: f64) -> (Nac, Nac, DVector<f64>) {
    let phi = DVector::from_vec(vec![1.0]);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut critic = Nac::new(params, 1, 2);
    for _ in 0..20 {
        let p = DVector::from_vec(vec![
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ]);
        critic.observe(&phi, &p, scale * rng.random_range(-1.0..1.0), Some(&phi));
        let before = critic.clone();
        if let Some((step, _)) = critic.actor_step() {
            return (before, critic, step);
        }
    }
    panic!("no update in 20 samples");
}

#[test]
fn the_plain_normalised_and_unit_steps_are_alpha_times_w_scaled_as_documented() {
    for (rule, scale) in [
        (StepRule::Plain, 1.0),
        (StepRule::Normalised, 100.0),
        (StepRule::Normalised, 0.001),
        (StepRule::Unit, 1.0),
        (StepRule::Unit, 0.001),
    ] {
        let params = NacParams {
            step: rule,
            ..kl_params(0.3)
        };
        let (before, _, step) = updated_with(params, 9, scale);
        let (_, w) = before.solve().expect("the critic solves");
        let w = before.project(w);
        let norm = w.norm();
        let expected = match rule {
            StepRule::Plain => &w * 0.3,
            StepRule::Normalised => &w * (0.3 / norm.max(1.0)),
            StepRule::Unit => &w * (0.3 / norm),
            StepRule::Kl => unreachable!(),
        };
        if rule == StepRule::Normalised {
            // The two scales test both sides of max(1, ‖w‖).
            assert!(
                if scale > 1.0 { norm > 1.0 } else { norm < 1.0 },
                "‖w‖ = {norm}"
            );
        }
        assert!(
            (&step - &expected).norm() <= 1e-12 * expected.norm().max(1e-300),
            "{rule:?} at reward scale {scale}: {step} against {expected}"
        );
    }
}

#[test]
fn without_a_direction_the_unit_and_kl_steps_do_not_move_the_actor() {
    // Zero rewards: w = 0. A plain step of zero is still an update; the unit and KL steps,
    // which divide by ‖w‖ or wᵀF̂w, refuse to.
    let phi = DVector::from_vec(vec![1.0]);
    for rule in [StepRule::Plain, StepRule::Unit, StepRule::Kl] {
        let params = NacParams {
            step: rule,
            ..kl_params(0.3)
        };
        let mut critic = Nac::new(params, 1, 2);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut updates = Vec::new();
        for _ in 0..12 {
            let p = DVector::from_vec(vec![
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            ]);
            critic.observe(&phi, &p, 0.0, Some(&phi));
            if let Some((step, _)) = critic.actor_step() {
                updates.push(step);
            }
        }
        if rule == StepRule::Plain {
            assert!(!updates.is_empty(), "a plain step of zero is taken");
            assert!(updates.iter().all(|s| s.iter().all(|v| *v == 0.0)));
        } else {
            assert!(updates.is_empty(), "{rule:?} moved by {updates:?}");
        }
    }
}
