//! Training on the robot: `train --backend aibo --zenith fake:` against `fake-aibo --lockstep`
//! (each experiment reset over the lockstep link, the reward tracked on the fake robot's zenith
//! view of its live body) writes the same `log.csv`, byte for byte, as `train --backend sim`
//! with the same seed (open-loop actions: the test mode; the true_* columns come from the
//! lockstep ground truth); and a free-running robot's reset waits for the operator's press of
//! the head button.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use aibo_nav::aibo_robot::{AiboConfig, AiboRobot, LinkMode};
use aibo_nav::experiments::aibo_env::{AiboBackend, AiboZenith, OperatorInput};
use aibo_nav::fake_aibo::{FakeAiboOptions, start_fake_aibo};
use aibo_nav::rl::EnvBackend;
use aibo_nav::robot::Robot;
use aibo_nav::world::DEFAULT_WORLD;
use aibo_nav::zenith::{ZenithError, ZenithFrame, ZenithSource};
use common::fake_aibo::{BIN, FakeAiboProcess};
use hw_bridge::robot_side::TekkotsuVersion;

/// Actions per experiment (the hidden test option `--max-iterations`; the thesis's is 100).
const ACTIONS: &str = "15";

fn train(cache: &Path, out: &Path, backend: &[&str]) -> Output {
    Command::new(BIN)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["train", "--actions", "open", "--max-experiments", "1"])
        .args(["--max-iterations", ACTIONS, "--seed", "3", "--out"])
        .arg(out)
        .args(backend)
        .env("XDG_CACHE_HOME", cache)
        .stdin(Stdio::null())
        .output()
        .expect("aibo-nav runs")
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn training_against_the_lockstep_fake_robot_logs_what_the_simulator_logs() {
    // One cache for both runs, so that they use the same dictionary (built by the first).
    let cache = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("rl-aibo-dictionary-cache");
    let fake = FakeAiboProcess::start(&["--lockstep", "--port-offset", "11600"]);
    let tmp = tempfile::tempdir().unwrap();
    let (sim, aibo) = (tmp.path().join("sim"), tmp.path().join("aibo"));
    let out = train(&cache, &sim, &[]);
    assert!(
        out.status.success(),
        "train --backend sim: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let started = Instant::now();
    let out = train(
        &cache,
        &aibo,
        &[
            "--backend",
            "aibo",
            "--addr",
            "127.0.0.1",
            "--port-offset",
            "11600",
            "--zenith",
            "fake:",
        ],
    );
    let took = started.elapsed();
    assert!(
        out.status.success(),
        "train --backend aibo: {}\nfake-aibo's stderr:\n{}",
        String::from_utf8_lossy(&out.stderr),
        fake.log_text()
    );
    drop(fake);
    eprintln!("train --backend aibo took {took:?}");

    let a = std::fs::read_to_string(aibo.join("log.csv")).unwrap();
    let b = std::fs::read_to_string(sim.join("log.csv")).unwrap();
    let rows: Vec<&str> = a.lines().skip(1).collect();
    assert_eq!(rows.len().to_string(), ACTIONS, "{a}");
    // Ground truth on every row over the link (the last three columns), as in process.
    assert!(rows.iter().all(|r| !r.ends_with(",,")), "{a}");
    assert!(a == b, "logs differ:\n{a}\n---\n{b}");

    let (mut s_aibo, mut s_sim) = (summary(&aibo), summary(&sim));
    assert_eq!(s_aibo["backend"], "aibo 127.0.0.1");
    assert_eq!(s_sim["backend"], "sim");
    for s in [&mut s_aibo, &mut s_sim] {
        let o = s.as_object_mut().unwrap();
        o.remove("backend");
        o.remove("timing");
    }
    assert_eq!(s_aibo, s_sim);
    for dir in [&aibo, &sim] {
        assert!(dir.join("policy.ron").exists() && dir.join("learned.gif").exists());
    }
}

/// A zenith source that is never asked (the reset does not look at the camera).
struct NoZenith;

impl ZenithSource for NoZenith {
    fn next_frame(&mut self) -> Result<ZenithFrame, ZenithError> {
        Err(ZenithError::Unavailable(
            "no zenith camera in this test".into(),
        ))
    }
    fn describe(&self) -> String {
        "none".into()
    }
}

#[test]
fn a_free_running_reset_waits_for_the_head_button() {
    let resolved = aibo_nav::world::resolve(DEFAULT_WORLD).unwrap();
    let options = FakeAiboOptions {
        listen: "127.0.0.1".parse().unwrap(),
        port_offset: 11700,
        lockstep: false,
        version: TekkotsuVersion::Tekkotsu5,
        render: false,
    };
    let fake = start_fake_aibo(&resolved.world, &resolved.assets, 1, &options).unwrap();
    let mut config = AiboConfig::new("127.0.0.1");
    config.port_offset = 11700;
    config.mode = LinkMode::FreeRunning;
    let mut robot = AiboRobot::connect(&config).unwrap();
    robot.next_observation().unwrap();
    // fake: needs the lockstep link.
    assert!(
        AiboBackend::new(
            robot,
            AiboZenith::Lockstep,
            "127.0.0.1",
            OperatorInput::ButtonOnly
        )
        .is_err()
    );
    let mut robot = AiboRobot::connect(&config).unwrap();
    robot.next_observation().unwrap();
    let mut backend = AiboBackend::new(
        robot,
        AiboZenith::Source(Box::new(NoZenith)),
        "127.0.0.1",
        OperatorInput::ButtonOnly,
    )
    .unwrap();
    assert_eq!(backend.describe(), "aibo 127.0.0.1");
    let wait = Duration::from_millis(600);
    let started = Instant::now();
    std::thread::scope(|s| {
        s.spawn(|| {
            std::thread::sleep(wait);
            fake.press_head_button(true);
            std::thread::sleep(Duration::from_millis(200));
            fake.press_head_button(false);
        });
        backend.reset(1, 0).unwrap();
    });
    let took = started.elapsed();
    assert!(
        took >= wait,
        "the reset did not wait for the press: {took:?}"
    );
    assert!(took < Duration::from_secs(5), "{took:?}");
    // After the release: the episode goes on, the robot standing.
    assert!(!backend.aibo().head_button_pressed());
    backend.robot().next_observation().unwrap();
    backend.shutdown();
    fake.shutdown();
}
