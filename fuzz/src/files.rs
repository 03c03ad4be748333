//! The file readers, each given the bytes as a file's contents.
//!
//! A reader may accept or refuse; refusing must be a typed error. What a reader accepts
//! is then used the way the command would use it, within small work limits so that one
//! input cannot make a run slow: a scene's generators are expanded only up to a few
//! hundred bodies and its world built and stepped from its first few bodies; a
//! recording is replayed only when small; a mesh gets one of the structures (chosen by
//! the input) rather than all of them.
//!
//! Why limits rather than whole inputs: each fuzz target should run ≥ 10⁴ inputs a
//! second, and the paths behind a reader (building a world, stepping it, building a
//! structure) are the same code for 16 bodies as for 200 or for 64 triangles as for 512;
//! the sizes themselves are the loaders' own limits, tested on their own.

use glam::Vec3;
use impact_accel::{build_structure, parse_obj, Degenerate, MeshQuery, ObjObjects, TriMesh};
use impact_narrow::Ray;
use impact_sim::record::{RecordError, Recording};
use impact_sim::scene::{Generator, Scene};
use impact_sim::World;
use impact_xcheck::{XcheckResult, XcheckScene};
use std::sync::OnceLock;

/// Bodies up to which an accepted scene's generators are expanded.
const MAX_BODIES: u64 = 256;
/// Bodies of an accepted scene (its first ones, generators expanded) built into a world.
const MAX_WORLD_BODIES: usize = 16;
/// Substeps × iterations up to which a world is stepped (twice).
const MAX_WORK: u64 = 32;
/// Bodies and steps up to which a recording is replayed.
const MAX_REPLAYED: usize = 16;
const MAX_REPLAY_STEPS: usize = 4;
/// Triangles up to which a loaded mesh gets a structure; the BVHs of fitted volumes
/// (OBB, capsule), whose builds fit a volume to every node, only up to a tenth of it.
const MAX_TRIANGLES: usize = 512;
const MAX_FITTED_TRIANGLES: usize = 48;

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

/// Expands an accepted scene, then builds (and for small work, steps) the world of its
/// first [`MAX_WORLD_BODIES`] bodies.
fn exercise(scene: &Scene) {
    if generated(scene) > MAX_BODIES {
        return;
    }
    let Ok(mut bodies) = scene.resolve() else {
        // The world refuses what resolving refuses: build it for that error path.
        let _ = World::from_scene(scene);
        return;
    };
    bodies.truncate(MAX_WORLD_BODIES);
    let first = Scene {
        bodies,
        ..Scene::of_config(&scene.config())
    };
    let Ok(mut world) = World::from_scene(&first) else {
        return;
    };
    let work = u64::from(scene.substeps).saturating_mul(u64::from(scene.iterations));
    if work <= MAX_WORK {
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
    let full = Recording::from_bytes(data);
    // Both readers share everything up to the scene text, the costly part: read again
    // with `--partial` where the paths part (an unfinished file, a corrupt step), and
    // for one finished file in eight, which must read the same either way.
    let again = match &full {
        Err(RecordError::Scene(_)) => false,
        Err(RecordError::Format(_)) if !Recording::is_recording(data) => false,
        Ok(_) => fnv(data).is_multiple_of(8),
        Err(_) => true,
    };
    let partial = again.then(|| Recording::from_bytes_partial(data));
    if let (Ok(full), Some(Ok(partial))) = (&full, &partial) {
        assert_eq!(
            (full.steps(), full.body_count(), full.scene_ron()),
            (partial.steps(), partial.body_count(), partial.scene_ron()),
            "a finished recording reads differently with --partial"
        );
    }
    let Some(rec) = full.ok().or(partial.and_then(Result::ok)) else {
        return;
    };
    for frame in 0..=rec.steps() {
        // A live session's bodies come and go: each frame lists its own.
        assert_eq!(rec.frame(frame).len(), rec.frame_ids(frame).len());
        for body in 0..rec.frame(frame).len() {
            let _ = rec.pose(frame, body);
        }
    }
    let scene = rec.scene();
    let work = u64::from(scene.substeps).saturating_mul(u64::from(scene.iterations));
    let small = rec.body_count() <= MAX_REPLAYED && rec.steps() <= MAX_REPLAY_STEPS;
    if small && work <= MAX_WORK && generated(scene) <= MAX_BODIES {
        let _ = rec.replay(|_| {});
    }
}

/// The xcheck-scene/1 reader (`impact contacts FILE`), then detection on its frames.
pub fn xcheck_scene(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let Ok(scene) = XcheckScene::from_json(text) else {
        return;
    };
    let _ = scene.to_json();
    // A heightfield query visits the cells under a body's box: up to every sample.
    let samples = scene.hfield.as_ref().map_or(0, |h| h.heights.len());
    let pairs = scene
        .bodies
        .len()
        .saturating_mul(scene.bodies.len() + samples);
    let work = pairs.saturating_mul(scene.frames.len());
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

/// A small closed mesh for the query files' targets: a unit cube, with every structure
/// built over it once per process (the queries are what those targets test; building
/// is the OBJ target's).
struct Cube {
    mesh: &'static TriMesh,
    queries: Vec<Box<dyn MeshQuery>>,
}

fn cube() -> &'static Cube {
    static CUBE: OnceLock<Cube> = OnceLock::new();
    CUBE.get_or_init(|| {
        let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
                   f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
        let mesh: &'static TriMesh = Box::leak(Box::new(
            parse_obj(obj, ObjObjects::Merged, Degenerate::Reject)
                .expect("the cube is a valid mesh"),
        ));
        let queries = impact_accel::STRUCTURES
            .iter()
            .map(|name| match build_structure(name, mesh) {
                Ok(Some(query)) => query,
                other => panic!("{name} over the cube: {:?}", other.err()),
            })
            .collect();
        Cube { mesh, queries }
    })
}

/// Casts a ray on a structure of a mesh: a hit lies in `[0, max_t]`.
fn cast(query: &dyn MeshQuery, mesh: &TriMesh, ray: &Ray, max_t: f32) {
    if let Some(hit) = query.ray_first(ray, max_t) {
        assert!(
            hit.t >= 0.0 && hit.t <= max_t && (hit.triangle as usize) < mesh.triangles().len(),
            "{}: hit {hit:?} of {ray:?} (max_t {max_t})",
            query.name()
        );
    }
    let _ = query.contains_point(ray.origin);
}

/// FNV-1a of the input: picks the structure an input's mesh is built into, so that
/// every structure gets a share of the inputs and one input builds one.
fn fnv(data: &[u8]) -> u64 {
    data.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// The OBJ loader (`impact rays MESH ...`) under each object and degenerate-face
/// policy, then, for each mesh it loads, one structure (a different one per policy,
/// chosen by the input) and a ray on it.
pub fn obj_mesh(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let pick = fnv(data);
    for (k, (objects, policy)) in [
        (ObjObjects::Merged, Degenerate::Keep),
        (ObjObjects::First, Degenerate::Drop),
        (ObjObjects::Merged, Degenerate::Reject),
    ]
    .into_iter()
    .enumerate()
    {
        let Ok(mesh) = parse_obj(text, objects, policy) else {
            continue;
        };
        let structures = impact_accel::STRUCTURES;
        let name = structures[(pick.wrapping_add(k as u64) % structures.len() as u64) as usize];
        let fitted = matches!(name, "bvh-obb" | "bvh-capsule");
        let limit = if fitted {
            MAX_FITTED_TRIANGLES
        } else {
            MAX_TRIANGLES
        };
        if mesh.triangles().len() > limit {
            continue;
        }
        let Ok(Some(query)) = build_structure(name, &mesh) else {
            continue;
        };
        let ray = Ray::new(Vec3::new(-0.3, 0.2, -5.0), Vec3::new(0.01, 0.02, 1.0));
        cast(query.as_ref(), &mesh, &ray, f32::INFINITY);
    }
}

/// The impact-rays/1 reader (`impact rays MESH RAYS`), then each ray on every structure
/// of a cube.
pub fn rays_file(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let Ok(rays) = impact_cli::query_files::parse_rays(text) else {
        return;
    };
    let cube = cube();
    for (ray, max_t) in rays.iter().take(64) {
        for query in &cube.queries {
            cast(query.as_ref(), cube.mesh, ray, *max_t);
        }
    }
}

/// The impact-points/1 reader (`impact inside MESH POINTS`), then each point in a cube.
pub fn points_file(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let Ok(points) = impact_cli::query_files::parse_points(text) else {
        return;
    };
    let Some(query) = cube().queries.iter().find(|q| q.name() == "bvh-aabb") else {
        panic!("the cube has a bvh-aabb");
    };
    for p in points.iter().take(256) {
        let _ = query.contains_point(*p);
    }
}
