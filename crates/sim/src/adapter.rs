//! The seam between the world and the crates it composes: which broad phase a scene
//! names, the contact manifold of a pair of shapes (reduced to the solver's four
//! points), and the polytope of a k-DOP body.

use crate::scene::{BodyError, BroadPhaseKind};
use crate::WorldConfig;
use impact_broad::{BroadPhase, BruteForce, DynamicBvh, SweepAndPrune, UniformGrid};
use impact_narrow::contact::{Manifold, Shape};
use impact_narrow::polytope::ConvexPolytope;
use impact_narrow::{Kdop, Pose};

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
