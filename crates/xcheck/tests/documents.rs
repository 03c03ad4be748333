//! Reading, validating and round-tripping the xcheck documents; detect and export on
//! small scenes whose answers are known in closed form.

use glam::{Quat, Vec3};
use impact_narrow::contact::{contact, Shape};
use impact_narrow::{Capsule, Kdop, Pose, Sphere};
use impact_xcheck::{
    compare, detect, export, Tolerances, XcheckError, XcheckResult, XcheckScene, GROUND,
};
use std::sync::Arc;

fn scene(bodies: &str, frames: &str) -> String {
    format!(
        r#"{{"format": "xcheck-scene/1", "ground": {{"normal": [0, 0, 1], "offset": 0}},
            "bodies": {bodies}, "frames": {frames}}}"#
    )
}

const BALL: &str = r#"[{"name": "ball", "shape": {"type": "sphere", "radius": 0.5}}]"#;

#[test]
fn wrong_format_tag_is_rejected() {
    let text = scene(BALL, "[]").replace("xcheck-scene/1", "xcheck-scene/2");
    let err = XcheckScene::from_json(&text).unwrap_err();
    assert!(matches!(err, XcheckError::Format { .. }), "{err}");
    assert!(err.to_string().contains("xcheck-scene/2"));
}

#[test]
fn frame_with_wrong_number_of_poses_is_rejected() {
    let two = "[[[0, 0, 1, 1, 0, 0, 0], [0, 0, 2, 1, 0, 0, 0]]]";
    let err = XcheckScene::from_json(&scene(BALL, two)).unwrap_err();
    assert!(
        matches!(
            err,
            XcheckError::FrameLength {
                frame: 0,
                poses: 2,
                bodies: 1
            }
        ),
        "{err}"
    );
}

#[test]
fn pose_of_six_numbers_is_a_json_error() {
    let err = XcheckScene::from_json(&scene(BALL, "[[[0, 0, 1, 1, 0, 0]]]")).unwrap_err();
    assert!(matches!(err, XcheckError::Json(_)), "{err}");
}

#[test]
fn zero_quaternion_and_bad_shapes_are_rejected() {
    let err = XcheckScene::from_json(&scene(BALL, "[[[0, 0, 1, 0, 0, 0, 0]]]")).unwrap_err();
    assert!(
        matches!(
            err,
            XcheckError::Pose {
                frame: 0,
                body: 0,
                ..
            }
        ),
        "{err}"
    );
    for bad in [
        r#"[{"shape": {"type": "sphere", "radius": -1}}]"#,
        r#"[{"shape": {"type": "box", "half_extents": [1, 0, 1]}}]"#,
        r#"[{"shape": {"type": "convex", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}}]"#,
        r#"[{"shape": {"type": "cone", "radius": 1}}]"#,
        r#"[{"shape": {"type": "capsule", "radius": 1, "a": [0, 0, 0]}}]"#,
    ] {
        let text = scene(bad, "[[[0, 0, 1, 1, 0, 0, 0]]]");
        assert!(XcheckScene::from_json(&text).is_err(), "{bad} accepted");
    }
    // Four coplanar vertices pass the reader but cannot become a solid.
    let flat = r#"[{"shape": {"type": "convex", "vertices": [[0,0,0],[1,0,0],[0,1,0],[1,1,0]]}}]"#;
    let flat = XcheckScene::from_json(&scene(flat, "[[[0, 0, 1, 1, 0, 0, 0]]]")).unwrap();
    assert!(matches!(
        detect(&flat),
        Err(XcheckError::Shape { body: Some(0), .. })
    ));
}

#[test]
fn bad_result_documents_are_rejected() {
    let ok = r#"{"format": "xcheck-result/1", "frames": [{"ncon": 2, "pairs": [[-1, 0, 1, -0.1], [0, 1, 1, -0.2]]}]}"#;
    assert!(XcheckResult::from_json(ok).is_ok());
    for bad in [
        ok.replace("\"ncon\": 2", "\"ncon\": 3"),
        ok.replace("[0, 1, 1, -0.2]", "[1, 0, 1, -0.2]"),
        ok.replace(
            "[-1, 0, 1, -0.1], [0, 1, 1, -0.2]",
            "[0, 1, 1, -0.2], [-1, 0, 1, -0.1]",
        ),
        ok.replace("xcheck-result/1", "xcheck-scene/1"),
    ] {
        assert!(XcheckResult::from_json(&bad).is_err(), "{bad} accepted");
    }
}

#[test]
fn quaternion_is_read_w_first() {
    // A 2 × 0.2 × 0.2 box turned 90° about y (w = cos 45°, y = sin 45°) stands on its
    // end: one 0.2 × 0.2 face down, 4 corners 1 mm into the ground. Read x-first, the
    // same numbers would be a different rotation that lays it flat at z = 0.999: apart.
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let bodies = r#"[{"shape": {"type": "box", "half_extents": [1.0, 0.1, 0.1]}}]"#;
    let frames = format!("[[[0, 0, 0.999, {h}, 0, {h}, 0]]]");
    let result = detect(&XcheckScene::from_json(&scene(bodies, &frames)).unwrap()).unwrap();
    let pairs = &result.frames[0].pairs;
    assert_eq!(pairs.len(), 1);
    assert_eq!((pairs[0].a, pairs[0].b, pairs[0].contacts), (GROUND, 0, 4));
    assert!(
        (pairs[0].min_dist + 0.001).abs() < 1e-5,
        "{}",
        pairs[0].min_dist
    );
}

#[test]
fn f64_numbers_round_trip_exactly() {
    let awkward = [
        0.1,
        1.0 / 3.0,
        1e-300,
        -0.0,
        123_456_789.123_456_78,
        f64::MIN_POSITIVE,
    ];
    let frames: Vec<String> = awkward
        .iter()
        .map(|x| format!("[[{x:e}, 0.2, 0.3, 1, 0, 0, 0]]"))
        .collect();
    let text = scene(BALL, &format!("[{}]", frames.join(",")));
    let read = XcheckScene::from_json(&text).unwrap();
    for (frame, x) in read.frames.iter().zip(awkward) {
        assert_eq!(frame[0][0].to_bits(), x.to_bits());
    }
    let again = XcheckScene::from_json(&read.to_json()).unwrap();
    assert_eq!(again, read);
    for (a, b) in again.frames.iter().zip(&read.frames) {
        assert_eq!(a[0][0].to_bits(), b[0][0].to_bits());
    }
}

/// Export then detect gives the same pairs as querying our shapes directly.
#[test]
fn exported_scene_detects_like_our_shapes() {
    let kdop = Kdop::<18>::from_points([Vec3::splat(-0.3), Vec3::new(0.3, 0.2, 0.25)]).unwrap();
    let shapes = vec![
        Shape::Sphere(Sphere::new(Vec3::new(0.1, 0.0, 0.0), 0.25).unwrap()),
        Shape::plane(Vec3::Z, 0.0).unwrap(),
        Shape::cuboid(Vec3::new(0.3, 0.2, 0.1)).unwrap(),
        Shape::Capsule(
            Capsule::new(Vec3::new(-0.2, 0.0, 0.0), Vec3::new(0.2, 0.0, 0.0), 0.1).unwrap(),
        ),
        Shape::Convex(Arc::new(kdop.polytope())),
    ];
    let poses = vec![
        Pose::from_translation(Vec3::new(-0.1, 0.0, 0.249)),
        Pose::IDENTITY,
        Pose::new(Vec3::new(0.6, 0.0, 0.099), Quat::from_rotation_z(0.3)).unwrap(),
        Pose::new(Vec3::new(0.6, 0.0, 0.29), Quat::from_rotation_z(1.2)).unwrap(),
        Pose::new(Vec3::new(3.0, 0.0, 0.5), Quat::from_rotation_x(0.4)).unwrap(),
    ];
    let exported = export(&shapes, std::slice::from_ref(&poses)).unwrap();
    assert_eq!(exported.bodies.len(), 4);
    assert!(exported.ground.is_some());
    // The sphere's centre offset was folded into its pose.
    assert!((exported.frames[0][0][0] - 0.0).abs() < 1e-7);
    let text = exported.to_json();
    let result = detect(&XcheckScene::from_json(&text).unwrap()).unwrap();
    let pairs: Vec<(i64, i64, u64)> = result.frames[0]
        .pairs
        .iter()
        .map(|p| (p.a, p.b, p.contacts))
        .collect();
    // The same pairs straight from our shapes (the plane is shape 1, so scene body k is
    // shape k + (k >= 1)).
    let shape_of = |k: i64| if k < 1 { k as usize } else { k as usize + 1 };
    let mut direct = Vec::new();
    for a in [GROUND, 0, 1, 2, 3] {
        for b in a + 1..4 {
            let sa = if a == GROUND { 1 } else { shape_of(a) };
            let sb = shape_of(b);
            let m = contact(&shapes[sa], &poses[sa], &shapes[sb], &poses[sb], 0.0);
            if let Some(m) = m {
                direct.push((a, b, m.points.len() as u64));
            }
        }
    }
    assert_eq!(pairs, direct);
    // Sphere on the ground, box flat on the ground (4 corners), capsule lying on the box
    // top (2 ends); the k-DOP floats apart.
    assert_eq!(pairs, vec![(GROUND, 0, 1), (GROUND, 1, 4), (1, 2, 2)]);
    assert_eq!(result.frames[0].ncon, 7);
    // A result compared with itself passes with every pair in common.
    let c = compare(&exported, &result, &result, &Tolerances::default());
    assert!(c.passed(), "{}", c.report());
    assert_eq!(c.common_pairs, 3);
}
