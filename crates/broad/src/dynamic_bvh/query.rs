//! Ray and AABB traversals: an iterative descent, nearer child first for rays so a
//! closest-hit search shrinks `max_t` early and skips what lies behind its hit.

use super::{DynamicBvh, NULL};
use crate::{boxes_overlap, FastRay};
use impact_narrow::{Aabb, Ray};

/// Entries of the traversal stack kept on the call stack. The height stays under
/// `2·log2(n) + 2` (at most 66 for `u32` ids), and a descent holds at most one entry
/// per level; a deeper tree (possible only between a burst of removals and the next
/// pair pass) continues the descent recursively rather than failing.
const STACK: usize = 72;

impl DynamicBvh {
    /// Ray descent from `root`; returns the `max_t` left when it ends.
    fn ray_from(
        &self,
        root: u32,
        fast: &FastRay,
        mut max_t: f32,
        visit: &mut dyn FnMut(u32, f32) -> f32,
    ) -> f32 {
        let mut stack = [(0u32, 0.0f32); STACK];
        let mut len = 0;
        let mut next = Some(root);
        loop {
            let node = match next.take() {
                Some(node) => node,
                None if len > 0 => {
                    len -= 1;
                    let (node, t) = stack[len];
                    if t > max_t {
                        continue;
                    }
                    node
                }
                None => return max_t,
            };
            let n = &self.nodes[node as usize];
            if n.is_leaf() {
                let id = n.body;
                if !self.stale[id as usize] {
                    if let Some(t) = fast.enters(&self.tight[id as usize], max_t) {
                        max_t = visit(id, t).min(max_t);
                    }
                }
                continue;
            }
            let [a, b] = n.child;
            let ta = fast.enters(&self.nodes[a as usize].aabb, max_t);
            let tb = fast.enters(&self.nodes[b as usize].aabb, max_t);
            let (near, far) = match (ta, tb) {
                (Some(x), Some(y)) if y < x => ((b, y), Some((a, x))),
                (Some(x), Some(y)) => ((a, x), Some((b, y))),
                (Some(x), None) => ((a, x), None),
                (None, Some(y)) => ((b, y), None),
                (None, None) => continue,
            };
            if let Some(far) = far {
                if len < STACK {
                    stack[len] = far;
                    len += 1;
                } else {
                    max_t = self.ray_from(far.0, fast, max_t, visit);
                }
            }
            next = Some(near.0);
        }
    }

    fn aabb_from(&self, root: u32, aabb: &Aabb, visit: &mut dyn FnMut(u32)) {
        let mut stack = [0u32; STACK];
        let mut len = 0;
        let mut next = Some(root);
        loop {
            let node = match next.take() {
                Some(node) => node,
                None if len > 0 => {
                    len -= 1;
                    stack[len]
                }
                None => return,
            };
            let n = &self.nodes[node as usize];
            if n.is_leaf() {
                let id = n.body;
                if !self.stale[id as usize] && boxes_overlap(&self.tight[id as usize], aabb) {
                    visit(id);
                }
                continue;
            }
            for child in n.child {
                if boxes_overlap(&self.nodes[child as usize].aabb, aabb) {
                    if next.is_none() {
                        next = Some(child);
                    } else if len < STACK {
                        stack[len] = child;
                        len += 1;
                    } else {
                        self.aabb_from(child, aabb, visit);
                    }
                }
            }
        }
    }

    /// The ray traversal: the tree, then the bodies not yet placed in it (inserted or
    /// moved out of their fat box since the last pair pass), which their ancestors'
    /// boxes do not cover.
    pub(super) fn ray_traverse_impl(
        &self,
        ray: &Ray,
        mut max_t: f32,
        visit: &mut dyn FnMut(u32, f32) -> f32,
    ) {
        let fast = FastRay::new(ray);
        if self.root != NULL {
            max_t = self.ray_from(self.root, &fast, max_t, visit);
        }
        for &id in &self.stale_ids {
            let i = id as usize;
            if self.present[i] {
                if let Some(t) = fast.enters(&self.tight[i], max_t) {
                    max_t = visit(id, t).min(max_t);
                }
            }
        }
    }

    /// The AABB traversal: the tree, then the bodies not yet placed in it.
    pub(super) fn aabb_traverse_impl(&self, aabb: &Aabb, visit: &mut dyn FnMut(u32)) {
        if self.root != NULL {
            self.aabb_from(self.root, aabb, visit);
        }
        for &id in &self.stale_ids {
            let i = id as usize;
            if self.present[i] && boxes_overlap(&self.tight[i], aabb) {
                visit(id);
            }
        }
    }
}
