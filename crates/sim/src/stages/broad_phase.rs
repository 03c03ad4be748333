use crate::body::Body;
use impact_broad::{BroadPhase, Pair};

/// Collects the candidate pairs, sorted, without the pairs whose collision groups do not
/// interact (looked at only when `groups`: some body has groups other than all). The
/// boxes are already current: the step that moved the bodies refreshed them
/// ([`refresh_boxes`]), as do adding and teleporting.
pub(crate) fn broad_phase(
    bodies: &[Body],
    broad: &mut dyn BroadPhase,
    groups: bool,
    pairs: &mut Vec<Pair>,
) {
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

/// Moves the AABBs of the bodies the step could have moved (awake dynamic and kinematic
/// ones; static and sleeping bodies keep theirs) to their end-of-step poses and brings
/// the broad phase up to date, so world queries between steps see the bodies where they
/// are.
pub(crate) fn refresh_boxes(
    bodies: &[Body],
    moving: [&[u32]; 2],
    broad: &mut dyn BroadPhase,
    margin: f32,
) {
    for &i in moving.into_iter().flatten() {
        broad.update(i, bodies[i as usize].aabb(margin));
    }
    broad.refresh();
}
