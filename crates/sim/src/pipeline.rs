//! The stages a world runs, chosen from the scene's effects, and the per-step report.

use crate::scene::{ContactParams, ContinuousParams, DampingParams, Effect, SleepParams};
use glam::Vec3;
use serde::Serialize;
use std::time::Duration;

/// One stage of a step, in the order they run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub enum Stage {
    /// Candidate pairs from the bodies' AABBs.
    BroadPhase,
    /// Contact manifolds of the candidate pairs.
    NarrowPhase,
    /// Gravity and damping, once per substep.
    IntegrateVelocities,
    /// Contact impulses (warm start, solve, relax, restitution).
    SolveContacts,
    /// Positions and orientations from velocities, once per substep.
    IntegratePositions,
    /// Fast bodies (and bullets) swept over the step and stopped at their first time of
    /// impact.
    Continuous,
    /// Islands of resting bodies fall asleep or wake up.
    Sleep,
}

impl Stage {
    /// Every stage, in pipeline order.
    pub const ALL: [Stage; Stage::COUNT] = [
        Stage::BroadPhase,
        Stage::NarrowPhase,
        Stage::IntegrateVelocities,
        Stage::SolveContacts,
        Stage::IntegratePositions,
        Stage::Continuous,
        Stage::Sleep,
    ];

    /// How many stages there are.
    pub const COUNT: usize = 7;

    /// A short lower-case name for tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Stage::BroadPhase => "broad_phase",
            Stage::NarrowPhase => "narrow_phase",
            Stage::IntegrateVelocities => "integrate_velocities",
            Stage::SolveContacts => "solve_contacts",
            Stage::IntegratePositions => "integrate_positions",
            Stage::Continuous => "continuous",
            Stage::Sleep => "sleep",
        }
    }
}

/// What the effects ask of the world, with every parameter resolved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Effects {
    /// Gravity, if named.
    pub gravity: Option<Vec3>,
    /// Damping, if named.
    pub damping: Option<DampingParams>,
    /// Contact response, if named.
    pub contact: Option<ContactParams>,
    /// Friction coefficient, if named.
    pub friction: Option<f32>,
    /// Restitution coefficient, if named.
    pub restitution: Option<f32>,
    /// Rolling resistance coefficient, if named.
    pub rolling_resistance: Option<f32>,
    /// Sleeping, if named.
    pub sleeping: Option<SleepParams>,
    /// Continuous collision, if named.
    pub continuous: Option<ContinuousParams>,
}

impl Effects {
    /// Collects a list of effects (a later duplicate overrides an earlier one).
    pub fn from_list(list: &[Effect]) -> Effects {
        let mut e = Effects {
            gravity: None,
            damping: None,
            contact: None,
            friction: None,
            restitution: None,
            rolling_resistance: None,
            sleeping: None,
            continuous: None,
        };
        for effect in list {
            match *effect {
                Effect::Gravity(g) => e.gravity = Some(g),
                Effect::Contact(c) => e.contact = Some(c),
                Effect::Friction(mu) => e.friction = Some(mu),
                Effect::Restitution(r) => e.restitution = Some(r),
                Effect::RollingResistance(c) => e.rolling_resistance = Some(c),
                Effect::Sleeping(s) => e.sleeping = Some(s),
                Effect::Damping(d) => e.damping = Some(d),
                Effect::Continuous(c) => e.continuous = Some(c),
            }
        }
        e
    }
}

/// The stages a world runs: exactly those some effect needs. Broad and narrow phases
/// always run (detection is what the engine is for); integrating positions runs when
/// the world has bodies that move (dynamic or kinematic: their velocities move them).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pipeline {
    enabled: [bool; Stage::COUNT],
}

impl Pipeline {
    /// The pipeline for these effects in a world with (or without) moving bodies
    /// (dynamic or kinematic).
    ///
    /// ```
    /// use impact_sim::pipeline::{Effects, Pipeline, Stage};
    /// let detection_only = Pipeline::new(&Effects::from_list(&[]), true);
    /// assert!(!detection_only.has(Stage::SolveContacts));
    /// assert!(!detection_only.has(Stage::IntegrateVelocities));
    /// assert!(detection_only.has(Stage::NarrowPhase));
    /// ```
    pub fn new(effects: &Effects, has_dynamic_bodies: bool) -> Pipeline {
        let mut enabled = [false; Stage::COUNT];
        let mut set = |s: Stage, on: bool| enabled[s as usize] = on;
        set(Stage::BroadPhase, true);
        set(Stage::NarrowPhase, true);
        set(
            Stage::IntegrateVelocities,
            has_dynamic_bodies && (effects.gravity.is_some() || effects.damping.is_some()),
        );
        set(
            Stage::SolveContacts,
            has_dynamic_bodies && effects.contact.is_some(),
        );
        set(Stage::IntegratePositions, has_dynamic_bodies);
        set(
            Stage::Continuous,
            has_dynamic_bodies && effects.continuous.is_some(),
        );
        set(
            Stage::Sleep,
            has_dynamic_bodies && effects.sleeping.is_some(),
        );
        Pipeline { enabled }
    }

    /// Whether `stage` is in the pipeline.
    #[inline]
    pub fn has(&self, stage: Stage) -> bool {
        self.enabled[stage as usize]
    }

    /// The stages in the pipeline, in order.
    pub fn stages(&self) -> impl Iterator<Item = Stage> + '_ {
        Stage::ALL.into_iter().filter(|&s| self.has(s))
    }
}

/// What one step did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepReport {
    /// Which stages ran (indexed by `Stage as usize`).
    pub ran: [bool; Stage::COUNT],
    /// Wall time of each stage in this step (zero for stages that did not run).
    pub time: [Duration; Stage::COUNT],
    /// Live bodies.
    pub bodies: usize,
    /// Bodies simulated this step (dynamic and awake).
    pub awake_bodies: usize,
    /// Pairs the broad phase reported.
    pub candidate_pairs: usize,
    /// Pairs whose manifold has a point at or below zero distance.
    pub touching_pairs: usize,
    /// Points at or below zero distance, over all manifolds.
    pub contact_points: usize,
    /// Deepest penetration over all contact points, metres (>= 0).
    pub max_penetration: f32,
    /// Candidate pairs past [`pair_limit`] (the last in pair order), which got no
    /// manifold this step: bodies piled far denser than any resting contact allows (all
    /// spawned at one point), whose pairs would otherwise need memory quadratic in the
    /// body count. The pairs kept push their bodies apart, so the count falls as the
    /// pile separates. 0 in every physically plausible scene.
    pub pairs_over_limit: usize,
}

/// The most candidate pairs the narrow phase computes manifolds for in one step, for a
/// world of `bodies` bodies: 64 per body (a resting pile has about 6 to 13), at least
/// 65,536. A manifold with its cached impulses takes a few hundred bytes, so this bounds
/// the contact memory at some 20 kB per body.
pub fn pair_limit(bodies: usize) -> usize {
    bodies.saturating_mul(64).max(1 << 16)
}

impl StepReport {
    /// Whether `stage` ran in this step.
    #[inline]
    pub fn ran(&self, stage: Stage) -> bool {
        self.ran[stage as usize]
    }

    /// Wall time of `stage` in this step.
    #[inline]
    pub fn time(&self, stage: Stage) -> Duration {
        self.time[stage as usize]
    }

    /// Wall time of the whole step (the sum of the stages).
    pub fn total_time(&self) -> Duration {
        self.time.iter().sum()
    }
}
