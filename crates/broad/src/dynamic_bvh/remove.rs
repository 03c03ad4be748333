//! Taking a leaf out: its sibling takes the parent's place.

use super::{DynamicBvh, NULL};

impl DynamicBvh {
    pub(super) fn remove_leaf(&mut self, leaf: u32) {
        if leaf == self.root {
            self.root = NULL;
            self.release(leaf);
            return;
        }
        let parent = self.nodes[leaf as usize].parent;
        let grand = self.nodes[parent as usize].parent;
        let pc = self.nodes[parent as usize].child;
        let sibling = if pc[0] == leaf { pc[1] } else { pc[0] };
        self.nodes[sibling as usize].parent = grand;
        self.replace_child(grand, parent, sibling);
        self.release(parent);
        self.release(leaf);
        self.fix_upwards(grand);
    }
}
