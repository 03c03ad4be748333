//! The calls a game makes on a world between steps, as values: the edits that change
//! it ([`Edit`]) and the queries that read it ([`QueryCall`], with their answers), which
//! a live-session recording stores in order and replays on the same steps.

use crate::body::BodyId;
use crate::filter::CollisionGroups;
use crate::query::{QueryFilter, RayHit, ShapeHit};
use crate::scene::{BodyDesc, BodyError, BodyKind, Scene};
use crate::{World, WorldConfig, WorldError};
use glam::{Quat, Vec3};
use impact_narrow::contact::Shape;
use impact_narrow::{Capsule, Pose, Ray, Sphere};
use std::fmt;

/// One mutating call on a [`World`], with its arguments. [`Edit::apply`] makes the call;
/// [`Edit::encode`] and [`Edit::decode`] store it with every float as its bits.
#[derive(Clone, Debug, PartialEq)]
pub enum Edit {
    /// [`World::add_body`].
    AddBody(Box<BodyDesc>),
    /// [`World::remove_body`].
    RemoveBody(BodyId),
    /// [`World::set_pose`].
    SetPose(BodyId, Pose),
    /// [`World::set_velocity`]: linear, angular.
    SetVelocity(BodyId, Vec3, Vec3),
    /// [`World::apply_impulse`]: impulse, world point.
    ApplyImpulse(BodyId, Vec3, Vec3),
    /// [`World::apply_angular_impulse`].
    ApplyAngularImpulse(BodyId, Vec3),
    /// [`World::apply_force`].
    ApplyForce(BodyId, Vec3),
    /// [`World::apply_torque`].
    ApplyTorque(BodyId, Vec3),
    /// [`World::set_kinematic_target`].
    SetKinematicTarget(BodyId, Pose),
    /// [`World::set_kind`].
    SetKind(BodyId, BodyKind),
    /// [`World::set_friction`].
    SetFriction(BodyId, Option<f32>),
    /// [`World::set_restitution`].
    SetRestitution(BodyId, Option<f32>),
    /// [`World::set_groups`].
    SetGroups(BodyId, CollisionGroups),
    /// [`World::set_user_data`].
    SetUserData(BodyId, u64),
    /// [`World::set_gravity`].
    SetGravity(Vec3),
    /// [`World::set_config`].
    SetConfig(WorldConfig),
}

/// Why an edit could not be made or read back.
#[derive(Clone, Debug, PartialEq)]
pub enum EditError {
    /// The world refused the call.
    World(WorldError),
    /// [`World::add_body`] refused the description.
    Body(BodyError),
    /// The stored edit is corrupt (unknown tag, short payload, unreadable text).
    Format(String),
}

impl fmt::Display for EditError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EditError::World(e) => write!(f, "{e}"),
            EditError::Body(e) => write!(f, "add_body: {e}"),
            EditError::Format(m) => write!(f, "corrupt edit: {m}"),
        }
    }
}

impl std::error::Error for EditError {}

impl From<WorldError> for EditError {
    fn from(e: WorldError) -> Self {
        EditError::World(e)
    }
}

const KINDS: [BodyKind; 3] = [BodyKind::Dynamic, BodyKind::Static, BodyKind::Kinematic];

impl Edit {
    /// The call's name, as on [`World`].
    pub fn name(&self) -> &'static str {
        Edit::NAMES[self.tag() as usize]
    }

    /// The method names, indexed by tag.
    pub const NAMES: [&'static str; 16] = [
        "add_body",
        "remove_body",
        "set_pose",
        "set_velocity",
        "apply_impulse",
        "apply_angular_impulse",
        "apply_force",
        "apply_torque",
        "set_kinematic_target",
        "set_kind",
        "set_friction",
        "set_restitution",
        "set_groups",
        "set_user_data",
        "set_gravity",
        "set_config",
    ];

    /// The byte that starts this edit in a recording (its index in [`Edit::NAMES`]).
    pub fn tag(&self) -> u8 {
        match self {
            Edit::AddBody(_) => 0,
            Edit::RemoveBody(_) => 1,
            Edit::SetPose(..) => 2,
            Edit::SetVelocity(..) => 3,
            Edit::ApplyImpulse(..) => 4,
            Edit::ApplyAngularImpulse(..) => 5,
            Edit::ApplyForce(..) => 6,
            Edit::ApplyTorque(..) => 7,
            Edit::SetKinematicTarget(..) => 8,
            Edit::SetKind(..) => 9,
            Edit::SetFriction(..) => 10,
            Edit::SetRestitution(..) => 11,
            Edit::SetGroups(..) => 12,
            Edit::SetUserData(..) => 13,
            Edit::SetGravity(_) => 14,
            Edit::SetConfig(_) => 15,
        }
    }

    /// Makes the call on `world`; returns the new body's handle for
    /// [`Edit::AddBody`]. On an error the world is as the call leaves it (unchanged
    /// for every validated argument).
    pub fn apply(&self, world: &mut World) -> Result<Option<BodyId>, EditError> {
        match self {
            Edit::AddBody(desc) => return world.add_body(desc).map(Some).map_err(EditError::Body),
            &Edit::RemoveBody(id) => world.remove_body(id)?,
            &Edit::SetPose(id, pose) => world.set_pose(id, pose)?,
            &Edit::SetVelocity(id, v, w) => world.set_velocity(id, v, w)?,
            &Edit::ApplyImpulse(id, j, p) => world.apply_impulse(id, j, p)?,
            &Edit::ApplyAngularImpulse(id, j) => world.apply_angular_impulse(id, j)?,
            &Edit::ApplyForce(id, f) => world.apply_force(id, f)?,
            &Edit::ApplyTorque(id, t) => world.apply_torque(id, t)?,
            &Edit::SetKinematicTarget(id, pose) => world.set_kinematic_target(id, pose)?,
            &Edit::SetKind(id, kind) => world.set_kind(id, kind)?,
            &Edit::SetFriction(id, f) => world.set_friction(id, f)?,
            &Edit::SetRestitution(id, e) => world.set_restitution(id, e)?,
            &Edit::SetGroups(id, g) => world.set_groups(id, g)?,
            &Edit::SetUserData(id, d) => world.set_user_data(id, d)?,
            &Edit::SetGravity(g) => world.set_gravity(g)?,
            &Edit::SetConfig(config) => world.set_config(config)?,
        }
        Ok(None)
    }

    /// Appends the tag and the payload: a handle as index then generation (u32 each),
    /// floats as their bits, an option as a u32 flag then the value, a kind as a u32
    /// (0 dynamic, 1 static, 2 kinematic); a body description or a configuration as a
    /// u32 length and RON text (the `Body(...)` alone, or a scene with the configuration
    /// and no bodies), whose floats read back bit for bit.
    pub fn encode(&self, out: &mut Vec<u8>) {
        out.push(self.tag());
        let id = |out: &mut Vec<u8>, id: BodyId| {
            out.extend_from_slice(&id.index().to_le_bytes());
            out.extend_from_slice(&id.generation().to_le_bytes());
        };
        let f = |out: &mut Vec<u8>, xs: &[f32]| {
            for x in xs {
                out.extend_from_slice(&x.to_bits().to_le_bytes());
            }
        };
        let pose = |out: &mut Vec<u8>, p: &Pose| {
            f(out, &p.translation.to_array());
            f(out, &p.rotation.to_array());
        };
        let opt = |out: &mut Vec<u8>, x: Option<f32>| {
            out.extend_from_slice(&u32::from(x.is_some()).to_le_bytes());
            f(out, &[x.unwrap_or(0.0)]);
        };
        let text = |out: &mut Vec<u8>, ron: &str| {
            out.extend_from_slice(&(ron.len() as u32).to_le_bytes());
            out.extend_from_slice(ron.as_bytes());
        };
        match self {
            // Serialising a plain derived struct cannot fail.
            Edit::AddBody(desc) => text(out, &ron::ser::to_string(&**desc).unwrap_or_default()),
            &Edit::RemoveBody(i) => id(out, i),
            Edit::SetPose(i, p) | Edit::SetKinematicTarget(i, p) => {
                id(out, *i);
                pose(out, p);
            }
            &Edit::SetVelocity(i, a, b) | &Edit::ApplyImpulse(i, a, b) => {
                id(out, i);
                f(out, &a.to_array());
                f(out, &b.to_array());
            }
            &Edit::ApplyAngularImpulse(i, v)
            | &Edit::ApplyForce(i, v)
            | &Edit::ApplyTorque(i, v) => {
                id(out, i);
                f(out, &v.to_array());
            }
            &Edit::SetKind(i, kind) => {
                id(out, i);
                let k = KINDS.iter().position(|&k| k == kind).unwrap_or(0) as u32;
                out.extend_from_slice(&k.to_le_bytes());
            }
            &Edit::SetFriction(i, x) | &Edit::SetRestitution(i, x) => {
                id(out, i);
                opt(out, x);
            }
            &Edit::SetGroups(i, g) => {
                id(out, i);
                out.extend_from_slice(&g.memberships.to_le_bytes());
                out.extend_from_slice(&g.filter.to_le_bytes());
            }
            &Edit::SetUserData(i, d) => {
                id(out, i);
                out.extend_from_slice(&d.to_le_bytes());
            }
            &Edit::SetGravity(g) => f(out, &g.to_array()),
            Edit::SetConfig(config) => text(out, &Scene::of_config(config).to_ron_string()),
        }
    }

    /// Reads one edit written by [`Edit::encode`] from the front of `bytes`; returns it
    /// and the bytes it took.
    pub fn decode(bytes: &[u8]) -> Result<(Edit, usize), EditError> {
        let mut r = Reader { bytes, at: 0 };
        let tag = r.take(1)?[0];
        let edit = match tag {
            0 => {
                let len = r.words::<1>()?[0] as usize;
                let text = std::str::from_utf8(r.take(len)?)
                    .map_err(|e| EditError::Format(format!("add_body: {e}")))?;
                let desc: BodyDesc = ron::de::from_str(text)
                    .map_err(|e| EditError::Format(format!("add_body: {e}")))?;
                Edit::AddBody(Box::new(desc))
            }
            15 => {
                let len = r.words::<1>()?[0] as usize;
                let text = std::str::from_utf8(r.take(len)?)
                    .map_err(|e| EditError::Format(format!("set_config: {e}")))?;
                let scene = Scene::from_ron_str(text, "<set_config>")
                    .map_err(|e| EditError::Format(e.to_string()))?;
                Edit::SetConfig(scene.config())
            }
            14 => Edit::SetGravity(vec3(&r.words::<3>()?)),
            1..=13 => {
                let [index, generation] = r.words::<2>()?;
                let id = BodyId::new(index, generation);
                match tag {
                    1 => Edit::RemoveBody(id),
                    2 => Edit::SetPose(id, pose(&r.words::<7>()?)),
                    3 => {
                        let w = r.words::<6>()?;
                        Edit::SetVelocity(id, vec3(&w[..3]), vec3(&w[3..]))
                    }
                    4 => {
                        let w = r.words::<6>()?;
                        Edit::ApplyImpulse(id, vec3(&w[..3]), vec3(&w[3..]))
                    }
                    5 => Edit::ApplyAngularImpulse(id, vec3(&r.words::<3>()?)),
                    6 => Edit::ApplyForce(id, vec3(&r.words::<3>()?)),
                    7 => Edit::ApplyTorque(id, vec3(&r.words::<3>()?)),
                    8 => Edit::SetKinematicTarget(id, pose(&r.words::<7>()?)),
                    9 => {
                        let k = r.words::<1>()?[0] as usize;
                        let kind = *KINDS
                            .get(k)
                            .ok_or_else(|| EditError::Format(format!("body kind {k}")))?;
                        Edit::SetKind(id, kind)
                    }
                    10 => Edit::SetFriction(id, option(r.words::<2>()?)),
                    11 => Edit::SetRestitution(id, option(r.words::<2>()?)),
                    12 => {
                        let [memberships, filter] = r.words::<2>()?;
                        Edit::SetGroups(
                            id,
                            CollisionGroups {
                                memberships,
                                filter,
                            },
                        )
                    }
                    _ => {
                        let [lo, hi] = r.words::<2>()?;
                        Edit::SetUserData(id, u64::from(lo) | (u64::from(hi) << 32))
                    }
                }
            }
            t => return Err(EditError::Format(format!("unknown edit tag {t}"))),
        };
        Ok((edit, r.at))
    }
}

fn vec3(w: &[u32]) -> Vec3 {
    Vec3::new(
        f32::from_bits(w[0]),
        f32::from_bits(w[1]),
        f32::from_bits(w[2]),
    )
}

fn pose(w: &[u32; 7]) -> Pose {
    let f = w.map(f32::from_bits);
    Pose {
        translation: Vec3::new(f[0], f[1], f[2]),
        rotation: Quat::from_xyzw(f[3], f[4], f[5], f[6]),
    }
}

fn option([flag, bits]: [u32; 2]) -> Option<f32> {
    (flag != 0).then_some(f32::from_bits(bits))
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], EditError> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or_else(|| EditError::Format("the edit ends early".into()))?;
        let out = &self.bytes[self.at..end];
        self.at = end;
        Ok(out)
    }

    fn words<const N: usize>(&mut self) -> Result<[u32; N], EditError> {
        let b = self.take(4 * N)?;
        let mut out = [0; N];
        for (w, c) in out.iter_mut().zip(b.chunks_exact(4)) {
            *w = u32::from_le_bytes([c[0], c[1], c[2], c[3]]);
        }
        Ok(out)
    }
}

/// The inputs of one world query (the filter apart): what [`World::cast_ray`],
/// [`World::cast_ray_all`], [`World::overlap_shape`] and [`World::cast_shape`] take.
#[derive(Clone, Debug, PartialEq)]
pub enum Query {
    /// [`World::cast_ray`]: the ray and `max_t`.
    CastRay(Ray, f32),
    /// [`World::cast_ray_all`]: the ray and `max_t`.
    CastRayAll(Ray, f32),
    /// [`World::overlap_shape`]: the shape (`None` where it is not stored: a convex
    /// polytope, which is kept by its vertices and faces, not by numbers that rebuild it
    /// bit for bit) and its pose.
    OverlapShape(Option<Shape>, Pose),
    /// [`World::cast_shape`]: the shape (as for `OverlapShape`), its start pose, the
    /// translation and `max_t`.
    CastShape(Option<Shape>, Pose, Vec3, f32),
}

/// What a world query answered.
#[derive(Clone, Debug, PartialEq)]
pub enum Answer {
    /// [`World::cast_ray`]'s first hit.
    Hit(Option<RayHit>),
    /// [`World::cast_ray_all`]'s hits, in its order.
    Hits(Vec<RayHit>),
    /// [`World::overlap_shape`]'s bodies, in its order.
    Bodies(Vec<BodyId>),
    /// [`World::cast_shape`]'s first hit.
    ShapeHit(Option<ShapeHit>),
}

/// One world query a game made between steps, as recorded: its inputs, its filter as
/// far as it can be stored, and its answer, every float as its bits.
///
/// A [`QueryFilter`]'s predicate is a closure, which cannot be stored: the recording
/// keeps only whether there was one ([`QueryCall::predicate`]). Such a query, or one
/// whose shape is not stored, cannot be asked again exactly, so a replay does not check
/// it ([`QueryCall::rerun`] returns `None`); its answer stays in the file for reading.
#[derive(Clone, Debug, PartialEq)]
pub struct QueryCall {
    /// The query's inputs.
    pub query: Query,
    /// The filter's groups.
    pub groups: CollisionGroups,
    /// The filter's excluded bodies.
    pub exclude: Vec<BodyId>,
    /// Whether the filter had a predicate (not stored).
    pub predicate: bool,
    /// The answer the world gave.
    pub answer: Answer,
}

/// The tag of the first query kind; query kinds follow the edits' tags.
const QUERY_TAG: u8 = Edit::NAMES.len() as u8;

impl QueryCall {
    /// The query method names, indexed by tag minus [`Edit::NAMES`]' length.
    pub const NAMES: [&'static str; 4] =
        ["cast_ray", "cast_ray_all", "overlap_shape", "cast_shape"];

    /// The tag of a query (after the edits' tags).
    pub fn tag(&self) -> u8 {
        QUERY_TAG
            + match self.query {
                Query::CastRay(..) => 0,
                Query::CastRayAll(..) => 1,
                Query::OverlapShape(..) => 2,
                Query::CastShape(..) => 3,
            }
    }

    /// Whether a recorded entry whose first byte is `tag` is a query.
    pub fn is_query_tag(tag: u8) -> bool {
        (QUERY_TAG..QUERY_TAG + Self::NAMES.len() as u8).contains(&tag)
    }

    /// The query's method name, as on [`World`].
    pub fn name(&self) -> &'static str {
        Self::NAMES[(self.tag() - QUERY_TAG) as usize]
    }

    /// Asks the world the same query again; `None` where it cannot be asked exactly
    /// (the filter had a predicate, or the shape is not stored).
    pub fn rerun(&self, world: &World) -> Option<Answer> {
        if self.predicate {
            return None;
        }
        let filter = QueryFilter {
            groups: self.groups,
            exclude: &self.exclude,
            predicate: None,
        };
        Some(match &self.query {
            Query::CastRay(ray, max_t) => Answer::Hit(world.cast_ray(ray, *max_t, &filter)),
            Query::CastRayAll(ray, max_t) => {
                let mut out = Vec::new();
                world.cast_ray_all(ray, *max_t, &filter, &mut out);
                Answer::Hits(out)
            }
            Query::OverlapShape(shape, pose) => {
                let mut out = Vec::new();
                world.overlap_shape(shape.as_ref()?, pose, &filter, &mut out);
                Answer::Bodies(out)
            }
            Query::CastShape(shape, pose, translation, max_t) => Answer::ShapeHit(
                world.cast_shape(shape.as_ref()?, pose, *translation, *max_t, &filter),
            ),
        })
    }

    /// Appends the tag, the filter (memberships and filter u32, predicate flag u32,
    /// excluded count u32 and handles), the inputs (floats as bits; a shape as a u32
    /// kind, 0 for one not stored, and its numbers) and the answer ([`Answer::encode`]).
    pub fn encode(&self, out: &mut Vec<u8>) {
        let filter = QueryFilter {
            groups: self.groups,
            exclude: &self.exclude,
            predicate: None,
        };
        let inputs = |out: &mut Vec<u8>| match &self.query {
            Query::CastRay(ray, max_t) | Query::CastRayAll(ray, max_t) => {
                put_ray(out, ray, *max_t);
            }
            Query::OverlapShape(shape, pose) => {
                put_shape(out, shape.as_ref());
                put_pose(out, pose);
            }
            Query::CastShape(shape, pose, translation, max_t) => {
                put_shape(out, shape.as_ref());
                put_pose(out, pose);
                put_floats(out, &translation.to_array());
                put_floats(out, &[*max_t]);
            }
        };
        QueryCall::write(out, self.tag(), &filter, self.predicate, inputs);
        self.answer.encode(out);
    }

    /// Appends a query's tag, filter (with `predicate`, whether it had one) and inputs
    /// (`inputs` writes them); its answer follows ([`Answer::encode`] or the `put_*`
    /// writers), so that a recorder stores a query without building a [`QueryCall`].
    pub(crate) fn write(
        out: &mut Vec<u8>,
        tag: u8,
        filter: &QueryFilter,
        predicate: bool,
        inputs: impl FnOnce(&mut Vec<u8>),
    ) {
        out.push(tag);
        out.extend_from_slice(&filter.groups.memberships.to_le_bytes());
        out.extend_from_slice(&filter.groups.filter.to_le_bytes());
        out.extend_from_slice(&u32::from(predicate).to_le_bytes());
        out.extend_from_slice(&(filter.exclude.len() as u32).to_le_bytes());
        for &id in filter.exclude {
            put_id(out, id);
        }
        inputs(out);
    }

    /// The tag of [`World::cast_ray`] in a recording.
    pub(crate) const CAST_RAY: u8 = QUERY_TAG;
    /// The tag of [`World::cast_ray_all`].
    pub(crate) const CAST_RAY_ALL: u8 = QUERY_TAG + 1;
    /// The tag of [`World::overlap_shape`].
    pub(crate) const OVERLAP_SHAPE: u8 = QUERY_TAG + 2;
    /// The tag of [`World::cast_shape`].
    pub(crate) const CAST_SHAPE: u8 = QUERY_TAG + 3;

    /// Reads one query written by [`QueryCall::encode`] from the front of `bytes`;
    /// returns it, the bytes it took and the offset of its answer among them.
    pub fn decode(bytes: &[u8]) -> Result<(QueryCall, usize, usize), EditError> {
        let mut r = Reader { bytes, at: 0 };
        let tag = r.take(1)?[0];
        let [memberships, groups_filter, predicate, count] = r.words::<4>()?;
        if count as usize > r.bytes.len() / 8 {
            return Err(EditError::Format(format!("{count} excluded bodies")));
        }
        let exclude = (0..count)
            .map(|_| r.words::<2>().map(|[i, g]| BodyId::new(i, g)))
            .collect::<Result<Vec<_>, _>>()?;
        let query = match tag {
            Self::CAST_RAY | Self::CAST_RAY_ALL => {
                let w = r.words::<7>()?;
                let ray = Ray {
                    origin: vec3(&w[..3]),
                    dir: vec3(&w[3..6]),
                };
                let max_t = f32::from_bits(w[6]);
                if tag == Self::CAST_RAY {
                    Query::CastRay(ray, max_t)
                } else {
                    Query::CastRayAll(ray, max_t)
                }
            }
            Self::OVERLAP_SHAPE => Query::OverlapShape(read_shape(&mut r)?, pose(&r.words::<7>()?)),
            Self::CAST_SHAPE => {
                let shape = read_shape(&mut r)?;
                let at = pose(&r.words::<7>()?);
                let w = r.words::<4>()?;
                Query::CastShape(shape, at, vec3(&w[..3]), f32::from_bits(w[3]))
            }
            t => return Err(EditError::Format(format!("unknown query tag {t}"))),
        };
        let answer_at = r.at;
        let answer = match tag {
            Self::CAST_RAY => Answer::Hit(read_ray_hit(&mut r)?),
            Self::CAST_RAY_ALL => {
                let n = r.words::<1>()?[0] as usize;
                if n > r.bytes.len() / 36 {
                    return Err(EditError::Format(format!("{n} ray hits")));
                }
                let mut hits = Vec::with_capacity(n);
                for _ in 0..n {
                    hits.push(ray_hit(&r.words::<9>()?));
                }
                Answer::Hits(hits)
            }
            Self::OVERLAP_SHAPE => {
                let n = r.words::<1>()?[0] as usize;
                if n > r.bytes.len() / 8 {
                    return Err(EditError::Format(format!("{n} overlapping bodies")));
                }
                let bodies = (0..n)
                    .map(|_| r.words::<2>().map(|[i, g]| BodyId::new(i, g)))
                    .collect::<Result<Vec<_>, _>>()?;
                Answer::Bodies(bodies)
            }
            _ => {
                let [flag] = r.words::<1>()?;
                let w = r.words::<9>()?;
                Answer::ShapeHit((flag != 0).then(|| {
                    let h = ray_hit(&w);
                    ShapeHit {
                        body: h.body,
                        t: h.t,
                        point: h.point,
                        normal: h.normal,
                    }
                }))
            }
        };
        let call = QueryCall {
            query,
            groups: CollisionGroups {
                memberships,
                filter: groups_filter,
            },
            exclude,
            predicate: predicate != 0,
            answer,
        };
        Ok((call, r.at, answer_at))
    }
}

impl Answer {
    /// Appends the answer: a first hit as a u32 flag then handle, `t`, point and normal
    /// (9 words, zero when absent); a list as a u32 count then its hits or handles.
    pub fn encode(&self, out: &mut Vec<u8>) {
        match self {
            Answer::Hit(hit) => put_ray_hit(out, hit.as_ref()),
            Answer::Hits(hits) => put_ray_hits(out, hits),
            Answer::Bodies(ids) => put_ids(out, ids),
            Answer::ShapeHit(hit) => put_shape_hit(out, hit.as_ref()),
        }
    }

    /// Whether two answers are the same bit for bit.
    pub fn same_bits(&self, other: &Answer) -> bool {
        let (mut a, mut b) = (Vec::new(), Vec::new());
        self.encode(&mut a);
        other.encode(&mut b);
        a == b
    }
}

fn put_id(out: &mut Vec<u8>, id: BodyId) {
    out.extend_from_slice(&id.index().to_le_bytes());
    out.extend_from_slice(&id.generation().to_le_bytes());
}

fn put_floats(out: &mut Vec<u8>, xs: &[f32]) {
    for x in xs {
        out.extend_from_slice(&x.to_bits().to_le_bytes());
    }
}

fn put_pose(out: &mut Vec<u8>, p: &Pose) {
    put_floats(out, &p.translation.to_array());
    put_floats(out, &p.rotation.to_array());
}

pub(crate) fn put_ray(out: &mut Vec<u8>, ray: &Ray, max_t: f32) {
    put_floats(out, &ray.origin.to_array());
    put_floats(out, &ray.dir.to_array());
    put_floats(out, &[max_t]);
}

/// A shape as a u32 kind (0 not stored, 1 ball, 2 capsule, 3 box, 4 plane) and its
/// numbers.
pub(crate) fn put_shape(out: &mut Vec<u8>, shape: Option<&Shape>) {
    let (kind, xs): (u32, &[f32]) = match shape {
        Some(Shape::Sphere(s)) => (1, &[s.center.x, s.center.y, s.center.z, s.radius]),
        Some(Shape::Capsule(c)) => (2, &[c.a.x, c.a.y, c.a.z, c.b.x, c.b.y, c.b.z, c.radius]),
        Some(Shape::Box { half_extents: h }) => (3, &[h.x, h.y, h.z]),
        Some(Shape::Plane { normal: n, offset }) => (4, &[n.x, n.y, n.z, *offset]),
        _ => (0, &[]),
    };
    out.extend_from_slice(&kind.to_le_bytes());
    put_floats(out, xs);
}

pub(crate) fn put_shape_and_pose(out: &mut Vec<u8>, shape: &Shape, at: &Pose) {
    put_shape(out, Some(shape));
    put_pose(out, at);
}

pub(crate) fn put_cast(out: &mut Vec<u8>, translation: Vec3, max_t: f32) {
    put_floats(out, &translation.to_array());
    put_floats(out, &[max_t]);
}

fn put_hit(out: &mut Vec<u8>, hit: Option<(BodyId, f32, Vec3, Vec3)>) {
    out.extend_from_slice(&u32::from(hit.is_some()).to_le_bytes());
    let (body, t, point, normal) = hit.unwrap_or((BodyId::new(0, 0), 0.0, Vec3::ZERO, Vec3::ZERO));
    put_id(out, body);
    put_floats(out, &[t]);
    put_floats(out, &point.to_array());
    put_floats(out, &normal.to_array());
}

pub(crate) fn put_ray_hit(out: &mut Vec<u8>, hit: Option<&RayHit>) {
    put_hit(out, hit.map(|h| (h.body, h.t, h.point, h.normal)));
}

pub(crate) fn put_shape_hit(out: &mut Vec<u8>, hit: Option<&ShapeHit>) {
    put_hit(out, hit.map(|h| (h.body, h.t, h.point, h.normal)));
}

pub(crate) fn put_ray_hits(out: &mut Vec<u8>, hits: &[RayHit]) {
    out.extend_from_slice(&(hits.len() as u32).to_le_bytes());
    for h in hits {
        put_id(out, h.body);
        put_floats(out, &[h.t]);
        put_floats(out, &h.point.to_array());
        put_floats(out, &h.normal.to_array());
    }
}

pub(crate) fn put_ids(out: &mut Vec<u8>, ids: &[BodyId]) {
    out.extend_from_slice(&(ids.len() as u32).to_le_bytes());
    for &id in ids {
        put_id(out, id);
    }
}

/// A hit's handle, `t`, point and normal from 9 words.
fn ray_hit(w: &[u32; 9]) -> RayHit {
    RayHit {
        body: BodyId::new(w[0], w[1]),
        t: f32::from_bits(w[2]),
        point: vec3(&w[3..6]),
        normal: vec3(&w[6..9]),
    }
}

fn read_ray_hit(r: &mut Reader) -> Result<Option<RayHit>, EditError> {
    let [flag] = r.words::<1>()?;
    let w = r.words::<9>()?;
    Ok((flag != 0).then(|| ray_hit(&w)))
}

fn read_shape(r: &mut Reader) -> Result<Option<Shape>, EditError> {
    let [kind] = r.words::<1>()?;
    Ok(match kind {
        0 => None,
        1 => {
            let w = r.words::<4>()?;
            Some(Shape::Sphere(Sphere {
                center: vec3(&w[..3]),
                radius: f32::from_bits(w[3]),
            }))
        }
        2 => {
            let w = r.words::<7>()?;
            Some(Shape::Capsule(Capsule {
                a: vec3(&w[..3]),
                b: vec3(&w[3..6]),
                radius: f32::from_bits(w[6]),
            }))
        }
        3 => Some(Shape::Box {
            half_extents: vec3(&r.words::<3>()?),
        }),
        4 => {
            let w = r.words::<4>()?;
            Some(Shape::Plane {
                normal: vec3(&w[..3]),
                offset: f32::from_bits(w[3]),
            })
        }
        k => return Err(EditError::Format(format!("query shape kind {k}"))),
    })
}
