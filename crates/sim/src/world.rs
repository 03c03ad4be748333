//! The world: bodies, the pipeline built from the scene's effects, and `step`.

use crate::body::{Body, BodyId, BodyState};
use crate::contacts::{ContactEvent, ContactEventKind, ContactPair};
use crate::error::WorldError;
use crate::filter::CollisionGroups;
use crate::pipeline::{Effects, Pipeline, Stage, StepReport};
use crate::scene::{
    BodyDesc, BodyError, BodyKind, BroadPhaseKind, BuiltComplex, Scene, SceneError, ShapeDesc,
    MAX_SIZE,
};
use crate::solver::Solver;
use crate::stages;
use glam::Vec3;
use impact_broad::{BroadPhase, Pair};
use impact_narrow::contact::{Manifold, Shape};
use impact_narrow::Pose;
use std::time::Instant;

/// Step parameters of a world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorldConfig {
    /// Time step, seconds.
    pub dt: f32,
    /// Substeps per step.
    pub substeps: u32,
    /// Solver iterations per substep.
    pub iterations: u32,
    /// Speculative contact margin, metres.
    pub margin: f32,
    /// How far (metres) a pair's bodies may move relative to each other before its
    /// manifold is computed again rather than recycled; 0 computes every manifold every
    /// step. Used only with the contact effect: detection alone always reports exact
    /// manifolds.
    pub recycle_distance: f32,
    /// The broad phase.
    pub broad_phase: BroadPhaseKind,
    /// The effects and their parameters.
    pub effects: Effects,
    /// Reduce each manifold to at most 4 points (deepest, then largest area) before the
    /// solver sees it (the default). Off: the raw manifold is kept, and the solver, which
    /// holds 4 points per pair, takes its first 4 points in clipping order. For measuring
    /// what the reduction buys (`impact report accuracy`), not for production.
    pub reduce_contacts: bool,
}

/// The most substeps per step a configuration may ask for.
pub const MAX_SUBSTEPS: u32 = 1_000;
/// The most solver iterations per substep a configuration may ask for.
pub const MAX_ITERATIONS: u32 = 1_000;
/// The longest time step, seconds.
pub const MAX_DT: f32 = 1.0;
/// The strongest gravity, m/s²: with `dt <= MAX_DT`, `g dt` and `g dt²` stay many orders
/// of magnitude inside `f32`.
pub const MAX_GRAVITY: f32 = 1.0e6;

fn config_error(field: &'static str, expected: &'static str, value: f64) -> WorldError {
    WorldError::Config {
        field,
        expected,
        value,
    }
}

/// `value` finite and in `[0, max]`.
fn check_length(field: &'static str, value: f32, max: f32) -> Result<(), WorldError> {
    if value.is_finite() && (0.0..=max).contains(&value) {
        Ok(())
    } else {
        Err(config_error(field, "finite, >= 0 and <= 1e6", value as f64))
    }
}

fn check_non_negative(field: &'static str, value: f32) -> Result<(), WorldError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(config_error(field, "finite and >= 0", value as f64))
    }
}

impl WorldConfig {
    /// Checks every value against its stated range: `dt` finite in (0, [`MAX_DT`]];
    /// `substeps` in 1..=[`MAX_SUBSTEPS`], `iterations` in 1..=[`MAX_ITERATIONS`];
    /// `margin` and `recycle_distance` finite in [0, [`MAX_SIZE`]]; a uniform grid's cell
    /// finite in (0, `MAX_SIZE`]; gravity finite with every component within
    /// ±[`MAX_GRAVITY`]; contact `hertz` finite > 0, its other parameters finite >= 0;
    /// friction and rolling resistance finite >= 0; restitution in [0, 1]; sleeping and
    /// damping parameters finite >= 0; friction, restitution and rolling resistance only
    /// with the contact effect.
    ///
    /// ```
    /// use impact_sim::{scene::Scene, WorldError};
    /// let scene = Scene::from_ron_str(
    ///     "Scene(dt: 0.01, steps: 1, substeps: 99999999, broad_phase: BruteForce)", "inline").unwrap();
    /// let err = scene.config().validate().unwrap_err();
    /// assert!(matches!(err, WorldError::Config { field: "substeps", .. }));
    /// ```
    pub fn validate(&self) -> Result<(), WorldError> {
        if !(self.dt.is_finite() && self.dt > 0.0 && self.dt <= MAX_DT) {
            return Err(config_error("dt", "finite, > 0 and <= 1 s", self.dt as f64));
        }
        if !(1..=MAX_SUBSTEPS).contains(&self.substeps) {
            return Err(config_error(
                "substeps",
                "in 1..=1000",
                self.substeps as f64,
            ));
        }
        if !(1..=MAX_ITERATIONS).contains(&self.iterations) {
            return Err(config_error(
                "iterations",
                "in 1..=1000",
                self.iterations as f64,
            ));
        }
        check_length("margin", self.margin, MAX_SIZE)?;
        check_length("recycle_distance", self.recycle_distance, MAX_SIZE)?;
        if let BroadPhaseKind::UniformGrid(cell) = self.broad_phase {
            if !(cell.is_finite() && cell > 0.0 && cell <= MAX_SIZE) {
                return Err(config_error(
                    "UniformGrid cell size",
                    "finite, > 0 and <= 1e6",
                    cell as f64,
                ));
            }
        }
        let e = &self.effects;
        if let Some(g) = e.gravity {
            if !(g.is_finite() && g.abs().max_element() <= MAX_GRAVITY) {
                let worst = g.to_array().into_iter().fold(0.0f32, |m, x| {
                    if x.is_nan() || x.abs() > m.abs() {
                        x
                    } else {
                        m
                    }
                });
                return Err(config_error(
                    "Gravity",
                    "finite with every component within ±1e6 m/s²",
                    worst as f64,
                ));
            }
        }
        if let Some(c) = e.contact {
            if !(c.hertz.is_finite() && c.hertz > 0.0) {
                return Err(config_error(
                    "Contact.hertz",
                    "finite and > 0",
                    c.hertz as f64,
                ));
            }
            check_non_negative("Contact.damping_ratio", c.damping_ratio)?;
            check_non_negative("Contact.push_out", c.push_out)?;
            check_non_negative("Contact.slop", c.slop)?;
        }
        if let Some(mu) = e.friction {
            check_non_negative("Friction", mu)?;
        }
        if let Some(r) = e.restitution {
            if !(0.0..=1.0).contains(&r) {
                return Err(config_error("Restitution", "in [0, 1]", r as f64));
            }
        }
        if let Some(c) = e.rolling_resistance {
            check_non_negative("RollingResistance", c)?;
        }
        if let Some(s) = e.sleeping {
            check_non_negative("Sleeping.linear", s.linear)?;
            check_non_negative("Sleeping.angular", s.angular)?;
            check_non_negative("Sleeping.time", s.time)?;
        }
        if let Some(d) = e.damping {
            check_non_negative("Damping.linear", d.linear)?;
            check_non_negative("Damping.angular", d.angular)?;
        }
        if let Some(c) = e.continuous {
            check_non_negative("Continuous.threshold", c.threshold)?;
        }
        if e.contact.is_none() {
            for (name, on) in [
                ("Friction", e.friction.is_some()),
                ("Restitution", e.restitution.is_some()),
                ("RollingResistance", e.rolling_resistance.is_some()),
            ] {
                if on {
                    return Err(WorldError::MissingEffect {
                        effect: name,
                        needs: "Contact",
                    });
                }
            }
        }
        Ok(())
    }
}

/// A simulation world. Build it from a [`Scene`], then call [`World::step`] from a game
/// loop: steps allocate nothing once buffers have grown to the scene's size.
pub struct World {
    pub(crate) config: WorldConfig,
    pipeline: Pipeline,
    pub(crate) bodies: Vec<Body>,
    /// Each slot's shape as described, kept so that the world can be written back as a
    /// scene (a k-DOP's slabs, a plane's normal as given, before normalising).
    pub(crate) shapes: Vec<ShapeDesc>,
    /// Every mesh, heightfield and compound built so far, by the description it was
    /// built from: bodies of the same description share one (a mesh's hierarchy is
    /// built once, not per body).
    pub(crate) complex: Vec<(ShapeDesc, BuiltComplex)>,
    /// The contacts of one complex pair before they become manifolds.
    part_scratch: stages::Scratch,
    pub(crate) free: Vec<u32>,
    pub(crate) live: usize,
    pub(crate) broad: Box<dyn BroadPhase + Send>,
    /// Slots of the live plane bodies, ascending: queries test them directly, since a
    /// plane's broad-phase box reaches only so far.
    pub(crate) planes: Vec<u32>,
    pairs: Vec<Pair>,
    pub(crate) contacts: Vec<ContactPair>,
    previous: Vec<ContactPair>,
    pub(crate) events: Vec<ContactEvent>,
    pub(crate) pending_events: Vec<ContactEvent>,
    states: Vec<BodyState>,
    awake: Vec<u32>,
    kinematic: Vec<u32>,
    solver: Solver,
    sleep_scratch: stages::sleep::Scratch,
    report: StepReport,
    pub(crate) steps: u64,
    /// Whether some body has ever had its own friction or restitution, or groups other
    /// than all: until then the solver and the broad phase read no body for them.
    pub(crate) custom_materials: bool,
    pub(crate) custom_groups: bool,
}

impl World {
    /// An empty world, after checking the configuration ([`WorldConfig::validate`]).
    pub fn new(config: WorldConfig) -> Result<World, WorldError> {
        config.validate()?;
        Ok(World {
            config,
            pipeline: Pipeline::new(&config.effects, false),
            bodies: Vec::new(),
            shapes: Vec::new(),
            complex: Vec::new(),
            part_scratch: stages::Scratch::default(),
            free: Vec::new(),
            live: 0,
            broad: crate::adapter::make_broad_phase(config.broad_phase, config.margin),
            planes: Vec::new(),
            pairs: Vec::new(),
            contacts: Vec::new(),
            previous: Vec::new(),
            events: Vec::new(),
            pending_events: Vec::new(),
            states: Vec::new(),
            awake: Vec::new(),
            kinematic: Vec::new(),
            solver: Solver::default(),
            sleep_scratch: Default::default(),
            report: StepReport::default(),
            steps: 0,
            custom_materials: false,
            custom_groups: false,
        })
    }

    /// The world a scene describes (validated; generators expanded). Its bodies have
    /// the handles of indices `0..n` in scene order.
    pub fn from_scene(scene: &Scene) -> Result<World, SceneError> {
        let bodies = scene.resolve()?;
        let mut world = World::new(scene.config()).map_err(SceneError::Config)?;
        world.bodies.reserve(bodies.len());
        world.shapes.reserve(bodies.len());
        for (i, desc) in bodies.iter().enumerate() {
            world.add_body(desc).map_err(|error| SceneError::Body {
                body: format!("body {i} (after generators)"),
                error,
            })?;
        }
        // Place every body in the broad phase's structure now, so queries before the
        // first step run at full speed.
        world.broad.refresh();
        Ok(world)
    }

    /// Adds a body (validated as in a scene); returns its handle, or what is wrong with
    /// the description. A freed slot is reused with its next generation.
    pub fn add_body(&mut self, desc: &BodyDesc) -> Result<BodyId, BodyError> {
        crate::scene::check_body(desc)?;
        let built = self.complex_shape(&desc.shape)?;
        let mut body = Body::from_desc(desc, built.as_ref())?;
        let stored = built.map_or_else(|| desc.shape.clone(), |b| b.stored);
        self.custom_materials |= desc.friction.is_some()
            || desc.restitution.is_some()
            || desc.rolling_resistance.is_some();
        self.custom_groups |= desc.groups != CollisionGroups::ALL;
        let aabb = body.aabb(self.config.margin);
        let index = match self.free.pop() {
            Some(index) => {
                body.generation = self.bodies[index as usize].generation;
                self.bodies[index as usize] = body;
                self.shapes[index as usize] = stored;
                index
            }
            None => {
                self.bodies.push(body);
                self.shapes.push(stored);
                (self.bodies.len() - 1) as u32
            }
        };
        self.broad.insert(index, aabb);
        if matches!(self.bodies[index as usize].shape, Shape::Plane { .. }) {
            if let Err(at) = self.planes.binary_search(&index) {
                self.planes.insert(at, index);
            }
        }
        self.live += 1;
        self.refresh_pipeline();
        Ok(BodyId::new(index, self.bodies[index as usize].generation))
    }

    /// The mesh, heightfield or compound of `desc`, built the first time a description
    /// is seen (`None` for a primitive). A description equal to one a compound was
    /// moved to (its principal frame, as [`World::to_scene`] writes it) finds that
    /// compound with no offset.
    pub(crate) fn complex_shape(
        &mut self,
        desc: &ShapeDesc,
    ) -> Result<Option<BuiltComplex>, BodyError> {
        if !matches!(
            desc,
            ShapeDesc::TriMesh { .. } | ShapeDesc::HeightField { .. } | ShapeDesc::Compound { .. }
        ) {
            return Ok(None);
        }
        for (given, built) in &self.complex {
            if given == desc {
                return Ok(Some(built.clone()));
            }
            if built.stored == *desc {
                return Ok(Some(BuiltComplex {
                    offset: Pose::IDENTITY,
                    ..built.clone()
                }));
            }
        }
        let built = crate::scene::build_complex(desc)?;
        if let Some(b) = &built {
            self.complex.push((desc.clone(), b.clone()));
        }
        Ok(built)
    }

    /// Removes a body: its touching contacts end (reported by the next step's events,
    /// naming this handle) and every body it touched wakes with its island. The handle
    /// is stale afterwards.
    pub fn remove_body(&mut self, id: BodyId) -> Result<(), WorldError> {
        self.check(id)?;
        self.wake_touching(id.index());
        let body = &mut self.bodies[id.index() as usize];
        body.alive = false;
        // A slot whose generations are spent is never reused, so no handle repeats.
        body.generation = body.generation.wrapping_add(1);
        if body.generation != 0 {
            self.free.push(id.index());
        }
        self.broad.remove(id.index());
        self.planes.retain(|&p| p != id.index());
        self.live -= 1;
        let (bodies, pending) = (&self.bodies, &mut self.pending_events);
        let index = id.index();
        let mut ended = None;
        self.contacts.retain(|c| {
            let involved = c.pair.lo == index || c.pair.hi == index;
            // One event per pair of bodies, however many manifolds it has.
            if involved && c.in_contact && ended != Some(c.pair) {
                ended = Some(c.pair);
                let handle = |i: u32| {
                    if i == index {
                        id
                    } else {
                        BodyId::new(i, bodies[i as usize].generation)
                    }
                };
                pending.push(ContactEvent::new(
                    ContactEventKind::End,
                    handle(c.pair.lo),
                    handle(c.pair.hi),
                    &c.manifold,
                ));
            }
            !involved
        });
        self.refresh_pipeline();
        Ok(())
    }

    /// The live body a handle names, or why not.
    fn check(&self, id: BodyId) -> Result<&Body, WorldError> {
        self.bodies
            .get(id.index() as usize)
            .filter(|b| b.alive && b.generation == id.generation())
            .ok_or(WorldError::StaleHandle(id))
    }

    fn body_mut(&mut self, id: BodyId) -> Result<&mut Body, WorldError> {
        self.check(id)?;
        Ok(&mut self.bodies[id.index() as usize])
    }

    /// Teleports a body. The position must be finite; the rotation finite and of unit
    /// length within the narrow phase's tolerance (it is renormalised unless it already
    /// is within rounding). The body wakes, and so does every body it touched, with its
    /// island: what rested on it falls.
    pub fn set_pose(&mut self, id: BodyId, pose: Pose) -> Result<(), WorldError> {
        self.check(id)?;
        let pose = checked_pose(id, pose)?;
        let margin = self.config.margin;
        self.wake_touching(id.index());
        let body = &mut self.bodies[id.index() as usize];
        body.pose = pose;
        body.target = None;
        wake(body);
        let aabb = body.aabb(margin);
        self.broad.update(id.index(), aabb);
        Ok(())
    }

    /// Sets the velocities of a dynamic or kinematic body (waking it).
    pub fn set_velocity(
        &mut self,
        id: BodyId,
        linear: Vec3,
        angular: Vec3,
    ) -> Result<(), WorldError> {
        let body = self.check(id)?;
        if body.kind == BodyKind::Static {
            return Err(WorldError::WrongKind {
                body: id,
                operation: "set_velocity",
                kind: body.kind,
                needs: "dynamic or kinematic",
            });
        }
        finite_input(id, "linear velocity", linear)?;
        finite_input(id, "angular velocity", angular)?;
        let body = self.body_mut(id)?;
        body.velocity = linear;
        body.angular_velocity = angular;
        body.target = None;
        wake(body);
        Ok(())
    }

    /// Moves a kinematic body to `pose` over the next step: the step gives it the
    /// velocities that reach `pose` in one step (what the solver sees, so what rests on
    /// it is carried), and it ends the step exactly at `pose`. The velocities stay
    /// after the step until changed.
    pub fn set_kinematic_target(&mut self, id: BodyId, pose: Pose) -> Result<(), WorldError> {
        let body = self.check(id)?;
        if body.kind != BodyKind::Kinematic {
            return Err(WorldError::WrongKind {
                body: id,
                operation: "set_kinematic_target",
                kind: body.kind,
                needs: "kinematic",
            });
        }
        let pose = checked_pose(id, pose)?;
        self.body_mut(id)?.target = Some(pose);
        Ok(())
    }

    /// Changes a body's kind. Static bodies stop (their velocities are zeroed); a body
    /// becomes dynamic with the mass its description gave (an error if that is not a
    /// positive finite mass, as for a plane). The body and every body it touched wake,
    /// with their islands.
    pub fn set_kind(&mut self, id: BodyId, kind: BodyKind) -> Result<(), WorldError> {
        let body = self.check(id)?;
        if kind == body.kind {
            return Ok(());
        }
        let solid = !matches!(body.shape, impact_narrow::contact::Shape::Plane { .. })
            && body.complex.as_ref().is_none_or(|c| c.movable());
        let massive = body.mass.is_finite() && body.mass > 0.0 && body.inertia.is_finite();
        if kind != BodyKind::Static && !(solid && (kind == BodyKind::Kinematic || massive)) {
            return Err(WorldError::WrongKind {
                body: id,
                operation: "set_kind",
                kind: body.kind,
                needs: if solid {
                    "solid body with a positive finite mass"
                } else {
                    "solid (a plane, mesh or heightfield is static)"
                },
            });
        }
        self.wake_touching(id.index());
        let body = &mut self.bodies[id.index() as usize];
        body.set_kind(kind);
        wake(body);
        self.refresh_pipeline();
        Ok(())
    }

    /// Adds `impulse` (N·s, world frame) at the world point `point` to a dynamic body's
    /// velocities at once (waking it).
    pub fn apply_impulse(
        &mut self,
        id: BodyId,
        impulse: Vec3,
        point: Vec3,
    ) -> Result<(), WorldError> {
        self.dynamic(id, "apply_impulse")?;
        finite_input(id, "impulse", impulse)?;
        finite_input(id, "point", point)?;
        let body = self.body_mut(id)?;
        let arm = point - body.pose.translation;
        let dv = impulse * body.inv_mass;
        let dw = body.inv_inertia_world() * arm.cross(impulse);
        finite_input(id, "linear velocity", body.velocity + dv)?;
        finite_input(id, "angular velocity", body.angular_velocity + dw)?;
        body.velocity += dv;
        body.angular_velocity += dw;
        wake(body);
        Ok(())
    }

    /// Adds the angular impulse `impulse` (N·m·s, world frame) to a dynamic body's
    /// angular velocity at once (waking it).
    pub fn apply_angular_impulse(&mut self, id: BodyId, impulse: Vec3) -> Result<(), WorldError> {
        self.dynamic(id, "apply_angular_impulse")?;
        finite_input(id, "angular impulse", impulse)?;
        let body = self.body_mut(id)?;
        let dw = body.inv_inertia_world() * impulse;
        finite_input(id, "angular velocity", body.angular_velocity + dw)?;
        body.angular_velocity += dw;
        wake(body);
        Ok(())
    }

    /// Accumulates a force (N, world frame) through the centre of mass of a dynamic body
    /// for the next step (waking it). The step applies the accumulated force and torque
    /// as the impulse `F dt` before its substeps, then clears them.
    pub fn apply_force(&mut self, id: BodyId, force: Vec3) -> Result<(), WorldError> {
        self.dynamic(id, "apply_force")?;
        finite_input(id, "force", force)?;
        let body = self.body_mut(id)?;
        finite_input(id, "force", body.force + force)?;
        body.force += force;
        wake(body);
        Ok(())
    }

    /// Accumulates a torque (N·m, world frame) on a dynamic body for the next step (see
    /// [`World::apply_force`]).
    pub fn apply_torque(&mut self, id: BodyId, torque: Vec3) -> Result<(), WorldError> {
        self.dynamic(id, "apply_torque")?;
        finite_input(id, "torque", torque)?;
        let body = self.body_mut(id)?;
        finite_input(id, "torque", body.torque + torque)?;
        body.torque += torque;
        wake(body);
        Ok(())
    }

    fn dynamic(&self, id: BodyId, operation: &'static str) -> Result<(), WorldError> {
        let body = self.check(id)?;
        if body.kind == BodyKind::Dynamic {
            Ok(())
        } else {
            Err(WorldError::WrongKind {
                body: id,
                operation,
                kind: body.kind,
                needs: "dynamic",
            })
        }
    }

    /// Sets (or with `None` clears) a body's own friction coefficient (finite, >= 0).
    pub fn set_friction(&mut self, id: BodyId, friction: Option<f32>) -> Result<(), WorldError> {
        self.check(id)?;
        if let Some(mu) = friction {
            crate::scene::check_friction(mu).map_err(|_| WorldError::OutOfRange {
                body: id,
                field: "friction",
                expected: "finite and >= 0",
                value: mu,
            })?;
        }
        self.custom_materials |= friction.is_some();
        self.body_mut(id)?.friction = friction;
        Ok(())
    }

    /// Sets (or with `None` clears) a body's own restitution (in [0, 1]).
    pub fn set_restitution(
        &mut self,
        id: BodyId,
        restitution: Option<f32>,
    ) -> Result<(), WorldError> {
        self.check(id)?;
        if let Some(e) = restitution {
            crate::scene::check_restitution(e).map_err(|_| WorldError::OutOfRange {
                body: id,
                field: "restitution",
                expected: "in [0, 1]",
                value: e,
            })?;
        }
        self.custom_materials |= restitution.is_some();
        self.body_mut(id)?.restitution = restitution;
        Ok(())
    }

    /// Sets a body's collision groups; pairs that no longer interact end with the next
    /// step (and the bodies wake, so that what rested on this one falls through).
    pub fn set_groups(&mut self, id: BodyId, groups: CollisionGroups) -> Result<(), WorldError> {
        self.check(id)?;
        self.wake_touching(id.index());
        self.custom_groups |= groups != CollisionGroups::ALL;
        let body = self.body_mut(id)?;
        body.groups = groups;
        wake(body);
        Ok(())
    }

    /// Sets a body's user datum.
    pub fn set_user_data(&mut self, id: BodyId, data: u64) -> Result<(), WorldError> {
        self.body_mut(id)?.user_data = data;
        Ok(())
    }

    /// Changes gravity (validated as in [`WorldConfig::validate`]); wakes nothing.
    pub fn set_gravity(&mut self, gravity: Vec3) -> Result<(), WorldError> {
        let mut config = self.config;
        config.effects.gravity = Some(gravity);
        self.set_config(config)
    }

    /// Replaces the step parameters between steps (validated first; on an error nothing
    /// changes). A new broad phase kind or margin rebuilds the broad phase. Every body
    /// wakes if the effects change, since what held an island at rest may not now.
    pub fn set_config(&mut self, config: WorldConfig) -> Result<(), WorldError> {
        config.validate()?;
        let old = std::mem::replace(&mut self.config, config);
        if old.broad_phase != config.broad_phase || old.margin != config.margin {
            self.broad = crate::adapter::make_broad_phase(config.broad_phase, config.margin);
            for (i, body) in self.bodies.iter().enumerate() {
                if body.alive {
                    self.broad.insert(i as u32, body.aabb(config.margin));
                }
            }
        }
        if old.effects != config.effects {
            self.bodies.iter_mut().for_each(wake);
        }
        self.refresh_pipeline();
        Ok(())
    }

    /// The live body a handle names, or `None` for a stale handle.
    pub fn body(&self, id: BodyId) -> Option<&Body> {
        self.check(id).ok()
    }

    /// The live body a handle names, or why not ([`WorldError::StaleHandle`]).
    pub fn get(&self, id: BodyId) -> Result<&Body, WorldError> {
        self.check(id)
    }

    /// The handle of the live body in slot `index` (a scene's `index`-th body, in a
    /// world built from it), if any.
    pub fn handle(&self, index: u32) -> Option<BodyId> {
        self.bodies
            .get(index as usize)
            .filter(|b| b.alive)
            .map(|b| BodyId::new(index, b.generation))
    }

    /// Every live body with its handle, in handle order.
    pub fn bodies(&self) -> impl Iterator<Item = (BodyId, &Body)> + '_ {
        self.bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| b.alive)
            .map(|(i, b)| (BodyId::new(i as u32, b.generation), b))
    }

    /// Number of live bodies.
    pub fn body_count(&self) -> usize {
        self.live
    }

    /// The step parameters.
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// The stages each step runs.
    pub fn pipeline(&self) -> &Pipeline {
        &self.pipeline
    }

    /// What the last step did.
    pub fn report(&self) -> &StepReport {
        &self.report
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Contacts that began or ended during the last step (and removals before it),
    /// naming handles: a removed body's End events carry its own (now stale) handle.
    pub fn events(&self) -> &[ContactEvent] {
        &self.events
    }

    /// Current manifolds, sorted by pair, with world-space points (sensor overlaps
    /// included).
    pub fn contacts(&self) -> impl Iterator<Item = (BodyId, BodyId, &Manifold)> + '_ {
        self.contacts.iter().map(|c| {
            let (a, b) = self.pair_handles(c.pair);
            (a, b, &c.manifold)
        })
    }

    fn pair_handles(&self, pair: Pair) -> (BodyId, BodyId) {
        let handle = |i: u32| BodyId::new(i, self.bodies[i as usize].generation);
        (handle(pair.lo), handle(pair.hi))
    }

    /// Total kinetic energy, J.
    pub fn kinetic_energy(&self) -> f64 {
        self.bodies().map(|(_, b)| b.kinetic_energy() as f64).sum()
    }

    /// A 64-bit hash of the canonical state: body order, then the bits of position,
    /// rotation and velocities (with -0.0 read as 0.0). Equal states hash equal on every
    /// run.
    ///
    /// A state holding NaN has no canonical hash; use [`World::checked_state_hash`] where
    /// that must be an error (recordings do).
    pub fn state_hash(&self) -> u64 {
        crate::hash::state_hash(self.bodies())
    }

    /// [`World::state_hash`], or the first body and number holding a NaN or an infinity
    /// ([`WorldError::NonFinite`], with the steps taken so far).
    ///
    /// ```
    /// use impact_sim::{scene::Scene, World};
    /// let scene = Scene::from_ron_str(
    ///     "Scene(dt: 0.01, steps: 1, broad_phase: BruteForce, bodies: [Body(shape: Sphere(radius: 1.0))])",
    ///     "inline",
    /// ).unwrap();
    /// let world = World::from_scene(&scene).unwrap();
    /// assert_eq!(world.checked_state_hash(), Ok(world.state_hash()));
    /// ```
    pub fn checked_state_hash(&self) -> Result<u64, WorldError> {
        crate::hash::check_finite(self.bodies(), self.steps)?;
        Ok(self.state_hash())
    }

    pub(crate) fn refresh_pipeline(&mut self) {
        let moving = self
            .bodies
            .iter()
            .any(|b| b.alive && b.kind != BodyKind::Static);
        self.pipeline = Pipeline::new(&self.config.effects, moving);
    }

    /// Wakes every body that `index` touches, with the islands they belong to.
    fn wake_touching(&mut self, index: u32) {
        stages::sleep::wake_touching(
            &mut self.bodies,
            &self.contacts,
            index,
            &mut self.sleep_scratch,
        );
    }

    /// Advances the world by one time step through the stages of its pipeline:
    /// broad phase, narrow phase, then per substep integrate velocities, solve contacts
    /// and integrate positions (with a relaxation pass), then continuous collision, then
    /// sleep.
    ///
    /// Errors: a body's linear or angular velocity, position or rotation came out NaN
    /// or infinite ([`WorldError::NonFinite`], naming the step, the first such body in
    /// handle order and the field). The check is made in the pass that writes the step
    /// back, before anything is written: on an error no body changes (every body keeps
    /// its state from before the step), the step counter does not advance, and the
    /// sleep stage does not run; the contacts and events are those of the failed step.
    pub fn step(&mut self) -> Result<&StepReport, WorldError> {
        let mut report = self.detection();
        let cfg = self.config;
        let pipeline = self.pipeline;
        let h = cfg.dt / cfg.substeps as f32;

        let solve = pipeline.has(Stage::SolveContacts);
        if solve {
            let t = Instant::now();
            self.solver.prepare(
                &self.bodies,
                &self.states,
                &self.contacts,
                &cfg.effects,
                self.custom_materials,
                h,
            );
            stamp(&mut report, Stage::SolveContacts, t);
        }
        for _ in 0..cfg.substeps {
            if pipeline.has(Stage::IntegrateVelocities) {
                let t = Instant::now();
                stages::integrate_velocities(&mut self.states, &self.awake, h, &cfg.effects);
                stamp(&mut report, Stage::IntegrateVelocities, t);
            }
            if solve {
                let t = Instant::now();
                self.solver.warm_start(&mut self.states);
                for _ in 0..cfg.iterations {
                    self.solver.solve(&mut self.states, true);
                }
                stamp(&mut report, Stage::SolveContacts, t);
            }
            if pipeline.has(Stage::IntegratePositions) {
                let t = Instant::now();
                stages::integrate_positions(&mut self.states, &self.awake, h);
                stages::integrate_positions(&mut self.states, &self.kinematic, h);
                stamp(&mut report, Stage::IntegratePositions, t);
            }
            if solve {
                let t = Instant::now();
                self.solver.solve(&mut self.states, false);
                stamp(&mut report, Stage::SolveContacts, t);
            }
        }
        if solve {
            let t = Instant::now();
            self.solver.finish(&mut self.states, &mut self.contacts);
            stamp(&mut report, Stage::SolveContacts, t);
        }
        stages::contact_events(&mut self.contacts, &self.bodies, &mut self.events);
        if let (true, Some(params)) = (pipeline.has(Stage::Continuous), cfg.effects.continuous) {
            let t = Instant::now();
            stages::continuous(
                &self.bodies,
                &mut self.states,
                &self.awake,
                self.broad.as_ref(),
                &self.planes,
                &params,
            );
            stamp(&mut report, Stage::Continuous, t);
        }
        if pipeline.has(Stage::IntegratePositions) {
            let t = Instant::now();
            let step = self.steps + 1;
            let fail = |(index, field, value): (u32, &'static str, f32)| WorldError::NonFinite {
                step,
                body: BodyId::new(index, self.bodies[index as usize].generation),
                field,
                value,
            };
            // Both lists are in index order: the first failure in handle order is the
            // smaller of their first failures.
            let bad = [
                stages::first_non_finite(&self.bodies, &self.states, &self.awake),
                stages::first_non_finite(&self.bodies, &self.states, &self.kinematic),
            ]
            .into_iter()
            .flatten()
            .min_by_key(|bad| bad.0);
            if let Some(bad) = bad {
                self.report = report;
                return Err(fail(bad));
            }
            stages::scatter_states(&mut self.bodies, &self.states, &self.awake);
            stages::scatter_kinematic(&mut self.bodies, &self.states, &self.kinematic);
            stamp(&mut report, Stage::IntegratePositions, t);
        }
        let t = Instant::now();
        stages::refresh_boxes(
            &self.bodies,
            [&self.awake, &self.kinematic],
            self.broad.as_mut(),
            cfg.margin,
        );
        stamp(&mut report, Stage::BroadPhase, t);
        if let (true, Some(params)) = (pipeline.has(Stage::Sleep), cfg.effects.sleeping) {
            let t = Instant::now();
            stages::sleep::sleep(
                &mut self.bodies,
                &self.contacts,
                !self.kinematic.is_empty(),
                &params,
                cfg.dt,
                &mut self.sleep_scratch,
            );
            stamp(&mut report, Stage::Sleep, t);
        }
        self.steps += 1;
        self.report = report;
        Ok(&self.report)
    }
}

impl World {
    /// Collision detection alone on the current poses: the broad and narrow phases that
    /// begin every [`World::step`], without integrating or solving anything. Afterwards
    /// [`World::contacts`], [`World::events`] and [`World::report`] describe the
    /// detection; the step counter does not advance. Replays use it to run recorded
    /// poses (set with [`World::set_pose`]) through detection.
    ///
    /// ```
    /// use impact_sim::{scene::Scene, pipeline::Stage, World};
    /// use impact_narrow::Pose;
    /// let scene = Scene::from_ron_str(r#"Scene(dt: 0.01, steps: 1, broad_phase: BruteForce,
    ///     bodies: [Body(shape: Sphere(radius: 0.5)), Body(shape: Sphere(radius: 0.5), position: (5.0, 0.0, 0.0))])"#,
    ///     "inline").unwrap();
    /// let mut world = World::from_scene(&scene).unwrap();
    /// assert_eq!(world.detect().touching_pairs, 0);
    /// let second = world.handle(1).unwrap();
    /// world.set_pose(second, Pose::from_translation(glam::Vec3::new(0.9, 0.0, 0.0))).unwrap();
    /// let report = *world.detect();
    /// assert_eq!(report.touching_pairs, 1);
    /// assert!(!report.ran(Stage::IntegratePositions));
    /// assert_eq!(world.steps(), 0);
    /// ```
    pub fn detect(&mut self) -> &StepReport {
        self.report = self.detection();
        stages::contact_events(&mut self.contacts, &self.bodies, &mut self.events);
        &self.report
    }

    /// The broad and narrow phases, with a fresh report of them.
    fn detection(&mut self) -> StepReport {
        let mut report = StepReport {
            bodies: self.live,
            ..StepReport::default()
        };
        self.events.clear();
        self.events.append(&mut self.pending_events);
        let cfg = self.config;

        stages::gather_states(
            &mut self.bodies,
            &mut self.states,
            &mut self.awake,
            &mut self.kinematic,
            cfg.dt,
        );
        report.awake_bodies = self.awake.len();

        let t = Instant::now();
        stages::broad_phase(
            &self.bodies,
            self.broad.as_mut(),
            self.custom_groups,
            &mut self.pairs,
        );
        stamp(&mut report, Stage::BroadPhase, t);

        let t = Instant::now();
        std::mem::swap(&mut self.contacts, &mut self.previous);
        stages::narrow_phase(
            &self.bodies,
            &self.pairs,
            &self.previous,
            stages::NarrowOut {
                contacts: &mut self.contacts,
                events: &mut self.events,
                scratch: &mut self.part_scratch,
            },
            &cfg,
            &mut report,
        );
        stamp(&mut report, Stage::NarrowPhase, t);
        report
    }
}

fn stamp(report: &mut StepReport, stage: Stage, start: Instant) {
    report.ran[stage as usize] = true;
    report.time[stage as usize] += start.elapsed();
}

fn wake(body: &mut Body) {
    body.sleeping = false;
    body.sleep_time = 0.0;
}

fn finite_input(body: BodyId, field: &'static str, value: Vec3) -> Result<(), WorldError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(WorldError::NonFiniteInput { body, field, value })
    }
}

/// A pose the world can hold: a finite position, and a rotation the narrow phase
/// accepts, kept bit for bit when it is unit length within rounding (a recorded pose
/// replays exactly) and renormalised otherwise.
fn checked_pose(body: BodyId, pose: Pose) -> Result<Pose, WorldError> {
    finite_input(body, "position", pose.translation)?;
    let checked = Pose::new(pose.translation, pose.rotation).map_err(|_| WorldError::Rotation {
        body,
        value: pose.rotation,
        length: pose.rotation.length(),
    })?;
    if (pose.rotation.length_squared() - 1.0).abs() <= 4.0 * f32::EPSILON {
        Ok(pose)
    } else {
        Ok(checked)
    }
}
