//! The compound: one rigid body made of 2–N primitive children (sphere, capsule, box,
//! convex) at local poses, with a small box hierarchy over the children and mass
//! properties combined exactly.
//!
//! Mass properties take each child as its own uniform solid of the given density:
//! children that overlap count their common volume once per child, as parry3d, Jolt and
//! Bullet do (a union's exact mass would need the union's volume; the compound is the
//! designer's statement of where the mass is).

use crate::contact::shape_aabb;
use glam::{DMat3, DVec3, Mat3, Vec3};
use impact_narrow::contact::Shape;
use impact_narrow::{Aabb, Pose};
use std::f64::consts::PI;
use thiserror::Error;

/// Why a compound could not be built, or its mass properties computed.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum CompoundError {
    /// Fewer than 2 children.
    #[error("a compound needs at least 2 children, got {0}")]
    TooFewChildren(usize),
    /// A plane cannot be part of a body.
    #[error("child {0} is a plane, which has no bounds")]
    Unbounded(usize),
    /// A child's pose has a non-finite translation or a rotation far from unit length.
    #[error("child {0} has an invalid pose")]
    BadPose(usize),
    /// A child encloses nothing (an empty convex polytope).
    #[error("child {0} is empty")]
    EmptyChild(usize),
    /// The density is not positive and finite.
    #[error("the density must be positive and finite, got {0}")]
    BadDensity(f32),
}

/// Mass, centre of mass and inertia tensor about the centre of mass, in the body frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    /// kg.
    pub mass: f32,
    /// Centre of mass in the body frame.
    pub center_of_mass: Vec3,
    /// Inertia tensor about the centre of mass, body axes, kg·m².
    pub inertia: Mat3,
}

/// A node of the children's hierarchy: its box and either two node indices or a child.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Node {
    aabb: Aabb,
    /// `Ok(child)` for a leaf, `Err([left, right])` for an inner node.
    link: Result<u32, [u32; 2]>,
}

/// A rigid body of primitive children; see the [module](self).
///
/// ```
/// use impact_accel::Compound;
/// use impact_narrow::contact::Shape;
/// use impact_narrow::{Pose, Sphere};
/// use glam::Vec3;
/// let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.5).unwrap());
/// let dumbbell = Compound::new(vec![
///     (Pose::from_translation(Vec3::new(-1.0, 0.0, 0.0)), ball.clone()),
///     (Pose::from_translation(Vec3::new(1.0, 0.0, 0.0)), ball),
/// ]).unwrap();
/// let mp = dumbbell.mass_properties(1000.0).unwrap();
/// assert!(mp.center_of_mass.length() < 1e-6);
/// assert!(mp.inertia.y_axis.y > mp.inertia.x_axis.x); // spinning end over end is harder
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Compound {
    children: Vec<(Pose, Shape)>,
    boxes: Vec<Aabb>,
    nodes: Vec<Node>,
}

impl Compound {
    /// A compound of `children` (each a pose in the body frame and a primitive other
    /// than a plane); at least 2.
    pub fn new(children: Vec<(Pose, Shape)>) -> Result<Compound, CompoundError> {
        if children.len() < 2 {
            return Err(CompoundError::TooFewChildren(children.len()));
        }
        let mut boxes = Vec::with_capacity(children.len());
        for (i, (pose, shape)) in children.iter().enumerate() {
            if Pose::new(pose.translation, pose.rotation).is_err() {
                return Err(CompoundError::BadPose(i));
            }
            if matches!(shape, Shape::Plane { .. }) {
                return Err(CompoundError::Unbounded(i));
            }
            boxes.push(shape_aabb(shape, pose).ok_or(CompoundError::EmptyChild(i))?);
        }
        let mut nodes = Vec::with_capacity(2 * children.len());
        let mut order: Vec<u32> = (0..children.len() as u32).collect();
        build(&boxes, &mut order, &mut nodes);
        Ok(Compound {
            children,
            boxes,
            nodes,
        })
    }

    /// The children, as given.
    pub fn children(&self) -> &[(Pose, Shape)] {
        &self.children
    }

    /// The box of child `i` in the body frame.
    pub fn child_aabb(&self, i: usize) -> Aabb {
        self.boxes[i]
    }

    /// The body-frame box of the whole compound: the union of the children's.
    pub fn aabb(&self) -> Aabb {
        self.nodes[0].aabb
    }

    /// The children whose boxes meet `query` (body frame, closed), ascending, into
    /// `out` (cleared).
    pub fn children_overlapping(&self, query: &Aabb, out: &mut Vec<u32>) {
        out.clear();
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            if node.aabb.min.cmpgt(query.max).any() || node.aabb.max.cmplt(query.min).any() {
                continue;
            }
            match node.link {
                Ok(child) => out.push(child),
                Err([l, r]) => stack.extend([l, r]),
            }
        }
        out.sort_unstable();
    }

    /// Mass properties at uniform `density` (kg/m³), children combined by the
    /// parallel-axis theorem.
    pub fn mass_properties(&self, density: f32) -> Result<MassProperties, CompoundError> {
        if !(density > 0.0 && density.is_finite()) {
            return Err(CompoundError::BadDensity(density));
        }
        let rho = density as f64;
        let mut parts = Vec::with_capacity(self.children.len());
        for (i, (pose, shape)) in self.children.iter().enumerate() {
            let (m, c, inertia) = shape_mass(shape, rho).ok_or(CompoundError::EmptyChild(i))?;
            let r = DMat3::from_quat(pose.rotation.as_dquat());
            let centre = pose.translation.as_dvec3() + r * c;
            parts.push((m, centre, r * inertia * r.transpose()));
        }
        let mass: f64 = parts.iter().map(|p| p.0).sum();
        let com = parts.iter().map(|p| p.1 * p.0).sum::<DVec3>() / mass;
        let mut inertia = DMat3::ZERO;
        for (m, c, i) in parts {
            inertia += i + parallel_axis(m, c - com);
        }
        Ok(MassProperties {
            mass: mass as f32,
            center_of_mass: com.as_vec3(),
            inertia: inertia.as_mat3(),
        })
    }
}

fn trace(m: &DMat3) -> f64 {
    m.x_axis.x + m.y_axis.y + m.z_axis.z
}

/// `m (|d|² I − d dᵀ)`: the inertia of a point mass `m` at offset `d`.
fn parallel_axis(m: f64, d: DVec3) -> DMat3 {
    let outer = DMat3::from_cols(d * d.x, d * d.y, d * d.z);
    (DMat3::IDENTITY * d.length_squared() - outer) * m
}

/// Mass, centre and inertia about the centre (shape frame) of a primitive at density
/// `rho`; `None` for a plane or an empty polytope.
pub(crate) fn shape_mass(shape: &Shape, rho: f64) -> Option<(f64, DVec3, DMat3)> {
    match shape {
        Shape::Sphere(s) => {
            let r = s.radius as f64;
            let m = rho * 4.0 / 3.0 * PI * r * r * r;
            Some((m, s.center.as_dvec3(), DMat3::IDENTITY * (0.4 * m * r * r)))
        }
        Shape::Capsule(c) => {
            let (a, b, r) = (c.a.as_dvec3(), c.b.as_dvec3(), c.radius as f64);
            let l = a.distance(b);
            let mc = rho * PI * r * r * l;
            let ms = rho * 4.0 / 3.0 * PI * r * r * r;
            let axial = mc * r * r / 2.0 + ms * 0.4 * r * r;
            // Each hemisphere's centre sits 3r/8 beyond its end of the cylinder.
            let lateral = mc * (l * l / 12.0 + r * r / 4.0)
                + ms * (0.4 * r * r + l * l / 4.0 + 3.0 * l * r / 8.0);
            let u = (b - a).normalize_or(DVec3::Y);
            let uu = DMat3::from_cols(u * u.x, u * u.y, u * u.z);
            let inertia = DMat3::IDENTITY * lateral + uu * (axial - lateral);
            Some((mc + ms, (a + b) * 0.5, inertia))
        }
        Shape::Box { half_extents } => {
            let h = half_extents.as_dvec3();
            let m = rho * 8.0 * h.x * h.y * h.z;
            let h2 = h * h;
            let d = DVec3::new(h2.y + h2.z, h2.x + h2.z, h2.x + h2.y) * (m / 3.0);
            Some((m, DVec3::ZERO, DMat3::from_diagonal(d)))
        }
        Shape::Convex(p) => {
            // Tetrahedra from an inner point to each face's fan, by their covariance
            // (Blow and Binstock, "How to find the inertia tensor (or other mass
            // properties) of a 3D solid body represented by a triangle mesh", 2004).
            let v = p.vertices();
            if v.is_empty() {
                return None;
            }
            let o = v.iter().map(|x| x.as_dvec3()).sum::<DVec3>() / v.len() as f64;
            let canonical =
                DMat3::from_cols_array(&[2.0, 1.0, 1.0, 1.0, 2.0, 1.0, 1.0, 1.0, 2.0]) / 120.0;
            let (mut volume, mut first, mut covariance) = (0.0, DVec3::ZERO, DMat3::ZERO);
            for f in p.faces() {
                let idx = f.vertices;
                for k in 1..idx.len().saturating_sub(1) {
                    let a = v[idx[0] as usize].as_dvec3() - o;
                    let b = v[idx[k] as usize].as_dvec3() - o;
                    let c = v[idx[k + 1] as usize].as_dvec3() - o;
                    let frame = DMat3::from_cols(a, b, c);
                    let det = frame.determinant();
                    volume += det / 6.0;
                    first += (a + b + c) * (det / 24.0);
                    covariance += frame * canonical * frame.transpose() * det;
                }
            }
            if volume.is_nan() || volume <= 0.0 {
                return None;
            }
            let m = rho * volume;
            let centre = first / volume;
            // About o, then moved to the centre of mass.
            let about_o = DMat3::IDENTITY * trace(&covariance) - covariance;
            let inertia = about_o * rho - parallel_axis(m, centre);
            Some((m, o + centre, inertia))
        }
        Shape::Plane { .. } => None,
    }
}

/// Builds the hierarchy over `order` (median split on the widest axis of the boxes'
/// centres), pushing its root first; returns the root's index.
fn build(boxes: &[Aabb], order: &mut [u32], nodes: &mut Vec<Node>) -> u32 {
    let at = nodes.len() as u32;
    let union = order.iter().fold(
        Aabb {
            min: Vec3::INFINITY,
            max: Vec3::NEG_INFINITY,
        },
        |u, &i| Aabb {
            min: u.min.min(boxes[i as usize].min),
            max: u.max.max(boxes[i as usize].max),
        },
    );
    if let [only] = order {
        nodes.push(Node {
            aabb: union,
            link: Ok(*only),
        });
        return at;
    }
    nodes.push(Node {
        aabb: union,
        link: Err([0, 0]),
    });
    let centre = |i: u32| (boxes[i as usize].min + boxes[i as usize].max) * 0.5;
    let extent = union.max - union.min;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    order.sort_by(|&a, &b| centre(a)[axis].total_cmp(&centre(b)[axis]).then(a.cmp(&b)));
    let (left, right) = order.split_at_mut(order.len() / 2);
    let l = build(boxes, left, nodes);
    let r = build(boxes, right, nodes);
    nodes[at as usize].link = Err([l, r]);
    at
}

#[cfg(test)]
mod tests {
    use super::*;
    use impact_narrow::polytope::ConvexPolytope;
    use impact_narrow::{Capsule, Kdop14, Sphere};
    use impact_rng::SplitMix64;
    use std::sync::Arc;

    fn contains(shape: &Shape, pose: &Pose, p: Vec3) -> bool {
        let q = pose.inverse_transform_point(p);
        match shape {
            Shape::Sphere(s) => s.contains(q),
            Shape::Capsule(c) => c.contains(q),
            Shape::Box { half_extents } => q.abs().cmple(*half_extents).all(),
            Shape::Convex(p) => p.contains(q),
            Shape::Plane { .. } => false,
        }
    }

    /// Mass, centre and inertia of a compound of disjoint children against Monte-Carlo
    /// integration over its box (the sampled union equals the sum when nothing
    /// overlaps).
    #[test]
    fn mass_properties_match_sampled_integration() {
        let kdop = Kdop14::new([
            -0.4, 0.4, -0.4, 0.4, -0.3, 0.3, -0.5, 0.5, -0.5, 0.5, -0.5, 0.5, -0.5, 0.5,
        ]);
        let convex = match kdop {
            Ok(k) => Shape::Convex(Arc::new(ConvexPolytope::from_kdop(&k))),
            Err(_) => Shape::cuboid(Vec3::new(0.3, 0.2, 0.25)).unwrap(),
        };
        let r = |a: f32, b: f32, c: f32| glam::Quat::from_euler(glam::EulerRot::XYZ, a, b, c);
        let children = vec![
            (
                Pose::new(Vec3::new(0.0, 0.0, 0.0), r(0.3, 0.2, 0.1)).unwrap(),
                Shape::cuboid(Vec3::new(0.5, 0.2, 0.3)).unwrap(),
            ),
            (
                Pose::new(Vec3::new(1.4, 0.3, 0.0), r(0.0, 0.5, 0.0)).unwrap(),
                Shape::Sphere(Sphere::new(Vec3::new(0.1, 0.0, 0.0), 0.4).unwrap()),
            ),
            (
                Pose::new(Vec3::new(0.0, 1.3, 0.2), r(0.0, 0.0, 0.7)).unwrap(),
                Shape::Capsule(
                    Capsule::new(Vec3::new(-0.4, 0.0, 0.0), Vec3::new(0.4, 0.1, 0.0), 0.25)
                        .unwrap(),
                ),
            ),
            (
                Pose::new(Vec3::new(-0.2, -1.2, 0.1), r(0.4, 0.0, 0.9)).unwrap(),
                convex,
            ),
        ];
        let compound = Compound::new(children.clone()).unwrap();
        let mp = compound.mass_properties(2.0).unwrap();
        let b = compound.aabb();
        let mut rng = SplitMix64::new(11);
        let n = 2_000_000;
        let (mut count, mut first, mut second) = (0usize, DVec3::ZERO, DMat3::ZERO);
        for _ in 0..n {
            let p =
                b.min + (b.max - b.min) * Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
            let inside: usize = children.iter().filter(|(q, s)| contains(s, q, p)).count();
            assert!(inside <= 1, "the children must be disjoint");
            if inside == 1 {
                let d = p.as_dvec3();
                count += 1;
                first += d;
                second += DMat3::from_cols(d * d.x, d * d.y, d * d.z);
            }
        }
        let cell = (b.max - b.min).as_dvec3();
        let dv = cell.x * cell.y * cell.z / n as f64;
        let mass = 2.0 * dv * count as f64;
        let com = first / count as f64;
        // Inertia about the sampled centre: ρ ∫ (|x|² I − x xᵀ), shifted.
        let about_origin = (DMat3::IDENTITY * trace(&second) - second) * (2.0 * dv);
        let inertia = about_origin - parallel_axis(mass, com);
        assert!(
            (mass - mp.mass as f64).abs() < 0.01 * mass,
            "{mass} vs {}",
            mp.mass
        );
        let size = (b.max - b.min).length() as f64;
        assert!(com.distance(mp.center_of_mass.as_dvec3()) < 0.005 * size);
        let scale = inertia.x_axis.x.max(inertia.y_axis.y).max(inertia.z_axis.z);
        let ours = mp.inertia.as_dmat3();
        for c in 0..3 {
            for r in 0..3 {
                let (a, e) = (ours.col(c)[r], inertia.col(c)[r]);
                assert!(
                    (a - e).abs() < 0.02 * scale,
                    "I[{r}][{c}]: {a} vs sampled {e}"
                );
            }
        }
    }

    #[test]
    fn hierarchy_finds_exactly_the_overlapping_children() {
        let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.5).unwrap());
        let children: Vec<_> = (0..9)
            .map(|i| {
                (
                    Pose::from_translation(Vec3::new(i as f32 * 1.5, (i % 3) as f32, 0.0)),
                    ball.clone(),
                )
            })
            .collect();
        let c = Compound::new(children).unwrap();
        let mut rng = SplitMix64::new(5);
        let mut out = Vec::new();
        for _ in 0..200 {
            let lo = Vec3::new(
                rng.next_f32() * 14.0 - 1.0,
                rng.next_f32() * 3.0 - 1.0,
                -1.0,
            );
            let q = Aabb {
                min: lo,
                max: lo + Vec3::splat(rng.next_f32() * 3.0),
            };
            c.children_overlapping(&q, &mut out);
            let brute: Vec<u32> = (0..9u32)
                .filter(|&i| {
                    let b = c.child_aabb(i as usize);
                    b.min.cmple(q.max).all() && b.max.cmpge(q.min).all()
                })
                .collect();
            assert_eq!(out, brute);
        }
    }

    #[test]
    fn invalid_compounds_are_typed_errors() {
        let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.5).unwrap());
        assert_eq!(
            Compound::new(vec![(Pose::IDENTITY, ball.clone())]),
            Err(CompoundError::TooFewChildren(1))
        );
        let plane = Shape::plane(Vec3::Y, 0.0).unwrap();
        assert_eq!(
            Compound::new(vec![
                (Pose::IDENTITY, ball.clone()),
                (Pose::IDENTITY, plane)
            ]),
            Err(CompoundError::Unbounded(1))
        );
        let c =
            Compound::new(vec![(Pose::IDENTITY, ball.clone()), (Pose::IDENTITY, ball)]).unwrap();
        assert_eq!(
            c.mass_properties(-1.0),
            Err(CompoundError::BadDensity(-1.0))
        );
    }
}
