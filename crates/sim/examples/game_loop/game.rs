//! The game of the game-loop example: its world, its fixed-step update and its frames,
//! with or without a recorder. Shared by the example and by the recording benchmark
//! (`benches/record.rs`), which times the same session recorded and not.

use glam::Vec3;
use impact_narrow::{Pose, Ray};
use impact_sim::record::{Edit, Recorder};
use impact_sim::scene::{BodyDesc, BodyKind, Scene, ShapeDesc};
use impact_sim::{BodyId, ContactEventKind, QueryFilter, World};
use std::error::Error;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// The level: the settings and the static geometry a level file would hold.
const LEVEL: &str = r#"Scene(
    dt: 0.016666668, substeps: 4, steps: 0, broad_phase: DynamicBvh,
    effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.8), Sleeping(), Continuous()],
    bodies: [Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0), kind: Static)],
)"#;

/// The rendered frame times the loop sees, in seconds: an uneven display, cycled.
const FRAME_TIMES: [f32; 5] = [1.0 / 144.0, 1.0 / 60.0, 1.0 / 50.0, 1.0 / 75.0, 1.0 / 60.0];
/// Steps one frame may run at most, so a slow frame cannot spiral.
const MAX_STEPS_PER_FRAME: u32 = 4;

/// The game's state around its world.
pub struct Game {
    /// The world.
    pub world: World,
    /// The kinematic platform.
    pub platform: BodyId,
    /// The crate riding it.
    pub crate_id: BodyId,
    /// The sensor balls roll into.
    pub trigger: BodyId,
    /// The live balls and the step each was spawned at.
    pub balls: Vec<(BodyId, u64)>,
    /// Bodies that entered and left the trigger.
    pub entered: u32,
    /// See `entered`.
    pub left: u32,
    /// The largest normal impulse of a contact's first step, N·s.
    pub loudest: f32,
    /// Clicks that picked a dynamic body.
    pub picked: u32,
    /// The balls removed, in order.
    pub removed: Vec<BodyId>,
    recorder: Option<Recorder<Box<dyn Write>>>,
    accumulator: f32,
}

impl Game {
    /// The level with the platform, the crate on it and the trigger beside it.
    pub fn new() -> Result<Game, Box<dyn Error>> {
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
            accumulator: 0.0,
        })
    }

    /// Records the session from now on to `path`, with a keyframe every `keyframes`
    /// steps (0: none).
    pub fn record_to(&mut self, path: &Path, keyframes: u64) -> Result<(), Box<dyn Error>> {
        self.record_into(Box::new(BufWriter::new(File::create(path)?)), keyframes)
    }

    /// Records the session from now on into `out` (a buffered file, or memory).
    pub fn record_into(
        &mut self,
        out: Box<dyn Write>,
        keyframes: u64,
    ) -> Result<(), Box<dyn Error>> {
        let mut recorder = Recorder::from_world(out, &self.world)?;
        // Once a second of play: a flush per step would cost more than the step, and a
        // crash loses at most the last second.
        recorder.set_flush_interval(60);
        recorder.set_keyframe_interval(keyframes);
        self.recorder = Some(recorder);
        Ok(())
    }

    /// Closes the recording, if there is one.
    pub fn finish_recording(&mut self) -> Result<(), Box<dyn Error>> {
        if let Some(recorder) = self.recorder.take() {
            recorder.finish()?;
        }
        Ok(())
    }

    /// Makes a change to the world, through the recorder when there is one.
    fn edit(&mut self, edit: Edit) -> Result<Option<BodyId>, Box<dyn Error>> {
        Ok(match &mut self.recorder {
            Some(recorder) => recorder.apply(&mut self.world, &edit)?,
            None => edit.apply(&mut self.world)?,
        })
    }

    /// One rendered frame (`frame` counts them): the fixed steps its time allows, and
    /// every 90th frame a click on the crate.
    pub fn frame(&mut self, frame: u32) -> Result<(), Box<dyn Error>> {
        let dt = self.world.config().dt;
        self.accumulator += FRAME_TIMES[frame as usize % FRAME_TIMES.len()];
        let mut steps = 0;
        while self.accumulator >= dt && steps < MAX_STEPS_PER_FRAME {
            self.fixed_update()?;
            self.accumulator -= dt;
            steps += 1;
        }
        if steps == MAX_STEPS_PER_FRAME {
            self.accumulator = self.accumulator.min(dt);
        }
        if frame % 90 == 45 {
            // The player clicks on the crate.
            let at = self.world.get(self.crate_id)?.pose().translation;
            self.click(at)?;
        }
        Ok(())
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

    /// A click: a ray from the camera through the cursor (through the recorder when
    /// there is one, so that the recording holds the pick and what it hit); a dynamic
    /// body hit gets an upward push at the hit point (a 1 m/s hop).
    fn click(&mut self, cursor: Vec3) -> Result<(), Box<dyn Error>> {
        let eye = Vec3::new(0.0, 8.0, 12.0);
        let ray = Ray::new(eye, cursor - eye);
        // The sensor is not something a player can click.
        let exclude = [self.trigger];
        let filter = QueryFilter {
            exclude: &exclude,
            ..Default::default()
        };
        let hit = match &mut self.recorder {
            Some(recorder) => recorder.cast_ray(&self.world, &ray, 1.0e3, &filter)?,
            None => self.world.cast_ray(&ray, 1.0e3, &filter),
        };
        if let Some(hit) = hit {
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
