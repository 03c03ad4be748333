//! The speed path of the AABB hierarchy: the binary tree collapsed into a 4-wide one with
//! the children's boxes in structure-of-arrays lanes (`Vec4` per coordinate: one SIMD
//! slab test for four boxes), near children first.
//!
//! The lanes hold the binary tree's own (padded) boxes, and the slab test is the same
//! conservative one (Ize 2013), so the wide traversal visits a superset of the leaves the
//! exact test would and answers exactly as the binary one.

use crate::bv::SLAB_FAR_SCALE;
use crate::triangle::PreparedRay;
use glam::{Vec3, Vec4};
use impact_narrow::Aabb;

/// Four children: boxes in lanes, links beside them; 128 bytes, two cache lines.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct Node4 {
    min: [Vec4; 3],
    max: [Vec4; 3],
    /// Wide-node index (`count == 0`) or first leaf position.
    pub child: [u32; 4],
    /// Triangles of a leaf lane (at most 16, the largest leaf the builder makes), 0 for
    /// an inner lane.
    pub count: [u8; 4],
    /// Lanes in use, as a bit mask.
    valid: u32,
}

/// A binary child as the collapse sees it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BinaryChild {
    pub bounds: Aabb,
    pub index: u32,
    pub count: u32,
}

/// Collapses the binary tree (children of each node via `children`) below the inner root
/// node `root` into wide nodes; the root is wide node 0. Also returns the number of wide
/// levels, which bounds the traversal stacks.
pub(crate) fn collapse(
    root: u32,
    children: &dyn Fn(u32) -> [BinaryChild; 2],
) -> (Vec<Node4>, usize) {
    let mut out = vec![empty()];
    let depth = fill(&mut out, 0, root, children);
    (out, depth)
}

/// The most entries a depth-first traversal of a wide tree of `depth` levels keeps on its
/// stack: three siblings left behind per level above, four children pushed at the bottom.
pub(crate) fn stack_bound(depth: usize) -> usize {
    3 * depth + 1
}

/// Runs `f` on a zeroed traversal stack of at least `need` entries. The stack lives on
/// the call stack and is sized to the tree, because zeroing a stack sized for the
/// deepest possible tree costs more than a whole traversal of a shallow one.
#[inline(always)]
pub(crate) fn with_stack<T: Copy, R>(need: usize, zero: T, f: impl FnOnce(&mut [T]) -> R) -> R {
    if need <= 32 {
        f(&mut [zero; 32])
    } else if need <= 96 {
        f(&mut [zero; 96])
    } else {
        f(&mut vec![zero; need])
    }
}

fn empty() -> Node4 {
    Node4 {
        min: [Vec4::ZERO; 3],
        max: [Vec4::ZERO; 3],
        child: [0; 4],
        count: [0; 4],
        valid: 0,
    }
}

fn fill(
    out: &mut Vec<Node4>,
    slot: usize,
    binary: u32,
    children: &dyn Fn(u32) -> [BinaryChild; 2],
) -> usize {
    let [first, second] = children(binary);
    let mut kids = [first, second, first, first];
    let mut n = 2;
    // Open the inner child with the largest box until there are four.
    while n < 4 {
        let open = kids[..n]
            .iter()
            .enumerate()
            .filter(|(_, k)| k.count == 0)
            .max_by(|a, b| a.1.bounds.half_area().total_cmp(&b.1.bounds.half_area()))
            .map(|(i, _)| i);
        let Some(i) = open else { break };
        let [a, b] = children(kids[i].index);
        kids.copy_within(i + 1..n, i + 2);
        kids[i] = a;
        kids[i + 1] = b;
        n += 1;
    }
    let mut node = empty();
    let mut pending = [(0usize, 0u32); 4];
    let mut inner = 0;
    for (lane, k) in kids[..n].iter().enumerate() {
        for axis in 0..3 {
            node.min[axis][lane] = k.bounds.min[axis];
            node.max[axis][lane] = k.bounds.max[axis];
        }
        node.valid |= 1 << lane;
        if k.count > 0 {
            node.child[lane] = k.index;
            // Leaves hold at most `BuildOptions::max_leaf` (≤ 16) triangles.
            node.count[lane] = k.count.min(u8::MAX as u32) as u8;
        } else {
            node.child[lane] = out.len() as u32;
            pending[inner] = (out.len(), k.index);
            inner += 1;
            out.push(empty());
        }
    }
    out[slot] = node;
    let mut below = 0;
    for &(slot, binary) in &pending[..inner] {
        below = below.max(fill(out, slot, binary, children));
    }
    1 + below
}

/// The ray in lane form.
pub(crate) struct WideRay {
    origin: [Vec4; 3],
    inv: [Vec4; 3],
}

impl WideRay {
    #[inline(always)]
    pub fn new(ray: &PreparedRay) -> WideRay {
        let (o, i): (Vec3, Vec3) = (ray.ray.origin, ray.inv_dir);
        WideRay {
            origin: [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)],
            inv: [Vec4::splat(i.x), Vec4::splat(i.y), Vec4::splat(i.z)],
        }
    }
}

impl Node4 {
    /// The entry distance of each lane and the mask of lanes entered within `max_t`.
    #[inline(always)]
    pub fn entries(&self, ray: &WideRay, max_t: f32) -> (Vec4, u32) {
        let t0x = (self.min[0] - ray.origin[0]) * ray.inv[0];
        let t1x = (self.max[0] - ray.origin[0]) * ray.inv[0];
        let t0y = (self.min[1] - ray.origin[1]) * ray.inv[1];
        let t1y = (self.max[1] - ray.origin[1]) * ray.inv[1];
        let t0z = (self.min[2] - ray.origin[2]) * ray.inv[2];
        let t1z = (self.max[2] - ray.origin[2]) * ray.inv[2];
        let near = t0x
            .min(t1x)
            .max(t0y.min(t1y))
            .max(t0z.min(t1z))
            .max(Vec4::ZERO);
        let far = (t0x.max(t1x).min(t0y.max(t1y)).min(t0z.max(t1z)) * SLAB_FAR_SCALE)
            .min(Vec4::splat(max_t));
        (near, near.cmple(far).bitmask() & self.valid)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn node4_fills_two_cache_lines() {
        assert_eq!(std::mem::size_of::<Node4>(), 128);
    }
}
