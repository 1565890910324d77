//! Shared by the `--backend aibo` end-to-end tests: an `aibo-nav fake-aibo` process (started,
//! waited for until it listens, killed when dropped, also when a test fails) and `aibo-nav`
//! commands run from the repository root.

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, ChildStdout, Command, Output, Stdio};

/// The binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_aibo-nav");

/// A running `aibo-nav fake-aibo`, killed when dropped.
pub struct FakeAiboProcess {
    child: Child,
    /// Kept open so that the fake robot never writes into a closed pipe.
    _stdout: BufReader<ChildStdout>,
    /// Its stderr (events), for failure messages.
    log: tempfile::NamedTempFile,
}

impl FakeAiboProcess {
    /// Starts `aibo-nav fake-aibo ARGS` and waits for the line it prints once all its ports are
    /// bound ("… listening on …").
    pub fn start(args: &[&str]) -> Self {
        let log = tempfile::NamedTempFile::new().expect("a temporary file");
        let mut child = Command::new(BIN)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .arg("fake-aibo")
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::from(File::create(log.path()).expect("the log file")))
            .spawn()
            .expect("aibo-nav fake-aibo starts");
        let mut stdout = BufReader::new(child.stdout.take().expect("piped stdout"));
        let mut line = String::new();
        let read = stdout.read_line(&mut line);
        let mut fake = FakeAiboProcess {
            child,
            _stdout: stdout,
            log,
        };
        if read.is_err() || !line.contains("listening on") {
            let _ = fake.child.kill();
            let _ = fake.child.wait();
            panic!(
                "fake-aibo {args:?} did not start: said {line:?}; stderr:\n{}",
                fake.log_text()
            );
        }
        fake
    }

    /// What the fake robot wrote to stderr so far.
    pub fn log_text(&self) -> String {
        std::fs::read_to_string(self.log.path()).unwrap_or_default()
    }
}

impl Drop for FakeAiboProcess {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Runs `aibo-nav ARGS --out OUT` from the repository root and returns its output.
pub fn aibo_nav(args: &[&str], out: &Path) -> Output {
    Command::new(BIN)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("aibo-nav runs")
}

/// Panics with the command's stderr (and the fake robot's, if given) unless it succeeded.
pub fn assert_success(output: &Output, what: &str, fake: Option<&FakeAiboProcess>) {
    assert!(
        output.status.success(),
        "{what} failed ({}):\n{}{}",
        output.status,
        String::from_utf8_lossy(&output.stderr),
        fake.map(|f| format!("\nfake-aibo's stderr:\n{}", f.log_text()))
            .unwrap_or_default()
    );
}

/// The rows of a `trajectory.csv` (without the header), split into columns.
pub fn csv_rows(text: &str) -> Vec<Vec<&str>> {
    text.lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect()
}
