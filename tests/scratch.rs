mod common;
use glam::Vec3;
use impact_narrow::{polytope::ConvexPolytope, Kdop, Volume};
#[test]
fn scratch() {
    let k = Kdop::<14> {
        slabs: [
            27.297398, 32.49312, 17.136917, 21.881615, 13.820883, 16.631191, 62.197144, 68.08829,
            20.264196, 28.631159, 32.888054, 37.232224, -9.388522, 0.590538,
        ],
    };
    let vs = common::kdop_vertices(&k);
    let p = ConvexPolytope::from_kdop(&k);
    println!(
        "test verts {} engine verts {}",
        vs.len(),
        p.vertices().len()
    );
    let mut vs2: Vec<Vec3> = p.vertices().to_vec();
    let key = |v: &Vec3| (v.x, v.y, v.z);
    let mut a = vs.clone();
    a.sort_by(|x, y| key(x).partial_cmp(&key(y)).unwrap());
    vs2.sort_by(|x, y| key(x).partial_cmp(&key(y)).unwrap());
    for v in &a {
        println!("t {v}");
    }
    for v in &vs2 {
        println!("e {v}");
    }
    let (pose, shape) = common::to_parry(&Volume::Kdop14(k));
    let c = Vec3::new(16.791912, 25.718428, 2.2162414);
    use parry3d::query::PointQuery;
    let proj = shape.project_point(&pose, c, true);
    println!(
        "parry proj {:?} dist {}",
        proj.point,
        (proj.point - c).length()
    );
    let hull = shape.as_convex_polyhedron().unwrap();
    println!("parry hull verts {}", hull.points().len());
}
