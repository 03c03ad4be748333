//! # impact-testkit
//!
//! What impact's tests, benchmarks, examples and report share: one seeded [`Rng`] (a
//! thin layer of samplers over [`impact_rng::SplitMix64`]), random volumes and contact
//! shapes of every kind, k-DOP and point-set helpers, the moving-boxes broad-phase scene,
//! and the contact-test references that need no outside engine. The parry3d twins live
//! in `impact-oracle`, so that code linking this crate does not compile parry.
//!
//! ```
//! use impact_testkit::Rng;
//! let mut rng = Rng::new(7);
//! let q = rng.rotation();
//! assert!((q.length() - 1.0).abs() < 1e-6);
//! let d = rng.direction();
//! assert!((d.length() - 1.0).abs() < 1e-6);
//! ```
#![warn(missing_docs)]

pub mod alloc;
pub mod contact;
pub mod kdop;
pub mod moving_boxes;
pub mod points;
mod rng;
pub mod search;
pub mod shapes;
pub mod volumes;

pub use rng::Rng;
