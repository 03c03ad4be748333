//! rapier3d, the peer of the simulation benchmarks and of the heavy-on-light comparison:
//! its world built from one of our scenes.

use crate::complex::{compound_to_parry, heightfield_to_parry, mesh_to_parry};
use impact_accel::contact::Collider as Ours;
use impact_narrow::Pose;
use impact_sim::pipeline::Effects;
use impact_sim::scene::{BodyKind, MassDesc, Scene, SceneError, ShapeDesc};
use rapier3d::prelude::*;

/// rapier's shape of a mesh, heightfield or compound body and the pose of its rapier
/// body; `None` for a primitive.
fn complex_collider(body: &impact_sim::Body) -> Option<(SharedShape, Pose)> {
    Some(match body.collider() {
        Ours::Shape(_) => return None,
        Ours::Mesh(m) => (SharedShape::new(mesh_to_parry(m.mesh(), true)), body.pose()),
        Ours::HeightField(h) => {
            let (shape, pose) = heightfield_to_parry(h, &body.pose(), true);
            let pose = Pose {
                translation: pose.translation,
                rotation: pose.rotation,
            };
            (SharedShape::new(shape), pose)
        }
        Ours::Compound(c) => (SharedShape::new(compound_to_parry(c)), body.pose()),
    })
}

/// The rapier world for `scene`, as close to impact's as the two APIs allow: the same
/// bodies, time step, substeps (rapier's `num_solver_iterations`), iterations per substep
/// (`num_internal_pgs_iterations`), gravity and friction, no restitution, sleeping off on
/// every body and CCD off (rapier's default). Also the collider of each body, in the
/// scene's order (generators expanded).
///
/// Meshes, heightfields and compounds become rapier's `TriMesh` and `HeightField` (both
/// with `FIX_INTERNAL_EDGES`, the counterpart of our internal-edge handling) and
/// `Compound`: the very shapes impact's world builds, at the poses it gives them (a
/// compound's children in its principal frame, the body at its centre of mass).
///
/// Panics on a shape rapier has no counterpart for here (k-DOPs and planes): the scenes it
/// is used with hold spheres, capsules, boxes and the complex shapes only.
pub fn rapier_world(scene: &Scene) -> Result<(PhysicsWorld, Vec<ColliderHandle>), SceneError> {
    // impact's own world builds the complex shapes (OBJ files read, generators run,
    // compounds moved to their principal frames) once; rapier gets copies of them.
    let ours = impact_sim::World::from_scene(scene)?;
    let effects = Effects::from_list(&scene.effects);
    let mut world = PhysicsWorld::new();
    let g = effects.gravity.unwrap_or_default();
    world.gravity = Vector::new(g.x, g.y, g.z);
    let p = &mut world.integration_parameters;
    p.dt = scene.dt;
    p.num_solver_iterations = scene.substeps as usize;
    p.num_internal_pgs_iterations = scene.iterations as usize;
    let friction = effects.friction.unwrap_or(0.0);
    let mut handles = Vec::new();
    for (body, (_, built)) in scene.resolve()?.into_iter().zip(ours.bodies()) {
        let complex = complex_collider(built);
        let pose = complex.as_ref().map_or(
            Pose {
                translation: body.position,
                rotation: body.rotation,
            },
            |c| c.1,
        );
        let t = pose.translation;
        let axis_angle = pose.rotation.to_scaled_axis();
        let builder = match body.kind {
            BodyKind::Dynamic => RigidBodyBuilder::dynamic().can_sleep(false),
            BodyKind::Static => RigidBodyBuilder::fixed(),
            BodyKind::Kinematic => RigidBodyBuilder::kinematic_velocity_based(),
        }
        .translation(Vector::new(t.x, t.y, t.z))
        .rotation(Vector::new(axis_angle.x, axis_angle.y, axis_angle.z))
        .linvel(Vector::new(
            body.velocity.x,
            body.velocity.y,
            body.velocity.z,
        ))
        .angvel(Vector::new(
            body.angular_velocity.x,
            body.angular_velocity.y,
            body.angular_velocity.z,
        ));
        let collider = match body.shape {
            _ if complex.is_some() => ColliderBuilder::new(complex.map(|c| c.0).unwrap()),
            ShapeDesc::Sphere { radius } => ColliderBuilder::ball(radius),
            ShapeDesc::Capsule {
                half_height,
                radius,
            } => ColliderBuilder::capsule_y(half_height, radius),
            ShapeDesc::Box { half_extents: h } => ColliderBuilder::cuboid(h.x, h.y, h.z),
            ref other => panic!("no rapier counterpart for {other:?}"),
        };
        let collider = match body.mass {
            MassDesc::Density(rho) => collider.density(rho),
            MassDesc::Mass(m) => collider.mass(m),
        }
        .friction(friction)
        .restitution(0.0);
        let (_, handle) = world.insert(builder, collider);
        handles.push(handle);
    }
    Ok((world, handles))
}
