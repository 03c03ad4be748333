//! Reading, validating and round-tripping the xcheck documents; detect and export on
//! small scenes whose answers are known in closed form.

use glam::{Quat, Vec3};
use impact_narrow::contact::{contact, Shape};
use impact_narrow::{Capsule, Kdop, Pose, Sphere};
use impact_xcheck::{
    compare, detect, export, ShapeSpec, Tolerances, XcheckError, XcheckResult, XcheckScene, GROUND,
    HFIELD, IDENTITY_POSE, SCENE_FORMAT, SCENE_FORMAT_2,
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
    let text = scene(BALL, "[]").replace("xcheck-scene/1", "xcheck-scene/3");
    let err = XcheckScene::from_json(&text).unwrap_err();
    assert!(matches!(err, XcheckError::Format { .. }), "{err}");
    assert!(err.to_string().contains("xcheck-scene/3"));
}

/// A z-up scene (`/2`) with a 3 × 4 heightfield turned from its own y-up frame onto z
/// and moved, and the bodies given.
fn hfield_scene(heights: &str, bodies: &str, frames: &str) -> String {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    format!(
        r#"{{"format": "xcheck-scene/2",
            "hfield": {{"rows": 3, "columns": 4, "cell": 0.5, "heights": {heights},
                        "pose": [-1, 1, 0.25, {h}, {h}, 0, 0]}},
            "bodies": {bodies}, "frames": {frames}}}"#
    )
}

const TILTED: &str = "[0, 0.1, 0.2, 0.3, 0, 0.1, 0.2, 0.3, 0, 0.1, 0.2, 0.3]";

#[test]
fn hfield_and_compound_round_trip_exactly() {
    let bodies = r#"[{"name": "dumbbell", "shape": {"type": "compound", "geoms": [
        {"pose": [-0.3, 0, 0, 1, 0, 0, 0], "shape": {"type": "sphere", "radius": 0.1}},
        {"pose": [0.3, 0, 0, 0.9238795325112867, 0, 0.3826834323650898, 0],
         "shape": {"type": "box", "half_extents": [0.1, 0.1, 0.1]}},
        {"shape": {"type": "capsule", "radius": 0.02, "a": [-0.3, 0, 0], "b": [0.3, 0, 0]}}]}}]"#;
    let text = hfield_scene(TILTED, bodies, "[[[0, 0, 1, 1, 0, 0, 0]]]");
    let read = XcheckScene::from_json(&text).unwrap();
    assert_eq!(read.format, SCENE_FORMAT_2);
    assert_eq!(read.required_format(), SCENE_FORMAT_2);
    let hfield = read.hfield.as_ref().unwrap();
    assert_eq!((hfield.rows, hfield.columns, hfield.cell), (3, 4, 0.5));
    assert_eq!(hfield.heights[3].to_bits(), 0.3f64.to_bits());
    let ShapeSpec::Compound { geoms } = &read.bodies[0].shape else {
        panic!("a compound body")
    };
    assert_eq!(geoms.len(), 3);
    assert_eq!(geoms[2].pose, IDENTITY_POSE); // absent pose: the identity
    assert_eq!(read.bodies[0].shape.kind(), "compound");
    // Bounding radius: the box geom's centre 0.3 out plus its half diagonal.
    let r = read.bodies[0].shape.bounding_radius();
    assert!((r - (0.3 + 0.1 * 3f64.sqrt())).abs() < 1e-12, "{r}");
    let again = XcheckScene::from_json(&read.to_json()).unwrap();
    assert_eq!(again, read);
    // The identity pose of the third geom is not written back.
    assert_eq!(read.to_json().matches("\"pose\"").count(), 3);
}

#[test]
fn scene_of_version_1_reads_and_writes_unchanged() {
    let text = scene(BALL, "[[[0, 0, 0.49, 1, 0, 0, 0]]]");
    let read = XcheckScene::from_json(&text).unwrap();
    assert_eq!(
        (read.format.as_str(), read.required_format()),
        (SCENE_FORMAT, SCENE_FORMAT)
    );
    assert!(read.hfield.is_none());
    let written = read.to_json();
    assert!(!written.contains("hfield") && written.contains("xcheck-scene/1"));
}

#[test]
fn version_1_scene_with_an_hfield_or_a_compound_is_rejected() {
    let text = hfield_scene(TILTED, BALL, "[[[0, 0, 1, 1, 0, 0, 0]]]")
        .replace("xcheck-scene/2", "xcheck-scene/1");
    let err = XcheckScene::from_json(&text).unwrap_err();
    assert!(
        matches!(&err, XcheckError::Format { expected, found } if *expected == SCENE_FORMAT_2 && found == SCENE_FORMAT),
        "{err}"
    );
    let pair = r#"[{"shape": {"type": "compound", "geoms": [
        {"shape": {"type": "sphere", "radius": 0.1}}, {"shape": {"type": "sphere", "radius": 0.2}}]}}]"#;
    let err = XcheckScene::from_json(&scene(pair, "[[[0, 0, 1, 1, 0, 0, 0]]]")).unwrap_err();
    assert!(matches!(err, XcheckError::Format { .. }), "{err}");
}

#[test]
fn bad_hfields_are_typed_errors() {
    let frames = "[[[0, 0, 1, 1, 0, 0, 0]]]";
    let good = hfield_scene(TILTED, BALL, frames);
    assert!(XcheckScene::from_json(&good).is_ok());
    for (bad, says) in [
        (good.replace(TILTED, "[0, 0.1, 0.2]"), "need 12 heights"),
        (good.replace("\"rows\": 3", "\"rows\": 1"), "at least 2 × 2"),
        (good.replace("\"cell\": 0.5", "\"cell\": -0.5"), "cell"),
        (good.replace("\"cell\": 0.5", "\"cell\": 0"), "cell"),
        (
            good.replace("\"rows\": 3", "\"rows\": 4294967296")
                .replace("\"columns\": 4", "\"columns\": 4294967296"),
            "at most",
        ),
        (good.replace("[-1, 1, 0.25,", "[-1, 1, 0.25, 0,"), "JSON"),
        (
            good.replace("[-1, 1, 0.25, 0.7", "[-1, 1, 0.25, 0.2"),
            "quaternion",
        ),
    ] {
        let err = XcheckScene::from_json(&bad).unwrap_err();
        assert!(err.to_string().contains(says), "{bad}: {err}");
    }
    let unknown = good.replace("\"cell\": 0.5", "\"cell\": 0.5, \"base\": 1");
    assert!(matches!(
        XcheckScene::from_json(&unknown),
        Err(XcheckError::Json(_))
    ));
    // Finite in f64, infinite in f32: the reader passes it, detection says why not.
    let huge = XcheckScene::from_json(&good.replace("0.3]", "1e300]")).unwrap();
    assert!(matches!(detect(&huge), Err(XcheckError::HField(_))));
}

#[test]
fn bad_compounds_are_typed_errors() {
    let frames = "[[[0, 0, 1, 1, 0, 0, 0]]]";
    let geom = r#"{"shape": {"type": "sphere", "radius": 0.1}}"#;
    let body =
        |geoms: &str| format!(r#"[{{"shape": {{"type": "compound", "geoms": [{geoms}]}}}}]"#);
    let one = hfield_scene(TILTED, &body(geom), frames);
    let nested = hfield_scene(
        TILTED,
        &body(&format!(
            r#"{geom}, {{"shape": {{"type": "compound", "geoms": [{geom}, {geom}]}}}}"#
        )),
        frames,
    );
    let bad_pose = hfield_scene(
        TILTED,
        &body(&format!(
            r#"{geom}, {{"pose": [0, 0, 0, 2, 0, 0, 0], "shape": {{"type": "sphere", "radius": 0.1}}}}"#
        )),
        frames,
    );
    let bad_child = hfield_scene(
        TILTED,
        &body(&format!(
            r#"{geom}, {{"shape": {{"type": "box", "half_extents": [1, 0, 1]}}}}"#
        )),
        frames,
    );
    for (text, says) in [
        (one, "2 to 64 geoms"),
        (nested, "geom 1: a compound cannot hold a compound"),
        (bad_pose, "geom 1: pose"),
        (bad_child, "geom 1: box half extent"),
    ] {
        let err = XcheckScene::from_json(&text).unwrap_err();
        assert!(
            matches!(&err, XcheckError::Shape { body: Some(0), reason } if reason.contains(says)),
            "{says}: {err}"
        );
    }
}

/// Sample `(row, column)` of the tilted heightfield is at world
/// `(-1 + 0.5 column, 1 - 0.5 row, 0.25 + 0.1 column)` (its y turned onto z): a sphere
/// of radius 0.1 above a cell centre, 1 mm into the surface, touches it (index -2) with
/// depth 1 mm along the slope's normal; a dumbbell lying over the ground pairs with both.
#[test]
fn hfield_pairs_take_the_hfield_index_and_the_surface_depth() {
    let slope = 0.2f64; // 0.1 m per 0.5 m cell
    let cos = 1.0 / (1.0 + slope * slope).sqrt();
    let (x, y) = (-1.0 + 0.75, 1.0 - 0.25);
    let surface = 0.25 + slope * (x + 1.0);
    let z = surface + (0.1 - 1e-3) / cos;
    let bodies = r#"[{"shape": {"type": "sphere", "radius": 0.1}},
        {"shape": {"type": "compound", "geoms": [
            {"pose": [-0.3, 0, 0, 1, 0, 0, 0], "shape": {"type": "sphere", "radius": 0.1}},
            {"pose": [0.3, 0, 0, 1, 0, 0, 0], "shape": {"type": "box", "half_extents": [0.1, 0.1, 0.1]}}]}}]"#;
    let frames = format!("[[[{x}, {y}, {z}, 1, 0, 0, 0], [5, 0, 0.099, 1, 0, 0, 0]]]");
    let text = hfield_scene(TILTED, bodies, &frames).replace(
        r#""hfield""#,
        r#""ground": {"normal": [0, 0, 1], "offset": 0}, "hfield""#,
    );
    let result = detect(&XcheckScene::from_json(&text).unwrap()).unwrap();
    let pairs: Vec<(i64, i64, u64)> = result.frames[0]
        .pairs
        .iter()
        .map(|p| (p.a, p.b, p.contacts))
        .collect();
    // The dumbbell's sphere (1) and box (4 corners) both 1 mm into the ground.
    assert_eq!(pairs, vec![(HFIELD, 0, 1), (GROUND, 1, 5)]);
    let depth = result.frames[0].pairs[0].min_dist;
    assert!((depth + 1e-3).abs() < 1e-5, "{depth}");
    assert!((result.frames[0].pairs[1].min_dist + 1e-3).abs() < 1e-5);
}

#[test]
fn results_take_the_hfield_index_only_below_a_body() {
    let ok = r#"{"format": "xcheck-result/1", "frames": [{"ncon": 2, "pairs": [[-2, 0, 1, -0.1], [-1, 0, 1, -0.2]]}]}"#;
    accepts_only(
        ok,
        [
            ok.replace("[-1, 0,", "[-2, -1,"),
            ok.replace("[-2, 0,", "[-3, 0,"),
        ],
    );
}

/// `ok` is a valid result document and every one of `bad` is rejected.
fn accepts_only(ok: &str, bad: impl IntoIterator<Item = String>) {
    assert!(XcheckResult::from_json(ok).is_ok());
    for bad in bad {
        assert!(XcheckResult::from_json(&bad).is_err(), "{bad} accepted");
    }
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
    accepts_only(
        ok,
        [
            ok.replace("\"ncon\": 2", "\"ncon\": 3"),
            ok.replace("[0, 1, 1, -0.2]", "[1, 0, 1, -0.2]"),
            ok.replace(
                "[-1, 0, 1, -0.1], [0, 1, 1, -0.2]",
                "[0, 1, 1, -0.2], [-1, 0, 1, -0.1]",
            ),
            ok.replace("xcheck-result/1", "xcheck-scene/1"),
        ],
    );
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

#[test]
fn parts_of_a_result_round_trip_and_add_up_to_their_pair() {
    let ok = r#"{"format": "xcheck-result/1", "near_cutoff": 0.0001, "frames": [{"ncon": 5,
        "pairs": [[-2, 0, 2, -0.01], [-1, 0, 3, -0.02]],
        "parts": [[-2, 0, 0, 0, 1, -0.01], [-2, 0, 0, 2, 1, -0.004], [-1, 0, 0, 1, 3, -0.02]],
        "near_parts": [[0, 1, 1, 0, 5e-5]]}]}"#;
    let read = XcheckResult::from_json(ok).unwrap();
    assert_eq!(read.frames[0].parts[1].j, 2);
    assert_eq!(read.frames[0].near_parts[0].dist, 5e-5);
    assert_eq!(XcheckResult::from_json(&read.to_json()).unwrap(), read);
    for (bad, says) in [
        (
            ok.replace("[-1, 0, 0, 1, 3,", "[-1, 0, 0, 1, 2,"),
            "parts of (-1, 0)",
        ),
        (
            ok.replace("[-2, 0, 0, 2, 1,", "[-2, 0, 0, 0, 1,"),
            "sorted and unique",
        ),
        (
            ok.replace("[0, 1, 1, 0, 5e-5]", "[1, 0, 0, 1, 5e-5]"),
            "near_parts",
        ),
        (
            ok.replace("[-1, 0, 0, 1, 3,", "[-1, 0, 4, 1, 3,"),
            "parts of (-1, 4)",
        ),
    ] {
        let err = XcheckResult::from_json(&bad).unwrap_err();
        assert!(
            matches!(&err, XcheckError::Result { frame: 0, reason } if reason.contains(says)),
            "{says}: {err}"
        );
    }
}

/// A dumbbell (sphere, box) over the ground: our result breaks the pair down by geom,
/// and a comparison with a reference that counts the box differently fails on the box
/// geom's plane rule, naming the geom pair.
#[test]
fn compound_pairs_are_judged_geom_by_geom() {
    let bodies = r#"[{"shape": {"type": "compound", "geoms": [
        {"pose": [-0.3, 0, 0, 1, 0, 0, 0], "shape": {"type": "sphere", "radius": 0.1}},
        {"pose": [0.3, 0, 0, 1, 0, 0, 0], "shape": {"type": "box", "half_extents": [0.1, 0.1, 0.1]}}]}}]"#;
    let text =
        scene(bodies, "[[[0, 0, 0.099, 1, 0, 0, 0]]]").replace("xcheck-scene/1", "xcheck-scene/2");
    let scene = XcheckScene::from_json(&text).unwrap();
    let ours = detect(&scene).unwrap();
    let parts: Vec<(i64, u32, i64, u32, u64)> = ours.frames[0]
        .parts
        .iter()
        .map(|p| (p.a, p.i, p.b, p.j, p.contacts))
        .collect();
    assert_eq!(parts, vec![(GROUND, 0, 0, 0, 1), (GROUND, 0, 0, 1, 4)]);
    let same = compare(&scene, &ours, &ours, &Tolerances::default());
    assert!(same.passed(), "{}", same.report());
    assert_eq!(
        (
            same.compound_pairs,
            same.rule_checked.values().sum::<usize>()
        ),
        (1, 2)
    );
    let mut reference = ours.clone();
    reference.frames[0].parts[1].contacts = 2;
    reference.frames[0].pairs[0].contacts = 3;
    reference.frames[0].ncon = 3;
    let c = compare(&scene, &ours, &reference, &Tolerances::default());
    assert_eq!(c.failures.len(), 1, "{}", c.report());
    assert!(c.failures[0].contains("(-1.0, 0.1)") && c.failures[0].contains("box-plane"));
}
