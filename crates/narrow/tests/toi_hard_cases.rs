//! Named hard cases of the time of impact: fast thin-object tunnelling (Box2D's bullet
//! and continuous samples), fast spins, starts in contact, sliding contact, extreme
//! scales and invalid input.

use glam::{Quat, Vec3};
use impact_narrow::contact::Shape;
use impact_narrow::distance::shape_distance;
use impact_narrow::toi::{
    time_of_impact, Sweep, ToiFailure, ToiOptions, ToiState, DEFAULT_SLOP_FRACTION,
};
use impact_narrow::{Capsule, Pose, Sphere};

fn ball(r: f32) -> Shape {
    Shape::Sphere(Sphere::new(Vec3::ZERO, r).unwrap())
}

fn finite(r: &impact_narrow::toi::ToiResult) -> bool {
    r.t.is_finite() && r.point.is_finite() && r.normal.is_finite() && r.distance.is_finite()
}

/// A `scale`-times 5 cm ball shot at `speed` for one 60 Hz step at a 10 cm thick wall
/// whose near face is at `x = scale`; the step would carry the ball well past the wall.
/// Returns the ball's penetration of the face at the time of impact and the slop.
fn ball_at_wall(speed: f32, scale: f32) -> (f32, f32) {
    let r = 0.05 * scale;
    let wall = Shape::cuboid(Vec3::new(0.05, 1.0, 1.0) * scale).unwrap();
    let wall_pose = Pose::from_translation(Vec3::new(1.05 * scale, 0.0, 0.0));
    let step = speed / 60.0 * scale;
    // Start so the wall sits in the middle of the step: a discrete test at either end
    // of the step sees nothing.
    let start = Vec3::new(1.05 * scale - 0.5 * step, 0.01 * scale, 0.0);
    let start = start.min(Vec3::new(scale - 2.0 * r, f32::INFINITY, f32::INFINITY));
    let shot = Sweep::linear(Pose::from_translation(start), Vec3::new(step, 0.0, 0.0));
    let still = Sweep::still(wall_pose);
    let end = shot.pose_at(1.0);
    if step > 2.0 * r + 0.1 * scale + 4.0 * r {
        let apart = shape_distance(&ball(r), &end, &wall, &wall_pose).unwrap();
        assert!(apart.distance > 0.0, "the end pose has passed the wall");
    }
    let hit = time_of_impact(&ball(r), &shot, &wall, &still, ToiOptions::default());
    assert_eq!(hit.state, ToiState::Hit, "speed {speed} scale {scale}");
    assert!(finite(&hit));
    assert!((hit.normal - Vec3::X).length() < 1e-5, "{:?}", hit.normal);
    let front = shot.pose_at(hit.t).translation.x + r;
    // Default slop: 0.5 % of the ball, the smaller shape.
    (front - scale, DEFAULT_SLOP_FRACTION * r)
}

#[test]
fn ball_5cm_at_10_100_1000_mps_stops_at_10cm_wall_box2d_bullet() {
    for speed in [10.0, 100.0, 1000.0] {
        let (penetration, slop) = ball_at_wall(speed, 1.0);
        // The core stops at r - slop within slop / 4: the ball dips into the face by
        // about the slop and is nowhere near the far face.
        assert!(
            (penetration - slop).abs() <= 0.25 * slop + 1e-6,
            "speed {speed}: penetration {penetration}, slop {slop}"
        );
    }
}

#[test]
fn ball_at_wall_tiny_and_huge_scales_1e_3_1e3() {
    for scale in [1e-3f32, 1e3] {
        for speed in [10.0, 1000.0] {
            let (penetration, slop) = ball_at_wall(speed, scale);
            // The same contact relative to size; f32 rounding of coordinates of the
            // size of the scene is the extra allowance.
            let rounding = 16.0 * f32::EPSILON * (1.1 + speed / 60.0) * scale;
            assert!(
                (penetration - slop).abs() <= 0.25 * slop + rounding,
                "scale {scale} speed {speed}: penetration {penetration}, slop {slop}"
            );
        }
    }
}

/// A 10 m capsule of radius 2 cm, its centre 2.5 m from a wall face, lying parallel to
/// the wall and turning at 50 rad/s about z (its -y end swings towards +x). That tip reaches the wall after turning by
/// asin((3.5 - target) / 5).
fn spinning_capsule(turn_time: f32) -> (impact_narrow::toi::ToiResult, Sweep, f32, f32) {
    let capsule = Shape::Capsule(
        Capsule::new(Vec3::new(0.0, -5.0, 0.0), Vec3::new(0.0, 5.0, 0.0), 0.02).unwrap(),
    );
    let wall = Shape::cuboid(Vec3::new(0.05, 20.0, 20.0)).unwrap();
    let wall_pose = Pose::from_translation(Vec3::new(6.05, 0.0, 0.0));
    let pose = Pose::from_translation(Vec3::new(2.5, 0.0, 0.0));
    let spin = Sweep::from_velocity(pose, Vec3::ZERO, Vec3::ZERO, Vec3::Z * 50.0, turn_time);
    let options = ToiOptions::default();
    let hit = time_of_impact(&capsule, &spin, &wall, &Sweep::still(wall_pose), options);
    // The slop rule: 0.5 % of the smaller bounding radius (the capsule's 5.02 m); the
    // radius is below the slop, so the core stops one slop from the face.
    let slop = DEFAULT_SLOP_FRACTION * 5.02;
    (hit, spin, slop, slop.max(0.02 - slop))
}

#[test]
fn thin_capsule_10m_spinning_50rad_s_next_to_wall_box2d_continuous() {
    // One 60 Hz step turns it by 0.83 rad; the tip meets the wall at about 0.77 rad.
    let (hit, spin, slop, target) = spinning_capsule(1.0 / 60.0);
    assert_eq!(hit.state, ToiState::Hit);
    assert!(finite(&hit));
    let pose = spin.pose_at(hit.t);
    let tip = pose.transform_point(Vec3::new(0.0, -5.0, 0.0));
    let gap = 6.0 - tip.x;
    assert!(
        (gap - target).abs() <= 0.25 * slop + 1e-4,
        "gap {gap}, target {target}"
    );
    let expected_t = ((3.5f32 - target) / 5.0).asin() / (50.0 / 60.0);
    assert!(
        (hit.t - expected_t).abs() < 2e-3,
        "t {} vs {expected_t}",
        hit.t
    );
}

#[test]
fn thin_capsule_full_turn_start_equals_end_pose_still_hits() {
    // A whole turn within the sweep: start and end poses are the same and clear of the
    // wall, which no test of the end poses can see.
    let (hit, spin, slop, target) = spinning_capsule(std::f32::consts::TAU / 50.0);
    let start = spin.pose_at(0.0);
    let end = spin.pose_at(1.0);
    assert!((start.translation - end.translation).length() < 1e-5);
    assert!(start.rotation.angle_between(end.rotation) < 1e-3);
    assert_eq!(hit.state, ToiState::Hit);
    let tip = spin
        .pose_at(hit.t)
        .transform_point(Vec3::new(0.0, -5.0, 0.0));
    assert!((6.0 - tip.x - target).abs() <= 0.25 * slop + 1e-4);
    let expected = ((3.5f32 - target) / 5.0).asin() / std::f32::consts::TAU;
    assert!((hit.t - expected).abs() < 2e-3, "t {} vs {expected}", hit.t);
}

#[test]
fn already_overlapping_at_start_ball_in_box_and_box_in_box() {
    let cube = Shape::cuboid(Vec3::splat(0.5)).unwrap();
    let inside = Sweep::linear(Pose::from_translation(Vec3::new(0.2, 0.0, 0.0)), Vec3::X);
    let r = time_of_impact(
        &ball(0.1),
        &inside,
        &cube,
        &Sweep::still(Pose::IDENTITY),
        ToiOptions::default(),
    );
    assert_eq!((r.state, r.t), (ToiState::Overlapping, 0.0));
    assert!(finite(&r));
    // Centre outside, surface 3 cm deep: more than the slop, so overlapping too.
    let deep = Sweep::linear(Pose::from_translation(Vec3::new(0.57, 0.0, 0.0)), Vec3::X);
    let r = time_of_impact(
        &ball(0.1),
        &deep,
        &cube,
        &Sweep::still(Pose::IDENTITY),
        ToiOptions::default(),
    );
    assert_eq!(r.state, ToiState::Overlapping);
    // Two boxes interpenetrating (GJK finds the origin inside the Minkowski difference).
    let turned = Pose::new(Vec3::new(0.6, 0.3, 0.0), Quat::from_rotation_z(0.7)).unwrap();
    let r = time_of_impact(
        &cube,
        &Sweep::linear(turned, Vec3::Y),
        &cube,
        &Sweep::still(Pose::IDENTITY),
        ToiOptions::default(),
    );
    assert_eq!((r.state, r.t), (ToiState::Overlapping, 0.0));
    assert!(finite(&r));
}

#[test]
fn parallel_sliding_never_hits_box_on_ground_and_capsule_along_wall() {
    // A box sliding fast 1 cm above a ground box and 1 cm above a ground plane.
    let cube = Shape::cuboid(Vec3::splat(0.5)).unwrap();
    let ground = Shape::cuboid(Vec3::new(100.0, 100.0, 0.5)).unwrap();
    let plane = Shape::plane(Vec3::Z, 0.5).unwrap();
    let above = Pose::from_translation(Vec3::new(-50.0, 0.0, 1.01));
    let slide = Sweep::linear(above, Vec3::new(100.0, 3.0, 0.0));
    for floor in [&ground, &plane] {
        let r = time_of_impact(
            &cube,
            &slide,
            floor,
            &Sweep::still(Pose::IDENTITY),
            ToiOptions::default(),
        );
        assert_eq!(r.state, ToiState::Separated);
        assert_eq!(r.t, 1.0);
        assert!(finite(&r));
    }
    // A capsule lying along a wall, 1 cm off it, sliding along it.
    let capsule = Shape::Capsule(
        Capsule::new(Vec3::new(0.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0), 0.1).unwrap(),
    );
    let wall = Shape::cuboid(Vec3::new(0.05, 100.0, 100.0)).unwrap();
    let along = Sweep::linear(
        Pose::from_translation(Vec3::new(-0.16, -40.0, 0.0)),
        Vec3::new(0.0, 80.0, 5.0),
    );
    let r = time_of_impact(
        &capsule,
        &along,
        &wall,
        &Sweep::still(Pose::IDENTITY),
        ToiOptions::default(),
    );
    assert_eq!(r.state, ToiState::Separated);
}

#[test]
fn moving_apart_from_contact_reports_a_hit_at_zero_box2d_touching() {
    // Box2D reports shapes within the target at t = 0 as a hit at 0; the solver then
    // separates them.
    let cube = Shape::cuboid(Vec3::splat(0.5)).unwrap();
    let slop = DEFAULT_SLOP_FRACTION * 0.75f32.sqrt();
    let touching = Pose::from_translation(Vec3::new(1.0 + slop, 0.0, 0.0));
    let r = time_of_impact(
        &cube,
        &Sweep::linear(touching, Vec3::X),
        &cube,
        &Sweep::still(Pose::IDENTITY),
        ToiOptions::default(),
    );
    assert_eq!((r.state, r.t), (ToiState::Hit, 0.0));
    assert!((r.normal + Vec3::X).length() < 1e-5);
}

#[test]
fn nan_and_infinite_poses_fail_typed_never_nan() {
    let cube = Shape::cuboid(Vec3::splat(0.5)).unwrap();
    let good = Sweep::linear(Pose::from_translation(Vec3::new(3.0, 0.0, 0.0)), -Vec3::X);
    let nan_pose = Pose {
        translation: Vec3::new(f32::NAN, 0.0, 0.0),
        rotation: Quat::IDENTITY,
    };
    let zero_rotation = Pose {
        translation: Vec3::ZERO,
        rotation: Quat::from_xyzw(0.0, 0.0, 0.0, 0.0),
    };
    let nan_rotation = Pose {
        translation: Vec3::ZERO,
        rotation: Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0),
    };
    let bad = [
        Sweep::still(nan_pose),
        Sweep::still(zero_rotation),
        Sweep::still(nan_rotation),
        Sweep::linear(Pose::IDENTITY, Vec3::new(f32::INFINITY, 0.0, 0.0)),
        Sweep::from_velocity(Pose::IDENTITY, Vec3::ZERO, Vec3::X, Vec3::NAN, 1.0),
        Sweep {
            local_center: Vec3::NAN,
            ..Sweep::still(Pose::IDENTITY)
        },
    ];
    for sweep in bad {
        for (sa, sb) in [(sweep, good), (good, sweep)] {
            let r = time_of_impact(&cube, &sa, &ball(0.1), &sb, ToiOptions::default());
            assert_eq!(r.state, ToiState::Failed(ToiFailure::InvalidInput));
            assert!(finite(&r), "{r:?}");
        }
    }
    // A shape built by hand with NaN extents, and a NaN slop.
    let nan_box = Shape::Box {
        half_extents: Vec3::NAN,
    };
    let r = time_of_impact(
        &nan_box,
        &good,
        &cube,
        &Sweep::still(Pose::IDENTITY),
        ToiOptions::default(),
    );
    assert_eq!(r.state, ToiState::Failed(ToiFailure::InvalidInput));
    let options = ToiOptions {
        linear_slop: Some(f32::NAN),
        ..ToiOptions::default()
    };
    let r = time_of_impact(&cube, &good, &cube, &Sweep::still(Pose::IDENTITY), options);
    assert_eq!(r.state, ToiState::Failed(ToiFailure::InvalidInput));
    assert!(shape_distance(&cube, &nan_pose, &cube, &Pose::IDENTITY).is_err());
}

#[test]
fn iteration_cap_answers_the_last_safe_time() {
    // A fast spin needs many steps; with a cap of 2 the query fails, and the time it
    // answers is still one before any contact.
    let (full, spin, _, _) = spinning_capsule(1.0 / 60.0);
    let capsule = Shape::Capsule(
        Capsule::new(Vec3::new(0.0, -5.0, 0.0), Vec3::new(0.0, 5.0, 0.0), 0.02).unwrap(),
    );
    let wall = Shape::cuboid(Vec3::new(0.05, 20.0, 20.0)).unwrap();
    let wall_pose = Pose::from_translation(Vec3::new(6.05, 0.0, 0.0));
    let options = ToiOptions {
        max_iterations: 2,
        ..ToiOptions::default()
    };
    let r = time_of_impact(&capsule, &spin, &wall, &Sweep::still(wall_pose), options);
    assert_eq!(r.state, ToiState::Failed(ToiFailure::OutOfIterations));
    assert!(r.t < full.t && r.t > 0.0);
    assert!(r.distance > 0.0);
}

#[test]
fn invalid_input_of_the_closed_forms_fails_typed_sphere_sphere_and_plane_pairs() {
    // Sphere–sphere and a plane against a shape are answered without the general path;
    // bad input must still answer the general path's typed error, never a number.
    let plane = Shape::plane(Vec3::Y, 0.0).unwrap();
    let capsule = Shape::Capsule(
        Capsule::new(Vec3::new(0.0, -0.5, 0.0), Vec3::new(0.0, 0.5, 0.0), 0.1).unwrap(),
    );
    let cube = Shape::cuboid(Vec3::splat(0.5)).unwrap();
    let good = Sweep::linear(
        Pose::from_translation(Vec3::new(0.0, 3.0, 0.0)),
        -Vec3::Y * 4.0,
    );
    let other = Sweep::still(Pose::from_translation(Vec3::new(0.0, 0.5, 0.0)));
    let pose = |translation: Vec3, rotation: Quat| Pose {
        translation,
        rotation,
    };
    let bad = [
        Sweep::still(pose(Vec3::new(f32::NAN, 3.0, 0.0), Quat::IDENTITY)),
        Sweep::still(pose(Vec3::new(0.0, f32::INFINITY, 0.0), Quat::IDENTITY)),
        Sweep::still(pose(Vec3::Y * 3.0, Quat::from_xyzw(0.0, 0.0, 0.0, 0.0))),
        Sweep::still(pose(
            Vec3::Y * 3.0,
            Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0),
        )),
        Sweep::still(pose(Vec3::Y * 3.0, Quat::from_xyzw(0.0, 0.0, 0.0, 1.1))),
        Sweep::linear(Pose::IDENTITY, Vec3::new(0.0, f32::NEG_INFINITY, 0.0)),
        Sweep::from_velocity(Pose::IDENTITY, Vec3::ZERO, Vec3::Y, Vec3::NAN, 1.0),
        Sweep {
            local_center: Vec3::NAN,
            ..good
        },
    ];
    let invalid = |r: impact_narrow::toi::ToiResult| {
        assert_eq!(r.state, ToiState::Failed(ToiFailure::InvalidInput), "{r:?}");
        assert!(finite(&r), "{r:?}");
    };
    for sweep in bad {
        for (sa, sb) in [(sweep, other), (other, sweep)] {
            invalid(time_of_impact(
                &ball(0.1),
                &sa,
                &ball(0.2),
                &sb,
                ToiOptions::default(),
            ));
        }
        for shape in [ball(0.1), capsule.clone(), cube.clone()] {
            let options = ToiOptions::default();
            invalid(time_of_impact(&plane, &other, &shape, &sweep, options));
            invalid(time_of_impact(&shape, &sweep, &plane, &other, options));
        }
    }
    // Shapes built by hand with a NaN radius or centre, and bad options.
    let nan_radius = Shape::Sphere(Sphere {
        center: Vec3::ZERO,
        radius: f32::NAN,
    });
    let nan_centre = Shape::Sphere(Sphere {
        center: Vec3::NAN,
        radius: 0.1,
    });
    for shape in [&nan_radius, &nan_centre] {
        invalid(time_of_impact(
            shape,
            &good,
            &ball(0.1),
            &other,
            ToiOptions::default(),
        ));
        invalid(time_of_impact(
            &plane,
            &other,
            shape,
            &good,
            ToiOptions::default(),
        ));
    }
    let nan_plane = Shape::Plane {
        normal: Vec3::NAN,
        offset: 0.0,
    };
    invalid(time_of_impact(
        &nan_plane,
        &other,
        &cube,
        &good,
        ToiOptions::default(),
    ));
    for options in [
        ToiOptions {
            linear_slop: Some(f32::NAN),
            ..ToiOptions::default()
        },
        ToiOptions {
            linear_slop: Some(f32::INFINITY),
            ..ToiOptions::default()
        },
        ToiOptions {
            linear_slop: Some(-1.0),
            ..ToiOptions::default()
        },
        ToiOptions {
            t_max: f32::NAN,
            ..ToiOptions::default()
        },
    ] {
        invalid(time_of_impact(
            &ball(0.1),
            &good,
            &ball(0.2),
            &other,
            options,
        ));
        invalid(time_of_impact(&plane, &other, &capsule, &good, options));
    }
}

#[test]
fn plane_sweep_is_not_read_so_a_nan_one_changes_nothing() {
    // A plane is static: whatever its sweep says, the answer is the still plane's.
    let plane = Shape::plane(Vec3::Y, 0.0).unwrap();
    let shot = Sweep::linear(
        Pose::from_translation(Vec3::new(0.0, 3.0, 0.0)),
        -Vec3::Y * 4.0,
    );
    let still = Sweep::still(Pose::IDENTITY);
    let nan = Sweep::from_velocity(
        Pose {
            translation: Vec3::NAN,
            rotation: Quat::from_xyzw(0.0, 0.0, 0.0, 0.0),
        },
        Vec3::NAN,
        Vec3::NAN,
        Vec3::NAN,
        1.0,
    );
    for shape in [ball(0.1), Shape::cuboid(Vec3::splat(0.5)).unwrap()] {
        let expected = time_of_impact(&plane, &still, &shape, &shot, ToiOptions::default());
        assert_eq!(expected.state, ToiState::Hit);
        let r = time_of_impact(&plane, &nan, &shape, &shot, ToiOptions::default());
        assert_eq!(r, expected);
        let flipped = time_of_impact(&shape, &shot, &plane, &nan, ToiOptions::default());
        assert_eq!((flipped.state, flipped.t), (expected.state, expected.t));
        assert_eq!(flipped.normal, -expected.normal);
    }
}

#[test]
fn slop_floor_of_small_spheres_far_from_the_origin_box2d_linear_slop() {
    // The default slop is a fraction of the smaller radius (Box2D's `b2_linearSlop` on
    // a 1 m body) but never under a few ulps of the coordinates the sweeps reach: a
    // 1 mm ball 10 km from the origin takes the ulp floor, and a point (radius 0) its
    // partner's size. Both answer exactly as with that slop given explicitly.
    let far = 1.0e4;
    let cases = [(1.0e-3, 2.0e-3, far), (0.0, 0.2, 3.0), (0.3, 0.1, 3.0)];
    for (ra, rb, x) in cases {
        let shot = Sweep::linear(
            Pose::from_translation(Vec3::new(x, 0.0, 0.0)),
            Vec3::new(2.0, 0.0, 0.0),
        );
        let still = Sweep::still(Pose::from_translation(Vec3::new(x + 1.0, 0.0, 0.0)));
        let (a, b) = (ball(ra), ball(rb));
        let default = time_of_impact(&a, &shot, &b, &still, ToiOptions::default());
        let size = if ra > 0.0 { ra.min(rb) } else { rb };
        // The furthest coordinate a sweep reaches: the shot's start plus its travel.
        let reach = x + 2.0;
        let slop = (DEFAULT_SLOP_FRACTION * size).max(32.0 * f32::EPSILON * reach.max(size));
        let given = ToiOptions {
            linear_slop: Some(slop),
            ..ToiOptions::default()
        };
        let explicit = time_of_impact(&a, &shot, &b, &still, given);
        assert_eq!(default.state, ToiState::Hit, "{ra} {rb} {x}");
        assert_eq!(default, explicit, "{ra} {rb} {x}");
        // The centres end `target` apart: ra + rb - slop, or the slop for a point.
        let gap = (x + 1.0) - (x + 2.0 * default.t);
        let target = (ra + rb - slop).max(slop);
        assert!((gap - target).abs() <= slop, "{gap} {target} {slop}");
    }
}
