use crate::body::Body;
use impact_broad::{BroadPhase, Pair};

/// Moves the AABBs of the bodies that can have moved (awake dynamic ones; static and
/// sleeping bodies keep theirs) and collects the candidate pairs, sorted.
pub(crate) fn broad_phase(
    bodies: &[Body],
    awake: &[u32],
    broad: &mut dyn BroadPhase,
    margin: f32,
    pairs: &mut Vec<Pair>,
) {
    for &i in awake {
        broad.update(i, bodies[i as usize].aabb(margin));
    }
    broad.pairs(pairs);
}
