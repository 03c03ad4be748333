use crate::body::Body;
use impact_broad::{BroadPhase, Pair};

/// Moves the AABBs of the bodies that can have moved (awake dynamic and kinematic ones;
/// static and sleeping bodies keep theirs) and collects the candidate pairs, sorted,
/// without the pairs whose collision groups do not interact (looked at only when
/// `groups`: some body has groups other than all).
pub(crate) fn broad_phase(
    bodies: &[Body],
    moving: [&[u32]; 2],
    broad: &mut dyn BroadPhase,
    margin: f32,
    groups: bool,
    pairs: &mut Vec<Pair>,
) {
    for &i in moving.into_iter().flatten() {
        broad.update(i, bodies[i as usize].aabb(margin));
    }
    broad.pairs(pairs);
    if !groups {
        return;
    }
    pairs.retain(|p| {
        bodies[p.lo as usize]
            .groups
            .interacts(bodies[p.hi as usize].groups)
    });
}
