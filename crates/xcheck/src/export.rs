//! An `xcheck-scene/1` document from our shapes and poses.

use crate::scene::{Body, Ground, ShapeSpec, XcheckScene, SCENE_FORMAT};
use crate::XcheckError;
use glam::Vec3;
use impact_narrow::contact::Shape;
use impact_narrow::Pose;

/// Writes our shapes and frames of poses (one pose per shape, in shape order) as a scene.
///
/// A [`Shape::Plane`] becomes the scene's ground (at most one; its poses are dropped, so
/// the bodies after it move down one index); a convex shape (a k-DOP's polytope) is
/// exported as its vertices; a sphere with an off-origin centre has the centre folded
/// into its poses. Numbers are widened from f32 to f64 exactly.
///
/// Errors: two planes, or a frame without one pose per shape.
///
/// ```
/// use impact_xcheck::{detect, export, ShapeSpec};
/// use impact_narrow::contact::Shape;
/// use impact_narrow::{Kdop, Pose};
/// use glam::Vec3;
/// use std::sync::Arc;
/// let ground = Shape::plane(Vec3::Y, 0.0).unwrap();
/// let kdop = Kdop::<14>::from_points([Vec3::splat(-0.5), Vec3::splat(0.5)]).unwrap();
/// let shapes = [ground, Shape::Convex(Arc::new(kdop.polytope()))];
/// let frame = vec![Pose::IDENTITY, Pose::from_translation(Vec3::new(0.0, 0.499, 0.0))];
/// let scene = export(&shapes, &[frame]).unwrap();
/// assert_eq!(scene.bodies.len(), 1);
/// assert!(matches!(&scene.bodies[0].shape, ShapeSpec::Convex { vertices } if vertices.len() == 8));
/// assert_eq!(scene.frames[0][0][..4], [0.0, 0.49900001287460327, 0.0, 1.0]);
/// ```
pub fn export(shapes: &[Shape], frames: &[Vec<Pose>]) -> Result<XcheckScene, XcheckError> {
    let d3 = |v: Vec3| v.as_dvec3().to_array();
    let mut ground = None;
    let mut bodies = Vec::new();
    // Per body: its index in `shapes` and the body-frame offset folded into its poses.
    let mut slots: Vec<(usize, Vec3)> = Vec::new();
    for (i, shape) in shapes.iter().enumerate() {
        let (spec, offset) = match shape {
            Shape::Plane { normal, offset } => {
                if ground.is_some() {
                    return Err(XcheckError::Shape {
                        body: Some(i),
                        reason: "a scene has at most one ground plane".into(),
                    });
                }
                ground = Some(Ground {
                    normal: d3(*normal),
                    offset: *offset as f64,
                });
                continue;
            }
            Shape::Sphere(s) => (
                ShapeSpec::Sphere {
                    radius: s.radius as f64,
                },
                s.center,
            ),
            Shape::Box { half_extents } => (
                ShapeSpec::Box {
                    half_extents: d3(*half_extents),
                },
                Vec3::ZERO,
            ),
            Shape::Capsule(c) => (
                ShapeSpec::Capsule {
                    radius: c.radius as f64,
                    a: d3(c.a),
                    b: d3(c.b),
                },
                Vec3::ZERO,
            ),
            Shape::Convex(p) => (
                ShapeSpec::Convex {
                    vertices: p.vertices().iter().map(|v| d3(*v)).collect(),
                },
                Vec3::ZERO,
            ),
        };
        bodies.push(Body {
            name: format!("b{}", bodies.len()),
            shape: spec,
        });
        slots.push((i, offset));
    }
    let mut out = Vec::with_capacity(frames.len());
    for (f, poses) in frames.iter().enumerate() {
        if poses.len() != shapes.len() {
            return Err(XcheckError::FrameLength {
                frame: f,
                poses: poses.len(),
                bodies: shapes.len(),
            });
        }
        out.push(
            slots
                .iter()
                .map(|&(i, offset)| {
                    let p = &poses[i];
                    let t = p.transform_point(offset).as_dvec3();
                    let q = p.rotation.as_dquat();
                    [t.x, t.y, t.z, q.w, q.x, q.y, q.z]
                })
                .collect(),
        );
    }
    Ok(XcheckScene {
        format: SCENE_FORMAT.to_string(),
        ground,
        hfield: None,
        bodies,
        frames: out,
    })
}
