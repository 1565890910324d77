//! Guards the files of a failed drive: an earlier run's `summary.json` does not stay beside the
//! new, partial `trajectory.csv` (its `trajectory_sha256` would name a file that is gone).

use aibo_nav::recording::{
    CommandSource, Commands, DriveError, DriveLimits, Script, ScriptPlayer, SummaryInputs,
    record_drive,
};
use aibo_nav::robot::Observation;
use aibo_nav::sim::Simulator;
use aibo_nav::sim_robot::SimRobot;

mod common;

/// A script whose `note` column gets a value the CSV cannot hold from row `break_at` on.
struct Breaking<'a> {
    player: ScriptPlayer<'a>,
    rows: usize,
    break_at: usize,
}

impl CommandSource for Breaking<'_> {
    fn next_commands(&mut self, observation: &Observation) -> Option<Commands> {
        self.rows += 1;
        self.player.next_commands(observation)
    }
    fn extra_columns(&self) -> &[&'static str] {
        &["note"]
    }
    fn extra_values(&self) -> Vec<&str> {
        vec![if self.rows >= self.break_at {
            "a,b"
        } else {
            "ok"
        }]
    }
}

fn inputs() -> SummaryInputs {
    SummaryInputs {
        seed: 0,
        world: aibo_nav::world::resolve("empty").unwrap().world_ref,
        noise: true,
        backend: "sim".into(),
        script: "walk 1,0,0 for 1s".into(),
    }
}

#[test]
fn a_failed_drive_leaves_no_summary_of_an_earlier_one() {
    let world = common::world("empty");
    let script = Script::parse("walk 1,0,0 for 1s").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let run = |break_at: usize| {
        let mut robot = SimRobot::new(Simulator::new(&world, 0).unwrap());
        let mut source = Breaking {
            player: script.player(),
            rows: 0,
            break_at,
        };
        record_drive(
            &mut robot,
            &mut source,
            dir.path(),
            inputs(),
            DriveLimits::default(),
        )
    };
    let (_, files) = run(usize::MAX).expect("the first drive succeeds");
    assert!(files.summary.exists() && files.trajectory.exists());
    let failed = run(10).expect_err("the second drive fails at row 10");
    assert!(matches!(failed, DriveError::Io { ref path, .. } if *path == files.trajectory));
    assert!(!files.summary.exists(), "the earlier summary.json stayed");
    let partial = std::fs::read_to_string(&files.trajectory).unwrap();
    assert_eq!(partial.lines().count(), 11, "the header and rows 0 to 9");
}
