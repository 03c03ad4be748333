//! The world: bodies, the pipeline built from the scene's effects, and `step`.

use crate::body::{Body, BodyId, BodyState};
use crate::contacts::{ContactEvent, ContactEventKind, ContactPair};
use crate::pipeline::{Effects, Pipeline, Stage, StepReport};
use crate::scene::{BodyDesc, BodyError, BodyKind, BroadPhaseKind, Scene, SceneError};
use crate::solver::Solver;
use crate::stages;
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

/// A simulation world. Build it from a [`Scene`], then call [`World::step`] from a game
/// loop: steps allocate nothing once buffers have grown to the scene's size.
pub struct World {
    config: WorldConfig,
    pipeline: Pipeline,
    bodies: Vec<Body>,
    free: Vec<u32>,
    live: usize,
    pub(crate) broad: Box<dyn BroadPhase + Send>,
    /// Slots of the live plane bodies, ascending: queries test them directly, since a
    /// plane's broad-phase box reaches only so far.
    pub(crate) planes: Vec<u32>,
    pairs: Vec<Pair>,
    contacts: Vec<ContactPair>,
    previous: Vec<ContactPair>,
    events: Vec<ContactEvent>,
    pending_events: Vec<ContactEvent>,
    states: Vec<BodyState>,
    awake: Vec<u32>,
    solver: Solver,
    sleep_scratch: stages::sleep::Scratch,
    report: StepReport,
    steps: u64,
}

impl World {
    /// An empty world.
    pub fn new(config: WorldConfig) -> World {
        World {
            config,
            pipeline: Pipeline::new(&config.effects, false),
            bodies: Vec::new(),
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
            solver: Solver::default(),
            sleep_scratch: Default::default(),
            report: StepReport::default(),
            steps: 0,
        }
    }

    /// The world a scene describes (validated; generators expanded).
    pub fn from_scene(scene: &Scene) -> Result<World, SceneError> {
        let bodies = scene.resolve()?;
        let effects = Effects::from_list(&scene.effects);
        let mut world = World::new(WorldConfig {
            dt: scene.dt,
            substeps: scene.substeps,
            iterations: scene.iterations,
            margin: scene.margin,
            // Detection alone reports exact manifolds; recycling is for the solver.
            recycle_distance: if effects.contact.is_some() {
                scene.recycle_distance
            } else {
                0.0
            },
            broad_phase: scene.broad_phase,
            effects,
            reduce_contacts: scene.reduce_contacts,
        });
        world.bodies.reserve(bodies.len());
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
    /// the description.
    pub fn add_body(&mut self, desc: &BodyDesc) -> Result<BodyId, BodyError> {
        crate::scene::check_body(desc)?;
        let body = Body::from_desc(desc)?;
        let aabb = body.aabb(self.config.margin);
        let id = match self.free.pop() {
            Some(id) => {
                self.bodies[id as usize] = body;
                id
            }
            None => {
                self.bodies.push(body);
                (self.bodies.len() - 1) as u32
            }
        };
        self.broad.insert(id, aabb);
        if matches!(self.bodies[id as usize].shape, Shape::Plane { .. }) {
            if let Err(at) = self.planes.binary_search(&id) {
                self.planes.insert(at, id);
            }
        }
        self.live += 1;
        self.refresh_pipeline();
        Ok(BodyId(id))
    }

    /// Removes a body; its touching contacts end (reported by the next step's events)
    /// and the bodies it touched wake up. Returns whether the handle was live.
    pub fn remove_body(&mut self, id: BodyId) -> bool {
        let Some(body) = self.bodies.get_mut(id.0 as usize) else {
            return false;
        };
        if !body.alive {
            return false;
        }
        body.alive = false;
        self.broad.remove(id.0);
        self.planes.retain(|&p| p != id.0);
        self.free.push(id.0);
        self.live -= 1;
        let (bodies, pending) = (&mut self.bodies, &mut self.pending_events);
        self.contacts.retain(|c| {
            let involved = c.pair.lo == id.0 || c.pair.hi == id.0;
            if involved {
                for other in [c.pair.lo, c.pair.hi] {
                    wake(&mut bodies[other as usize]);
                }
                if c.touching {
                    pending.push(ContactEvent::new(ContactEventKind::End, c.pair));
                }
            }
            !involved
        });
        self.refresh_pipeline();
        true
    }

    /// Teleports a body (waking it).
    pub fn set_pose(&mut self, id: BodyId, pose: Pose) -> bool {
        let margin = self.config.margin;
        let Some(body) = self.body_mut(id) else {
            return false;
        };
        body.pose = pose;
        wake(body);
        let aabb = body.aabb(margin);
        self.broad.update(id.0, aabb);
        true
    }

    /// Sets a dynamic body's velocities (waking it); static bodies do not move.
    pub fn set_velocity(&mut self, id: BodyId, linear: glam::Vec3, angular: glam::Vec3) -> bool {
        let Some(body) = self.body_mut(id) else {
            return false;
        };
        if body.kind == BodyKind::Static || !(linear.is_finite() && angular.is_finite()) {
            return false;
        }
        body.velocity = linear;
        body.angular_velocity = angular;
        wake(body);
        true
    }

    fn body_mut(&mut self, id: BodyId) -> Option<&mut Body> {
        self.bodies.get_mut(id.0 as usize).filter(|b| b.alive)
    }

    /// A live body.
    pub fn body(&self, id: BodyId) -> Option<&Body> {
        self.bodies.get(id.0 as usize).filter(|b| b.alive)
    }

    /// Every live body with its handle, in handle order.
    pub fn bodies(&self) -> impl Iterator<Item = (BodyId, &Body)> + '_ {
        self.bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| b.alive)
            .map(|(i, b)| (BodyId(i as u32), b))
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

    /// Contacts that began or ended during the last step (and removals before it).
    pub fn events(&self) -> &[ContactEvent] {
        &self.events
    }

    /// Current manifolds, sorted by pair, with world-space points.
    pub fn contacts(&self) -> impl Iterator<Item = (BodyId, BodyId, &Manifold)> + '_ {
        self.contacts
            .iter()
            .map(|c| (BodyId(c.pair.lo), BodyId(c.pair.hi), &c.manifold))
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

    /// [`World::state_hash`], or the first body and field holding a NaN or an infinity.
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
    pub fn checked_state_hash(&self) -> Result<u64, crate::NonFiniteState> {
        crate::hash::check_finite(self.bodies())?;
        Ok(self.state_hash())
    }

    fn refresh_pipeline(&mut self) {
        let dynamic = self
            .bodies
            .iter()
            .any(|b| b.alive && b.kind == BodyKind::Dynamic);
        self.pipeline = Pipeline::new(&self.config.effects, dynamic);
    }

    /// Advances the world by one time step through the stages of its pipeline:
    /// broad phase, narrow phase, then per substep integrate velocities, solve contacts
    /// and integrate positions (with a relaxation pass), then continuous collision, then
    /// sleep.
    pub fn step(&mut self) -> &StepReport {
        let mut report = self.detection();
        let cfg = self.config;
        let pipeline = self.pipeline;
        let h = cfg.dt / cfg.substeps as f32;

        let solve = pipeline.has(Stage::SolveContacts);
        if solve {
            let t = Instant::now();
            self.solver
                .prepare(&self.bodies, &self.states, &self.contacts, &cfg.effects, h);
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
            stages::scatter_states(&mut self.bodies, &self.states, &self.awake);
            stamp(&mut report, Stage::IntegratePositions, t);
        }
        let t = Instant::now();
        stages::refresh_boxes(&self.bodies, &self.awake, self.broad.as_mut(), cfg.margin);
        stamp(&mut report, Stage::BroadPhase, t);
        if let (true, Some(params)) = (pipeline.has(Stage::Sleep), cfg.effects.sleeping) {
            let t = Instant::now();
            stages::sleep::sleep(
                &mut self.bodies,
                &self.contacts,
                &params,
                cfg.dt,
                &mut self.sleep_scratch,
            );
            stamp(&mut report, Stage::Sleep, t);
        }
        self.steps += 1;
        self.report = report;
        &self.report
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
    /// use impact_sim::{scene::Scene, pipeline::Stage, BodyId, World};
    /// use impact_narrow::Pose;
    /// let scene = Scene::from_ron_str(r#"Scene(dt: 0.01, steps: 1, broad_phase: BruteForce,
    ///     bodies: [Body(shape: Sphere(radius: 0.5)), Body(shape: Sphere(radius: 0.5), position: (5.0, 0.0, 0.0))])"#,
    ///     "inline").unwrap();
    /// let mut world = World::from_scene(&scene).unwrap();
    /// assert_eq!(world.detect().touching_pairs, 0);
    /// world.set_pose(BodyId(1), Pose::from_translation(glam::Vec3::new(0.9, 0.0, 0.0)));
    /// let report = *world.detect();
    /// assert_eq!(report.touching_pairs, 1);
    /// assert!(!report.ran(Stage::IntegratePositions));
    /// assert_eq!(world.steps(), 0);
    /// ```
    pub fn detect(&mut self) -> &StepReport {
        self.report = self.detection();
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

        stages::gather_states(&self.bodies, &mut self.states, &mut self.awake);
        report.awake_bodies = self.awake.len();

        let t = Instant::now();
        stages::broad_phase(self.broad.as_mut(), &mut self.pairs);
        stamp(&mut report, Stage::BroadPhase, t);

        let t = Instant::now();
        std::mem::swap(&mut self.contacts, &mut self.previous);
        stages::narrow_phase(
            &self.bodies,
            &self.pairs,
            &self.previous,
            &mut self.contacts,
            &mut self.events,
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
