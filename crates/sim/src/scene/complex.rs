//! Complex shapes in scenes: static triangle meshes, heightfields and compound bodies,
//! described in RON and built once into impact-accel's shapes.
//!
//! A compound is stored in its principal frame: its children are moved so that their
//! combined centre of mass is the body origin and their inertia tensor is diagonal (the
//! solver holds principal moments). The body's pose is the description's pose times
//! that offset; [`World::to_scene`](crate::World::to_scene) writes the moved children
//! back, which a later load recognises as already principal and keeps bit for bit.

use super::{BodyError, ShapeDesc};
use glam::{DMat3, Quat, Vec3};
use impact_accel::contact::MeshShape;
use impact_accel::{Compound, Degenerate, HeightField, ObjObjects, TriMesh};
use impact_narrow::contact::Shape;
use impact_narrow::{Aabb, Pose, Ray, RayHit};
use serde::{Deserialize, Serialize};
use std::f32::consts::TAU;
use std::sync::Arc;

/// The most triangles a scene's mesh generator may make (4,194,304: about 2048 × 1024
/// terrain quads, some 400 MB with its hierarchy); larger terrains belong in a
/// [`HeightSource`], which builds no triangles.
pub const MAX_GENERATED_TRIANGLES: u64 = 1 << 22;

/// The most samples a heightfield's noise generator may make (16,777,216: 4096 × 4096,
/// 64 MB of heights).
pub const MAX_GENERATED_SAMPLES: u64 = 1 << 24;

/// Where a static mesh's triangles come from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum MeshSource {
    /// A Wavefront OBJ file, all its objects merged (zero-area triangles kept and
    /// skipped by contacts). [`Scene::load`](super::Scene::load) resolves a relative path
    /// against the scene file's folder.
    Obj {
        /// The file.
        path: String,
        /// Uniform scale applied to every vertex (> 0, default 1).
        #[serde(default = "unit", skip_serializing_if = "is_unit")]
        scale: f32,
    },
    /// Seeded value-noise terrain (`impact_accel::generate::terrain`) turned y up:
    /// `cells[0] × cells[1]` quads over `[0, size]` along x and z, heights along y.
    Terrain {
        /// Quads along x and z (each >= 1).
        cells: [u32; 2],
        /// Side length, metres.
        size: f32,
        /// Amplitude of the coarsest octave, metres (0: flat).
        height: f32,
        /// Seed of the noise.
        seed: u64,
    },
    /// A bowl: the spherical cap of `radius` below the height `depth` above its lowest
    /// point (at the local origin), open at the top, wound with its normals inwards.
    /// `segments` around, `rings` from the bottom up: `segments · (2 rings − 1)`
    /// triangles.
    Bowl {
        /// Radius of the sphere the cap is cut from, metres.
        radius: f32,
        /// Height of the rim above the bottom, metres (0 < depth <= radius).
        depth: f32,
        /// Triangle bands from the bottom to the rim (>= 1).
        rings: u32,
        /// Vertices around each ring (>= 3).
        segments: u32,
    },
}

/// Where a heightfield's heights come from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum HeightSource {
    /// Seeded value noise (`impact_accel::HeightField::generate`) of this amplitude.
    Noise {
        /// Samples along z (>= 2).
        rows: u32,
        /// Samples along x (>= 2).
        columns: u32,
        /// Amplitude of the coarsest octave, metres.
        amplitude: f32,
        /// Seed of the noise.
        seed: u64,
    },
    /// Heights listed row by row (`rows × columns` finite values).
    Heights {
        /// Samples along z (>= 2).
        rows: u32,
        /// Samples along x (>= 2).
        columns: u32,
        /// The heights, row-major.
        heights: Vec<f32>,
    },
}

/// One child of a compound (written `Child(...)` in RON).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Child", deny_unknown_fields)]
pub struct ChildDesc {
    /// A sphere, capsule, box or k-DOP.
    pub shape: ShapeDesc,
    /// Where the child's origin sits in the compound's frame.
    #[serde(default)]
    pub position: Vec3,
    /// The child's orientation in the compound's frame.
    #[serde(default = "identity")]
    pub rotation: Quat,
}

fn unit() -> f32 {
    1.0
}

fn is_unit(x: &f32) -> bool {
    *x == 1.0
}

fn identity() -> Quat {
    Quat::IDENTITY
}

/// A complex shape as the world holds it: built once, shared by every body with the
/// same description.
#[derive(Clone, Debug)]
pub(crate) enum Complex {
    /// A static triangle mesh with its hierarchy and edge adjacency.
    Mesh(Arc<MeshShape>),
    /// A static heightfield.
    HeightField(Arc<HeightField>),
    /// A compound in its principal frame.
    Compound(Arc<Compound>),
}

impl Complex {
    /// The shape's box in its body frame.
    pub(crate) fn local_aabb(&self) -> Aabb {
        match self {
            Complex::Mesh(m) => m.mesh().aabb(),
            Complex::HeightField(h) => h.aabb(),
            Complex::Compound(c) => c.aabb(),
        }
    }

    /// The accel collider of the shape.
    pub(crate) fn collider(&self) -> impact_accel::contact::Collider<'_> {
        use impact_accel::contact::Collider;
        match self {
            Complex::Mesh(m) => Collider::Mesh(m),
            Complex::HeightField(h) => Collider::HeightField(h),
            Complex::Compound(c) => Collider::Compound(c),
        }
    }

    /// Whether bodies of this shape may move (only compounds).
    pub(crate) fn movable(&self) -> bool {
        matches!(self, Complex::Compound(_))
    }

    /// The first hit of `ray` within `max_t` on the shape at `pose`: a mesh's or
    /// heightfield's surface from either side (the normal faces the ray), a compound's
    /// first child (solid, as primitives are).
    pub(crate) fn ray_cast(&self, pose: &Pose, ray: &Ray, max_t: f32) -> Option<RayHit> {
        let local = Ray::new(
            pose.inverse_transform_point(ray.origin),
            pose.rotation.inverse() * ray.dir,
        );
        let facing = |n: Vec3| {
            let n = if n.dot(local.dir) > 0.0 { -n } else { n };
            pose.rotation * n
        };
        match self {
            Complex::Mesh(m) => m.bvh().ray_first(&local, max_t).map(|h| RayHit {
                t: h.t,
                normal: facing(h.normal),
            }),
            Complex::HeightField(h) => heightfield_ray(h, &local, max_t).map(|(t, n)| RayHit {
                t,
                normal: facing(n),
            }),
            Complex::Compound(c) => {
                let mut best: Option<RayHit> = None;
                for (child, shape) in c.children() {
                    let limit = best.map_or(max_t, |b| b.t);
                    if let Some(hit) = shape.ray_cast(&pose.mul_pose(child), ray, limit) {
                        if best.is_none_or(|b| hit.t < b.t) {
                            best = Some(hit);
                        }
                    }
                }
                best
            }
        }
    }

    /// Whether `shape` at `shape_pose` overlaps this shape at `pose` (touching counts).
    pub(crate) fn overlaps(&self, pose: &Pose, shape: &Shape, shape_pose: &Pose) -> bool {
        use impact_accel::contact::{contacts, Collider, ContactOptions};
        let mut out = Vec::new();
        let options = ContactOptions {
            margin: 0.0,
            internal_edges: false,
        };
        contacts(
            Collider::Shape(shape),
            shape_pose,
            self.collider(),
            pose,
            &options,
            &mut out,
        );
        out.iter()
            .any(|c| c.manifold.points.iter().any(|p| p.distance <= 0.0))
    }
}

/// The first hit of a ray (in the heightfield's frame) on its triangles within
/// `max_t`, with the triangle's upward normal: the cells under the ray are visited in
/// slices about a cell long, each slice's cells tested whole.
fn heightfield_ray(field: &HeightField, ray: &Ray, max_t: f32) -> Option<(f32, Vec3)> {
    use impact_accel::triangle::{intersect, PreparedRay};
    use impact_narrow::RayCast;
    let bounds = field.aabb();
    let enter = bounds.ray_cast(ray, max_t)?.t;
    // Where the ray leaves the box: its far slab on each axis.
    let inv = ray.dir.recip();
    let far = (bounds.min - ray.origin) * inv;
    let far2 = (bounds.max - ray.origin) * inv;
    let leave = far
        .max(far2)
        .to_array()
        .into_iter()
        .filter(|t| !t.is_nan())
        .fold(max_t, f32::min)
        .max(enter);
    let flat = Vec3::new(ray.dir.x, 0.0, ray.dir.z).length();
    let step = if flat > 0.0 {
        field.cell_size() / flat
    } else {
        f32::INFINITY
    };
    let prepared = PreparedRay::new(ray);
    let w = field.columns() - 1;
    let mut t0 = enter;
    while t0 <= leave {
        let t1 = (t0 + step).min(leave);
        let (p0, p1) = (ray.at(t0), ray.at(t1));
        // Padded so that a ray along a cell line, or through a sample, also tests the
        // cells on the far side, whose triangles the watertight test may give the hit.
        let pad = Vec3::splat(1e-3 * field.cell_size());
        let (lo, hi) = (p0.min(p1) - pad, p0.max(p1) + pad);
        let mut best: Option<(f32, Vec3)> = None;
        if let Some((columns, rows)) = field.cell_ranges(lo.x, hi.x, lo.z, hi.z) {
            for r in rows {
                for c in columns.clone() {
                    for half in 0..2 {
                        let id = (2 * (r * w + c) + half) as u32;
                        let Some([a, b, cc]) = field.triangle(id) else {
                            continue;
                        };
                        let limit = best.map_or(max_t, |b| b.0);
                        if let Some(hit) = intersect(&prepared, a, b, cc, limit) {
                            if best.is_none_or(|b| hit.t < b.0) {
                                best = Some((hit.t, (b - a).cross(cc - a).normalize_or_zero()));
                            }
                        }
                    }
                }
            }
        }
        // A hit in this slice's cells is the first: earlier slices had none, and a
        // hit further on in these cells still comes before any later slice's.
        if best.is_some() || t1 >= leave {
            return best;
        }
        t0 = t1;
    }
    None
}

/// A complex shape built from its description, with what the body takes from it.
#[derive(Clone, Debug)]
pub(crate) struct BuiltComplex {
    pub complex: Complex,
    /// The description the world keeps (a compound's children in its principal frame).
    pub stored: ShapeDesc,
    /// From the described frame to the body frame (identity but for compounds).
    pub offset: Pose,
}

/// A compound's principal frame: its children moved there, the offset from the
/// described frame, and its mass properties at density 1.
#[derive(Clone, Debug)]
pub(crate) struct Principal {
    pub children: Vec<ChildDesc>,
    pub compound: Compound,
    pub offset: Pose,
    /// Mass at density 1 (its volume, overlaps counted once per child), kg.
    pub unit_mass: f32,
    /// Principal moments at density 1, kg·m².
    pub unit_inertia: Vec3,
}

/// How far from principal a compound may be and still count as principal: the centre
/// of mass within this fraction of its size of the origin, products of inertia within
/// this fraction of the moments.
const PRINCIPAL_TOLERANCE: f64 = 1e-5;

fn child_error(child: usize, error: BodyError) -> BodyError {
    BodyError::CompoundChild {
        child,
        error: Box::new(error),
    }
}

fn compound_of(children: &[ChildDesc]) -> Result<Compound, BodyError> {
    let mut parts = Vec::with_capacity(children.len());
    for (i, child) in children.iter().enumerate() {
        let shape = match child.shape {
            ShapeDesc::Sphere { .. }
            | ShapeDesc::Capsule { .. }
            | ShapeDesc::Box { .. }
            | ShapeDesc::Kdop { .. } => child.shape.to_shape().map_err(|e| child_error(i, e))?,
            _ => {
                return Err(BodyError::CompoundChildKind {
                    child: i,
                    kind: child.shape.kind_name(),
                })
            }
        };
        super::mass::finite(child.position, "compound child position")
            .map_err(|e| child_error(i, e))?;
        let pose = Pose::new(child.position, child.rotation).map_err(|source| {
            child_error(
                i,
                BodyError::Rotation {
                    value: child.rotation,
                    source,
                },
            )
        })?;
        parts.push((pose, shape));
    }
    Compound::new(parts).map_err(BodyError::Compound)
}

/// The children's principal frame (see the [module](self)).
pub(crate) fn principal(children: &[ChildDesc]) -> Result<Principal, BodyError> {
    let given = compound_of(children)?;
    let mp = given.mass_properties(1.0).map_err(BodyError::Compound)?;
    let b = given.aabb();
    let size = (b.max - b.min).length().max(f32::MIN_POSITIVE) as f64;
    let t = mp.inertia.as_dmat3();
    let moments = t.x_axis.x.abs() + t.y_axis.y.abs() + t.z_axis.z.abs();
    let products = t.y_axis.x.abs() + t.z_axis.x.abs() + t.z_axis.y.abs();
    let (children, compound, offset) = if (mp.center_of_mass.length() as f64)
        <= PRINCIPAL_TOLERANCE * size
        && products <= PRINCIPAL_TOLERANCE * moments
    {
        (children.to_vec(), given, Pose::IDENTITY)
    } else {
        let axes = symmetric_eigenvectors(t);
        let rotation = Quat::from_mat3(&axes.as_mat3()).normalize();
        let offset = Pose {
            translation: mp.center_of_mass,
            rotation,
        };
        let inverse = offset.inverse();
        let moved: Vec<ChildDesc> = children
            .iter()
            .map(|c| {
                let p = inverse.mul_pose(&Pose {
                    translation: c.position,
                    rotation: c.rotation,
                });
                ChildDesc {
                    shape: c.shape.clone(),
                    position: p.translation,
                    rotation: p.rotation.normalize(),
                }
            })
            .collect();
        let compound = compound_of(&moved)?;
        (moved, compound, offset)
    };
    let mp = compound.mass_properties(1.0).map_err(BodyError::Compound)?;
    let i = mp.inertia;
    Ok(Principal {
        children,
        compound,
        offset,
        unit_mass: mp.mass,
        unit_inertia: Vec3::new(i.x_axis.x, i.y_axis.y, i.z_axis.z),
    })
}

/// The eigenvectors of a symmetric matrix as the columns of a rotation (cyclic Jacobi
/// rotations, which converge for every symmetric matrix; the result is right-handed).
fn symmetric_eigenvectors(m: DMat3) -> DMat3 {
    let at = |m: &DMat3, row: usize, col: usize| m.col(col)[row];
    let mut a = m;
    let mut v = DMat3::IDENTITY;
    for _sweep in 0..32 {
        let off = at(&a, 0, 1).abs() + at(&a, 0, 2).abs() + at(&a, 1, 2).abs();
        if off <= 1e-15 * (at(&a, 0, 0).abs() + at(&a, 1, 1).abs() + at(&a, 2, 2).abs()) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            let apq = at(&a, p, q);
            if apq == 0.0 {
                continue;
            }
            let theta = (at(&a, q, q) - at(&a, p, p)) / (2.0 * apq);
            // The smaller root, so the rotation is at most 45°; +0 counts as positive.
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // The rotation in the (p, q) plane that zeroes a[p][q]: a ← Jᵀ a J, v ← v J.
            let mut j = DMat3::IDENTITY;
            j.col_mut(p)[p] = c;
            j.col_mut(q)[q] = c;
            j.col_mut(q)[p] = s;
            j.col_mut(p)[q] = -s;
            a = j.transpose() * a * j;
            v *= j;
        }
    }
    if v.determinant() < 0.0 {
        v.z_axis = -v.z_axis;
    }
    v
}

/// The mesh a source describes, in its local frame.
pub(crate) fn mesh_of(source: &MeshSource) -> Result<TriMesh, BodyError> {
    let mesh = |e| BodyError::MeshSource { error: e };
    match source {
        MeshSource::Obj { path, scale } => {
            if !(scale.is_finite() && *scale > 0.0) {
                return Err(BodyError::NotPositive {
                    field: "TriMesh Obj scale",
                    value: *scale,
                });
            }
            let m =
                impact_accel::load_obj(path, ObjObjects::Merged, Degenerate::Keep).map_err(mesh)?;
            if *scale == 1.0 {
                Ok(m)
            } else {
                m.transformed(*scale, &Pose::IDENTITY).map_err(mesh)
            }
        }
        MeshSource::Terrain {
            cells,
            size,
            height,
            seed,
        } => {
            // Checked before anything is allocated: a count is user data.
            if u64::from(cells[0]) * u64::from(cells[1]) * 2 > MAX_GENERATED_TRIANGLES {
                return Err(mesh(impact_accel::MeshError::InvalidParameter(
                    "terrain of more than MAX_GENERATED_TRIANGLES triangles",
                )));
            }
            let m = impact_accel::generate::terrain(cells[0], cells[1], *size, *height, *seed)
                .map_err(mesh)?;
            // z up to y up: (x, y, z) → (x, z, −y), a rotation (the winding stays up).
            let turn = Pose {
                translation: Vec3::ZERO,
                rotation: Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2),
            };
            m.transformed(1.0, &turn).map_err(mesh)
        }
        MeshSource::Bowl {
            radius,
            depth,
            rings,
            segments,
        } => bowl(*radius, *depth, *rings, *segments).map_err(mesh),
    }
}

fn bowl(
    radius: f32,
    depth: f32,
    rings: u32,
    segments: u32,
) -> Result<TriMesh, impact_accel::MeshError> {
    let invalid = impact_accel::MeshError::InvalidParameter(
        "bowl needs radius > 0, 0 < depth <= radius, rings >= 1, segments >= 3 and at most MAX_GENERATED_TRIANGLES triangles",
    );
    if !(radius.is_finite() && radius > 0.0 && depth > 0.0 && depth <= radius)
        || rings == 0
        || segments < 3
        || (rings as u64) * (segments as u64) * 2 > MAX_GENERATED_TRIANGLES
    {
        return Err(invalid);
    }
    let rim = (1.0 - depth / radius).clamp(-1.0, 1.0).acos();
    let mut vertices = vec![Vec3::ZERO];
    for j in 1..=rings {
        let theta = rim * j as f32 / rings as f32;
        let (s, c) = theta.sin_cos();
        for i in 0..segments {
            let (sp, cp) = (TAU * i as f32 / segments as f32).sin_cos();
            vertices.push(Vec3::new(
                radius * s * cp,
                radius * (1.0 - c),
                radius * s * sp,
            ));
        }
    }
    let at = |j: u32, i: u32| 1 + (j - 1) * segments + i % segments;
    let mut triangles = Vec::with_capacity((segments * (2 * rings - 1)) as usize);
    for i in 0..segments {
        triangles.push([0, at(1, i), at(1, i + 1)]);
    }
    for j in 1..rings {
        for i in 0..segments {
            triangles.push([at(j, i), at(j + 1, i), at(j + 1, i + 1)]);
            triangles.push([at(j, i), at(j + 1, i + 1), at(j, i + 1)]);
        }
    }
    // Wind every triangle to face the sphere's centre, the inside of the bowl.
    let centre = Vec3::new(0.0, radius, 0.0);
    for t in &mut triangles {
        let [a, b, c] = t.map(|k| vertices[k as usize]);
        if (b - a).cross(c - a).dot(centre - (a + b + c) / 3.0) < 0.0 {
            t.swap(1, 2);
        }
    }
    TriMesh::new(vertices, triangles, Degenerate::Reject)
}

/// The heightfield a source describes.
pub(crate) fn heightfield_of(
    source: &HeightSource,
    cell_size: f32,
) -> Result<HeightField, BodyError> {
    let field = |error| BodyError::HeightField { error };
    match source {
        HeightSource::Noise {
            rows,
            columns,
            amplitude,
            seed,
        } => {
            if !amplitude.is_finite() {
                return Err(BodyError::NotPositive {
                    field: "HeightField Noise amplitude",
                    value: *amplitude,
                });
            }
            if u64::from(*rows) * u64::from(*columns) > MAX_GENERATED_SAMPLES {
                return Err(field(impact_accel::HeightFieldError::TooLarge {
                    rows: *rows as usize,
                    columns: *columns as usize,
                }));
            }
            HeightField::generate(
                *rows as usize,
                *columns as usize,
                cell_size,
                *amplitude,
                *seed,
            )
            .map_err(field)
        }
        HeightSource::Heights {
            rows,
            columns,
            heights,
        } => HeightField::new(
            *rows as usize,
            *columns as usize,
            cell_size,
            heights.clone(),
        )
        .map_err(field),
    }
}

/// Builds the complex shape of `desc` (`None` for a primitive).
pub(crate) fn build(desc: &ShapeDesc) -> Result<Option<BuiltComplex>, BodyError> {
    Ok(Some(match desc {
        ShapeDesc::TriMesh { mesh } => {
            let m =
                MeshShape::new(mesh_of(mesh)?).map_err(|error| BodyError::MeshSource { error })?;
            BuiltComplex {
                complex: Complex::Mesh(Arc::new(m)),
                stored: desc.clone(),
                offset: Pose::IDENTITY,
            }
        }
        ShapeDesc::HeightField { cell_size, heights } => BuiltComplex {
            complex: Complex::HeightField(Arc::new(heightfield_of(heights, *cell_size)?)),
            stored: desc.clone(),
            offset: Pose::IDENTITY,
        },
        ShapeDesc::Compound { children } => {
            let p = principal(children)?;
            BuiltComplex {
                complex: Complex::Compound(Arc::new(p.compound)),
                stored: ShapeDesc::Compound {
                    children: p.children,
                },
                offset: p.offset,
            }
        }
        _ => return Ok(None),
    }))
}

/// The half extents of the box about the origin that holds `b`.
pub(crate) fn half_extents_about_origin(b: &Aabb) -> Vec3 {
    b.min.abs().max(b.max.abs())
}

/// The stand-in primitive of a complex body (what [`Body::shape`](crate::Body::shape)
/// returns for it): the box about its origin that holds it.
pub(crate) fn stand_in(complex: &Complex) -> Shape {
    Shape::Box {
        half_extents: half_extents_about_origin(&complex.local_aabb())
            .max(Vec3::splat(f32::MIN_POSITIVE)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boxed(h: Vec3, position: Vec3) -> ChildDesc {
        ChildDesc {
            shape: ShapeDesc::Box { half_extents: h },
            position,
            rotation: Quat::IDENTITY,
        }
    }

    #[test]
    fn l_shape_goes_to_its_principal_frame_and_stays_there() {
        let l = [
            boxed(Vec3::new(1.0, 0.1, 0.2), Vec3::new(0.0, 0.0, 0.0)),
            boxed(Vec3::new(0.1, 0.6, 0.2), Vec3::new(-0.9, 0.7, 0.0)),
        ];
        let p = principal(&l).unwrap();
        assert_ne!(p.offset, Pose::IDENTITY);
        let mp = p.compound.mass_properties(1.0).unwrap();
        let t = mp.inertia.as_dmat3();
        let moments = t.x_axis.x + t.y_axis.y + t.z_axis.z;
        let products = t.y_axis.x.abs() + t.z_axis.x.abs() + t.z_axis.y.abs();
        assert!(products < 1e-5 * moments, "{t:?}");
        assert!(mp.center_of_mass.length() < 1e-5);
        // A second pass finds it principal and keeps every child as it is.
        let again = principal(&p.children).unwrap();
        assert_eq!(again.offset, Pose::IDENTITY);
        assert_eq!(again.children, p.children);
        assert_eq!(again.unit_inertia, p.unit_inertia);
        // The total mass is the children's volumes.
        assert!((p.unit_mass - (0.16 + 0.096)).abs() < 1e-6);
    }

    #[test]
    fn heightfield_ray_hits_the_surface() {
        let hf = HeightField::generate(65, 65, 0.25, 1.0, 3).unwrap();
        let ray = Ray::new(Vec3::new(1.3, 10.0, 4.7), Vec3::NEG_Y);
        let want = hf.height_at(1.3, 4.7).unwrap();
        let (t, n) = heightfield_ray(&hf, &ray, 100.0).unwrap();
        assert!((10.0 - t - want).abs() < 1e-4, "{t} {want}");
        assert!(n.y > 0.0);
    }

    #[test]
    fn bowl_faces_inwards() {
        let m = bowl(10.0, 4.0, 20, 32).unwrap();
        assert_eq!(m.triangles().len(), 32 * 39);
        for i in 0..m.triangles().len() {
            let [a, b, c] = m.corners(i);
            let n = (b - a).cross(c - a);
            assert!(n.dot(Vec3::new(0.0, 10.0, 0.0) - a) > 0.0);
        }
    }
}
