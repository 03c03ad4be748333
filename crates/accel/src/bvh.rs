//! [`Bvh<V>`]: a binary hierarchy over a mesh's triangles, generic over the bounding
//! volume kind.
//!
//! Layout: flat arrays, no allocation per node. Each node holds the volumes of *both*
//! children next to their links (for the AABB, 64 bytes: one cache line), so a traversal
//! step tests both children from one node read and descends into the nearer one first.
//! Triangles are stored as corners in leaf order, beside the map back to mesh indices.
//!
//! Every node volume is fitted with impact-narrow's [`fit`](impact_narrow::fit) and then
//! grown by a pad of `2⁻²⁰ ×` the mesh's [scale](TriMesh::scale), many times the f32
//! rounding of any test, so pruning is conservative and every query returns exactly what
//! the same primitive test gives over all triangles.

use crate::build::{build, BuildOptions, Link, STACK};
use crate::bv::BoundingVolume;
use crate::closest::{
    point_triangle_distance_squared, triangle_distance_squared, triangle_meets_volume,
    triangles_meet,
};
use crate::error::MeshError;
use crate::mesh::{triangle_normal, TriMesh};
use crate::triangle::{cross, intersect, Crossing, PreparedRay, TriangleHit};
use crate::wide::{
    collapse, leaf_packets, prefetch, BinaryChild, FirstHit, Node4, Packet, WideRay, MAX_PACKETS,
    MAX_WIDE_STACK, ORDERS, PACKET, SLOTS,
};
use glam::Vec3;
use impact_narrow::{Aabb, Pose, Ray, Volume};
use std::mem::MaybeUninit;

/// A ray's hit on a mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshHit {
    /// Ray parameter in units of `dir`.
    pub t: f32,
    /// Index of the triangle in the mesh.
    pub triangle: u32,
    /// Weights of the triangle's corners at the hit point.
    pub barycentric: Vec3,
    /// Unit geometric normal `(b − a) × (c − a)` of the triangle (mesh winding; not
    /// flipped towards the ray).
    pub normal: Vec3,
}

/// The order of first hits: smaller `t`, then smaller triangle index (a ray through a
/// shared edge of an open mesh, or through coincident triangles, has a unique answer).
#[inline]
pub(crate) fn before(t: f32, triangle: u32, best_t: f32, best_triangle: u32) -> bool {
    t < best_t || (t == best_t && triangle < best_triangle)
}

/// A child slot of a node: its volume and its link.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
struct Child<V> {
    volume: V,
    index: u32,
    count: u32,
}

/// An inner node: its two children.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
struct Node<V> {
    children: [Child<V>; 2],
}

/// The pad of node volumes over a mesh of this scale.
fn pad_for(scale: f32) -> f32 {
    scale * (1.0 / (1u32 << 20) as f32)
}

/// A bounding volume hierarchy over a [`TriMesh`], with volumes of kind `V`.
///
/// Queries take `&self` and allocate nothing except where they return a list.
///
/// ```
/// use impact_accel::{generate, Bvh, BuildOptions};
/// use impact_narrow::{Aabb, Ray};
/// use glam::Vec3;
/// let mesh = generate::uv_sphere(Vec3::ZERO, 1.0, 16, 32).unwrap();
/// let bvh = Bvh::<Aabb>::build(&mesh, BuildOptions::default()).unwrap();
/// let hit = bvh.ray_first(&Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z), f32::INFINITY).unwrap();
/// assert!((hit.t - 4.0).abs() < 1e-2);
/// assert!(bvh.contains_point(Vec3::ZERO));
/// ```
#[derive(Clone, Debug)]
pub struct Bvh<V> {
    nodes: Vec<Node<V>>,
    root: Child<V>,
    order: Vec<u32>,
    tris: Vec<[Vec3; 3]>,
    /// The 4-wide copy of the tree for first-hit rays, for kinds with `WIDE`; its leaf
    /// lanes index `packets`.
    wide: Vec<Node4>,
    /// The wide tree's leaves, four triangles to a packet.
    packets: Vec<Packet>,
    pad: f32,
    scale: f32,
    options: BuildOptions,
}

impl<V: BoundingVolume> Bvh<V> {
    /// Builds the hierarchy over `mesh`.
    pub fn build(mesh: &TriMesh, options: BuildOptions) -> Result<Bvh<V>, MeshError> {
        let boxes = (0..mesh.triangles().len()).map(|i| {
            let [a, b, c] = mesh.corners(i);
            Aabb {
                min: a.min(b).min(c),
                max: a.max(b).max(c),
            }
        });
        let topology = build(boxes, options);
        let tris = topology
            .order
            .iter()
            .map(|&i| mesh.corners(i as usize))
            .collect();
        let placeholder = Child {
            volume: V::fit_triangles(&[mesh.corners(0)]).map_err(MeshError::Fit)?,
            index: 0,
            count: 0,
        };
        let link = |l: Link| Child {
            index: l.index,
            count: l.count,
            ..placeholder
        };
        let mut bvh = Bvh {
            nodes: topology
                .nodes
                .iter()
                .map(|&[a, b]| Node {
                    children: [link(a), link(b)],
                })
                .collect(),
            root: link(topology.root),
            order: topology.order,
            tris,
            wide: Vec::new(),
            packets: Vec::new(),
            pad: 0.0,
            scale: 0.0,
            options,
        };
        bvh.fit_volumes(mesh.scale())?;
        Ok(bvh)
    }

    /// Re-fits every volume to the mesh's current vertices, keeping the topology
    /// (deformable meshes: cheaper than a rebuild, looser as the motion grows). `mesh`
    /// must be the mesh the hierarchy was built over, possibly with moved vertices.
    pub fn refit(&mut self, mesh: &TriMesh) -> Result<(), MeshError> {
        if mesh.triangles().len() != self.order.len() {
            return Err(MeshError::InvalidParameter(
                "refit needs the mesh the BVH was built over",
            ));
        }
        for (slot, &i) in self.tris.iter_mut().zip(&self.order) {
            *slot = mesh.corners(i as usize);
        }
        self.fit_volumes(mesh.scale())
    }

    /// Fits every child volume bottom-up (children come after their parent).
    fn fit_volumes(&mut self, scale: f32) -> Result<(), MeshError> {
        self.scale = scale;
        self.pad = pad_for(scale);
        let pad = self.pad;
        // The span of leaf positions under each node, and its fitted volume.
        let mut spans = vec![(0u32, 0u32); self.nodes.len()];
        let mut fitted: Vec<Option<V>> = vec![None; self.nodes.len()];
        let fit = |tris: &[[Vec3; 3]]| {
            V::fit_triangles(tris)
                .map(|v| v.inflated(pad))
                .map_err(MeshError::Fit)
        };
        for n in (0..self.nodes.len()).rev() {
            let mut span = (u32::MAX, 0u32);
            for c in 0..2 {
                let child = self.nodes[n].children[c];
                let (volume, lo, hi) = if child.count > 0 {
                    let (lo, hi) = (child.index, child.index + child.count);
                    (fit(&self.tris[lo as usize..hi as usize])?, lo, hi)
                } else {
                    let (lo, hi) = spans[child.index as usize];
                    let v = fitted[child.index as usize]
                        .ok_or(MeshError::InvalidParameter("corrupt hierarchy"))?;
                    (v, lo, hi)
                };
                self.nodes[n].children[c].volume = volume;
                span = (span.0.min(lo), span.1.max(hi));
            }
            spans[n] = span;
            let [a, b] = self.nodes[n].children.map(|c| c.volume);
            fitted[n] = Some(if V::MERGES {
                V::merge(&a, &b)
            } else {
                fit(&self.tris[span.0 as usize..span.1 as usize])?
            });
        }
        self.root.volume = if self.root.count > 0 {
            fit(&self.tris[self.root.index as usize..(self.root.index + self.root.count) as usize])?
        } else {
            fitted[0].ok_or(MeshError::InvalidParameter("corrupt hierarchy"))?
        };
        if V::WIDE && self.root.count == 0 {
            let (nodes, spans) = (&self.nodes, &spans);
            let (wide, packets) = collapse(
                self.root.index,
                nodes.len(),
                &|b| {
                    nodes[b as usize].children.map(|c| {
                        // A subtree that fits one packet becomes one leaf: a 4-wide triangle
                        // test costs about what one box test and one scalar triangle do.
                        let (index, count) = match spans.get(c.index as usize) {
                            Some(&(lo, hi)) if c.count == 0 && hi - lo <= PACKET as u32 => {
                                (lo, hi - lo)
                            }
                            _ => (c.index, c.count),
                        };
                        BinaryChild {
                            bounds: c.volume.bounds(),
                            index,
                            count,
                        }
                    })
                },
                &self.tris,
            );
            self.wide = wide;
            self.packets = packets;
            // Links address at most `MAX_PACKETS` packets; past that (meshes of over
            // 2²⁹ triangles) first hits take the binary descent.
            if self.packets.len() > MAX_PACKETS {
                self.wide = Vec::new();
                self.packets = Vec::new();
            }
        }
        Ok(())
    }

    /// Number of inner nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.order.len()
    }

    /// Bytes held by the hierarchy (nodes, triangle corners, index map).
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node<V>>()
            + self.wide.len() * std::mem::size_of::<Node4>()
            + self.packets.len() * std::mem::size_of::<Packet>()
            + self.tris.len() * std::mem::size_of::<[Vec3; 3]>()
            + self.order.len() * 4
            + std::mem::size_of::<Self>()
    }

    /// The options it was built with.
    pub fn options(&self) -> BuildOptions {
        self.options
    }

    /// The volume around everything.
    pub fn root_volume(&self) -> &V {
        &self.root.volume
    }

    /// The mesh's [scale](TriMesh::scale) when built or last refit.
    pub fn scale(&self) -> f32 {
        self.scale
    }

    #[inline]
    fn hit_at(&self, pos: usize, t: f32, barycentric: Vec3) -> MeshHit {
        let [a, b, c] = self.tris[pos];
        MeshHit {
            t,
            triangle: self.order[pos],
            barycentric,
            normal: triangle_normal(a, b, c),
        }
    }

    /// The first hit within `[0, max_t]`: smallest `t`, ties to the smaller triangle
    /// index. `None` for non-finite rays, a zero `dir` or a NaN or negative `max_t`.
    pub fn ray_first(&self, ray: &Ray, max_t: f32) -> Option<MeshHit> {
        self.ray_first_counted(ray, max_t, &mut TraversalStats::default())
    }

    /// [`ray_first`](Self::ray_first), counting the nodes visited and the triangles tested.
    pub fn ray_first_counted(
        &self,
        ray: &Ray,
        max_t: f32,
        stats: &mut TraversalStats,
    ) -> Option<MeshHit> {
        self.first_hit(ray, max_t, stats, true)
    }

    /// [`ray_first_counted`](Self::ray_first_counted) through the binary tree for every
    /// kind (the AABB's first hits otherwise go through its 4-wide layout, whose nodes
    /// test four boxes each): the same answers, and counts that compare volume kinds on
    /// one traversal.
    pub fn ray_first_binary(
        &self,
        ray: &Ray,
        max_t: f32,
        stats: &mut TraversalStats,
    ) -> Option<MeshHit> {
        self.first_hit(ray, max_t, stats, false)
    }

    #[inline]
    fn first_hit(
        &self,
        ray: &Ray,
        max_t: f32,
        stats: &mut TraversalStats,
        wide: bool,
    ) -> Option<MeshHit> {
        let pr = PreparedRay::new(ray);
        if !pr.valid || max_t.is_nan() || max_t < 0.0 {
            return None;
        }
        if wide && !self.wide.is_empty() {
            return self.ray_first_wide(&pr, max_t, stats);
        }
        self.ray_first_binary_in(&pr, max_t, stats)
    }

    fn ray_first_binary_in(
        &self,
        pr: &PreparedRay,
        max_t: f32,
        stats: &mut TraversalStats,
    ) -> Option<MeshHit> {
        let pr = *pr;
        let mut best_t = max_t;
        let mut best: Option<(usize, f32, Vec3)> = None;
        let mut best_id = u32::MAX;
        let mut stack = [(0u32, 0u32, 0f32); STACK];
        let mut sp = 0;
        if let Some(t) = self.root.volume.ray_entry(&pr, best_t) {
            stack[0] = (self.root.index, self.root.count, t);
            sp = 1;
        }
        while sp > 0 {
            sp -= 1;
            let (index, count, entry) = stack[sp];
            if entry > best_t {
                continue;
            }
            if count > 0 {
                stats.triangles += count as u64;
                for pos in index as usize..(index + count) as usize {
                    let [a, b, c] = self.tris[pos];
                    if let Some(h) = intersect(&pr, a, b, c, best_t) {
                        let id = self.order[pos];
                        if before(h.t, id, best_t, best_id) {
                            best_t = h.t;
                            best_id = id;
                            best = Some((pos, h.t, h.barycentric));
                        }
                    }
                }
                continue;
            }
            stats.nodes += 1;
            let node = &self.nodes[index as usize];
            let [c0, c1] = &node.children;
            let h0 = c0.volume.ray_entry(&pr, best_t);
            let h1 = c1.volume.ray_entry(&pr, best_t);
            match (h0, h1) {
                (Some(t0), Some(t1)) => {
                    let (near, far, tn, tf) = if t1 < t0 {
                        (c1, c0, t1, t0)
                    } else {
                        (c0, c1, t0, t1)
                    };
                    stack[sp] = (far.index, far.count, tf);
                    stack[sp + 1] = (near.index, near.count, tn);
                    sp += 2;
                }
                (Some(t0), None) => {
                    stack[sp] = (c0.index, c0.count, t0);
                    sp += 1;
                }
                (None, Some(t1)) => {
                    stack[sp] = (c1.index, c1.count, t1);
                    sp += 1;
                }
                (None, None) => {}
            }
        }
        best.map(|(pos, t, bary)| self.hit_at(pos, t, bary))
    }

    /// The first hit through the 4-wide layout (same answers as the binary traversal).
    #[inline(always)]
    fn ray_first_wide(
        &self,
        pr: &PreparedRay,
        max_t: f32,
        stats: &mut TraversalStats,
    ) -> Option<MeshHit> {
        self.root.volume.ray_entry(pr, max_t)?;
        let mut best = FirstHit::none(max_t);
        let ray = WideRay::new(pr);
        // (wide link, entry `t`) per entry; left uninitialised, as zeroing a stack sized
        // for the deepest tree costs more than a shallow tree's whole traversal. A power
        // of two, so that masking the index stands in for bounds checks.
        let mut stack = [MaybeUninit::<(u32, f32)>::uninit(); MAX_WIDE_STACK];
        // Counted in registers, stored once.
        let (mut nodes, mut triangles) = (0u64, 0u64);
        let mut sp = 0;
        // The entry being visited; the root first.
        let mut current = (0u32, 0f32);
        loop {
            let (link, entry) = current;
            if entry <= best.t {
                if let Some(packets) = leaf_packets(link) {
                    for p in &self.packets[packets] {
                        triangles += p.len() as u64;
                        p.fold_first(&ray, pr, &self.tris, |pos| self.order[pos], &mut best);
                    }
                } else {
                    nodes += 1;
                    let node = &self.wide[link as usize];
                    let (near, mask) = node.entries(&ray, best.t);
                    let near = near.to_array();
                    // The entered lanes far to near in the ray's octant, with no sorting
                    // of distances: the farther ones pushed, the nearest visited next.
                    let order = node.order[ray.octant & 7] as usize & 31;
                    let mut slots = SLOTS[order][mask as usize & 15];
                    if slots != 0 {
                        loop {
                            let slot = slots.trailing_zeros() as usize & 3;
                            let lane = ORDERS[order][slot] as usize & 3;
                            slots &= slots - 1;
                            if slots == 0 {
                                current = (node.link[lane], near[lane]);
                                break;
                            }
                            let pushed = node.link[lane];
                            prefetch(&self.wide, &self.packets, pushed);
                            stack[sp & (MAX_WIDE_STACK - 1)] =
                                MaybeUninit::new((pushed, near[lane]));
                            sp += 1;
                        }
                        continue;
                    }
                }
            }
            if sp == 0 {
                break;
            }
            sp -= 1;
            // SAFETY: `sp` is below the number of pushes, and the push that raised it past
            // this slot wrote it (the tree is shallower than the stack, so the mask never
            // wraps; if it did, every slot would have been written).
            current = unsafe { stack[sp & (MAX_WIDE_STACK - 1)].assume_init() };
        }
        stats.nodes += nodes;
        stats.triangles += triangles;
        self.finish_first(&best)
    }

    /// The hit of the first-hit search's winner.
    #[inline]
    fn finish_first(&self, best: &FirstHit) -> Option<MeshHit> {
        best.pos
            .map(|pos| self.hit_at(pos, best.t, best.barycentric))
    }

    /// Hands every triangle the ray's segment `[0, max_t]` crosses or sees edge-on to
    /// `visit`, as (leaf position, what the watertight test of [`cross`] says: never
    /// [`Crossing::Miss`]), in no particular order; `visit` returns `true` to stop.
    ///
    /// Through the wide layout, four triangles at a time in a packet's lanes, which
    /// decide a lane as the scalar test would (same f32 operations; an edge-on triangle
    /// has an edge function of zero, so it is among the lanes left to the scalar test);
    /// otherwise through the binary tree, one triangle at a time.
    #[inline]
    fn ray_crossings(
        &self,
        pr: &PreparedRay,
        max_t: f32,
        mut visit: impl FnMut(usize, Crossing) -> bool,
    ) {
        let scalar = |pos: usize| {
            let [a, b, c] = self.tris[pos];
            cross(pr, a, b, c, max_t)
        };
        if self.wide.is_empty() {
            self.descend(
                |v| v.ray_entry(pr, max_t).is_some(),
                |lo, hi| {
                    (lo..hi).any(|pos| match scalar(pos) {
                        Crossing::Miss => false,
                        seen => visit(pos, seen),
                    })
                },
            );
            return;
        }
        if self.root.volume.ray_entry(pr, max_t).is_none() {
            return;
        }
        let ray = WideRay::new(pr);
        // Left uninitialised, as in `ray_first_wide`.
        let mut stack = [MaybeUninit::<u32>::uninit(); MAX_WIDE_STACK];
        let mut link = 0u32;
        let mut sp = 0;
        loop {
            if let Some(packets) = leaf_packets(link) {
                for p in &self.packets[packets] {
                    let lanes = p.hits(&ray, max_t);
                    let (mut hit, mut exact) = (lanes.hit, lanes.exact);
                    while hit != 0 {
                        let lane = hit.trailing_zeros() as usize & 3;
                        hit &= hit - 1;
                        let seen = Crossing::Hit(TriangleHit {
                            t: lanes.t[lane],
                            barycentric: lanes.barycentric(lane),
                        });
                        if visit(p.pos[lane] as usize, seen) {
                            return;
                        }
                    }
                    while exact != 0 {
                        let lane = exact.trailing_zeros() as usize & 3;
                        exact &= exact - 1;
                        let pos = p.pos[lane] as usize;
                        match scalar(pos) {
                            Crossing::Miss => {}
                            seen => {
                                if visit(pos, seen) {
                                    return;
                                }
                            }
                        }
                    }
                }
            } else {
                let node = &self.wide[link as usize];
                let (_, mut mask) = node.entries(&ray, max_t);
                while mask != 0 {
                    let lane = mask.trailing_zeros() as usize & 3;
                    mask &= mask - 1;
                    // The last lane pushed is the next one popped: no time to fetch it.
                    if mask != 0 {
                        prefetch(&self.wide, &self.packets, node.link[lane]);
                    }
                    stack[sp & (MAX_WIDE_STACK - 1)] = MaybeUninit::new(node.link[lane]);
                    sp += 1;
                }
            }
            if sp == 0 {
                return;
            }
            sp -= 1;
            // SAFETY: as in `ray_first_wide`, the slot was written by the push that
            // raised `sp` past it.
            link = unsafe { stack[sp & (MAX_WIDE_STACK - 1)].assume_init() };
        }
    }

    /// Whether any triangle is hit within `[0, max_t]` (shadow rays: stops at the first
    /// hit found).
    pub fn ray_any(&self, ray: &Ray, max_t: f32) -> bool {
        let pr = PreparedRay::new(ray);
        if !pr.valid || max_t.is_nan() || max_t < 0.0 {
            return false;
        }
        let mut hit = false;
        self.ray_crossings(&pr, max_t, |_, seen| {
            hit = matches!(seen, Crossing::Hit(_));
            hit
        });
        hit
    }

    /// Every hit within `[0, max_t]`, sorted by `t` then triangle, into `out` (cleared).
    pub fn ray_all(&self, ray: &Ray, max_t: f32, out: &mut Vec<MeshHit>) {
        out.clear();
        let pr = PreparedRay::new(ray);
        if !pr.valid || max_t.is_nan() || max_t < 0.0 {
            return;
        }
        self.ray_crossings(&pr, max_t, |pos, seen| {
            if let Crossing::Hit(h) = seen {
                out.push(self.hit_at(pos, h.t, h.barycentric));
            }
            false
        });
        out.sort_unstable_by(|x, y| x.t.total_cmp(&y.t).then(x.triangle.cmp(&y.triangle)));
    }

    /// The crossings of an infinite ray (count, and whether an edge-on triangle made the
    /// count unreliable).
    pub(crate) fn crossings(&self, ray: &Ray) -> (u32, bool) {
        let pr = PreparedRay::new(ray);
        let (mut count, mut edge_on) = (0, false);
        if !pr.valid {
            return (0, false);
        }
        self.ray_crossings(&pr, f32::INFINITY, |_, seen| {
            match seen {
                Crossing::Hit(_) => count += 1,
                Crossing::EdgeOn => edge_on = true,
                Crossing::Miss => {}
            }
            false
        });
        (count, edge_on)
    }

    /// Visits every leaf whose volume overlaps `query`; `leaf` returns `true` to stop.
    fn volume_leaves(&self, query: &Volume, leaf: impl FnMut(usize, usize) -> bool) {
        self.descend(|v| impact_narrow::overlaps(&v.to_volume(), query), leaf);
    }

    /// Depth-first descent of the binary tree into every child whose volume passes
    /// `enter`, handing each leaf's triangle range to `leaf`, which returns `true` to stop.
    fn descend(&self, enter: impl Fn(&V) -> bool, mut leaf: impl FnMut(usize, usize) -> bool) {
        let mut stack = [(0u32, 0u32); STACK];
        let mut sp = 0;
        if enter(&self.root.volume) {
            stack[0] = (self.root.index, self.root.count);
            sp = 1;
        }
        while sp > 0 {
            sp -= 1;
            let (index, count) = stack[sp];
            if count > 0 {
                if leaf(index as usize, (index + count) as usize) {
                    return;
                }
                continue;
            }
            for c in &self.nodes[index as usize].children {
                if enter(&c.volume) {
                    stack[sp] = (c.index, c.count);
                    sp += 1;
                }
            }
        }
    }

    /// Every triangle that meets the solid `query` volume (closed sets), ascending, into
    /// `out` (cleared).
    pub fn overlapping(&self, query: &Volume, out: &mut Vec<u32>) {
        out.clear();
        self.volume_leaves(query, |lo, hi| {
            for pos in lo..hi {
                if triangle_meets_volume(self.tris[pos], query) {
                    out.push(self.order[pos]);
                }
            }
            false
        });
        out.sort_unstable();
    }

    /// Every triangle whose own box meets the box `query` (closed), ascending, into
    /// `out` (cleared): the candidates of a contact query, without the exact triangle
    /// test, which the contact itself makes.
    pub fn candidates(&self, query: &Aabb, out: &mut Vec<u32>) {
        out.clear();
        self.for_each_candidate(query, |i| out.push(i));
        out.sort_unstable();
    }

    /// The triangles of [`candidates`](Self::candidates) handed to `f` in traversal
    /// order (not sorted), for a caller that keeps them in a buffer of its own (a
    /// contact query's stack buffer: no allocation per query).
    pub fn for_each_candidate(&self, query: &Aabb, mut f: impl FnMut(u32)) {
        let meets = |b: &Aabb| b.min.cmple(query.max).all() && b.max.cmpge(query.min).all();
        self.descend(
            |v| meets(&v.bounds()),
            |lo, hi| {
                for pos in lo..hi {
                    let [a, b, c] = self.tris[pos];
                    let (min, max) = (a.min(b).min(c), a.max(b).max(c));
                    if min.cmple(query.max).all() && max.cmpge(query.min).all() {
                        f(self.order[pos]);
                    }
                }
                false
            },
        );
    }

    /// Whether some triangle is within `distance` of `p`.
    pub(crate) fn near_surface(&self, p: Vec3, distance: f32) -> bool {
        let Ok(ball) = impact_narrow::Sphere::new(p, distance) else {
            return false;
        };
        let d2 = distance as f64 * distance as f64;
        let mut near = false;
        self.volume_leaves(&Volume::Sphere(ball), |lo, hi| {
            near = self.tris[lo..hi]
                .iter()
                .any(|&t| point_triangle_distance_squared(p, t) <= d2);
            near
        });
        near
    }

    /// Whether `p` is inside the closed mesh; see [`crate::membership`] for the
    /// convention (the surface counts as inside).
    pub fn contains_point(&self, p: Vec3) -> bool {
        crate::membership::contains(
            p,
            self.scale,
            |q, d| self.near_surface(q, d),
            |r| self.crossings(r),
        )
    }

    /// Every pair `(a, b)` of a triangle of `self` and a triangle of `other` that meet,
    /// with `other` placed at `pose` in this mesh's frame; sorted, into `out` (cleared).
    pub fn overlapping_pairs(&self, other: &Bvh<V>, pose: &Pose, out: &mut Vec<[u32; 2]>) {
        out.clear();
        self.node_pairs(
            other,
            |a, b| impact_narrow::overlaps(&a.to_volume(), &b.transformed(pose).to_volume()),
            |a_lo, a_hi, b_lo, b_hi| {
                for pb in b_lo..b_hi {
                    let tb = other.tris[pb].map(|v| pose.transform_point(v));
                    for pa in a_lo..a_hi {
                        if triangles_meet(self.tris[pa], tb) {
                            out.push([self.order[pa], other.order[pb]]);
                        }
                    }
                }
            },
        );
        out.sort_unstable();
    }

    /// The closest distance between the two meshes (`other` at `pose` in this frame) and
    /// the pair of triangles attaining it (ties to the smallest pair); 0 when they meet.
    pub fn closest(&self, other: &Bvh<V>, pose: &Pose) -> (f32, [u32; 2]) {
        let best = std::cell::Cell::new((f64::INFINITY, [u32::MAX; 2]));
        self.node_pairs(
            other,
            |a, b| box_distance_squared(&a.bounds(), &b.transformed(pose).bounds()) <= best.get().0,
            |a_lo, a_hi, b_lo, b_hi| {
                let mut current = best.get();
                for pb in b_lo..b_hi {
                    let tb = other.tris[pb].map(|v| pose.transform_point(v));
                    for pa in a_lo..a_hi {
                        let d = triangle_distance_squared(self.tris[pa], tb);
                        let pair = [self.order[pa], other.order[pb]];
                        if d < current.0 || (d == current.0 && pair < current.1) {
                            current = (d, pair);
                        }
                    }
                }
                best.set(current);
            },
        );
        let (d, pair) = best.get();
        (d.sqrt() as f32, pair)
    }

    /// The volumes of every inner node's two children, parents before children.
    pub fn node_volumes(&self) -> impl Iterator<Item = &V> + '_ {
        self.nodes
            .iter()
            .flat_map(|n| n.children.iter().map(|c| &c.volume))
    }

    /// The simultaneous descent of [`overlapping_pairs`](Self::overlapping_pairs) and
    /// [`closest`](Self::closest), for pair queries of one's own: `keep(a, b)` gets a
    /// volume of `self` and one of `other`, each in its own frame, and says whether the
    /// pair goes on; the pairs of leaves it keeps go to `leaves` as `(triangles of self,
    /// their mesh indices, triangles of other, their mesh indices)`.
    pub fn descend_pairs(
        &self,
        other: &Bvh<V>,
        keep: impl FnMut(&V, &V) -> bool,
        mut leaves: impl FnMut(&[[Vec3; 3]], &[u32], &[[Vec3; 3]], &[u32]),
    ) {
        self.node_pairs(other, keep, |a_lo, a_hi, b_lo, b_hi| {
            leaves(
                &self.tris[a_lo..a_hi],
                &self.order[a_lo..a_hi],
                &other.tris[b_lo..b_hi],
                &other.order[b_lo..b_hi],
            )
        });
    }

    /// Descends both hierarchies together: pairs whose volumes pass `keep` are split
    /// (the one with the larger box, or the inner one) until both are leaves, which go to
    /// `leaves` with their leaf-position ranges.
    fn node_pairs(
        &self,
        other: &Bvh<V>,
        mut keep: impl FnMut(&V, &V) -> bool,
        mut leaves: impl FnMut(usize, usize, usize, usize),
    ) {
        let mut stack = [(self.root, other.root); 4 * STACK];
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let (a, b) = stack[sp];
            if !keep(&a.volume, &b.volume) {
                continue;
            }
            if a.count > 0 && b.count > 0 {
                let (a_lo, b_lo) = (a.index as usize, b.index as usize);
                leaves(a_lo, a_lo + a.count as usize, b_lo, b_lo + b.count as usize);
                continue;
            }
            let split_a = b.count > 0
                || (a.count == 0 && a.volume.bounds().half_area() >= b.volume.bounds().half_area());
            if split_a {
                for ca in self.nodes[a.index as usize].children {
                    stack[sp] = (ca, b);
                    sp += 1;
                }
            } else {
                for cb in other.nodes[b.index as usize].children {
                    stack[sp] = (a, cb);
                    sp += 1;
                }
            }
        }
    }
}

/// Squared distance between two boxes (0 when they touch), in f64.
fn box_distance_squared(a: &Aabb, b: &Aabb) -> f64 {
    let gap = (a.min.as_dvec3() - b.max.as_dvec3())
        .max(b.min.as_dvec3() - a.max.as_dvec3())
        .max(glam::DVec3::ZERO);
    gap.length_squared()
}

/// Nodes visited and triangles tested by a query.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TraversalStats {
    /// Inner nodes visited.
    pub nodes: u64,
    /// Triangles tested.
    pub triangles: u64,
}
