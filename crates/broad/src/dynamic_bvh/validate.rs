//! The invariant check tests rely on.

use super::{DynamicBvh, NULL};

impl DynamicBvh {
    /// Checks the tree's invariants: links agree, every internal node's box contains its
    /// children's and its height is one more than theirs, every leaf's fat box contains
    /// its body's tight box, each present body has exactly one leaf (once refitted), and
    /// the height is within [`Self::height_bound`]. Meant for tests; O(n).
    pub fn validate(&self) -> Result<(), String> {
        if !self.stale_ids.is_empty() {
            return Err("stale bodies: call pairs() or refit() first".into());
        }
        let mut leaves = 0usize;
        if self.root != NULL {
            if self.nodes[self.root as usize].parent != NULL {
                return Err("root has a parent".into());
            }
            leaves = self.validate_node(self.root)?;
        }
        if leaves != self.live {
            return Err(format!("{leaves} leaves for {} bodies", self.live));
        }
        if self.height() > self.height_bound() {
            return Err(format!(
                "height {} > bound {}",
                self.height(),
                self.height_bound()
            ));
        }
        Ok(())
    }

    fn validate_node(&self, i: u32) -> Result<usize, String> {
        let n = &self.nodes[i as usize];
        if n.is_leaf() {
            let id = n.body as usize;
            if !self.present.get(id).copied().unwrap_or(false) || self.leaf_of[id] != i {
                return Err(format!("leaf {i} for absent or relinked body {id}"));
            }
            if !n.aabb.contains_aabb(&self.tight[id]) {
                return Err(format!("fat box of {id} does not contain its tight box"));
            }
            return Ok(1);
        }
        let mut count = 0;
        for c in n.child {
            let nc = &self.nodes[c as usize];
            if nc.parent != i {
                return Err(format!("child {c} of {i} points to parent {}", nc.parent));
            }
            if !n.aabb.contains_aabb(&nc.aabb) {
                return Err(format!("node {i} does not contain child {c}"));
            }
            count += self.validate_node(c)?;
        }
        let h = 1 + self.nodes[n.child[0] as usize]
            .height
            .max(self.nodes[n.child[1] as usize].height);
        if n.height != h {
            return Err(format!("node {i} height {} != {h}", n.height));
        }
        Ok(count)
    }
}
