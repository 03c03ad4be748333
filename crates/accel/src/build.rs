//! Topology of the hierarchy: median or binned-SAH splits over the triangles' centroids,
//! nodes in pre-order (a parent before its children, so a reverse sweep is bottom-up).

use glam::Vec3A;
use impact_narrow::Aabb;

/// How nodes are split.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Split {
    /// Object median along the widest axis of the centroids' box: fast, balanced.
    Median,
    /// Binned surface-area heuristic (Wald 2007, "On fast Construction of SAH-based
    /// Bounding Volume Hierarchies"): the best of `bins − 1` planes, on all three axes
    /// for nodes of 4,096 triangles or more and on the centroids' widest axis below.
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
    /// Most triangles per leaf, 1 to 16: a node of this many or fewer is a leaf.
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

/// A triangle as the builder sees it: its box, in two aligned lanes each read with one
/// load (the `w` lanes are zero and stay so). Partitioned in place, beside its mesh
/// index in [`Builder::ids`], so every pass reads memory in order.
#[derive(Clone, Copy)]
struct Prim {
    lo: Vec3A,
    hi: Vec3A,
}

impl Prim {
    /// Twice the centroid (the factor ½ cancels in every comparison and bin).
    #[inline(always)]
    fn centroid2(&self) -> Vec3A {
        self.lo + self.hi
    }
    /// One coordinate of [`Prim::centroid2`], read without the vector's per-axis match.
    #[inline(always)]
    fn centroid2_on(&self, axis: usize) -> f32 {
        self.lo.as_ref()[axis] + self.hi.as_ref()[axis]
    }
}

struct Builder {
    prims: Vec<Prim>,
    /// `ids[i]` is the mesh index of `prims[i]`.
    ids: Vec<u32>,
    bins: Box<Bins>,
    nodes: Vec<[Link; 2]>,
    options: BuildOptions,
}

#[inline]
fn half_area(lo: Vec3A, hi: Vec3A) -> f32 {
    let d = (hi - lo).max(Vec3A::ZERO);
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// Builds the topology over triangles given by their boxes (read once, straight into
/// the builder's own array).
pub(crate) fn build(boxes: impl ExactSizeIterator<Item = Aabb>, options: BuildOptions) -> Topology {
    let count = boxes.len();
    let prims: Vec<Prim> = boxes
        .map(|b| Prim {
            lo: b.min.into(),
            hi: b.max.into(),
        })
        .collect();
    let mut b = Builder {
        prims,
        ids: (0..count as u32).collect(),
        bins: Box::new(Bins {
            lo: [[Vec3A::INFINITY; MAX_BINS]; 3],
            hi: [[Vec3A::NEG_INFINITY; MAX_BINS]; 3],
            n: [[0; MAX_BINS]; 3],
        }),
        // A binary tree over `count` leaves has fewer nodes; unused capacity is never
        // touched, so never paged in.
        nodes: Vec::with_capacity(count),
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
    let root = b.split(0, count, 0, clo, chi);
    Topology {
        order: b.ids,
        nodes: b.nodes,
        root,
    }
}

const MAX_BINS: usize = 64;

/// Nodes of at least this many triangles are binned on all three axes, smaller ones on
/// the widest axis of their centroids only (Wald 2007). A pass over a large node streams
/// from memory, so the two extra axes cost little time there, and the top splits shape
/// the tree most; further down, where the pass runs from cache and binning is the
/// build's dominant cost, one axis triples its speed for a tree that traces within a few
/// per cent of the all-axes one.
const ALL_AXES_FROM: usize = 4096;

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
        // A node that fits a leaf is one, with no split costed: about a third of all
        // nodes are this small, and binning them, splitting them, fitting the extra
        // nodes and collapsing them again was a fifth of the build; the wide layout
        // flattens any subtree of up to four triangles into one packet anyway, and
        // pair queries reject a leaf's non-meeting triangles by their boxes.
        if count <= self.options.max_leaf as usize {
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
                    Some(split) => split,
                    // Coincident centroids (the two halves of a quad share their box):
                    // no plane separates them.
                    None => median(self),
                }
            }
            _ => median(self),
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
        // Rare (deep or degenerate nodes): pair each box with its index to select on both.
        let mut pairs: Vec<(Prim, u32)> = self.prims[lo..hi]
            .iter()
            .copied()
            .zip(self.ids[lo..hi].iter().copied())
            .collect();
        pairs.select_nth_unstable_by(mid - lo, |a, b| {
            a.0.centroid2_on(axis)
                .total_cmp(&b.0.centroid2_on(axis))
                .then(a.1.cmp(&b.1))
        });
        for (i, (p, id)) in pairs.into_iter().enumerate() {
            self.prims[lo + i] = p;
            self.ids[lo + i] = id;
        }
        mid
    }

    /// The SAH split: `Some((mid, left centroid box, right centroid box))`, or `None`
    /// when no plane separates the centroids.
    #[allow(clippy::type_complexity)]
    fn sah(
        &mut self,
        lo: usize,
        hi: usize,
        clo: Vec3A,
        chi: Vec3A,
        bins: usize,
    ) -> Option<(usize, (Vec3A, Vec3A), (Vec3A, Vec3A))> {
        let count = hi - lo;
        let extent = chi - clo;
        let scale = Vec3A::select(
            extent.cmpgt(Vec3A::ZERO),
            Vec3A::splat(bins as f32) / extent,
            Vec3A::ZERO,
        );
        let last = (bins - 1) as f32;
        let widest = extent.max_position();
        let axes = if count >= ALL_AXES_FROM {
            0..3
        } else {
            widest..widest + 1
        };
        let b = &mut *self.bins;
        for axis in axes.clone() {
            b.lo[axis][..bins].fill(Vec3A::INFINITY);
            b.hi[axis][..bins].fill(Vec3A::NEG_INFINITY);
            b.n[axis][..bins].fill(0);
        }
        if axes.len() == 3 {
            // One pass bins every axis.
            for p in &self.prims[lo..hi] {
                let k = bins_of(p.centroid2(), clo, scale, last);
                for (axis, &k) in k.iter().enumerate() {
                    b.lo[axis][k] = b.lo[axis][k].min(p.lo);
                    b.hi[axis][k] = b.hi[axis][k].max(p.hi);
                    b.n[axis][k] += 1;
                }
            }
        } else {
            let (bl, bh, bn) = (&mut b.lo[widest], &mut b.hi[widest], &mut b.n[widest]);
            let (origin, scale) = (clo[widest], scale[widest]);
            for p in &self.prims[lo..hi] {
                let k = bin_of(p.centroid2_on(widest), origin, scale, last);
                bl[k] = bl[k].min(p.lo);
                bh[k] = bh[k].max(p.hi);
                bn[k] += 1;
            }
        }
        let mut best = (f32::INFINITY, 0usize, 0usize);
        for axis in axes {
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
        }
        if !best.0.is_finite() {
            return None;
        }
        let (_, axis, plane) = best;
        // The partition also bounds both sides' centroids, saving a pass over each.
        let (slice, ids) = (&mut self.prims[lo..hi], &mut self.ids[lo..hi]);
        let mut left = 0;
        let (mut llo, mut lhi) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
        let (mut rlo, mut rhi) = (Vec3A::INFINITY, Vec3A::NEG_INFINITY);
        let (origin, scale) = (clo[axis], scale[axis]);
        for j in 0..slice.len() {
            let c = slice[j].centroid2();
            if bin_of(slice[j].centroid2_on(axis), origin, scale, last) < plane {
                slice.swap(left, j);
                ids.swap(left, j);
                left += 1;
                llo = llo.min(c);
                lhi = lhi.max(c);
            } else {
                rlo = rlo.min(c);
                rhi = rhi.max(c);
            }
        }
        Some((lo + left, (llo, lhi), (rlo, rhi)))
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

/// The bins of a (doubled) centroid on the three axes.
#[inline(always)]
fn bins_of(c2: Vec3A, origin: Vec3A, scale: Vec3A, last: f32) -> [usize; 3] {
    let x: [f32; 3] = ((c2 - origin) * scale).into();
    x.map(|x| bin_index(x, last))
}

/// The bin of one coordinate, by the same operations as [`bins_of`] on its lane, so the
/// partition agrees with the counts the split was chosen on.
#[inline(always)]
fn bin_of(c2: f32, origin: f32, scale: f32, last: f32) -> usize {
    bin_index((c2 - origin) * scale, last)
}

/// A scaled offset clamped to the bins `0..=last` in floating point (a NaN, from
/// coordinates near the float range's end, lands in bin 0), so the conversion needs no
/// saturation.
#[inline(always)]
fn bin_index(x: f32, last: f32) -> usize {
    let x = if x > 0.0 { x } else { 0.0 };
    let x = if x < last { x } else { last };
    // SAFETY: `x` is in [0, last] with `last` < 64, so it fits in `u32` and the
    // conversion is an exact truncation.
    unsafe { x.to_int_unchecked::<u32>() as usize }
}
