//! World queries against a brute-force scan over every body, on seeded worlds of mixed
//! shapes (spheres, capsules, boxes, k-DOPs, a ground plane) under every broad phase,
//! after the world has stepped, bodies were removed and teleported; and the named hard
//! cases.

use glam::{Quat, Vec3};
use impact_narrow::contact::Shape;
use impact_narrow::distance::shape_distance;
use impact_narrow::overlap::shapes_overlap;
use impact_narrow::toi::{time_of_impact, Sweep, ToiOptions, ToiState};
use impact_narrow::{Pose, Ray, Sphere};
use impact_sim::scene::{BodyKind, Scene};
use impact_sim::{BodyId, CollisionGroups, QueryFilter, RayHit, World};
use impact_testkit::shapes::{random_shape, Kind};
use impact_testkit::Rng;

const BROAD_PHASES: [&str; 4] = [
    "BruteForce",
    "SweepAndPrune",
    "UniformGrid(1.0)",
    "DynamicBvh",
];

/// A heap of `count` mixed bodies and a rain of k-DOPs over a ground plane, stepped
/// `steps` times, then a few removed and a few teleported (so the queries see boxes set
/// since the last pair pass too).
fn world(broad: &str, count: u32, steps: u32, seed: u64) -> World {
    let text = format!(
        r#"Scene(dt: 0.016666668, steps: 1, broad_phase: {broad},
        effects: [Gravity(0.0, -9.81, 0.0), Contact()],
        bodies: [Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0), kind: Static)],
        generators: [
            Heap(count: {count}, origin: (0.0, 0.5, 0.0), columns: (8, 8), size: (0.2, 1.2), density: (200.0, 2000.0), seed: {seed}),
            Rain(body: Body(shape: Kdop(slabs: [-0.3, 0.3, -0.2, 0.2, -0.3, 0.3, -0.4, 0.4, -0.4, 0.4, -0.4, 0.4, -0.4, 0.4])),
                 count: 20, min: (-4.0, 1.0, -4.0), max: (4.0, 6.0, 4.0), seed: {seed}, random_rotation: true),
        ])"#
    );
    let scene = Scene::from_ron_str(&text, "queries").unwrap();
    let mut world = World::from_scene(&scene).unwrap();
    for _ in 0..steps {
        world.step().unwrap();
    }
    let mut rng = Rng::new(seed ^ 0x5eed);
    let ids: Vec<BodyId> = world.bodies().map(|(id, _)| id).collect();
    for _ in 0..5 {
        world
            .remove_body(ids[1 + rng.below(ids.len() - 1)])
            .unwrap();
    }
    for _ in 0..5 {
        let id = ids[1 + rng.below(ids.len() - 1)];
        world.set_pose(id, rng.pose(5.0)).unwrap();
    }
    world
}

fn brute_ray_all(world: &World, ray: &Ray, max_t: f32, filter: &QueryFilter) -> Vec<RayHit> {
    let mut hits: Vec<RayHit> = world
        .bodies()
        .filter(|(id, b)| filter.sees(*id, b))
        .filter_map(|(id, b)| {
            let h = b.shape().ray_cast(&b.pose(), ray, max_t)?;
            Some(RayHit {
                body: id,
                point: ray.at(h.t),
                normal: h.normal,
                t: h.t,
            })
        })
        .collect();
    hits.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.body.cmp(&b.body)));
    hits
}

fn random_ray(rng: &mut Rng, world: &World, ids: &[BodyId]) -> (Ray, f32) {
    let origin = rng.vec_in(6.0) + Vec3::Y * 3.0;
    let dir = if rng.below(2) == 0 {
        // Aimed at a body's centre: most of these hit.
        let target = world
            .body(ids[rng.below(ids.len())])
            .unwrap()
            .pose()
            .translation;
        (target - origin).normalize_or(Vec3::X)
    } else if rng.below(4) == 0 {
        Vec3::AXES[rng.below(3)] * if rng.below(2) == 0 { 1.0 } else { -1.0 }
    } else {
        rng.direction()
    };
    let max_t = if rng.below(3) == 0 {
        rng.range(0.0, 8.0)
    } else {
        f32::INFINITY
    };
    (Ray::new(origin, dir), max_t)
}

/// Two filters besides the default: an exclude list and a predicate.
fn check_rays(world: &World, rng: &mut Rng, n: usize, what: &str) -> usize {
    let ids: Vec<BodyId> = world.bodies().map(|(id, _)| id).collect();
    let exclude = [ids[1], ids[2], ids[3]];
    let dynamic_only = |_: BodyId, b: &impact_sim::Body| b.kind() == BodyKind::Dynamic;
    let filters = [
        QueryFilter::default(),
        QueryFilter {
            exclude: &exclude,
            ..QueryFilter::default()
        },
        QueryFilter {
            predicate: Some(&dynamic_only),
            ..QueryFilter::default()
        },
    ];
    let mut all = Vec::with_capacity(64);
    let mut hits = 0;
    for i in 0..n {
        let (ray, max_t) = random_ray(rng, world, &ids);
        let filter = &filters[i % filters.len()];
        let want = brute_ray_all(world, &ray, max_t, filter);
        let first = world.cast_ray(&ray, max_t, filter);
        assert_eq!(
            first,
            want.first().copied(),
            "{what}: first hit of {ray:?} to {max_t}"
        );
        world.cast_ray_all(&ray, max_t, filter, &mut all);
        assert_eq!(all, want, "{what}: all hits of {ray:?} to {max_t}");
        hits += want.len();
    }
    hits
}

fn check_overlaps(world: &World, rng: &mut Rng, n: usize, what: &str) -> usize {
    let kinds = [Kind::Sphere, Kind::Capsule, Kind::Box, Kind::Convex];
    let mut got = Vec::new();
    let mut found = 0;
    for i in 0..n {
        let (shape, _) = random_shape(rng, kinds[i % kinds.len()]);
        let pose = Pose::new(
            rng.vec_in(4.0) + Vec3::Y * rng.range(-0.5, 3.0),
            rng.rotation(),
        )
        .unwrap();
        world.overlap_shape(&shape, &pose, &QueryFilter::default(), &mut got);
        let want: Vec<BodyId> = world
            .bodies()
            .filter(|(_, b)| shapes_overlap(&shape, &pose, b.shape(), &b.pose()))
            .map(|(id, _)| id)
            .collect();
        assert_eq!(got, want, "{what}: overlap of {shape:?} at {pose:?}");
        found += want.len();
    }
    found
}

fn check_casts(world: &World, rng: &mut Rng, n: usize, what: &str) -> usize {
    let kinds = [Kind::Sphere, Kind::Capsule, Kind::Box, Kind::Convex];
    let mut hits = 0;
    for i in 0..n {
        let (shape, _) = random_shape(rng, kinds[i % kinds.len()]);
        let pose = Pose::new(rng.vec_in(5.0) + Vec3::Y * 4.0, rng.rotation()).unwrap();
        let translation = rng.direction() * rng.range(1.0, 8.0) - Vec3::Y * 3.0;
        let max_t = rng.range(0.2, 1.5);
        let got = world.cast_shape(&shape, &pose, translation, max_t, &QueryFilter::default());
        // Brute force: the full cast against every body, the earliest (t, handle).
        let want = world
            .bodies()
            .filter_map(|(id, b)| {
                let toi = time_of_impact(
                    &shape,
                    &Sweep::linear(pose, translation * max_t),
                    b.shape(),
                    &Sweep::still(b.pose()),
                    ToiOptions::default(),
                );
                (toi.state != ToiState::Separated).then_some((toi.t * max_t, id))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        match (got, want) {
            (None, None) => {}
            (Some(g), Some((t, id))) => {
                hits += 1;
                // The world casts each body only up to the best time so far, which can
                // end conservative advancement a step differently: equal up to the
                // advancement's tolerance (a quarter of the slop, 0.5 % of the size).
                assert!(
                    (g.t - t).abs() <= 2e-3 * max_t.max(1.0),
                    "{what}: {g:?} vs {t} on {id:?}"
                );
                if g.body != id {
                    let other = world
                        .bodies()
                        .find(|(b, _)| *b == g.body)
                        .map(|(_, b)| b)
                        .unwrap();
                    let d = shape_distance(
                        &shape,
                        &Pose::from_translation(pose.translation + translation * g.t)
                            .mul_pose(&Pose::new(Vec3::ZERO, pose.rotation).unwrap()),
                        other.shape(),
                        &other.pose(),
                    )
                    .unwrap();
                    assert!(d.distance < 0.02, "{what}: {g:?} vs {t} on {id:?}: {d:?}");
                }
            }
            (g, w) => panic!(
                "{what}: cast of {shape:?} from {pose:?} along {translation}: {g:?} vs {w:?}"
            ),
        }
    }
    hits
}

#[test]
fn queries_equal_brute_force_under_every_broad_phase() {
    for (k, broad) in BROAD_PHASES.iter().enumerate() {
        for (seed, steps) in [(1u64, 0u32), (2, 40)] {
            let world = world(broad, 300, steps, seed);
            let what = format!("{broad}, seed {seed}, {steps} steps");
            let mut rng = Rng::new(100 * seed + k as u64);
            let ray_hits = check_rays(&world, &mut rng, 1500, &what);
            let overlaps = check_overlaps(&world, &mut rng, 300, &what);
            let casts = check_casts(&world, &mut rng, 120, &what);
            assert!(
                ray_hits > 1000 && overlaps > 100 && casts > 40,
                "{what}: {ray_hits} ray hits, {overlaps} overlaps, {casts} casts"
            );
        }
    }
}

#[test]
fn closest_points_are_the_shapes_distance_and_dead_handles_have_none() {
    let mut world = world("DynamicBvh", 60, 10, 3);
    let ids: Vec<BodyId> = world.bodies().map(|(id, _)| id).collect();
    for w in ids.windows(2) {
        let (a, b) = (world.body(w[0]).unwrap(), world.body(w[1]).unwrap());
        let want = shape_distance(a.shape(), &a.pose(), b.shape(), &b.pose()).unwrap();
        assert_eq!(world.closest_points(w[0], w[1]), Some(want));
    }
    world.remove_body(ids[5]).unwrap();
    assert_eq!(world.closest_points(ids[5], ids[6]), None);
    assert_eq!(world.closest_points(ids[6], ids[5]), None);
}

fn two_body_world(bodies: &str) -> World {
    let text = format!("Scene(dt: 0.01, steps: 1, broad_phase: DynamicBvh, bodies: [{bodies}])");
    World::from_scene(&Scene::from_ron_str(&text, "hard case").unwrap()).unwrap()
}

/// A ray starting inside a body reports it at `t = 0`, point at the origin, zero normal
/// (the solid convention of Box2D's and parry's `solid = true` casts).
#[test]
fn ray_starting_inside_a_body_hits_at_t0_parry_solid_cast() {
    let world = two_body_world("Body(shape: Box(half_extents: (1.0, 1.0, 1.0)), kind: Static)");
    let ray = Ray::new(Vec3::new(0.2, 0.3, 0.0), Vec3::X);
    let hit = world.cast_ray(&ray, 10.0, &QueryFilter::default()).unwrap();
    assert_eq!(
        (hit.t, hit.normal, hit.point),
        (0.0, Vec3::ZERO, ray.origin)
    );
}

/// A ray along a box face (in its plane) hits it at entry: the closed slab, as in
/// Box2D's `b2AABB_RayCast` boundary case; just outside the plane it misses.
#[test]
fn ray_parallel_to_a_box_face_box2d_boundary() {
    let world = two_body_world(
        "Body(shape: Box(half_extents: (1.0, 1.0, 1.0)), position: (5.0, 0.0, 0.0), kind: Static)",
    );
    let on_face = Ray::new(Vec3::new(0.0, 1.0, 0.0), Vec3::X);
    let hit = world
        .cast_ray(&on_face, 10.0, &QueryFilter::default())
        .unwrap();
    assert_eq!(hit.t, 4.0);
    assert_eq!(hit.normal, -Vec3::X);
    let above = Ray::new(Vec3::new(0.0, 1.0 + 1e-5, 0.0), Vec3::X);
    assert!(world
        .cast_ray(&above, 10.0, &QueryFilter::default())
        .is_none());
}

/// Rays passing a sphere tangentially: a hair inside the radius hits near the tangent
/// point, a hair outside misses (the stable root of Ray Tracing Gems ch. 7).
#[test]
fn ray_grazing_a_sphere_ray_tracing_gems_7() {
    let world = two_body_world(
        "Body(shape: Sphere(radius: 0.5), position: (100.0, 0.0, 0.0), kind: Static)",
    );
    let inside = Ray::new(Vec3::new(0.0, 0.5 - 1e-4, 0.0), Vec3::X);
    let hit = world
        .cast_ray(&inside, 200.0, &QueryFilter::default())
        .unwrap();
    assert!((hit.t - 100.0).abs() < 0.02, "{hit:?}");
    assert!(hit.normal.y > 0.97, "{hit:?}");
    let outside = Ray::new(Vec3::new(0.0, 0.5 + 1e-4, 0.0), Vec3::X);
    assert!(world
        .cast_ray(&outside, 200.0, &QueryFilter::default())
        .is_none());
}

/// A k-DOP body is picked on its cut corner, and a plane body from above and along its
/// surface (the two shapes a scan over bodies could not ray-pick).
#[test]
fn kdop_and_plane_picking() {
    let world = two_body_world(
        "Body(shape: Kdop(slabs: [-1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -3.0, 2.0, -3.0, 3.0, -3.0, 3.0, -3.0, 3.0]), position: (0.0, 5.0, 0.0), kind: Static),
         Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0), kind: Static)",
    );
    // Down the (+,+,+) diagonal through the body centre: the cut x + y + z <= 2.
    let centre = Vec3::new(0.0, 5.0, 0.0);
    let ray = Ray::new(centre + Vec3::splat(3.0), -Vec3::ONE);
    let hit = world.cast_ray(&ray, 10.0, &QueryFilter::default()).unwrap();
    assert_eq!(hit.body, world.handle(0).unwrap());
    assert!((hit.t - 7.0 / 3.0).abs() < 1e-5, "{hit:?}");
    assert!(
        (hit.normal - Vec3::ONE.normalize()).length() < 1e-5,
        "{hit:?}"
    );
    // Straight down beside the k-DOP: the plane at y = 0.
    let down = Ray::new(Vec3::new(3.0, 2.0, 0.0), -Vec3::Y);
    let hit = world
        .cast_ray(&down, 10.0, &QueryFilter::default())
        .unwrap();
    assert_eq!(
        (hit.body, hit.t, hit.normal),
        (world.handle(1).unwrap(), 2.0, Vec3::Y)
    );
    // Along the plane's surface: inside the closed half-space from the start.
    let along = Ray::new(Vec3::new(3.0, 0.0, 0.0), Vec3::X);
    let hit = world
        .cast_ray(&along, 10.0, &QueryFilter::default())
        .unwrap();
    assert_eq!((hit.body, hit.t), (world.handle(1).unwrap(), 0.0));
}

#[test]
fn filter_groups_exclude_and_predicate_hide_bodies() {
    let world = two_body_world(
        "Body(shape: Sphere(radius: 0.5), position: (2.0, 0.0, 0.0), kind: Static),
         Body(shape: Sphere(radius: 0.5), position: (4.0, 0.0, 0.0), kind: Static)",
    );
    let ray = Ray::new(Vec3::ZERO, Vec3::X);
    let first = |f: &QueryFilter| world.cast_ray(&ray, 10.0, f).map(|h| h.body);
    assert_eq!(
        first(&QueryFilter::default()),
        Some(world.handle(0).unwrap())
    );
    let exclude = [world.handle(0).unwrap()];
    assert_eq!(
        first(&QueryFilter {
            exclude: &exclude,
            ..Default::default()
        }),
        Some(world.handle(1).unwrap())
    );
    let far_only = |_: BodyId, b: &impact_sim::Body| b.pose().translation.x > 3.0;
    assert_eq!(
        first(&QueryFilter {
            predicate: Some(&far_only),
            ..Default::default()
        }),
        Some(world.handle(1).unwrap())
    );
    // A query belonging to no group sees no body.
    let none = QueryFilter {
        groups: CollisionGroups::new(0, u32::MAX),
        ..Default::default()
    };
    assert_eq!(first(&none), None);
    let mut out = Vec::new();
    let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 3.6).unwrap());
    world.overlap_shape(&ball, &Pose::IDENTITY, &none, &mut out);
    assert!(out.is_empty());
    world.overlap_shape(&ball, &Pose::IDENTITY, &QueryFilter::default(), &mut out);
    assert_eq!(
        out,
        vec![world.handle(0).unwrap(), world.handle(1).unwrap()]
    );
}

/// A ball cast at a wall stops at its face; one starting inside hits at t = 0; a cast
/// that stops short misses.
#[test]
fn shape_cast_stops_at_the_wall_face() {
    let world = two_body_world(
        "Body(shape: Box(half_extents: (0.05, 2.0, 2.0)), position: (5.0, 0.0, 0.0), kind: Static)",
    );
    let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.25).unwrap());
    let f = QueryFilter::default();
    let hit = world
        .cast_shape(&ball, &Pose::IDENTITY, Vec3::X * 10.0, 1.0, &f)
        .unwrap();
    let front = 10.0 * hit.t + 0.25;
    assert!((front - 4.95).abs() < 3e-3, "{hit:?}");
    assert!((hit.normal + Vec3::X).length() < 1e-4, "{hit:?}");
    assert!(world
        .cast_shape(&ball, &Pose::IDENTITY, Vec3::X * 10.0, 0.4, &f)
        .is_none());
    let inside = Pose::from_translation(Vec3::new(5.0, 0.0, 0.0));
    assert_eq!(
        world
            .cast_shape(&ball, &inside, Vec3::X, 1.0, &f)
            .unwrap()
            .t,
        0.0
    );
    // The same cast with the rotation of the cast shape mattering: a long box turned
    // side-on reaches the wall earlier.
    let plank = Shape::cuboid(Vec3::new(1.0, 0.1, 0.1)).unwrap();
    let along = world
        .cast_shape(&plank, &Pose::IDENTITY, Vec3::X * 10.0, 1.0, &f)
        .unwrap();
    let across = Pose::new(
        Vec3::ZERO,
        Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
    )
    .unwrap();
    let side = world
        .cast_shape(&plank, &across, Vec3::X * 10.0, 1.0, &f)
        .unwrap();
    assert!(along.t < side.t, "{along:?} vs {side:?}");
}

#[test]
fn non_finite_queries_hit_nothing() {
    let world = two_body_world("Body(shape: Sphere(radius: 0.5), kind: Static)");
    let f = QueryFilter::default();
    assert!(world
        .cast_ray(&Ray::new(Vec3::NAN, Vec3::X), 1.0, &f)
        .is_none());
    assert!(world
        .cast_ray(&Ray::new(Vec3::X * -2.0, Vec3::X), f32::NAN, &f)
        .is_none());
    let ball = Shape::Sphere(Sphere::new(Vec3::ZERO, 0.5).unwrap());
    let bad = Pose {
        translation: Vec3::NAN,
        rotation: Quat::IDENTITY,
    };
    assert!(world.cast_shape(&ball, &bad, Vec3::X, 1.0, &f).is_none());
    assert!(world
        .cast_shape(&ball, &Pose::IDENTITY, Vec3::INFINITY, 1.0, &f)
        .is_none());
    let mut out = vec![world.handle(0).unwrap()];
    world.overlap_shape(&ball, &bad, &f, &mut out);
    assert!(out.is_empty());
}
