use crate::body::Body;
use impact_broad::{BroadPhase, Pair};

/// Collects the candidate pairs, sorted. The boxes are already current: the step that
/// moved the bodies refreshed them ([`refresh_boxes`]), as do adding and teleporting.
pub(crate) fn broad_phase(broad: &mut dyn BroadPhase, pairs: &mut Vec<Pair>) {
    broad.pairs(pairs);
}

/// Moves the AABBs of the bodies the step could have moved (awake dynamic ones; static
/// and sleeping bodies keep theirs) to their end-of-step poses and brings the broad
/// phase up to date, so world queries between steps see the bodies where they are.
pub(crate) fn refresh_boxes(
    bodies: &[Body],
    awake: &[u32],
    broad: &mut dyn BroadPhase,
    margin: f32,
) {
    for &i in awake {
        broad.update(i, bodies[i as usize].aabb(margin));
    }
    broad.refresh();
}
