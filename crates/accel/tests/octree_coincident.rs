//! The plain octree on coincident triangles: the OBJ inputs the `obj_mesh` fuzz target
//! found. In the first two, repeated vertices and overlapping faces lie on octant
//! boundaries at every depth, and each split used to copy the whole set into several
//! octants down to the depth limit (2.2 s and 6.6 s to build 13 and 21 triangles). In the
//! other two, long polygons fan-triangulated over the same vertices leave more than a
//! leaf's worth of triangles along shared edges, so the octants along them doubled with
//! every level (0.1–0.4 s for 28 and 49 triangles); the reference budget bounds them. The
//! tree stays small and still answers exactly.

use glam::Vec3;
use impact_accel::{parse_obj, Brute, Degenerate, ObjObjects, Octree, OctreeOptions};
use impact_narrow::Ray;
use impact_rng::SplitMix64;

fn fixture(name: &str) -> String {
    let path = format!(
        "{}/../../fixtures/fuzz/obj_mesh/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn check(name: &str) {
    let mesh = parse_obj(&fixture(name), ObjObjects::Merged, Degenerate::Keep).unwrap();
    let tree = Octree::build(&mesh, OctreeOptions::plain()).unwrap();
    // Before, these built into millions of nodes; a few levels per triangle suffice.
    let n = mesh.triangles().len();
    assert!(
        tree.references() <= Octree::REFERENCES_PER_TRIANGLE * n + Octree::MIN_REFERENCE_BUDGET,
        "{name}: {} references for {n} triangles",
        tree.references()
    );
    assert!(
        tree.node_count() < 64 * mesh.triangles().len() * 17,
        "{name}: {} nodes for {} triangles",
        tree.node_count(),
        mesh.triangles().len()
    );
    let brute = Brute::new(&mesh);
    let mut rng = SplitMix64::new(7);
    let centre = mesh.aabb().center();
    for _ in 0..2_000 {
        let origin = centre
            + Vec3::new(
                rng.next_f32() - 0.5,
                rng.next_f32() - 0.5,
                rng.next_f32() - 0.5,
            ) * 8.0;
        let target = centre
            + Vec3::new(
                rng.next_f32() - 0.5,
                rng.next_f32() - 0.5,
                rng.next_f32() - 0.5,
            );
        let ray = Ray::new(origin, target - origin);
        let (a, b) = (
            tree.ray_first(&ray, f32::INFINITY),
            brute.ray_first(&ray, f32::INFINITY),
        );
        assert_eq!(a.map(|h| h.t.to_bits()), b.map(|h| h.t.to_bits()), "{name}");
    }
}

#[test]
fn octree_of_coincident_faces_13_triangles_stays_small_fuzz_obj_mesh() {
    check("slow-octree-coincident-faces-13.obj");
}

#[test]
fn octree_of_coincident_faces_21_triangles_stays_small_fuzz_obj_mesh() {
    check("timeout-octree-coincident-faces-21.obj");
}

#[test]
fn octree_of_overlapping_fans_28_triangles_stays_small_fuzz_obj_mesh() {
    check("timeout-octree-overlapping-fans-28.obj");
}

#[test]
fn octree_of_overlapping_fans_49_triangles_stays_small_fuzz_obj_mesh() {
    check("slow-octree-overlapping-fans-49.obj");
}
