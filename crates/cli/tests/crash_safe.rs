//! Crash-safe recordings end to end: `impact run --record` killed with SIGKILL at several
//! points leaves a file that `impact replay --partial` replays bit for bit up to its last
//! complete step, and whose bytes are a prefix of the same run's finished recording.

use impact_sim::record::Recording;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn impact() -> Command {
    Command::new(env!("CARGO_BIN_EXE_impact"))
}

fn pyramid() -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenes/pyramid.ron")
        .display()
        .to_string()
}

fn temp(tag: &str) -> PathBuf {
    std::env::temp_dir().join(format!("impact-crash-{}-{tag}", std::process::id()))
}

fn text(out: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn replay(file: &Path, partial: bool) -> (bool, String, String) {
    let mut cmd = impact();
    cmd.arg("replay").arg(file);
    if partial {
        cmd.arg("--partial");
    }
    let out = cmd.output().unwrap();
    let (stdout, stderr) = text(&out);
    (out.status.success(), stdout, stderr)
}

/// Starts an endless recorded run and kills it (SIGKILL) once the file holds at least
/// `bytes` bytes; returns the file's contents after the kill.
fn killed_run(file: &Path, bytes: u64) -> Vec<u8> {
    let mut child = impact()
        .args(["run", &pyramid(), "--steps", "4000000000", "--record"])
        .arg(file)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while std::fs::metadata(file).map_or(0, |m| m.len()) < bytes {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the recording never reached {bytes} bytes"
        );
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    std::fs::read(file).unwrap()
}

#[test]
fn recordings_killed_with_sigkill_replay_to_their_last_complete_step() {
    // The finished recording of the same run: the killed files must be its prefixes.
    let full_file = temp("full.rec");
    let out = impact()
        .args(["run", &pyramid(), "--steps", "80", "--record"])
        .arg(&full_file)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out).1);
    let full = std::fs::read(&full_file).unwrap();
    let _ = std::fs::remove_file(&full_file);
    let rec = Recording::from_bytes(&full).unwrap();
    let header = rec.pose_offset(1, 0) - 8;
    let record = rec.pose_offset(2, 0) - rec.pose_offset(1, 0);

    // Kill points: just after the header, a few steps in, tens of steps in; each wait
    // for a size that need not fall on a step boundary.
    for (i, at) in [header, header + 3 * record + 100, header + 40 * record - 1]
        .into_iter()
        .enumerate()
    {
        let file = temp(&format!("killed-{i}.rec"));
        let bytes = killed_run(&file, at as u64);
        let complete = (bytes.len() - header) / record;
        let compared = bytes.len().min(full.len() - 16);
        assert_eq!(
            bytes[..compared],
            full[..compared],
            "kill point {i}: the killed file is not the finished recording's prefix"
        );

        let (ok, _, err) = replay(&file, false);
        assert!(
            !ok && err.contains("no end marker") && err.contains("--partial"),
            "kill point {i}: {err}"
        );
        let (ok, out, err) = replay(&file, true);
        assert!(ok, "kill point {i}: {err}");
        assert!(
            err.contains(&format!("{complete} complete steps")),
            "kill point {i}: {err}"
        );
        assert!(
            out.contains(&format!("OK: {complete} steps of 211 bodies")),
            "kill point {i}: {out}"
        );
        let partial = Recording::from_bytes_partial(&bytes).unwrap();
        assert_eq!(partial.steps(), complete);
        for frame in 0..=complete.min(rec.steps()) {
            assert_eq!(partial.frame(frame), rec.frame(frame), "frame {frame}");
        }
        let _ = std::fs::remove_file(&file);
    }
}
