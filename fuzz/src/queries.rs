//! The narrow-phase queries fed f32 bit patterns through the public constructors.
//!
//! Whatever a constructor accepts is valid input: no query may panic on it. The results
//! must also be finite where the inputs' magnitudes are at most [`FINITE_RANGE`], far
//! beyond any scene (and beyond the hostile 10⁶ m scenes); past it, squared lengths of
//! valid inputs overflow f32 and a query may answer with ∞ (never a panic).

use crate::input::Input;
use glam::Vec3;
use impact_narrow::contact::{contact as manifold, Shape};
use impact_narrow::distance::shape_distance;
use impact_narrow::polytope::ConvexPolytope;
use impact_narrow::toi::{time_of_impact, Sweep, ToiOptions, ToiState};
use impact_narrow::{overlaps, Aabb, Capsule, Kdop, Kdop14, Obb, Pose, Ray, Sphere, Volume};
use std::sync::Arc;

/// Input magnitude up to which query results must be finite.
pub const FINITE_RANGE: f32 = 1e12;

/// Reads f32s, remembering whether every one read lay within [`FINITE_RANGE`].
struct Numbers<'a> {
    input: Input<'a>,
    in_range: bool,
}

impl Numbers<'_> {
    fn f32(&mut self) -> f32 {
        let x = self.input.f32();
        self.in_range &= x.abs() <= FINITE_RANGE;
        x
    }

    fn vec3(&mut self) -> Vec3 {
        Vec3::new(self.f32(), self.f32(), self.f32())
    }

    fn quat(&mut self) -> glam::Quat {
        // A rotation's components are at most 1 once normalised; read as they come.
        self.input.quat()
    }

    fn kdop<const K: usize>(&mut self) -> Option<Kdop<K>> {
        let mut slabs = [0.0; K];
        for s in &mut slabs {
            *s = self.f32();
        }
        Kdop::new(slabs).ok()
    }

    fn volume(&mut self) -> Option<Volume> {
        Some(match self.input.byte() % 8 {
            0 => Volume::Sphere(Sphere::new(self.vec3(), self.f32()).ok()?),
            1 => Volume::Aabb(Aabb::new(self.vec3(), self.vec3()).ok()?),
            2 => Volume::Obb(Obb::new(self.vec3(), self.vec3(), self.quat()).ok()?),
            3 => Volume::Capsule(Capsule::new(self.vec3(), self.vec3(), self.f32()).ok()?),
            4 => Volume::Kdop6(self.kdop::<6>()?),
            5 => Volume::Kdop14(self.kdop::<14>()?),
            6 => Volume::Kdop18(self.kdop::<18>()?),
            _ => Volume::Kdop26(self.kdop::<26>()?),
        })
    }

    fn shape(&mut self) -> Option<Shape> {
        Some(match self.input.byte() % 5 {
            0 => Shape::Sphere(Sphere::new(self.vec3(), self.f32()).ok()?),
            1 => Shape::Capsule(Capsule::new(self.vec3(), self.vec3(), self.f32()).ok()?),
            2 => Shape::cuboid(self.vec3()).ok()?,
            3 => Shape::plane(self.vec3(), self.f32()).ok()?,
            _ => {
                let kdop: Kdop14 = self.kdop::<14>()?;
                Shape::Convex(Arc::new(ConvexPolytope::from_kdop(&kdop)))
            }
        })
    }

    fn pose(&mut self) -> Option<Pose> {
        Pose::new(self.vec3(), self.quat()).ok()
    }
}

fn numbers(data: &[u8]) -> Numbers<'_> {
    Numbers {
        input: Input::new(data),
        in_range: true,
    }
}

/// Overlap (both orders), containment, the bounding box and ray casts on two volumes.
pub fn volumes(data: &[u8]) {
    let mut n = numbers(data);
    let (Some(a), Some(b)) = (n.volume(), n.volume()) else {
        return;
    };
    let point = n.vec3();
    let ray = Ray::new(n.vec3(), n.vec3());
    let max_t = n.f32();
    let ab = overlaps(&a, &b);
    assert_eq!(
        ab,
        overlaps(&b, &a),
        "overlap verdict not symmetric: {a:?} {b:?}"
    );
    let _ = (a.contains(point), b.contains(point));
    for v in [a, b] {
        let hit = v.ray_cast(&ray, max_t);
        if let Some(h) = hit {
            assert!(
                h.t >= 0.0 && h.t <= max_t && !h.t.is_nan(),
                "ray hit t = {} outside [0, {max_t}]: {v:?} {ray:?}",
                h.t
            );
            if n.in_range {
                assert!(
                    h.t.is_finite() && h.normal.is_finite(),
                    "non-finite ray hit {h:?}: {v:?} {ray:?}"
                );
            }
        }
        if n.in_range {
            let bb = v.aabb();
            assert!(
                bb.min.is_finite() && bb.max.is_finite(),
                "{v:?}: aabb {bb:?}"
            );
        }
    }
}

/// Contact manifolds and shape distance between two posed shapes.
pub fn contact(data: &[u8]) {
    let mut n = numbers(data);
    let (Some(a), Some(pa), Some(b), Some(pb)) = (n.shape(), n.pose(), n.shape(), n.pose()) else {
        return;
    };
    let margin = n.f32();
    if let Some(m) = manifold(&a, &pa, &b, &pb, margin) {
        if n.in_range {
            assert!(m.normal.is_finite(), "manifold normal {m:?}: {a:?} {b:?}");
            for p in &m.points {
                assert!(
                    p.point.is_finite() && p.distance.is_finite(),
                    "manifold point {p:?}: {a:?} {pa:?} {b:?} {pb:?}"
                );
            }
        }
    }
    if let Ok(d) = shape_distance(&a, &pa, &b, &pb) {
        assert!(
            !d.distance.is_nan() && d.distance >= 0.0,
            "distance {d:?}: {a:?} {pa:?} {b:?} {pb:?}"
        );
        if n.in_range {
            assert!(
                d.distance.is_finite()
                    && d.point_a.is_finite()
                    && d.point_b.is_finite()
                    && d.normal.is_finite(),
                "distance {d:?}: {a:?} {pa:?} {b:?} {pb:?}"
            );
        }
    }
}

/// Time of impact between two moving shapes.
pub fn toi(data: &[u8]) {
    let mut n = numbers(data);
    let (Some(a), Some(pa), Some(b), Some(pb)) = (n.shape(), n.pose(), n.shape(), n.pose()) else {
        return;
    };
    let sweep_a = Sweep::from_velocity(pa, n.vec3(), n.vec3(), n.vec3(), n.f32());
    let sweep_b = Sweep::from_velocity(pb, n.vec3(), n.vec3(), n.vec3(), n.f32());
    let slop = n.f32();
    let options = ToiOptions {
        linear_slop: (n.input.byte() & 1 == 1).then_some(slop),
        t_max: n.f32(),
        max_iterations: u32::from(n.input.byte()),
    };
    let r = time_of_impact(&a, &sweep_a, &b, &sweep_b, options);
    assert!(!r.t.is_nan(), "toi t is NaN: {r:?}");
    if r.state == ToiState::Hit {
        assert!(
            r.t >= 0.0 && r.t <= options.t_max.clamp(0.0, 1.0),
            "toi hit at t = {} outside [0, t_max]: {r:?}",
            r.t
        );
        if n.in_range {
            assert!(
                r.point.is_finite() && r.normal.is_finite() && r.distance.is_finite(),
                "toi hit {r:?}: {a:?} {sweep_a:?} {b:?} {sweep_b:?}"
            );
        }
    }
}
