//! The `xcheck-scene/1` document: shapes in their body frames and frames of poses.

use crate::XcheckError;
use serde::{Deserialize, Serialize};

/// The format tag of a scene document.
pub const SCENE_FORMAT: &str = "xcheck-scene/1";

/// A scene to cross-check: optional ground, free bodies, and frames of poses.
///
/// ```
/// use impact_xcheck::XcheckScene;
/// let text = r#"{"format": "xcheck-scene/1", "ground": {"normal": [0, 0, 1], "offset": 0},
///   "bodies": [{"name": "ball", "shape": {"type": "sphere", "radius": 0.5}}],
///   "frames": [[[0, 0, 0.49, 1, 0, 0, 0]]]}"#;
/// let scene = XcheckScene::from_json(text).unwrap();
/// assert_eq!(scene.frames[0][0][3], 1.0); // w first
/// assert_eq!(XcheckScene::from_json(&scene.to_json()).unwrap(), scene);
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct XcheckScene {
    /// Always [`SCENE_FORMAT`].
    pub format: String,
    /// The half-space `normal · p <= offset`; `None` (null or absent) for no ground.
    #[serde(default)]
    pub ground: Option<Ground>,
    /// The free bodies; a pair `(a, b)` in a result indexes this list.
    pub bodies: Vec<Body>,
    /// One entry per frame, each one pose per body: `[x, y, z, qw, qx, qy, qz]`.
    pub frames: Vec<Vec<[f64; 7]>>,
}

/// The static ground half-space `normal · p <= offset`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ground {
    /// Outward normal of the surface (need not be unit).
    pub normal: [f64; 3],
    /// Offset along the normal (of the unit normal, once normalised by the reader).
    pub offset: f64,
}

/// One free body with one shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// A label for people; not used by the checkers.
    #[serde(default)]
    pub name: String,
    /// The shape in the body frame.
    pub shape: ShapeSpec,
}

/// A shape in its body frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
pub enum ShapeSpec {
    /// A ball centred at the body origin.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// A box `[-half_extents, half_extents]` about the body origin.
    Box {
        /// Half size along each body axis.
        half_extents: [f64; 3],
    },
    /// The points within `radius` of the segment `a`–`b`.
    Capsule {
        /// Radius.
        radius: f64,
        /// First segment end.
        a: [f64; 3],
        /// Second segment end.
        b: [f64; 3],
    },
    /// The convex hull of the vertices.
    Convex {
        /// At least four points not on one plane.
        vertices: Vec<[f64; 3]>,
    },
}

impl ShapeSpec {
    /// The radius of a ball about the body origin that holds the shape.
    pub fn bounding_radius(&self) -> f64 {
        let norm = |p: &[f64; 3]| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        match self {
            ShapeSpec::Sphere { radius } => *radius,
            ShapeSpec::Box { half_extents } => norm(half_extents),
            ShapeSpec::Capsule { radius, a, b } => norm(a).max(norm(b)) + radius,
            ShapeSpec::Convex { vertices } => vertices.iter().map(norm).fold(0.0, f64::max),
        }
    }

    /// A short name of the shape type, as pair types are named (`"sphere"`, `"box"`, ...).
    pub fn kind(&self) -> &'static str {
        match self {
            ShapeSpec::Sphere { .. } => "sphere",
            ShapeSpec::Box { .. } => "box",
            ShapeSpec::Capsule { .. } => "capsule",
            ShapeSpec::Convex { .. } => "convex",
        }
    }
}

impl XcheckScene {
    /// Parses and validates a scene (see [`validate`](Self::validate)).
    pub fn from_json(text: &str) -> Result<XcheckScene, XcheckError> {
        let scene: XcheckScene = serde_json::from_str(text).map_err(XcheckError::Json)?;
        scene.validate()?;
        Ok(scene)
    }

    /// Compact JSON; every f64 is written with the digits that read back to it exactly.
    pub fn to_json(&self) -> String {
        // Serialising plain data to a String cannot fail.
        serde_json::to_string(self).unwrap_or_default()
    }

    /// Checks the format tag, that every frame has one pose per body, that numbers are
    /// finite, shapes have positive sizes and quaternions are not zero.
    pub fn validate(&self) -> Result<(), XcheckError> {
        if self.format != SCENE_FORMAT {
            return Err(XcheckError::Format {
                expected: SCENE_FORMAT,
                found: self.format.clone(),
            });
        }
        if let Some(g) = &self.ground {
            let n = g.normal;
            if !(n.iter().all(|x| x.is_finite()) && g.offset.is_finite()) {
                return Err(XcheckError::Shape {
                    body: None,
                    reason: "ground normal and offset must be finite".into(),
                });
            }
            if n == [0.0; 3] {
                return Err(XcheckError::Shape {
                    body: None,
                    reason: "ground normal is zero".into(),
                });
            }
        }
        for (i, body) in self.bodies.iter().enumerate() {
            check_shape(&body.shape).map_err(|reason| XcheckError::Shape {
                body: Some(i),
                reason,
            })?;
        }
        for (f, frame) in self.frames.iter().enumerate() {
            if frame.len() != self.bodies.len() {
                return Err(XcheckError::FrameLength {
                    frame: f,
                    poses: frame.len(),
                    bodies: self.bodies.len(),
                });
            }
            for (b, pose) in frame.iter().enumerate() {
                let q = &pose[3..];
                let q_len = q.iter().map(|x| x * x).sum::<f64>().sqrt();
                if !(pose.iter().all(|x| x.is_finite()) && q_len > 0.5 && q_len < 2.0) {
                    return Err(XcheckError::Pose {
                        frame: f,
                        body: b,
                        reason: format!(
                            "needs finite numbers and a unit quaternion (w first), got {pose:?}"
                        ),
                    });
                }
            }
        }
        Ok(())
    }
}

fn check_shape(shape: &ShapeSpec) -> Result<(), String> {
    let positive = |x: f64, what: &str| {
        if x.is_finite() && x > 0.0 {
            Ok(())
        } else {
            Err(format!("{what} must be finite and positive, got {x}"))
        }
    };
    let finite = |p: &[f64; 3], what: &str| {
        if p.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(format!("{what} must be finite, got {p:?}"))
        }
    };
    match shape {
        ShapeSpec::Sphere { radius } => positive(*radius, "sphere radius"),
        ShapeSpec::Box { half_extents } => half_extents
            .iter()
            .try_for_each(|h| positive(*h, "box half extent")),
        ShapeSpec::Capsule { radius, a, b } => {
            positive(*radius, "capsule radius")?;
            finite(a, "capsule end a")?;
            finite(b, "capsule end b")
        }
        ShapeSpec::Convex { vertices } => {
            if vertices.len() < 4 {
                return Err(format!(
                    "a convex shape needs at least 4 vertices, got {}",
                    vertices.len()
                ));
            }
            vertices.iter().try_for_each(|v| finite(v, "convex vertex"))
        }
    }
}
