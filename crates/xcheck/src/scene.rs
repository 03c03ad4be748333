//! The `xcheck-scene/1` and `/2` documents: shapes in their body frames, an optional
//! ground and heightfield, and frames of poses.

use crate::XcheckError;
use impact_narrow::ROTATION_LENGTH_TOLERANCE;
use serde::{Deserialize, Serialize};

/// The format tag of a scene of primitive bodies and an optional ground.
pub const SCENE_FORMAT: &str = "xcheck-scene/1";

/// The format tag of a scene that uses a heightfield or bodies of several geoms; every
/// `/1` scene is a `/2` scene with the same meaning.
pub const SCENE_FORMAT_2: &str = "xcheck-scene/2";

/// The most geoms one compound body may have.
pub const MAX_GEOMS: usize = 64;

/// The most samples a heightfield may have (a 2049 × 2049 grid).
pub const MAX_HFIELD_SAMPLES: usize = 2049 * 2049;

/// The identity pose `[x, y, z, qw, qx, qy, qz]`.
pub const IDENTITY_POSE: [f64; 7] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];

fn identity_pose() -> [f64; 7] {
    IDENTITY_POSE
}

fn is_identity_pose(p: &[f64; 7]) -> bool {
    *p == IDENTITY_POSE
}

/// A scene to cross-check: optional ground, optional heightfield, free bodies, and
/// frames of poses.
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
    /// [`SCENE_FORMAT`], or [`SCENE_FORMAT_2`] when the scene has a heightfield or a
    /// compound body ([`required_format`](Self::required_format)).
    pub format: String,
    /// The half-space `normal · p <= offset`; `None` (null or absent) for no ground.
    #[serde(default)]
    pub ground: Option<Ground>,
    /// A static heightfield (`xcheck-scene/2`); `None` (null or absent) for none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hfield: Option<HFieldSpec>,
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

/// A static heightfield: `rows × columns` samples `cell` metres apart, in its own frame
/// placed in the world by `pose`.
///
/// In the heightfield's frame, y is up: sample `(row, column)` is the point
/// `(column · cell, height, row · cell)` (rows along z, columns along x, the grid's corner
/// at the origin), and cell `(r, c)` is split into the triangles `[p00, p10, p01]` and
/// `[p10, p11, p01]` (`pij` the sample at row `r + i`, column `c + j`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HFieldSpec {
    /// Samples along z (at least 2).
    pub rows: usize,
    /// Samples along x (at least 2).
    pub columns: usize,
    /// Distance between neighbouring samples on x and on z.
    pub cell: f64,
    /// `rows × columns` heights, row-major (row 0 first).
    pub heights: Vec<f64>,
    /// The heightfield frame in the world, `[x, y, z, qw, qx, qy, qz]` (w first);
    /// absent: the identity.
    #[serde(default = "identity_pose", skip_serializing_if = "is_identity_pose")]
    pub pose: [f64; 7],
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
    /// A body of several primitive geoms, each at a pose in the body frame
    /// (`xcheck-scene/2`); in MuJoCo one body with several geoms.
    Compound {
        /// 2 to [`MAX_GEOMS`] geoms, none of them a compound.
        geoms: Vec<Geom>,
    },
}

/// One geom of a compound body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Geom {
    /// The geom frame in the body frame, `[x, y, z, qw, qx, qy, qz]` (w first); absent:
    /// the identity.
    #[serde(default = "identity_pose", skip_serializing_if = "is_identity_pose")]
    pub pose: [f64; 7],
    /// The primitive in the geom frame (not a compound).
    pub shape: ShapeSpec,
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
            ShapeSpec::Compound { geoms } => geoms
                .iter()
                .map(|g| norm(&[g.pose[0], g.pose[1], g.pose[2]]) + g.shape.bounding_radius())
                .fold(0.0, f64::max),
        }
    }

    /// A short name of the shape type, as pair types are named (`"sphere"`, `"box"`, ...).
    pub fn kind(&self) -> &'static str {
        match self {
            ShapeSpec::Sphere { .. } => "sphere",
            ShapeSpec::Box { .. } => "box",
            ShapeSpec::Capsule { .. } => "capsule",
            ShapeSpec::Convex { .. } => "convex",
            ShapeSpec::Compound { .. } => "compound",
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

    /// The oldest format tag that can hold this scene: [`SCENE_FORMAT_2`] with a
    /// heightfield or a compound body, [`SCENE_FORMAT`] otherwise.
    pub fn required_format(&self) -> &'static str {
        let compound = self
            .bodies
            .iter()
            .any(|b| matches!(b.shape, ShapeSpec::Compound { .. }));
        if self.hfield.is_some() || compound {
            SCENE_FORMAT_2
        } else {
            SCENE_FORMAT
        }
    }

    /// Checks the format tag (a `/1` scene has no heightfield and no compound), that
    /// every frame has one pose per body, that numbers are finite, shapes have positive
    /// sizes, heightfields as many heights as samples, and quaternions are unit.
    pub fn validate(&self) -> Result<(), XcheckError> {
        if self.format != SCENE_FORMAT && self.format != SCENE_FORMAT_2 {
            return Err(XcheckError::Format {
                expected: SCENE_FORMAT_2,
                found: self.format.clone(),
            });
        }
        let required = self.required_format();
        if self.format == SCENE_FORMAT && required != SCENE_FORMAT {
            return Err(XcheckError::Format {
                expected: required,
                found: self.format.clone(),
            });
        }
        if let Some(h) = &self.hfield {
            check_hfield(h).map_err(XcheckError::HField)?;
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
                check_pose(pose).map_err(|reason| XcheckError::Pose {
                    frame: f,
                    body: b,
                    reason,
                })?;
            }
        }
        Ok(())
    }
}

/// A pose `[x, y, z, qw, qx, qy, qz]`: finite, its quaternion unit within
/// [`ROTATION_LENGTH_TOLERANCE`] (loose enough for 6-digit text; readers normalise it).
fn check_pose(pose: &[f64; 7]) -> Result<(), String> {
    let q_len = pose[3..].iter().map(|x| x * x).sum::<f64>().sqrt();
    let tolerance = f64::from(ROTATION_LENGTH_TOLERANCE);
    if pose.iter().all(|x| x.is_finite()) && (q_len - 1.0).abs() <= tolerance {
        Ok(())
    } else {
        Err(format!(
            "needs finite numbers and a unit quaternion (w first), got {pose:?}"
        ))
    }
}

fn check_hfield(h: &HFieldSpec) -> Result<(), String> {
    if h.rows < 2 || h.columns < 2 {
        return Err(format!(
            "needs at least 2 × 2 samples, got {} × {}",
            h.rows, h.columns
        ));
    }
    match h.rows.checked_mul(h.columns) {
        Some(n) if n <= MAX_HFIELD_SAMPLES => {
            if h.heights.len() != n {
                return Err(format!(
                    "{} × {} samples need {n} heights, got {}",
                    h.rows,
                    h.columns,
                    h.heights.len()
                ));
            }
        }
        _ => {
            return Err(format!(
                "{} × {} samples, at most {MAX_HFIELD_SAMPLES} are supported",
                h.rows, h.columns
            ))
        }
    }
    if !(h.cell.is_finite() && h.cell > 0.0) {
        return Err(format!("cell must be finite and positive, got {}", h.cell));
    }
    if let Some(i) = h.heights.iter().position(|x| !x.is_finite()) {
        return Err(format!("height {i} is not finite"));
    }
    check_pose(&h.pose).map_err(|e| format!("pose {e}"))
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
        ShapeSpec::Compound { geoms } => {
            if geoms.len() < 2 || geoms.len() > MAX_GEOMS {
                return Err(format!(
                    "a compound needs 2 to {MAX_GEOMS} geoms, got {}",
                    geoms.len()
                ));
            }
            geoms.iter().enumerate().try_for_each(|(i, g)| {
                if matches!(g.shape, ShapeSpec::Compound { .. }) {
                    return Err(format!("geom {i}: a compound cannot hold a compound"));
                }
                check_pose(&g.pose).map_err(|e| format!("geom {i}: pose {e}"))?;
                check_shape(&g.shape).map_err(|e| format!("geom {i}: {e}"))
            })
        }
    }
}
