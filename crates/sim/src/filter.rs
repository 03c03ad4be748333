//! Collision groups: which bodies may touch, and which bodies a world query sees.

use serde::{Deserialize, Serialize};

/// Collision groups as two bit masks, the scheme of Box2D's filters and rapier's
/// `InteractionGroups`: a body belongs to the groups set in `memberships` and interacts
/// with the groups set in `filter`. Two bodies interact when each one's memberships meet
/// the other's filter, so either side can refuse a pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename = "Groups")]
pub struct CollisionGroups {
    /// The groups this body belongs to.
    pub memberships: u32,
    /// The groups this body interacts with.
    pub filter: u32,
}

impl CollisionGroups {
    /// Member of every group, interacting with every group (the default).
    pub const ALL: CollisionGroups = CollisionGroups {
        memberships: u32::MAX,
        filter: u32::MAX,
    };

    /// Groups from the two masks.
    pub const fn new(memberships: u32, filter: u32) -> CollisionGroups {
        CollisionGroups {
            memberships,
            filter,
        }
    }

    /// Whether bodies with these groups and `other`'s may interact (symmetric).
    pub const fn interacts(self, other: CollisionGroups) -> bool {
        (self.memberships & other.filter) != 0 && (other.memberships & self.filter) != 0
    }
}

impl Default for CollisionGroups {
    fn default() -> Self {
        CollisionGroups::ALL
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn either_side_can_refuse_a_pair() {
        let player = CollisionGroups::new(0b01, u32::MAX);
        let ghost = CollisionGroups::new(0b10, !0b01);
        assert!(!player.interacts(ghost));
        assert!(!ghost.interacts(player));
        assert!(player.interacts(CollisionGroups::ALL));
        assert!(CollisionGroups::ALL.interacts(CollisionGroups::ALL));
        assert!(!CollisionGroups::new(0, u32::MAX).interacts(CollisionGroups::ALL));
    }
}
