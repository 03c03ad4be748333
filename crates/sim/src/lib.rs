//! # impact-sim
//!
//! The simulation driver: [`scene`]s read from RON, a [`World`] whose pipeline holds only
//! the stages its scene's effects need, a soft-step contact solver, per-step reports,
//! contact events, [`record`]ings that replay bit for bit, and a world written back as a
//! scene ([`World::to_scene`]) or as a snapshot of its whole state ([`World::snapshot`]).
//!
//! ```
//! use impact_sim::{scene::Scene, pipeline::Stage, World};
//! let scene = Scene::from_ron_str(r#"Scene(
//!     dt: 0.01, steps: 100, broad_phase: BruteForce,
//!     effects: [Gravity(0.0, -10.0, 0.0)],
//!     bodies: [Body(shape: Sphere(radius: 0.5), position: (0.0, 10.0, 0.0))],
//! )"#, "inline").unwrap();
//! let mut world = World::from_scene(&scene).unwrap();
//! let report = *world.step().unwrap();
//! assert!(report.ran(Stage::IntegrateVelocities));
//! assert!(!report.ran(Stage::SolveContacts)); // no Contact effect, no solver
//! let (_, ball) = world.bodies().next().unwrap();
//! assert!(ball.velocity().y < 0.0);
//! ```
#![warn(missing_docs)]

mod adapter;
mod body;
mod contacts;
pub mod edit;
mod error;
pub mod filter;
mod hash;
pub mod pipeline;
pub mod query;
pub mod record;
pub mod scene;
mod snapshot;
pub use snapshot::{SnapshotError, SNAPSHOT_MAGIC, SNAPSHOT_VERSION};
mod solver;
mod stages;
mod world;

pub use body::{Body, BodyId};
pub use contacts::{ContactEvent, ContactEventKind};
pub use error::WorldError;
pub use filter::CollisionGroups;
pub use query::{QueryFilter, RayHit, ShapeHit};
pub use world::{World, WorldConfig, MAX_DT, MAX_GRAVITY, MAX_ITERATIONS, MAX_SUBSTEPS};

/// The README's examples, compiled and run as doctests so they cannot rot.
#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
