//! Validation of one body and its mass properties.

use super::{BodyDesc, BodyError, BodyKind, MassDesc, ShapeDesc};
use glam::Vec3;
use impact_narrow::contact::Shape;
use impact_narrow::{Capsule, Pose, Sphere};
use std::f32::consts::PI;

/// Mass and principal inertia of a body about its centre of mass, in its local frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    /// kg.
    pub mass: f32,
    /// Diagonal of the inertia tensor in the body frame, kg·m².
    pub inertia: Vec3,
}

impl ShapeDesc {
    /// Volume of the shape (infinite for a plane; zero for a k-DOP whose slabs enclose
    /// nothing).
    pub fn volume(&self) -> f32 {
        match self {
            ShapeDesc::Sphere { radius } => 4.0 / 3.0 * PI * radius.powi(3),
            ShapeDesc::Capsule {
                half_height,
                radius,
            } => PI * radius * radius * (2.0 * half_height + 4.0 / 3.0 * radius),
            ShapeDesc::Box { half_extents } => {
                8.0 * half_extents.x * half_extents.y * half_extents.z
            }
            ShapeDesc::Kdop { slabs } => crate::adapter::kdop_polytope(slabs)
                .map(|p| p.volume())
                .unwrap_or(0.0),
            ShapeDesc::Plane { .. } | ShapeDesc::TriMesh { .. } | ShapeDesc::HeightField { .. } => {
                f32::INFINITY
            }
            ShapeDesc::Compound { children } => super::complex::principal(children)
                .map(|p| p.unit_mass)
                .unwrap_or(0.0),
        }
    }

    /// Half extents of the shape's local bounding box about the body origin.
    pub fn local_half_extents(&self) -> Vec3 {
        match self {
            ShapeDesc::Sphere { radius } => Vec3::splat(*radius),
            ShapeDesc::Capsule {
                half_height,
                radius,
            } => Vec3::new(*radius, half_height + radius, *radius),
            ShapeDesc::Box { half_extents } => *half_extents,
            ShapeDesc::Kdop { slabs } => {
                // The first three slabs of every k-DOP are the x, y, z face axes.
                let get = |i: usize| slabs.get(i).copied().unwrap_or(0.0).abs();
                Vec3::new(get(0).max(get(1)), get(2).max(get(3)), get(4).max(get(5)))
            }
            ShapeDesc::Plane { .. } => Vec3::ZERO,
            ShapeDesc::TriMesh { .. } | ShapeDesc::HeightField { .. } => {
                match super::complex::build(self) {
                    Ok(Some(built)) => {
                        super::complex::half_extents_about_origin(&built.complex.local_aabb())
                    }
                    _ => Vec3::ZERO,
                }
            }
            ShapeDesc::Compound { children } => super::complex::principal(children)
                .map(|p| super::complex::half_extents_about_origin(&p.compound.aabb()))
                .unwrap_or(Vec3::ZERO),
        }
    }

    /// Mass properties of the shape for a total mass `mass`, assuming uniform density.
    /// A k-DOP uses the inertia of its bounding box (an over-estimate that keeps it
    /// stable); a compound the principal moments of its children combined exactly.
    pub fn mass_properties(&self, mass: f32) -> MassProperties {
        let inertia = match self {
            ShapeDesc::Sphere { radius } => Vec3::splat(0.4 * mass * radius * radius),
            ShapeDesc::Capsule {
                half_height,
                radius,
            } => {
                // Cylinder plus two hemispheres, split by volume.
                let (r, l) = (*radius, 2.0 * half_height);
                let cylinder = PI * r * r * l;
                let ball = 4.0 / 3.0 * PI * r * r * r;
                let total = (cylinder + ball).max(f32::MIN_POSITIVE);
                let (mc, ms) = (mass * cylinder / total, mass * ball / total);
                let axial = mc * r * r / 2.0 + ms * 0.4 * r * r;
                let lateral = mc * (l * l / 12.0 + r * r / 4.0)
                    + ms * (0.4 * r * r + l * l / 4.0 + 3.0 * l * r / 8.0);
                Vec3::new(lateral, axial, lateral)
            }
            ShapeDesc::Box { .. } | ShapeDesc::Kdop { .. } => {
                let h = self.local_half_extents();
                let h2 = h * h;
                Vec3::new(h2.y + h2.z, h2.x + h2.z, h2.x + h2.y) * (mass / 3.0)
            }
            ShapeDesc::Plane { .. } | ShapeDesc::TriMesh { .. } | ShapeDesc::HeightField { .. } => {
                Vec3::ZERO
            }
            ShapeDesc::Compound { children } => match super::complex::principal(children) {
                Ok(p) => p.unit_inertia * (mass / p.unit_mass),
                Err(_) => Vec3::NAN,
            },
        };
        MassProperties { mass, inertia }
    }

    /// The narrow phase's shape (a k-DOP becomes its convex polytope), after the same
    /// checks a scene makes of it: a size that is not positive and finite, a zero or
    /// non-finite plane, or k-DOP slabs that are malformed or enclose nothing are a
    /// [`BodyError`] naming the field and its value.
    ///
    /// ```
    /// use impact_sim::scene::{BodyError, ShapeDesc};
    /// let flat = ShapeDesc::Plane { normal: glam::Vec3::ZERO, offset: 0.0 };
    /// assert!(matches!(flat.to_shape(), Err(BodyError::ZeroPlaneNormal { .. })));
    /// assert!(ShapeDesc::Sphere { radius: 0.5 }.to_shape().is_ok());
    /// ```
    pub fn to_shape(&self) -> Result<Shape, BodyError> {
        check_shape(self)?;
        Ok(match self {
            ShapeDesc::Sphere { radius } => Shape::Sphere(Sphere::new(Vec3::ZERO, *radius)?),
            ShapeDesc::Capsule {
                half_height,
                radius,
            } => Shape::Capsule(Capsule::new(
                Vec3::new(0.0, -half_height, 0.0),
                Vec3::new(0.0, *half_height, 0.0),
                *radius,
            )?),
            ShapeDesc::Box { half_extents } => Shape::Box {
                half_extents: *half_extents,
            },
            ShapeDesc::Kdop { slabs } => {
                Shape::Convex(std::sync::Arc::new(crate::adapter::kdop_polytope(slabs)?))
            }
            ShapeDesc::Plane { normal, offset } => Shape::Plane {
                normal: normal.normalize(),
                offset: *offset,
            },
            ShapeDesc::TriMesh { .. }
            | ShapeDesc::HeightField { .. }
            | ShapeDesc::Compound { .. } => match super::complex::build(self)? {
                Some(built) => super::complex::stand_in(&built.complex),
                None => return Err(BodyError::KdopEmpty),
            },
        })
    }
}

/// The largest size (radius, half extent, half height, k-DOP slab bound) a body may
/// have, metres. A box of half extent 1e6 m still has a finite volume, inertia and
/// kinetic energy in `f32` at any density a scene may give; 1e20 overflows all three.
pub const MAX_SIZE: f32 = 1.0e6;

fn positive(value: f32, field: &'static str) -> Result<(), BodyError> {
    if !(value.is_finite() && value > 0.0) {
        Err(BodyError::NotPositive { field, value })
    } else {
        at_most_max_size(value, field)
    }
}

fn at_most_max_size(value: f32, field: &'static str) -> Result<(), BodyError> {
    if value.abs() <= MAX_SIZE {
        Ok(())
    } else {
        Err(BodyError::TooLarge {
            field,
            value,
            max: MAX_SIZE,
        })
    }
}

/// A material coefficient that is finite and >= 0.
fn check_non_negative(field: &'static str, value: f32) -> Result<(), BodyError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(BodyError::Material {
            field,
            expected: "finite and >= 0",
            value,
        })
    }
}

/// A friction coefficient: finite and >= 0.
pub(crate) fn check_friction(value: f32) -> Result<(), BodyError> {
    check_non_negative("friction", value)
}

/// A rolling resistance coefficient: finite and >= 0.
pub(crate) fn check_rolling_resistance(value: f32) -> Result<(), BodyError> {
    check_non_negative("rolling_resistance", value)
}

/// A coefficient of restitution: in [0, 1].
pub(crate) fn check_restitution(value: f32) -> Result<(), BodyError> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(BodyError::Material {
            field: "restitution",
            expected: "in [0, 1]",
            value,
        })
    }
}

pub(crate) fn finite(value: Vec3, field: &'static str) -> Result<(), BodyError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(BodyError::NonFinite { field, value })
    }
}

fn check_shape(shape: &ShapeDesc) -> Result<(), BodyError> {
    match shape {
        ShapeDesc::Sphere { radius } => positive(*radius, "sphere radius"),
        ShapeDesc::Capsule {
            half_height,
            radius,
        } => {
            positive(*radius, "capsule radius")?;
            if half_height.is_finite() && *half_height >= 0.0 {
                at_most_max_size(*half_height, "capsule half_height")
            } else {
                Err(BodyError::Negative {
                    field: "capsule half_height",
                    value: *half_height,
                })
            }
        }
        ShapeDesc::Box { half_extents } => {
            let fields = [
                "box half extent x",
                "box half extent y",
                "box half extent z",
            ];
            for (field, h) in fields.into_iter().zip(half_extents.to_array()) {
                positive(h, field)?;
            }
            Ok(())
        }
        ShapeDesc::Kdop { slabs } => {
            if ![6, 14, 18, 26].contains(&slabs.len()) {
                return Err(BodyError::KdopSlabCount { count: slabs.len() });
            }
            for (slab, pair) in slabs.chunks(2).enumerate() {
                let (min, max) = (pair[0], pair[1]);
                if !(min.is_finite() && max.is_finite() && min < max) {
                    return Err(BodyError::KdopSlab { slab, min, max });
                }
                at_most_max_size(min, "k-DOP slab bound")?;
                at_most_max_size(max, "k-DOP slab bound")?;
            }
            for axis in 0..3 {
                let (min, max) = (slabs[2 * axis], slabs[2 * axis + 1]);
                if !(min < 0.0 && max > 0.0) {
                    return Err(BodyError::KdopOffCentre { axis, min, max });
                }
            }
            Ok(())
        }
        ShapeDesc::Plane { normal, offset } => {
            finite(*normal, "plane normal")?;
            if normal.length_squared() < 1e-12 {
                return Err(BodyError::ZeroPlaneNormal { value: *normal });
            }
            if offset.is_finite() {
                Ok(())
            } else {
                Err(BodyError::PlaneOffset { value: *offset })
            }
        }
        ShapeDesc::TriMesh { mesh } => match mesh {
            super::MeshSource::Obj { scale, .. } => positive(*scale, "TriMesh Obj scale"),
            super::MeshSource::Terrain { size, height, .. } => {
                positive(*size, "TriMesh Terrain size")?;
                if height.is_finite() {
                    at_most_max_size(height.abs(), "TriMesh Terrain height")
                } else {
                    Err(BodyError::NotPositive {
                        field: "TriMesh Terrain height",
                        value: *height,
                    })
                }
            }
            super::MeshSource::Bowl { radius, depth, .. } => {
                positive(*radius, "TriMesh Bowl radius")?;
                positive(*depth, "TriMesh Bowl depth")
            }
        },
        ShapeDesc::HeightField { cell_size, heights } => {
            positive(*cell_size, "HeightField cell_size")?;
            match heights {
                super::HeightSource::Noise { amplitude, .. } => {
                    if amplitude.is_finite() {
                        at_most_max_size(amplitude.abs(), "HeightField Noise amplitude")
                    } else {
                        Err(BodyError::NotPositive {
                            field: "HeightField Noise amplitude",
                            value: *amplitude,
                        })
                    }
                }
                super::HeightSource::Heights { heights, .. } => {
                    match heights.iter().position(|h| !h.is_finite()) {
                        Some(index) => Err(BodyError::HeightField {
                            error: impact_accel::HeightFieldError::NonFiniteHeight { index },
                        }),
                        None => Ok(()),
                    }
                }
            }
        }
        ShapeDesc::Compound { children } => {
            if children.len() < 2 {
                return Err(BodyError::Compound(
                    impact_accel::CompoundError::TooFewChildren(children.len()),
                ));
            }
            for (child, c) in children.iter().enumerate() {
                if matches!(
                    c.shape,
                    ShapeDesc::Plane { .. }
                        | ShapeDesc::TriMesh { .. }
                        | ShapeDesc::HeightField { .. }
                        | ShapeDesc::Compound { .. }
                ) {
                    return Err(BodyError::CompoundChildKind {
                        child,
                        kind: c.shape.kind_name(),
                    });
                }
                check_shape(&c.shape)
                    .and_then(|()| finite(c.position, "compound child position"))
                    .map_err(|e| BodyError::CompoundChild {
                        child,
                        error: Box::new(e),
                    })?;
            }
            Ok(())
        }
    }
}

/// Checks one body: shape sizes, finite pose and velocities, a unit quaternion, a
/// positive mass for dynamic bodies, no motion for static ones, planes only static,
/// materials in range.
pub(crate) fn check_body(body: &BodyDesc) -> Result<(), BodyError> {
    if let Some(mu) = body.friction {
        check_friction(mu)?;
    }
    if let Some(e) = body.restitution {
        check_restitution(e)?;
    }
    if let Some(c) = body.rolling_resistance {
        check_rolling_resistance(c)?;
    }
    check_shape(&body.shape)?;
    finite(body.position, "position")?;
    finite(body.velocity, "velocity")?;
    finite(body.angular_velocity, "angular_velocity")?;
    Pose::new(body.position, body.rotation).map_err(|source| BodyError::Rotation {
        value: body.rotation,
        source,
    })?;
    match body.kind {
        BodyKind::Static => {
            if body.velocity != Vec3::ZERO || body.angular_velocity != Vec3::ZERO {
                return Err(BodyError::StaticMotion {
                    velocity: body.velocity,
                    angular_velocity: body.angular_velocity,
                });
            }
        }
        BodyKind::Kinematic | BodyKind::Dynamic => {
            match body.shape {
                ShapeDesc::Plane { .. } => return Err(BodyError::DynamicPlane),
                ShapeDesc::TriMesh { .. } | ShapeDesc::HeightField { .. } => {
                    return Err(BodyError::StaticOnly {
                        shape: body.shape.kind_name(),
                    })
                }
                _ => {}
            }
            if body.kind == BodyKind::Dynamic {
                check_dynamic_mass(&body.shape, body.mass)?;
            }
        }
    }
    Ok(())
}

/// A positive finite mass with a finite inertia, as a body of this shape must have to be
/// dynamic.
pub(crate) fn check_dynamic_mass(shape: &ShapeDesc, desc: MassDesc) -> Result<(), BodyError> {
    let mass = mass_from(shape, desc);
    let inertia = shape.mass_properties(mass).inertia;
    if mass.is_finite() && mass > 0.0 && inertia.is_finite() {
        Ok(())
    } else {
        Err(BodyError::Mass { mass, desc })
    }
}

fn mass_from(shape: &ShapeDesc, desc: MassDesc) -> f32 {
    match desc {
        MassDesc::Mass(m) => m,
        MassDesc::Density(rho) => rho * shape.volume(),
    }
}

/// The body's mass in kg as a dynamic body, whatever its kind (infinite for a plane).
pub(crate) fn dynamic_mass(body: &BodyDesc) -> f32 {
    mass_from(&body.shape, body.mass)
}
