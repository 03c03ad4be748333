//! [`BspTree`]: a binary space partition built for point membership, with solid cells
//! for closed meshes.
//!
//! **Why not the mesh's own planes.** The classic autopartition splits by the planes of
//! the triangles themselves. On a smooth surface it degenerates: the tangent plane of a
//! locally convex patch has the whole patch behind it, so no plane of the mesh splits the
//! patch and the tree becomes one node per triangle of it (depth 596 on a 10⁴-triangle
//! torus, 5747 on a 10⁵ one, a membership descent 12× slower than ray parity through a
//! BVH). The planes here are *not* taken from the mesh: each cell is cut by an
//! axis-aligned plane chosen for balance: first a plane that cuts a large empty slab off
//! the triangles (the slab becomes a cell with no triangle), otherwise the best of the
//! median of the triangles' centres and the cell's middle on each axis by
//! `split_weight · cuts + |below − above|`, until a cell holds at most `leaf_size`
//! triangles or the depth bound is reached.
//!
//! **Solid cells.** A cell lists every triangle meeting its box grown by the pad `2τ`
//! (τ = 2⁻²⁰ × the mesh's [scale](crate::TriMesh::scale), the surface band of
//! [`membership`](crate::membership)). On a closed mesh, membership needs only an in/out
//! classification of the cells, made once at build time (by ray parity through a
//! hierarchy): a cell with no triangle is wholly inside or wholly outside; a cell with
//! triangles keeps a reference point at least `8τ` from every surface, with its status.
//! A query descends to the cell of its point, answers *inside* if one of the cell's
//! triangles is within τ (the surface counts as inside, exactly as brute force decides
//! it), and otherwise counts the crossings of the segment from the point to the reference
//! point with the cell's triangles (the segment stays in the convex cell, so every
//! triangle it can cross is listed there): odd flips the reference's status. The
//! watertight test's edge rule makes a segment through a shared edge or vertex cross
//! once; a segment running inside a triangle's plane, and a cell with no point far enough
//! from the surface, fall back to ray parity through the tree.
//!
//! The fragments of a triangle are its parts in each cell's exact box (the boxes tile the
//! root), clipped in f64.

use crate::build::BuildOptions;
use crate::bvh::{Bvh, MeshHit, TraversalStats};
use crate::clip::Polygon;
use crate::closest::point_triangle_distance_squared;
use crate::error::MeshError;
use crate::kdtree::{Clipped, KdCore};
use crate::membership::surface_tolerance;
use crate::mesh::TriMesh;
use crate::space::{pad_for, partition_queries, triangle_box, Partition};
use crate::triangle::{cross, Crossing, PreparedRay};
use glam::{DVec3, Vec3};
use impact_narrow::{Aabb, Ray, Volume};

/// Build settings of a [`BspTree`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BspOptions {
    /// Triangles a cell may hold before it is split, at least 1.
    pub leaf_size: u32,
    /// Weight of a triangle cut by a plane against one unit of imbalance between the
    /// two sides.
    pub split_weight: f32,
    /// Fraction of a cell's extent an empty slab must have to be cut off first, in
    /// `(0, 1]`.
    pub empty_slab: f32,
    /// Deepest level; 0 picks `8 + 1.3 log₂ n`, at most 48.
    pub max_depth: u32,
}

impl Default for BspOptions {
    /// Cells of at most 6 triangles, a cut weighing 1, empty slabs of a tenth cut off.
    fn default() -> Self {
        BspOptions {
            leaf_size: 6,
            split_weight: 1.0,
            empty_slab: 0.1,
            max_depth: 0,
        }
    }
}

/// A piece of a triangle in one cell: its corners (f64, in the triangle's plane).
#[derive(Clone, Debug, PartialEq)]
pub struct Fragment {
    /// The mesh triangle it is part of.
    pub triangle: u32,
    /// Corners of the convex piece, in the triangle's winding.
    pub corners: Vec<DVec3>,
}

/// What a cell knows about membership.
#[derive(Clone, Copy, Debug)]
enum Cell {
    /// No triangle: wholly inside.
    Inside,
    /// No triangle: wholly outside.
    Outside,
    /// Triangles, and a point far from all of them whose status is known.
    Reference { point: Vec3, inside: bool },
    /// No point far enough from the surface: ray parity decides.
    Unknown,
}

/// A BSP tree over a [`TriMesh`].
///
/// ```
/// use impact_accel::{generate, Brute, BspOptions, BspTree};
/// use glam::Vec3;
/// let mesh = generate::torus(1.0, 0.4, 32, 16).unwrap();
/// let tree = BspTree::build(&mesh, BspOptions::default()).unwrap();
/// assert!(tree.is_solid());
/// assert!(tree.contains_point(Vec3::new(1.0, 0.0, 0.0)) && !tree.contains_point(Vec3::ZERO));
/// ```
#[derive(Clone, Debug)]
pub struct BspTree {
    core: KdCore,
    /// Per cell (leaf), when solid.
    cells: Vec<Cell>,
    /// Zero-area triangles: no cell of their own, tested by every query.
    flat: Vec<u32>,
    tris: Vec<[Vec3; 3]>,
    solid: bool,
    scale: f32,
    options: BspOptions,
}

impl BspTree {
    /// Builds the tree over `mesh`.
    pub fn build(mesh: &TriMesh, options: BspOptions) -> Result<BspTree, MeshError> {
        Self::build_inner(mesh, options, false).map(|(tree, _)| tree)
    }

    /// Builds the tree and returns the fragments of its cells as well (they cover every
    /// triangle with an area).
    pub fn build_with_fragments(
        mesh: &TriMesh,
        options: BspOptions,
    ) -> Result<(BspTree, Vec<Fragment>), MeshError> {
        Self::build_inner(mesh, options, true)
    }

    fn build_inner(
        mesh: &TriMesh,
        options: BspOptions,
        fragments: bool,
    ) -> Result<(BspTree, Vec<Fragment>), MeshError> {
        let valid = options.leaf_size >= 1
            && options.split_weight >= 0.0
            && options.split_weight.is_finite()
            && options.empty_slab > 0.0
            && options.empty_slab <= 1.0;
        if !valid {
            return Err(MeshError::InvalidParameter(
                "bsp needs leaf_size >= 1, split_weight >= 0, 0 < empty_slab <= 1",
            ));
        }
        let n = mesh.triangles().len();
        let scale = mesh.scale();
        // Twice the surface band: a point of a cell within τ of a triangle has the
        // triangle listed whatever the f32 rounding of the boxes.
        let pad = 2.0 * pad_for(scale);
        let tris: Vec<[Vec3; 3]> = (0..n).map(|i| mesh.corners(i)).collect();
        let (flat, ids): (Vec<u32>, Vec<u32>) = (0..n as u32).partition(|&i| {
            let [a, b, c] = tris[i as usize];
            crate::mesh::is_degenerate(a, b, c)
        });
        let bounds = mesh.aabb().expanded(4.0 * pad);
        let max_depth = if options.max_depth == 0 {
            (8.0 + 1.3 * (n as f64).log2()).round() as u32
        } else {
            options.max_depth
        };
        let (core, boxes) = KdCore::build(&tris, ids, bounds, pad, max_depth, |b, c| {
            balanced_split(&options, pad, b, c)
        });
        let mut tree = BspTree {
            core,
            cells: Vec::new(),
            solid: flat.is_empty() && n > 0 && mesh.is_watertight(),
            flat,
            tris,
            scale,
            options,
        };
        if tree.solid {
            tree.classify(mesh, &boxes)?;
        }
        let mut kept = Vec::new();
        if fragments {
            for (i, b) in boxes.iter().enumerate() {
                let (lo, hi) = (b.min.as_dvec3(), b.max.as_dvec3());
                for &id in tree.core.leaf_items(i) {
                    let poly = Polygon::triangle(tree.tris[id as usize]).clipped_to(lo, hi);
                    if poly.corners().len() >= 3 {
                        kept.push(Fragment {
                            triangle: id,
                            corners: poly.corners().to_vec(),
                        });
                    }
                }
            }
        }
        Ok((tree, kept))
    }

    /// The in/out classification of every cell, by ray parity through a hierarchy.
    fn classify(&mut self, mesh: &TriMesh, boxes: &[Aabb]) -> Result<(), MeshError> {
        let bvh = Bvh::<Aabb>::build(mesh, BuildOptions::default())?;
        let margin = 8.0 * surface_tolerance(self.scale) as f64;
        let margin2 = margin * margin;
        const AT: [f32; 3] = [0.5, 0.25, 0.75];
        self.cells = boxes
            .iter()
            .enumerate()
            .map(|(i, b)| {
                let ids = self.core.leaf_items(i);
                if ids.is_empty() {
                    // No triangle within the pad of the box: the centre is off the
                    // surface, and the whole cell is on its side.
                    return if bvh.contains_point(b.center()) {
                        Cell::Inside
                    } else {
                        Cell::Outside
                    };
                }
                let extent = b.max - b.min;
                for z in AT {
                    for y in AT {
                        for x in AT {
                            let point = b.min + extent * Vec3::new(x, y, z);
                            let clear = ids.iter().all(|&id| {
                                point_triangle_distance_squared(point, self.tris[id as usize])
                                    > margin2
                            });
                            if clear {
                                return Cell::Reference {
                                    point,
                                    inside: bvh.contains_point(point),
                                };
                            }
                        }
                    }
                }
                Cell::Unknown
            })
            .collect();
        Ok(())
    }

    /// Whether membership is decided by cells (a closed mesh without zero-area
    /// triangles).
    pub fn is_solid(&self) -> bool {
        self.solid
    }

    /// The options it was built with.
    pub fn options(&self) -> BspOptions {
        self.options
    }

    /// Number of nodes (inner and cells).
    pub fn node_count(&self) -> usize {
        self.core.node_count()
    }

    /// The deepest path, in nodes.
    pub fn depth(&self) -> usize {
        self.core.depth as usize
    }

    /// Bytes held (nodes, triangle lists, cell classification, triangle corners).
    pub fn memory_bytes(&self) -> usize {
        self.core.memory_bytes()
            + self.cells.len() * std::mem::size_of::<Cell>()
            + self.flat.len() * 4
            + self.tris.len() * std::mem::size_of::<[Vec3; 3]>()
            + std::mem::size_of::<Self>()
    }

    /// Every cell's box (padded) and its triangles.
    pub fn cells(&self) -> Vec<(Aabb, &[u32])> {
        self.core.leaves()
    }

    /// Whether `p` is inside the closed mesh (the surface counts as inside). On a
    /// [solid](Self::is_solid) tree, a descent to the cell of `p` and a test of its few
    /// triangles; otherwise ray parity.
    pub fn contains_point(&self, p: Vec3) -> bool {
        if !p.is_finite() {
            return false;
        }
        if !self.solid {
            return crate::space::contains_point(self, p);
        }
        // Beyond the bounds (grown by more than the band) is off the surface and outside
        // a closed mesh.
        if !self.core.bounds.contains(p) {
            return false;
        }
        let cell = self.core.locate(p);
        let ids = self.core.leaf_items(cell);
        let tol = surface_tolerance(self.scale) as f64;
        let (q, tol2) = (p.as_dvec3(), tol * tol);
        let near = ids.iter().any(|&id| {
            let t = self.tris[id as usize];
            // The distance to the triangle's box bounds the distance to it from below.
            let b = triangle_box(&t);
            let gap = (b.min.as_dvec3() - q)
                .max(q - b.max.as_dvec3())
                .max(DVec3::ZERO);
            gap.length_squared() <= tol2 && point_triangle_distance_squared(p, t) <= tol2
        });
        if near {
            return true;
        }
        match self.cells[cell] {
            Cell::Inside => true,
            Cell::Outside => false,
            Cell::Reference { point, inside } => {
                let pr = PreparedRay::new(&Ray::new(p, point - p));
                let mut odd = inside;
                for &id in ids {
                    let [a, b, c] = self.tris[id as usize];
                    match cross(&pr, a, b, c, 1.0) {
                        Crossing::Hit(_) => odd = !odd,
                        Crossing::Miss => {}
                        Crossing::EdgeOn => return crate::space::contains_point(self, p),
                    }
                }
                odd
            }
            Cell::Unknown => crate::space::contains_point(self, p),
        }
    }
}

/// A balanced split of a cell of box `b` whose triangles' clipped boxes are `clipped`:
/// an empty slab of at least `empty_slab` of the extent cut off, else the best of the
/// centres' median and the middle on each axis; `None` for a small enough cell.
fn balanced_split(
    options: &BspOptions,
    pad: f32,
    b: &Aabb,
    clipped: &[Clipped],
) -> Option<(usize, f64)> {
    let n = clipped.len();
    if n <= options.leaf_size as usize {
        return None;
    }
    let (lo, hi) = (b.min.as_dvec3(), b.max.as_dvec3());
    let mut union = (DVec3::INFINITY, DVec3::NEG_INFINITY);
    for &(l, h) in clipped {
        union = (union.0.min(l), union.1.max(h));
    }
    // The plane beyond twice the pad, so that the empty side really gets nothing.
    let margin = 2.0 * pad as f64;
    let mut slab: Option<(f64, usize, f64)> = None;
    for axis in 0..3 {
        let extent = hi[axis] - lo[axis];
        if extent <= 0.0 {
            continue;
        }
        let below = union.0[axis] - margin;
        let above = union.1[axis] + margin;
        for (gap, s) in [(below - lo[axis], below), (hi[axis] - above, above)] {
            let f = gap / extent;
            if f >= options.empty_slab as f64 && slab.is_none_or(|(g, _, _)| f > g) {
                slab = Some((f, axis, s));
            }
        }
    }
    if let Some((_, axis, s)) = slab {
        return Some((axis, s));
    }
    let pad = pad as f64;
    let w = options.split_weight as f64;
    let mut best: Option<(f64, f64, usize, f64)> = None;
    let mut centres = Vec::with_capacity(n);
    for axis in 0..3 {
        let extent = hi[axis] - lo[axis];
        if extent <= 0.0 {
            continue;
        }
        centres.clear();
        centres.extend(clipped.iter().map(|(l, h)| 0.5 * (l[axis] + h[axis])));
        let (_, median, _) = centres.select_nth_unstable_by(n / 2, |a, b| a.total_cmp(b));
        let median = *median;
        for s in [median, 0.5 * (lo[axis] + hi[axis])] {
            if !(s > lo[axis] && s < hi[axis]) {
                continue;
            }
            let (mut below, mut above) = (0usize, 0usize);
            for (l, h) in clipped {
                below += (l[axis] <= s + pad) as usize;
                above += (h[axis] >= s - pad) as usize;
            }
            if below == n && above == n {
                continue;
            }
            let cuts = (below + above - n) as f64;
            let score = w * cuts + below.abs_diff(above) as f64;
            // Ties to the longer axis: cells stay compact.
            if best.is_none_or(|(sc, e, _, _)| score < sc || (score == sc && extent > e)) {
                best = Some((score, extent, axis, s));
            }
        }
    }
    best.map(|(_, _, axis, s)| (axis, s))
}

partition_queries!(BspTree);

impl Partition for BspTree {
    fn corners(&self) -> &[[Vec3; 3]] {
        &self.tris
    }
    fn scale(&self) -> f32 {
        self.scale
    }

    fn ray_regions(
        &self,
        pr: &PreparedRay,
        max_t: f32,
        stats: &mut TraversalStats,
        mut visit: impl FnMut(&[u32]) -> f32,
    ) {
        if !self.flat.is_empty() && visit(&self.flat) < 0.0 {
            return;
        }
        self.core.ray_regions(pr, max_t, stats, visit)
    }

    fn first_hit(
        &self,
        pr: &PreparedRay,
        max_t: f32,
        stats: &mut TraversalStats,
    ) -> Option<MeshHit> {
        // Zero-area triangles are never hit: the cells' triangles are all there is.
        self.core.ray_first(pr, max_t, stats, &self.tris)
    }

    fn box_regions(&self, q: &Aabb, mut visit: impl FnMut(&[u32])) {
        if !self.flat.is_empty() {
            visit(&self.flat);
        }
        self.core.box_regions(q, visit)
    }
}
