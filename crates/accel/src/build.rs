//! Topology of the hierarchy: median or binned-SAH splits over the triangles' centroids,
//! nodes in pre-order (a parent before its children, so a reverse sweep is bottom-up).

use glam::{Vec3, Vec3A};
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

/// A triangle as the builder sees it: its box, centroid and index, kept together and
/// partitioned in place so every pass reads memory in order.
#[derive(Clone, Copy)]
#[repr(C, align(16))]
struct Prim {
    lo: Vec3,
    id: u32,
    hi: Vec3,
    _pad: u32,
}

impl Prim {
    #[inline(always)]
    fn lo(&self) -> Vec3A {
        self.lo.into()
    }
    #[inline(always)]
    fn hi(&self) -> Vec3A {
        self.hi.into()
    }
    /// Twice the centroid (the factor ½ cancels in every comparison and bin).
    #[inline(always)]
    fn centroid2(&self) -> Vec3A {
        self.lo() + self.hi()
    }
}

struct Builder {
    prims: Vec<Prim>,
    bins: Box<Bins>,
    nodes: Vec<[Link; 2]>,
    options: BuildOptions,
}

#[inline]
fn half_area(lo: Vec3A, hi: Vec3A) -> f32 {
    let d = (hi - lo).max(Vec3A::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// Builds the topology over triangles given by their boxes.
pub(crate) fn build(boxes: &[Aabb], options: BuildOptions) -> Topology {
    let prims = boxes
        .iter()
        .enumerate()
        .map(|(i, b)| Prim {
            lo: b.min,
            id: i as u32,
            hi: b.max,
            _pad: 0,
        })
        .collect();
    let mut b = Builder {
        prims,
        bins: Box::new(Bins {
            lo: [[Vec3A::INFINITY; MAX_BINS]; 3],
            hi: [[Vec3A::NEG_INFINITY; MAX_BINS]; 3],
            n: [[0; MAX_BINS]; 3],
        }),
        nodes: Vec::with_capacity(2 * boxes.len() / options.max_leaf.max(1) as usize + 1),
        options: BuildOptions {
            max_leaf: options.max_leaf.clamp(1, 16),
            split: match options.split {
                Split::Sah { bins } => Split::Sah {
                    bins: bins.clamp(2, MAX_BINS as u32),
                },
                s => s,
            },
        },
    };
    let (clo, chi) = centroid_bounds(&b.prims);
    let root = b.split(0, boxes.len(), 0, clo, chi);
    Topology {
        order: b.prims.iter().map(|p| p.id).collect(),
        nodes: b.nodes,
        root,
    }
}

const MAX_BINS: usize = 64;

/// Per-axis bins of the SAH sweep.
struct Bins {
    lo: [[Vec3A; MAX_BINS]; 3],
    hi: [[Vec3A; MAX_BINS]; 3],
    n: [[u32; MAX_BINS]; 3],
}

impl Builder {
    fn split(&mut self, lo: usize, hi: usize, depth: u32, clo: Vec3A, chi: Vec3A) -> Link {
        let count = hi - lo;
        let leaf = Link {
            index: lo as u32,
            count: count as u32,
        };
        if count <= 1 {
            return leaf;
        }
        let median = |b: &mut Builder| {
            let mid = b.median(lo, hi, clo, chi);
            let (l, r) = b.prims[lo..hi].split_at(mid - lo);
            (mid, centroid_bounds(l), centroid_bounds(r))
        };
        let (mid, (llo, lhi), (rlo, rhi)) = match self.options.split {
            Split::Sah { bins } if depth < MEDIAN_DEPTH => {
                // Small nodes get as many bins as triangles: more only cost sweeps.
                match self.sah(lo, hi, clo, chi, (bins as usize).min(count.max(4))) {
                    Some(Some(split)) => split,
                    Some(None) => return leaf,
                    None => median(self),
                }
            }
            _ => {
                if count <= self.options.max_leaf as usize {
                    return leaf;
                }
                median(self)
            }
        };
        let index = self.nodes.len() as u32;
        self.nodes.push([leaf; 2]);
        let left = self.split(lo, mid, depth + 1, llo, lhi);
        let right = self.split(mid, hi, depth + 1, rlo, rhi);
        self.nodes[index as usize] = [left, right];
        Link { index, count: 0 }
    }

    /// Object median along the widest centroid axis (ties by triangle index, so the
    /// split is deterministic).
    fn median(&mut self, lo: usize, hi: usize, clo: Vec3A, chi: Vec3A) -> usize {
        let axis = (chi - clo).max_position();
        let mid = lo + (hi - lo) / 2;
        self.prims[lo..hi].select_nth_unstable_by(mid - lo, |a, b| {
            a.centroid2()[axis]
                .total_cmp(&b.centroid2()[axis])
                .then(a.id.cmp(&b.id))
        });
        mid
    }

    /// The SAH split: `Some(Some((mid, left centroid box, right centroid box)))` to split
    /// there, `Some(None)` for a leaf (cheaper than any split and small enough), `None`
    /// when no plane separates the centroids.
    #[allow(clippy::type_complexity)]
    fn sah(
        &mut self,
        lo: usize,
        hi: usize,
        clo: Vec3A,
        chi: Vec3A,
        bins: usize,
    ) -> Option<Option<(usize, (Vec3A, Vec3A), (Vec3A, Vec3A))>> {
        let count = hi - lo;
        let extent = chi - clo;
        let scale = Vec3A::select(
            extent.cmpgt(Vec3A::ZERO),
            Vec3A::splat(bins as f32) / extent,
            Vec3A::ZERO,
        );
        let b = &mut *self.bins;
        for axis in 0..3 {
            b.lo[axis][..bins].fill(Vec3A::INFINITY);
            b.hi[axis][..bins].fill(Vec3A::NEG_INFINITY);
            b.n[axis][..bins].fill(0);
        }
        // One pass bins every axis.
        for p in &self.prims[lo..hi] {
            // The scaled offsets are ≥ 0, so the one-instruction signed conversion is
            // exact where the unsigned one would go component by component.
            let k = ((p.centroid2() - clo) * scale)
                .as_ivec3()
                .clamp(glam::IVec3::ZERO, glam::IVec3::splat(bins as i32 - 1));
            for axis in 0..3 {
                let k = k[axis] as usize;
                b.lo[axis][k] = b.lo[axis][k].min(p.lo());
                b.hi[axis][k] = b.hi[axis][k].max(p.hi());
                b.n[axis][k] += 1;
            }
        }
        let mut best = (f32::INFINITY, 0usize, 0usize);
        let (mut parent_lo, mut parent_hi) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
        for axis in 0..3 {
            if extent[axis].is_nan() || extent[axis] <= 0.0 {
                continue;
            }
            let (bl, bh, bn) = (&b.lo[axis], &b.hi[axis], &b.n[axis]);
            // Sweep from the right, then from the left, costing each plane.
            let mut right_cost = [0.0f32; MAX_BINS];
            let (mut rlo, mut rhi, mut rn) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY, 0u32);
            for k in (1..bins).rev() {
                rlo = rlo.min(bl[k]);
                rhi = rhi.max(bh[k]);
                rn += bn[k];
                right_cost[k] = if rn > 0 {
                    half_area(rlo, rhi) * rn as f32
                } else {
                    0.0
                };
            }
            let (mut llo, mut lhi, mut ln) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY, 0u32);
            for k in 0..bins - 1 {
                llo = llo.min(bl[k]);
                lhi = lhi.max(bh[k]);
                ln += bn[k];
                if ln == 0 || ln as usize == count {
                    continue;
                }
                let cost = half_area(llo, lhi) * ln as f32 + right_cost[k + 1];
                if cost < best.0 {
                    best = (cost, axis, k + 1);
                }
            }
            parent_lo = parent_lo.min(llo.min(bl[bins - 1]));
            parent_hi = parent_hi.max(lhi.max(bh[bins - 1]));
        }
        if !best.0.is_finite() {
            return None;
        }
        let parent = half_area(parent_lo, parent_hi);
        // Traversal costs one triangle test; a leaf costs its triangles.
        let split_cost = 1.0
            + if parent > 0.0 {
                best.0 / parent
            } else {
                count as f32
            };
        if count <= self.options.max_leaf as usize && split_cost >= count as f32 {
            return Some(None);
        }
        let (_, axis, plane) = best;
        // The partition also bounds both sides' centroids, saving a pass over each.
        let slice = &mut self.prims[lo..hi];
        let mut left = 0;
        let (mut llo, mut lhi) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
        let (mut rlo, mut rhi) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
        let (origin, scale) = (clo[axis], scale[axis]);
        for j in 0..slice.len() {
            let c = slice[j].centroid2();
            if bin_of(c[axis], origin, scale, bins) < plane {
                slice.swap(left, j);
                left += 1;
                llo = llo.min(c);
                lhi = lhi.max(c);
            } else {
                rlo = rlo.min(c);
                rhi = rhi.max(c);
            }
        }
        Some(Some((lo + left, (llo, lhi), (rlo, rhi))))
    }
}

/// The box of the (doubled) centroids.
fn centroid_bounds(prims: &[Prim]) -> (Vec3A, Vec3A) {
    let (mut lo, mut hi) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
    for p in prims {
        let c = p.centroid2();
        lo = lo.min(c);
        hi = hi.max(c);
    }
    (lo, hi)
}

/// The bin of a coordinate, converted as the binning pass does (`as_ivec3`, clamped), so
/// the partition agrees with the counts the split was chosen on.
#[inline]
fn bin_of(x: f32, origin: f32, scale: f32, bins: usize) -> usize {
    (((x - origin) * scale) as i32).clamp(0, bins as i32 - 1) as usize
}
