//! Guards `aibo-nav reproduce --smoke`: every experiment of the registry runs end to end,
//! `REPORT.md` names every thesis table whose experiment is in this build (and says "not
//! available in this build" for the others), every PNG it links exists and decodes, and a
//! second run keeps the finished experiments instead of redoing them.

use std::process::Command;

use aibo_nav::experiments::EXPERIMENTS;
use aibo_nav::experiments::chapter4::THESIS_TABLES;

fn reproduce(out: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_aibo-nav"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["reproduce", "--smoke", "--out"])
        .arg(out)
        .output()
        .expect("the binary runs")
}

#[test]
fn reproduce_smoke_writes_a_report_of_every_table_with_its_pictures_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let o = reproduce(dir.path());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let report = std::fs::read_to_string(dir.path().join("REPORT.md")).unwrap();
    for t in THESIS_TABLES {
        let heading = format!("## Table {} —", t.number);
        assert!(report.contains(&heading), "no {heading}");
        let present = EXPERIMENTS.iter().any(|e| e.name == t.experiment);
        let section = &report[report.find(&heading).unwrap()..];
        let section = &section[..section[3..].find("\n## ").map_or(section.len(), |i| i + 3)];
        assert_eq!(
            section.contains("not available in this build"),
            !present,
            "Table {}: {section}",
            t.number
        );
    }
    for e in EXPERIMENTS {
        assert!(
            stderr.contains(&format!("] {}", e.name)),
            "no progress line for {}: {stderr}",
            e.name
        );
        assert!(dir.path().join(format!("{}.json", e.name)).is_file());
    }
    for key in ["Seed: ", "Commit: ", "Graphics adapter: ", "Machine: "] {
        assert!(report.contains(key), "no {key}");
    }
    // Every linked picture exists and is a valid image.
    let mut pictures = 0;
    for part in report.split("](").skip(1) {
        let link = &part[..part.find(')').unwrap()];
        if link.ends_with(".png") {
            image::open(dir.path().join(link)).unwrap_or_else(|e| panic!("{link}: {e}"));
            pictures += 1;
        }
    }
    assert!(pictures >= 2, "{pictures} pictures");

    // Resumed: everything kept, nothing run again, the same tables.
    let again = reproduce(dir.path());
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(again.status.success(), "{stderr}");
    assert_eq!(
        stderr.matches(": kept").count(),
        EXPERIMENTS.len(),
        "{stderr}"
    );
    assert!(!stderr.contains(": running"), "{stderr}");
}
