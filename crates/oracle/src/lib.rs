//! # impact-oracle
//!
//! What impact's oracle tests and benchmarks compare it with: parry3d's twins of its
//! bounding volumes ([`volumes`]) and contact shapes ([`shapes`]), with the separation
//! judge of a claimed contact depth, and an f64 [`reference`](mod@reference) for overlaps, distances and
//! rays that shares no code with either engine, the third opinion where they disagree.
#![warn(missing_docs)]

pub mod casts;
pub mod complex;
pub mod rapier;
pub mod reference;
pub mod shapes;
pub mod volumes;
