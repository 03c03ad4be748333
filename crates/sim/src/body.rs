//! Bodies as the world stores them.

use crate::filter::CollisionGroups;
use crate::scene::{mass_of, BodyDesc, BodyError, BodyKind};
use glam::{Mat3, Mat3A, Quat, Vec3, Vec3A};
use impact_narrow::contact::Shape;
use impact_narrow::{Aabb, Pose};

/// A handle to a body in a [`World`](crate::World): its slot index. Handles of removed
/// bodies are reused by later additions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct BodyId(pub u32);

/// A rigid body.
#[derive(Clone, Debug)]
pub struct Body {
    pub(crate) shape: Shape,
    pub(crate) local_half_extents: Vec3,
    pub(crate) pose: Pose,
    pub(crate) velocity: Vec3,
    pub(crate) angular_velocity: Vec3,
    pub(crate) mass: f32,
    pub(crate) inv_mass: f32,
    pub(crate) inertia: Vec3,
    pub(crate) inv_inertia: Vec3,
    pub(crate) kind: BodyKind,
    pub(crate) sleeping: bool,
    pub(crate) sleep_time: f32,
    pub(crate) alive: bool,
    /// Which world queries see the body (see [`QueryFilter`](crate::QueryFilter)).
    pub(crate) groups: CollisionGroups,
    /// Swept against dynamic bodies too by the continuous stage.
    pub(crate) bullet: bool,
}

impl Body {
    /// Builds a body from a (validated) description.
    pub(crate) fn from_desc(desc: &BodyDesc) -> Result<Body, BodyError> {
        let shape = desc.shape.to_shape()?;
        let pose =
            Pose::new(desc.position, desc.rotation).map_err(|source| BodyError::Rotation {
                value: desc.rotation,
                source,
            })?;
        let mass = mass_of(desc);
        let props = desc.shape.mass_properties(mass);
        let dynamic = desc.kind == BodyKind::Dynamic;
        let inv = |x: f32| if dynamic && x > 0.0 { 1.0 / x } else { 0.0 };
        Ok(Body {
            shape,
            local_half_extents: desc.shape.local_half_extents(),
            pose,
            velocity: desc.velocity,
            angular_velocity: desc.angular_velocity,
            mass,
            inv_mass: inv(mass),
            inertia: props.inertia,
            inv_inertia: Vec3::new(
                inv(props.inertia.x),
                inv(props.inertia.y),
                inv(props.inertia.z),
            ),
            kind: desc.kind,
            sleeping: false,
            sleep_time: 0.0,
            alive: true,
            groups: CollisionGroups::ALL,
            bullet: desc.bullet,
        })
    }

    /// The shape in the body frame.
    pub fn shape(&self) -> &Shape {
        &self.shape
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

    /// Mass in kg (0 for static bodies).
    pub fn mass(&self) -> f32 {
        self.mass
    }

    /// Dynamic or static.
    pub fn kind(&self) -> BodyKind {
        self.kind
    }

    /// The body's collision groups (every group unless set).
    pub fn groups(&self) -> CollisionGroups {
        self.groups
    }

    /// Whether the continuous stage sweeps this body against dynamic bodies too.
    pub fn is_bullet(&self) -> bool {
        self.bullet
    }

    /// Whether the body is asleep (static bodies never are).
    pub fn is_sleeping(&self) -> bool {
        self.sleeping
    }

    /// Whether the solver moves this body in the next step.
    #[inline]
    pub(crate) fn is_awake_dynamic(&self) -> bool {
        self.alive && self.kind == BodyKind::Dynamic && !self.sleeping
    }

    /// Kinetic energy, J.
    pub fn kinetic_energy(&self) -> f32 {
        if self.kind == BodyKind::Static {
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
        shape_aabb(&self.shape, self.local_half_extents, &self.pose, margin)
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
