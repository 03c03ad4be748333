//! Topology of the hierarchy: median or binned-SAH splits over the triangles' centroids,
//! nodes in pre-order (a parent before its children, so a reverse sweep is bottom-up).

use glam::Vec3;
use impact_narrow::Aabb;

/// How nodes are split.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Split {
    /// Object median along the widest axis of the centroids' box: fast, balanced.
    Median,
    /// Binned surface-area heuristic (Wald 2007, "On fast Construction of SAH-based
    /// Bounding Volume Hierarchies"): the best of `bins − 1` planes per axis.
    Sah {
        /// Bins per axis, 2 to 64.
        bins: u32,
    },
}

/// Build settings of a [`Bvh`](crate::Bvh).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BuildOptions {
    /// Split strategy.
    pub split: Split,
    /// Most triangles per leaf, 1 to 16.
    pub max_leaf: u32,
}

impl Default for BuildOptions {
    /// Binned SAH with 16 bins, at most 4 triangles per leaf.
    fn default() -> Self {
        BuildOptions {
            split: Split::Sah { bins: 16 },
            max_leaf: 4,
        }
    }
}

/// A child link: a node (`count == 0`, `index` into the nodes) or a leaf (`count`
/// triangles from `index` in leaf order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Link {
    pub index: u32,
    pub count: u32,
}

/// Past this depth splits fall back to the median, which halves the count, so no tree
/// is deeper than this plus 32 (the traversal stacks are sized by it).
const MEDIAN_DEPTH: u32 = 64;
/// Traversal stack size: enough for any tree this builder makes.
pub(crate) const STACK: usize = (MEDIAN_DEPTH + 40) as usize;

/// The built topology.
pub(crate) struct Topology {
    /// Leaf order: `order[i]` is the mesh triangle at position `i`.
    pub order: Vec<u32>,
    /// Children of each node.
    pub nodes: Vec<[Link; 2]>,
    /// The root link.
    pub root: Link,
}

struct Builder<'a> {
    centroids: &'a [Vec3],
    boxes: &'a [Aabb],
    order: Vec<u32>,
    nodes: Vec<[Link; 2]>,
    options: BuildOptions,
}

#[inline]
fn half_area(lo: Vec3, hi: Vec3) -> f32 {
    let d = (hi - lo).max(Vec3::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// Builds the topology over triangles given by their boxes (and centroids).
pub(crate) fn build(boxes: &[Aabb], options: BuildOptions) -> Topology {
    let centroids: Vec<Vec3> = boxes.iter().map(|b| (b.min + b.max) * 0.5).collect();
    let mut b = Builder {
        centroids: &centroids,
        boxes,
        order: (0..boxes.len() as u32).collect(),
        nodes: Vec::with_capacity(2 * boxes.len() / options.max_leaf.max(1) as usize + 1),
        options: BuildOptions {
            max_leaf: options.max_leaf.clamp(1, 16),
            split: match options.split {
                Split::Sah { bins } => Split::Sah { bins: bins.clamp(2, 64) },
                s => s,
            },
        },
    };
    let root = b.split(0, boxes.len(), 0);
    Topology {
        order: b.order,
        nodes: b.nodes,
        root,
    }
}

impl Builder<'_> {
    fn split(&mut self, lo: usize, hi: usize, depth: u32) -> Link {
        let count = hi - lo;
        let leaf = Link {
            index: lo as u32,
            count: count as u32,
        };
        if count <= 1 {
            return leaf;
        }
        let (mut clo, mut chi) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        for &i in &self.order[lo..hi] {
            clo = clo.min(self.centroids[i as usize]);
            chi = chi.max(self.centroids[i as usize]);
        }
        let mid = match self.options.split {
            Split::Sah { bins } if depth < MEDIAN_DEPTH => match self.sah(lo, hi, clo, chi, bins as usize) {
                Some(Some(mid)) => mid,
                Some(None) => return leaf,
                None => self.median(lo, hi, clo, chi),
            },
            _ => {
                if count <= self.options.max_leaf as usize {
                    return leaf;
                }
                self.median(lo, hi, clo, chi)
            }
        };
        let index = self.nodes.len() as u32;
        self.nodes.push([leaf; 2]);
        let left = self.split(lo, mid, depth + 1);
        let right = self.split(mid, hi, depth + 1);
        self.nodes[index as usize] = [left, right];
        Link { index, count: 0 }
    }

    /// Object median along the widest centroid axis (ties by triangle index, so the
    /// split is deterministic).
    fn median(&mut self, lo: usize, hi: usize, clo: Vec3, chi: Vec3) -> usize {
        let axis = (chi - clo).max_position();
        let mid = lo + (hi - lo) / 2;
        let c = self.centroids;
        self.order[lo..hi].select_nth_unstable_by(mid - lo, |&a, &b| {
            c[a as usize][axis]
                .total_cmp(&c[b as usize][axis])
                .then(a.cmp(&b))
        });
        mid
    }

    /// The SAH split: `Some(Some(mid))` to split there, `Some(None)` for a leaf (cheaper
    /// than any split and small enough), `None` when no plane separates the centroids.
    fn sah(&mut self, lo: usize, hi: usize, clo: Vec3, chi: Vec3, bins: usize) -> Option<Option<usize>> {
        let count = hi - lo;
        let extent = chi - clo;
        let mut best = (f32::INFINITY, 0usize, 0usize);
        let mut bin_lo = [Vec3::ZERO; 64];
        let mut bin_hi = [Vec3::ZERO; 64];
        let mut bin_n = [0u32; 64];
        let mut parent_lo = Vec3::INFINITY;
        let mut parent_hi = Vec3::NEG_INFINITY;
        for axis in 0..3 {
            if !(extent[axis] > 0.0) {
                continue;
            }
            let scale = bins as f32 / extent[axis];
            bin_lo[..bins].fill(Vec3::INFINITY);
            bin_hi[..bins].fill(Vec3::NEG_INFINITY);
            bin_n[..bins].fill(0);
            for &i in &self.order[lo..hi] {
                let k = bin_of(self.centroids[i as usize][axis], clo[axis], scale, bins);
                let b = &self.boxes[i as usize];
                bin_lo[k] = bin_lo[k].min(b.min);
                bin_hi[k] = bin_hi[k].max(b.max);
                bin_n[k] += 1;
            }
            // Sweep from the right, then from the left, costing each plane.
            let mut right_cost = [0.0f32; 64];
            let (mut rlo, mut rhi, mut rn) = (Vec3::INFINITY, Vec3::NEG_INFINITY, 0u32);
            for k in (1..bins).rev() {
                rlo = rlo.min(bin_lo[k]);
                rhi = rhi.max(bin_hi[k]);
                rn += bin_n[k];
                right_cost[k] = if rn > 0 { half_area(rlo, rhi) * rn as f32 } else { 0.0 };
            }
            let (mut llo, mut lhi, mut ln) = (Vec3::INFINITY, Vec3::NEG_INFINITY, 0u32);
            for k in 0..bins - 1 {
                llo = llo.min(bin_lo[k]);
                lhi = lhi.max(bin_hi[k]);
                ln += bin_n[k];
                if ln == 0 || ln as usize == count {
                    continue;
                }
                let cost = half_area(llo, lhi) * ln as f32 + right_cost[k + 1];
                if cost < best.0 {
                    best = (cost, axis, k + 1);
                }
            }
            parent_lo = parent_lo.min(llo.min(bin_lo[bins - 1]));
            parent_hi = parent_hi.max(lhi.max(bin_hi[bins - 1]));
        }
        if !best.0.is_finite() {
            return None;
        }
        let parent = half_area(parent_lo, parent_hi);
        // Traversal costs one triangle test; a leaf costs its triangles.
        let split_cost = 1.0 + if parent > 0.0 { best.0 / parent } else { count as f32 };
        if count <= self.options.max_leaf as usize && split_cost >= count as f32 {
            return Some(None);
        }
        let (_, axis, plane) = best;
        let scale = bins as f32 / extent[axis];
        let (c, origin) = (self.centroids, clo[axis]);
        let slice = &mut self.order[lo..hi];
        let mut left = 0;
        for j in 0..slice.len() {
            if bin_of(c[slice[j] as usize][axis], origin, scale, bins) < plane {
                slice.swap(left, j);
                left += 1;
            }
        }
        Some(Some(lo + left))
    }
}

#[inline]
fn bin_of(x: f32, origin: f32, scale: f32, bins: usize) -> usize {
    (((x - origin) * scale) as usize).min(bins - 1)
}
