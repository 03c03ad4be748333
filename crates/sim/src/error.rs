//! Why the world refused a configuration, an edit or a step.

use crate::body::BodyId;
use crate::scene::BodyKind;
use glam::{Quat, Vec3};

/// Why a [`World`](crate::World) call was refused, or why a step stopped. Every variant
/// names the field (and the body) at fault; nothing is a string to parse.
///
/// Body descriptions ([`add_body`](crate::World::add_body), scene bodies) are checked
/// by [`BodyError`](crate::scene::BodyError), which names the description's field.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum WorldError {
    /// A configuration value is out of its range.
    #[error("{field} must be {expected} (got {value})")]
    Config {
        /// The field: `"dt"`, `"substeps"`, `"Gravity"`, `"Friction"`, `"Contact.hertz"`...
        field: &'static str,
        /// The range it must lie in, in words.
        expected: &'static str,
        /// The value given (counts widened to `f64`; a vector's largest component).
        value: f64,
    },
    /// An effect needs another one that the configuration lacks (nothing is implied).
    #[error("effect {effect} needs the {needs} effect (nothing is implied)")]
    MissingEffect {
        /// The effect given.
        effect: &'static str,
        /// The effect it needs.
        needs: &'static str,
    },
    /// The handle names no live body: it was removed (its slot may hold a newer body
    /// with a later generation), or it was never issued by this world.
    #[error("body {0}: stale handle (the body was removed or never existed)")]
    StaleHandle(BodyId),
    /// The call needs another kind of body (e.g. a velocity for a static body).
    #[error("body {body}: {operation} needs a {needs} body, this one is {kind:?}")]
    WrongKind {
        /// The body.
        body: BodyId,
        /// What was asked.
        operation: &'static str,
        /// Its kind.
        kind: BodyKind,
        /// The kinds that allow it, in words.
        needs: &'static str,
    },
    /// A vector argument has a NaN or infinite component, or is beyond its bound.
    #[error("body {body}: {field} must be finite (got {value})")]
    NonFiniteInput {
        /// The body.
        body: BodyId,
        /// The argument: `"position"`, `"linear velocity"`, `"impulse"`, `"point"`...
        field: &'static str,
        /// Its value.
        value: Vec3,
    },
    /// A scalar argument is out of its range.
    #[error("body {body}: {field} must be {expected} (got {value})")]
    OutOfRange {
        /// The body.
        body: BodyId,
        /// The argument: `"friction"`, `"restitution"`.
        field: &'static str,
        /// The range, in words.
        expected: &'static str,
        /// Its value.
        value: f32,
    },
    /// A rotation is zero, not finite, or too far from unit length to be a rotation.
    #[error("body {body}: rotation {value} is not a unit quaternion (length {length})")]
    Rotation {
        /// The body.
        body: BodyId,
        /// The quaternion given.
        value: Quat,
        /// Its length.
        length: f32,
    },
    /// A step made a body's state non-finite; the step stopped before writing any body
    /// back (see [`World::step`](crate::World::step)). Also what
    /// [`World::checked_state_hash`](crate::World::checked_state_hash) reports.
    #[error("step {step}: body {body}: {field} is {value}")]
    NonFinite {
        /// The step that failed (1 for the first step; for a state check, the steps
        /// taken so far).
        step: u64,
        /// The first body (in handle order) whose state failed.
        body: BodyId,
        /// `"linear velocity"`, `"angular velocity"`, `"position"`, `"rotation"`, or,
        /// from a state check, one number: `"position.x"` ... `"angular_velocity.z"`.
        field: &'static str,
        /// The offending number (NaN or ±∞).
        value: f32,
    },
}
