//! Distance and closest points between two placed shapes: closed forms where they exist
//! (every pair with a plane, sphere or capsule against each other, sphere–box), GJK on
//! the cores' support maps for the rest (capsule–box, box–box, and every pair with a
//! convex polytope but the plane's). Radii are margins around the cores (see
//! [`support`](super::support)).

// `!(x > 0.0)` and the like are deliberate: they also take the NaN branch, which
// `x <= 0.0` would not.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::gjk::{gjk, GjkOutput, GJK_TOLERANCE};
use super::support::{Core, Placed, SupportMap};
use super::{closest_point_on_segment, closest_points_segments};
use crate::contact::Shape;
use crate::error::ShapeError;
use crate::Pose;
use glam::{Mat3, Vec3};

/// The distance between two shapes and where it is reached.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeDistance {
    /// Gap between the surfaces, `>= 0`; 0 when the shapes touch or overlap.
    pub distance: f32,
    /// The point of shape a's surface closest to b, in the world (meaningful when
    /// `distance > 0`).
    pub point_a: Vec3,
    /// The point of shape b's surface closest to a, in the world (meaningful when
    /// `distance > 0`).
    pub point_b: Vec3,
    /// Unit normal from a towards b; zero where the shapes' cores overlap and no
    /// direction is defined.
    pub normal: Vec3,
}

/// The distance between shape `a` at `pose_a` and shape `b` at `pose_b`.
///
/// Exact (to f32 rounding) for pairs with a closed form; within
/// [`GJK_TOLERANCE`](super::GJK_TOLERANCE) × (the sum of both cores' extents) for pairs
/// that go through GJK, where it is an upper bound. A plane's pose is ignored (it lies in
/// the world); two planes are apart only when they face away from each other.
/// Deterministic; never NaN. Rejects a pose that is not finite.
///
/// ```
/// use impact_narrow::contact::Shape;
/// use impact_narrow::distance::shape_distance;
/// use impact_narrow::{Pose, Sphere};
/// use glam::Vec3;
/// let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.5).unwrap());
/// let cube = Shape::cuboid(Vec3::splat(1.0)).unwrap();
/// let there = Pose::from_translation(Vec3::new(3.0, 0.0, 0.0));
/// let d = shape_distance(&ball, &there, &cube, &Pose::IDENTITY).unwrap();
/// assert!((d.distance - 1.5).abs() < 1e-6);
/// assert_eq!(d.normal, -Vec3::X);
/// assert_eq!(d.point_b, Vec3::new(1.0, 0.0, 0.0));
/// ```
pub fn shape_distance(
    a: &Shape,
    pose_a: &Pose,
    b: &Shape,
    pose_b: &Pose,
) -> Result<ShapeDistance, ShapeError> {
    for pose in [pose_a, pose_b] {
        if !pose.translation.is_finite() || !pose.rotation.is_finite() {
            return Err(ShapeError::NonFinite { what: "pose" });
        }
    }
    let (ca, ra) = Core::of(a);
    let (cb, rb) = Core::of(b);
    if !ca.is_finite() || !cb.is_finite() || !ra.is_finite() || !rb.is_finite() {
        return Err(ShapeError::NonFinite { what: "shape" });
    }
    let d = world_core_distance(&ca, pose_a, &cb, pose_b, Vec3::ZERO);
    Ok(ShapeDistance {
        distance: (d.distance - ra - rb).max(0.0),
        point_a: d.point_a + d.normal * ra,
        point_b: d.point_b - d.normal * rb,
        normal: d.normal,
    })
}

/// Distance between two cores.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CoreDistance {
    /// Signed for a plane (negative below it), else `>= 0` with 0 for overlap.
    pub distance: f32,
    pub point_a: Vec3,
    pub point_b: Vec3,
    /// Unit, a towards b; zero when the cores overlap (a plane keeps its normal).
    pub normal: Vec3,
    /// Whether the cores overlap or touch.
    pub overlap: bool,
}

impl CoreDistance {
    pub fn flipped(self) -> CoreDistance {
        CoreDistance {
            point_a: self.point_b,
            point_b: self.point_a,
            normal: -self.normal,
            ..self
        }
    }

    pub fn moved(self, rotation: Mat3, translation: Vec3) -> CoreDistance {
        CoreDistance {
            point_a: rotation * self.point_a + translation,
            point_b: rotation * self.point_b + translation,
            normal: rotation * self.normal,
            ..self
        }
    }

    /// From two closest points, both in the same frame.
    #[inline]
    pub fn between(point_a: Vec3, point_b: Vec3) -> CoreDistance {
        let d = point_b - point_a;
        let distance = d.length();
        let overlap = !(distance > 0.0);
        CoreDistance {
            distance: if overlap { 0.0 } else { distance },
            point_a,
            point_b,
            normal: if overlap { Vec3::ZERO } else { d / distance },
            overlap,
        }
    }
}

/// Core distance in the world, `hint` seeding GJK (the previous normal a→b, in the
/// world, or zero).
pub(crate) fn world_core_distance(
    a: &Core,
    pose_a: &Pose,
    b: &Core,
    pose_b: &Pose,
    hint: Vec3,
) -> CoreDistance {
    if a.rank() > b.rank() {
        return world_core_distance(b, pose_b, a, pose_a, -hint).flipped();
    }
    // A plane lies in the world: its frame is the world's.
    let pose_a = if matches!(a, Core::Plane { .. }) {
        Pose::IDENTITY
    } else {
        *pose_a
    };
    let ra = Mat3::from_quat(pose_a.rotation);
    let inv = ra.transpose();
    let rotation = inv * Mat3::from_quat(pose_b.rotation);
    let translation = inv * (pose_b.translation - pose_a.translation);
    let tol = GJK_TOLERANCE * (a.extent() + b.extent());
    local_core_distance(a, b, rotation, translation, inv * hint, tol).moved(ra, pose_a.translation)
}

/// Core distance in a's frame, b placed by `rotation` and `translation`;
/// `a.rank() <= b.rank()`; `gjk_tol` is GJK's absolute tolerance.
pub(crate) fn local_core_distance(
    a: &Core,
    b: &Core,
    rotation: Mat3,
    translation: Vec3,
    hint: Vec3,
    gjk_tol: f32,
) -> CoreDistance {
    let at = |p: Vec3| rotation * p + translation;
    match (*a, *b) {
        (
            Core::Plane { normal, offset },
            Core::Plane {
                normal: n2,
                offset: o2,
            },
        ) => plane_plane(normal, offset, n2, o2),
        (Core::Plane { normal, offset }, _) => {
            let placed = Placed::new(*b, rotation, translation);
            let deepest = match *b {
                // Both ends at the same height: the middle, so the witness does not jump.
                Core::Segment(p, q) => {
                    let (p, q) = (at(p), at(q));
                    let (hp, hq) = (normal.dot(p), normal.dot(q));
                    if hp == hq {
                        0.5 * (p + q)
                    } else if hp < hq {
                        p
                    } else {
                        q
                    }
                }
                _ => placed.support((-normal).into()).into(),
            };
            let s = normal.dot(deepest) - offset;
            CoreDistance {
                distance: s,
                point_a: deepest - normal * s,
                point_b: deepest,
                normal,
                overlap: !(s > 0.0),
            }
        }
        (Core::Point(p), Core::Point(q)) => CoreDistance::between(p, at(q)),
        (Core::Point(p), Core::Segment(s, e)) => {
            CoreDistance::between(p, closest_point_on_segment(p, at(s), at(e)))
        }
        (Core::Segment(s1, e1), Core::Segment(s2, e2)) => {
            let (_, _, c1, c2) = closest_points_segments(s1, e1, at(s2), at(e2));
            CoreDistance::between(c1, c2)
        }
        (Core::Point(p), Core::Box(h)) => {
            let local = rotation.transpose() * (p - translation);
            let clamped = local.clamp(-h, h);
            if clamped == local {
                return CoreDistance {
                    distance: 0.0,
                    point_a: p,
                    point_b: p,
                    normal: Vec3::ZERO,
                    overlap: true,
                };
            }
            CoreDistance::between(p, at(clamped))
        }
        _ => {
            let pb = Placed::new(*b, rotation, translation);
            let GjkOutput {
                point_a,
                point_b,
                distance,
                overlap,
            } = gjk(a, &pb, hint, gjk_tol);
            let normal = if overlap {
                Vec3::ZERO
            } else {
                ((point_b - point_a) / distance).normalize_or_zero()
            };
            CoreDistance {
                distance,
                point_a,
                point_b,
                normal,
                overlap,
            }
        }
    }
}

/// Whether [`local_core_distance`] runs GJK for this pair (`a.rank() <= b.rank()`), so
/// that a translation is better cast by GJK ray casting than stepped on distances.
pub(crate) fn uses_gjk(a: &Core, b: &Core) -> bool {
    !matches!(
        (a, b),
        (Core::Plane { .. }, _)
            | (
                Core::Point(_),
                Core::Point(_) | Core::Segment(..) | Core::Box(_)
            )
            | (Core::Segment(..), Core::Segment(..))
    )
}

/// Two half-spaces meet unless they face exactly away from each other with a gap.
fn plane_plane(n1: Vec3, o1: f32, n2: Vec3, o2: f32) -> CoreDistance {
    // n2 = -n1: the slab -o2 <= n1·p <= o1 is empty when o1 < -o2.
    let gap = -o2 - o1;
    let opposite = n1.dot(n2) <= -1.0 + 4.0 * f32::EPSILON;
    if opposite && gap > 0.0 {
        let point_a = n1 * o1;
        CoreDistance {
            distance: gap,
            point_a,
            point_b: point_a + n1 * gap,
            normal: n1,
            overlap: false,
        }
    } else {
        CoreDistance {
            distance: 0.0,
            point_a: Vec3::ZERO,
            point_b: Vec3::ZERO,
            normal: Vec3::ZERO,
            overlap: true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::polytope::ConvexPolytope;
    use crate::{Capsule, Kdop, Obb, Sphere};
    use impact_rng::SplitMix64;
    use std::sync::Arc;

    fn pose(rng: &mut SplitMix64, spread: f32) -> Pose {
        let t = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - Vec3::ONE;
        Pose::new(t * spread, rng.next_rotation()).unwrap()
    }

    fn kdop(rng: &mut SplitMix64) -> ConvexPolytope {
        let points: Vec<Vec3> = (0..8)
            .map(|_| Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) - 0.5)
            .collect();
        ConvexPolytope::from_kdop(&Kdop::<18>::from_points(points).unwrap())
    }

    /// Exact distance between two polytopes from the polytope module's own point and
    /// segment distances: apart, a closest pair always has an edge or a vertex of one
    /// against the other; overlapping, a vertex of their intersection is a vertex of one
    /// inside the other or an edge of one crossing the other.
    fn polytope_distance(a: &ConvexPolytope, b: &ConvexPolytope) -> f32 {
        let against = |p: &ConvexPolytope, q: &ConvexPolytope| {
            let v = p.vertices();
            let edges = p
                .edges()
                .iter()
                .map(|&[i, j]| q.distance_squared_to_segment(v[i as usize], v[j as usize]));
            let vertices = v.iter().map(|&x| q.distance_squared_to_point(x));
            edges.chain(vertices).fold(f32::INFINITY, f32::min)
        };
        against(a, b).min(against(b, a)).sqrt()
    }

    /// GJK pairs against exact distances computed without GJK: capsule–box by the
    /// piecewise-quadratic segment–box distance, sphere and capsule against a polytope
    /// and box/polytope pairs by the polytope's exact feature distances.
    #[test]
    fn gjk_pairs_match_exact_distances_within_the_stated_tolerance() {
        let mut rng = SplitMix64::new(41);
        for case in 0..3000 {
            let (pa, pb) = (pose(&mut rng, 2.0), pose(&mut rng, 2.0));
            let h = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) + 0.05;
            let cube = Shape::cuboid(h).unwrap();
            let poly = kdop(&mut rng);
            let convex = Shape::Convex(Arc::new(poly.clone()));
            let cap = Capsule::new(Vec3::new(0.0, 0.0, -0.7), Vec3::new(0.0, 0.0, 0.7), 0.2);
            let capsule = Shape::Capsule(cap.unwrap());
            let ball = Shape::Sphere(Sphere::new(Vec3::new(0.1, 0.0, 0.0), 0.3).unwrap());
            let box_poly = |p: &Pose| {
                ConvexPolytope::from_obb(&Obb {
                    center: p.translation,
                    half_extents: h,
                    axes: p.rotation_matrix(),
                })
            };
            let (a, b, exact) = match case % 5 {
                0 => {
                    let local = pb.inverse().mul_pose(&pa);
                    let (p, q) = (
                        local.transform_point(Vec3::new(0.0, 0.0, -0.7)),
                        local.transform_point(Vec3::new(0.0, 0.0, 0.7)),
                    );
                    let d = crate::distance::segment_box_distance_squared(p, q, h).sqrt();
                    (&capsule, &cube, (d - 0.2).max(0.0))
                }
                1 => {
                    let c = pa.transform_point(Vec3::new(0.1, 0.0, 0.0));
                    let d = poly.transformed(&pb).distance_squared_to_point(c).sqrt();
                    (&ball, &convex, (d - 0.3).max(0.0))
                }
                2 => {
                    let (p, q) = (
                        pa.transform_point(Vec3::new(0.0, 0.0, -0.7)),
                        pa.transform_point(Vec3::new(0.0, 0.0, 0.7)),
                    );
                    let d = poly
                        .transformed(&pb)
                        .distance_squared_to_segment(p, q)
                        .sqrt();
                    (&capsule, &convex, (d - 0.2).max(0.0))
                }
                3 => (
                    &cube,
                    &convex,
                    polytope_distance(&box_poly(&pa), &poly.transformed(&pb)),
                ),
                _ => (
                    &cube,
                    &cube,
                    polytope_distance(&box_poly(&pa), &box_poly(&pb)),
                ),
            };
            let d = shape_distance(a, &pa, b, &pb).unwrap();
            let (ca, _) = Core::of(a);
            let (cb, _) = Core::of(b);
            let tol = crate::distance::GJK_TOLERANCE * (ca.extent() + cb.extent()) + 1e-5;
            let err = (d.distance - exact).abs();
            assert!(err <= tol, "case {case}: gjk {} exact {exact}", d.distance);
            if d.distance > 0.0 {
                assert!((d.normal.length() - 1.0).abs() < 1e-4);
                let gap = (d.point_b - d.point_a).length();
                assert!(
                    (gap - d.distance).abs() <= tol,
                    "case {case}: witnesses {gap}"
                );
            }
        }
    }

    #[test]
    fn closed_forms_and_plane_pairs() {
        let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.5).unwrap());
        let ground = Shape::plane(Vec3::Z, 1.0).unwrap();
        let up = Pose::from_translation(Vec3::new(3.0, 0.0, 4.0));
        let d = shape_distance(&ground, &Pose::IDENTITY, &ball, &up).unwrap();
        assert_eq!((d.distance, d.normal), (2.5, Vec3::Z));
        assert_eq!(d.point_a, Vec3::new(3.0, 0.0, 1.0));
        // Swapped: the normal flips, the points swap.
        let e = shape_distance(&ball, &up, &ground, &Pose::IDENTITY).unwrap();
        assert_eq!(
            (e.distance, e.normal, e.point_b),
            (2.5, -Vec3::Z, d.point_a)
        );
        // Overlap answers 0 and a zero normal where the cores overlap.
        let inside = shape_distance(&ball, &Pose::IDENTITY, &ball, &Pose::IDENTITY).unwrap();
        assert_eq!((inside.distance, inside.normal), (0.0, Vec3::ZERO));
        // Two planes facing away with a gap of 1, and two that meet.
        let down = Shape::plane(-Vec3::Z, -2.0).unwrap();
        let apart = shape_distance(&ground, &Pose::IDENTITY, &down, &Pose::IDENTITY).unwrap();
        assert_eq!(apart.distance, 1.0);
        let tilted = Shape::plane(Vec3::X, 0.0).unwrap();
        let meet = shape_distance(&ground, &Pose::IDENTITY, &tilted, &Pose::IDENTITY).unwrap();
        assert_eq!(meet.distance, 0.0);
    }
}
