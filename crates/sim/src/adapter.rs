//! The seam between the world and the crates it composes: which broad phase a scene
//! names, the contact manifold of a pair of shapes (reduced to the solver's four
//! points), and the polytope of a k-DOP body.

use crate::body::Body;
use crate::scene::{BodyError, BroadPhaseKind};
use crate::WorldConfig;
use impact_accel::contact::PartContact;
use impact_broad::{BroadPhase, BruteForce, DynamicBvh, SweepAndPrune, UniformGrid};
use impact_narrow::contact::{Manifold, Shape};
use impact_narrow::polytope::ConvexPolytope;
use impact_narrow::{Aabb, Kdop, Pose};

/// A boxed broad phase of the kind the scene names. The dynamic BVH's fat margin is the
/// contact margin's tenfold: enough slack that resting and slowly moving bodies do not
/// touch the tree every step.
pub(crate) fn make_broad_phase(kind: BroadPhaseKind, margin: f32) -> Box<dyn BroadPhase + Send> {
    match kind {
        BroadPhaseKind::BruteForce => Box::new(BruteForce::new()),
        BroadPhaseKind::SweepAndPrune => Box::new(SweepAndPrune::new()),
        BroadPhaseKind::UniformGrid(cell) => Box::new(UniformGrid::with_cell_size(cell)),
        BroadPhaseKind::DynamicBvh => Box::new(DynamicBvh::new((10.0 * margin).max(0.05))),
    }
}

/// The manifold of `a` at `pose_a` against `b` at `pose_b`, with points up to
/// `cfg.margin` apart, normal from a to b: reduced to at most 4 points when
/// `cfg.reduce_contacts` (the default), raw otherwise.
#[inline]
pub(crate) fn manifold(
    a: &Shape,
    pose_a: &Pose,
    b: &Shape,
    pose_b: &Pose,
    cfg: &WorldConfig,
) -> Option<Manifold> {
    let mut m = impact_narrow::contact::contact(a, pose_a, b, pose_b, cfg.margin)?;
    if cfg.reduce_contacts {
        m.reduce_in_place();
    }
    Some(m)
}

/// The polytope of a k-DOP given by its slabs (length 6, 14, 18 or 26, checked by the
/// scene), or an error if the slabs are malformed or leave nothing.
pub(crate) fn kdop_polytope(slabs: &[f32]) -> Result<ConvexPolytope, BodyError> {
    fn build<const K: usize>(slabs: &[f32]) -> Result<ConvexPolytope, BodyError> {
        let array: [f32; K] = slabs
            .try_into()
            .map_err(|_| BodyError::KdopSlabCount { count: slabs.len() })?;
        Ok(ConvexPolytope::from_kdop(&Kdop::<K>::new(array)?))
    }
    let polytope = match slabs.len() {
        6 => build::<6>(slabs)?,
        14 => build::<14>(slabs)?,
        18 => build::<18>(slabs)?,
        26 => build::<26>(slabs)?,
        count => return Err(BodyError::KdopSlabCount { count }),
    };
    if polytope.is_empty() || polytope.volume() <= 0.0 {
        return Err(BodyError::KdopEmpty);
    }
    Ok(polytope)
}

/// One piece of a body for contacts: the body's primitive, one compound child (its
/// world pose and index), or the body's whole mesh or heightfield.
#[derive(Clone, Copy)]
enum Piece<'a> {
    Shape(&'a Shape, Pose, u32),
    Surface(impact_accel::contact::Collider<'a>),
}

/// The pieces of `body` whose boxes may meet `other` (the other body's box, grown by the
/// margin), each given to `visit`.
fn pieces<'a>(body: &'a Body, other: &Aabb, margin: f32, visit: &mut dyn FnMut(Piece<'a>)) {
    use impact_accel::contact::Collider;
    match body.collider() {
        Collider::Shape(s) => visit(Piece::Shape(s, body.pose, 0)),
        Collider::Compound(c) => {
            for (i, (child, shape)) in c.children().iter().enumerate() {
                let b = crate::body::moved_aabb(&c.child_aabb(i), &body.pose, margin);
                if b.min.cmple(other.max).all() && other.min.cmple(b.max).all() {
                    visit(Piece::Shape(shape, body.pose.mul_pose(child), i as u32));
                }
            }
        }
        surface => visit(Piece::Surface(surface)),
    }
}

/// Every manifold of a pair with a mesh, heightfield or compound body, one per touching
/// part pair, into `out` (cleared): normal from `a` to `b`, `part_a` and `part_b` the
/// compound child (0 for a primitive) or surface triangle of each. Allocates nothing once
/// `candidates` and `out` have grown: compounds are walked here child by child (a few
/// each), so that only primitive–primitive and primitive–surface contacts are asked of
/// impact-accel.
pub(crate) fn part_contacts(
    a: &Body,
    b: &Body,
    options: &impact_accel::contact::ContactOptions,
    candidates: &mut Vec<u32>,
    out: &mut Vec<PartContact>,
) {
    use impact_accel::contact::{shape_heightfield, shape_mesh_with, Collider};
    out.clear();
    let margin = options.margin.max(0.0);
    let (box_a, box_b) = (a.aabb(margin), b.aabb(margin));
    // `shape` (part `part`) against the surface `s` of `body`, appended to `out`.
    let mut against = |shape: &Shape,
                       pose: &Pose,
                       part: u32,
                       s: Collider,
                       body: &Body,
                       out: &mut Vec<PartContact>| {
        match s {
            Collider::Mesh(m) => {
                shape_mesh_with(shape, pose, m, &body.pose, options, part, candidates, out)
            }
            Collider::HeightField(h) => {
                shape_heightfield(shape, pose, h, &body.pose, options, part, out)
            }
            _ => {}
        }
    };
    pieces(a, &box_b, margin, &mut |pa| {
        pieces(b, &box_a, margin, &mut |pb| match (pa, pb) {
            (Piece::Shape(sa, pose_a, ia), Piece::Shape(sb, pose_b, ib)) => {
                if let Some(manifold) =
                    impact_narrow::contact::contact(sa, &pose_a, sb, &pose_b, margin)
                {
                    out.push(PartContact {
                        part_a: ia,
                        part_b: ib,
                        manifold,
                    });
                }
            }
            (Piece::Shape(sa, pose_a, ia), Piece::Surface(s)) => {
                against(sa, &pose_a, ia, s, b, out);
            }
            (Piece::Surface(s), Piece::Shape(sb, pose_b, ib)) => {
                let start = out.len();
                against(sb, &pose_b, ib, s, a, out);
                for c in &mut out[start..] {
                    std::mem::swap(&mut c.part_a, &mut c.part_b);
                    c.manifold = std::mem::take(&mut c.manifold).flipped();
                }
            }
            // Two static surfaces never touch.
            (Piece::Surface(_), Piece::Surface(_)) => {}
        });
    });
}
