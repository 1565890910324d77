//! The learners of `src/rl/agents.rs` and the configurations of `src/rl/presets.rs`: NAC as
//! its parts compose (warm-up, kernels placed on visited states, growth, the critic fed every
//! transition), the baselines' updates against their textbook formulas, the oracle's grid, and
//! every `--config` override's accepted range. Written against the mutation testing of the
//! `rl_agents` slice (TESTING.md).
use aibo_nav::rl::{
    ACTIONS, AgentObs, BasisKind, DEFAULT_NOVELTY, Learner, Nac, NacAgent, NacConfig, OracleQ,
    RbfBasis, SarsaLambda, SoftmaxPolicy, StepRule, THESIS_KERNELS, THESIS_SIGMA, Transition,
    UpdateReason, argmax, preset,
};
use aibo_nav::robot::GroundTruth;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

fn parsed(spec: &str) -> NacConfig {
    preset(spec).unwrap_or_else(|| panic!("{spec} parses"))
}

fn refused(spec: &str) {
    assert!(preset(spec).is_none(), "{spec} is refused");
}

#[test]
fn robust_is_the_configuration_the_readme_documents() {
    let c = parsed("robust");
    let n = c.nac;
    assert_eq!((n.lambda, n.gamma, n.alpha, n.beta), (0.2, 0.95, 0.05, 0.5));
    assert!((n.epsilon_rad - 5f64.to_radians()).abs() < 1e-15);
    assert_eq!(
        (n.ridge, n.min_samples_factor, n.max_samples_factor),
        (1e-4, 0.5, 1.5)
    );
    assert_eq!((n.step, n.kl_damping), (StepRule::Kl, 0.0));
    assert_eq!(
        c.basis,
        BasisKind::Visited {
            d: 12,
            warmup_actions: 40
        }
    );
    assert_eq!(
        (c.floor, c.grow, c.novelty, c.sigma_scale),
        (0.2, 0, 0.0, 1.0)
    );
    assert_eq!((c.normalised, c.sensors, c.theta_cap), (false, 0, 0.0));
    assert!(c.memory, "robust remembers its last step");
    // An empty override list is the preset itself, and a trailing comma is harmless.
    assert_eq!(parsed("robust:"), c);
    assert_eq!(parsed("robust:lambda=0.2,"), c);
    for name in ["1", "2", "3"] {
        let t = parsed(name);
        assert_eq!(
            t.basis,
            BasisKind::Random {
                d: THESIS_KERNELS,
                sigma: THESIS_SIGMA
            },
            "{name}"
        );
        assert_eq!(
            (t.floor, t.grow, t.sigma_scale, t.theta_cap),
            (0.0, 0, 1.0, 0.0)
        );
        assert_eq!((t.normalised, t.sensors, t.memory), (false, 0, false));
        assert_eq!(t.nac.step, StepRule::Plain, "{name}");
    }
}

#[test]
fn every_numeric_override_takes_its_range_and_refuses_what_lies_outside() {
    let r = |s: &str| parsed(&format!("robust:{s}"));
    let no = |s: &str| refused(&format!("robust:{s}"));
    assert_eq!(
        (r("lambda=0").nac.lambda, r("lambda=1").nac.lambda),
        (0.0, 1.0)
    );
    no("lambda=1.01");
    no("lambda=-0.1");
    assert_eq!(
        (r("gamma=0").nac.gamma, r("gamma=0.5").nac.gamma),
        (0.0, 0.5)
    );
    no("gamma=1");
    no("gamma=-0.5");
    assert_eq!(r("alpha=0.3").nac.alpha, 0.3);
    no("alpha=0");
    no("alpha=-1");
    assert!((r("epsilon_deg=2").nac.epsilon_rad - 2.0 * PI / 180.0).abs() < 1e-15);
    no("epsilon_deg=0");
    assert_eq!((r("beta=0").nac.beta, r("beta=1").nac.beta), (0.0, 1.0));
    no("beta=1.5");
    no("beta=-0.5");
    assert_eq!(
        (r("ridge=0").nac.ridge, r("ridge=0.5").nac.ridge),
        (0.0, 0.5)
    );
    no("ridge=-1");
    assert_eq!(r("min_samples=2").nac.min_samples_factor, 2.0);
    no("min_samples=0");
    assert_eq!(r("max_samples=3").nac.max_samples_factor, 3.0);
    no("max_samples=0");
    assert_eq!((r("floor=0").floor, r("floor=0.5").floor), (0.0, 0.5));
    no("floor=1");
    no("floor=-0.1");
    assert_eq!(
        (r("novelty=0.5").novelty, r("sigma_scale=0.25").sigma_scale),
        (0.5, 0.25)
    );
    no("novelty=0");
    no("novelty=1");
    no("sigma_scale=0");
    for key in ["damping", "cap"] {
        let get = |c: NacConfig| {
            if key == "cap" {
                c.theta_cap
            } else {
                c.nac.kl_damping
            }
        };
        assert_eq!(get(r(&format!("{key}=0"))), 0.0, "{key}");
        assert_eq!(get(r(&format!("{key}=0.01"))), 0.01, "{key}");
        no(&format!("{key}=-1"));
        no(&format!("{key}=inf"));
    }
    assert_eq!(
        (
            r("sensors=0").sensors,
            r("sensors=3").sensors,
            r("sensors=16").sensors
        ),
        (0, 3, 16)
    );
    no("sensors=17");
    no("sensors=1.5");
    no("sensors=-1");
    // A value that is not a number, and a key without one.
    no("lambda=x");
    no("alpha");
}

#[test]
fn growth_sets_its_novelty_unless_one_was_given_and_refuses_fractions() {
    let g = parsed("robust:grow=24");
    assert_eq!((g.grow, g.novelty), (24, DEFAULT_NOVELTY));
    let g = parsed("robust:novelty=0.2,grow=24");
    assert_eq!((g.grow, g.novelty), (24, 0.2));
    assert_eq!(parsed("robust:grow=0").grow, 0);
    refused("robust:grow=2.5");
    refused("robust:grow=-1");
    // Normalised kernels do not go with growth, but do without it.
    refused("robust:normalised=1,grow=24");
    assert!(parsed("robust:normalised=1,grow=0").normalised);
    assert!(!parsed("robust:normalised=0").normalised);
    refused("robust:normalised=2");
    // The IR readings as features, except beside the linear basis (which has them).
    refused("robust:basis=linear,sensors=3");
    assert_eq!(
        parsed("robust:basis=linear,sensors=0").basis,
        BasisKind::Linear
    );
}

#[test]
fn every_basis_and_step_and_their_sizes_parse_to_what_they_name() {
    assert_eq!(parsed("1:basis=linear").basis, BasisKind::Linear);
    assert_eq!(
        parsed("1:basis=visited").basis,
        BasisKind::Visited {
            d: 12,
            warmup_actions: 40
        }
    );
    assert_eq!(
        parsed("robust:basis=principal").basis,
        BasisKind::Principal {
            k: 8,
            warmup_actions: 40,
            bias: true
        }
    );
    assert_eq!(
        parsed("robust:basis=random").basis,
        BasisKind::Random {
            d: THESIS_KERNELS,
            sigma: THESIS_SIGMA
        }
    );
    refused("robust:basis=grid");
    for (v, s) in [
        ("plain", StepRule::Plain),
        ("normalised", StepRule::Normalised),
        ("unit", StepRule::Unit),
        ("kl", StepRule::Kl),
    ] {
        assert_eq!(parsed(&format!("1:step={v}")).nac.step, s, "{v}");
    }
    refused("robust:step=huge");
    assert_eq!(
        parsed("1:d=5").basis,
        BasisKind::Random {
            d: 5,
            sigma: THESIS_SIGMA
        }
    );
    assert_eq!(
        parsed("1:sigma=0.5").basis,
        BasisKind::Random {
            d: THESIS_KERNELS,
            sigma: 0.5
        }
    );
    assert_eq!(
        parsed("robust:d=24").basis,
        BasisKind::Visited {
            d: 24,
            warmup_actions: 40
        }
    );
    assert_eq!(
        parsed("robust:warmup=10").basis,
        BasisKind::Visited {
            d: 12,
            warmup_actions: 10
        }
    );
    assert_eq!(
        parsed("robust:basis=principal,d=6,bias=0").basis,
        BasisKind::Principal {
            k: 6,
            warmup_actions: 40,
            bias: false
        }
    );
    assert_eq!(
        parsed("robust:basis=principal,bias=0,bias=1,warmup=20").basis,
        BasisKind::Principal {
            k: 8,
            warmup_actions: 20,
            bias: true
        }
    );
    for bad in [
        "robust:sigma=1",
        "1:warmup=10",
        "robust:basis=linear,d=3",
        "robust:d=0",
        "robust:d=-1",
        "robust:bias=1",
        "robust:basis=principal,bias=2",
    ] {
        refused(bad);
    }
}

fn truth(x_m: f64, y_m: f64, yaw_rad: f64) -> Option<GroundTruth> {
    Some(GroundTruth {
        x_m,
        y_m,
        yaw_rad,
        in_contact: false,
        contact_onsets: 0,
    })
}

fn obs(state: &[f32]) -> AgentObs<'_> {
    AgentObs {
        state,
        memory: &[],
        truth: None,
    }
}

fn transition<'a>(
    state: &'a [f32],
    action: usize,
    reward: f64,
    next: &'a [f32],
    terminated: bool,
    truncated: bool,
) -> Transition<'a> {
    Transition {
        obs: obs(state),
        action,
        reward,
        next: obs(next),
        terminated,
        truncated,
    }
}

/// Q(x, a) = w_a · [1, x], computed here from SARSA's public weights.
fn sarsa_q(s: &SarsaLambda, x: &[f32], a: usize) -> f64 {
    let n = x.len() + 1;
    let w = &s.weights[a * n..(a + 1) * n];
    w[0] + x
        .iter()
        .zip(&w[1..])
        .map(|(x, w)| f64::from(*x) * w)
        .sum::<f64>()
}

fn sarsa(learner: &Learner) -> &SarsaLambda {
    match learner {
        Learner::SarsaLambda(s) => s,
        _ => unreachable!(),
    }
}

#[test]
fn sarsa_moves_the_taken_actions_weights_by_its_td_error_along_a_decaying_trace() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut s = SarsaLambda::new(3);
    s.weights
        .iter_mut()
        .for_each(|w| *w = rng.random_range(-1.0..1.0));
    let mut learner = Learner::SarsaLambda(s);
    let x: [f32; 3] = [0.5, 2.0, -1.0];
    let y: [f32; 3] = [1.5, -0.5, 0.25];
    let z: [f32; 3] = [0.0, 1.0, 3.0];
    let (alpha, gamma, lambda) = (0.2, 0.95, 0.9);
    let norm2 = |v: &[f32]| 1.0 + v.iter().map(|a| f64::from(*a).powi(2)).sum::<f64>();

    // A terminal transition: the target is the reward alone, only action 2's block moves.
    let before = sarsa(&learner).clone();
    let delta = 0.7 - sarsa_q(&before, &x, 2);
    learner.learn(transition(&x, 2, 0.7, &y, true, false), 0.5, 0.5);
    let after = sarsa(&learner);
    let step = alpha / norm2(&x) * delta;
    for (i, (w1, w0)) in after.weights.iter().zip(&before.weights).enumerate() {
        let expected = match i {
            8 => step,
            9..=11 => step * f64::from(x[i - 9]),
            _ => 0.0,
        };
        assert!(
            (w1 - w0 - expected).abs() < 1e-12,
            "weight {i}: {} against {expected}",
            w1 - w0
        );
    }

    // Two steps within an episode: the next action is the greedy one of the next state (u1 is
    // above ε), bootstrapped with γ, and the first step's trace decays by γλ into the second.
    let w0 = sarsa(&learner).weights.clone();
    let s0 = sarsa(&learner).clone();
    let a2 = argmax(
        &(0..ACTIONS)
            .map(|a| sarsa_q(&s0, &y, a))
            .collect::<Vec<_>>(),
    );
    // The first step's action is another than the second's, so that its trace shows.
    let first = (a2 + 1) % ACTIONS;
    let d1 = 0.1 + gamma * sarsa_q(&s0, &y, a2) - sarsa_q(&s0, &x, first);
    learner.learn(transition(&x, first, 0.1, &y, false, false), 0.5, 0.5);
    // SARSA acts as it planned, whatever the draws.
    assert_eq!(learner.act(obs(&y), 0.0, 0.0), a2);
    let s1 = sarsa(&learner).clone();
    let step1 = alpha / norm2(&x) * d1;
    assert!((s1.weights[first * 4] - w0[first * 4] - step1).abs() < 1e-12);
    let a3 = argmax(
        &(0..ACTIONS)
            .map(|a| sarsa_q(&s1, &z, a))
            .collect::<Vec<_>>(),
    );
    let d2 = -0.2 + gamma * sarsa_q(&s1, &z, a3) - sarsa_q(&s1, &y, a2);
    learner.learn(transition(&y, a2, -0.2, &z, false, false), 0.5, 0.5);
    let s2 = sarsa(&learner);
    let step2 = alpha / norm2(&y) * d2;
    let n = 4;
    for a in 0..ACTIONS {
        for i in 0..n {
            let feature = |v: &[f32]| if i == 0 { 1.0 } else { f64::from(v[i - 1]) };
            // Replacing traces: the trace of the action just taken is its features, the
            // first step's decayed by γλ.
            let trace = if a == a2 {
                feature(&y)
            } else if a == first {
                gamma * lambda * feature(&x)
            } else {
                0.0
            };
            let got = s2.weights[a * n + i] - s1.weights[a * n + i];
            assert!(
                (got - step2 * trace).abs() < 1e-12,
                "action {a}, weight {i}"
            );
        }
    }
}

#[test]
fn a_truncated_transition_ends_sarsas_episode_and_its_plan() {
    let mut s = SarsaLambda::new(2);
    // Action 3 is the greedy one everywhere; ε-greedy's draws then decide the rest.
    s.weights[3 * 3] = 1.0;
    let mut learner = Learner::SarsaLambda(s);
    let (x, y): ([f32; 2], [f32; 2]) = ([0.1, 0.2], [0.3, 0.4]);
    // u1 below ε: the next action is uniform from u2 (0.3 → action 1), kept as the plan.
    learner.learn(transition(&x, 0, 0.0, &y, false, false), 0.05, 0.3);
    assert_eq!(learner.act(obs(&y), 0.9, 0.9), 1);
    // Truncated: the plan is dropped and the traces cleared, so the next learn moves only
    // the action it is about.
    learner.learn(transition(&x, 0, 0.0, &y, false, true), 0.05, 0.3);
    assert_eq!(learner.act(obs(&y), 0.9, 0.9), 3, "a fresh ε-greedy choice");
    let before = sarsa(&learner).weights.clone();
    learner.learn(transition(&x, 2, 1.0, &y, true, false), 0.5, 0.5);
    let after = &sarsa(&learner).weights;
    for i in (0..12).filter(|i| !(6..9).contains(i)) {
        assert_eq!(after[i], before[i], "weight {i} has no trace left");
    }
    // ε-greedy's exploration: u1 < ε picks ⌊4·u2⌋; u1 = ε is already greedy.
    for (u1, u2, a) in [
        (0.0, 0.0, 0),
        (0.099, 0.26, 1),
        (0.05, 0.5, 2),
        (0.05, 0.9999, 3),
        (0.05, 1.0, 3),
    ] {
        assert_eq!(learner.act(obs(&x), u1, u2), a, "u1 {u1}, u2 {u2}");
    }
    assert_eq!(learner.act(obs(&x), 0.1, 0.0), 3);
    assert_eq!(learner.greedy(obs(&x)), 3);
    assert!(learner.probabilities(&x, &[]).is_none() && learner.has_greedy());
    assert!(learner.policy().is_none() && learner.updates() == 0);
}

fn oracle_obs(t: Option<GroundTruth>) -> AgentObs<'static> {
    AgentObs {
        state: &[],
        memory: &[],
        truth: t,
    }
}

/// The oracle learns from (here, action, reward, next), its draws irrelevant to Q-learning.
fn oracle_learns(
    learner: &mut Learner,
    here: Option<GroundTruth>,
    action: usize,
    reward: f64,
    next: Option<GroundTruth>,
    terminated: bool,
) {
    learner.learn(
        Transition {
            obs: oracle_obs(here),
            action,
            reward,
            next: oracle_obs(next),
            terminated,
            truncated: false,
        },
        0.5,
        0.5,
    );
}

fn oracle(learner: &Learner) -> &OracleQ {
    match learner {
        Learner::OracleQ(o) => o,
        _ => unreachable!(),
    }
}

#[test]
fn the_oracles_cells_are_floored_and_its_headings_are_quadrants_centred_on_the_axes() {
    let eps = 1e-9;
    for (x, y, yaw, key) in [
        (0.31, -0.01, 0.0, (1, -1, 0)),
        (-0.31, 0.59, FRAC_PI_2, (-2, 1, 1)),
        (0.0, 0.0, PI, (0, 0, 2)),
        (0.0, 0.0, -PI, (0, 0, 2)),
        (0.0, 0.0, -FRAC_PI_2, (0, 0, 3)),
        (0.0, 0.0, FRAC_PI_4 - eps, (0, 0, 0)),
        (0.0, 0.0, FRAC_PI_4 + eps, (0, 0, 1)),
        (0.0, 0.0, -FRAC_PI_4, (0, 0, 0)),
        (0.0, 0.0, -FRAC_PI_4 - eps, (0, 0, 3)),
        (0.9, 0.0, 3.0 * FRAC_PI_4 + eps, (3, 0, 2)),
    ] {
        let mut learner = Learner::OracleQ(OracleQ::default());
        oracle_learns(&mut learner, truth(x, y, yaw), 2, 1.0, None, true);
        let o = oracle(&learner);
        assert_eq!(
            o.q.keys().copied().collect::<Vec<_>>(),
            vec![key],
            "({x}, {y}, {yaw})"
        );
        assert_eq!(o.q[&key], [0.0, 0.0, 0.5, 0.0], "α·r from 0");
    }
    // No ground truth: one cell of its own, never a real one.
    let mut learner = Learner::OracleQ(OracleQ::default());
    oracle_learns(&mut learner, None, 0, 1.0, None, true);
    assert_eq!(
        oracle(&learner).q.keys().copied().collect::<Vec<_>>(),
        vec![(i32::MIN, i32::MIN, 0)]
    );
}

#[test]
fn the_oracle_learns_by_q_learning_and_acts_epsilon_greedily_on_its_cell() {
    let here = truth(0.1, 0.1, 0.0);
    let there = truth(0.4, 0.1, 0.0);
    let mut o = OracleQ::default();
    o.q.insert((0, 0, 0), [0.2, 0.0, -0.4, 0.1]);
    o.q.insert((1, 0, 0), [-0.3, 0.6, -0.1, 0.0]);
    let mut learner = Learner::OracleQ(o);
    let step = |learner: &mut Learner, action, reward, next, terminated| {
        oracle_learns(learner, here, action, reward, next, terminated)
    };
    // Q(s, 2) += α (r + γ max Q(s′, ·) − Q(s, 2)), the max over the next cell's values.
    step(&mut learner, 2, 0.25, there, false);
    let expected = -0.4 + 0.5 * (0.25 + 0.95 * 0.6 - -0.4);
    assert!((oracle(&learner).q[&(0, 0, 0)][2] - expected).abs() < 1e-12);
    // A next cell never seen is worth 0; all its values negative, the max is still theirs.
    step(&mut learner, 3, 0.5, truth(3.0, 3.0, 0.0), false);
    assert!((oracle(&learner).q[&(0, 0, 0)][3] - (0.1 + 0.5 * (0.5 - 0.1))).abs() < 1e-12);
    if let Learner::OracleQ(o) = &mut learner {
        o.q.insert((6, 6, 0), [-0.5, -0.25, -1.0, -2.0]);
    }
    step(&mut learner, 0, 0.0, truth(1.9, 1.9, 0.0), false);
    assert!((oracle(&learner).q[&(0, 0, 0)][0] - (0.2 + 0.5 * (0.95 * -0.25 - 0.2))).abs() < 1e-12);
    // Terminal: no bootstrap, α·r = 0.5 · (−1) from 0.
    step(&mut learner, 1, -1.0, there, true);
    assert!((oracle(&learner).q[&(0, 0, 0)][1] + 0.5).abs() < 1e-12);
    let values = oracle(&learner).q[&(0, 0, 0)];
    let best = argmax(&values);
    assert_eq!(learner.greedy(oracle_obs(here)), best);
    assert_eq!(best, 3);
    assert_eq!(learner.act(oracle_obs(here), 0.1, 0.0), best);
    assert_eq!(learner.act(oracle_obs(here), 0.5, 0.0), best);
    // Exploring (u1 < ε): ⌊4·u2⌋, and the last action for a draw of 1 itself.
    assert_eq!(learner.act(oracle_obs(here), 0.099, 0.3), 1);
    assert_eq!(learner.act(oracle_obs(here), 0.0, 0.6), 2);
    assert_eq!(learner.act(oracle_obs(here), 0.0, 1.0), 3);
    assert_eq!(learner.greedy(oracle_obs(there)), 1);
    // A cell never seen: all values 0, the first action.
    assert_eq!(learner.greedy(oracle_obs(truth(-5.0, -5.0, 0.0))), 0);
    assert!(learner.reads_ground_truth() && learner.has_greedy());
    assert!(learner.probabilities(&[], &[]).is_none() && learner.policy().is_none());
    assert_eq!(learner.updates(), 0);
}

#[test]
fn random_acts_uniformly_from_its_draw_and_has_no_greedy_action() {
    let mut learner = Learner::Random;
    for (u1, a) in [
        (0.0, 0),
        (0.2499, 0),
        (0.25, 1),
        (0.5, 2),
        (0.9999, 3),
        (1.0, 3),
    ] {
        assert_eq!(learner.act(obs(&[0.5]), u1, 0.7), a, "u1 {u1}");
    }
    assert_eq!(learner.greedy(obs(&[0.5])), 0);
    assert!(!learner.has_greedy() && !learner.reads_ground_truth());
    assert_eq!(learner.probabilities(&[0.5], &[]), Some([0.25; ACTIONS]));
    let t = transition(&[0.5], 0, 1.0, &[0.5], true, false);
    assert!(learner.learn(t, 0.5, 0.5).is_none());
    assert!(learner.policy().is_none() && learner.updates() == 0);
}

/// A transition as the agent stores it: state, action, reward, next state, terminated, ended.
type Sample = (Vec<f64>, usize, f64, Vec<f64>, bool, bool);

/// A transition as the environment gives it: state, action, reward, next state, terminated,
/// truncated.
type Recorded = (Vec<f32>, usize, f64, Vec<f32>, bool, bool);

/// NAC composed by hand from the library's parts, as `NacAgent` documents it: the reference the
/// agent must equal after every transition.
struct Reference {
    config: NacConfig,
    policy: Option<SoftmaxPolicy>,
    critic: Option<Nac>,
    warmup: Vec<Sample>,
    converged: u32,
    forced: u32,
    grown: u32,
}

impl Reference {
    fn new(config: NacConfig, state_len: usize, rng: &mut ChaCha8Rng) -> Self {
        let mut r = Self {
            config,
            policy: None,
            critic: None,
            warmup: Vec::new(),
            converged: 0,
            forced: 0,
            grown: 0,
        };
        match config.basis {
            BasisKind::Random { d, sigma } => {
                let mut basis = RbfBasis::random(d, state_len, sigma, rng);
                basis.normalised = config.normalised;
                r.install(basis);
            }
            BasisKind::Linear => r.install(RbfBasis::linear(state_len)),
            _ => {}
        }
        r
    }

    fn install(&mut self, mut basis: RbfBasis) {
        basis.sensors = self.config.sensors;
        let mut policy = SoftmaxPolicy::new(basis);
        if let BasisKind::Principal { bias: false, .. } = self.config.basis {
            policy = policy.without_bias();
        }
        let mut policy = policy.with_floor(self.config.floor);
        policy.theta_cap = self.config.theta_cap;
        let n = policy.basis.len();
        self.critic =
            Some(Nac::new(self.config.nac, n, policy.parameter_len()).with_action_blocks(ACTIONS));
        self.policy = Some(policy);
    }

    fn grow_at(&mut self, x: &[f64]) {
        let (p, c) = (self.policy.as_mut().unwrap(), self.critic.as_mut().unwrap());
        let n = p.basis.centres.len();
        if self.config.grow == 0 || n == 0 || n >= self.config.grow {
            return;
        }
        if p.basis.kernels(x).all(|g| g < self.config.novelty) {
            p.add_centre(x.to_vec());
            c.insert_feature();
            self.grown += 1;
        }
    }

    fn observe(&mut self, t: &Sample) {
        let (p, c) = (self.policy.as_ref().unwrap(), self.critic.as_mut().unwrap());
        let f = p.basis.features(&t.0);
        let next = (!t.4).then(|| p.basis.features(&t.3));
        c.observe(&f, &p.score(&f, t.1), t.2, next.as_ref());
    }

    fn learn(&mut self, t: Sample) {
        if self.policy.is_none() {
            let warmup_actions = match self.config.basis {
                BasisKind::Visited { warmup_actions, .. }
                | BasisKind::Principal { warmup_actions, .. } => warmup_actions,
                _ => unreachable!("random and linear bases have no warm-up"),
            };
            self.warmup.push(t);
            if self.warmup.len() < warmup_actions {
                return;
            }
            let states: Vec<Vec<f64>> = self
                .warmup
                .iter()
                .flat_map(|t| std::iter::once(t.0.clone()).chain((!t.4).then(|| t.3.clone())))
                .collect();
            let basis = match self.config.basis {
                BasisKind::Principal { k, .. } => RbfBasis::principal(&states, k),
                BasisKind::Visited { d, .. } => {
                    let mut basis = RbfBasis::from_visited(&states, d);
                    basis.sigma *= self.config.sigma_scale;
                    basis.normalised = self.config.normalised;
                    basis
                }
                _ => unreachable!(),
            };
            self.install(basis);
            for t in std::mem::take(&mut self.warmup) {
                self.observe(&t);
                if t.5 {
                    self.critic.as_mut().unwrap().end_episode();
                }
            }
            // The warm-up's own update is counted by the critic, not the agent.
            if let Some((step, _)) = self.critic.as_mut().unwrap().actor_step() {
                self.policy.as_mut().unwrap().add(&step);
            }
            return;
        }
        self.grow_at(&t.0);
        if !t.4 {
            self.grow_at(&t.3);
        }
        self.observe(&t);
        let c = self.critic.as_mut().unwrap();
        let update = c.actor_step();
        if t.5 {
            c.end_episode();
        }
        if let Some((step, reason)) = update {
            self.policy.as_mut().unwrap().add(&step);
            match reason {
                UpdateReason::Converged => self.converged += 1,
                UpdateReason::Forced => self.forced += 1,
            }
        }
    }
}

/// A stream of transitions over a few clusters of states (views of a few places), episodes of
/// 7 to 12 steps ending terminated or truncated.
fn stream(n: usize, dim: usize, seed: u64) -> Vec<Recorded> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let places: Vec<Vec<f32>> = (0..5)
        .map(|_| (0..dim).map(|_| rng.random_range(0.0..1.0)).collect())
        .collect();
    let view = |rng: &mut ChaCha8Rng, p: usize| -> Vec<f32> {
        places[p]
            .iter()
            .map(|v| v + rng.random_range(-0.05..0.05))
            .collect()
    };
    let mut out = Vec::new();
    let mut place = 0;
    let mut x = view(&mut rng, place);
    let mut left = rng.random_range(7..13);
    for _ in 0..n {
        let a = rng.random_range(0..ACTIONS);
        place = (place + a) % places.len();
        let y = view(&mut rng, place);
        left -= 1;
        let end = left == 0;
        let terminated = end && rng.random_bool(0.5);
        let reward = if terminated {
            1.0
        } else {
            0.1 * (place as f64) - 0.2
        };
        out.push((
            x.clone(),
            a,
            reward,
            y.clone(),
            terminated,
            end && !terminated,
        ));
        x = if end { view(&mut rng, 0) } else { y };
        if end {
            left = rng.random_range(7..13);
            place = 0;
        }
    }
    out
}

fn agent(learner: &Learner) -> &NacAgent {
    match learner {
        Learner::Nac(a) => a,
        _ => unreachable!(),
    }
}

fn run_against_the_reference(spec: &str, dim: usize, seed: u64) -> Learner {
    // The reference composes the memoryless NAC (`robust` remembers its last step:
    // tests/rl_memory.rs tests that part).
    let config = NacConfig {
        memory: false,
        ..parsed(spec)
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut learner = Learner::Nac(Box::new(NacAgent::new(config, dim, &mut rng)));
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut reference = Reference::new(config, dim, &mut rng);
    let f64s = |v: &[f32]| v.iter().map(|&x| f64::from(x)).collect::<Vec<f64>>();
    let mut updates = 0;
    for (k, (x, a, r, y, terminated, truncated)) in stream(400, dim, seed).iter().enumerate() {
        let u = (k as f64 * 0.618_033_988_7).fract();
        let expected = match &reference.policy {
            Some(p) => p.sample_with(&p.basis.features(&f64s(x)), u),
            None => ((u * 4.0) as usize).min(3),
        };
        assert_eq!(learner.act(obs(x), u, 0.5), expected, "{spec}: action {k}");
        let probabilities = match &reference.policy {
            Some(p) => p.probabilities(&p.basis.features(&f64s(x))),
            None => [0.25; ACTIONS],
        };
        assert_eq!(
            learner.probabilities(x, &[]),
            Some(probabilities),
            "{spec}: action {k}"
        );
        assert_eq!(
            learner.greedy(obs(x)),
            argmax(&probabilities),
            "{spec}: action {k}"
        );
        let reason = learner.learn(transition(x, *a, *r, y, *terminated, *truncated), 0.5, 0.5);
        reference.learn((
            f64s(x),
            *a,
            *r,
            f64s(y),
            *terminated,
            *terminated || *truncated,
        ));
        let got = agent(&learner);
        assert_eq!(
            got.policy, reference.policy,
            "{spec}: policy after action {k}"
        );
        assert_eq!(
            got.critic, reference.critic,
            "{spec}: critic after action {k}"
        );
        assert_eq!(
            (got.converged_updates, got.forced_updates, got.grown),
            (reference.converged, reference.forced, reference.grown),
            "{spec}: counts after action {k}"
        );
        let now = learner.updates();
        if reason.is_some() {
            assert_eq!(now, updates + 1, "{spec}: an update is counted");
        }
        updates = now;
        assert_eq!(learner.policy(), reference.policy.as_ref());
    }
    assert!(updates > 2, "{spec}: the actor moved ({updates} updates)");
    learner
}

#[test]
fn nac_places_its_kernels_after_the_warm_up_and_feeds_its_critic_every_transition() {
    let learner = run_against_the_reference("robust:warmup=30,d=5", 6, 11);
    let a = agent(&learner);
    assert_eq!(a.policy.as_ref().unwrap().basis.centres.len(), 5);
    assert!(!learner.reads_ground_truth() && learner.has_greedy());
    run_against_the_reference(
        "robust:warmup=25,d=4,sigma_scale=0.5,normalised=1,floor=0.1",
        6,
        12,
    );
    run_against_the_reference("robust:warmup=25,d=4,sensors=2,cap=3", 6, 13);
    run_against_the_reference("1:d=6,normalised=1", 6, 14);
    run_against_the_reference("robust:basis=random,d=4,sigma=0.5,step=unit", 6, 15);
    run_against_the_reference("robust:basis=principal,d=3,warmup=30", 6, 16);
    run_against_the_reference("robust:basis=principal,d=3,bias=0,warmup=30", 6, 17);
    run_against_the_reference("robust:basis=linear,min_samples=0.2,max_samples=0.4", 4, 18);
    // ε of a fraction of a degree: successive solutions never agree, every update is forced.
    let forced = run_against_the_reference("robust:warmup=25,d=4,epsilon_deg=0.0001", 6, 19);
    let a = agent(&forced);
    assert!(
        a.forced_updates > 2 && a.converged_updates == 0,
        "{} forced",
        a.forced_updates
    );
}

#[test]
fn a_growing_nac_adds_kernels_where_none_covers_a_view_up_to_its_limit() {
    let learner = run_against_the_reference("robust:warmup=20,d=2,sigma_scale=0.05,grow=5", 6, 21);
    let a = agent(&learner);
    assert_eq!(a.grown, 3, "grown up to the limit of 5 kernels");
    assert_eq!(a.policy.as_ref().unwrap().basis.centres.len(), 5);
}

#[test]
fn the_warm_up_is_uniform_and_places_no_kernel_on_a_terminal_states_successor() {
    // Three transitions, the last terminal with a successor far from everything: with three
    // kernels placed farthest-point among the four states that count, the outlier is not one.
    let config = parsed("robust:warmup=3,d=3");
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut learner = Learner::Nac(Box::new(NacAgent::new(config, 2, &mut rng)));
    let s: [[f32; 2]; 4] = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]];
    let far = [50.0f32, 50.0];
    assert_eq!(learner.probabilities(&s[0], &[]), Some([0.25; ACTIONS]));
    assert_eq!(learner.greedy(obs(&s[0])), 0);
    // Uniform from the draw while warming up, a draw of 1 itself the last action.
    for (u, a) in [(0.0, 0), (0.3, 1), (0.74, 2), (0.9999, 3), (1.0, 3)] {
        assert_eq!(learner.act(obs(&s[0]), u, 0.0), a, "u {u}");
    }
    learner.learn(transition(&s[0], 0, 0.0, &s[1], false, false), 0.5, 0.5);
    learner.learn(transition(&s[1], 1, 0.0, &s[2], false, false), 0.5, 0.5);
    assert!(learner.policy().is_none(), "still warming up after 2 of 3");
    learner.learn(transition(&s[3], 2, 1.0, &far, true, false), 0.5, 0.5);
    let centres = &learner.policy().expect("kernels after 3").basis.centres;
    assert_eq!(centres.len(), 3);
    assert!(centres.iter().all(|c| c[0] < 2.0), "{centres:?}");
    assert_eq!(
        agent(&learner).critic.as_ref().unwrap().total_samples,
        3,
        "the warm-up's transitions fed to the critic"
    );
}

#[test]
fn a_configuration_written_before_the_later_options_reads_back_with_them_off() {
    // The options added after the first checkpoints (floor, growth, σ's factor, normalised
    // kernels, sensors, the θ bound, damping, memory) default to off when a file lacks them, so an
    // older run still resumes and an older policy still replays.
    let mut value = serde_json::to_value(parsed("2")).expect("a configuration serialises");
    let object = value.as_object_mut().unwrap();
    for key in [
        "floor",
        "grow",
        "novelty",
        "sigma_scale",
        "normalised",
        "sensors",
        "theta_cap",
        "memory",
    ] {
        assert!(object.remove(key).is_some(), "{key} is a field");
    }
    object["nac"].as_object_mut().unwrap().remove("kl_damping");
    let back: NacConfig = serde_json::from_value(value).expect("and reads back without them");
    assert_eq!(back, parsed("2"));
    assert_eq!(back.sigma_scale, 1.0, "σ's factor defaults to 1, not 0");
}
