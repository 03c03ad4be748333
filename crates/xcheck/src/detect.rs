//! Our collision detection on every frame of a scene.

use crate::result::{
    PartPair, ResultFrame, TouchingPair, XcheckResult, GROUND, HFIELD, RESULT_FORMAT,
};
use crate::scene::{HFieldSpec, ShapeSpec, XcheckScene};
use crate::XcheckError;
use glam::{DVec3, Quat, Vec3};
use impact_accel::contact::{contacts, Collider, ContactOptions};
use impact_accel::{Compound, HeightField};
use impact_narrow::contact::Shape;
use impact_narrow::polytope::ConvexPolytope;
use impact_narrow::{fit, Capsule, Kdop, Pose, ShapeError, Sphere};
use std::collections::BTreeMap;
use std::sync::Arc;

/// The most distinct face planes [`ConvexPolytope::from_planes`] uses.
const MAX_CONVEX_PLANES: usize = 128;

/// A body as our collider: one primitive, or a compound of several.
#[derive(Clone, Debug)]
enum BodyCollider {
    Shape(Shape),
    Compound(Compound),
}

impl BodyCollider {
    fn collider(&self) -> Collider<'_> {
        match self {
            BodyCollider::Shape(s) => Collider::Shape(s),
            BodyCollider::Compound(c) => Collider::Compound(c),
        }
    }
}

/// A scene's shapes converted once, ready to run frames of poses through.
#[derive(Clone, Debug)]
pub struct DetectScene {
    ground: Option<Shape>,
    hfield: Option<(HeightField, Pose)>,
    bodies: Vec<BodyCollider>,
    /// Radius of a ball about the body origin holding the body, slightly inflated so
    /// that the bounding-ball cull never drops a pair the contact query would report.
    reach: Vec<f32>,
}

impl DetectScene {
    /// Converts the ground, the heightfield and every body (see [`to_shape`]; a
    /// compound's geoms become the children of one [`Compound`]).
    pub fn new(scene: &XcheckScene) -> Result<DetectScene, XcheckError> {
        let ground = scene
            .ground
            .as_ref()
            .map(|g| {
                let n = DVec3::from_array(g.normal);
                let len = n.length();
                Shape::plane((n / len).as_vec3(), (g.offset / len) as f32).map_err(|e| {
                    XcheckError::Shape {
                        body: None,
                        reason: e.to_string(),
                    }
                })
            })
            .transpose()?;
        let hfield = scene.hfield.as_ref().map(to_hfield).transpose()?;
        let bodies = scene
            .bodies
            .iter()
            .enumerate()
            .map(|(i, b)| {
                to_body(&b.shape).map_err(|reason| XcheckError::Shape {
                    body: Some(i),
                    reason,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let reach = scene
            .bodies
            .iter()
            .map(|b| {
                let r = b.shape.bounding_radius() as f32;
                r * (1.0 + 1e-5) + 1e-6
            })
            .collect();
        Ok(DetectScene {
            ground,
            hfield,
            bodies,
            reach,
        })
    }

    /// The touching pairs for one frame of poses (one per body, in body order), each
    /// pair tested at margin 0 (the raw manifolds; a compound pair's are those of every
    /// pair of children, a heightfield pair's those of every touching triangle, summed
    /// into one count and one deepest distance). Pairs whose bounding balls are apart are
    /// skipped without a query.
    pub fn frame(&self, poses: &[Pose]) -> ResultFrame {
        let mut pairs = Vec::new();
        let mut parts = Vec::new();
        let mut manifolds = Vec::new();
        let options = ContactOptions::default();
        let mut push = |a: i64, b: i64, ca: Collider, pa: &Pose, cb: Collider, pb: &Pose| {
            manifolds.clear();
            contacts(ca, pa, cb, pb, &options, &mut manifolds);
            // Geom pairs: a compound's part is its child; a triangle is not a geom.
            let geom = |c: &Collider, part: u32| match c {
                Collider::Compound(_) => part,
                _ => 0,
            };
            let by_geoms =
                matches!(ca, Collider::Compound(_)) || matches!(cb, Collider::Compound(_));
            let mut per_geom: BTreeMap<(u32, u32), (u64, f32)> = BTreeMap::new();
            for m in &manifolds {
                if let Some(d) = m.manifold.deepest() {
                    let key = (geom(&ca, m.part_a), geom(&cb, m.part_b));
                    let e = per_geom.entry(key).or_insert((0, d));
                    e.0 += m.manifold.points.len() as u64;
                    e.1 = e.1.min(d);
                }
            }
            let count = per_geom.values().map(|v| v.0).sum();
            let deepest = per_geom.values().map(|v| v.1).min_by(f32::total_cmp);
            if let Some(min_dist) = deepest {
                pairs.push(TouchingPair {
                    a,
                    b,
                    contacts: count,
                    min_dist: min_dist as f64,
                });
                if by_geoms {
                    parts.extend(per_geom.iter().map(|(&(i, j), &(contacts, d))| PartPair {
                        a,
                        i,
                        b,
                        j,
                        contacts,
                        min_dist: d as f64,
                    }));
                }
            }
        };
        let n = self.bodies.len().min(poses.len());
        if let Some((field, field_pose)) = &self.hfield {
            for (i, pose) in poses.iter().enumerate().take(n) {
                push(
                    HFIELD,
                    i as i64,
                    Collider::HeightField(field),
                    field_pose,
                    self.bodies[i].collider(),
                    pose,
                );
            }
        }
        if let Some(ground @ Shape::Plane { normal, offset }) = &self.ground {
            for (i, pose) in poses.iter().enumerate().take(n) {
                let height = normal.dot(pose.translation) - offset;
                if height <= self.reach[i] {
                    push(
                        GROUND,
                        i as i64,
                        Collider::Shape(ground),
                        &Pose::IDENTITY,
                        self.bodies[i].collider(),
                        pose,
                    );
                }
            }
        }
        for i in 0..n {
            for j in i + 1..n {
                let reach = self.reach[i] + self.reach[j];
                if poses[i].translation.distance_squared(poses[j].translation) <= reach * reach {
                    push(
                        i as i64,
                        j as i64,
                        self.bodies[i].collider(),
                        &poses[i],
                        self.bodies[j].collider(),
                        &poses[j],
                    );
                }
            }
        }
        // Heightfield pairs, then ground pairs, then body pairs in (i, j) order, each
        // pair's parts by geom: sorted.
        ResultFrame {
            ncon: pairs.iter().map(|p| p.contacts).sum(),
            pairs,
            near: Vec::new(),
            parts,
            near_parts: Vec::new(),
        }
    }
}

/// The scene's heightfield as ours, and its pose.
fn to_hfield(h: &HFieldSpec) -> Result<(HeightField, Pose), XcheckError> {
    let heights = h.heights.iter().map(|&x| x as f32).collect();
    let field = HeightField::new(h.rows, h.columns, h.cell as f32, heights)
        .map_err(|e| XcheckError::HField(e.to_string()))?;
    let pose = to_pose(&h.pose).map_err(|e| XcheckError::HField(format!("pose: {e}")))?;
    Ok((field, pose))
}

/// A body's shape as our collider: a compound's geoms, each converted by [`to_shape`],
/// become the children of one [`Compound`].
fn to_body(spec: &ShapeSpec) -> Result<BodyCollider, String> {
    let ShapeSpec::Compound { geoms } = spec else {
        return to_shape(spec)
            .map(BodyCollider::Shape)
            .map_err(|e| e.to_string());
    };
    let children = geoms
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let pose = to_pose(&g.pose).map_err(|e| format!("geom {i}: pose: {e}"))?;
            let shape = to_shape(&g.shape).map_err(|e| format!("geom {i}: {e}"))?;
            Ok((pose, shape))
        })
        .collect::<Result<Vec<_>, String>>()?;
    Compound::new(children)
        .map(BodyCollider::Compound)
        .map_err(|e| e.to_string())
}

/// Runs our collision detection on every frame of the scene: every body pair, every
/// body against the ground and against the heightfield.
///
/// Errors: a shape or pose our types reject (the scene's own [`validate`] passes only
/// values they accept, except convex vertex sets that are flat or have too many faces).
///
/// [`validate`]: XcheckScene::validate
pub fn detect(scene: &XcheckScene) -> Result<XcheckResult, XcheckError> {
    scene.validate()?;
    let shapes = DetectScene::new(scene)?;
    let mut frames = Vec::with_capacity(scene.frames.len());
    let mut poses = Vec::with_capacity(scene.bodies.len());
    for (f, frame) in scene.frames.iter().enumerate() {
        poses.clear();
        for (b, p) in frame.iter().enumerate() {
            poses.push(to_pose(p).map_err(|e| XcheckError::Pose {
                frame: f,
                body: b,
                reason: e.to_string(),
            })?);
        }
        frames.push(shapes.frame(&poses));
    }
    Ok(XcheckResult {
        format: RESULT_FORMAT.to_string(),
        engine: Some(ENGINE.to_string()),
        near_cutoff: None,
        frames,
    })
}

/// The `engine` tag of [`detect`]'s results.
pub const ENGINE: &str = "impact";

/// A file pose `[x, y, z, qw, qx, qy, qz]` (w first) as our [`Pose`].
///
/// ```
/// use impact_xcheck::to_pose;
/// let p = to_pose(&[1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0]).unwrap(); // half turn about z
/// assert_eq!(p.rotation.z, 1.0);
/// assert!((p.transform_point(glam::Vec3::X) - glam::Vec3::new(0.0, 2.0, 3.0)).length() < 1e-6);
/// ```
///
/// Errors: [`ShapeError::NonFinite`] for a coordinate that is not finite (in f32),
/// [`ShapeError::BadRotation`] for a quaternion that is not (nearly) unit.
pub fn to_pose(p: &[f64; 7]) -> Result<Pose, ShapeError> {
    let translation = DVec3::new(p[0], p[1], p[2]).as_vec3();
    let rotation = Quat::from_xyzw(p[4] as f32, p[5] as f32, p[6] as f32, p[3] as f32);
    Pose::new(translation, rotation)
}

/// Why a file shape cannot become a contact [`Shape`].
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ShapeSpecError {
    /// A radius, extent or vertex our volume types reject (negative, not finite).
    #[error(transparent)]
    Invalid(#[from] ShapeError),
    /// The convex vertices lie on one plane: no solid.
    #[error("the convex vertices lie on one plane")]
    FlatConvex,
    /// The convex hull has more distinct face planes than the polytope supports.
    #[error("the convex hull has {faces} distinct faces, at most {max} are supported")]
    TooManyFaces {
        /// Distinct face planes of the hull.
        faces: usize,
        /// The most supported.
        max: usize,
    },
    /// A compound is a body of several primitives, not one primitive.
    #[error("a compound is not a primitive shape")]
    Compound,
    /// The face planes, rounded to f32, bound no volume.
    #[error("the convex hull has no volume (got {volume})")]
    NoVolume {
        /// The volume the planes bound (zero, negative or NaN).
        volume: f32,
    },
}

/// A file primitive as our contact [`Shape`]: a convex vertex set becomes the
/// [`ConvexPolytope`] bounded by the face planes of its convex hull. A compound is not a
/// primitive ([`ShapeSpecError::Compound`]).
///
/// ```
/// use impact_xcheck::{to_shape, ShapeSpec};
/// use impact_narrow::contact::Shape;
/// let corners: Vec<[f64; 3]> = (0..8)
///     .map(|i| [(i & 1) as f64 - 0.5, (i >> 1 & 1) as f64 - 0.5, (i >> 2) as f64 - 0.5])
///     .collect();
/// let Shape::Convex(cube) = to_shape(&ShapeSpec::Convex { vertices: corners }).unwrap() else {
///     panic!("a convex spec gives a convex shape")
/// };
/// assert_eq!((cube.vertices().len(), cube.faces().count()), (8, 6));
/// assert!((cube.volume() - 1.0).abs() < 1e-6);
/// ```
pub fn to_shape(spec: &ShapeSpec) -> Result<Shape, ShapeSpecError> {
    let v = |p: &[f64; 3]| DVec3::from_array(*p).as_vec3();
    let shape = match spec {
        ShapeSpec::Sphere { radius } => Sphere::new(Vec3::ZERO, *radius as f32).map(Shape::Sphere),
        ShapeSpec::Box { half_extents } => Shape::cuboid(v(half_extents)),
        ShapeSpec::Capsule { radius, a, b } => {
            Capsule::new(v(a), v(b), *radius as f32).map(Shape::Capsule)
        }
        ShapeSpec::Convex { vertices } => {
            return convex_from_vertices(&vertices.iter().map(v).collect::<Vec<_>>())
                .map(|p| Shape::Convex(Arc::new(p)))
        }
        ShapeSpec::Compound { .. } => return Err(ShapeSpecError::Compound),
    };
    Ok(shape?)
}

/// The polytope of the convex hull of `points`.
///
/// A k-DOP exported as its vertices (any K up to 26) is the 26-DOP of those vertices:
/// rebuilt that way, its vertices are the exported ones up to f32 rounding. Other vertex
/// sets are rebuilt from their hull's face planes (coplanar triangles merged); there,
/// planes rounded to f32 can split a vertex where more than three faces meet into a
/// cluster of close vertices, which would add contact points, hence the k-DOP route first.
fn convex_from_vertices(points: &[Vec3]) -> Result<ConvexPolytope, ShapeSpecError> {
    let hull = fit::convex_hull(points)?;
    if hull.is_flat() {
        return Err(ShapeSpecError::FlatConvex);
    }
    let hv: Vec<DVec3> = hull.vertices().iter().map(|p| p.as_dvec3()).collect();
    let scale = hv.iter().map(|p| p.abs().max_element()).fold(0.0, f64::max);
    if let Some(kdop) = Kdop::<26>::from_points(hull.vertices().iter().copied()) {
        let polytope = kdop.polytope();
        let close = 1e-6 * scale + 1e-9;
        let matches = polytope.vertices().len() == hv.len()
            && hv.iter().all(|h| {
                polytope
                    .vertices()
                    .iter()
                    .any(|v| v.as_dvec3().distance(*h) <= close)
            });
        if matches {
            return Ok(polytope);
        }
    }
    // Triangles of one hull face have normals equal up to the rounding of f32 input.
    let same = |(n, d): (DVec3, f64), (m, e): (DVec3, f64)| {
        n.dot(m) > 1.0 - 1e-9 && (d - e).abs() <= 1e-7 * scale
    };
    let mut planes: Vec<(DVec3, f64)> = Vec::new();
    for t in hull.faces() {
        let [a, b, c] = t.map(|i| hv[i as usize]);
        let n = (b - a).cross(c - a).normalize_or_zero();
        if n == DVec3::ZERO {
            continue;
        }
        let plane = (n, n.dot(a));
        if !planes.iter().any(|q| same(*q, plane)) {
            planes.push(plane);
        }
    }
    if planes.len() > MAX_CONVEX_PLANES {
        return Err(ShapeSpecError::TooManyFaces {
            faces: planes.len(),
            max: MAX_CONVEX_PLANES,
        });
    }
    let planes: Vec<(Vec3, f32)> = planes
        .iter()
        .map(|(n, d)| (n.as_vec3(), *d as f32))
        .collect();
    let polytope = ConvexPolytope::from_planes(&planes);
    let volume = polytope.volume();
    if volume.is_nan() || volume <= 0.0 {
        return Err(ShapeSpecError::NoVolume { volume });
    }
    Ok(polytope)
}
