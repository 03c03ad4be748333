//! Seeded random rays against random volumes of every kind: no NaN ever, and hits that
//! are consistent with `contains` (dimforge/parry#242, "cuboid ray cast" surface
//! consistency: a hit nudged inward is inside, outward is outside, and a ray re-cast from
//! just past the exit point misses).

use glam::Vec3;
use impact_narrow::{Aabb, Capsule, Kdop, Obb, Ray, RayCast, RayHit, Sphere};
use impact_testkit::Rng;

/// A volume under test: its ray cast, its containment and a length scale.
trait Solid: RayCast {
    fn has(&self, p: Vec3) -> bool;
    /// The largest dimension (the nudges are relative to it).
    fn size(&self) -> f32;
}

impl Solid for Sphere {
    fn has(&self, p: Vec3) -> bool {
        self.contains(p)
    }
    fn size(&self) -> f32 {
        self.radius
    }
}
impl Solid for Aabb {
    fn has(&self, p: Vec3) -> bool {
        self.contains(p)
    }
    fn size(&self) -> f32 {
        self.half_extents().max_element()
    }
}
impl Solid for Obb {
    fn has(&self, p: Vec3) -> bool {
        self.contains(p)
    }
    fn size(&self) -> f32 {
        self.half_extents.max_element()
    }
}
impl Solid for Capsule {
    fn has(&self, p: Vec3) -> bool {
        self.contains(p)
    }
    fn size(&self) -> f32 {
        self.radius + 0.5 * self.segment_length()
    }
}
impl<const K: usize> Solid for Kdop<K> {
    fn has(&self, p: Vec3) -> bool {
        self.contains(p)
    }
    fn size(&self) -> f32 {
        self.aabb().half_extents().max_element()
    }
}

/// A random volume of kind `kind` (0..8), size in `[1e-2, 1e2]`, aspect at most 4.
fn random_solid(rng: &mut Rng, kind: usize) -> (Box<dyn Solid>, Vec3) {
    let size = rng.log_uniform(1e-2, 1e2);
    let c = rng.vec(-10.0, 10.0);
    let h = Vec3::new(
        size,
        size * rng.range(0.25, 1.0),
        size * rng.range(0.25, 1.0),
    );
    let blob = |rng: &mut Rng| -> Vec<Vec3> {
        (0..24)
            .map(|_| c + rng.direction() * size * rng.range(0.6, 1.0))
            .collect()
    };
    let solid: Box<dyn Solid> = match kind {
        0 => Box::new(Sphere::new(c, size).unwrap()),
        1 => Box::new(Aabb::from_center_half_extents(c, h).unwrap()),
        2 => Box::new(Obb::new(c, h, rng.rotation()).unwrap()),
        3 => {
            let half = rng.direction() * size * rng.range(0.0, 1.0);
            Box::new(Capsule::new(c - half, c + half, size * rng.range(0.25, 1.0)).unwrap())
        }
        4 => Box::new(Kdop::<6>::from_points(blob(rng)).unwrap()),
        5 => Box::new(Kdop::<14>::from_points(blob(rng)).unwrap()),
        6 => Box::new(Kdop::<18>::from_points(blob(rng)).unwrap()),
        _ => Box::new(Kdop::<26>::from_points(blob(rng)).unwrap()),
    };
    (solid, c)
}

/// A random ray near `c`: sometimes with zeroed direction components, sometimes from a
/// point on an axis plane through the centre region (where slab planes may lie).
fn random_ray(rng: &mut Rng, c: Vec3, size: f32) -> (Ray, f32) {
    let mut origin = c + rng.vec(-3.0, 3.0) * size;
    let mut dir = rng.direction() * rng.log_uniform(1e-2, 1e2);
    match rng.below(6) {
        0 => dir[rng.below(3)] = 0.0,
        1 => {
            let keep = rng.below(3);
            dir = Vec3::ZERO;
            dir[keep] = if rng.unit() < 0.5 { -1.0 } else { 1.0 };
        }
        2 => dir = Vec3::ZERO,
        3 => origin[rng.below(3)] = c[rng.below(3)],
        _ => {}
    }
    // Aim at the volume half the time so that most rays hit.
    if rng.below(2) == 0 && dir != Vec3::ZERO {
        dir = (c + rng.vec(-1.0, 1.0) * size - origin) * rng.range(0.1, 2.0);
    }
    let max_t = match rng.below(3) {
        0 => f32::INFINITY,
        _ => rng.log_uniform(1e-2, 1e2),
    };
    (Ray::new(origin, dir), max_t)
}

fn check_hit(v: &dyn Solid, ray: &Ray, max_t: f32, hit: RayHit, case: usize) {
    let RayHit { t, normal } = hit;
    assert!(
        t.is_finite() && normal.is_finite(),
        "case {case}: NaN/inf {hit:?}"
    );
    assert!(
        (0.0..=max_t).contains(&t),
        "case {case}: t = {t} outside [0, {max_t}]"
    );
    if normal == Vec3::ZERO {
        assert_eq!(t, 0.0, "case {case}: zero normal at t = {t}");
        assert!(v.has(ray.origin), "case {case}: t = 0 from outside");
        return;
    }
    assert!(
        (normal.length() - 1.0).abs() < 1e-5,
        "case {case}: |n| = {}",
        normal.length()
    );
    assert!(
        !v.has(ray.origin),
        "case {case}: origin inside but t = {t} > 0"
    );
    let eps = 1e-3 * v.size();
    let p = ray.at(t);
    assert!(
        v.has(p - normal * eps),
        "case {case}: inward nudge of {p:?} is outside"
    );
    assert!(
        !v.has(p + normal * eps),
        "case {case}: outward nudge of {p:?} is inside"
    );
    let unit = ray.dir.normalize();
    // Backing up along the ray leaves the volume; the step keeps eps from the entry face
    // even for a grazing ray.
    let cos = normal.dot(unit).abs().max(1e-2);
    let before = p - unit * (eps / cos);
    assert!(
        !v.has(before),
        "case {case}: the ray was inside at {before:?} before its hit {hit:?} {ray:?}"
    );

    // Find the exit by casting back from well beyond the volume, then re-cast from just
    // past the exit: a ray leaving the volume must miss.
    let beyond = p + unit * (8.0 * v.size());
    let back = v
        .ray_cast(&Ray::new(beyond, -unit), f32::INFINITY)
        .unwrap_or_else(|| panic!("case {case}: the reverse ray missed"));
    let exit = beyond - unit * back.t;
    // Step far enough along the ray to be eps away from the exit face, so that f32
    // rounding of a grazing exit cannot leave the new origin on the surface.
    let cos = back.normal.dot(-unit).abs().max(1e-2);
    let leaving = Ray::new(exit + unit * (eps / cos), ray.dir);
    if !v.has(leaving.origin) {
        let again = v.ray_cast(&leaving, f32::INFINITY);
        assert!(
            again.is_none(),
            "case {case}: re-cast after exit {exit:?} hit {again:?}"
        );
    }
}

/// Points sampled along a missed ray are outside, except within a sliver of the surface.
fn check_miss(v: &dyn Solid, ray: &Ray, max_t: f32, case: usize) {
    let reach = if max_t.is_finite() { max_t } else { 1e3 };
    let eps = 1e-4 * v.size();
    for i in 0..=32 {
        let p = ray.at(reach * i as f32 / 32.0);
        if v.has(p) {
            // Tolerate only a grazing contact: stepping eps towards any side leaves.
            let grazing = Vec3::AXES
                .iter()
                .any(|&a| !v.has(p + a * eps) || !v.has(p - a * eps));
            assert!(grazing, "case {case}: missed ray passes through {p:?}");
        }
    }
}

#[test]
fn random_rays_never_nan_and_agree_with_contains_parry_242() {
    let mut rng = Rng::new(0x5EED_0242);
    let mut hits = [0usize; 8];
    for case in 0..80_000 {
        let kind = case % 8;
        let (v, c) = random_solid(&mut rng, kind);
        let (ray, max_t) = random_ray(&mut rng, c, v.size());
        match v.ray_cast(&ray, max_t) {
            Some(hit) => {
                hits[kind] += 1;
                check_hit(&*v, &ray, max_t, hit, case);
            }
            None => check_miss(&*v, &ray, max_t, case),
        }
    }
    // Every kind was hit often enough for the checks above to mean something.
    assert!(hits.iter().all(|&h| h > 1000), "hits per kind: {hits:?}");
}

/// The same hit from every volume that describes the same box: AABB, identity OBB and
/// the 6-DOP share one slab test, so their answers must be identical bit for bit.
#[test]
fn box_like_volumes_agree_exactly() {
    let mut rng = Rng::new(7);
    for _ in 0..20_000 {
        let c = rng.vec(-5.0, 5.0);
        let h = rng.vec(0.01, 3.0);
        let aabb = Aabb::from_center_half_extents(c, h).unwrap();
        let kdop = Kdop::<6>::from_points(aabb.corners()).unwrap();
        let (ray, max_t) = random_ray(&mut rng, c, h.max_element());
        let a = aabb.ray_cast(&ray, max_t);
        let k = kdop.ray_cast(&ray, max_t);
        assert_eq!(a, k, "{ray:?}");
        let o = Obb::from_aabb(&aabb).ray_cast(&ray, max_t);
        assert_eq!(a.is_some(), o.is_some(), "{ray:?}");
        if let (Some(a), Some(o)) = (a, o) {
            assert!((a.t - o.t).abs() <= 1e-4 * a.t.max(1.0), "{a:?} {o:?}");
        }
    }
}
