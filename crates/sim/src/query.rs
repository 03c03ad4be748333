//! World queries: rays, shape overlap, shape casts and closest points, through the
//! world's broad phase and against the bodies' exact shapes.
//!
//! Every query takes a [`QueryFilter`]; [`QueryFilter::default`] sees every body. The
//! broad phase holds each body's box at the pose the last step ended with (or that
//! [`World::set_pose`] or [`World::add_body`] gave it), so queries between steps see
//! the world as it is.

use crate::body::{shape_aabb, Body, BodyId};
use crate::filter::CollisionGroups;
use crate::World;
use glam::Vec3;
use impact_narrow::contact::Shape;
use impact_narrow::distance::{shape_distance, ShapeDistance};
use impact_narrow::overlap::{placed_volume, shapes_overlap};
use impact_narrow::toi::{time_of_impact, Sweep, ToiOptions, ToiState};
use impact_narrow::{overlaps, Aabb, Pose, Ray};

/// A caller's test on a body a query reached: `true` keeps it.
pub type BodyPredicate = dyn Fn(BodyId, &Body) -> bool;

/// Which bodies a query sees: those whose groups interact with `groups`
/// ([`CollisionGroups::interacts`]), that are not in `exclude`, and that `predicate`
/// (when set) accepts. The default sees every body.
///
/// ```
/// use impact_sim::{BodyId, CollisionGroups, QueryFilter};
/// # let scene = impact_sim::scene::Scene::from_ron_str("Scene(dt: 0.01, steps: 0, broad_phase: BruteForce, effects: [], bodies: [Body(shape: Sphere(radius: 0.5))])", "inline").unwrap();
/// # let world = impact_sim::World::from_scene(&scene).unwrap();
/// let player: BodyId = world.handle(0).unwrap();
/// let not_the_player = [player];
/// let only_static = |_: BodyId, b: &impact_sim::Body| b.kind() == impact_sim::scene::BodyKind::Static;
/// let filter = QueryFilter {
///     groups: CollisionGroups::new(0b1, 0b110),
///     exclude: &not_the_player,
///     predicate: Some(&only_static),
/// };
/// assert_eq!(filter.exclude.len(), 1);
/// ```
#[derive(Clone, Copy)]
pub struct QueryFilter<'a> {
    /// The query's own memberships and filter, tested against each body's groups.
    pub groups: CollisionGroups,
    /// Bodies the query never reports (the caster itself, say).
    pub exclude: &'a [BodyId],
    /// A last say on each body that passed the groups and the exclude list.
    pub predicate: Option<&'a BodyPredicate>,
}

impl Default for QueryFilter<'_> {
    fn default() -> Self {
        QueryFilter {
            groups: CollisionGroups::ALL,
            exclude: &[],
            predicate: None,
        }
    }
}

impl std::fmt::Debug for QueryFilter<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("QueryFilter")
            .field("groups", &self.groups)
            .field("exclude", &self.exclude)
            .field("predicate", &self.predicate.map(|_| "Fn"))
            .finish()
    }
}

impl QueryFilter<'_> {
    /// Whether the query sees body `id`.
    pub fn sees(&self, id: BodyId, body: &Body) -> bool {
        self.groups.interacts(body.groups)
            && !self.exclude.contains(&id)
            && self.predicate.is_none_or(|p| p(id, body))
    }
}

/// Where a ray first meets a body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayHit {
    /// The body hit.
    pub body: BodyId,
    /// The hit point, `ray.origin + t · ray.dir`.
    pub point: Vec3,
    /// The body's outward unit surface normal at the hit; zero when the ray starts
    /// inside the body (`t = 0`, no surface crossed).
    pub normal: Vec3,
    /// The ray parameter of the hit, in units of `ray.dir`.
    pub t: f32,
}

/// Where a cast shape first touches a body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeHit {
    /// The body touched.
    pub body: BodyId,
    /// The time of impact in units of the translation: the shape touches at
    /// `pose.translation + t · translation`.
    pub t: f32,
    /// A world point midway between the two surfaces at the impact.
    pub point: Vec3,
    /// The body's outward unit normal at the impact (towards the cast shape); zero when
    /// the shape overlaps the body at its start pose (`t = 0`).
    pub normal: Vec3,
}

/// `(t, body)` order: the nearer hit, the lower handle on a tie.
#[inline]
fn earlier(t: f32, body: BodyId, than: Option<(f32, BodyId)>) -> bool {
    than.is_none_or(|(bt, bb)| t.total_cmp(&bt).then(body.cmp(&bb)).is_lt())
}

/// Half extents about the local origin bounding a box or polytope.
fn local_half_extents(shape: &Shape) -> Vec3 {
    match shape {
        Shape::Box { half_extents } => *half_extents,
        Shape::Convex(p) => {
            let b = p.aabb();
            b.min.abs().max(b.max.abs())
        }
        _ => Vec3::ZERO,
    }
}

/// A finite ray and a `max_t >= 0` (NaN fails; `∞` casts the whole ray).
fn castable(ray: &Ray, max_t: f32) -> bool {
    ray.is_finite() && max_t >= 0.0
}

fn finite_pose(pose: &Pose) -> bool {
    pose.translation.is_finite() && pose.rotation.is_finite()
}

impl World {
    /// The live body in broad-phase slot `slot`, with its handle.
    #[inline]
    fn slot_body(&self, slot: u32) -> Option<(BodyId, &Body)> {
        let id = self.handle(slot)?;
        self.body(id).map(|b| (id, b))
    }

    /// The live non-plane body a broad-phase traversal reached: planes are visited
    /// once each by [`World::visit_planes`] instead, their box being finite.
    #[inline]
    fn reached(&self, slot: u32) -> Option<(BodyId, &Body)> {
        self.slot_body(slot)
            .filter(|(_, b)| !matches!(b.shape, Shape::Plane { .. }))
    }

    /// Every live plane body.
    fn visit_planes(&self, visit: &mut dyn FnMut(BodyId, &Body)) {
        for &slot in &self.planes {
            if let Some((id, body)) = self.slot_body(slot) {
                visit(id, body);
            }
        }
    }

    /// The first body the ray `origin + t · dir` meets for `0 <= t <= max_t` (`t` in
    /// units of `dir`, so `max_t = 1` casts the segment to `origin + dir`), among those the
    /// filter sees; the lower handle on a tie. Exact against every shape (ball, capsule,
    /// box, k-DOP, plane). A ray starting inside a body hits it at `t = 0` with a zero
    /// normal. A non-finite ray or a negative or NaN `max_t` hits nothing.
    ///
    /// ```
    /// use impact_sim::{scene::Scene, QueryFilter, World};
    /// use impact_narrow::Ray;
    /// use glam::Vec3;
    /// let scene = Scene::from_ron_str(r#"Scene(dt: 0.01, steps: 1, broad_phase: DynamicBvh, bodies: [
    ///     Body(shape: Sphere(radius: 0.5), position: (4.0, 0.0, 0.0)),
    ///     Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: -1.0), kind: Static),
    /// ])"#, "inline").unwrap();
    /// let world = World::from_scene(&scene).unwrap();
    /// let hit = world.cast_ray(&Ray::new(Vec3::ZERO, Vec3::X), 10.0, &QueryFilter::default()).unwrap();
    /// assert!((hit.t - 3.5).abs() < 1e-6 && hit.normal == -Vec3::X);
    /// let down = world.cast_ray(&Ray::new(Vec3::ZERO, -Vec3::Y), 10.0, &QueryFilter::default()).unwrap();
    /// assert_eq!((down.t, down.normal), (1.0, Vec3::Y));
    /// ```
    pub fn cast_ray(&self, ray: &Ray, max_t: f32, filter: &QueryFilter) -> Option<RayHit> {
        if !castable(ray, max_t) {
            return None;
        }
        let mut best: Option<(f32, BodyId, Vec3)> = None;
        let consider = |id: BodyId, body: &Body, best: &mut Option<(f32, BodyId, Vec3)>| {
            let limit = best.map_or(max_t, |b| b.0);
            if !filter.sees(id, body) {
                return limit;
            }
            if let Some(hit) = body_ray(body, ray, limit) {
                if earlier(hit.t, id, best.map(|b| (b.0, b.1))) {
                    *best = Some((hit.t, id, hit.normal));
                }
            }
            best.map_or(max_t, |b| b.0)
        };
        self.visit_planes(&mut |id, body| {
            consider(id, body, &mut best);
        });
        self.broad
            .ray_traverse(ray, max_t, &mut |slot, _| match self.reached(slot) {
                Some((id, body)) => consider(id, body, &mut best),
                None => best.map_or(max_t, |b| b.0),
            });
        best.map(|(t, body, normal)| RayHit {
            body,
            point: ray.at(t),
            normal,
            t,
        })
    }

    /// Every body the ray meets for `0 <= t <= max_t` that the filter sees, each once at
    /// its first hit, sorted by `t` then handle, into `out` (cleared first; it does not
    /// allocate when it has the capacity).
    pub fn cast_ray_all(&self, ray: &Ray, max_t: f32, filter: &QueryFilter, out: &mut Vec<RayHit>) {
        out.clear();
        if !castable(ray, max_t) {
            return;
        }
        let consider = |id: BodyId, body: &Body, out: &mut Vec<RayHit>| {
            if filter.sees(id, body) {
                if let Some(hit) = body_ray(body, ray, max_t) {
                    out.push(RayHit {
                        body: id,
                        point: ray.at(hit.t),
                        normal: hit.normal,
                        t: hit.t,
                    });
                }
            }
        };
        self.visit_planes(&mut |id, body| consider(id, body, out));
        self.broad.ray_traverse(ray, max_t, &mut |slot, _| {
            if let Some((id, body)) = self.reached(slot) {
                consider(id, body, out);
            }
            max_t
        });
        out.sort_unstable_by(|a, b| a.t.total_cmp(&b.t).then(a.body.cmp(&b.body)));
    }

    /// Every body the filter sees that `shape` at `pose` overlaps or touches (closed: a
    /// surface gap of 0 counts), sorted by handle, into `out` (cleared first; no
    /// allocation when it has the capacity), by [`shapes_overlap`]: the volumes'
    /// separating-axis and closed-form tests for balls, capsules and boxes, the exact
    /// distance for k-DOPs and planes (within GJK's tolerance for a k-DOP against
    /// anything but a ball or plane). A non-finite pose overlaps nothing.
    pub fn overlap_shape(
        &self,
        shape: &Shape,
        pose: &Pose,
        filter: &QueryFilter,
        out: &mut Vec<BodyId>,
    ) {
        out.clear();
        if !finite_pose(pose) {
            return;
        }
        // The query shape is placed once; each body's volume test then reads it.
        let placed = placed_volume(shape, pose);
        let aabb = placed.as_ref().map_or_else(
            || shape_aabb(shape, local_half_extents(shape), pose, 0.0),
            |v| v.aabb(),
        );
        let consider = |id: BodyId, body: &Body, out: &mut Vec<BodyId>| {
            if !filter.sees(id, body) {
                return;
            }
            let hit = if let Some(c) = &body.complex {
                c.overlaps(&body.pose, shape, pose)
            } else {
                match (&placed, placed_volume(&body.shape, &body.pose)) {
                    (Some(a), Some(b)) => overlaps(a, &b),
                    _ => shapes_overlap(shape, pose, &body.shape, &body.pose),
                }
            };
            if hit {
                out.push(id);
            }
        };
        self.visit_planes(&mut |id, body| consider(id, body, out));
        self.broad.aabb_traverse(&aabb, &mut |slot| {
            if let Some((id, body)) = self.reached(slot) {
                consider(id, body, out);
            }
        });
        out.sort_unstable();
    }

    /// The first body the filter sees that `shape`, moving without turning from `pose`
    /// along `translation · t` for `0 <= t <= max_t`, touches: the time of impact by
    /// [`time_of_impact`] (conservative advancement on the exact distance, within its
    /// slop: the shape stops about 0.5 % of the smaller size short of a polytope, or
    /// overlapping a rounded shape by about that), the lower handle on a tie. A shape
    /// that overlaps a body at its start pose hits it at `t = 0`. A non-finite input or a
    /// negative `max_t` hits nothing. Mesh, heightfield and compound bodies are not cast
    /// against (they have no time of impact yet).
    pub fn cast_shape(
        &self,
        shape: &Shape,
        pose: &Pose,
        translation: Vec3,
        max_t: f32,
        filter: &QueryFilter,
    ) -> Option<ShapeHit> {
        if !finite_pose(pose) || !translation.is_finite() || !(0.0..=f32::MAX).contains(&max_t) {
            return None;
        }
        let motion = translation * max_t;
        let start = shape_aabb(shape, local_half_extents(shape), pose, 0.0);
        let end = Aabb {
            min: start.min + motion,
            max: start.max + motion,
        };
        let swept = start.merged(&end);
        // The box sweep: the shape's box centre moving against each body's box grown by
        // the shape's half size enters no earlier than the shape can touch the body.
        let centre = Ray::new(start.center(), motion);
        let half = start.half_extents();
        let mut best: Option<(f32, BodyId, Vec3, Vec3)> = None;
        let consider = |id: BodyId, body: &Body, best: &mut Option<(f32, BodyId, Vec3, Vec3)>| {
            if !filter.sees(id, body) {
                return;
            }
            let limit = best.map_or(1.0, |b| b.0);
            if body.complex.is_some() {
                return;
            }
            if !matches!(body.shape, Shape::Plane { .. }) {
                let b = body.aabb(0.0);
                let grown = Aabb {
                    min: b.min - half,
                    max: b.max + half,
                };
                if !matches!(box_entry(&centre, &grown, limit), Some(t) if t <= limit) {
                    return;
                }
            }
            let options = ToiOptions {
                t_max: limit,
                ..ToiOptions::default()
            };
            let toi = time_of_impact(
                shape,
                &Sweep::linear(*pose, motion),
                &body.shape,
                &Sweep::still(body.pose),
                options,
            );
            let t = match toi.state {
                ToiState::Hit | ToiState::Overlapping => toi.t,
                // Out of iterations or stalled by rounding: the shape is known to be
                // clear only up to `t`, so it stops there.
                ToiState::Failed(_) => toi.t,
                ToiState::Separated => return,
            };
            if earlier(t, id, best.map(|b| (b.0, b.1))) {
                *best = Some((t, id, toi.point, -toi.normal));
            }
        };
        self.visit_planes(&mut |id, body| consider(id, body, &mut best));
        self.broad.aabb_traverse(&swept, &mut |slot| {
            if let Some((id, body)) = self.reached(slot) {
                consider(id, body, &mut best);
            }
        });
        best.map(|(t, body, point, normal)| ShapeHit {
            body,
            t: t * max_t,
            point,
            normal,
        })
    }

    /// The distance between two live bodies' surfaces and the closest points (see
    /// [`ShapeDistance`]; the normal points from `a` towards `b`), or `None` when a handle
    /// is not live or a pose is not finite. Exact for pairs with a closed form, within
    /// GJK's tolerance for the others ([`shape_distance`]). `None` also where a body is a
    /// mesh, heightfield or compound.
    pub fn closest_points(&self, a: BodyId, b: BodyId) -> Option<ShapeDistance> {
        let (ba, bb) = (self.body(a)?, self.body(b)?);
        if ba.complex.is_some() || bb.complex.is_some() {
            return None;
        }
        shape_distance(&ba.shape, &ba.pose, &bb.shape, &bb.pose).ok()
    }
}

/// Entry parameter of `ray` into `aabb` within `[0, max_t]`.
/// The first hit of `ray` on a body's exact shape (a mesh's, heightfield's or
/// compound's where it has one).
#[inline]
fn body_ray(body: &Body, ray: &Ray, max_t: f32) -> Option<impact_narrow::RayHit> {
    match &body.complex {
        Some(c) => c.ray_cast(&body.pose, ray, max_t),
        None => body.shape.ray_cast(&body.pose, ray, max_t),
    }
}

fn box_entry(ray: &Ray, aabb: &Aabb, max_t: f32) -> Option<f32> {
    use impact_narrow::RayCast;
    aabb.ray_cast(ray, max_t).map(|h| h.t)
}
