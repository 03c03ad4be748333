//! `cargo run -p impact-xcheck --example contacts -- XCHECK_SCENE -o FILE`: reads any
//! `xcheck-scene/1` file, runs our collision detection on every frame and writes
//! `xcheck-result/1`: what `impact contacts` does, kept so that `tests/mujoco/run.sh`
//! builds only this crate.

use clap::Parser;
use impact_xcheck::{detect, XcheckScene};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Our collision detection on an `xcheck-scene/1` file.
#[derive(Parser)]
#[command(about = "Writes our xcheck-result/1 for an xcheck-scene/1 file")]
struct Args {
    /// The `xcheck-scene/1` file to read.
    scene: PathBuf,
    /// Where to write the `xcheck-result/1` file.
    #[arg(short = 'o')]
    out: PathBuf,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let (scene_path, out_path) = (args.scene.display(), args.out.display());
    let run = || -> Result<String, String> {
        let text =
            std::fs::read_to_string(&args.scene).map_err(|e| format!("{scene_path}: {e}"))?;
        let scene = XcheckScene::from_json(&text).map_err(|e| format!("{scene_path}: {e}"))?;
        let start = Instant::now();
        let result = detect(&scene).map_err(|e| format!("{scene_path}: {e}"))?;
        let seconds = start.elapsed().as_secs_f64();
        std::fs::write(&args.out, result.to_json()).map_err(|e| format!("{out_path}: {e}"))?;
        let pairs: usize = result.frames.iter().map(|f| f.pairs.len()).sum();
        let ncon: u64 = result.frames.iter().map(|f| f.ncon).sum();
        Ok(format!(
            "{scene_path}: {} bodies, {} frames, {pairs} touching pairs, {ncon} contacts, {:.1} ms",
            scene.bodies.len(),
            scene.frames.len(),
            seconds * 1e3
        ))
    };
    match run() {
        Ok(summary) => {
            eprintln!("{summary}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
