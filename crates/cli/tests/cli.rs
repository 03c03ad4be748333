//! The `impact` binary end to end: run (table and JSON), bench (table and CSV), errors.

use std::path::PathBuf;
use std::process::Command;

fn fixture(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes")
        .join(name)
        .display()
        .to_string()
}

fn impact(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_impact"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn run_prints_a_summary_table() {
    let (ok, out, err) = impact(&["run", &fixture("column.ron"), "--steps", "20"]);
    assert!(ok, "{err}");
    for row in [
        "steps",
        "bodies",
        "candidate pairs",
        "ms/step solve_contacts",
        "final kinetic energy",
        "max penetration",
    ] {
        assert!(out.contains(row), "missing {row:?} in\n{out}");
    }
    assert!(
        out.lines()
            .any(|l| l.starts_with("steps") && l.trim_end().ends_with(" 20")),
        "{out}"
    );
}

#[test]
fn run_json_is_one_object_with_the_same_figures() {
    let (ok, out, err) = impact(&[
        "run",
        &fixture("detection_static.ron"),
        "--steps",
        "3",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["steps"], 3);
    assert_eq!(v["bodies"], 8000);
    let stages: Vec<&str> = v["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["stage"].as_str().unwrap())
        .collect();
    assert_eq!(
        stages,
        ["broad_phase", "narrow_phase"],
        "a detection-only static scene"
    );
    assert_eq!(v["final_kinetic_energy"], 0.0);
    assert_eq!(v["state_hash"].as_str().unwrap().len(), 16);
}

#[test]
fn bench_writes_medians_as_csv() {
    let csv = std::env::temp_dir().join(format!("impact-bench-{}.csv", std::process::id()));
    let csv_arg = csv.display().to_string();
    let (ok, out, err) = impact(&[
        "bench",
        &fixture("column.ron"),
        &fixture("detection_static.ron"),
        "--steps",
        "5",
        "--csv",
        &csv_arg,
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains("column") && out.contains("detection_static"),
        "{out}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let _ = std::fs::remove_file(&csv);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3);
    assert!(lines[0].starts_with("scene,file,bodies,steps,median_step_ms,median_broad_phase_ms"));
    let static_row: Vec<&str> = lines[2].split(',').collect();
    assert_eq!(static_row[2], "8000");
    assert!(static_row[4].parse::<f64>().unwrap() > 0.0);
    // The solver never ran on the static scene: its column is empty.
    assert_eq!(static_row[5 + 3], "");
}

#[test]
fn bad_scenes_fail_with_a_located_message() {
    let path = std::env::temp_dir().join(format!("impact-bad-{}.ron", std::process::id()));
    std::fs::write(&path, "Scene(\n    dt: 0.01,\n    steps: ten,\n)").unwrap();
    let (ok, _, err) = impact(&["run", &path.display().to_string()]);
    let _ = std::fs::remove_file(&path);
    assert!(!ok);
    assert!(err.contains(&format!("{}:3:", path.display())), "{err}");
    let (ok, _, err) = impact(&["run", "/nonexistent/scene.ron"]);
    assert!(!ok && err.contains("/nonexistent/scene.ron"), "{err}");
}
