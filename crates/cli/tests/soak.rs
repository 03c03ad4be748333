//! `impact soak` end to end: a healthy scene passes with its figures, a scene that loses
//! a body fails naming the step and the body.

use std::path::PathBuf;
use std::process::Command;

fn fixture(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes")
        .join(name)
        .display()
        .to_string()
}

#[test]
fn soak_of_a_settling_column_reports_no_problem_and_no_allocation() {
    let out = Command::new(env!("CARGO_BIN_EXE_impact"))
        .args(["soak", &fixture("column.ron"), "--steps", "400", "--json"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["steps"], 400);
    assert_eq!(v["warm_up_steps"], 40);
    assert_eq!(v["allocations_after_warm_up"], 0, "{v}");
    assert_eq!(v["problems"].as_array().unwrap().len(), 0, "{v}");
    assert!(
        v["lowest_centre_above_ground"].as_f64().unwrap() > 0.0,
        "{v}"
    );
    assert!(
        v["max_kinetic_energy"].as_f64().unwrap()
            <= v["initial_mechanical_energy"].as_f64().unwrap()
    );
    if std::path::Path::new("/proc/self/status").exists() {
        assert!(v["peak_rss_kb"].as_u64().unwrap() > 0, "{v}");
    }
}

#[test]
fn soak_reports_a_body_that_leaves_the_ground() {
    let scene = std::env::temp_dir().join(format!("impact-soak-{}.ron", std::process::id()));
    std::fs::write(
        &scene,
        r#"Scene(name: "thrown", dt: 0.016666668, steps: 1, broad_phase: SweepAndPrune,
        effects: [Gravity(0.0, -9.81, 0.0), Contact()],
        bodies: [
            Body(shape: Box(half_extents: (5.0, 0.5, 5.0)), position: (0.0, -0.5, 0.0), kind: Static),
            Body(shape: Sphere(radius: 0.5), position: (0.0, 0.5, 0.0)),
            Body(shape: Sphere(radius: 0.5), position: (2.0, 0.5, 0.0), velocity: (20.0, 0.0, 0.0)),
        ])"#,
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_impact"))
        .args(["soak", &scene.display().to_string(), "--steps", "120"])
        .output()
        .unwrap();
    let _ = std::fs::remove_file(&scene);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stdout}");
    assert!(
        stdout.contains("PROBLEM step ") && stdout.contains("body 2 left the ground's footprint"),
        "{stdout}"
    );
    assert!(
        !stdout.contains("body 1 "),
        "the resting ball stays: {stdout}"
    );
    assert!(stderr.contains("problems over 120 steps"), "{stderr}");
}
