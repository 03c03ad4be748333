//! Mesh, heightfield and compound contacts against parry3d 0.31's `query::contact` on
//! its `TriMesh`, `HeightField` and `Compound`, on seeded random penetrating poses,
//! judged as tests/contact_oracle.rs judges primitives: the deepest point over all our
//! manifolds (internal edges off: the exact per-triangle contact, which is what parry's
//! `query::contact` computes) must match parry's depth within 1e-4 × size and its
//! normal within 1e-3 rad.
//!
//! Where they differ, the separation test on the part that made each claim decides: the
//! triangle (or child pair) our deepest point came from, and for parry the triangle
//! (child) whose own parry contact is the composite one. Moving the shape back along
//! the claimed normal by (1 + τ) × depth must separate it from that part, by
//! (1 − τ) × depth must not (τ = 1% sharpened to half the gap, at least 2e-4):
//! * `parry_wrong`: our claim passes and parry's fails;
//! * `ties`: both pass and the depths agree: two parts (the triangles of a shared edge,
//!   two children) touch equally deep with different normals;
//! * `face_preferred`: box or convex against a triangle, our normal a face normal of
//!   one of the two, our depth within the face preference (1.05) of parry's, and our
//!   claim passes;
//! * anything else is a mismatch, and fails the test.
//!
//! Run: `cargo test --release --test complex_contact_oracle -- --nocapture`.

use glam::Vec3;
use impact_accel::contact::{contacts, Collider, ContactOptions, MeshShape, PartContact};
use impact_accel::{generate, Compound, HeightField};
use impact_narrow::contact::Shape;
use impact_narrow::Pose;
use impact_oracle::complex::{
    compound_to_parry, heightfield_to_parry, mesh_to_parry, rounded_reference,
    triangle_depth_is_minimal,
};
use impact_oracle::shapes::{depth_is_minimal, to_parry};
use impact_testkit::contact::{angle, reference_f64};
use impact_testkit::shapes::{random_shape, Kind};
use impact_testkit::Rng;
use parry3d::math::Pose as PPose;
use parry3d::shape::{Shape as PShape, Triangle};

const CASES: usize = 1_500;
const DEPTH_REL: f32 = 1e-4;
const NORMAL_RAD: f32 = 1e-3;
const FACE_PREFERENCE: f32 = impact_narrow::contact::FACE_PREFERENCE;

#[derive(Default, Debug)]
struct Tally {
    cases: usize,
    agree: usize,
    parry_wrong: usize,
    ties: usize,
    face_preferred: usize,
    mismatches: usize,
}

/// The surface a case is drawn against.
enum Surface {
    Mesh(Box<MeshShape>),
    Field(HeightField),
}

impl Surface {
    fn name(&self) -> &'static str {
        match self {
            Surface::Mesh(_) => "trimesh",
            Surface::Field(_) => "heightfield",
        }
    }

    fn collider(&self) -> Collider<'_> {
        match self {
            Surface::Mesh(m) => Collider::Mesh(m),
            Surface::Field(h) => Collider::HeightField(h),
        }
    }

    fn triangle(&self, id: u32) -> [Vec3; 3] {
        match self {
            Surface::Mesh(m) => m.mesh().corners(id as usize),
            Surface::Field(h) => h.triangle(id).unwrap(),
        }
    }

    fn triangles(&self) -> u32 {
        match self {
            Surface::Mesh(m) => m.mesh().triangles().len() as u32,
            Surface::Field(h) => h.triangle_count() as u32,
        }
    }

    fn parry(&self) -> (Box<dyn PShape>, PPose) {
        match self {
            Surface::Mesh(m) => (Box::new(mesh_to_parry(m.mesh(), false)), PPose::IDENTITY),
            Surface::Field(h) => {
                let (s, p) = heightfield_to_parry(h, &Pose::IDENTITY, false);
                (Box::new(s), p)
            }
        }
    }

    /// A point on the surface away from its border, and the surface's up direction.
    fn sample(&self, rng: &mut Rng, inset: f32) -> (Vec3, Vec3) {
        match self {
            // The terrain is z up over [0, 16]².
            Surface::Mesh(m) => {
                let b = m.mesh().aabb();
                let (x, y) = (
                    rng.range(b.min.x + inset, b.max.x - inset),
                    rng.range(b.min.y + inset, b.max.y - inset),
                );
                let hit = m
                    .bvh()
                    .ray_first(
                        &impact_narrow::Ray::new(Vec3::new(x, y, b.max.z + 1.0), -Vec3::Z),
                        f32::INFINITY,
                    )
                    .map(|h| b.max.z + 1.0 - h.t)
                    .unwrap_or(0.0);
                (Vec3::new(x, y, hit), Vec3::Z)
            }
            Surface::Field(h) => {
                let b = h.aabb();
                let (x, z) = (
                    rng.range(b.min.x + inset, b.max.x - inset),
                    rng.range(b.min.z + inset, b.max.z - inset),
                );
                (Vec3::new(x, h.height_at(x, z).unwrap(), z), Vec3::Y)
            }
        }
    }
}

fn terrain_mesh(seed: u64) -> Surface {
    Surface::Mesh(Box::new(
        MeshShape::new(generate::terrain(16, 16, 16.0, 1.5, seed).unwrap()).unwrap(),
    ))
}

fn terrain_field(seed: u64) -> Surface {
    Surface::Field(HeightField::generate(17, 17, 1.0, 1.5, seed).unwrap())
}

const OFF: ContactOptions = ContactOptions {
    margin: 0.0,
    internal_edges: false,
};

/// Our deepest point over all manifolds: (depth, normal, part_a, part_b).
fn deepest(out: &[PartContact]) -> Option<(f32, Vec3, u32, u32)> {
    out.iter()
        .filter_map(|c| {
            c.manifold
                .deepest()
                .map(|d| (-d, c.manifold.normal, c.part_a, c.part_b))
        })
        .max_by(|a, b| a.0.total_cmp(&b.0).then(b.3.cmp(&a.3)))
}

/// Whether `n` (shape → triangle) is a face normal of the box or polytope at `pose`, or
/// of the triangle.
fn is_face_normal(n: Vec3, shape: &Shape, pose: &Pose, tri: &[Vec3; 3]) -> bool {
    let local = pose.rotation.inverse() * n;
    let tn = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize_or_zero();
    tn.dot(n).abs() > 1.0 - 1e-5
        || match shape {
            Shape::Box { .. } => local.abs().max_element() > 1.0 - 1e-5,
            Shape::Convex(c) => c.faces().any(|f| f.normal.dot(local).abs() > 1.0 - 1e-5),
            _ => false,
        }
}

/// parry's contact of one primitive with one triangle: (depth, normal).
fn parry_triangle(shape: &Shape, pose: &Pose, tri: &[Vec3; 3]) -> Option<(f32, Vec3)> {
    let (s, q) = to_parry(shape, pose);
    let t = Triangle::new(tri[0], tri[1], tri[2]);
    let c = parry3d::query::contact(&q, &*s, &PPose::IDENTITY, &t, 0.0).ok()??;
    (c.dist < 0.0).then_some((-c.dist, c.normal1))
}

/// A primitive against a surface.
fn run_surface(kind: Kind, surface: &Surface, seed: u64) -> Tally {
    let name = format!("{}_{}", kind.name(), surface.name());
    let mut rng = Rng::new(seed);
    let (parry_surface, parry_pose) = surface.parry();
    let mut tally = Tally::default();
    let mut shown = 0;
    let mut attempts = 0;
    while tally.cases < CASES {
        attempts += 1;
        assert!(attempts < 50 * CASES, "{name}: too few penetrating poses");
        let (shape, r) = random_shape(&mut rng, kind);
        let (on, up) = surface.sample(&mut rng, 2.0);
        let pose = Pose::new(on + up * rng.range(-0.5 * r, r), rng.rotation()).unwrap();
        let (ps, pq) = to_parry(&shape, &pose);
        let Some(reference) =
            parry3d::query::contact(&pq, &*ps, &parry_pose, &*parry_surface, 0.0).unwrap()
        else {
            continue;
        };
        if reference.dist >= 0.0 {
            continue;
        }
        tally.cases += 1;
        let (parry_depth, parry_normal) = (-reference.dist, reference.normal1);
        let mut out = Vec::new();
        contacts(
            Collider::Shape(&shape),
            &pose,
            surface.collider(),
            &Pose::IDENTITY,
            &OFF,
            &mut out,
        );
        let size = r;
        let Some((depth, normal, _, tri_id)) = deepest(&out) else {
            tally.mismatches += 1;
            if shown < 5 {
                shown += 1;
                eprintln!("{name}: no contact, parry depth {parry_depth}\n  {shape:?} {pose:?}");
            }
            continue;
        };
        if (depth - parry_depth).abs() <= DEPTH_REL * size
            && angle(normal, parry_normal) <= NORMAL_RAD
        {
            tally.agree += 1;
            continue;
        }
        // parry's part: the triangle whose own contact is parry's composite answer.
        let parry_tri = (0..surface.triangles())
            .filter_map(|t| {
                let tri = surface.triangle(t);
                parry_triangle(&shape, &pose, &tri).map(|(d, n)| (t, tri, d, n))
            })
            .min_by(|a, b| {
                let score = |x: &(u32, [Vec3; 3], f32, Vec3)| {
                    (x.2 - parry_depth).abs() + angle(x.3, parry_normal)
                };
                score(a).total_cmp(&score(b))
            });
        let ours_tri = surface.triangle(tri_id);
        let gap = (depth - parry_depth).abs() / depth.max(parry_depth);
        let tau = (0.5 * gap).clamp(2.0 * DEPTH_REL, 0.01);
        let ours_ok = triangle_depth_is_minimal(&shape, &pose, &ours_tri, normal, depth, tau);
        let parry_ok = parry_tri.is_some_and(|(_, tri, _, _)| {
            triangle_depth_is_minimal(&shape, &pose, &tri, parry_normal, parry_depth, tau)
        });
        let depth_ok = (depth - parry_depth).abs() <= DEPTH_REL * size;
        // For a sphere or capsule outside the surface, an f64 reference over the
        // triangles near it settles normals the separation test cannot see.
        let near = (0..surface.triangles())
            .map(|t| surface.triangle(t))
            .filter(|tri| parry_triangle(&shape, &pose, tri).is_some());
        let reference_sides_with_us =
            rounded_reference(&shape, &pose, near).is_some_and(|(n, d)| {
                let band = (DEPTH_REL * size) as f64;
                let (ours_err, theirs_err) =
                    ((depth as f64 - d).abs(), (parry_depth as f64 - d).abs());
                let ours = angle(normal, n.as_vec3()) <= NORMAL_RAD && ours_err <= band;
                let theirs = angle(parry_normal, n.as_vec3()) <= NORMAL_RAD && theirs_err <= band;
                ours && !theirs
            });
        // parry wrong on our triangle, so its composite answer cannot be trusted: its own
        // contact with that triangle agrees with our claim and is deeper than the
        // composite answer (the composite missed it), or fails the separation test
        // where ours passes (deeper than the composite answer, ours is the deepest).
        let parry_agrees_on_ours =
            parry_triangle(&shape, &pose, &ours_tri).is_some_and(|(d, n)| {
                let missed = (d - depth).abs() <= DEPTH_REL * size
                    && angle(n, normal) <= NORMAL_RAD
                    && d > parry_depth + DEPTH_REL * size;
                let gap = (depth - d).abs() / depth.max(d);
                let tau = (0.5 * gap).clamp(2.0 * DEPTH_REL, 0.01);
                let wrong = ours_ok
                    && depth > parry_depth
                    && !triangle_depth_is_minimal(&shape, &pose, &ours_tri, n, d, tau);
                missed || wrong
            });
        if (ours_ok && !parry_ok) || reference_sides_with_us || parry_agrees_on_ours {
            tally.parry_wrong += 1;
        } else if ours_ok && parry_ok && depth_ok {
            tally.ties += 1;
        } else if matches!(kind, Kind::Box | Kind::Convex)
            && is_face_normal(normal, &shape, &pose, &ours_tri)
            && depth >= parry_depth - DEPTH_REL * size
            && depth <= FACE_PREFERENCE * parry_depth + DEPTH_REL * size
            && triangle_depth_is_minimal(&shape, &pose, &ours_tri, normal, depth, 0.01)
        {
            tally.face_preferred += 1;
        } else {
            tally.mismatches += 1;
            if shown < 5 {
                shown += 1;
                let text = format!(
                    "{name}: ours depth {depth} n {normal:?} tri {tri_id} (sep test {ours_ok}), parry depth {parry_depth} n {parry_normal:?} tri {:?} (sep test {parry_ok}), parry on our triangle {:?}\n  {shape:?} {pose:?}",
                    parry_tri.map(|p| p.0),
                    parry_triangle(&shape, &pose, &ours_tri)
                );
                eprintln!("{}", &text[..text.len().min(1500)]);
            }
        }
    }
    print_tally(&name, &tally);
    tally
}

/// A random compound of 2–3 children of the given kinds within 0.8 of its origin.
fn random_compound(rng: &mut Rng) -> (Compound, f32) {
    let kinds = [Kind::Sphere, Kind::Capsule, Kind::Box, Kind::Convex];
    let n = 2 + rng.below(2);
    let mut reach: f32 = 0.0;
    let children = (0..n)
        .map(|_| {
            let kind = kinds[rng.below(4)];
            let (shape, r) = random_shape(rng, kind);
            let offset = rng.vec_in(0.8);
            reach = reach.max(offset.length() + r);
            (Pose::new(offset, rng.rotation()).unwrap(), shape)
        })
        .collect();
    (Compound::new(children).unwrap(), reach)
}

/// A compound against a primitive (through parry's `Compound`), a surface or another
/// compound (child by child against parry's composite, parry having no composite–
/// composite `query::contact`).
fn run_compound(other: &str, seed: u64) -> Tally {
    let name = format!("compound_{other}");
    let mut rng = Rng::new(seed);
    let surface = match other {
        "trimesh" => Some(terrain_mesh(seed)),
        "heightfield" => Some(terrain_field(seed)),
        _ => None,
    };
    let parry_surface = surface.as_ref().map(|s| s.parry());
    let mut tally = Tally::default();
    let mut shown = 0;
    let mut attempts = 0;
    while tally.cases < CASES {
        attempts += 1;
        assert!(attempts < 50 * CASES, "{name}: too few penetrating poses");
        let (compound, reach) = random_compound(&mut rng);
        let pc = compound_to_parry(&compound);
        // The other collider, its pose, and parry's view of it.
        enum Other {
            Prim(Shape, Pose),
            Comp(Compound, Pose),
            Surf,
        }
        let (pose, thing) = match (other, &surface) {
            (_, Some(s)) => {
                let (on, up) = s.sample(&mut rng, 2.5);
                (
                    Pose::new(
                        on + up * rng.range(-0.3 * reach, 0.8 * reach),
                        rng.rotation(),
                    )
                    .unwrap(),
                    Other::Surf,
                )
            }
            ("compound", None) => {
                let pose = Pose::new(rng.vec_in(1.0), rng.rotation()).unwrap();
                let (b, rb) = random_compound(&mut rng);
                let pb = Pose::new(
                    pose.translation + rng.direction() * rng.range(0.0, reach + rb),
                    rng.rotation(),
                )
                .unwrap();
                (pose, Other::Comp(b, pb))
            }
            (_, None) => {
                let kind = if other == "sphere" {
                    Kind::Sphere
                } else {
                    Kind::Box
                };
                let pose = Pose::new(rng.vec_in(1.0), rng.rotation()).unwrap();
                let (b, rb) = random_shape(&mut rng, kind);
                let pb = Pose::new(
                    pose.translation + rng.direction() * rng.range(0.0, reach + rb),
                    rng.rotation(),
                )
                .unwrap();
                (pose, Other::Prim(b, pb))
            }
        };
        let qa = PPose::from_parts(pose.translation, pose.rotation);
        // parry's answer, and per child (ours → parry's child index) for judging.
        let reference = match &thing {
            Other::Prim(b, pb) => {
                let (sb, qb) = to_parry(b, pb);
                parry3d::query::contact(&qa, &pc, &qb, &*sb, 0.0).unwrap()
            }
            Other::Surf => {
                let (ps, pp) = parry_surface.as_ref().unwrap();
                per_child_best(&compound, &pose, |s, q| {
                    parry3d::query::contact(q, s, pp, &**ps, 0.0).unwrap()
                })
            }
            Other::Comp(b, pb) => {
                let pcb = compound_to_parry(b);
                let qb = PPose::from_parts(pb.translation, pb.rotation);
                per_child_best(&compound, &pose, |s, q| {
                    parry3d::query::contact(q, s, &qb, &pcb, 0.0).unwrap()
                })
            }
        };
        let Some(reference) = reference else { continue };
        if reference.dist >= 0.0 {
            continue;
        }
        tally.cases += 1;
        let (parry_depth, parry_normal) = (-reference.dist, reference.normal1);
        let mut out = Vec::new();
        let b = match &thing {
            Other::Prim(b, pb) => (Collider::Shape(b), *pb),
            Other::Comp(b, pb) => (Collider::Compound(b), *pb),
            Other::Surf => (surface.as_ref().unwrap().collider(), Pose::IDENTITY),
        };
        contacts(
            Collider::Compound(&compound),
            &pose,
            b.0,
            &b.1,
            &OFF,
            &mut out,
        );
        let Some((depth, normal, ca, pb_part)) = deepest(&out) else {
            tally.mismatches += 1;
            if shown < 5 {
                shown += 1;
                eprintln!("{name}: no contact, parry depth {parry_depth}");
            }
            continue;
        };
        let size = reach;
        let depth_ok = (depth - parry_depth).abs() <= DEPTH_REL * size;
        if depth_ok && angle(normal, parry_normal) <= NORMAL_RAD {
            tally.agree += 1;
            continue;
        }
        let gap = (depth - parry_depth).abs() / depth.max(parry_depth);
        let tau = (0.5 * gap).clamp(2.0 * DEPTH_REL, 0.01);
        let (child_pose, child) = &compound.children()[ca as usize];
        let world = pose.mul_pose(child_pose);
        // Judge each claim on every part that could have made it; a claim passes if it
        // passes on one (parry does not say which part it used).
        let judge = |n: Vec3, d: f32| -> bool {
            compound.children().iter().any(|(cp, cs)| {
                let w = pose.mul_pose(cp);
                match &thing {
                    Other::Prim(b, pb) => depth_is_minimal(cs, &w, b, pb, n, d, tau),
                    Other::Comp(b, pb) => b
                        .children()
                        .iter()
                        .any(|(bp, bs)| depth_is_minimal(cs, &w, bs, &pb.mul_pose(bp), n, d, tau)),
                    Other::Surf => {
                        let s = surface.as_ref().unwrap();
                        (0..s.triangles()).any(|t| {
                            let tri = s.triangle(t);
                            parry_triangle(cs, &w, &tri).is_some()
                                && triangle_depth_is_minimal(cs, &w, &tri, n, d, tau)
                        })
                    }
                }
            })
        };
        let ours_ok = match &thing {
            Other::Prim(b, pb) => depth_is_minimal(child, &world, b, pb, normal, depth, tau),
            Other::Comp(b, pb) => {
                let (bp, bs) = &b.children()[pb_part as usize];
                depth_is_minimal(child, &world, bs, &pb.mul_pose(bp), normal, depth, tau)
            }
            Other::Surf => {
                let tri = surface.as_ref().unwrap().triangle(pb_part);
                triangle_depth_is_minimal(child, &world, &tri, normal, depth, tau)
            }
        };
        let parry_ok = judge(parry_normal, parry_depth);
        // Two primitives: the f64 reference of tests/contact_oracle.rs where it exists.
        let reference_sides_with_us = match &thing {
            Other::Prim(b, pb) => reference_f64(child, &world, b, pb),
            Other::Comp(b, pb) => {
                let (bp, bs) = &b.children()[pb_part as usize];
                reference_f64(child, &world, bs, &pb.mul_pose(bp))
            }
            Other::Surf => None,
        }
        .is_some_and(|(n, d)| {
            let near = |x: Vec3| n.is_none_or(|n| angle(x, n.as_vec3()) <= NORMAL_RAD);
            let band = (DEPTH_REL * size) as f64;
            let (ours_err, theirs_err) = ((depth as f64 - d).abs(), (parry_depth as f64 - d).abs());
            near(normal)
                && ours_err <= band
                && (!near(parry_normal) || theirs_err > 10.0 * ours_err + 1e-6 * size as f64)
        });
        if (ours_ok && !parry_ok) || reference_sides_with_us {
            tally.parry_wrong += 1;
        } else if ours_ok && parry_ok && depth_ok {
            tally.ties += 1;
        } else if ours_ok
            && depth >= parry_depth - DEPTH_REL * size
            && depth <= FACE_PREFERENCE * parry_depth + DEPTH_REL * size
            && matches!(child, Shape::Box { .. } | Shape::Convex(_))
        {
            tally.face_preferred += 1;
        } else {
            tally.mismatches += 1;
            if shown < 5 {
                shown += 1;
                eprintln!(
                    "{name}: ours depth {depth} n {normal:?} child {ca} part {pb_part} (sep {ours_ok}), parry depth {parry_depth} n {parry_normal:?} (sep {parry_ok})"
                );
            }
        }
    }
    print_tally(&name, &tally);
    tally
}

/// The deepest of parry's contacts of each child (world poses) with the other collider.
fn per_child_best(
    compound: &Compound,
    pose: &Pose,
    mut contact: impl FnMut(&dyn PShape, &PPose) -> Option<parry3d::query::Contact>,
) -> Option<parry3d::query::Contact> {
    compound
        .children()
        .iter()
        .filter_map(|(cp, cs)| {
            let (s, q) = to_parry(cs, &pose.mul_pose(cp));
            contact(&*s, &q)
        })
        .min_by(|a, b| a.dist.total_cmp(&b.dist))
}

fn print_tally(name: &str, t: &Tally) {
    println!(
        "contact {name} cases={} agree={} parry_wrong={} mismatches={} ties={} face_preferred={}",
        t.cases, t.agree, t.parry_wrong, t.mismatches, t.ties, t.face_preferred
    );
}

fn check(name: &str, t: Tally) {
    assert_eq!(t.mismatches, 0, "{name}: {t:?}");
    assert!(4 * (t.ties + t.face_preferred) <= t.cases, "{name}: {t:?}");
}

#[test]
fn sphere_trimesh() {
    check(
        "sphere_trimesh",
        run_surface(Kind::Sphere, &terrain_mesh(1), 101),
    );
}
#[test]
fn capsule_trimesh() {
    check(
        "capsule_trimesh",
        run_surface(Kind::Capsule, &terrain_mesh(2), 102),
    );
}
#[test]
fn box_trimesh() {
    check("box_trimesh", run_surface(Kind::Box, &terrain_mesh(3), 103));
}
#[test]
fn convex_trimesh() {
    check(
        "convex_trimesh",
        run_surface(Kind::Convex, &terrain_mesh(4), 104),
    );
}
#[test]
fn sphere_heightfield() {
    check(
        "sphere_heightfield",
        run_surface(Kind::Sphere, &terrain_field(5), 105),
    );
}
#[test]
fn capsule_heightfield() {
    check(
        "capsule_heightfield",
        run_surface(Kind::Capsule, &terrain_field(6), 106),
    );
}
#[test]
fn box_heightfield() {
    check(
        "box_heightfield",
        run_surface(Kind::Box, &terrain_field(7), 107),
    );
}
#[test]
fn convex_heightfield() {
    check(
        "convex_heightfield",
        run_surface(Kind::Convex, &terrain_field(8), 108),
    );
}
#[test]
fn compound_sphere() {
    check("compound_sphere", run_compound("sphere", 109));
}
#[test]
fn compound_box() {
    check("compound_box", run_compound("box", 110));
}
#[test]
fn compound_trimesh() {
    check("compound_trimesh", run_compound("trimesh", 111));
}
#[test]
fn compound_heightfield() {
    check("compound_heightfield", run_compound("heightfield", 112));
}
#[test]
fn compound_compound() {
    check("compound_compound", run_compound("compound", 113));
}
