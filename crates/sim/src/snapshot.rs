//! A world written back as the scene that rebuilds it, and as bytes that restore its
//! whole state.

use crate::body::{Body, BodyId};
use crate::contacts::{Anchor, CachedFriction, CachedImpulse, ContactPair, Frozen};
use crate::filter::CollisionGroups;
use crate::pipeline::Effects;
use crate::scene::{
    check_friction, check_restitution, check_rolling_resistance, BodyDesc, BodyError, BodyKind,
    BroadPhaseKind, ChildDesc, ContactParams, ContinuousParams, DampingParams, Effect,
    HeightSource, MassDesc, MeshSource, Scene, ShapeDesc, SleepParams,
};
use crate::{ContactEvent, ContactEventKind, World, WorldConfig, WorldError};
use glam::{Quat, Vec3};
use impact_broad::Pair;
use impact_narrow::contact::{ContactPoint, Manifold, Shape};
use impact_narrow::{Aabb, Pose};

impl World {
    /// The scene that [`World::from_scene`] turns back into this world: the
    /// configuration (time step, substeps, iterations, margin, recycle distance, broad
    /// phase, reduction, effects) and every live body with its current pose, velocities,
    /// kind, mass (as [`MassDesc::Mass`], the exact kilograms it has as a dynamic body,
    /// so the inertia comes out the same), sensor flag, materials, groups, user datum,
    /// bullet flag and shape as it was described. A game that built its world in code
    /// can save it, or record it, this way.
    ///
    /// The bodies are listed in slot order with the slots of removed bodies closed up:
    /// the `k`-th live body in [`World::bodies`] becomes body `k` of the scene, so the
    /// rebuilt world's handles are `BodyId` index `k`, generation 0. Where no slot is
    /// left free (none was, or every freed one was reused) the indices are unchanged,
    /// and with no body asleep the rebuilt world has the same [`World::state_hash`].
    ///
    /// Not carried, since a scene has no place for them: contact manifolds and their
    /// warm-start impulses, sleep state and sleep timers (every body starts awake),
    /// forces and torques accumulated for the next step, kinematic targets, pending
    /// contact events, the step counter, handle generations and body names. Stepping a
    /// rebuilt world therefore matches stepping this one only from a state without
    /// contacts, such as a fresh world; a world saved mid-run resumes bit for bit only
    /// through a snapshot. `steps` is 0 (how long to run is not the world's to know).
    ///
    /// ```
    /// use impact_sim::scene::{BodyDesc, ShapeDesc, Scene};
    /// use impact_sim::World;
    /// let scene = Scene::from_ron_str(
    ///     "Scene(dt: 0.01, steps: 1, broad_phase: BruteForce, effects: [Gravity(0.0, -9.81, 0.0)])",
    ///     "inline",
    /// ).unwrap();
    /// let mut world = World::from_scene(&scene).unwrap();
    /// world.add_body(&BodyDesc::new(ShapeDesc::Sphere { radius: 0.5 }, glam::Vec3::Y)).unwrap();
    /// let copy = World::from_scene(&world.to_scene()).unwrap();
    /// assert_eq!(copy.state_hash(), world.state_hash());
    /// ```
    pub fn to_scene(&self) -> Scene {
        let mut scene = Scene::of_config(&self.config);
        scene.bodies = self
            .bodies
            .iter()
            .zip(&self.shapes)
            .filter(|(body, _)| body.alive)
            .map(|(body, shape)| body_desc(body, shape))
            .collect();
        scene
    }
}

impl Scene {
    /// A scene with no bodies whose [`Scene::config`] is `config`, bit for bit.
    pub fn of_config(config: &WorldConfig) -> Scene {
        let e = &config.effects;
        let effects = [
            e.gravity.map(Effect::Gravity),
            e.contact.map(Effect::Contact),
            e.friction.map(Effect::Friction),
            e.restitution.map(Effect::Restitution),
            e.rolling_resistance.map(Effect::RollingResistance),
            e.sleeping.map(Effect::Sleeping),
            e.damping.map(Effect::Damping),
            e.continuous.map(Effect::Continuous),
        ]
        .into_iter()
        .flatten()
        .collect();
        Scene {
            name: String::new(),
            dt: config.dt,
            substeps: config.substeps,
            iterations: config.iterations,
            steps: 0,
            broad_phase: config.broad_phase,
            margin: config.margin,
            recycle_distance: config.recycle_distance,
            reduce_contacts: config.reduce_contacts,
            effects,
            bodies: Vec::new(),
            generators: Vec::new(),
        }
    }
}

fn body_desc(body: &Body, shape: &ShapeDesc) -> BodyDesc {
    BodyDesc {
        name: None,
        shape: shape.clone(),
        position: body.pose.translation,
        rotation: scene_rotation(body.pose.rotation),
        velocity: body.velocity,
        angular_velocity: body.angular_velocity,
        kind: body.kind,
        mass: MassDesc::Mass(body.mass),
        sensor: body.sensor,
        friction: body.friction,
        restitution: body.restitution,
        rolling_resistance: body.rolling_resistance,
        groups: body.groups,
        user_data: body.user_data,
        bullet: body.bullet,
    }
}

/// A rotation that loading a scene turns back into `q` bit for bit. Loading divides a
/// rotation by its length, which moves a unit quaternion whose computed length is not
/// exactly 1 by an ulp; a copy scaled by a few ulps usually divides back to `q` exactly.
/// Where none does, `q` itself (which loads within an ulp of itself).
fn scene_rotation(q: Quat) -> Quat {
    let loads_as = |x: Quat| Pose::new(Vec3::ZERO, x).map(|p| p.rotation);
    let same = |x: Quat| {
        loads_as(x).is_ok_and(|r| r.to_array().map(f32::to_bits) == q.to_array().map(f32::to_bits))
    };
    if same(q) {
        return q;
    }
    (1..=8)
        .flat_map(|k| [k as f32, -(k as f32)])
        .map(|k| q * (1.0 + k * f32::EPSILON))
        .find(|&x| same(x))
        .unwrap_or(q)
}

/// The first bytes of every snapshot.
pub const SNAPSHOT_MAGIC: [u8; 8] = *b"IMPSNAP\0";

/// The snapshot format [`World::snapshot`] writes; [`World::restore`] reads this one,
/// version 2 (before rolling resistance) and version 1 (also before meshes, heightfields
/// and compounds, whose contact records have no parts).
pub const SNAPSHOT_VERSION: u32 = 3;

/// Why [`World::restore`] refused some bytes. Nothing in a snapshot is trusted: every
/// count, index and tag is checked before it is used, so a corrupt snapshot is one of
/// these, never a panic or a world that panics later.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SnapshotError {
    /// The bytes do not start with [`SNAPSHOT_MAGIC`].
    #[error("not a world snapshot (the first bytes are not the snapshot magic)")]
    Magic,
    /// A format version this build does not read.
    #[error("snapshot format version {found}; this build reads version {supported}")]
    Version {
        /// The version in the bytes.
        found: u32,
        /// [`SNAPSHOT_VERSION`].
        supported: u32,
    },
    /// The bytes end inside `field`.
    #[error("the snapshot ends inside {field} (at byte {at})")]
    Truncated {
        /// What was being read.
        field: &'static str,
        /// Its offset.
        at: usize,
    },
    /// Bytes are left after the whole state.
    #[error("{count} bytes follow the end of the snapshot")]
    Trailing {
        /// How many.
        count: usize,
    },
    /// A value no world holds: an unknown tag, an index out of range, a non-finite pose.
    #[error("invalid {field} at byte {at}")]
    Invalid {
        /// What is wrong, in words.
        field: &'static str,
        /// The offset of the value (just after it, for a value checked once read).
        at: usize,
    },
    /// The configuration is out of its ranges.
    #[error("snapshot configuration: {0}")]
    Config(#[from] WorldError),
    /// A slot's shape description is not one a body may have.
    #[error("snapshot body {slot}: {error}")]
    Shape {
        /// The slot.
        slot: u32,
        /// What is wrong with its shape.
        error: BodyError,
    },
}

impl World {
    /// The whole state of the world as bytes, which [`World::restore`] turns back into a
    /// world that steps exactly as this one does: the configuration; every slot, live or
    /// freed, with its generation, shape description, pose, velocities, mass and inertia,
    /// materials, groups, user datum, accumulated force and torque, kinematic target and
    /// sleep state; the free list in its order; every contact pair with its manifold,
    /// warm-start impulses, anchors and the configuration it was computed at; the last
    /// step's contact events and those pending from removals; the step counter.
    ///
    /// The format is [`SNAPSHOT_MAGIC`], the little-endian `u32` [`SNAPSHOT_VERSION`],
    /// then the state in that order, every number little-endian and every float as its
    /// bits. Not carried: the last step's [`StepReport`](crate::pipeline::StepReport)
    /// (a restored world reports nothing until it steps) and buffers that each step
    /// refills. The broad phase is rebuilt from the bodies' boxes, which yields the same
    /// pairs.
    ///
    /// ```
    /// use impact_sim::{scene::Scene, World};
    /// let scene = Scene::from_ron_str(r#"Scene(dt: 0.01, steps: 1, broad_phase: DynamicBvh,
    ///     effects: [Gravity(0.0, -9.81, 0.0), Contact()],
    ///     bodies: [Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0), kind: Static),
    ///              Body(shape: Sphere(radius: 0.5), position: (0.0, 0.6, 0.0))])"#, "inline").unwrap();
    /// let mut world = World::from_scene(&scene).unwrap();
    /// for _ in 0..20 { world.step().unwrap(); }
    /// let mut copy = World::restore(&world.snapshot()).unwrap();
    /// for _ in 0..20 {
    ///     world.step().unwrap();
    ///     copy.step().unwrap();
    ///     assert_eq!(copy.state_hash(), world.state_hash());
    /// }
    /// ```
    pub fn snapshot(&self) -> Vec<u8> {
        let mut w = Writer(Vec::with_capacity(64 + 200 * self.bodies.len()));
        w.0.extend_from_slice(&SNAPSHOT_MAGIC);
        w.u32(SNAPSHOT_VERSION);
        write_config(&mut w, &self.config);
        w.u64(self.steps);
        w.bool(self.custom_materials);
        w.bool(self.custom_groups);
        w.len(self.bodies.len());
        for (body, shape) in self.bodies.iter().zip(&self.shapes) {
            write_shape(&mut w, shape);
            write_body(&mut w, body);
        }
        w.len(self.free.len());
        self.free.iter().for_each(|&i| w.u32(i));
        w.len(self.contacts.len());
        for c in &self.contacts {
            write_contact(&mut w, c);
        }
        for events in [&self.events, &self.pending_events] {
            w.len(events.len());
            for e in events {
                write_event(&mut w, e);
            }
        }
        w.0
    }

    /// The world a [`World::snapshot`] holds, or why the bytes are not one (a
    /// [`SnapshotError`] naming the field and its offset). Every number is checked as
    /// the world keeps it (finite, unit rotations, materials in range, indices naming
    /// live bodies, contact pairs sorted), so the snapshot of a world whose last step
    /// failed on a NaN, which may linger in that step's contacts, is refused.
    pub fn restore(bytes: &[u8]) -> Result<World, SnapshotError> {
        let mut r = Reader {
            bytes,
            at: 0,
            version: 0,
        };
        if r.take(SNAPSHOT_MAGIC.len(), "the magic")? != SNAPSHOT_MAGIC {
            return Err(SnapshotError::Magic);
        }
        let version = r.u32("the version")?;
        r.version = version;
        if !(1..=SNAPSHOT_VERSION).contains(&version) {
            return Err(SnapshotError::Version {
                found: version,
                supported: SNAPSHOT_VERSION,
            });
        }
        let config = read_config(&mut r)?;
        let mut world = World::new(config)?;
        world.steps = r.u64("the step counter")?;
        world.custom_materials = r.bool("the materials flag")?;
        world.custom_groups = r.bool("the groups flag")?;
        // Every record takes at least a few bytes, so a count larger than the bytes left
        // is corrupt, and is refused before anything is allocated for it.
        let slots = r.count(SHAPE_MIN + BODY_MIN, "the body count")?;
        world.bodies.reserve(slots);
        world.shapes.reserve(slots);
        for slot in 0..slots as u32 {
            let shape = read_shape(&mut r, 0)?;
            let complex = world
                .complex_shape(&shape)
                .map_err(|error| SnapshotError::Shape { slot, error })?;
            let mut body = match &complex {
                Some(c) => read_body(
                    &mut r,
                    crate::scene::stand_in(&c.complex),
                    crate::scene::complex_half_extents(&c.complex.local_aabb()),
                )?,
                None => {
                    let built = shape
                        .to_shape()
                        .map_err(|error| SnapshotError::Shape { slot, error })?;
                    read_body(&mut r, built, shape.local_half_extents())?
                }
            };
            if let Some(c) = complex {
                body.local_aabb = c.complex.local_aabb();
                body.complex = Some(c.complex);
            }
            if body.kind != BodyKind::Static && shape.is_static_only() {
                return Err(r.invalid("body kind (a plane, mesh or heightfield is static)"));
            }
            world.bodies.push(body);
            world.shapes.push(shape);
        }
        let n = world.bodies.len();
        let free = r.count(4, "the free list length")?;
        let mut listed = vec![false; n];
        for _ in 0..free {
            let index = r.u32("a free slot")?;
            let dead = world.bodies.get(index as usize).is_some_and(|b| !b.alive);
            if !dead || std::mem::replace(&mut listed[index as usize], true) {
                return Err(r.invalid("free slot (out of range, live, or listed twice)"));
            }
            world.free.push(index);
        }
        let contacts = r.count(CONTACT_MIN, "the contact count")?;
        world.contacts.reserve(contacts);
        for _ in 0..contacts {
            let c = read_contact(&mut r, version)?;
            let live = |i: u32| world.bodies.get(i as usize).is_some_and(|b| b.alive);
            let sorted = world.contacts.last().is_none_or(|p| p.pair <= c.pair);
            if !(c.pair.lo < c.pair.hi && live(c.pair.hi) && live(c.pair.lo) && sorted) {
                return Err(r.invalid("contact pair (bodies out of order, removed or repeated)"));
            }
            world.contacts.push(c);
        }
        for pending in [false, true] {
            let count = r.count(EVENT_MIN, "the event count")?;
            for _ in 0..count {
                let e = read_event(&mut r)?;
                if e.a.index() as usize >= n || e.b.index() as usize >= n {
                    return Err(r.invalid("event body (slot out of range)"));
                }
                if pending {
                    world.pending_events.push(e);
                } else {
                    world.events.push(e);
                }
            }
        }
        if r.at != bytes.len() {
            return Err(SnapshotError::Trailing {
                count: bytes.len() - r.at,
            });
        }
        let margin = world.config.margin;
        for (i, body) in world.bodies.iter().enumerate() {
            if body.alive {
                world.live += 1;
                world.broad.insert(i as u32, body.aabb(margin));
                if matches!(body.shape, Shape::Plane { .. }) {
                    world.planes.push(i as u32);
                }
            }
        }
        world.broad.refresh();
        world.refresh_pipeline();
        Ok(world)
    }
}

// The fewest bytes each record takes (a sphere's shape; the others are fixed sizes),
// to bound counts by the bytes left.
const SHAPE_MIN: usize = 5;
const BODY_MIN: usize = 176;
const CONTACT_MIN: usize = 313;
const EVENT_MIN: usize = 49;

struct Writer(Vec<u8>);

impl Writer {
    fn u8(&mut self, x: u8) {
        self.0.push(x);
    }
    fn bool(&mut self, x: bool) {
        self.u8(x as u8);
    }
    fn u32(&mut self, x: u32) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    /// A length: every length a world holds fits in `u32` (slots are `u32` indices).
    fn len(&mut self, n: usize) {
        self.u32(n as u32);
    }
    fn f32(&mut self, x: f32) {
        self.u32(x.to_bits());
    }
    fn vec3(&mut self, v: Vec3) {
        v.to_array().into_iter().for_each(|x| self.f32(x));
    }
    fn quat(&mut self, q: Quat) {
        q.to_array().into_iter().for_each(|x| self.f32(x));
    }
    fn pose(&mut self, p: &Pose) {
        self.vec3(p.translation);
        self.quat(p.rotation);
    }
    fn option_f32(&mut self, x: Option<f32>) {
        self.bool(x.is_some());
        self.f32(x.unwrap_or(0.0));
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    /// The format version being read, for the fields later versions added.
    version: u32,
}

impl<'a> Reader<'a> {
    fn invalid(&self, field: &'static str) -> SnapshotError {
        SnapshotError::Invalid { field, at: self.at }
    }
    fn take(&mut self, n: usize, field: &'static str) -> Result<&'a [u8], SnapshotError> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&end| end <= self.bytes.len());
        let end = end.ok_or(SnapshotError::Truncated { field, at: self.at })?;
        let out = &self.bytes[self.at..end];
        self.at = end;
        Ok(out)
    }
    fn array<const N: usize>(&mut self, field: &'static str) -> Result<[u8; N], SnapshotError> {
        let mut out = [0; N];
        out.copy_from_slice(self.take(N, field)?);
        Ok(out)
    }
    fn u8(&mut self, field: &'static str) -> Result<u8, SnapshotError> {
        Ok(self.array::<1>(field)?[0])
    }
    fn bool(&mut self, field: &'static str) -> Result<bool, SnapshotError> {
        match self.u8(field)? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(self.invalid(field)),
        }
    }
    fn u32(&mut self, field: &'static str) -> Result<u32, SnapshotError> {
        Ok(u32::from_le_bytes(self.array(field)?))
    }
    fn u64(&mut self, field: &'static str) -> Result<u64, SnapshotError> {
        Ok(u64::from_le_bytes(self.array(field)?))
    }
    /// A count of records of at least `min` bytes each, no more than the bytes left hold.
    fn count(&mut self, min: usize, field: &'static str) -> Result<usize, SnapshotError> {
        let n = self.u32(field)? as usize;
        if n.saturating_mul(min) > self.bytes.len() - self.at {
            return Err(SnapshotError::Truncated { field, at: self.at });
        }
        Ok(n)
    }
    fn f32(&mut self, field: &'static str) -> Result<f32, SnapshotError> {
        Ok(f32::from_bits(self.u32(field)?))
    }
    /// A float that must be finite (NaN never enters a world).
    fn finite(&mut self, field: &'static str) -> Result<f32, SnapshotError> {
        let x = self.f32(field)?;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.invalid(field))
        }
    }
    fn vec3(&mut self, field: &'static str) -> Result<Vec3, SnapshotError> {
        Ok(Vec3::new(
            self.finite(field)?,
            self.finite(field)?,
            self.finite(field)?,
        ))
    }
    fn quat(&mut self, field: &'static str) -> Result<Quat, SnapshotError> {
        let q = Quat::from_xyzw(
            self.finite(field)?,
            self.finite(field)?,
            self.finite(field)?,
            self.finite(field)?,
        );
        // Kept as written, bit for bit, once known to be a rotation.
        match Pose::new(Vec3::ZERO, q) {
            Ok(_) => Ok(q),
            Err(_) => Err(self.invalid(field)),
        }
    }
    fn pose(&mut self, field: &'static str) -> Result<Pose, SnapshotError> {
        Ok(Pose {
            translation: self.vec3(field)?,
            rotation: self.quat(field)?,
        })
    }
    fn option_f32(&mut self, field: &'static str) -> Result<Option<f32>, SnapshotError> {
        let some = self.bool(field)?;
        let x = self.f32(field)?;
        Ok(some.then_some(x))
    }
    /// A float that is not NaN (masses and inertias are infinite for planes).
    fn number(&mut self, field: &'static str) -> Result<f32, SnapshotError> {
        let x = self.f32(field)?;
        if x.is_nan() {
            Err(self.invalid(field))
        } else {
            Ok(x)
        }
    }
}

fn write_config(w: &mut Writer, c: &WorldConfig) {
    w.f32(c.dt);
    w.u32(c.substeps);
    w.u32(c.iterations);
    w.f32(c.margin);
    w.f32(c.recycle_distance);
    match c.broad_phase {
        BroadPhaseKind::BruteForce => w.u8(0),
        BroadPhaseKind::SweepAndPrune => w.u8(1),
        BroadPhaseKind::UniformGrid(cell) => {
            w.u8(2);
            w.f32(cell);
        }
        BroadPhaseKind::DynamicBvh => w.u8(3),
    }
    w.bool(c.reduce_contacts);
    let e = &c.effects;
    let floats: [Option<Vec<f32>>; 8] = [
        e.gravity.map(|g| g.to_array().to_vec()),
        e.damping.map(|d| vec![d.linear, d.angular]),
        e.contact
            .map(|c| vec![c.hertz, c.damping_ratio, c.push_out, c.slop]),
        e.friction.map(|f| vec![f]),
        e.restitution.map(|r| vec![r]),
        e.sleeping.map(|s| vec![s.linear, s.angular, s.time]),
        e.continuous.map(|c| vec![c.threshold]),
        e.rolling_resistance.map(|c| vec![c]),
    ];
    for effect in floats {
        w.bool(effect.is_some());
        effect.into_iter().flatten().for_each(|x| w.f32(x));
    }
}

fn read_config(r: &mut Reader) -> Result<WorldConfig, SnapshotError> {
    let dt = r.f32("dt")?;
    let substeps = r.u32("substeps")?;
    let iterations = r.u32("iterations")?;
    let margin = r.f32("margin")?;
    let recycle_distance = r.f32("recycle_distance")?;
    let broad_phase = match r.u8("the broad phase")? {
        0 => BroadPhaseKind::BruteForce,
        1 => BroadPhaseKind::SweepAndPrune,
        2 => BroadPhaseKind::UniformGrid(r.f32("the grid cell")?),
        3 => BroadPhaseKind::DynamicBvh,
        _ => return Err(r.invalid("the broad phase")),
    };
    let reduce_contacts = r.bool("reduce_contacts")?;
    let version = r.version;
    let mut effect = |n: usize, field| -> Result<Option<Vec<f32>>, SnapshotError> {
        if !r.bool(field)? {
            return Ok(None);
        }
        (0..n)
            .map(|_| r.f32(field))
            .collect::<Result<_, _>>()
            .map(Some)
    };
    let gravity = effect(3, "gravity")?.map(|g| Vec3::new(g[0], g[1], g[2]));
    let damping = effect(2, "damping")?.map(|d| DampingParams {
        linear: d[0],
        angular: d[1],
    });
    let contact = effect(4, "contact")?.map(|c| ContactParams {
        hertz: c[0],
        damping_ratio: c[1],
        push_out: c[2],
        slop: c[3],
    });
    let friction = effect(1, "friction")?.map(|f| f[0]);
    let restitution = effect(1, "restitution")?.map(|e| e[0]);
    let sleeping = effect(3, "sleeping")?.map(|s| SleepParams {
        linear: s[0],
        angular: s[1],
        time: s[2],
    });
    let continuous = effect(1, "continuous")?.map(|c| ContinuousParams { threshold: c[0] });
    let rolling_resistance = if version >= 3 {
        effect(1, "rolling resistance")?.map(|c| c[0])
    } else {
        None
    };
    let config = WorldConfig {
        dt,
        substeps,
        iterations,
        margin,
        recycle_distance,
        broad_phase,
        effects: Effects {
            gravity,
            damping,
            contact,
            friction,
            restitution,
            rolling_resistance,
            sleeping,
            continuous,
        },
        reduce_contacts,
    };
    config.validate()?;
    Ok(config)
}

fn write_shape(w: &mut Writer, shape: &ShapeDesc) {
    match shape {
        ShapeDesc::Sphere { radius } => {
            w.u8(0);
            w.f32(*radius);
        }
        ShapeDesc::Capsule {
            half_height,
            radius,
        } => {
            w.u8(1);
            w.f32(*half_height);
            w.f32(*radius);
        }
        ShapeDesc::Box { half_extents } => {
            w.u8(2);
            w.vec3(*half_extents);
        }
        ShapeDesc::Kdop { slabs } => {
            w.u8(3);
            w.len(slabs.len());
            slabs.iter().for_each(|&x| w.f32(x));
        }
        ShapeDesc::Plane { normal, offset } => {
            w.u8(4);
            w.vec3(*normal);
            w.f32(*offset);
        }
        ShapeDesc::TriMesh { mesh } => {
            w.u8(5);
            match mesh {
                MeshSource::Obj { path, scale } => {
                    w.u8(0);
                    w.len(path.len());
                    w.0.extend_from_slice(path.as_bytes());
                    w.f32(*scale);
                }
                MeshSource::Terrain {
                    cells,
                    size,
                    height,
                    seed,
                } => {
                    w.u8(1);
                    cells.iter().for_each(|&c| w.u32(c));
                    w.f32(*size);
                    w.f32(*height);
                    w.u64(*seed);
                }
                MeshSource::Bowl {
                    radius,
                    depth,
                    rings,
                    segments,
                } => {
                    w.u8(2);
                    w.f32(*radius);
                    w.f32(*depth);
                    w.u32(*rings);
                    w.u32(*segments);
                }
            }
        }
        ShapeDesc::HeightField { cell_size, heights } => {
            w.u8(6);
            w.f32(*cell_size);
            match heights {
                HeightSource::Noise {
                    rows,
                    columns,
                    amplitude,
                    seed,
                } => {
                    w.u8(0);
                    w.u32(*rows);
                    w.u32(*columns);
                    w.f32(*amplitude);
                    w.u64(*seed);
                }
                HeightSource::Heights {
                    rows,
                    columns,
                    heights,
                } => {
                    w.u8(1);
                    w.u32(*rows);
                    w.u32(*columns);
                    w.len(heights.len());
                    heights.iter().for_each(|&h| w.f32(h));
                }
            }
        }
        ShapeDesc::Compound { children } => {
            w.u8(7);
            w.len(children.len());
            for c in children {
                write_shape(w, &c.shape);
                w.vec3(c.position);
                w.quat(c.rotation);
            }
        }
    }
}

/// A shape description, its values checked later by [`ShapeDesc::to_shape`] (or as the
/// world builds a complex shape). `depth` counts the compounds it is inside: a child
/// that is itself a compound is refused when built, and never read past one level.
fn read_shape(r: &mut Reader, depth: u32) -> Result<ShapeDesc, SnapshotError> {
    Ok(match r.u8("a shape")? {
        0 => ShapeDesc::Sphere {
            radius: r.f32("a sphere radius")?,
        },
        1 => ShapeDesc::Capsule {
            half_height: r.f32("a capsule half height")?,
            radius: r.f32("a capsule radius")?,
        },
        2 => ShapeDesc::Box {
            half_extents: r.vec3("box half extents")?,
        },
        3 => {
            let k = r.count(4, "the k-DOP slab count")?;
            if k > 26 {
                return Err(r.invalid("the k-DOP slab count"));
            }
            ShapeDesc::Kdop {
                slabs: (0..k)
                    .map(|_| r.f32("a k-DOP slab"))
                    .collect::<Result<_, _>>()?,
            }
        }
        4 => ShapeDesc::Plane {
            normal: r.vec3("a plane normal")?,
            offset: r.f32("a plane offset")?,
        },
        5 => ShapeDesc::TriMesh {
            mesh: match r.u8("a mesh source")? {
                0 => {
                    let n = r.count(1, "a mesh path length")?;
                    let bytes = r.take(n, "a mesh path")?;
                    let path = std::str::from_utf8(bytes)
                        .map_err(|_| r.invalid("a mesh path (not UTF-8)"))?
                        .to_owned();
                    MeshSource::Obj {
                        path,
                        scale: r.f32("a mesh scale")?,
                    }
                }
                1 => MeshSource::Terrain {
                    cells: [r.u32("terrain cells")?, r.u32("terrain cells")?],
                    size: r.f32("a terrain size")?,
                    height: r.f32("a terrain height")?,
                    seed: r.u64("a terrain seed")?,
                },
                2 => MeshSource::Bowl {
                    radius: r.f32("a bowl radius")?,
                    depth: r.f32("a bowl depth")?,
                    rings: r.u32("bowl rings")?,
                    segments: r.u32("bowl segments")?,
                },
                _ => return Err(r.invalid("a mesh source")),
            },
        },
        6 => {
            let cell_size = r.f32("a heightfield cell size")?;
            let heights = match r.u8("a height source")? {
                0 => HeightSource::Noise {
                    rows: r.u32("heightfield rows")?,
                    columns: r.u32("heightfield columns")?,
                    amplitude: r.f32("a heightfield amplitude")?,
                    seed: r.u64("a heightfield seed")?,
                },
                1 => {
                    let rows = r.u32("heightfield rows")?;
                    let columns = r.u32("heightfield columns")?;
                    let n = r.count(4, "the height count")?;
                    HeightSource::Heights {
                        rows,
                        columns,
                        heights: (0..n)
                            .map(|_| r.f32("a height"))
                            .collect::<Result<_, _>>()?,
                    }
                }
                _ => return Err(r.invalid("a height source")),
            };
            ShapeDesc::HeightField { cell_size, heights }
        }
        7 if depth == 0 => {
            let n = r.count(SHAPE_MIN + 28, "the compound child count")?;
            let mut children = Vec::with_capacity(n);
            for _ in 0..n {
                children.push(ChildDesc {
                    shape: read_shape(r, depth + 1)?,
                    position: r.vec3("a compound child position")?,
                    rotation: r.quat("a compound child rotation")?,
                });
            }
            ShapeDesc::Compound { children }
        }
        _ => return Err(r.invalid("a shape")),
    })
}

fn write_body(w: &mut Writer, b: &Body) {
    w.pose(&b.pose);
    w.vec3(b.velocity);
    w.vec3(b.angular_velocity);
    w.f32(b.mass);
    w.vec3(b.inertia);
    w.f32(b.inv_mass);
    w.vec3(b.inv_inertia);
    w.u8(match b.kind {
        BodyKind::Dynamic => 0,
        BodyKind::Static => 1,
        BodyKind::Kinematic => 2,
    });
    w.bool(b.sensor);
    w.option_f32(b.friction);
    w.option_f32(b.restitution);
    w.option_f32(b.rolling_resistance);
    w.u32(b.groups.memberships);
    w.u32(b.groups.filter);
    w.u64(b.user_data);
    w.vec3(b.force);
    w.vec3(b.torque);
    w.bool(b.target.is_some());
    w.pose(&b.target.unwrap_or(Pose::IDENTITY));
    w.bool(b.sleeping);
    w.f32(b.sleep_time);
    w.bool(b.alive);
    w.u32(b.generation);
    w.bool(b.bullet);
}

fn read_body(r: &mut Reader, shape: Shape, half: Vec3) -> Result<Body, SnapshotError> {
    let pose = r.pose("a body pose")?;
    let velocity = r.vec3("a body velocity")?;
    let angular_velocity = r.vec3("a body angular velocity")?;
    let mass = r.number("a body mass")?;
    let inertia = Vec3::new(
        r.number("a body inertia")?,
        r.number("a body inertia")?,
        r.number("a body inertia")?,
    );
    let inv_mass = r.finite("an inverse mass")?;
    let inv_inertia = r.vec3("an inverse inertia")?;
    if inv_mass < 0.0 || inv_inertia.min_element() < 0.0 {
        return Err(r.invalid("an inverse mass or inertia (negative)"));
    }
    let kind = match r.u8("a body kind")? {
        0 => BodyKind::Dynamic,
        1 => BodyKind::Static,
        2 => BodyKind::Kinematic,
        _ => return Err(r.invalid("a body kind")),
    };
    let sensor = r.bool("a sensor flag")?;
    let friction = r.option_f32("a friction")?;
    let restitution = r.option_f32("a restitution")?;
    let rolling_resistance = if r.version >= 3 {
        r.option_f32("a rolling resistance")?
    } else {
        None
    };
    let materials_ok = friction.is_none_or(|mu| check_friction(mu).is_ok())
        && restitution.is_none_or(|e| check_restitution(e).is_ok())
        && rolling_resistance.is_none_or(|c| check_rolling_resistance(c).is_ok());
    if !materials_ok {
        return Err(r.invalid("a body material"));
    }
    let groups = CollisionGroups::new(r.u32("collision groups")?, r.u32("collision groups")?);
    let user_data = r.u64("a user datum")?;
    let force = r.vec3("a body force")?;
    let torque = r.vec3("a body torque")?;
    let has_target = r.bool("a kinematic target")?;
    let target = r.pose("a kinematic target")?;
    let sleeping = r.bool("a sleep flag")?;
    let sleep_time = r.finite("a sleep time")?;
    let alive = r.bool("a live flag")?;
    let generation = r.u32("a generation")?;
    let bullet = r.bool("a bullet flag")?;
    // What the world's edits keep true: only dynamic bodies sleep, only kinematic ones
    // have targets, static ones stand still.
    let still = velocity == Vec3::ZERO && angular_velocity == Vec3::ZERO;
    if (sleeping && kind != BodyKind::Dynamic)
        || (has_target && kind != BodyKind::Kinematic)
        || (kind == BodyKind::Static && !still)
    {
        return Err(r.invalid("a body's state for its kind"));
    }
    Ok(Body {
        shape,
        complex: None,
        local_aabb: Aabb {
            min: Vec3::ZERO,
            max: Vec3::ZERO,
        },
        local_half_extents: half,
        pose,
        velocity,
        angular_velocity,
        mass,
        inertia,
        inv_mass,
        inv_inertia,
        kind,
        sensor,
        friction,
        restitution,
        rolling_resistance,
        groups,
        user_data,
        force,
        torque,
        target: has_target.then_some(target),
        sleeping,
        sleep_time,
        alive,
        generation,
        bullet,
    })
}

fn write_contact(w: &mut Writer, c: &ContactPair) {
    w.u32(c.pair.lo);
    w.u32(c.pair.hi);
    w.u32(c.parts[0]);
    w.u32(c.parts[1]);
    w.vec3(c.manifold.normal);
    w.len(c.manifold.points.len());
    for p in &c.manifold.points {
        w.vec3(p.point);
        w.f32(p.distance);
        w.u32(p.feature);
    }
    c.impulses.iter().for_each(|i| w.f32(i.normal));
    w.vec3(c.friction.tangent);
    w.f32(c.friction.twist);
    for a in &c.anchors {
        [a.local_a, a.local_b, a.arm_a, a.arm_b]
            .into_iter()
            .for_each(|v| w.vec3(v));
    }
    w.pose(&c.frozen.relative);
    w.quat(c.frozen.rotation_a);
    w.quat(c.frozen.rotation_b);
    let flags = [c.touching, c.in_contact, c.was_in_contact, c.kept];
    w.u8(flags.iter().rev().fold(0, |acc, &f| acc << 1 | f as u8));
    w.f32(c.step_impulse);
}

/// The most points a manifold holds (box–box clipping, unreduced).
const MAX_POINTS: usize = 8;

fn read_contact(r: &mut Reader, version: u32) -> Result<ContactPair, SnapshotError> {
    let (lo, hi) = (r.u32("a contact pair")?, r.u32("a contact pair")?);
    let parts = if version >= 2 {
        [r.u32("a contact part")?, r.u32("a contact part")?]
    } else {
        [0, 0]
    };
    let mut manifold = Manifold {
        normal: r.vec3("a manifold normal")?,
        ..Manifold::default()
    };
    let points = r.count(20, "a manifold's point count")?;
    if points > MAX_POINTS {
        return Err(r.invalid("a manifold's point count"));
    }
    for _ in 0..points {
        manifold.points.push(ContactPoint {
            point: r.vec3("a contact point")?,
            distance: r.finite("a contact distance")?,
            feature: r.u32("a contact feature")?,
        });
    }
    let mut impulses = [CachedImpulse::default(); 4];
    for i in &mut impulses {
        i.normal = r.finite("a warm-start impulse")?;
    }
    let friction = CachedFriction {
        tangent: r.vec3("a friction impulse")?,
        twist: r.finite("a twist impulse")?,
    };
    let mut anchors = [Anchor::default(); 4];
    for a in &mut anchors {
        a.local_a = r.vec3("a contact anchor")?;
        a.local_b = r.vec3("a contact anchor")?;
        a.arm_a = r.vec3("a contact lever arm")?;
        a.arm_b = r.vec3("a contact lever arm")?;
    }
    let frozen = Frozen {
        relative: r.pose("a pair's relative pose")?,
        rotation_a: r.quat("a pair's rotation")?,
        rotation_b: r.quat("a pair's rotation")?,
    };
    let flags = r.u8("contact flags")?;
    if flags >> 4 != 0 {
        return Err(r.invalid("contact flags"));
    }
    let flag = |bit: u8| flags >> bit & 1 == 1;
    Ok(ContactPair {
        pair: Pair { lo, hi },
        parts,
        manifold,
        impulses,
        friction,
        anchors,
        frozen,
        touching: flag(0),
        in_contact: flag(1),
        was_in_contact: flag(2),
        kept: flag(3),
        step_impulse: r.finite("a step impulse")?,
    })
}

fn write_event(w: &mut Writer, e: &ContactEvent) {
    w.bool(e.kind == ContactEventKind::End);
    for id in [e.a, e.b] {
        w.u32(id.index());
        w.u32(id.generation());
    }
    w.vec3(e.normal);
    w.vec3(e.point);
    w.f32(e.depth);
    w.f32(e.normal_impulse);
}

fn read_event(r: &mut Reader) -> Result<ContactEvent, SnapshotError> {
    let kind = if r.bool("an event kind")? {
        ContactEventKind::End
    } else {
        ContactEventKind::Begin
    };
    let mut id = || -> Result<BodyId, SnapshotError> {
        Ok(BodyId::new(
            r.u32("an event body")?,
            r.u32("an event body")?,
        ))
    };
    let (a, b) = (id()?, id()?);
    Ok(ContactEvent {
        kind,
        a,
        b,
        normal: r.vec3("an event normal")?,
        point: r.vec3("an event point")?,
        depth: r.finite("an event depth")?,
        normal_impulse: r.finite("an event impulse")?,
    })
}
