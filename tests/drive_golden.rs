//! Guards against silent changes of the physics, walk, noise, sensors and CSV format: the
//! SHA-256 of a reference drive's `trajectory.csv` (physics only, no rendering) is committed
//! here. A deliberate change updates `GOLDEN_SHA256` and says why in the commit.

mod common;

/// The reference drive: the default T-maze, seed 0, default noise; down the stem, a turn, a
/// head sweep, into the crossbar's far wall.
const SCRIPT: &str = "walk 1,0,0 for 12s; walk 0,0,1 for 800ms; head pan=-60 tilt=-30 nod=10; \
                      walk 1,0,0 for 3s; head pan=60; walk 0.6,-0.4,0.3 for 4s";

/// SHA-256 of the reference drive's trajectory.csv.
const GOLDEN_SHA256: &str = "30e5f6f70f9da0a090f450ad0974255b4676f791813270e82fd48ed9a5e38586";

#[test]
fn reference_drive_matches_the_committed_hash() {
    use sha2::Digest;
    let (csv, outcome, _) = common::drive_script(&common::world("tmaze"), 0, SCRIPT);
    let sha: String = sha2::Sha256::digest(&csv)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(outcome.rows, 595);
    assert_eq!(
        sha, GOLDEN_SHA256,
        "the reference drive changed; if that is intended, set GOLDEN_SHA256 to {sha}"
    );
}
