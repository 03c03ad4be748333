//! # impact-xcheck
//!
//! Cross-checks of impact's collision detection against outside engines. Two JSON
//! documents connect the engine to a checker (specified in `docs/xcheck.md`):
//!
//! * [`XcheckScene`] (`xcheck-scene/1`): shapes in their body frames, an optional ground
//!   half-space, and frames of poses (quaternions **w first**); `xcheck-scene/2` adds a
//!   static heightfield and compound bodies (several geoms at local poses);
//! * [`XcheckResult`] (`xcheck-result/1`): per frame the touching pairs with their contact
//!   counts and deepest signed distances.
//!
//! [`detect`] runs our narrow phase on every frame of a scene; [`export`] writes a scene
//! from our shapes and poses; [`compare`] applies the cross-check rules to two results.
//!
//! ```
//! use impact_xcheck::{detect, XcheckScene};
//! let text = r#"{"format": "xcheck-scene/1", "ground": {"normal": [0, 0, 1], "offset": 0},
//!   "bodies": [{"name": "cube", "shape": {"type": "box", "half_extents": [0.5, 0.5, 0.5]}}],
//!   "frames": [[[0, 0, 0.499, 1, 0, 0, 0]], [[0, 0, 0.6, 1, 0, 0, 0]]]}"#;
//! let result = detect(&XcheckScene::from_json(text).unwrap()).unwrap();
//! assert_eq!(result.frames[0].ncon, 4); // resting flat on the ground: 4 corners
//! assert!((result.frames[0].pairs[0].min_dist + 0.001).abs() < 1e-6);
//! assert!(result.frames[1].pairs.is_empty()); // lifted off
//! ```
#![warn(missing_docs)]

pub mod compare;
mod detect;
mod export;
mod result;
mod scene;

pub use compare::{compare, Comparison, Tolerances};
pub use detect::{detect, to_pose, to_shape, DetectScene, ShapeSpecError, ENGINE};
pub use export::export;
pub use result::{
    NearPair, NearPartPair, PartPair, ResultFrame, TouchingPair, XcheckResult, GROUND, HFIELD,
    RESULT_FORMAT,
};
pub use scene::{
    Body, Geom, Ground, HFieldSpec, ShapeSpec, XcheckScene, IDENTITY_POSE, MAX_GEOMS,
    MAX_HFIELD_SAMPLES, SCENE_FORMAT, SCENE_FORMAT_2,
};

use std::fmt;

/// Why a document could not be read, or a scene not be converted or exported.
#[derive(Debug)]
pub enum XcheckError {
    /// Not JSON, or JSON of the wrong shape (a pose of 6 numbers, a missing field, an
    /// unknown shape type, ...).
    Json(serde_json::Error),
    /// The `format` tag is not the expected one.
    Format {
        /// The tag this reader understands.
        expected: &'static str,
        /// The tag the file has.
        found: String,
    },
    /// A frame does not have one pose per body.
    FrameLength {
        /// Frame index.
        frame: usize,
        /// Poses in the frame.
        poses: usize,
        /// Bodies in the scene.
        bodies: usize,
    },
    /// A pose is not finite or its quaternion is not (nearly) unit.
    Pose {
        /// Frame index.
        frame: usize,
        /// Body index.
        body: usize,
        /// What is wrong.
        reason: String,
    },
    /// The heightfield is invalid (too few samples, a height count that is not
    /// `rows × columns`, a cell size or height that is not finite and positive, ...).
    HField(String),
    /// A shape (or the ground, `body: None`) is invalid.
    Shape {
        /// Body index, `None` for the ground.
        body: Option<usize>,
        /// What is wrong.
        reason: String,
    },
    /// A result document is inconsistent.
    Result {
        /// Frame index.
        frame: usize,
        /// What is wrong.
        reason: String,
    },
}

impl fmt::Display for XcheckError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            XcheckError::Json(e) => write!(f, "bad JSON: {e}"),
            XcheckError::Format { expected, found } => {
                write!(f, "format is {found:?}, expected {expected:?}")
            }
            XcheckError::FrameLength {
                frame,
                poses,
                bodies,
            } => write!(
                f,
                "frame {frame} has {poses} poses for {bodies} bodies (one per body expected)"
            ),
            XcheckError::Pose {
                frame,
                body,
                reason,
            } => write!(f, "frame {frame}, body {body}: {reason}"),
            XcheckError::HField(reason) => write!(f, "hfield: {reason}"),
            XcheckError::Shape { body: None, reason } => write!(f, "ground: {reason}"),
            XcheckError::Shape {
                body: Some(b),
                reason,
            } => write!(f, "body {b}: {reason}"),
            XcheckError::Result { frame, reason } => write!(f, "result frame {frame}: {reason}"),
        }
    }
}

impl std::error::Error for XcheckError {}
