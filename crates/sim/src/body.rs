//! Bodies as the world stores them.

use crate::filter::CollisionGroups;
use crate::scene::{dynamic_mass_of, BodyDesc, BodyError, BodyKind, BuiltComplex, Complex};
use glam::{Mat3, Mat3A, Quat, Vec3, Vec3A};
use impact_narrow::contact::Shape;
use impact_narrow::{Aabb, Pose};

/// A handle to a body in a [`World`](crate::World): a slot index and the slot's
/// generation. A removed body's slot is reused by a later addition with the next
/// generation, so the old handle stays stale (every method rejects it with
/// [`WorldError::StaleHandle`](crate::WorldError::StaleHandle)) and never names the new
/// body. Ordered by index, then generation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct BodyId {
    index: u32,
    generation: u32,
}

impl BodyId {
    pub(crate) const fn new(index: u32, generation: u32) -> BodyId {
        BodyId { index, generation }
    }

    /// The slot: bodies of a world built from a scene have the indices `0..n` in scene
    /// order (generators expanded), all in generation 0.
    pub const fn index(self) -> u32 {
        self.index
    }

    /// How many bodies held this slot before this one.
    pub const fn generation(self) -> u32 {
        self.generation
    }
}

impl std::fmt::Display for BodyId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.generation == 0 {
            write!(f, "{}", self.index)
        } else {
            write!(f, "{} (generation {})", self.index, self.generation)
        }
    }
}

/// A rigid body.
#[derive(Clone, Debug)]
pub struct Body {
    /// The primitive; for a complex body, the box about its origin that holds it.
    pub(crate) shape: Shape,
    /// A mesh, heightfield or compound, shared with every body of the same
    /// description.
    pub(crate) complex: Option<Complex>,
    /// The complex shape's box in the body frame, kept (a mesh's would take a pass over
    /// its vertices); unused for primitives.
    pub(crate) local_aabb: Aabb,
    pub(crate) local_half_extents: Vec3,
    pub(crate) pose: Pose,
    pub(crate) velocity: Vec3,
    pub(crate) angular_velocity: Vec3,
    /// Mass and inertia as a dynamic body (kept for the other kinds too, so that
    /// [`World::set_kind`](crate::World::set_kind) can make one dynamic).
    pub(crate) mass: f32,
    pub(crate) inertia: Vec3,
    /// Zero unless dynamic.
    pub(crate) inv_mass: f32,
    pub(crate) inv_inertia: Vec3,
    pub(crate) kind: BodyKind,
    pub(crate) sensor: bool,
    pub(crate) friction: Option<f32>,
    pub(crate) restitution: Option<f32>,
    pub(crate) rolling_resistance: Option<f32>,
    pub(crate) groups: CollisionGroups,
    pub(crate) user_data: u64,
    /// Force and torque accumulated for the next step, world frame.
    pub(crate) force: Vec3,
    pub(crate) torque: Vec3,
    /// Where a kinematic body is to be at the end of the next step.
    pub(crate) target: Option<Pose>,
    pub(crate) sleeping: bool,
    pub(crate) sleep_time: f32,
    pub(crate) alive: bool,
    /// The slot's generation: the handle's while alive, the next one once removed.
    pub(crate) generation: u32,
    /// Swept against dynamic bodies too by the continuous stage.
    pub(crate) bullet: bool,
}

impl Body {
    /// Builds a body from a (validated) description, with its complex shape already
    /// built where it has one.
    pub(crate) fn from_desc(
        desc: &BodyDesc,
        built: Option<&BuiltComplex>,
    ) -> Result<Body, BodyError> {
        let mut pose =
            Pose::new(desc.position, desc.rotation).map_err(|source| BodyError::Rotation {
                value: desc.rotation,
                source,
            })?;
        let local_aabb = built.map_or(
            Aabb {
                min: Vec3::ZERO,
                max: Vec3::ZERO,
            },
            |b| b.complex.local_aabb(),
        );
        let (shape, complex, local_half_extents) = match built {
            Some(built) => {
                if built.offset != Pose::IDENTITY {
                    pose = pose.mul_pose(&built.offset);
                }
                let half = crate::scene::complex_half_extents(&built.complex.local_aabb());
                (
                    crate::scene::stand_in(&built.complex),
                    Some(built.complex.clone()),
                    half,
                )
            }
            None => (
                desc.shape.to_shape()?,
                None,
                desc.shape.local_half_extents(),
            ),
        };
        let mass = dynamic_mass_of(desc);
        let props = desc.shape.mass_properties(mass);
        let mut body = Body {
            shape,
            complex,
            local_aabb,
            local_half_extents,
            pose,
            velocity: desc.velocity,
            angular_velocity: desc.angular_velocity,
            mass,
            inertia: props.inertia,
            inv_mass: 0.0,
            inv_inertia: Vec3::ZERO,
            kind: desc.kind,
            sensor: desc.sensor,
            friction: desc.friction,
            restitution: desc.restitution,
            rolling_resistance: desc.rolling_resistance,
            groups: desc.groups,
            user_data: desc.user_data,
            force: Vec3::ZERO,
            torque: Vec3::ZERO,
            target: None,
            sleeping: false,
            sleep_time: 0.0,
            alive: true,
            generation: 0,
            bullet: desc.bullet,
        };
        body.set_kind(desc.kind);
        Ok(body)
    }

    /// Switches the kind, setting the inverse mass and inertia the solver sees.
    pub(crate) fn set_kind(&mut self, kind: BodyKind) {
        self.kind = kind;
        let dynamic = kind == BodyKind::Dynamic;
        let inv = |x: f32| if dynamic && x > 0.0 { 1.0 / x } else { 0.0 };
        self.inv_mass = inv(self.mass);
        self.inv_inertia = Vec3::new(
            inv(self.inertia.x),
            inv(self.inertia.y),
            inv(self.inertia.z),
        );
        if kind == BodyKind::Static {
            self.velocity = Vec3::ZERO;
            self.angular_velocity = Vec3::ZERO;
        }
        if kind != BodyKind::Kinematic {
            self.target = None;
        }
        if kind != BodyKind::Dynamic {
            self.sleeping = false;
            self.sleep_time = 0.0;
        }
    }

    /// The shape in the body frame: the primitive, or for a mesh, heightfield or
    /// compound body the box about its origin that holds it (see [`Body::collider`]).
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// The body's exact shape in the body frame, for impact-accel's contacts.
    pub fn collider(&self) -> impact_accel::contact::Collider<'_> {
        match &self.complex {
            Some(c) => c.collider(),
            None => impact_accel::contact::Collider::Shape(&self.shape),
        }
    }

    /// Whether the body is a mesh, heightfield or compound.
    pub fn is_complex(&self) -> bool {
        self.complex.is_some()
    }

    /// Pose of the centre of mass.
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// Linear velocity, m/s.
    pub fn velocity(&self) -> Vec3 {
        self.velocity
    }

    /// Angular velocity (world frame), rad/s.
    pub fn angular_velocity(&self) -> Vec3 {
        self.angular_velocity
    }

    /// Mass in kg; 0 for static and kinematic bodies (their mass is infinite: contacts
    /// never move them).
    pub fn mass(&self) -> f32 {
        if self.kind == BodyKind::Dynamic {
            self.mass
        } else {
            0.0
        }
    }

    /// Inverse mass, 1/kg (0 for static and kinematic bodies).
    pub fn inverse_mass(&self) -> f32 {
        self.inv_mass
    }

    /// Principal moments of inertia about the centre of mass, body frame, kg·m² (zero
    /// for static and kinematic bodies).
    pub fn inertia(&self) -> Vec3 {
        if self.kind == BodyKind::Dynamic {
            self.inertia
        } else {
            Vec3::ZERO
        }
    }

    /// Inverse inertia tensor, world frame (zero for static and kinematic bodies).
    pub fn inverse_inertia_world(&self) -> Mat3 {
        self.inv_inertia_world()
    }

    /// Dynamic, static or kinematic.
    pub fn kind(&self) -> BodyKind {
        self.kind
    }

    /// Whether the body is a sensor: it reports overlaps as contact events and takes no
    /// part in the solver.
    pub fn is_sensor(&self) -> bool {
        self.sensor
    }

    /// The body's own friction coefficient, if it has one (otherwise the `Friction`
    /// effect's applies).
    pub fn friction(&self) -> Option<f32> {
        self.friction
    }

    /// The body's own restitution, if it has one (otherwise the `Restitution` effect's
    /// applies).
    pub fn restitution(&self) -> Option<f32> {
        self.restitution
    }

    /// The body's own rolling resistance, if it has one (otherwise the
    /// `RollingResistance` effect's applies).
    pub fn rolling_resistance(&self) -> Option<f32> {
        self.rolling_resistance
    }

    /// The collision groups.
    pub fn groups(&self) -> CollisionGroups {
        self.groups
    }

    /// The user's datum.
    pub fn user_data(&self) -> u64 {
        self.user_data
    }

    /// Whether the continuous stage sweeps this body against dynamic bodies too.
    pub fn is_bullet(&self) -> bool {
        self.bullet
    }

    /// Whether the body is asleep (static and kinematic bodies never are).
    pub fn is_sleeping(&self) -> bool {
        self.sleeping
    }

    /// Whether the solver moves this body in the next step.
    #[inline]
    pub(crate) fn is_awake_dynamic(&self) -> bool {
        self.alive && self.kind == BodyKind::Dynamic && !self.sleeping
    }

    /// Whether the body can move in the next step: awake dynamic, or kinematic.
    #[inline]
    pub(crate) fn is_moving(&self) -> bool {
        self.is_awake_dynamic() || (self.alive && self.kind == BodyKind::Kinematic)
    }

    /// Kinetic energy, J (0 unless dynamic).
    pub fn kinetic_energy(&self) -> f32 {
        if self.kind != BodyKind::Dynamic {
            return 0.0;
        }
        let w_local = self.pose.rotation.inverse() * self.angular_velocity;
        0.5 * self.mass * self.velocity.length_squared()
            + 0.5 * (w_local * w_local * self.inertia).element_sum()
    }

    /// Inverse inertia tensor in world space.
    pub(crate) fn inv_inertia_world(&self) -> Mat3 {
        let r = Mat3::from_quat(self.pose.rotation);
        r * Mat3::from_diagonal(self.inv_inertia) * r.transpose()
    }

    /// World-space AABB of the shape, grown by `margin`.
    pub(crate) fn aabb(&self, margin: f32) -> Aabb {
        match &self.complex {
            Some(_) => moved_aabb(&self.local_aabb, &self.pose, margin),
            None => shape_aabb(&self.shape, self.local_half_extents, &self.pose, margin),
        }
    }
}

/// World-space AABB of `shape` at `pose`, grown by `margin`; `local_half_extents` bounds
/// a box or polytope about the local origin (unused for the other shapes).
pub(crate) fn shape_aabb(
    shape: &Shape,
    local_half_extents: Vec3,
    pose: &Pose,
    margin: f32,
) -> Aabb {
    let c = pose.translation;
    let half = match shape {
        Shape::Sphere(s) => {
            let center = pose.transform_point(s.center);
            let h = Vec3::splat(s.radius + margin);
            return Aabb {
                min: center - h,
                max: center + h,
            };
        }
        Shape::Capsule(cap) => {
            let a = pose.transform_point(cap.a);
            let b = pose.transform_point(cap.b);
            let h = Vec3::splat(cap.radius + margin);
            return Aabb {
                min: a.min(b) - h,
                max: a.max(b) + h,
            };
        }
        Shape::Plane { normal, offset } => return plane_aabb(*normal, *offset, margin),
        // Boxes and polytopes: the rotated local box, |R| h.
        _ => {
            let r = Mat3::from_quat(pose.rotation);
            let abs = Mat3::from_cols(r.x_axis.abs(), r.y_axis.abs(), r.z_axis.abs());
            abs * local_half_extents
        }
    };
    let h = half + Vec3::splat(margin);
    Aabb {
        min: c - h,
        max: c + h,
    }
}

/// The world box of the local box `b` carried by `pose`, grown by `margin`.
pub(crate) fn moved_aabb(b: &Aabb, pose: &Pose, margin: f32) -> Aabb {
    let centre = pose.transform_point((b.min + b.max) * 0.5);
    let r = Mat3::from_quat(pose.rotation);
    let abs = Mat3::from_cols(r.x_axis.abs(), r.y_axis.abs(), r.z_axis.abs());
    let h = abs * ((b.max - b.min) * 0.5) + Vec3::splat(margin);
    Aabb {
        min: centre - h,
        max: centre + h,
    }
}

/// How far a plane's AABB reaches: planes are infinite, broad phases are not.
const PLANE_EXTENT: f32 = 1.0e5;

fn plane_aabb(normal: Vec3, offset: f32, margin: f32) -> Aabb {
    let mut min = Vec3::splat(-PLANE_EXTENT);
    let mut max = Vec3::splat(PLANE_EXTENT);
    // An axis-aligned plane bounds its half-space on that axis; the solid side extends
    // one unit below the surface, enough for the narrow phase to see every contact.
    for axis in 0..3 {
        let n = normal[axis];
        if (n.abs() - 1.0).abs() < 1e-6 {
            let surface = offset * n;
            if n > 0.0 {
                max[axis] = surface + margin;
                min[axis] = surface - 1.0;
            } else {
                min[axis] = surface - margin;
                max[axis] = surface + 1.0;
            }
        }
    }
    Aabb { min, max }
}

/// Per-body state while a step runs: velocities and the motion since the step began.
/// Static and sleeping bodies have zero inverse mass and never change.
#[derive(Clone, Copy, Debug)]
/// SIMD-friendly (`Vec3A`, `Mat3A`): the solver's inner loops live on these.
pub(crate) struct BodyState {
    pub v: Vec3A,
    pub w: Vec3A,
    /// Translation since the start of the step.
    pub dp: Vec3A,
    /// Rotation since the start of the step.
    pub dq: Quat,
    pub inv_mass: f32,
    pub inv_i: Mat3A,
}

impl BodyState {
    pub const FIXED: BodyState = BodyState {
        v: Vec3A::ZERO,
        w: Vec3A::ZERO,
        dp: Vec3A::ZERO,
        dq: Quat::IDENTITY,
        inv_mass: 0.0,
        inv_i: Mat3A::ZERO,
    };
}
