//! A game loop around an impact world, as a game would write it: the level from a scene,
//! everything else from code; a fixed-timestep accumulator under an uneven frame rate;
//! a kinematic platform carrying a crate; a trigger volume (a sensor) counting what
//! enters it; balls spawned and removed; mouse picking by ray cast with an impulse on
//! the body picked; contact events sized by their impulse.
//!
//! ```sh
//! cargo run --release -p impact-sim --example game_loop -- --frames 600 --record target/game_loop.rec
//! cargo run --release --bin impact -- replay target/game_loop.rec
//! ```
//!
//! With `--record FILE` every change the game makes between steps goes through a
//! [`Recorder`], which records it, so `impact replay FILE` replays the session bit for bit.
//!
//! The run checks what a player would see (the crate rides the platform, the trigger
//! fires, nothing falls through the floor, stale handles are refused) and exits non-zero
//! when something is wrong, so the test command runs it.

use clap::Parser;
use glam::Vec3;
use impact_narrow::{Pose, Ray};
use impact_sim::record::{Edit, Recorder};
use impact_sim::scene::{BodyDesc, BodyKind, Scene, ShapeDesc};
use impact_sim::{BodyId, ContactEventKind, QueryFilter, World, WorldError};
use std::error::Error;
use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;

/// The level: the settings and the static geometry a level file would hold.
const LEVEL: &str = r#"Scene(
    dt: 0.016666668, substeps: 4, steps: 0, broad_phase: DynamicBvh,
    effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.8), Sleeping(), Continuous()],
    bodies: [Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0), kind: Static)],
)"#;

#[derive(Parser)]
#[command(about = "A 60 Hz game loop around an impact world")]
struct Args {
    /// Rendered frames to run (at an uneven 50–144 Hz frame rate).
    #[arg(long, default_value_t = 900)]
    frames: u32,
    /// Record the session (every edit and step) to this file, for `impact replay`.
    #[arg(long)]
    record: Option<PathBuf>,
}

/// The rendered frame times the loop sees, in seconds: an uneven display, cycled.
const FRAME_TIMES: [f32; 5] = [1.0 / 144.0, 1.0 / 60.0, 1.0 / 50.0, 1.0 / 75.0, 1.0 / 60.0];
/// Steps one frame may run at most, so a slow frame cannot spiral.
const MAX_STEPS_PER_FRAME: u32 = 4;

struct Game {
    world: World,
    platform: BodyId,
    crate_id: BodyId,
    trigger: BodyId,
    balls: Vec<(BodyId, u64)>,
    entered: u32,
    left: u32,
    loudest: f32,
    picked: u32,
    removed: Vec<BodyId>,
    recorder: Option<Recorder<BufWriter<File>>>,
}

impl Game {
    fn new() -> Result<Game, Box<dyn Error>> {
        let mut world = World::from_scene(&Scene::from_ron_str(LEVEL, "level.ron")?)?;
        let slab = ShapeDesc::Box {
            half_extents: Vec3::new(2.0, 0.25, 2.0),
        };
        let platform = world.add_body(&BodyDesc {
            kind: BodyKind::Kinematic,
            ..BodyDesc::new(slab, Vec3::new(0.0, 1.0, 0.0))
        })?;
        let crate_shape = ShapeDesc::Box {
            half_extents: Vec3::splat(0.4),
        };
        let crate_id = world.add_body(&BodyDesc {
            user_data: 7,
            ..BodyDesc::new(crate_shape, Vec3::new(0.0, 1.66, 0.0))
        })?;
        // A pit-shaped trigger beside the platform: balls rolling into it are collected.
        let zone = ShapeDesc::Box {
            half_extents: Vec3::new(1.5, 0.5, 1.5),
        };
        let trigger = world.add_body(&BodyDesc {
            kind: BodyKind::Static,
            sensor: true,
            ..BodyDesc::new(zone, Vec3::new(6.0, 0.5, 0.0))
        })?;
        Ok(Game {
            world,
            platform,
            crate_id,
            trigger,
            balls: Vec::new(),
            entered: 0,
            left: 0,
            loudest: 0.0,
            picked: 0,
            removed: Vec::new(),
            recorder: None,
        })
    }

    /// Makes a change to the world, through the recorder when there is one.
    fn edit(&mut self, edit: Edit) -> Result<Option<BodyId>, Box<dyn Error>> {
        Ok(match &mut self.recorder {
            Some(recorder) => recorder.apply(&mut self.world, &edit)?,
            None => edit.apply(&mut self.world)?,
        })
    }

    /// The game's update for one fixed step: drive the platform, spawn, then step and
    /// read the events.
    fn fixed_update(&mut self) -> Result<(), Box<dyn Error>> {
        let step = self.world.steps();
        let t = (step + 1) as f32 * self.world.config().dt;
        // The platform slides along x, 1.5 m either way, once every 4 s.
        let x = 1.5 * (std::f32::consts::TAU * t / 4.0).sin();
        self.edit(Edit::SetKinematicTarget(
            self.platform,
            Pose::from_translation(Vec3::new(x, 1.0, 0.0)),
        ))?;
        if step.is_multiple_of(45) {
            // A ball dropped to roll towards the trigger.
            let lane = (step / 45 % 5) as f32 - 2.0;
            let ball = BodyDesc {
                velocity: Vec3::new(3.0, 0.0, 0.0),
                ..BodyDesc::new(
                    ShapeDesc::Sphere { radius: 0.25 },
                    Vec3::new(4.0, 0.6, lane * 0.5),
                )
            };
            if let Some(id) = self.edit(Edit::AddBody(Box::new(ball)))? {
                self.balls.push((id, step));
            }
        }
        self.world.step()?;
        if let Some(recorder) = &mut self.recorder {
            recorder.record(&self.world)?;
        }
        for e in self.world.events() {
            let touches_trigger = e.a == self.trigger || e.b == self.trigger;
            match e.kind {
                ContactEventKind::Begin if touches_trigger => self.entered += 1,
                ContactEventKind::End if touches_trigger => self.left += 1,
                ContactEventKind::Begin => self.loudest = self.loudest.max(e.normal_impulse),
                ContactEventKind::End => {}
            }
        }
        // Balls in the trigger for a while, or older than 6 s, are removed.
        let (world, trigger) = (&self.world, self.trigger);
        let mut gone = Vec::new();
        self.balls.retain(|&(id, born)| {
            let old = step - born > 360;
            let collected = world
                .contacts()
                .any(|(a, b, _)| (a == trigger && b == id) || (a == id && b == trigger))
                && step - born > 120;
            if old || collected {
                gone.push(id);
            }
            !(old || collected)
        });
        for id in gone {
            self.edit(Edit::RemoveBody(id))?;
            self.removed.push(id);
        }
        Ok(())
    }

    /// A click: a ray from the camera through the cursor; a dynamic body hit gets an
    /// upward push at the hit point (a 1 m/s hop).
    fn click(&mut self, cursor: Vec3) -> Result<(), Box<dyn Error>> {
        let eye = Vec3::new(0.0, 8.0, 12.0);
        let ray = Ray::new(eye, cursor - eye);
        // The sensor is not something a player can click.
        let exclude = [self.trigger];
        let filter = QueryFilter {
            exclude: &exclude,
            ..Default::default()
        };
        if let Some(hit) = self.world.cast_ray(&ray, 1.0e3, &filter) {
            let body = self.world.get(hit.body)?;
            if body.kind() == BodyKind::Dynamic {
                let push = Vec3::Y * 1.0 * body.mass();
                self.edit(Edit::ApplyImpulse(hit.body, push, hit.point))?;
                self.picked += 1;
            }
        }
        Ok(())
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    let args = Args::parse();
    let mut game = Game::new()?;
    if let Some(path) = &args.record {
        let out = BufWriter::new(File::create(path)?);
        let mut recorder = Recorder::from_world(out, &game.world)?;
        // Once a second of play: a flush per step would cost more than the step, and a
        // crash loses at most the last second.
        recorder.set_flush_interval(60);
        game.recorder = Some(recorder);
    }
    let dt = game.world.config().dt;
    let mut accumulator = 0.0f32;
    let mut crate_travel = (f32::INFINITY, f32::NEG_INFINITY);
    let mut lowest = f32::INFINITY;
    for frame in 0..args.frames {
        accumulator += FRAME_TIMES[frame as usize % FRAME_TIMES.len()];
        let mut steps = 0;
        while accumulator >= dt && steps < MAX_STEPS_PER_FRAME {
            game.fixed_update()?;
            accumulator -= dt;
            steps += 1;
        }
        if steps == MAX_STEPS_PER_FRAME {
            accumulator = accumulator.min(dt);
        }
        if frame % 90 == 45 {
            // The player clicks on the crate.
            let at = game.world.get(game.crate_id)?.pose().translation;
            game.click(at)?;
        }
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
    if let Some(recorder) = game.recorder.take() {
        recorder.finish()?;
    }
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
