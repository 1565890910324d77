//! Guards `aibo-nav act LEFT|RIGHT` closed loop: the `phase` column after the standard header
//! shows the head leading, the body following and the alignment ending the turn, in that
//! order; `summary.json` says `completed`; the turn lands near its target.

use std::process::Command;

fn act(args: &[&str], out: &std::path::Path) -> serde_json::Value {
    let output = Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("act")
        .args(args)
        .arg("--out")
        .arg(out)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).unwrap()
}

#[test]
fn the_head_leads_the_body_follows_and_alignment_ends_the_turn() {
    let dir = tempfile::tempdir().unwrap();
    let summary = act(&["RIGHT", "--extent", "60", "--seed", "3"], dir.path());
    assert_eq!(summary["outcome"], "completed");
    let csv = std::fs::read_to_string(dir.path().join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with(
        "t_s,x_m,y_m,yaw_deg,pan_deg,tilt_deg,nod_deg,ir_near_mm,ir_far_mm,ir_chest_mm,\
         cmd_forward,cmd_strafe,cmd_turn,in_contact"
    ));
    assert!(header.ends_with(",phase"), "{header}");
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let phases: Vec<&str> = rows.iter().map(|r| *r.last().unwrap()).collect();
    // The runs of equal phases, in order.
    let mut runs: Vec<&str> = phases.clone();
    runs.dedup();
    assert_eq!(runs, ["head_lead", "body_follow", "aligned"], "{phases:?}");
    // While the head leads the body stands and the pan moves right (negative); while the body
    // follows it turns right.
    let col = |name: &str| header.split(',').position(|c| c == name).unwrap();
    let (pan, turn, yaw) = (col("pan_deg"), col("cmd_turn"), col("yaw_deg"));
    let num = |r: &Vec<&str>, c: usize| r[c].parse::<f64>().unwrap();
    let lead: Vec<&Vec<&str>> = rows
        .iter()
        .filter(|r| *r.last().unwrap() == "head_lead")
        .collect();
    assert!(lead.iter().all(|r| num(r, turn) == 0.0));
    assert!(num(lead.last().unwrap(), pan) < -40.0);
    let follow: Vec<&Vec<&str>> = rows
        .iter()
        .filter(|r| *r.last().unwrap() == "body_follow")
        .collect();
    assert!(follow.iter().skip(1).any(|r| num(r, turn) < -0.5));
    let (first, last) = (&rows[0], rows.last().unwrap());
    let turned = (num(last, yaw) - num(first, yaw) + 540.0) % 360.0 - 180.0;
    assert!((turned + 60.0).abs() < 5.0, "turned {turned}°");
    assert!(num(last, pan).abs() < 1.0, "head aligned with the body");
}
