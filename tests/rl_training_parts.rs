//! The parts of a training run that need no robot: the run's outcome rule (thesis §3.5: three
//! goals in a row, five exits in a row, the experiments spent), the learners' names, the named
//! random streams, a `log.csv` row's columns, the time limit and the timing's differences.
//! Fast, so that the `rl_train` slice of the mutation testing can run them for every mutant
//! beside the slow end-to-end tests (`rl_env`, `rl_train_resume`).
use aibo_nav::control::{Action, Outcome};
use aibo_nav::rl::{
    CHECKPOINT_FILE, EnvTiming, ExperimentResult, Info, LEARNED_STREAK, LEFT_STREAK, LOG_HEADER,
    Learner, LearnerKind, PREVIOUS_CHECKPOINT_FILE, RunOutcome, Step, TimeLimit, holds_a_run,
    log_row, mode_name, outcome_of, preset, stream,
};
use aibo_nav::robot::GroundTruth;
use aibo_nav::tracking::{RobotTrack, Track, TrackStatus};
use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn result(goal: bool, left: bool) -> ExperimentResult {
    ExperimentResult {
        goal_reached: goal,
        left_workspace: left,
        truncated: !goal && !left,
        actions: 10,
        return_value: 0.0,
    }
}

#[test]
fn a_run_is_learned_after_three_goals_in_a_row_and_stops_after_five_exits_in_a_row() {
    assert_eq!((LEARNED_STREAK, LEFT_STREAK), (3, 5));
    let (g, l, t) = (
        result(true, false),
        result(false, true),
        result(false, false),
    );
    assert_eq!(outcome_of(&[], 20), None);
    assert_eq!(outcome_of(&[g, g], 20), None);
    assert_eq!(outcome_of(&[g, g, g], 20), Some(RunOutcome::Learned));
    assert_eq!(outcome_of(&[t, g, g, g], 20), Some(RunOutcome::Learned));
    // The streak is the last experiments', not any three.
    assert_eq!(outcome_of(&[g, g, g, t], 20), None);
    assert_eq!(outcome_of(&[g, g, t, g], 20), None);
    // The streak's start counted from the end (6 − 3 = 3), not a share of the length (6 / 3).
    assert_eq!(
        outcome_of(&[t, t, t, g, g, g], 20),
        Some(RunOutcome::Learned)
    );
    assert_eq!(
        outcome_of(&[g, t, t, g, g, g], 20),
        Some(RunOutcome::Learned)
    );
    assert_eq!(
        outcome_of(&[l, t, l, l, l, l, l], 20),
        Some(RunOutcome::LeftWorkspace)
    );
    assert_eq!(outcome_of(&[l, l, l, l], 20), None);
    assert_eq!(outcome_of(&[l; 5], 20), Some(RunOutcome::LeftWorkspace));
    assert_eq!(
        outcome_of(&[t, l, l, l, l, l], 20),
        Some(RunOutcome::LeftWorkspace)
    );
    assert_eq!(outcome_of(&[l, l, l, l, t], 20), None);
    // All experiments spent: unless the last ones learned.
    assert_eq!(outcome_of(&[t; 19], 20), None);
    assert_eq!(outcome_of(&[t; 20], 20), Some(RunOutcome::SpentAllTime));
    assert_eq!(outcome_of(&[t; 21], 20), Some(RunOutcome::SpentAllTime));
    assert_eq!(outcome_of(&[t, g, g, g], 4), Some(RunOutcome::Learned));
    assert_eq!(outcome_of(&[t, t, g, g], 4), Some(RunOutcome::SpentAllTime));
    assert_eq!(outcome_of(&[t], 1), Some(RunOutcome::SpentAllTime));
    for (o, s) in [
        (RunOutcome::Learned, "learned"),
        (RunOutcome::SpentAllTime, "spent_all_time"),
        (RunOutcome::LeftWorkspace, "left_workspace"),
    ] {
        assert_eq!(o.as_str(), s);
    }
}

#[test]
fn learners_are_named_as_parse_takes_them_and_built_from_the_runs_seed() {
    for (name, kind) in [
        ("random", LearnerKind::Random),
        ("sarsa_lambda", LearnerKind::SarsaLambda),
        ("sarsa_lambda:memory=1", LearnerKind::SarsaLambdaWithMemory),
        ("oracle_q", LearnerKind::OracleQ),
        ("robust", LearnerKind::Nac("robust".into())),
        ("1:d=5", LearnerKind::Nac("1:d=5".into())),
    ] {
        assert_eq!(LearnerKind::parse(name), Some(kind.clone()), "{name}");
        assert_eq!(kind.name(), name);
    }
    // The memoryless SARSA(λ) also by its explicit name, which `name` does not give.
    assert_eq!(
        LearnerKind::parse("sarsa_lambda:memory=0"),
        Some(LearnerKind::SarsaLambda)
    );
    assert_eq!(LearnerKind::parse("sarsa_lambda:memory=2"), None);
    assert_eq!(LearnerKind::parse("4"), None);
    assert_eq!(LearnerKind::parse("sarsa"), None);
    assert!(matches!(LearnerKind::Random.build(53, 0), Learner::Random));
    assert!(matches!(
        LearnerKind::OracleQ.build(53, 0),
        Learner::OracleQ(_)
    ));
    match LearnerKind::SarsaLambda.build(53, 0) {
        Learner::SarsaLambda(s) => assert_eq!(s.weights.len(), 4 * 54),
        _ => panic!("sarsa_lambda builds SARSA(λ)"),
    }
    match LearnerKind::SarsaLambdaWithMemory.build(53, 0) {
        Learner::SarsaLambda(s) => {
            assert_eq!(s.weights.len(), 4 * (54 + aibo_nav::rl::MEMORY_LEN));
            assert!(s.memory);
        }
        _ => panic!("sarsa_lambda:memory=1 builds SARSA(λ)"),
    }
    // The thesis's random centres come from the run's `rbf_centres` stream.
    let nac = |seed| match LearnerKind::Nac("1".into()).build(5, seed) {
        Learner::Nac(a) => a,
        _ => panic!("a preset builds NAC"),
    };
    let (a, b, c) = (nac(7), nac(7), nac(8));
    assert_eq!(a, b);
    assert_ne!(a.policy, c.policy);
    let mut rng = stream(7, "rbf_centres");
    let expected = aibo_nav::rl::NacAgent::new(preset("1").unwrap(), 5, &mut rng);
    assert_eq!(*a, expected);
}

#[test]
fn each_component_draws_from_its_own_stream_of_the_runs_seed() {
    let draw = |seed, name| {
        let mut r = stream(seed, name);
        (0..4).map(|_| r.next_u64()).collect::<Vec<_>>()
    };
    assert_eq!(draw(3, "policy"), draw(3, "policy"));
    assert_ne!(draw(3, "policy"), draw(3, "evaluation"));
    assert_ne!(draw(3, "policy"), draw(4, "policy"));
    // The stream is the seed's ChaCha8 generator on the name's own stream, not the plain one.
    let mut plain = ChaCha8Rng::seed_from_u64(3);
    assert_ne!(draw(3, "policy")[0], plain.next_u64());
    let mut r = stream(3, "policy");
    let u: f64 = r.random();
    assert!((0.0..1.0).contains(&u));
}

fn step(robot: Option<RobotTrack>, truth: Option<GroundTruth>, terminated: bool) -> Step {
    Step {
        state: vec![0.0; 3],
        reward: -0.012_345_67,
        terminated,
        truncated: !terminated,
        info: Info {
            track: Track {
                status: if robot.is_some() {
                    TrackStatus::Found
                } else {
                    TrackStatus::Lost
                },
                robot,
                goal: None,
                distance_m: robot.map(|_| 1.234_56),
                phi_rad: robot.map(|_| -0.5),
                in_workspace: robot.map(|_| true),
            },
            outcome: Some(Outcome::Vetoed),
            ground_truth: truth,
            path: Vec::new(),
            goal_reached: false,
            left_workspace: false,
            zenith: None,
        },
    }
}

#[test]
fn a_log_row_has_the_headers_columns_with_the_tracked_and_true_ones_empty_when_unknown() {
    let robot = RobotTrack {
        x_px: 10.0,
        y_px: 20.0,
        x_m: -0.87654,
        y_m: 0.5,
        heading_rad: std::f64::consts::FRAC_PI_2,
    };
    let truth = GroundTruth {
        x_m: 1.0,
        y_m: -2.0,
        yaw_rad: -std::f64::consts::PI,
        in_contact: false,
        contact_onsets: 0,
    };
    let row = log_row(
        2,
        7,
        Action::Left,
        &step(Some(robot), Some(truth), true),
        0.5,
    );
    assert_eq!(
        row,
        "2,7,2,-0.012346,0.500000,found,-0.8765,0.5000,90.00,1.2346,-28.65,vetoed,1,0,1.0000,-2.0000,-180.00\n"
    );
    assert_eq!(
        row.trim_end().split(',').count(),
        LOG_HEADER.split(',').count()
    );
    let row = log_row(0, 0, Action::Backward, &step(None, None, false), -1.0);
    assert_eq!(row, "0,0,1,-0.012346,-1.000000,lost,,,,,,vetoed,0,1,,,\n");
}

#[test]
fn a_folder_holds_a_run_when_it_has_a_checkpoint_either_one_or_a_log() {
    for file in [
        Some(CHECKPOINT_FILE),
        Some(PREVIOUS_CHECKPOINT_FILE),
        Some("log.csv"),
        None,
    ] {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("summary.json"), "{}").unwrap();
        if let Some(f) = file {
            std::fs::write(dir.path().join(f), "").unwrap();
        }
        assert_eq!(holds_a_run(dir.path()), file.is_some(), "{file:?}");
    }
}

#[test]
fn the_time_limit_truncates_at_its_count_unless_the_step_terminated() {
    let mut limit = TimeLimit::new(3);
    let mut s = step(None, None, false);
    s.truncated = false;
    for k in 1..=2 {
        let mut t = s.clone();
        limit.apply(&mut t);
        assert!(!t.truncated, "step {k}");
        assert_eq!(limit.steps(), k);
    }
    let mut t = s.clone();
    limit.apply(&mut t);
    assert!(t.truncated, "the third of three");
    let mut t = step(None, None, true);
    t.truncated = false;
    limit.apply(&mut t);
    assert!(
        !t.truncated && t.terminated,
        "terminated is never also truncated"
    );
    limit.reset();
    assert_eq!(limit.steps(), 0);
    let mut t = s.clone();
    limit.apply(&mut t);
    assert!(!t.truncated, "a new episode counts from 0");
    assert_eq!(mode_name(aibo_nav::control::LoopMode::Closed), "closed");
    assert_eq!(mode_name(aibo_nav::control::LoopMode::Open), "open");
}

#[test]
fn timings_subtract_field_by_field() {
    let t = |k: f64| EnvTiming {
        actions_s: k,
        state_s: 2.0 * k,
        tracking_s: 3.0 * k,
        reset_s: 4.0 * k,
        physics_s: 5.0 * k,
        render_s: 6.0 * k,
        vision_s: 7.0 * k,
        encoding_s: 8.0 * k,
        tracker_s: 9.0 * k,
    };
    let d = t(3.0).since(&t(1.0));
    let got = [
        d.actions_s,
        d.state_s,
        d.tracking_s,
        d.reset_s,
        d.physics_s,
        d.render_s,
        d.vision_s,
        d.encoding_s,
        d.tracker_s,
    ];
    assert_eq!(got, [2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0]);
}
