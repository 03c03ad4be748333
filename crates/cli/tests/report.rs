//! `impact report accuracy --quick -o DIR` writes the report and its plots;
//! `impact report bvh-volumes --quick -o DIR` its section 5 alone.

use std::path::PathBuf;
use std::process::Command;

/// Runs `impact report KIND --quick -o DIR` into a fresh temporary DIR, which it returns.
fn quick_report(kind: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("impact-cli-{kind}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_impact"))
        .args(["report", kind, "--quick", "-o"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    dir
}

#[test]
fn report_accuracy_quick_writes_markdown_and_plots() {
    let dir = quick_report("accuracy");
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.starts_with("# What accuracy costs"));
    assert!(md.contains("--quick"));
    for svg in [
        "volumes_pareto.svg",
        "broad_scaling.svg",
        "broad_sweeps.svg",
        "sim_solver.svg",
        "sim_shift.svg",
        "bvh_volumes_model.svg",
    ] {
        let text = std::fs::read_to_string(dir.join(svg)).unwrap();
        assert!(text.contains("<svg"), "{svg}");
        assert!(md.contains(&format!("]({svg})")), "{svg} not embedded");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn report_bvh_volumes_quick_writes_its_table_and_plot() {
    let dir = quick_report("bvh-volumes");
    let md = std::fs::read_to_string(dir.join("bvh-volumes.md")).unwrap();
    assert!(md.contains("| teapot-in-stadium ("), "{md}");
    assert!(md.contains("](bvh_volumes_model.svg)"));
    let svg = std::fs::read_to_string(dir.join("bvh_volumes_model.svg")).unwrap();
    assert!(svg.contains("<svg"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn report_without_a_kind_fails_with_usage() {
    let out = Command::new(env!("CARGO_BIN_EXE_impact"))
        .arg("report")
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("accuracy"));
}
