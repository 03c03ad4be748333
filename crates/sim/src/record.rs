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
//! # Live sessions (version 2)
//!
//! [`Recorder::from_world`] records a world built in code (its header scene is
//! [`World::to_scene`]); every change between steps goes through [`Recorder::apply`] as an
//! [`Edit`], and each step record starts with that step's edits (count, then tag and
//! bit-exact payload each) and holds the bodies' handles with their poses, since bodies
//! come and go. [`Recording::replay`] makes the same edits before the same steps; a
//! [`Divergence`] then also names the last edit before it. `docs/recording.md` has the
//! layout and the tags.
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

use crate::body::BodyId;
pub use crate::edit::{Edit, EditError};
use crate::scene::{Scene, SceneError};
use crate::{World, WorldError};
use glam::{Quat, Vec3};
use impact_narrow::Pose;
use std::fmt;
use std::io::Write;
use std::path::Path;

/// The first 8 bytes of every recording.
pub const MAGIC: [u8; 8] = *b"IMPACTRC";
/// The 8 bytes that close a finished recording (before the step count).
pub const END_MAGIC: [u8; 8] = *b"IMPACTND";
/// The format version of a scene's recording ([`Recorder::new`]); still read.
pub const VERSION: u32 = 1;
/// The format version of a live session's recording ([`Recorder::from_world`]): every
/// edit between steps, and per step the bodies' handles with their poses.
pub const VERSION_LIVE: u32 = 2;

/// Bytes of one body's initial state.
const INITIAL_BYTES: usize = 4 + 13 * 4 + 4;
/// Bytes of one body's pose in a step.
const POSE_BYTES: usize = 7 * 4;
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

/// Writes a recording step by step: create it from the fresh world a scene builds,
/// call [`Recorder::record`] after every [`World::step`], then [`Recorder::finish`].
///
/// Give it a buffered writer (`BufWriter<File>`): it writes one step at a time from a
/// buffer it reuses, so recording allocates nothing per step. It flushes the writer after
/// the header and after every step (see [`Recorder::set_flush_interval`]), so a killed
/// process loses no recorded step.
pub struct Recorder<W: Write> {
    out: W,
    bodies: usize,
    steps: u64,
    flush_every: u64,
    buf: Vec<u8>,
    version: u32,
    /// The edits made since the last step, encoded, and their count.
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
        Recorder::start(out, &scene.to_ron_string(), world, VERSION)
    }

    /// Starts a recording of a live session ([`VERSION_LIVE`]) on a world built in any
    /// way, before any step: the header holds [`World::to_scene`]. Make every change
    /// between steps through [`Recorder::apply`], which records it; a replay makes the
    /// same calls before the same steps.
    ///
    /// Errors: the world has stepped, it does not rebuild from its scene with the same
    /// handles and state hash (it has removed bodies: their slots are not in a scene), a
    /// body holds a non-finite number, or writing fails.
    pub fn from_world(out: W, world: &World) -> Result<Recorder<W>, RecordError> {
        let scene = world.to_scene();
        let rebuilt = World::from_scene(&scene).map_err(RecordError::Scene)?;
        let ids = |w: &World| w.bodies().map(|(id, _)| id).collect::<Vec<_>>();
        if ids(&rebuilt) != ids(world) || rebuilt.state_hash() != world.state_hash() {
            return Err(RecordError::WorldChanged {
                step: 0,
                message: "the world does not rebuild from its scene with the same handles and state (record before removing bodies)".into(),
            });
        }
        Recorder::start(out, &scene.to_ron_string(), world, VERSION_LIVE)
    }

    fn start(
        mut out: W,
        ron: &str,
        world: &World,
        version: u32,
    ) -> Result<Recorder<W>, RecordError> {
        if world.steps() != 0 {
            return Err(RecordError::NotFresh {
                steps: world.steps(),
            });
        }
        let hash = world.checked_state_hash().map_err(RecordError::NonFinite)?;
        let n = world.body_count();
        let too_big = |what: &str| RecordError::Format(format!("{what} does not fit in 32 bits"));
        let n32 = u32::try_from(n).map_err(|_| too_big("the body count"))?;
        let len32 = u32::try_from(ron.len()).map_err(|_| too_big("the scene's length"))?;
        let mut buf = Vec::with_capacity(20 + ron.len() + n * INITIAL_BYTES + 8);
        buf.extend_from_slice(&MAGIC);
        for word in [version, n32, len32] {
            buf.extend_from_slice(&word.to_le_bytes());
        }
        buf.extend_from_slice(ron.as_bytes());
        for (id, body) in world.bodies() {
            buf.extend_from_slice(&id.index().to_le_bytes());
            put_f32s(&mut buf, &pose_floats(&body.pose()));
            put_f32s(&mut buf, &body.velocity().to_array());
            put_f32s(&mut buf, &body.angular_velocity().to_array());
            buf.extend_from_slice(&(body.is_sleeping() as u32).to_le_bytes());
        }
        buf.extend_from_slice(&hash.to_le_bytes());
        out.write_all(&buf)?;
        out.flush()?;
        buf.clear();
        buf.reserve(8 + n * POSE_BYTES);
        Ok(Recorder {
            out,
            bodies: n,
            steps: 0,
            flush_every: 1,
            buf,
            version,
            pending: Vec::new(),
            pending_count: 0,
        })
    }

    /// Makes `edit` on `world` and records it (only if the world accepts it) to be
    /// written with the next step; returns what [`Edit::apply`] returns.
    ///
    /// Errors: a scene's recording ([`Recorder::new`]) holds no edits; the world has
    /// stepped without [`Recorder::record`]; the world refuses the edit.
    pub fn apply(&mut self, world: &mut World, edit: &Edit) -> Result<Option<BodyId>, RecordError> {
        let step = self.steps + 1;
        if self.version != VERSION_LIVE {
            return Err(RecordError::WorldChanged {
                step,
                message: format!(
                    "{}: a scene's recording holds no edits (start it with Recorder::from_world)",
                    edit.name()
                ),
            });
        }
        if world.steps() != self.steps {
            return Err(RecordError::WorldChanged {
                step,
                message: format!(
                    "{}: the world has taken {} steps, {} were recorded",
                    edit.name(),
                    world.steps(),
                    self.steps
                ),
            });
        }
        let out = edit
            .apply(world)
            .map_err(|error| RecordError::Edit { step, error })?;
        edit.encode(&mut self.pending);
        self.pending_count += 1;
        Ok(out)
    }

    /// Flushes the writer after every `k` recorded steps (default 1; 0: only in
    /// [`Recorder::finish`]). A process killed between flushes loses at most the steps
    /// since the last one; every step flushed stays readable.
    pub fn set_flush_interval(&mut self, k: u64) {
        self.flush_every = k;
    }

    /// Appends the world's state after one more step: its hash and every body's pose.
    ///
    /// Errors (nothing is written): a body holds a NaN or an infinity (naming the body
    /// and field), bodies were added or removed, or writing fails.
    pub fn record(&mut self, world: &World) -> Result<(), RecordError> {
        let step = self.steps + 1;
        if world.steps() != step {
            return Err(RecordError::WorldChanged {
                step,
                message: format!(
                    "record once after every step (the world has taken {} steps, this is record {step})",
                    world.steps()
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

    /// A live step record: the edits before it, the hash, the bodies' handles and poses.
    fn record_live(&mut self, world: &World, step: u64) -> Result<(), RecordError> {
        let hash = world.checked_state_hash().map_err(RecordError::NonFinite)?;
        let too_big = || RecordError::Format("the body count does not fit in 32 bits".into());
        let n = u32::try_from(world.body_count()).map_err(|_| too_big())?;
        self.buf.clear();
        self.buf
            .extend_from_slice(&self.pending_count.to_le_bytes());
        self.buf.extend_from_slice(&self.pending);
        self.buf.extend_from_slice(&hash.to_le_bytes());
        self.buf.extend_from_slice(&n.to_le_bytes());
        for (id, body) in world.bodies() {
            self.buf.extend_from_slice(&id.index().to_le_bytes());
            self.buf.extend_from_slice(&id.generation().to_le_bytes());
            put_f32s(&mut self.buf, &pose_floats(&body.pose()));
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

/// A recording read back: the scene, the initial state, and per frame (0 = the initial
/// state, `k` = after `k` steps) the state hash and every body's pose.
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
    /// Where each frame's poses start in `poses`; one more than the frames.
    frame_start: Vec<usize>,
    /// The edits of a live session, in order.
    edits: Vec<RecordedEdit>,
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
    /// Its place among that step's edits, from 0.
    pub index: usize,
    /// The byte offset of its tag in the file (for tools and tests that edit files).
    pub offset: usize,
    /// The call.
    pub edit: Edit,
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

    fn f32s<const N: usize>(&mut self, what: &str) -> Result<[f32; N], RecordError> {
        let mut out = [0.0; N];
        for x in &mut out {
            *x = f32::from_bits(self.u32(what)?);
        }
        Ok(out)
    }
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
        if version != VERSION && version != VERSION_LIVE {
            return Err(RecordError::Format(format!(
                "recording format version {version}; this build reads versions {VERSION} and {VERSION_LIVE}"
            )));
        }
        let n = c.u32("the body count")? as usize;
        let len = c.u32("the scene length")? as usize;
        let scene_ron = std::str::from_utf8(c.take(len, "the scene")?)
            .map_err(|e| RecordError::Format(format!("corrupt recording: scene text: {e}")))?
            .to_owned();
        let scene = Scene::from_ron_str(&scene_ron, "<recording>").map_err(RecordError::Scene)?;
        let initial_len = n
            .checked_mul(INITIAL_BYTES)
            .ok_or_else(|| RecordError::Format(format!("corrupt recording: {n} bodies")))?;
        let mut init = Cursor {
            bytes: c.take(initial_len, "the initial state")?,
            at: 0,
        };
        let mut initial = Vec::with_capacity(n);
        for i in 0..n {
            // Recorded worlds are built from their scene: every body in generation 0.
            let id = BodyId::new(init.u32("")?, 0);
            let pose = init.f32s::<7>("")?;
            let velocity = init.f32s::<3>("")?;
            let angular_velocity = init.f32s::<3>("")?;
            let sleeping = init.u32("")? != 0;
            check_finite(0, i, "pose", &pose)?;
            check_finite(0, i, "velocity", &velocity)?;
            check_finite(0, i, "angular velocity", &angular_velocity)?;
            initial.push(InitialBody {
                id,
                pose,
                velocity,
                angular_velocity,
                sleeping,
            });
        }
        let hash0 = u64_at(c.take(8, "the initial state hash")?);
        let steps_offset = c.at;
        let mut recording = Recording {
            scene,
            scene_ron,
            hashes: vec![hash0],
            poses: initial.iter().map(|b| b.pose).collect(),
            ids: initial.iter().map(|b| b.id).collect(),
            frame_start: vec![0, n],
            initial,
            edits: Vec::new(),
            steps_offset,
            finished: false,
            version,
        };
        if version == VERSION_LIVE {
            recording.parse_live(bytes, partial).map_err(|e| match e {
                RecordError::Unfinished { .. } => e,
                e => RecordError::Format(format!(
                    "recording format version {VERSION_LIVE} (a live session): {e}"
                )),
            })?;
            return Ok(recording);
        }
        let Recording {
            scene,
            scene_ron,
            initial,
            ..
        } = recording;

        let rest = &bytes[steps_offset..];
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
        let body = steps * record;
        let mut hashes = Vec::with_capacity(steps + 1);
        hashes.push(hash0);
        let mut poses = Vec::with_capacity((steps + 1) * n);
        poses.extend(initial.iter().map(|b| b.pose));
        for (k, chunk) in rest[..body].chunks_exact(record).enumerate() {
            hashes.push(u64_at(chunk));
            let mut c = Cursor {
                bytes: &chunk[8..],
                at: 0,
            };
            for i in 0..n {
                let pose = c.f32s::<7>("")?;
                check_finite(k + 1, i, "pose", &pose)?;
                poses.push(pose);
            }
        }
        let frame_start = (0..=steps + 1).map(|k| k * n).collect();
        let ids = (0..=steps)
            .flat_map(|_| initial.iter().map(|b| b.id))
            .collect();
        Ok(Recording {
            scene,
            scene_ron,
            initial,
            hashes,
            poses,
            ids,
            frame_start,
            edits: Vec::new(),
            steps_offset,
            finished,
            version,
        })
    }

    /// Reads a live session's step records (variable in size: edits, then bodies).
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
        let edits = self.edits.len();
        let result = (|| {
            let count = c.u32("the edit count")?;
            for index in 0..count as usize {
                let offset = c.at;
                let (edit, len) =
                    Edit::decode(&c.bytes[offset..]).map_err(|error| RecordError::Edit {
                        step: step as u64,
                        error,
                    })?;
                c.take(len, "an edit")?;
                self.edits.push(RecordedEdit {
                    step,
                    index,
                    offset,
                    edit,
                });
            }
            let hash = u64_at(c.take(8, "the state hash")?);
            let n = c.u32("the body count")? as usize;
            let mut poses = Vec::with_capacity(n.min(1 << 20));
            let mut ids = Vec::with_capacity(n.min(1 << 20));
            for i in 0..n {
                let index = c.u32("a body's index")?;
                let generation = c.u32("a body's generation")?;
                let pose = c.f32s::<7>("a body's pose")?;
                check_finite(step, i, "pose", &pose)?;
                ids.push(BodyId::new(index, generation));
                poses.push(pose);
            }
            Ok((hash, ids, poses))
        })();
        match result {
            Ok((hash, ids, poses)) => {
                self.hashes.push(hash);
                self.ids.extend(ids);
                self.poses.extend(poses);
                self.frame_start.push(self.poses.len());
                Ok(())
            }
            Err(e) => {
                c.at = at;
                self.edits.truncate(edits);
                Err(e)
            }
        }
    }

    /// The format version: [`VERSION`] (a scene's) or [`VERSION_LIVE`] (a live session's).
    pub fn version(&self) -> u32 {
        self.version
    }

    /// A live session's edits, in order (none in a scene's recording).
    pub fn edits(&self) -> &[RecordedEdit] {
        &self.edits
    }

    /// The bodies of a frame, in the order of [`Recording::frame`].
    ///
    /// Panics if `frame > steps()`.
    pub fn frame_ids(&self, frame: usize) -> &[BodyId] {
        &self.ids[self.frame_start[frame]..self.frame_start[frame + 1]]
    }

    /// Whether the file had its end marker (false only from
    /// [`Recording::from_bytes_partial`] on a recording whose recorder never finished).
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// The recorded scene.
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

    /// The state hash of a frame (0 = initial; `k` = after step `k`).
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

    /// The world the recorded scene builds, in its initial state.
    ///
    /// Errors: the scene does not build, or builds a different number of bodies than
    /// were recorded.
    pub fn world(&self) -> Result<World, RecordError> {
        let world = World::from_scene(&self.scene).map_err(RecordError::Scene)?;
        if world.body_count() != self.body_count() {
            return Err(RecordError::Format(format!(
                "the recorded scene builds {} bodies, the recording has {}",
                world.body_count(),
                self.body_count()
            )));
        }
        Ok(world)
    }

    /// Re-simulates the scene from its initial state and compares every frame with the
    /// recording: the initial state in full, then per step the hash and every pose, bit
    /// for bit. Stops at the first frame that differs. `progress` is called with each
    /// step checked.
    pub fn replay(&self, mut progress: impl FnMut(usize)) -> Result<Verdict, RecordError> {
        let mut world = self.world()?;
        let mut bodies = Vec::new();
        for ((id, body), rec) in world.bodies().zip(&self.initial) {
            let mut fields = Vec::new();
            if id != rec.id {
                fields.push(FieldDiff {
                    field: "id",
                    recorded: rec.id.index() as f32,
                    replayed: id.index() as f32,
                });
            }
            let v = body.velocity().to_array();
            let w = body.angular_velocity().to_array();
            let velocities = v
                .iter()
                .chain(&w)
                .zip(rec.velocity.iter().chain(&rec.angular_velocity));
            diff_floats(
                &pose_floats(&body.pose()),
                &rec.pose,
                POSE_FIELDS,
                &mut fields,
            );
            for ((&replayed, &recorded), field) in velocities.zip(VELOCITY_FIELDS.iter().copied()) {
                diff_floats(&[replayed], &[recorded], &[field], &mut fields);
            }
            if body.is_sleeping() != rec.sleeping {
                fields.push(FieldDiff {
                    field: "sleeping",
                    recorded: rec.sleeping as u32 as f32,
                    replayed: body.is_sleeping() as u32 as f32,
                });
            }
            if !fields.is_empty() {
                bodies.push(BodyDiff { body: id, fields });
            }
        }
        if let Some(d) = self.divergence(0, &world, bodies) {
            return Ok(Verdict::Diverged(d));
        }
        let mut edits = self.edits.iter().peekable();
        for step in 1..=self.steps() {
            while let Some(e) = edits.next_if(|e| e.step == step) {
                e.edit
                    .apply(&mut world)
                    .map_err(|error| RecordError::Edit {
                        step: step as u64,
                        error,
                    })?;
            }
            if let Err(e) = world.step() {
                return Err(RecordError::Step(e));
            }
            let mut bodies = Vec::new();
            let recorded = self.frame_ids(step).iter().zip(self.frame(step));
            for ((id, body), (&recorded_id, recorded)) in world.bodies().zip(recorded) {
                let mut fields = Vec::new();
                if id != recorded_id {
                    fields.push(FieldDiff {
                        field: "id",
                        recorded: recorded_id.index() as f32,
                        replayed: id.index() as f32,
                    });
                }
                diff_floats(
                    &pose_floats(&body.pose()),
                    recorded,
                    POSE_FIELDS,
                    &mut fields,
                );
                if !fields.is_empty() {
                    bodies.push(BodyDiff { body: id, fields });
                }
            }
            if let Some(d) = self.divergence(step, &world, bodies) {
                return Ok(Verdict::Diverged(d));
            }
            progress(step);
        }
        Ok(Verdict::Match {
            steps: self.steps(),
        })
    }

    fn divergence(&self, step: usize, world: &World, bodies: Vec<BodyDiff>) -> Option<Divergence> {
        let replayed_hash = world.state_hash();
        let recorded_hash = self.hashes[step];
        let before = self.edits.partition_point(|e| e.step <= step);
        (replayed_hash != recorded_hash || !bodies.is_empty()).then(|| Divergence {
            step,
            recorded_hash,
            replayed_hash,
            bodies,
            last_edit: before.checked_sub(1).map(|i| self.edits[i].clone()),
        })
    }

    /// Runs every recorded frame through collision detection alone ([`World::detect`]
    /// on the recorded poses; nothing is integrated or solved) and calls `each` with the
    /// frame and the world, whose [`World::contacts`] and [`World::report`] then describe
    /// that frame. Frame `k`'s contacts are the ones step `k + 1` started from.
    ///
    /// Errors: a live session's recording ([`VERSION_LIVE`]): its bodies change between
    /// frames through edits that detection alone does not make.
    pub fn detect(&self, mut each: impl FnMut(usize, &World)) -> Result<(), RecordError> {
        if self.version == VERSION_LIVE {
            return Err(RecordError::Format(format!(
                "detection alone reads a scene's recording (version {VERSION}); this is a live session's (version {VERSION_LIVE}), whose bodies change by edits: replay it in full"
            )));
        }
        let mut world = self.world()?;
        for frame in 0..=self.steps() {
            for body in 0..self.body_count() {
                let pose = self.pose(frame, body)?;
                world
                    .set_pose(BodyId::new(body as u32, 0), pose)
                    .map_err(|e| RecordError::Format(format!("frame {frame}: {e}")))?;
            }
            world.detect();
            each(frame, &world);
        }
        Ok(())
    }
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
