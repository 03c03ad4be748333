//! The calls that change a world between steps, as values: what a live-session
//! recording stores, in order, and replays on the same steps.

use crate::body::BodyId;
use crate::filter::CollisionGroups;
use crate::scene::{BodyDesc, BodyError, BodyKind, Scene};
use crate::{World, WorldConfig, WorldError};
use glam::{Quat, Vec3};
use impact_narrow::Pose;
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
