//! The file readers, each given the bytes as a file's contents.
//!
//! A reader may accept or refuse; refusing must be a typed error. What a reader accepts
//! is then used the way the command would use it, within small work limits so that one
//! input cannot make a run slow: a world is built and stepped only for few bodies and
//! few substeps, a mesh is queried only when small.

use glam::Vec3;
use impact_accel::{build_structure, parse_obj, Degenerate, ObjObjects, TriMesh};
use impact_narrow::Ray;
use impact_sim::record::Recording;
use impact_sim::scene::{Generator, Scene};
use impact_sim::World;
use impact_xcheck::{XcheckResult, XcheckScene};

/// Bodies up to which an accepted scene is expanded and built into a world.
const MAX_BODIES: u64 = 256;
/// Steps, substeps × iterations and bodies up to which a world is stepped.
const MAX_STEPPED: u64 = 64;

fn text(data: &[u8]) -> Option<&str> {
    std::str::from_utf8(data).ok()
}

/// Bodies the scene's generators make, saturating (the fuzzer's own work limit; the
/// loader's limits are its own).
fn generated(scene: &Scene) -> u64 {
    scene
        .generators
        .iter()
        .map(|g| match g {
            Generator::Grid { counts, .. } => counts
                .iter()
                .fold(1u64, |n, &c| n.saturating_mul(u64::from(c))),
            Generator::Pyramid { base, .. } => {
                let b = u64::from(*base);
                b.saturating_mul(b + 1) / 2
            }
            Generator::Rain { count, .. }
            | Generator::Column { count, .. }
            | Generator::Heap { count, .. } => u64::from(*count),
        })
        .fold(scene.bodies.len() as u64, u64::saturating_add)
}

/// Builds (and for small work, steps) the world of an accepted scene.
fn exercise(scene: &Scene) {
    if generated(scene) > MAX_BODIES {
        return;
    }
    let _ = scene.resolve();
    let Ok(mut world) = World::from_scene(scene) else {
        return;
    };
    let work = u64::from(scene.substeps).saturating_mul(u64::from(scene.iterations));
    if work <= MAX_STEPPED && (world.body_count() as u64) <= MAX_STEPPED {
        for _ in 0..2 {
            // A typed error (a state that overflowed) is an accepted outcome; a panic is not.
            if world.step().is_err() {
                break;
            }
        }
        let _ = world.checked_state_hash();
    }
}

/// The RON scene loader (`impact run SCENE`), then the world it builds.
pub fn scene_ron(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let Ok(scene) = Scene::from_ron_str(text, "fuzz") else {
        return;
    };
    // What the loader accepts it can write and read back (recordings embed it).
    let again = scene.to_ron_string();
    if let Err(e) = Scene::from_ron_str(&again, "fuzz") {
        panic!("an accepted scene does not read back: {e}\n{again}");
    }
    exercise(&scene);
}

/// The recording reader (`impact replay FILE [--partial]`), then its frames' poses and,
/// for small recordings, the replay.
pub fn recording(data: &[u8]) {
    for partial in [false, true] {
        let read = if partial {
            Recording::from_bytes_partial(data)
        } else {
            Recording::from_bytes(data)
        };
        let Ok(rec) = read else { continue };
        for frame in 0..=rec.steps() {
            // A live session's bodies come and go: each frame lists its own.
            assert_eq!(rec.frame(frame).len(), rec.frame_ids(frame).len());
            for body in 0..rec.frame(frame).len() {
                let _ = rec.pose(frame, body);
            }
        }
        let scene = rec.scene();
        let work = u64::from(scene.substeps).saturating_mul(u64::from(scene.iterations));
        let small = (rec.body_count() as u64) <= MAX_STEPPED && rec.steps() <= 4;
        if small && work <= MAX_STEPPED && generated(scene) <= MAX_BODIES {
            let _ = rec.replay(|_| {});
        }
    }
}

/// The xcheck-scene/1 reader (`impact contacts FILE`), then detection on its frames.
pub fn xcheck_scene(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let Ok(scene) = XcheckScene::from_json(text) else {
        return;
    };
    let _ = scene.to_json();
    let work = scene.bodies.len().saturating_mul(scene.bodies.len()) * scene.frames.len();
    if work <= 4096 {
        let _ = impact_xcheck::detect(&scene);
    }
}

/// The xcheck-result/1 reader (the comparison's input).
pub fn xcheck_result(data: &[u8]) {
    let Some(text) = text(data) else { return };
    if let Ok(result) = XcheckResult::from_json(text) {
        let back = result.to_json();
        if let Err(e) = XcheckResult::from_json(&back) {
            panic!("an accepted result does not read back: {e}\n{back}");
        }
    }
}

/// A small closed mesh for the query files' targets: a unit cube.
fn cube() -> TriMesh {
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
               f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
    parse_obj(obj, ObjObjects::Merged, Degenerate::Reject).expect("the cube is a valid mesh")
}

/// Casts a ray on every structure of a mesh: hits lie in `[0, max_t]`.
fn cast_all(mesh: &TriMesh, ray: &Ray, max_t: f32) {
    for name in impact_accel::STRUCTURES {
        let Ok(Some(query)) = build_structure(name, mesh) else {
            continue;
        };
        if let Some(hit) = query.ray_first(ray, max_t) {
            assert!(
                hit.t >= 0.0 && hit.t <= max_t && (hit.triangle as usize) < mesh.triangles().len(),
                "{name}: hit {hit:?} of {ray:?} (max_t {max_t})"
            );
        }
        let _ = query.contains_point(ray.origin);
    }
}

/// The OBJ loader (`impact rays MESH ...`), then a BVH of what it loaded and a query.
pub fn obj_mesh(data: &[u8]) {
    let Some(text) = text(data) else { return };
    for (objects, policy) in [
        (ObjObjects::Merged, Degenerate::Keep),
        (ObjObjects::First, Degenerate::Drop),
        (ObjObjects::Merged, Degenerate::Reject),
    ] {
        let Ok(mesh) = parse_obj(text, objects, policy) else {
            continue;
        };
        if mesh.triangles().len() <= 512 {
            let ray = Ray::new(Vec3::new(-0.3, 0.2, -5.0), Vec3::new(0.01, 0.02, 1.0));
            cast_all(&mesh, &ray, f32::INFINITY);
        }
    }
}

/// The impact-rays/1 reader (`impact rays MESH RAYS`), then each ray on a cube.
pub fn rays_file(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let Ok(rays) = impact_cli::query_files::parse_rays(text) else {
        return;
    };
    let mesh = cube();
    for (ray, max_t) in rays.iter().take(64) {
        cast_all(&mesh, ray, *max_t);
    }
}

/// The impact-points/1 reader (`impact inside MESH POINTS`), then each point in a cube.
pub fn points_file(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let Ok(points) = impact_cli::query_files::parse_points(text) else {
        return;
    };
    let mesh = cube();
    let Ok(Some(query)) = build_structure("bvh-aabb", &mesh) else {
        panic!("the cube builds");
    };
    for p in points.iter().take(256) {
        let _ = query.contains_point(*p);
    }
}
