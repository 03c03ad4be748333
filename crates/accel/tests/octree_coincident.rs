//! The plain octree on coincident triangles: the two OBJ inputs the `obj_mesh` fuzz
//! target found, whose repeated vertex and overlapping faces lie on octant boundaries at
//! every depth. Each split used to copy the whole set into several octants down to the
//! depth limit (2.2 s and 6.6 s to build 13 and 21 triangles); the tree now stays small
//! and still answers exactly.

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
