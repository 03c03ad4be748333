//! [`Octree`]: an adaptive octree over the mesh's bounding cube, in two variants.
//!
//! * **Plain**: a node is split into its eight octants until it holds at most
//!   `max_leaf` triangles or reaches `max_depth`; a triangle is listed in every leaf it
//!   meets (the exact triangle–box test). Rays visit the octants front to back: the
//!   node's interval is cut at its three mid-planes.
//! * **Loose** (Ulrich 2000, "Loose Octrees"): every node's box is its octant grown by
//!   `(looseness − 1) / 2` of its side on each face, and a triangle is stored *once*, in
//!   the deepest node whose loose box contains it (chosen by its centre). No duplicates,
//!   but the loose boxes of siblings overlap, so a ray tests the children's boxes and
//!   visits them nearest first, like a hierarchy of bounding volumes.

use crate::bvh::{MeshHit, TraversalStats};
use crate::error::MeshError;
use crate::mesh::TriMesh;
use crate::space::{
    box_interval, boxes_meet, pad_for, partition_queries, split_interval, triangle_box,
    triangle_meets_box, Partition,
};
use crate::triangle::PreparedRay;
use glam::Vec3;
use impact_narrow::{Aabb, Ray, Volume};

/// Build settings of an [`Octree`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OctreeOptions {
    /// A node with more triangles is split (unless at `max_depth`).
    pub max_leaf: u32,
    /// Deepest level (the root is level 0), at most 20.
    pub max_depth: u32,
    /// `None`: the plain octree. `Some(k)`, `k >= 1`: the loose octree whose boxes are
    /// `k` times the octants' (Ulrich's `k = 2`).
    pub looseness: Option<f32>,
}

impl OctreeOptions {
    /// The plain octree: at most 8 triangles per leaf, depth 16.
    pub fn plain() -> OctreeOptions {
        OctreeOptions {
            max_leaf: 8,
            max_depth: 16,
            looseness: None,
        }
    }

    /// The loose octree with `k = 2`, splitting nodes of more than 8 triangles.
    pub fn loose() -> OctreeOptions {
        OctreeOptions {
            looseness: Some(2.0),
            ..Self::plain()
        }
    }
}

impl Default for OctreeOptions {
    /// [`OctreeOptions::plain`].
    fn default() -> Self {
        Self::plain()
    }
}

/// A node: its eight children from `child` (none: `u32::MAX`) and its own triangles
/// `items[start..start + count]` (the plain tree has them in leaves only).
#[derive(Clone, Copy, Debug)]
struct Node {
    child: u32,
    start: u32,
    count: u32,
}

const NONE: u32 = u32::MAX;

/// An octree over a [`TriMesh`], plain or loose.
///
/// ```
/// use impact_accel::{generate, Brute, Octree, OctreeOptions};
/// use impact_narrow::Ray;
/// use glam::Vec3;
/// let mesh = generate::torus(1.0, 0.4, 32, 16).unwrap();
/// let ray = Ray::new(Vec3::new(-3.0, 0.1, 0.05), Vec3::X);
/// for options in [OctreeOptions::plain(), OctreeOptions::loose()] {
///     let tree = Octree::build(&mesh, options).unwrap();
///     assert_eq!(tree.ray_first(&ray, f32::INFINITY), Brute::new(&mesh).ray_first(&ray, f32::INFINITY));
/// }
/// ```
#[derive(Clone, Debug)]
pub struct Octree {
    nodes: Vec<Node>,
    items: Vec<u32>,
    /// The root's octant (a cube).
    root: Aabb,
    /// Growth of each face of a node's box, as a fraction of its side (0 when plain).
    grow: f32,
    tris: Vec<[Vec3; 3]>,
    pad: f32,
    scale: f32,
    options: OctreeOptions,
}

/// The octant `k` (bit `a` set: upper half on axis `a`) of a box.
#[inline(always)]
fn octant(b: &Aabb, k: usize) -> Aabb {
    let c = (b.min + b.max) * 0.5;
    let mut out = *b;
    for a in 0..3 {
        if k >> a & 1 == 1 {
            out.min[a] = c[a];
        } else {
            out.max[a] = c[a];
        }
    }
    out
}

impl Octree {
    /// The plain tree holds at most this many triangle references per triangle (plus
    /// [`Octree::MIN_REFERENCE_BUDGET`]); well-shaped meshes stay far below it (see
    /// [`Octree::references`]).
    pub const REFERENCES_PER_TRIANGLE: usize = 16;
    /// References the plain tree may always hold, so that small meshes split freely.
    pub const MIN_REFERENCE_BUDGET: usize = 1024;

    /// Builds the octree over `mesh`.
    pub fn build(mesh: &TriMesh, options: OctreeOptions) -> Result<Octree, MeshError> {
        if options.max_leaf == 0 || options.max_depth > 20 {
            return Err(MeshError::InvalidParameter(
                "octree needs max_leaf >= 1 and max_depth <= 20",
            ));
        }
        if let Some(k) = options.looseness {
            if !(k >= 1.0 && k.is_finite()) {
                return Err(MeshError::InvalidParameter("octree looseness must be >= 1"));
            }
        }
        let scale = mesh.scale();
        let pad = pad_for(scale);
        let b = mesh.aabb();
        let half = 0.5 * (b.max - b.min).max_element() + 4.0 * pad;
        let root = Aabb {
            min: b.center() - Vec3::splat(half),
            max: b.center() + Vec3::splat(half),
        };
        let tris: Vec<[Vec3; 3]> = (0..mesh.triangles().len())
            .map(|i| mesh.corners(i))
            .collect();
        let mut tree = Octree {
            nodes: vec![Node {
                child: NONE,
                start: 0,
                count: 0,
            }],
            items: Vec::new(),
            root,
            grow: options.looseness.map_or(0.0, |k| 0.5 * (k - 1.0)),
            tris,
            pad,
            scale,
            options,
        };
        let all: Vec<u32> = (0..tree.tris.len() as u32).collect();
        // The plain tree copies a triangle into every octant it meets. Where more than
        // `max_leaf` triangles share an edge or overlap in a plane, every octant along it
        // holds more than `max_leaf` at every depth, so the copies double with each level
        // (30 overlapping fan triangles of an OBJ file took 0.4 s and millions of nodes).
        // A budget on the references held bounds build time and memory by the mesh size;
        // a node whose split would pass it stays a leaf, which only costs the queries
        // reaching it more triangle tests.
        let budget = Self::REFERENCES_PER_TRIANGLE * all.len() + Self::MIN_REFERENCE_BUDGET;
        let mut held = all.len();
        // Depth first, so a node's items are contiguous.
        let mut work = vec![(0usize, root, 0u32, all)];
        while let Some((node, octant_box, depth, ids)) = work.pop() {
            let split = ids.len() > options.max_leaf as usize && depth < options.max_depth;
            let (keep, children) = if !split {
                (ids, None)
            } else if options.looseness.is_some() {
                tree.loose_split(&octant_box, ids)
            } else {
                match tree.plain_split(&octant_box, &ids) {
                    Some(children) => {
                        let copies: usize = children.iter().map(Vec::len).sum();
                        if held - ids.len() + copies > budget {
                            (ids, None)
                        } else {
                            held = held - ids.len() + copies;
                            (Vec::new(), Some(children))
                        }
                    }
                    None => (ids, None),
                }
            };
            tree.nodes[node].start = tree.items.len() as u32;
            tree.nodes[node].count = keep.len() as u32;
            tree.items.extend_from_slice(&keep);
            if let Some(children) = children {
                let first = tree.nodes.len();
                tree.nodes[node].child = first as u32;
                tree.nodes.extend(
                    [Node {
                        child: NONE,
                        start: 0,
                        count: 0,
                    }; 8],
                );
                for (k, ids) in children.into_iter().enumerate().rev() {
                    work.push((first + k, octant(&octant_box, k), depth + 1, ids));
                }
            }
        }
        Ok(tree)
    }

    /// The plain split: every triangle into every octant it meets; `None` when that
    /// separates nothing. Two octants that would each get every triangle mean the set
    /// shares a point, edge or plane on their boundary: splitting again would copy the
    /// whole set into both at every level down to `max_depth` (exponential in the depth
    /// for coincident triangles), so the node stays a leaf instead.
    fn plain_split(&self, b: &Aabb, ids: &[u32]) -> Option<[Vec<u32>; 8]> {
        let mut children: [Vec<u32>; 8] = Default::default();
        let boxes: [Aabb; 8] = std::array::from_fn(|k| octant(b, k).expanded(self.pad));
        for &id in ids {
            let t = self.tris[id as usize];
            let tb = triangle_box(&t);
            let touched: u32 = (0..8)
                .filter(|&k| boxes_meet(&tb, &boxes[k]))
                .fold(0, |m, k| m | 1 << k);
            // The triangle meets this node, so with one octant touched it meets that one.
            let single = touched.count_ones() == 1;
            for (k, child) in children.iter_mut().enumerate() {
                if touched >> k & 1 == 1 && (single || triangle_meets_box(t, &boxes[k])) {
                    child.push(id);
                }
            }
        }
        if children.iter().filter(|c| c.len() == ids.len()).count() >= 2 {
            return None;
        }
        Some(children)
    }

    /// The loose split: a triangle goes to the octant of its centre when that child's
    /// loose box holds it, and stays otherwise.
    #[allow(clippy::type_complexity)]
    fn loose_split(&self, b: &Aabb, ids: Vec<u32>) -> (Vec<u32>, Option<[Vec<u32>; 8]>) {
        let mut children: [Vec<u32>; 8] = Default::default();
        let mut keep = Vec::new();
        let c = (b.min + b.max) * 0.5;
        for &id in &ids {
            let tb = triangle_box(&self.tris[id as usize]);
            let centre = (tb.min + tb.max) * 0.5;
            let k = (0..3).fold(0, |k, a| k | ((centre[a] >= c[a]) as usize) << a);
            if self
                .loose_box(&octant(b, k))
                .contains_aabb(&tb.expanded(self.pad))
            {
                children[k].push(id);
            } else {
                keep.push(id);
            }
        }
        if keep.len() == ids.len() {
            return (ids, None);
        }
        (keep, Some(children))
    }

    /// A node's box from its octant (the octant itself when plain), padded.
    #[inline(always)]
    fn loose_box(&self, octant: &Aabb) -> Aabb {
        let side = octant.max.x - octant.min.x;
        octant.expanded(self.grow * side + self.pad)
    }

    /// The options it was built with.
    pub fn options(&self) -> OctreeOptions {
        self.options
    }

    /// Number of nodes (inner and leaves).
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Triangle references held by the nodes: the triangle count for the loose tree,
    /// more for the plain one (a triangle is listed in every leaf it meets), at most
    /// [`Octree::REFERENCES_PER_TRIANGLE`] per triangle plus
    /// [`Octree::MIN_REFERENCE_BUDGET`].
    pub fn references(&self) -> usize {
        self.items.len()
    }

    /// Bytes held (nodes, triangle lists, triangle corners).
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node>()
            + self.items.len() * 4
            + self.tris.len() * std::mem::size_of::<[Vec3; 3]>()
            + std::mem::size_of::<Self>()
    }

    /// Every node's box (padded; the loose box for the loose tree), its own triangles and
    /// whether it is a leaf, depth first.
    pub fn regions(&self) -> Vec<(Aabb, &[u32], bool)> {
        let mut out = Vec::with_capacity(self.nodes.len());
        let mut work = vec![(0usize, self.root)];
        while let Some((n, b)) = work.pop() {
            let node = self.nodes[n];
            out.push((
                self.loose_box(&b),
                &self.items[node.start as usize..(node.start + node.count) as usize],
                node.child == NONE,
            ));
            if node.child != NONE {
                for k in 0..8 {
                    work.push((node.child as usize + k, octant(&b, k)));
                }
            }
        }
        out
    }

    /// Whether `p` is inside the closed mesh (ray parity; the surface counts as inside).
    pub fn contains_point(&self, p: Vec3) -> bool {
        crate::space::contains_point(self, p)
    }

    #[inline(always)]
    fn own(&self, node: &Node) -> &[u32] {
        &self.items[node.start as usize..(node.start + node.count) as usize]
    }

    /// The plain tree's walk below node `n` (octant `b`, interval `[t0, t1]`): octants
    /// cut front to back at the mid-planes. Returns `false` once `visit` ends the walk.
    #[allow(clippy::too_many_arguments)]
    fn plain_walk(
        &self,
        n: u32,
        b: &Aabb,
        (t0, t1): (f32, f32),
        pr: &PreparedRay,
        stats: &mut TraversalStats,
        bound: &mut f32,
        visit: &mut impl FnMut(&[u32]) -> f32,
    ) -> bool {
        if t0 > *bound {
            return true;
        }
        stats.nodes += 1;
        let node = self.nodes[n as usize];
        if node.child == NONE {
            *bound = visit(self.own(&node));
            return *bound >= 0.0;
        }
        // Up to eight pieces of the interval in ray order: cut on x, then each on y,
        // then on z.
        let c = (b.min + b.max) * 0.5;
        let mut pieces = [(0usize, 0f32, 0f32); 8];
        let mut len = 1;
        pieces[0] = (0, t0, t1);
        for a in 0..3 {
            let mut next = [(0usize, 0f32, 0f32); 8];
            let mut m = 0;
            for &(k, lo, hi) in &pieces[..len] {
                let (first_upper, first, second) = split_interval(pr, a, c[a], lo, hi);
                for (upper, part) in [(first_upper, first), (!first_upper, second)] {
                    if let Some((lo, hi)) = part {
                        next[m] = (k | (upper as usize) << a, lo, hi);
                        m += 1;
                    }
                }
            }
            pieces = next;
            len = m;
        }
        for &(k, lo, hi) in &pieces[..len] {
            let child = node.child + k as u32;
            if !self.plain_walk(child, &octant(b, k), (lo, hi), pr, stats, bound, visit) {
                return false;
            }
        }
        true
    }

    /// The loose tree's walk below node `n` (octant `b`, entered at `t0`): its own
    /// triangles, then its children whose boxes the ray enters, nearest first. Returns
    /// `false` once `visit` ends the walk.
    #[allow(clippy::too_many_arguments)]
    fn loose_walk(
        &self,
        n: u32,
        b: &Aabb,
        t0: f32,
        pr: &PreparedRay,
        stats: &mut TraversalStats,
        bound: &mut f32,
        visit: &mut impl FnMut(&[u32]) -> f32,
    ) -> bool {
        if t0 > *bound {
            return true;
        }
        stats.nodes += 1;
        let node = self.nodes[n as usize];
        if node.count > 0 {
            *bound = visit(self.own(&node));
            if *bound < 0.0 {
                return false;
            }
        }
        if node.child == NONE {
            return true;
        }
        let mut hits = [(0f32, 0usize); 8];
        let mut m = 0;
        for k in 0..8 {
            let child = self.nodes[node.child as usize + k];
            if child.count == 0 && child.child == NONE {
                continue;
            }
            if let Some((t, _)) = box_interval(pr, &self.loose_box(&octant(b, k)), *bound) {
                let mut i = m;
                while i > 0 && hits[i - 1].0 > t {
                    hits[i] = hits[i - 1];
                    i -= 1;
                }
                hits[i] = (t, k);
                m += 1;
            }
        }
        for &(t, k) in &hits[..m] {
            let child = node.child + k as u32;
            if !self.loose_walk(child, &octant(b, k), t, pr, stats, bound, visit) {
                return false;
            }
        }
        true
    }
}

partition_queries!(Octree);

impl Partition for Octree {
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
        let mut bound = max_t;
        if self.options.looseness.is_some() {
            if let Some((t0, _)) = box_interval(pr, &self.loose_box(&self.root), max_t) {
                self.loose_walk(0, &self.root, t0, pr, stats, &mut bound, &mut visit);
            }
        } else if let Some(t) = box_interval(pr, &self.root.expanded(self.pad), max_t) {
            self.plain_walk(0, &self.root, t, pr, stats, &mut bound, &mut visit);
        }
    }

    fn box_regions(&self, q: &Aabb, mut visit: impl FnMut(&[u32])) {
        let mut stack = vec![(0u32, self.root)];
        while let Some((n, b)) = stack.pop() {
            if !boxes_meet(q, &self.loose_box(&b)) {
                continue;
            }
            let node = self.nodes[n as usize];
            if node.count > 0 {
                visit(self.own(&node));
            }
            if node.child != NONE {
                for k in 0..8 {
                    stack.push((node.child + k as u32, octant(&b, k)));
                }
            }
        }
    }
}
