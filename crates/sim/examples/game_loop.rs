//! A game loop around an impact world, as a game would write it: the level from a scene,
//! everything else from code; a fixed-timestep accumulator under an uneven frame rate;
//! a kinematic platform carrying a crate; a trigger volume (a sensor) counting what
//! enters it; balls spawned and removed; mouse picking by ray cast with an impulse on
//! the body picked; contact events sized by their impulse.
//!
//! ```sh
//! cargo run --release -p impact-sim --example game_loop -- --frames 600 --record target/game_loop.rec
//! cargo run --release --bin impact -- replay target/game_loop.rec
//! cargo run --release --bin impact -- replay target/game_loop.rec --from-step 400
//! ```
//!
//! With `--record FILE` every change the game makes between steps, and every pick's ray
//! cast with what it hit, goes through a [`Recorder`](impact_sim::record::Recorder),
//! which records it, so `impact replay FILE` replays the session bit for bit and checks
//! each pick's answer. `--record-from FRAME` starts the recording in the middle of the
//! game (from the world's snapshot); the recording holds a keyframe every
//! `--keyframes` steps, where `impact replay --from-step` can start.
//!
//! The run checks what a player would see (the crate rides the platform, the trigger
//! fires, nothing falls through the floor, stale handles are refused) and exits non-zero
//! when something is wrong, so the test command runs it.

#[path = "game_loop/game.rs"]
mod game;

use clap::Parser;
use impact_sim::scene::BodyKind;
use impact_sim::WorldError;
use std::error::Error;
use std::path::PathBuf;

#[derive(Parser)]
#[command(about = "A 60 Hz game loop around an impact world")]
struct Args {
    /// Rendered frames to run (at an uneven 50–144 Hz frame rate).
    #[arg(long, default_value_t = 900)]
    frames: u32,
    /// Record the session (every edit, pick and step) to this file, for `impact replay`.
    #[arg(long)]
    record: Option<PathBuf>,
    /// With --record: start recording at this frame (mid-game, from a snapshot).
    #[arg(long, default_value_t = 0, requires = "record")]
    record_from: u32,
    /// With --record: a keyframe snapshot every this many steps (0: none).
    #[arg(long, default_value_t = 300, requires = "record")]
    keyframes: u64,
}

fn main() -> Result<(), Box<dyn Error>> {
    let args = Args::parse();
    let mut game = game::Game::new()?;
    let mut crate_travel = (f32::INFINITY, f32::NEG_INFINITY);
    let mut lowest = f32::INFINITY;
    for frame in 0..args.frames {
        if let Some(path) = args.record.as_ref().filter(|_| frame == args.record_from) {
            game.record_to(path, args.keyframes)?;
        }
        game.frame(frame)?;
        // Where the crate went while it rode the platform (each click makes it hop, and
        // after many hops it may land off the edge: that is the physics, not a fault).
        let at = game.world.get(game.crate_id)?.pose().translation;
        if at.y > 1.0 {
            crate_travel = (crate_travel.0.min(at.x), crate_travel.1.max(at.x));
        }
        for (_, body) in game.world.bodies() {
            if body.kind() == BodyKind::Dynamic {
                lowest = lowest.min(body.pose().translation.y);
            }
        }
    }
    game.finish_recording()?;
    let world = &game.world;
    println!(
        "{} frames, {} steps, {} bodies; crate (user data {}) rode x in [{:.2}, {:.2}] m on the platform; \
         trigger: {} entered, {} left; {} balls removed, {} clicks on the crate; \
         loudest impact {:.2} N·s; lowest body centre {:.3} m",
        args.frames,
        world.steps(),
        world.body_count(),
        world.get(game.crate_id)?.user_data(),
        crate_travel.0,
        crate_travel.1,
        game.entered,
        game.left,
        game.removed.len(),
        game.picked,
        game.loudest,
        lowest,
    );
    let long_run = world.steps() >= 480;
    let mut problems = Vec::new();
    if long_run && crate_travel.1 - crate_travel.0 < 1.0 {
        problems.push(format!(
            "the platform did not carry the crate (x in [{:.2}, {:.2}] on it)",
            crate_travel.0, crate_travel.1
        ));
    }
    if long_run && game.entered == 0 {
        problems.push("no ball entered the trigger".to_string());
    }
    if long_run && game.picked == 0 {
        problems.push("no click picked the crate".to_string());
    }
    if lowest < 0.0 {
        problems.push(format!("a body fell through the floor (y = {lowest})"));
    }
    if let Some(&stale) = game.removed.first() {
        if !matches!(world.get(stale), Err(WorldError::StaleHandle(_))) {
            problems.push(format!("the removed ball {stale} is still reachable"));
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(problems.join("; ").into())
    }
}
