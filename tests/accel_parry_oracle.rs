//! First hits of impact-accel's fastest structure against parry3d's `TriMesh::cast_ray` on
//! the same meshes and rays. Disagreements are settled by an f64 ray–triangle reference:
//! each side's answer must be consistent with it up to f32 rounding. Prints one line per
//! mesh, `accel-oracle <mesh> rays= agree= parry_wrong= mismatches= ambiguous=`
//! (`ambiguous`: different answers that the reference cannot tell apart, e.g. two
//! triangles at the same `t`); `mismatches`, our answers the reference contradicts, must
//! be 0.

use glam::Vec3;
use impact_accel::{generate, BuildOptions, Bvh, TriMesh};
use impact_narrow::{Aabb, Ray};
use parry3d::query::RayCast;

/// What the f64 reference allows as the first hit: the nearest hit well inside a
/// triangle (`inner`) and the nearest one within `slack` of a triangle (`outer`).
struct Band {
    inner: f64,
    outer: f64,
}

/// Möller–Trumbore in f64 with barycentrics shifted by `slack`, over every triangle.
fn reference(mesh: &TriMesh, ray: &Ray, max_t: f32) -> Band {
    let o = ray.origin.as_dvec3();
    let d = ray.dir.as_dvec3();
    let slack = 1e-6;
    let mut band = Band {
        inner: f64::INFINITY,
        outer: f64::INFINITY,
    };
    for i in 0..mesh.triangles().len() {
        let [a, b, c] = mesh.corners(i).map(|v| v.as_dvec3());
        let (e1, e2) = (b - a, c - a);
        let p = d.cross(e2);
        let det = e1.dot(p);
        let scale = e1.length() * e2.length() * d.length();
        if det.abs() <= 1e-12 * scale {
            continue;
        }
        let s = o - a;
        let u = s.dot(p) / det;
        let q = s.cross(e1);
        let v = d.dot(q) / det;
        let t = e2.dot(q) / det;
        if !(t >= 0.0 && t <= max_t as f64) {
            continue;
        }
        let w = 1.0 - u - v;
        if u >= -slack && v >= -slack && w >= -slack {
            band.outer = band.outer.min(t);
            if u >= slack && v >= slack && w >= slack {
                band.inner = band.inner.min(t);
            }
        }
    }
    band
}

/// Whether an answer is consistent with the band (`tol` in units of `t`).
fn consistent(answer: Option<f32>, band: &Band, tol: f64) -> bool {
    match answer {
        None => band.inner.is_infinite(),
        Some(t) => {
            let t = t as f64;
            band.outer.is_finite() && t >= band.outer - tol && t <= band.inner + tol
        }
    }
}

fn oracle(name: &str, mesh: &TriMesh, rays: &[Ray]) {
    let bvh = Bvh::<Aabb>::build(mesh, BuildOptions::default()).unwrap();
    let parry =
        parry3d::shape::TriMesh::new(mesh.vertices().to_vec(), mesh.triangles().to_vec()).unwrap();
    let tol = 1e-5 * mesh.scale() as f64;
    let (mut agree, mut parry_wrong, mut mismatches, mut ambiguous) = (0, 0, 0, 0);
    let mut hits = 0;
    for ray in rays {
        let ours = bvh.ray_first(ray, f32::INFINITY).map(|h| h.t);
        let theirs = parry.cast_local_ray(
            &parry3d::query::Ray::new(ray.origin, ray.dir),
            f32::MAX,
            false,
        );
        hits += ours.is_some() as u32;
        let same = match (ours, theirs) {
            (None, None) => true,
            (Some(a), Some(b)) => ((a - b).abs() as f64) <= tol / ray.dir.length() as f64,
            _ => false,
        };
        if same {
            agree += 1;
            continue;
        }
        let band = reference(mesh, ray, f32::INFINITY);
        let tol_t = tol / ray.dir.length() as f64;
        match (
            consistent(ours, &band, tol_t),
            consistent(theirs, &band, tol_t),
        ) {
            (true, false) => parry_wrong += 1,
            (true, true) => ambiguous += 1,
            (false, _) => {
                mismatches += 1;
                eprintln!(
                    "{name}: ours {ours:?} parry {theirs:?} reference [{}, {}] for {ray:?}",
                    band.outer, band.inner
                );
            }
        }
    }
    println!(
        "accel-oracle {name} rays={} agree={agree} parry_wrong={parry_wrong} mismatches={mismatches} ambiguous={ambiguous}",
        rays.len()
    );
    assert!(hits as usize > rays.len() / 20, "{name}: only {hits} hits");
    assert_eq!(mismatches, 0, "{name}");
}

fn around(mesh: &TriMesh) -> Aabb {
    let b = mesh.aabb();
    let (c, h) = (b.center(), b.half_extents() * 1.5);
    Aabb {
        min: c - h,
        max: c + h,
    }
}

#[test]
fn first_hits_agree_with_parry_on_every_mesh() {
    let meshes = [
        ("torus", generate::torus_with_triangles(10_000).unwrap()),
        (
            "sphere",
            generate::uv_sphere(Vec3::ZERO, 2.0, 40, 80).unwrap(),
        ),
        (
            "terrain",
            generate::terrain(100, 100, 50.0, 6.0, 2).unwrap(),
        ),
        ("soup", generate::soup(3000, 4.0, 0.5, 3).unwrap()),
    ];
    for (i, (name, mesh)) in meshes.iter().enumerate() {
        let rays = generate::random_rays(&around(mesh), 100_000, 40 + i as u64);
        oracle(name, mesh, &rays);
    }
    let stadium = generate::teapot_in_stadium(20_000).unwrap();
    let mut rays = generate::camera_rays(Vec3::new(0.0, -6.0, 2.0), Vec3::ZERO, 0.8, 200, 200);
    rays.extend(generate::random_rays(
        &Aabb {
            min: Vec3::splat(-3.0),
            max: Vec3::splat(3.0),
        },
        60_000,
        9,
    ));
    oracle("teapot-in-stadium", &stadium, &rays);
}
