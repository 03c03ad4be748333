//! Recordings: a scene, its initial state, and per step every body's pose and the
//! canonical state hash, in a compact binary file that [`Recording::replay`] re-simulates
//! bit for bit and [`Recording::detect`] runs through collision detection alone.
//!
//! # File format (version 1, all numbers little-endian)
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic [`MAGIC`] (`IMPACTRC`) |
//! | 4 | format version, u32 ([`VERSION`]) |
//! | 4 | body count `n`, u32 |
//! | 4 | scene length `L`, u32 |
//! | `L` | the scene as RON text (UTF-8), so a replay needs nothing else |
//! | 60 `n` | initial state per body: id u32; position x y z, rotation x y z w, velocity x y z, angular velocity x y z (13 × f32); sleeping u32 |
//! | 8 | state hash of the initial state, u64 |
//! | (8 + 28 `n`) per step | state hash after the step, u64; then per body position x y z and rotation x y z w (7 × f32) |
//! | 8 + 8 | end marker [`END_MAGIC`] (`IMPACTND`), then the step count, u64 |
//!
//! Floats are stored as their bits (`f32::to_bits`), so a replay compares bit for bit.
//!
//! # Live sessions (version 3)
//!
//! [`Recorder::from_world`] records a world built in code, from any moment: its header
//! holds the world's [`World::snapshot`], which a replay restores (and [`World::to_scene`]
//! for tools). Every change between steps goes through [`Recorder::apply`] as an
//! [`Edit`] and every query through the recorder's query methods
//! ([`Recorder::cast_ray`], [`Recorder::cast_ray_all`], [`Recorder::overlap_shape`],
//! [`Recorder::cast_shape`]) as a [`QueryCall`] with its answer; each step record starts
//! with that step's calls (count, then tag and bit-exact payload each) and holds every
//! body's handle and whole state, and every `k`-th one a keyframe snapshot
//! ([`Recorder::set_keyframe_interval`]). [`Recording::replay`] makes the same edits and
//! asks the same queries before the same steps, checking each answer (except where a
//! query's filter had a predicate, which cannot be stored); [`Recording::replay_from`]
//! starts at a keyframe. A [`Divergence`] names the last edit before it, or the query
//! that answered differently. Version 2 files (edits only, poses only, from the scene)
//! still replay. `docs/recording.md` has the layout and the tags.
//!
//! # Crash safety
//!
//! Step records have a fixed size, so every prefix of a file holds whole steps followed by
//! at most one torn one. The recorder flushes its writer after the header and after every
//! step ([`Recorder::set_flush_interval`] makes that every `k` steps), so a process killed
//! at any moment leaves every flushed step on disk: [`Recording::from_bytes_partial`]
//! reads such a file, without its end marker, up to its last complete step.
//! Velocities are stored only for the initial state: the hash covers them at every step,
//! and storing them would nearly double the file (52 instead of 28 bytes per body and
//! step) for a diagnosis the next step's poses give anyway.
//!
//! ```
//! use impact_sim::record::{Recorder, Recording, Verdict};
//! use impact_sim::{scene::Scene, World};
//! let scene = Scene::from_ron_str(r#"Scene(dt: 0.01, steps: 10, broad_phase: BruteForce,
//!     effects: [Gravity(0.0, -9.81, 0.0), Contact()],
//!     bodies: [Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0), kind: Static),
//!              Body(shape: Sphere(radius: 0.5), position: (0.0, 0.6, 0.0))])"#, "inline").unwrap();
//! let mut world = World::from_scene(&scene).unwrap();
//! let mut recorder = Recorder::new(Vec::new(), &scene, &world).unwrap();
//! for _ in 0..10 {
//!     world.step().unwrap();
//!     recorder.record(&world).unwrap();
//! }
//! let bytes = recorder.finish().unwrap();
//! assert_eq!(bytes.len(), Recording::file_size(&scene.to_ron_string(), 2, 10));
//!
//! let recording = Recording::from_bytes(&bytes).unwrap();
//! assert_eq!((recording.body_count(), recording.steps()), (2, 10));
//! assert_eq!(recording.hash(10), world.state_hash());
//! assert_eq!(recording.replay(|_| {}).unwrap(), Verdict::Match { steps: 10 });
//!
//! // A flipped bit is found, with the step and the body.
//! let mut tampered = bytes.clone();
//! let at = recording.pose_offset(4, 1) + 4; // step 4, body 1, position.y
//! tampered[at] ^= 1;
//! let Verdict::Diverged(d) = Recording::from_bytes(&tampered).unwrap().replay(|_| {}).unwrap() else {
//!     panic!("a tampered recording must not replay")
//! };
//! assert_eq!((d.step, d.bodies[0].body.index(), d.bodies[0].fields[0].field), (4, 1, "position.y"));
//! ```

use crate::body::{Body, BodyId};
use crate::edit::put_shape_hit;
use crate::edit::{put_cast, put_ids, put_ray, put_ray_hit, put_ray_hits, put_shape_and_pose};
pub use crate::edit::{Answer, Edit, EditError, Query, QueryCall};
use crate::query::{QueryFilter, RayHit, ShapeHit};
use crate::scene::{Scene, SceneError};
use crate::{World, WorldError};
use glam::{Quat, Vec3};
use impact_narrow::contact::Shape;
use impact_narrow::{Pose, Ray};
use std::fmt;
use std::io::Write;
use std::path::Path;

/// The first 8 bytes of every recording.
pub const MAGIC: [u8; 8] = *b"IMPACTRC";
/// The 8 bytes that close a finished recording (before the step count).
pub const END_MAGIC: [u8; 8] = *b"IMPACTND";
/// The format version of a scene's recording ([`Recorder::new`]); still read.
pub const VERSION: u32 = 1;
/// The format version of a live session's recording ([`Recorder::from_world`]): the
/// world's snapshot to start from, every edit and query between steps, per step every
/// body's handle and whole state, and keyframe snapshots.
pub const VERSION_LIVE: u32 = 3;
/// The first live-session format (still read and replayed): it started from the scene
/// and held edits but no queries, and per step the state hash and the bodies' handles
/// with their poses.
pub const VERSION_LIVE_V2: u32 = 2;

/// Bytes of one body's initial state.
const INITIAL_BYTES: usize = 4 + 13 * 4 + 4;
/// Bytes of one body's pose in a step.
const POSE_BYTES: usize = 7 * 4;
/// Bytes of one body's whole state in a version 3 record: index and generation u32,
/// position, rotation, velocity, angular velocity (13 × f32), sleeping u32.
const STATE_BYTES: usize = 8 + 13 * 4 + 4;
/// The names of a pose's numbers, in file order, then of the velocities.
const POSE_FIELDS: &[&str] = crate::hash::FIELDS.split_at(7).0;
const VELOCITY_FIELDS: &[&str] = crate::hash::FIELDS.split_at(7).1;

/// Why a recording could not be written, read or replayed.
#[derive(Debug)]
pub enum RecordError {
    /// Reading or writing failed.
    Io(std::io::Error),
    /// The state to record holds a NaN or an infinity (it is never written): the
    /// world's [`WorldError::NonFinite`], naming the steps taken, the body and the
    /// number.
    NonFinite(WorldError),
    /// [`Recorder::new`] was given a world that has already stepped: a replay starts
    /// from the scene, so the recording must too.
    NotFresh {
        /// Steps the world had taken.
        steps: u64,
    },
    /// The world no longer matches the recording: bodies were added or removed (the scene
    /// no longer describes it), or a step was taken without being recorded.
    WorldChanged {
        /// Steps taken.
        step: u64,
        /// What was wrong.
        message: String,
    },
    /// A replayed step stopped on a non-finite state (the recording's own steps never
    /// did: a recorder refuses such a state).
    Step(WorldError),
    /// The file is a recording whose recorder never finished (no end marker: the process
    /// was killed, or the disk filled). Its complete steps are readable with
    /// [`Recording::from_bytes_partial`].
    Unfinished {
        /// Complete steps in the file.
        steps: usize,
        /// Bodies per step.
        bodies: usize,
    },
    /// The file is not a (complete, uncorrupted) recording of this version.
    Format(String),
    /// The recorded scene does not load (or builds a different number of bodies).
    Scene(SceneError),
    /// An edit could not be made: refused by the world while recording (nothing is
    /// recorded), or refused on replay, or not readable.
    Edit {
        /// The step the edit came before (1 = before the first step).
        step: u64,
        /// What went wrong.
        error: EditError,
    },
}

impl fmt::Display for RecordError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RecordError::Io(e) => write!(f, "{e}"),
            RecordError::NonFinite(e) => write!(f, "{e}; not recorded"),
            RecordError::Step(e) => write!(f, "replay: {e}"),
            RecordError::NotFresh { steps } => write!(
                f,
                "a recording starts from the scene's initial state, but the world has taken {steps} steps"
            ),
            RecordError::WorldChanged { step, message } => write!(f, "step {step}: {message}"),
            RecordError::Unfinished { steps, bodies } => write!(
                f,
                "truncated recording: no end marker (the recorder did not finish); {steps} complete steps of {bodies} bodies follow the header"
            ),
            RecordError::Format(message) => write!(f, "{message}"),
            RecordError::Scene(e) => write!(f, "recorded scene: {e}"),
            RecordError::Edit { step, error } => write!(f, "edit before step {step}: {error}"),
        }
    }
}

impl std::error::Error for RecordError {}

impl From<std::io::Error> for RecordError {
    fn from(e: std::io::Error) -> Self {
        RecordError::Io(e)
    }
}

fn pose_floats(p: &Pose) -> [f32; 7] {
    let (t, q) = (p.translation, p.rotation);
    [t.x, t.y, t.z, q.x, q.y, q.z, q.w]
}

fn put_f32s(buf: &mut Vec<u8>, xs: &[f32]) {
    for x in xs {
        buf.extend_from_slice(&x.to_bits().to_le_bytes());
    }
}

/// Appends a body's whole state ([`STATE_BYTES`]); returns whether every number is
/// finite. Filled on the stack and appended once: this runs for every body every step.
fn put_state(buf: &mut Vec<u8>, id: BodyId, body: &Body) -> bool {
    let (p, v, w) = (body.pose(), body.velocity(), body.angular_velocity());
    let (t, q) = (p.translation, p.rotation);
    let xs = [
        t.x, t.y, t.z, q.x, q.y, q.z, q.w, v.x, v.y, v.z, w.x, w.y, w.z,
    ];
    let mut record = [0u8; STATE_BYTES];
    record[..4].copy_from_slice(&id.index().to_le_bytes());
    record[4..8].copy_from_slice(&id.generation().to_le_bytes());
    let mut finite = true;
    for (bytes, x) in record[8..60].chunks_exact_mut(4).zip(xs) {
        bytes.copy_from_slice(&x.to_bits().to_le_bytes());
        finite &= x.is_finite();
    }
    record[60..].copy_from_slice(&u32::from(body.is_sleeping()).to_le_bytes());
    buf.extend_from_slice(&record);
    finite
}

/// Writes a recording step by step: create it from the fresh world a scene builds
/// ([`Recorder::new`]) or from a live world at any moment ([`Recorder::from_world`]),
/// call [`Recorder::record`] after every [`World::step`], then [`Recorder::finish`].
///
/// Give it a buffered writer (`BufWriter<File>`): it writes one step at a time from
/// buffers it reuses, so recording allocates nothing per step once they have grown (a
/// keyframe's snapshot and an added body's description are the exceptions). It flushes
/// the writer after the header and after every step (see
/// [`Recorder::set_flush_interval`]), so a killed process loses no recorded step.
pub struct Recorder<W: Write> {
    out: W,
    bodies: usize,
    steps: u64,
    flush_every: u64,
    keyframe_every: u64,
    /// The world's step counter when the recording started (0 for a scene's).
    start_step: u64,
    buf: Vec<u8>,
    version: u32,
    /// The edits and queries made since the last step, encoded, and their count.
    pending: Vec<u8>,
    pending_count: u32,
}

impl<W: Write> Recorder<W> {
    /// Starts a recording of `world`, which must be `World::from_scene(scene)` before any
    /// step; writes the header, the scene and the initial state. (A world built some
    /// other way is not detected here; its replay reports the initial state as differing.)
    ///
    /// Errors: the world has stepped, a body holds a non-finite number, or writing fails.
    pub fn new(out: W, scene: &Scene, world: &World) -> Result<Recorder<W>, RecordError> {
        if world.steps() != 0 {
            return Err(RecordError::NotFresh {
                steps: world.steps(),
            });
        }
        Recorder::start(out, &scene.to_ron_string(), world, VERSION)
    }

    /// Starts a recording of a live session ([`VERSION_LIVE`]) on a world in any state,
    /// at any step: the header holds the world's [`World::snapshot`], which a replay
    /// restores (warm-start impulses and contact caches included), and its
    /// [`World::to_scene`] for tools that read the bodies' shapes. Make every change
    /// between steps through [`Recorder::apply`] and every query through the recorder's
    /// query methods ([`Recorder::cast_ray`] ...), which record them; a replay makes the
    /// same calls before the same steps and checks each query's answer.
    ///
    /// Errors: a body holds a non-finite number, or writing fails.
    pub fn from_world(out: W, world: &World) -> Result<Recorder<W>, RecordError> {
        Recorder::start(out, &world.to_scene().to_ron_string(), world, VERSION_LIVE)
    }

    fn start(
        mut out: W,
        ron: &str,
        world: &World,
        version: u32,
    ) -> Result<Recorder<W>, RecordError> {
        let hash = world.checked_state_hash().map_err(RecordError::NonFinite)?;
        let n = world.body_count();
        let too_big = |what: &str| RecordError::Format(format!("{what} does not fit in 32 bits"));
        let n32 = u32::try_from(n).map_err(|_| too_big("the body count"))?;
        let len32 = u32::try_from(ron.len()).map_err(|_| too_big("the scene's length"))?;
        let mut buf = Vec::with_capacity(20 + ron.len() + n * STATE_BYTES + 16);
        buf.extend_from_slice(&MAGIC);
        for word in [version, n32, len32] {
            buf.extend_from_slice(&word.to_le_bytes());
        }
        buf.extend_from_slice(ron.as_bytes());
        if version == VERSION_LIVE {
            let snapshot = world.snapshot();
            let len = u32::try_from(snapshot.len()).map_err(|_| too_big("the snapshot"))?;
            buf.extend_from_slice(&len.to_le_bytes());
            buf.extend_from_slice(&snapshot);
            for (id, body) in world.bodies() {
                put_state(&mut buf, id, body);
            }
        } else {
            for (id, body) in world.bodies() {
                buf.extend_from_slice(&id.index().to_le_bytes());
                put_f32s(&mut buf, &pose_floats(&body.pose()));
                put_f32s(&mut buf, &body.velocity().to_array());
                put_f32s(&mut buf, &body.angular_velocity().to_array());
                buf.extend_from_slice(&(body.is_sleeping() as u32).to_le_bytes());
            }
        }
        buf.extend_from_slice(&hash.to_le_bytes());
        if version == VERSION_LIVE {
            buf.extend_from_slice(&world.steps().to_le_bytes());
        }
        out.write_all(&buf)?;
        out.flush()?;
        buf.clear();
        buf.reserve(12 + n * STATE_BYTES);
        Ok(Recorder {
            out,
            bodies: n,
            steps: 0,
            flush_every: 1,
            keyframe_every: 0,
            start_step: world.steps(),
            buf,
            version,
            pending: Vec::new(),
            pending_count: 0,
        })
    }

    /// Checks that a call `name` may be recorded now: a live session's recording, and
    /// no unrecorded step taken.
    fn check_live(&self, world: &World, name: &str) -> Result<(), RecordError> {
        let step = self.steps + 1;
        if self.version != VERSION_LIVE {
            return Err(RecordError::WorldChanged {
                step,
                message: format!(
                    "{name}: a scene's recording holds no edits or queries (start it with Recorder::from_world)"
                ),
            });
        }
        if world.steps() != self.start_step + self.steps {
            return Err(RecordError::WorldChanged {
                step,
                message: format!(
                    "{name}: the world has taken {} steps, {} were recorded from step {}",
                    world.steps(),
                    self.steps,
                    self.start_step
                ),
            });
        }
        Ok(())
    }

    /// Makes `edit` on `world` and records it (only if the world accepts it) to be
    /// written with the next step; returns what [`Edit::apply`] returns.
    ///
    /// Errors: a scene's recording ([`Recorder::new`]) holds no edits; the world has
    /// stepped without [`Recorder::record`]; the world refuses the edit.
    pub fn apply(&mut self, world: &mut World, edit: &Edit) -> Result<Option<BodyId>, RecordError> {
        self.check_live(world, edit.name())?;
        let out = edit.apply(world).map_err(|error| RecordError::Edit {
            step: self.steps + 1,
            error,
        })?;
        edit.encode(&mut self.pending);
        self.pending_count += 1;
        Ok(out)
    }

    /// Appends a query's answer to the pending calls.
    fn push_query(&mut self, tag: u8, filter: &QueryFilter, inputs: impl FnOnce(&mut Vec<u8>)) {
        QueryCall::write(
            &mut self.pending,
            tag,
            filter,
            filter.predicate.is_some(),
            inputs,
        );
        self.pending_count += 1;
    }

    /// [`World::cast_ray`], recorded with its answer (see [`QueryCall`] for a filter
    /// with a predicate). Errors as [`Recorder::apply`]'s first two.
    pub fn cast_ray(
        &mut self,
        world: &World,
        ray: &Ray,
        max_t: f32,
        filter: &QueryFilter,
    ) -> Result<Option<RayHit>, RecordError> {
        self.check_live(world, "cast_ray")?;
        let hit = world.cast_ray(ray, max_t, filter);
        self.push_query(QueryCall::CAST_RAY, filter, |out| put_ray(out, ray, max_t));
        put_ray_hit(&mut self.pending, hit.as_ref());
        Ok(hit)
    }

    /// [`World::cast_ray_all`] into `out`, recorded with its answer. Errors as
    /// [`Recorder::cast_ray`].
    pub fn cast_ray_all(
        &mut self,
        world: &World,
        ray: &Ray,
        max_t: f32,
        filter: &QueryFilter,
        out: &mut Vec<RayHit>,
    ) -> Result<(), RecordError> {
        self.check_live(world, "cast_ray_all")?;
        world.cast_ray_all(ray, max_t, filter, out);
        self.push_query(QueryCall::CAST_RAY_ALL, filter, |o| put_ray(o, ray, max_t));
        put_ray_hits(&mut self.pending, out);
        Ok(())
    }

    /// [`World::overlap_shape`] into `out`, recorded with its answer (a convex
    /// polytope's shape is not stored: see [`Query::OverlapShape`]). Errors as
    /// [`Recorder::cast_ray`].
    pub fn overlap_shape(
        &mut self,
        world: &World,
        shape: &Shape,
        pose: &Pose,
        filter: &QueryFilter,
        out: &mut Vec<BodyId>,
    ) -> Result<(), RecordError> {
        self.check_live(world, "overlap_shape")?;
        world.overlap_shape(shape, pose, filter, out);
        self.push_query(QueryCall::OVERLAP_SHAPE, filter, |o| {
            put_shape_and_pose(o, shape, pose)
        });
        put_ids(&mut self.pending, out);
        Ok(())
    }

    /// [`World::cast_shape`], recorded with its answer. Errors as
    /// [`Recorder::cast_ray`].
    pub fn cast_shape(
        &mut self,
        world: &World,
        shape: &Shape,
        pose: &Pose,
        translation: Vec3,
        max_t: f32,
        filter: &QueryFilter,
    ) -> Result<Option<ShapeHit>, RecordError> {
        self.check_live(world, "cast_shape")?;
        let hit = world.cast_shape(shape, pose, translation, max_t, filter);
        self.push_query(QueryCall::CAST_SHAPE, filter, |o| {
            put_shape_and_pose(o, shape, pose);
            put_cast(o, translation, max_t);
        });
        put_shape_hit(&mut self.pending, hit.as_ref());
        Ok(hit)
    }

    /// Flushes the writer after every `k` recorded steps (default 1; 0: only in
    /// [`Recorder::finish`]). A process killed between flushes loses at most the steps
    /// since the last one; every step flushed stays readable.
    pub fn set_flush_interval(&mut self, k: u64) {
        self.flush_every = k;
    }

    /// In a live session's recording, stores the world's [`World::snapshot`] after every
    /// `k`-th recorded step (default 0: none), so that [`Recording::replay_from`] can
    /// start there instead of at the recording's start. Each keyframe costs a snapshot
    /// (about 200 bytes a body, allocated); a scene's recording ignores this.
    pub fn set_keyframe_interval(&mut self, k: u64) {
        self.keyframe_every = k;
    }

    /// Appends the world's state after one more step: in a scene's recording its hash
    /// and every body's pose; in a live session's, the edits and queries made since the
    /// last step, then every body's handle and whole state (and a keyframe when one is
    /// due).
    ///
    /// Errors (nothing is written): a body holds a NaN or an infinity (naming the body
    /// and field), bodies were added or removed in a scene's recording, or writing fails.
    pub fn record(&mut self, world: &World) -> Result<(), RecordError> {
        let step = self.steps + 1;
        if world.steps() != self.start_step + step {
            return Err(RecordError::WorldChanged {
                step,
                message: format!(
                    "record once after every step (the world has taken {} steps, this is record {step} from step {})",
                    world.steps(),
                    self.start_step
                ),
            });
        }
        if self.version == VERSION_LIVE {
            return self.record_live(world, step);
        }
        if world.body_count() != self.bodies {
            return Err(RecordError::WorldChanged {
                step,
                message: format!(
                    "{} bodies, the recording started with {}",
                    world.body_count(),
                    self.bodies
                ),
            });
        }
        let hash = world.checked_state_hash().map_err(RecordError::NonFinite)?;
        self.buf.clear();
        self.buf.extend_from_slice(&hash.to_le_bytes());
        for (i, (id, body)) in world.bodies().enumerate() {
            if id.index() as usize != i || id.generation() != 0 {
                return Err(RecordError::WorldChanged {
                    step,
                    message: format!("body {id} replaced body {i}"),
                });
            }
            put_f32s(&mut self.buf, &pose_floats(&body.pose()));
        }
        self.write_step(step)
    }

    fn write_step(&mut self, step: u64) -> Result<(), RecordError> {
        self.out.write_all(&self.buf)?;
        self.steps = step;
        if self.flush_every != 0 && step.is_multiple_of(self.flush_every) {
            self.out.flush()?;
        }
        Ok(())
    }

    /// A live step record: the calls before it, every body's handle and state, and the
    /// keyframe (its length, 0 for none). No state hash is computed: the states are
    /// stored whole, and the hash follows from them when the file is read.
    fn record_live(&mut self, world: &World, step: u64) -> Result<(), RecordError> {
        let too_big = || RecordError::Format("the body count does not fit in 32 bits".into());
        let n = u32::try_from(world.body_count()).map_err(|_| too_big())?;
        self.buf.clear();
        self.buf
            .extend_from_slice(&self.pending_count.to_le_bytes());
        self.buf.extend_from_slice(&self.pending);
        self.buf.extend_from_slice(&n.to_le_bytes());
        let mut finite = true;
        for (id, body) in world.bodies() {
            finite &= put_state(&mut self.buf, id, body);
        }
        if !finite {
            let error = world.checked_state_hash().err().map_or_else(
                || RecordError::Format("a non-finite state".into()),
                RecordError::NonFinite,
            );
            return Err(error);
        }
        if self.keyframe_every != 0 && step.is_multiple_of(self.keyframe_every) {
            let snapshot = world.snapshot();
            let len = u32::try_from(snapshot.len())
                .map_err(|_| RecordError::Format("a keyframe over 4 GiB".into()))?;
            self.buf.extend_from_slice(&len.to_le_bytes());
            self.buf.extend_from_slice(&snapshot);
        } else {
            self.buf.extend_from_slice(&0u32.to_le_bytes());
        }
        self.pending.clear();
        self.pending_count = 0;
        self.write_step(step)
    }

    /// Steps recorded so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Writes the end marker and flushes; returns the writer. A recording without the
    /// marker is [`RecordError::Unfinished`] to [`Recording::from_bytes`] and reads up to
    /// its last complete step with [`Recording::from_bytes_partial`].
    pub fn finish(mut self) -> Result<W, RecordError> {
        self.out.write_all(&END_MAGIC)?;
        self.out.write_all(&self.steps.to_le_bytes())?;
        self.out.flush()?;
        Ok(self.out)
    }
}

/// One body's recorded initial state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InitialBody {
    /// Its handle.
    pub id: BodyId,
    /// Position x, y, z and rotation x, y, z, w.
    pub pose: [f32; 7],
    /// Linear velocity, m/s.
    pub velocity: [f32; 3],
    /// Angular velocity, rad/s.
    pub angular_velocity: [f32; 3],
    /// Whether it was asleep.
    pub sleeping: bool,
}

/// A recording read back: the scene (and a live session's start snapshot), the initial
/// state, and per frame (0 = the initial state, `k` = after `k` steps) the state hash and
/// every body's pose (and in a live session's recording every body's whole state).
#[derive(Clone, Debug)]
pub struct Recording {
    scene: Scene,
    scene_ron: String,
    initial: Vec<InitialBody>,
    /// One per frame.
    hashes: Vec<u64>,
    /// Every frame's poses, frame-major, and the body each belongs to.
    poses: Vec<[f32; 7]>,
    ids: Vec<BodyId>,
    /// Velocities (linear, angular) and sleep flags alongside `poses`: every frame's in
    /// a live session's recording, the initial state's alone in the others.
    velocities: Vec<[f32; 6]>,
    sleeping: Vec<bool>,
    /// Where each frame's poses start in `poses`; one more than the frames.
    frame_start: Vec<usize>,
    /// The edits and queries of a live session, in order.
    edits: Vec<RecordedEdit>,
    queries: Vec<RecordedQuery>,
    /// A live session's starting snapshot, and its keyframes (frame, snapshot).
    start: Option<Vec<u8>>,
    keyframes: Vec<(usize, Vec<u8>)>,
    /// The world's step counter at frame 0.
    start_step: u64,
    version: u32,
    /// Byte offset of step 1's record in the file.
    steps_offset: usize,
    /// Whether the file ended with its end marker.
    finished: bool,
}

/// An edit read from a live session's recording.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedEdit {
    /// The step it came before (1: before the first step).
    pub step: usize,
    /// Its place among that step's calls (edits and queries), from 0.
    pub index: usize,
    /// The byte offset of its tag in the file (for tools and tests that edit files).
    pub offset: usize,
    /// The call.
    pub edit: Edit,
}

/// A query read from a live session's recording.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedQuery {
    /// The step it came before (1: before the first step).
    pub step: usize,
    /// Its place among that step's calls (edits and queries), from 0.
    pub index: usize,
    /// The byte offset of its tag in the file.
    pub offset: usize,
    /// The byte offset of its answer in the file.
    pub answer_offset: usize,
    /// The query, its filter and its answer.
    pub call: QueryCall,
}

/// Reads a file front to back, naming what is missing when it ends too soon.
struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], RecordError> {
        match self
            .at
            .checked_add(n)
            .filter(|&end| end <= self.bytes.len())
        {
            Some(end) => {
                let out = &self.bytes[self.at..end];
                self.at = end;
                Ok(out)
            }
            None => Err(RecordError::Format(format!(
                "truncated recording: {what} needs {n} bytes at byte {}, the file has {}",
                self.at,
                self.bytes.len()
            ))),
        }
    }

    fn u32(&mut self, what: &str) -> Result<u32, RecordError> {
        let b = self.take(4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn u64(&mut self, what: &str) -> Result<u64, RecordError> {
        Ok(u64_at(self.take(8, what)?))
    }

    fn f32s<const N: usize>(&mut self, what: &str) -> Result<[f32; N], RecordError> {
        let mut out = [0.0; N];
        for x in &mut out {
            *x = f32::from_bits(self.u32(what)?);
        }
        Ok(out)
    }

    /// A body's whole state ([`STATE_BYTES`]), checked finite.
    fn state(&mut self, frame: usize, body: usize) -> Result<State, RecordError> {
        let index = self.u32("a body's index")?;
        let generation = self.u32("a body's generation")?;
        let xs = self.f32s::<13>("a body's state")?;
        let sleeping = self.u32("a body's sleep flag")? != 0;
        check_finite(frame, body, "state", &xs)?;
        let mut pose = [0.0; 7];
        let mut velocity = [0.0; 6];
        pose.copy_from_slice(&xs[..7]);
        velocity.copy_from_slice(&xs[7..]);
        Ok(State {
            id: BodyId::new(index, generation),
            pose,
            velocity,
            sleeping,
        })
    }
}

/// One body's state as a live session's record holds it.
struct State {
    id: BodyId,
    pose: [f32; 7],
    velocity: [f32; 6],
    sleeping: bool,
}

fn u64_at(bytes: &[u8]) -> u64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&bytes[..8]);
    u64::from_le_bytes(b)
}

fn check_finite(frame: usize, body: usize, what: &str, xs: &[f32]) -> Result<(), RecordError> {
    if xs.iter().all(|x| x.is_finite()) {
        return Ok(());
    }
    Err(RecordError::Format(format!(
        "corrupt recording: frame {frame}, body {body}: {what} holds a non-finite number {xs:?} (a recorder never writes one)"
    )))
}

impl Recording {
    /// Reads and parses a recording file (see [`Recording::from_bytes`]).
    pub fn load(path: impl AsRef<Path>) -> Result<Recording, RecordError> {
        Recording::from_bytes(&std::fs::read(path)?)
    }

    /// Whether `bytes` start like a recording (its magic), whatever else they hold.
    pub fn is_recording(bytes: &[u8]) -> bool {
        bytes.starts_with(&MAGIC)
    }

    /// The size of a finished recording of a scene whose RON text is `scene_ron`.
    pub fn file_size(scene_ron: &str, bodies: usize, steps: usize) -> usize {
        20 + scene_ron.len() + bodies * INITIAL_BYTES + 8 + steps * (8 + bodies * POSE_BYTES) + 16
    }

    /// Parses a finished recording. The scene text is parsed here; it is built into a
    /// world (and its body count checked) by [`Recording::world`].
    ///
    /// Errors, each a message saying what and where: wrong magic or version, a file that
    /// ends early (truncated), a file without its end marker ([`RecordError::Unfinished`],
    /// with its complete steps counted), sizes that do not add up, a pose or velocity that
    /// is not finite (corrupt), a scene that does not parse.
    pub fn from_bytes(bytes: &[u8]) -> Result<Recording, RecordError> {
        Recording::parse(bytes, false)
    }

    /// Parses a recording that may lack its end marker (its recorder was killed): every
    /// complete step is read and a torn last step ignored; [`Recording::is_finished`]
    /// tells which it was. A finished file reads exactly as with
    /// [`Recording::from_bytes`]. Errors as there, except [`RecordError::Unfinished`]; a
    /// file cut inside its header or initial state is still truncated.
    pub fn from_bytes_partial(bytes: &[u8]) -> Result<Recording, RecordError> {
        Recording::parse(bytes, true)
    }

    /// Reads a file with [`Recording::from_bytes_partial`].
    pub fn load_partial(path: impl AsRef<Path>) -> Result<Recording, RecordError> {
        Recording::from_bytes_partial(&std::fs::read(path)?)
    }

    fn parse(bytes: &[u8], partial: bool) -> Result<Recording, RecordError> {
        if !Recording::is_recording(bytes) {
            let shown = &bytes[..bytes.len().min(8)];
            return Err(RecordError::Format(format!(
                "not an impact recording: the file starts with {:?}, expected {:?}",
                String::from_utf8_lossy(shown),
                String::from_utf8_lossy(&MAGIC)
            )));
        }
        let mut c = Cursor { bytes, at: 8 };
        let version = c.u32("the format version")?;
        if ![VERSION, VERSION_LIVE_V2, VERSION_LIVE].contains(&version) {
            return Err(RecordError::Format(format!(
                "recording format version {version}; this build reads versions {VERSION}, {VERSION_LIVE_V2} and {VERSION_LIVE}"
            )));
        }
        let n = c.u32("the body count")? as usize;
        let len = c.u32("the scene length")? as usize;
        let scene_ron = std::str::from_utf8(c.take(len, "the scene")?)
            .map_err(|e| RecordError::Format(format!("corrupt recording: scene text: {e}")))?
            .to_owned();
        let scene = Scene::from_ron_str(&scene_ron, "<recording>").map_err(RecordError::Scene)?;
        let start = if version == VERSION_LIVE {
            let len = c.u32("the start snapshot's length")? as usize;
            Some(c.take(len, "the start snapshot")?.to_vec())
        } else {
            None
        };
        let per_body = if version == VERSION_LIVE {
            STATE_BYTES
        } else {
            INITIAL_BYTES
        };
        let initial_len = n
            .checked_mul(per_body)
            .ok_or_else(|| RecordError::Format(format!("corrupt recording: {n} bodies")))?;
        let mut init = Cursor {
            bytes: c.take(initial_len, "the initial state")?,
            at: 0,
        };
        let mut states = Vec::with_capacity(n);
        for i in 0..n {
            if version == VERSION_LIVE {
                states.push(init.state(0, i)?);
                continue;
            }
            // Scene-built worlds: every body in generation 0.
            let id = BodyId::new(init.u32("")?, 0);
            let pose = init.f32s::<7>("")?;
            let velocity = init.f32s::<6>("")?;
            let sleeping = init.u32("")? != 0;
            check_finite(0, i, "pose", &pose)?;
            check_finite(0, i, "velocity", &velocity)?;
            states.push(State {
                id,
                pose,
                velocity,
                sleeping,
            });
        }
        let hash0 = c.u64("the initial state hash")?;
        let start_step = if version == VERSION_LIVE {
            c.u64("the start step")?
        } else {
            0
        };
        let initial = states
            .iter()
            .map(|s| InitialBody {
                id: s.id,
                pose: s.pose,
                velocity: [s.velocity[0], s.velocity[1], s.velocity[2]],
                angular_velocity: [s.velocity[3], s.velocity[4], s.velocity[5]],
                sleeping: s.sleeping,
            })
            .collect();
        let mut recording = Recording {
            scene,
            scene_ron,
            hashes: vec![hash0],
            poses: states.iter().map(|s| s.pose).collect(),
            ids: states.iter().map(|s| s.id).collect(),
            velocities: states.iter().map(|s| s.velocity).collect(),
            sleeping: states.iter().map(|s| s.sleeping).collect(),
            frame_start: vec![0, n],
            initial,
            edits: Vec::new(),
            queries: Vec::new(),
            start,
            keyframes: Vec::new(),
            start_step,
            steps_offset: c.at,
            finished: false,
            version,
        };
        if version == VERSION {
            recording.parse_scene_steps(bytes, partial)?;
        } else {
            recording.parse_live(bytes, partial).map_err(|e| match e {
                RecordError::Unfinished { .. } => e,
                e => RecordError::Format(format!(
                    "recording format version {version} (a live session): {e}"
                )),
            })?;
        }
        Ok(recording)
    }

    /// Reads a scene's step records (fixed in size: hash, then poses).
    fn parse_scene_steps(&mut self, bytes: &[u8], partial: bool) -> Result<(), RecordError> {
        let n = self.body_count();
        let rest = &bytes[self.steps_offset..];
        let record = 8 + n * POSE_BYTES;
        let has_end = rest.len() >= 16 && rest[rest.len() - 16..rest.len() - 8] == END_MAGIC;
        let (steps, finished) = if has_end {
            let steps = u64_at(&rest[rest.len() - 8..]);
            let body = rest.len() - 16;
            if steps.checked_mul(record as u64) != Some(body as u64) {
                return Err(RecordError::Format(format!(
                    "corrupt recording: the end marker says {steps} steps, but {body} bytes of steps hold {:.2} steps of {n} bodies",
                    body as f64 / record as f64
                )));
            }
            (steps as usize, true)
        } else if partial {
            (rest.len() / record, false)
        } else {
            return Err(RecordError::Unfinished {
                steps: rest.len() / record,
                bodies: n,
            });
        };
        self.hashes.reserve(steps);
        self.poses.reserve(steps * n);
        for (k, chunk) in rest[..steps * record].chunks_exact(record).enumerate() {
            self.hashes.push(u64_at(chunk));
            let mut c = Cursor {
                bytes: &chunk[8..],
                at: 0,
            };
            for i in 0..n {
                let pose = c.f32s::<7>("")?;
                check_finite(k + 1, i, "pose", &pose)?;
                self.poses.push(pose);
            }
        }
        self.frame_start = (0..=steps + 1).map(|k| k * n).collect();
        let first: Vec<BodyId> = self.ids.clone();
        self.ids = (0..=steps).flat_map(|_| first.iter().copied()).collect();
        self.finished = finished;
        Ok(())
    }

    /// Reads a live session's step records (variable in size: calls, then bodies).
    fn parse_live(&mut self, bytes: &[u8], partial: bool) -> Result<(), RecordError> {
        let has_end = bytes.len() >= self.steps_offset + 16
            && bytes[bytes.len() - 16..bytes.len() - 8] == END_MAGIC;
        let end = if has_end {
            bytes.len() - 16
        } else {
            bytes.len()
        };
        let mut c = Cursor {
            bytes: &bytes[..end],
            at: self.steps_offset,
        };
        while c.at < end {
            let step = self.steps() + 1;
            match self.parse_live_step(&mut c, step) {
                Ok(()) => {}
                Err(_) if partial && !has_end => break,
                Err(e) => return Err(e),
            }
        }
        if has_end {
            let steps = u64_at(&bytes[bytes.len() - 8..]);
            if steps != self.steps() as u64 {
                return Err(RecordError::Format(format!(
                    "corrupt recording: the end marker says {steps} steps, the file holds {}",
                    self.steps()
                )));
            }
        } else if !partial {
            return Err(RecordError::Unfinished {
                steps: self.steps(),
                bodies: self.body_count(),
            });
        }
        self.finished = has_end;
        Ok(())
    }

    /// Reads one live step record; on an error nothing of it is kept.
    fn parse_live_step(&mut self, c: &mut Cursor, step: usize) -> Result<(), RecordError> {
        let at = c.at;
        let (edits, queries) = (self.edits.len(), self.queries.len());
        let result = self.parse_live_step_body(c, step);
        match result {
            Ok((hash, states, keyframe)) => {
                self.hashes.push(hash);
                for s in states {
                    self.ids.push(s.id);
                    self.poses.push(s.pose);
                    if self.version == VERSION_LIVE {
                        self.velocities.push(s.velocity);
                        self.sleeping.push(s.sleeping);
                    }
                }
                self.frame_start.push(self.poses.len());
                if let Some(snapshot) = keyframe {
                    self.keyframes.push((step, snapshot));
                }
                Ok(())
            }
            Err(e) => {
                c.at = at;
                self.edits.truncate(edits);
                self.queries.truncate(queries);
                Err(e)
            }
        }
    }

    /// The calls, hash, states and keyframe of one live step record.
    #[allow(clippy::type_complexity)]
    fn parse_live_step_body(
        &mut self,
        c: &mut Cursor,
        step: usize,
    ) -> Result<(u64, Vec<State>, Option<Vec<u8>>), RecordError> {
        let edit_error = |error| RecordError::Edit {
            step: step as u64,
            error,
        };
        let count = c.u32("the call count")?;
        for index in 0..count as usize {
            let offset = c.at;
            let rest = &c.bytes[offset..];
            let tag = *rest
                .first()
                .ok_or_else(|| RecordError::Format("truncated recording: a call".into()))?;
            if self.version == VERSION_LIVE && QueryCall::is_query_tag(tag) {
                let (call, len, answer_at) = QueryCall::decode(rest).map_err(edit_error)?;
                c.take(len, "a query")?;
                self.queries.push(RecordedQuery {
                    step,
                    index,
                    offset,
                    answer_offset: offset + answer_at,
                    call,
                });
            } else {
                let (edit, len) = Edit::decode(rest).map_err(edit_error)?;
                c.take(len, "an edit")?;
                self.edits.push(RecordedEdit {
                    step,
                    index,
                    offset,
                    edit,
                });
            }
        }
        let recorded_hash = if self.version == VERSION_LIVE {
            None
        } else {
            Some(c.u64("the state hash")?)
        };
        let n = c.u32("the body count")? as usize;
        let mut states = Vec::with_capacity(n.min(1 << 20));
        for i in 0..n {
            if self.version == VERSION_LIVE {
                states.push(c.state(step, i)?);
                continue;
            }
            let index = c.u32("a body's index")?;
            let generation = c.u32("a body's generation")?;
            let pose = c.f32s::<7>("a body's pose")?;
            check_finite(step, i, "pose", &pose)?;
            states.push(State {
                id: BodyId::new(index, generation),
                pose,
                velocity: [0.0; 6],
                sleeping: false,
            });
        }
        let keyframe = if self.version == VERSION_LIVE {
            let len = c.u32("the keyframe's length")? as usize;
            (len > 0).then(|| c.take(len, "the keyframe").map(<[u8]>::to_vec))
        } else {
            None
        }
        .transpose()?;
        let hash = recorded_hash.unwrap_or_else(|| hash_of(&states));
        Ok((hash, states, keyframe))
    }

    /// The format version: [`VERSION`] (a scene's), [`VERSION_LIVE_V2`] or
    /// [`VERSION_LIVE`] (a live session's).
    pub fn version(&self) -> u32 {
        self.version
    }

    /// A live session's edits, in order (none in a scene's recording).
    pub fn edits(&self) -> &[RecordedEdit] {
        &self.edits
    }

    /// A live session's queries, in order (none before version [`VERSION_LIVE`]).
    pub fn queries(&self) -> &[RecordedQuery] {
        &self.queries
    }

    /// Queries a replay cannot ask again exactly, and so does not check: their filter
    /// had a predicate, or their shape is not stored ([`QueryCall`]).
    pub fn unchecked_queries(&self) -> usize {
        self.queries
            .iter()
            .filter(|q| {
                q.call.predicate
                    || matches!(
                        q.call.query,
                        Query::OverlapShape(None, _) | Query::CastShape(None, ..)
                    )
            })
            .count()
    }

    /// The frames that hold a keyframe snapshot, in order (see
    /// [`Recorder::set_keyframe_interval`]).
    pub fn keyframes(&self) -> impl Iterator<Item = usize> + '_ {
        self.keyframes.iter().map(|(k, _)| *k)
    }

    /// The frame [`Recording::replay_from`]`(frame)` starts at: the last keyframe at or
    /// before `frame`, else 0.
    pub fn start_frame(&self, frame: usize) -> usize {
        self.keyframes
            .iter()
            .rev()
            .map(|(k, _)| *k)
            .find(|&k| k <= frame)
            .unwrap_or(0)
    }

    /// The world's step counter at frame 0 (0 unless a live session was recorded from
    /// mid-run).
    pub fn start_step(&self) -> u64 {
        self.start_step
    }

    /// The bodies of a frame, in the order of [`Recording::frame`].
    ///
    /// Panics if `frame > steps()`.
    pub fn frame_ids(&self, frame: usize) -> &[BodyId] {
        &self.ids[self.frame_start[frame]..self.frame_start[frame + 1]]
    }

    /// Every body's velocities in a frame (linear x, y, z, then angular), where the file
    /// holds them: every frame of a [`VERSION_LIVE`] recording, the initial state of the
    /// others.
    ///
    /// Panics if `frame > steps()`.
    pub fn velocities(&self, frame: usize) -> Option<&[[f32; 6]]> {
        let range = self.frame_start[frame]..self.frame_start[frame + 1];
        (frame == 0 || self.version == VERSION_LIVE).then(|| &self.velocities[range])
    }

    /// Every body's sleep flag in a frame, where the file holds them (as
    /// [`Recording::velocities`]).
    pub fn sleeping(&self, frame: usize) -> Option<&[bool]> {
        let range = self.frame_start[frame]..self.frame_start[frame + 1];
        (frame == 0 || self.version == VERSION_LIVE).then(|| &self.sleeping[range])
    }

    /// Whether the file had its end marker (false only from
    /// [`Recording::from_bytes_partial`] on a recording whose recorder never finished).
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// The recorded scene (a live session's: [`World::to_scene`] of the world it started
    /// from, whose replay starts from the snapshot instead).
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The scene's RON text as recorded.
    pub fn scene_ron(&self) -> &str {
        &self.scene_ron
    }

    /// Bodies in the initial state (in every frame of a scene's recording).
    pub fn body_count(&self) -> usize {
        self.initial.len()
    }

    /// Steps recorded (frames are `0..=steps`).
    pub fn steps(&self) -> usize {
        self.hashes.len() - 1
    }

    /// The recorded initial state.
    pub fn initial(&self) -> &[InitialBody] {
        &self.initial
    }

    /// The state hash of a frame (0 = initial; `k` = after step `k`). A
    /// [`VERSION_LIVE`] recording stores every state whole and this hash is computed from
    /// them; the others store it.
    ///
    /// Panics if `frame > steps()`.
    pub fn hash(&self, frame: usize) -> u64 {
        self.hashes[frame]
    }

    /// Every body's pose in a frame: position x, y, z and rotation x, y, z, w.
    ///
    /// Panics if `frame > steps()`.
    pub fn frame(&self, frame: usize) -> &[[f32; 7]] {
        &self.poses[self.frame_start[frame]..self.frame_start[frame + 1]]
    }

    /// A body's pose in a frame as a [`Pose`], exactly as simulated (not renormalised).
    ///
    /// Errors: the rotation is far from unit length (a corrupt file).
    pub fn pose(&self, frame: usize, body: usize) -> Result<Pose, RecordError> {
        let p = self.frame(frame)[body];
        let translation = Vec3::new(p[0], p[1], p[2]);
        let rotation = Quat::from_xyzw(p[3], p[4], p[5], p[6]);
        Pose::new(translation, rotation).map_err(|e| {
            RecordError::Format(format!(
                "corrupt recording: frame {frame}, body {body}: {e}"
            ))
        })?;
        Ok(Pose {
            translation,
            rotation,
        })
    }

    /// Byte offset in the file of a body's pose in a step's record, for tools and tests
    /// that edit files; a scene's recording only (a live session's records vary in
    /// size). Panics if `step` is 0 (the initial state is not a step record).
    pub fn pose_offset(&self, step: usize, body: usize) -> usize {
        self.steps_offset
            + (step - 1) * (8 + self.body_count() * POSE_BYTES)
            + 8
            + body * POSE_BYTES
    }

    /// The world the recording starts from: the recorded scene built (a scene's
    /// recording, and version 2), or the start snapshot restored (a live session's).
    ///
    /// Errors: the scene does not build or the snapshot does not restore, or either
    /// gives a different number of bodies than were recorded.
    pub fn world(&self) -> Result<World, RecordError> {
        let world = match &self.start {
            Some(snapshot) => World::restore(snapshot)
                .map_err(|e| RecordError::Format(format!("the start snapshot: {e}")))?,
            None => World::from_scene(&self.scene).map_err(RecordError::Scene)?,
        };
        if world.body_count() != self.body_count() {
            return Err(RecordError::Format(format!(
                "the recording starts from {} bodies, its initial state has {}",
                world.body_count(),
                self.body_count()
            )));
        }
        Ok(world)
    }

    /// Re-simulates the recording from its start and compares every frame with it: the
    /// initial state in full, then per step the hash and every body's handle and pose
    /// (and velocities and sleep flag where stored), bit for bit, and before each step
    /// every checkable query's answer. Stops at the first difference. `progress` is
    /// called with each step checked.
    pub fn replay(&self, progress: impl FnMut(usize)) -> Result<Verdict, RecordError> {
        self.replay_from(0, progress)
    }

    /// As [`Recording::replay`], starting from the last keyframe at or before `frame`
    /// ([`Recording::start_frame`]; frame 0 where there is none): that keyframe's
    /// snapshot is restored and checked against its frame, then every later step is
    /// replayed and checked. [`Verdict::Match`] counts the steps replayed.
    ///
    /// Errors: `frame` is past the last step; a keyframe does not restore; as
    /// [`Recording::replay`].
    pub fn replay_from(
        &self,
        frame: usize,
        mut progress: impl FnMut(usize),
    ) -> Result<Verdict, RecordError> {
        if frame > self.steps() {
            return Err(RecordError::Format(format!(
                "replay from step {frame}: the recording has {} steps",
                self.steps()
            )));
        }
        let start = self.start_frame(frame);
        let mut world = match self.keyframes.iter().find(|(k, _)| *k == start) {
            Some((k, snapshot)) => World::restore(snapshot)
                .map_err(|e| RecordError::Format(format!("the keyframe at step {k}: {e}")))?,
            None => self.world()?,
        };
        if let Some(d) = self.check_frame(start, &world) {
            return Ok(Verdict::Diverged(d));
        }
        let mut edit = self.edits.partition_point(|e| e.step <= start);
        let mut query = self.queries.partition_point(|q| q.step <= start);
        for step in start + 1..=self.steps() {
            loop {
                let e = self.edits.get(edit).filter(|e| e.step == step);
                let q = self.queries.get(query).filter(|q| q.step == step);
                let edit_first = match (e, q) {
                    (Some(e), Some(q)) => e.index < q.index,
                    (Some(_), None) => true,
                    (None, Some(_)) => false,
                    (None, None) => break,
                };
                if let (true, Some(e)) = (edit_first, e) {
                    e.edit
                        .apply(&mut world)
                        .map_err(|error| RecordError::Edit {
                            step: step as u64,
                            error,
                        })?;
                    edit += 1;
                    continue;
                }
                let Some(q) = q else { break };
                query += 1;
                let Some(replayed) = q.call.rerun(&world) else {
                    continue;
                };
                if !replayed.same_bits(&q.call.answer) {
                    let hash = world.state_hash();
                    return Ok(Verdict::Diverged(Divergence {
                        step,
                        recorded_hash: hash,
                        replayed_hash: hash,
                        bodies: Vec::new(),
                        last_edit: edit.checked_sub(1).map(|i| self.edits[i].clone()),
                        query: Some(Box::new(QueryDivergence {
                            recorded: q.clone(),
                            replayed,
                        })),
                    }));
                }
            }
            if let Err(e) = world.step() {
                return Err(RecordError::Step(e));
            }
            if let Some(d) = self.check_frame(step, &world) {
                return Ok(Verdict::Diverged(d));
            }
            progress(step);
        }
        Ok(Verdict::Match {
            steps: self.steps() - start,
        })
    }

    /// How `world` differs from frame `frame`: every body's handle and pose, its
    /// velocities and sleep flag where the file holds them, and the state hash.
    fn check_frame(&self, frame: usize, world: &World) -> Option<Divergence> {
        let velocities = self.velocities(frame);
        let sleeping = self.sleeping(frame);
        let recorded = self.frame_ids(frame).iter().zip(self.frame(frame));
        let mut bodies = Vec::new();
        for (i, ((id, body), (&recorded_id, pose))) in world.bodies().zip(recorded).enumerate() {
            let mut fields = Vec::new();
            if id != recorded_id {
                fields.push(FieldDiff {
                    field: "id",
                    recorded: recorded_id.index() as f32,
                    replayed: id.index() as f32,
                });
            }
            diff_floats(&pose_floats(&body.pose()), pose, POSE_FIELDS, &mut fields);
            if let Some(v) = velocities {
                let replayed = [body.velocity(), body.angular_velocity()];
                let replayed: Vec<f32> = replayed.iter().flat_map(|v| v.to_array()).collect();
                diff_floats(&replayed, &v[i], VELOCITY_FIELDS, &mut fields);
            }
            if let Some(s) = sleeping.filter(|s| s[i] != body.is_sleeping()) {
                fields.push(FieldDiff {
                    field: "sleeping",
                    recorded: s[i] as u32 as f32,
                    replayed: body.is_sleeping() as u32 as f32,
                });
            }
            if !fields.is_empty() {
                bodies.push(BodyDiff { body: id, fields });
            }
        }
        let replayed_hash = world.state_hash();
        let recorded_hash = self.hashes[frame];
        let before = self.edits.partition_point(|e| e.step <= frame);
        (replayed_hash != recorded_hash || !bodies.is_empty()).then(|| Divergence {
            step: frame,
            recorded_hash,
            replayed_hash,
            bodies,
            last_edit: before.checked_sub(1).map(|i| self.edits[i].clone()),
            query: None,
        })
    }

    /// Runs every recorded frame through collision detection alone ([`World::detect`]
    /// on the recorded poses; nothing is integrated or solved) and calls `each` with the
    /// frame and the world, whose [`World::contacts`] and [`World::report`] then describe
    /// that frame. Frame `k`'s contacts are the ones step `k + 1` started from. In a
    /// live session's recording the edits before each step are made first (so bodies
    /// come and go, change kind and groups as they did), then the frame's poses set.
    ///
    /// Errors: the world does not build, an edit is refused, or the world's bodies are
    /// not the frame's.
    pub fn detect(&self, mut each: impl FnMut(usize, &World)) -> Result<(), RecordError> {
        let mut world = self.world()?;
        let mut edits = self.edits.iter().peekable();
        for frame in 0..=self.steps() {
            while let Some(e) = edits.next_if(|e| e.step == frame) {
                e.edit
                    .apply(&mut world)
                    .map_err(|error| RecordError::Edit {
                        step: frame as u64,
                        error,
                    })?;
            }
            let ids = self.frame_ids(frame);
            if world.body_count() != ids.len()
                || !world.bodies().map(|(id, _)| id).eq(ids.iter().copied())
            {
                return Err(RecordError::Format(format!(
                    "frame {frame}: the world's bodies after the recorded edits are not the frame's"
                )));
            }
            for (body, &id) in ids.iter().enumerate() {
                let pose = self.pose(frame, body)?;
                world
                    .set_pose(id, pose)
                    .map_err(|e| RecordError::Format(format!("frame {frame}: {e}")))?;
            }
            world.detect();
            each(frame, &world);
        }
        Ok(())
    }
}

/// The state hash of a live step's bodies, as [`World::state_hash`] computes it.
fn hash_of(states: &[State]) -> u64 {
    crate::hash::hash_states(states.iter().map(|s| {
        let mut xs = [0.0; 13];
        xs[..7].copy_from_slice(&s.pose);
        xs[7..].copy_from_slice(&s.velocity);
        (s.id, xs, s.sleeping)
    }))
}

fn diff_floats(
    replayed: &[f32],
    recorded: &[f32],
    names: &[&'static str],
    out: &mut Vec<FieldDiff>,
) {
    for ((&a, &b), &field) in replayed.iter().zip(recorded).zip(names) {
        if a.to_bits() != b.to_bits() {
            out.push(FieldDiff {
                field,
                recorded: b,
                replayed: a,
            });
        }
    }
}

/// What a replay found.
// One per replay: its size does not matter, and a box would only make matching on it
// clumsier.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// Every frame matched, bit for bit.
    Match {
        /// Steps checked.
        steps: usize,
    },
    /// The first frame that differs.
    Diverged(Divergence),
}

/// The first frame where the replay differs from the recording.
#[derive(Clone, Debug, PartialEq)]
pub struct Divergence {
    /// The frame: 0 is the initial state, `k` the state after step `k`.
    pub step: usize,
    /// The recorded state hash.
    pub recorded_hash: u64,
    /// The replay's state hash.
    pub replayed_hash: u64,
    /// The bodies whose recorded numbers differ, in body order. Empty when only the hash
    /// differs: then a velocity or a sleep flag differs (velocities are recorded only in
    /// the initial state), or the hash itself was altered.
    pub bodies: Vec<BodyDiff>,
    /// In a live session's recording, the last edit made before (or at) this step.
    pub last_edit: Option<RecordedEdit>,
    /// Set when a query answered differently: the query (made before step `step`, on
    /// the state after step `step - 1`, which matched) and the replay's answer; the
    /// hashes are then both that state's and `bodies` is empty.
    pub query: Option<Box<QueryDivergence>>,
}

/// A recorded query that the replay answered differently.
#[derive(Clone, Debug, PartialEq)]
pub struct QueryDivergence {
    /// The query as recorded, with its answer.
    pub recorded: RecordedQuery,
    /// The replay's answer.
    pub replayed: Answer,
}

/// A body whose recorded and replayed numbers differ.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyDiff {
    /// The body.
    pub body: BodyId,
    /// The numbers that differ, in file order.
    pub fields: Vec<FieldDiff>,
}

/// One number that differs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldDiff {
    /// `position.x` ... `rotation.w`; in the initial state also `velocity.*`,
    /// `angular_velocity.*`, `sleeping` (0/1) and `id`.
    pub field: &'static str,
    /// The recorded value.
    pub recorded: f32,
    /// The replayed value.
    pub replayed: f32,
}
