//! A world written back as the scene that rebuilds it.

use crate::body::Body;
use crate::scene::{BodyDesc, Effect, MassDesc, Scene, ShapeDesc};
use crate::World;
use glam::{Quat, Vec3};
use impact_narrow::Pose;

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
    /// rebuilt world's handles are `BodyId` index `k`, generation 0. Where no body was
    /// removed (or every freed slot was reused) the indices are unchanged and the
    /// rebuilt world has the same [`World::state_hash`].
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
        let config = &self.config;
        let e = &config.effects;
        let effects = [
            e.gravity.map(Effect::Gravity),
            e.contact.map(Effect::Contact),
            e.friction.map(Effect::Friction),
            e.restitution.map(Effect::Restitution),
            e.sleeping.map(Effect::Sleeping),
            e.damping.map(Effect::Damping),
            e.continuous.map(Effect::Continuous),
        ]
        .into_iter()
        .flatten()
        .collect();
        let bodies = self
            .bodies
            .iter()
            .zip(&self.shapes)
            .filter(|(body, _)| body.alive)
            .map(|(body, shape)| body_desc(body, shape))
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
            bodies,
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
