//! The memory features (`src/rl/memory.rs`): where they sit in NAC's features, that a
//! memoryless learner ignores them, and that with them NAC and SARSA(λ) learn what a
//! memoryless policy cannot: a different action in the same view after a failed one.
use aibo_nav::control::Outcome;
use aibo_nav::rl::{
    ACTIONS, AgentObs, Learner, LearnerKind, MEMORY_LEN, Memory, RbfBasis, Transition, preset,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn the_memory_features_sit_after_the_sensors_and_before_the_projection_and_kernels() {
    let basis = RbfBasis {
        centres: vec![vec![0.0, 0.0, 0.0], vec![1.0, 0.0, 0.0]],
        sigma: 1.0,
        linear: 1,
        projection: None,
        normalised: false,
        sensors: 1,
        memory: MEMORY_LEN,
    };
    assert_eq!(basis.len(), 1 + 1 + 1 + MEMORY_LEN + 2);
    let x = [0.5, 0.25, 0.75];
    let m: Vec<f64> = (0..MEMORY_LEN).map(|i| 0.1 * (i + 1) as f64).collect();
    let f = basis.features_with(&x, &m);
    assert_eq!((f[0], f[1], f[2]), (1.0, 0.5, 0.75));
    for i in 0..MEMORY_LEN {
        assert_eq!(f[3 + i], m[i], "memory feature {i}");
    }
    let k = 3 + MEMORY_LEN;
    let d0: f64 = x.iter().map(|v| v * v).sum();
    assert!((f[k] - (-d0).exp()).abs() < 1e-12);
    // Without memory (an episode's first step, or `features`): zeros in its slots, the rest
    // unchanged.
    let plain = basis.features(&x);
    for i in 0..basis.len() {
        let expected = if (3..k).contains(&i) { 0.0 } else { f[i] };
        assert_eq!(plain[i], expected, "feature {i}");
    }
    // A shorter memory pads with zeros; a longer one is cut.
    let short = basis.features_with(&x, &m[..2]);
    assert_eq!((short[3], short[4], short[5]), (m[0], m[1], 0.0));
    let long: Vec<f64> = m.iter().chain(&[9.0]).copied().collect();
    assert_eq!(basis.features_with(&x, &long), f);
}

fn obs<'a>(state: &'a [f32], memory: &'a [f32]) -> AgentObs<'a> {
    AgentObs {
        state,
        memory,
        truth: None,
    }
}

/// Trains `learner` on a problem whose state never changes: FORWARD pays 1 unless the last
/// action was FORWARD, and then LEFT pays 1 (a vetoed FORWARD, the way out a turn). A
/// memoryless policy earns at most about half of each step's 1; with the memory, all of it.
fn train_on_the_blocked_forward(learner: &mut Learner, steps: usize, seed: u64) {
    let state = [0.6f32, 0.8];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut t = 0;
    while t < steps {
        let mut memory = Memory::new();
        for k in 0..10 {
            let before = memory;
            let a = learner.act(obs(&state, before.features()), rng.random(), rng.random());
            let after_forward = before.features()[0] == 1.0;
            let reward = match (after_forward, a) {
                (false, 0) | (true, 2) => 1.0,
                _ => 0.0,
            };
            let outcome = if a == 0 && after_forward {
                Outcome::Vetoed
            } else {
                Outcome::Completed
            };
            memory.after(a, Some(outcome), &state, &state);
            learner.learn(
                Transition {
                    obs: obs(&state, before.features()),
                    action: a,
                    reward,
                    next: obs(&state, memory.features()),
                    terminated: false,
                    truncated: k == 9,
                },
                rng.random(),
                rng.random(),
            );
            t += 1;
        }
    }
}

/// The greedy action in the blocked-forward problem at an episode's start and after FORWARD.
fn greedy_at_start_and_after_forward(learner: &Learner) -> (usize, usize) {
    let state = [0.6f32, 0.8];
    let start = Memory::new();
    let mut blocked = Memory::new();
    blocked.after(0, Some(Outcome::Completed), &state, &state);
    (
        learner.greedy(obs(&state, start.features())),
        learner.greedy(obs(&state, blocked.features())),
    )
}

fn build(name: &str) -> Learner {
    LearnerKind::parse(name)
        .unwrap_or_else(|| panic!("{name} parses"))
        .build(2, 7)
}

#[test]
fn with_memory_nac_and_sarsa_turn_where_forward_just_failed_in_the_same_view() {
    // NAC with the KL step damped: undamped, the step saturates the softmax on one action in
    // both contexts in 5 of 8 seeds here (README, "The learning").
    for name in [
        "sarsa_lambda:memory=1",
        "robust:basis=linear,memory=1,damping=0.01",
    ] {
        let mut learner = build(name);
        train_on_the_blocked_forward(&mut learner, 4000, 11);
        assert_eq!(
            greedy_at_start_and_after_forward(&learner),
            (0, 2),
            "{name}: FORWARD first, LEFT after FORWARD"
        );
    }
}

#[test]
fn a_memoryless_learner_ignores_the_memory_and_one_with_memory_reads_it() {
    let state = [0.6f32, 0.8];
    let mut blocked = Memory::new();
    blocked.after(0, Some(Outcome::Vetoed), &state, &state);
    let fresh = Memory::new();
    for (name, reads) in [
        ("sarsa_lambda", false),
        ("robust:basis=linear,memory=0", false),
        ("sarsa_lambda:memory=1", true),
        ("robust:basis=linear,memory=1,damping=0.01", true),
    ] {
        let mut learner = build(name);
        train_on_the_blocked_forward(&mut learner, 2000, 5);
        let q = |m: &Memory| {
            (
                learner.greedy(obs(&state, m.features())),
                learner.probabilities(&state, m.features()),
            )
        };
        let (a, b) = (q(&fresh), q(&blocked));
        if reads {
            assert_ne!(a, b, "{name} reads the memory");
        } else {
            assert_eq!(a, b, "{name} does not read the memory");
            // The same draws give the same action whatever the memory.
            for k in 0..20 {
                let u = (k as f64 + 0.5) / 20.0;
                let (mut l1, mut l2) = (learner.clone(), learner.clone());
                assert_eq!(
                    l1.act(obs(&state, fresh.features()), u, 0.3),
                    l2.act(obs(&state, blocked.features()), u, 0.3),
                    "{name}"
                );
            }
        }
    }
    // The memory option is part of the configuration: on in `robust`, off in the thesis's.
    for name in ["1", "2", "3", "robust:memory=0"] {
        assert!(!preset(name).unwrap().memory, "{name}");
    }
    assert!(preset("robust").unwrap().memory);
    assert_eq!(preset("robust:memory=1"), preset("robust"));
    assert!(preset("robust:memory=2").is_none());
    assert_eq!(
        LearnerKind::parse("sarsa_lambda:memory=1").map(|k| k.name()),
        Some("sarsa_lambda:memory=1".to_string())
    );
    assert_eq!(
        LearnerKind::parse("sarsa_lambda:memory=0"),
        Some(LearnerKind::SarsaLambda)
    );
    assert_eq!(LearnerKind::parse("sarsa_lambda:memory=2"), None);
    match build("sarsa_lambda:memory=1") {
        Learner::SarsaLambda(s) => {
            assert!(s.memory);
            assert_eq!(s.weights.len(), ACTIONS * (2 + MEMORY_LEN + 1));
        }
        other => panic!("{other:?}"),
    }
}
