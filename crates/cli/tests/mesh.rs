//! `impact rays` and `impact inside` end to end: formats, every structure, errors.

use std::path::PathBuf;
use std::process::Command;

/// A fresh directory for one test's files.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("impact-mesh-cli-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn impact(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_impact"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The unit cube `[0, 1]³` as six outward quads (so triangulation is exercised): face k
/// becomes triangles 2k and 2k + 1.
const CUBE: &str = "# unit cube
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
v 1 1 1
v 0 1 1
f 1 4 3 2
f 5 6 7 8
f 1 2 6 5
f 3 4 8 7
f 2 3 7 6
f 4 1 5 8
";

fn write(dir: &std::path::Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

fn read_json(path: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn rays_writes_first_hits_in_ray_order_for_every_structure() {
    let dir = scratch("rays");
    let mesh = write(&dir, "cube.obj", CUBE);
    let rays = write(
        &dir,
        "rays.json",
        r#"{"format": "impact-rays/1", "rays": [
            [0.25, 0.5, -1, 0, 0, 1, null],
            [0.25, 0.5, -1, 0, 0, 1, 0.5],
            [0.5, 0.25, 3, 0, 0, -2, null],
            [5, 5, 5, 1, 0, 0, null]]}"#,
    );
    for structure in [
        "bvh-aabb",
        "bvh-obb",
        "bvh-sphere",
        "bvh-capsule",
        "bvh-kdop6",
        "bvh-kdop14",
        "bvh-kdop18",
        "bvh-kdop26",
        "kdtree",
        "octree",
        "loose-octree",
        "grid",
        "bsp",
        "brute",
    ] {
        let out = dir
            .join(format!("hits-{structure}.json"))
            .display()
            .to_string();
        let (ok, err) = impact(&["rays", &mesh, &rays, "-o", &out, "--structure", structure]);
        assert!(ok, "{err}");
        let hits = read_json(&out);
        assert_eq!(hits["format"], "impact-hits/1");
        assert_eq!(hits["structure"], structure);
        let h = hits["hits"].as_array().unwrap();
        assert_eq!(h.len(), 4);
        // Bottom face (face 0: triangles 0, 1) at t = 1; cut short by max_t; top face
        // (face 1) from above at t = 1 in units of the length-2 direction; a miss.
        assert_eq!(h[0][0], 1.0);
        assert!(h[0][1] == 0 || h[0][1] == 1, "{h:?}");
        assert!(h[1].is_null());
        assert_eq!(h[2][0], 1.0);
        assert!(h[2][1] == 2 || h[2][1] == 3, "{h:?}");
        assert!(h[3].is_null());
    }
    // The default structure is bvh-aabb.
    let out = dir.join("default.json").display().to_string();
    assert!(impact(&["rays", &mesh, &rays, "-o", &out]).0);
    assert_eq!(read_json(&out)["structure"], "bvh-aabb");
}

#[test]
fn inside_counts_the_surface_as_inside() {
    let dir = scratch("inside");
    let mesh = write(&dir, "cube.obj", CUBE);
    let points = write(
        &dir,
        "points.json",
        r#"{"format": "impact-points/1", "points": [[0.5, 0.5, 0.5], [1.5, 0.5, 0.5], [1, 0.5, 0.5], [1, 1, 1], [0.5, 0, 0]]}"#,
    );
    for structure in ["bvh-aabb", "bvh-kdop26", "kdtree", "grid", "bsp", "brute"] {
        let out = dir
            .join(format!("inside-{structure}.json"))
            .display()
            .to_string();
        let (ok, err) = impact(&[
            "inside",
            &mesh,
            &points,
            "-o",
            &out,
            "--structure",
            structure,
        ]);
        assert!(ok, "{err}");
        let v = read_json(&out);
        assert_eq!(v["format"], "impact-inside/1");
        assert_eq!(
            v["inside"],
            serde_json::json!([true, false, true, true, true])
        );
    }
}

#[test]
fn malformed_inputs_name_the_file_and_position() {
    let dir = scratch("errors");
    let mesh = write(&dir, "cube.obj", CUBE);
    let out = dir.join("out.json").display().to_string();
    let cases = [
        (
            "syntax.json",
            "{\"format\": \"impact-rays/1\",\n \"rays\": [[0, 0, 0, 1, 0, 0, null],\n ]}",
            "line 3",
        ),
        (
            "arity.json",
            "{\"format\": \"impact-rays/1\", \"rays\": [\n[0, 0, 0, 1, 0, 0]]}",
            "line 2",
        ),
        (
            "format.json",
            r#"{"format": "impact-points/1", "rays": []}"#,
            "expected \"impact-rays/1\"",
        ),
        (
            "negative.json",
            r#"{"format": "impact-rays/1", "rays": [[0, 0, 0, 1, 0, 0, null], [0, 0, 0, 1, 0, 0, -1]]}"#,
            "rays[1]",
        ),
    ];
    for (name, text, position) in cases {
        let rays = write(&dir, name, text);
        let (ok, err) = impact(&["rays", &mesh, &rays, "-o", &out]);
        assert!(!ok, "{name} accepted");
        assert!(
            err.contains(name) && err.contains(position),
            "{name}: {err}"
        );
    }
    let rays = write(
        &dir,
        "ok.json",
        r#"{"format": "impact-rays/1", "rays": []}"#,
    );
    let bad_obj = write(&dir, "bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
    let (ok, err) = impact(&["rays", &bad_obj, &rays, "-o", &out]);
    assert!(
        !ok && err.contains("bad.obj") && err.contains("line 3"),
        "{err}"
    );
    let (ok, err) = impact(&["rays", &mesh, &rays, "-o", &out, "--structure", "r-tree"]);
    assert!(
        !ok && err.contains("r-tree") && err.contains("bvh-aabb") && err.contains("bsp"),
        "{err}"
    );
    let points = write(
        &dir,
        "points.json",
        "{\"format\": \"impact-points/1\", \"points\": [[0, 0]]}",
    );
    let (ok, err) = impact(&["inside", &mesh, &points, "-o", &out]);
    assert!(
        !ok && err.contains("points.json") && err.contains("line 1"),
        "{err}"
    );
}
