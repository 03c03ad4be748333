//! `impact replay FILE [--partial] [--from-step N] [--detect-only [--pairs] [--json]]`.

use impact_sim::record::{Answer, Divergence, RecordError, Recording, Verdict};
use impact_sim::World;
use serde::Serialize;
use std::fmt::Write;
use std::path::PathBuf;

/// Arguments of `impact replay`.
#[derive(clap::Args)]
pub struct Args {
    /// The recording (written by `impact run SCENE --record FILE`).
    file: PathBuf,
    /// Feed the recorded poses through collision detection alone (broad and narrow
    /// phase, no solver) and print per-step pairs and contacts.
    #[arg(long)]
    detect_only: bool,
    /// With --detect-only: list every pair with a manifold under its step.
    #[arg(long, requires = "detect_only")]
    pairs: bool,
    /// With --detect-only: print every step's pairs as one JSON object.
    #[arg(long, requires = "detect_only")]
    json: bool,
    /// Accept a recording without its end marker (its process was killed): replay it up
    /// to its last complete step.
    #[arg(long)]
    partial: bool,
    /// Start from the last keyframe at or before this step (a live session recorded
    /// with keyframes; from the start where there is none) and check every step after it.
    #[arg(long, conflicts_with = "detect_only")]
    from_step: Option<usize>,
}

/// Bodies listed in a divergence report before the rest are counted.
const SHOWN_BODIES: usize = 20;

/// Runs `impact replay`.
pub fn replay(args: &Args) -> Result<(), String> {
    let name = args.file.display().to_string();
    let loaded = if args.partial {
        Recording::load_partial(&args.file)
    } else {
        Recording::load(&args.file)
    };
    let recording = loaded.map_err(|e| match e {
        RecordError::Unfinished { .. } => {
            format!("{name}: {e}; `impact replay --partial {name}` replays them")
        }
        e => format!("{name}: {e}"),
    })?;
    if !recording.is_finished() {
        eprintln!(
            "{name}: no end marker (the recorder did not finish): {} complete steps",
            recording.steps()
        );
    }
    if args.detect_only {
        return detect_only(&recording, args, &name);
    }
    let from = args.from_step.unwrap_or(0);
    let start = recording.start_frame(from);
    let steps = recording.steps().saturating_sub(start);
    let bar = crate::progress(steps as u32, &recording.scene().name);
    let verdict = recording
        .replay_from(from, |_| bar.inc(1))
        .map_err(|e| format!("{name}: {e}"))?;
    bar.finish_and_clear();
    match verdict {
        Verdict::Match { steps } => {
            let mut calls = Vec::new();
            if !recording.edits().is_empty() {
                calls.push(format!("{} edits", recording.edits().len()));
            }
            let queries = recording.queries().len();
            if queries > 0 {
                let unchecked = match recording.unchecked_queries() {
                    0 => String::new(),
                    n => format!(
                        " ({n} not checked: their filter had a predicate, or their shape is not stored)"
                    ),
                };
                calls.push(format!("{queries} queries{unchecked}"));
            }
            let calls = match calls.len() {
                0 => String::new(),
                _ => format!(" with {}", calls.join(" and ")),
            };
            let origin = match (args.from_step, start) {
                (None, _) => String::new(),
                (Some(_), 0) => " from the start (no keyframe before that step)".into(),
                (Some(_), k) => format!(" from the keyframe at step {k}"),
            };
            println!(
                "OK: {steps} steps of {} bodies{calls}{origin} replayed bit for bit ({name})",
                recording.body_count()
            );
            Ok(())
        }
        Verdict::Diverged(d) => {
            print!("{}", describe(&d));
            Err(format!("{name}: the replay differs from step {}", d.step))
        }
    }
}

/// The report of a divergence: the step, the hashes, then each body and field.
fn describe(d: &Divergence) -> String {
    let mut out = String::new();
    if let Some(q) = &d.query {
        let r = &q.recorded;
        let _ = writeln!(
            out,
            "DIFFERS at query {} before step {}: {} answered differently on the same state (hash {:016x})",
            r.index,
            d.step,
            r.call.name(),
            d.replayed_hash
        );
        let _ = writeln!(out, "  query     {:?}", r.call.query);
        let _ = writeln!(out, "  recorded  {}", answer(&r.call.answer));
        let _ = writeln!(out, "  replayed  {}", answer(&q.replayed));
        last_edit(&mut out, d);
        return out;
    }
    let what = if d.step == 0 {
        "the initial state".to_string()
    } else {
        format!("step {}", d.step)
    };
    let _ = writeln!(
        out,
        "DIFFERS at {what}: state hash recorded {:016x}, replayed {:016x}",
        d.recorded_hash, d.replayed_hash
    );
    if d.bodies.is_empty() {
        let _ = writeln!(
            out,
            "hash differs, poses identical: a velocity or sleep flag differs (velocities are \
             recorded only for the initial state), or the recorded hash was altered"
        );
    }
    for b in d.bodies.iter().take(SHOWN_BODIES) {
        for f in &b.fields {
            let _ = writeln!(
                out,
                "  body {:>6}  {:<20} recorded {:>14e} ({:08x})  replayed {:>14e} ({:08x})",
                b.body.index(),
                f.field,
                f.recorded,
                f.recorded.to_bits(),
                f.replayed,
                f.replayed.to_bits()
            );
        }
    }
    last_edit(&mut out, d);
    if d.bodies.len() > SHOWN_BODIES {
        let _ = writeln!(
            out,
            "  ... and {} more bodies",
            d.bodies.len() - SHOWN_BODIES
        );
    }
    out
}

fn last_edit(out: &mut String, d: &Divergence) {
    if let Some(e) = &d.last_edit {
        let _ = writeln!(
            out,
            "  last edit before it: {} (call {} before step {}) {:?}",
            e.edit.name(),
            e.index,
            e.step,
            e.edit
        );
    }
}

/// A query's answer with every float's bits: the bodies, `t`, points and normals.
fn answer(a: &Answer) -> String {
    let hit = |body: impact_sim::BodyId, t: f32, p: glam::Vec3, n: glam::Vec3| {
        let bits = |v: glam::Vec3| v.to_array().map(f32::to_bits);
        format!(
            "body {body} t {t:e} ({:08x}) point {p} {:08x?} normal {n} {:08x?}",
            t.to_bits(),
            bits(p),
            bits(n)
        )
    };
    match a {
        Answer::Hit(None) | Answer::ShapeHit(None) => "no hit".into(),
        Answer::Hit(Some(h)) => hit(h.body, h.t, h.point, h.normal),
        Answer::ShapeHit(Some(h)) => hit(h.body, h.t, h.point, h.normal),
        Answer::Hits(hits) => format!(
            "{} hits: {}",
            hits.len(),
            hits.iter()
                .map(|h| hit(h.body, h.t, h.point, h.normal))
                .collect::<Vec<_>>()
                .join("; ")
        ),
        Answer::Bodies(ids) => format!("{} bodies: {ids:?}", ids.len()),
    }
}

/// One pair with a manifold in a detect-only frame.
#[derive(Serialize)]
struct DetectedPair {
    a: u32,
    b: u32,
    /// Manifold points (within the scene's margin).
    points: usize,
    /// Points at or below zero distance.
    touching_points: usize,
    /// Smallest signed distance of the manifold, m.
    min_distance: f32,
}

/// One frame of `--detect-only`.
#[derive(Serialize)]
struct DetectedFrame {
    /// 0: the initial state; `k`: after step `k`.
    step: usize,
    candidate_pairs: usize,
    touching_pairs: usize,
    contact_points: usize,
    max_penetration: f32,
    pairs: Vec<DetectedPair>,
}

fn detected_frame(step: usize, world: &World) -> DetectedFrame {
    let r = world.report();
    let pairs = world
        .contacts()
        .map(|(a, b, m)| DetectedPair {
            a: a.index(),
            b: b.index(),
            points: m.points.len(),
            touching_points: m.points.iter().filter(|p| p.distance <= 0.0).count(),
            min_distance: m
                .points
                .iter()
                .map(|p| p.distance)
                .min_by(f32::total_cmp)
                .unwrap_or(0.0),
        })
        .collect();
    DetectedFrame {
        step,
        candidate_pairs: r.candidate_pairs,
        touching_pairs: r.touching_pairs,
        contact_points: r.contact_points,
        max_penetration: r.max_penetration,
        pairs,
    }
}

fn detect_only(recording: &Recording, args: &Args, name: &str) -> Result<(), String> {
    let bar = crate::progress(recording.steps() as u32 + 1, &recording.scene().name);
    let mut frames = Vec::new();
    let mut table = String::new();
    let _ = writeln!(
        table,
        "{:>6} {:>10} {:>9} {:>9} {:>7} {:>12}",
        "step", "candidates", "manifolds", "touching", "points", "deepest (m)"
    );
    recording
        .detect(|step, world| {
            let f = detected_frame(step, world);
            if args.json {
                frames.push(f);
            } else {
                let _ = writeln!(
                    table,
                    "{:>6} {:>10} {:>9} {:>9} {:>7} {:>12.6}",
                    f.step,
                    f.candidate_pairs,
                    f.pairs.len(),
                    f.touching_pairs,
                    f.contact_points,
                    f.max_penetration
                );
                if args.pairs {
                    for p in &f.pairs {
                        let _ = writeln!(
                            table,
                            "{:>13} {:>6} - {:<6} points {} touching {} min distance {:.6}",
                            "", p.a, p.b, p.points, p.touching_points, p.min_distance
                        );
                    }
                }
            }
            bar.inc(1);
        })
        .map_err(|e| format!("{name}: {e}"))?;
    bar.finish_and_clear();
    if args.json {
        let doc = serde_json::json!({
            "scene": recording.scene().name,
            "bodies": recording.body_count(),
            "frames": frames,
        });
        println!(
            "{}",
            serde_json::to_string(&doc).map_err(|e| e.to_string())?
        );
    } else {
        print!("{table}");
    }
    Ok(())
}
