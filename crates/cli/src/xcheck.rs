//! The MuJoCo cross-check files: `impact export-mujoco` and `impact contacts`.

use impact_narrow::contact::Shape;
use impact_narrow::Pose;
use impact_sim::record::Recording;
use impact_sim::scene::Scene;
use impact_sim::World;
use impact_xcheck::{detect, export, XcheckScene};
use std::path::PathBuf;

/// Arguments of `impact export-mujoco`.
#[derive(clap::Args)]
pub struct ExportArgs {
    /// A scene (.ron, simulated) or a recording (its recorded poses); told apart by the
    /// file's content, not its name.
    input: PathBuf,
    /// The xcheck-scene/1 JSON file to write.
    #[arg(short, long)]
    output: PathBuf,
    /// Frames to write: the initial state and then one per step (default: 100 for a
    /// scene, every recorded frame for a recording; a recording gives at most its own).
    #[arg(long)]
    frames: Option<u32>,
}

/// Frames `export-mujoco` simulates from a scene unless told otherwise.
const DEFAULT_SCENE_FRAMES: u32 = 100;

fn shapes(world: &World) -> Vec<Shape> {
    world.bodies().map(|(_, b)| b.shape().clone()).collect()
}

/// Runs `impact export-mujoco`.
pub fn export_mujoco(args: &ExportArgs) -> Result<(), String> {
    let name = args.input.display().to_string();
    let bytes = std::fs::read(&args.input).map_err(|e| format!("{name}: {e}"))?;
    let (label, shapes, frames) = if Recording::is_recording(&bytes) {
        let rec = Recording::from_bytes(&bytes).map_err(|e| format!("{name}: {e}"))?;
        let world = rec.world().map_err(|e| format!("{name}: {e}"))?;
        if (1..=rec.steps()).any(|f| rec.frame_ids(f) != rec.frame_ids(0)) {
            return Err(format!(
                "{name}: bodies were added or removed during this live session; an xcheck scene has a fixed set of bodies"
            ));
        }
        let count = args
            .frames
            .map_or(rec.steps() + 1, |n| (n as usize).min(rec.steps() + 1));
        let frames = (0..count)
            .map(|f| {
                (0..rec.body_count())
                    .map(|b| rec.pose(f, b))
                    .collect::<Result<Vec<_>, _>>()
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| format!("{name}: {e}"))?;
        (rec.scene().name.clone(), shapes(&world), frames)
    } else {
        let text = String::from_utf8(bytes).map_err(|_| {
            format!("{name}: neither a recording (no IMPACTRC magic) nor a RON scene (not UTF-8)")
        })?;
        let scene = Scene::from_ron_str(&text, &name).map_err(|e| e.to_string())?;
        let mut world = World::from_scene(&scene).map_err(|e| format!("{name}: {e}"))?;
        let count = args.frames.unwrap_or(DEFAULT_SCENE_FRAMES);
        let poses = |w: &World| w.bodies().map(|(_, b)| b.pose()).collect::<Vec<Pose>>();
        let bar = crate::progress(count, &scene.name);
        let mut frames = Vec::with_capacity(count as usize);
        for f in 0..count {
            if f > 0 {
                world.step().map_err(|e| format!("{name}: {e}"))?;
            }
            frames.push(poses(&world));
            bar.inc(1);
        }
        bar.finish_and_clear();
        (scene.name.clone(), shapes(&world), frames)
    };
    let doc = export(&shapes, &frames).map_err(|e| format!("{name}: {e}"))?;
    let out = args.output.display().to_string();
    std::fs::write(&args.output, doc.to_json()).map_err(|e| format!("{out}: {e}"))?;
    eprintln!(
        "wrote {out}: {label}, {} bodies{}, {} frames",
        doc.bodies.len(),
        if doc.ground.is_some() {
            " + ground"
        } else {
            ""
        },
        doc.frames.len()
    );
    Ok(())
}

/// Arguments of `impact contacts`.
#[derive(clap::Args)]
pub struct ContactsArgs {
    /// Any xcheck-scene/1 JSON file.
    scene: PathBuf,
    /// The xcheck-result/1 JSON file to write.
    #[arg(short, long)]
    output: PathBuf,
}

/// Runs `impact contacts`.
pub fn contacts(args: &ContactsArgs) -> Result<(), String> {
    let name = args.scene.display().to_string();
    let text = std::fs::read_to_string(&args.scene).map_err(|e| format!("{name}: {e}"))?;
    let scene = XcheckScene::from_json(&text).map_err(|e| format!("{name}: {e}"))?;
    let result = detect(&scene).map_err(|e| format!("{name}: {e}"))?;
    let out = args.output.display().to_string();
    std::fs::write(&args.output, result.to_json()).map_err(|e| format!("{out}: {e}"))?;
    let pairs: usize = result.frames.iter().map(|f| f.pairs.len()).sum();
    let ncon: u64 = result.frames.iter().map(|f| f.ncon).sum();
    eprintln!(
        "wrote {out}: {} bodies, {} frames, {pairs} touching pairs, {ncon} contacts",
        scene.bodies.len(),
        scene.frames.len()
    );
    Ok(())
}
