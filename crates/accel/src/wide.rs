//! The speed path of the AABB hierarchy: the binary tree collapsed into a 4-wide one with
//! the children's boxes in structure-of-arrays lanes (`Vec4` per slab plane: one SIMD
//! slab test for four boxes), near children first.
//!
//! The ray picks each axis's entry and exit plane by the sign of its direction once, so
//! the slab test needs no per-lane min/max of the two plane distances; and each node
//! stores, per direction octant, its lanes ordered along that octant's diagonal, so the
//! traversal pushes hit lanes far to near without sorting distances (a wrong guess costs
//! a visit, never an answer: the first hit is the smallest over every leaf entered).
//!
//! The lanes hold the binary tree's own (padded) boxes, and the slab test is the same
//! conservative one (Ize 2013), so the wide traversal visits a superset of the leaves the
//! exact test would and answers exactly as the binary one.

use crate::build::STACK;
use crate::bv::SLAB_FAR_SCALE;
use crate::triangle::PreparedRay;
use glam::{Vec3, Vec4};
use impact_narrow::Aabb;

/// Four children: boxes in lanes, links beside them; 128 bytes, two cache lines.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct Node4 {
    /// Slab planes `[min x, max x, min y, max y, min z, max z]`, four lanes each. An
    /// unused lane holds the inverted empty box (`+∞` minima, `−∞` maxima), which no
    /// ray enters through the sign-ordered test (a min/max slab test would take it for
    /// the whole space).
    planes: [Vec4; 6],
    /// Each lane's link: a wide-node index, or a [`leaf_link`].
    pub link: [u32; 4],
    /// Per direction octant (bit `a` set when the direction's component `a` is
    /// negative), the lanes' order from far to near, as an index into [`ORDERS`].
    pub order: [u8; 8],
}

/// The 24 orders of four lanes (`ORDERS[i][slot]` = the lane at that slot), padded to a
/// power of two so that masking an index proves it in range.
pub(crate) const ORDERS: [[u8; 4]; 32] = orders();

const fn orders() -> [[u8; 4]; 32] {
    let mut out = [[0u8, 1, 2, 3]; 32];
    let mut n = 0;
    let mut code = 0;
    while code < 256 {
        let p = [code & 3, (code >> 2) & 3, (code >> 4) & 3, (code >> 6) & 3];
        let distinct = p[0] != p[1]
            && p[0] != p[2]
            && p[0] != p[3]
            && p[1] != p[2]
            && p[1] != p[3]
            && p[2] != p[3];
        if distinct {
            out[n] = [p[0] as u8, p[1] as u8, p[2] as u8, p[3] as u8];
            n += 1;
        }
        code += 1;
    }
    out
}

/// `SLOTS[order][mask]`: the lane mask `mask` carried to slot positions of `order`.
pub(crate) const SLOTS: [[u8; 16]; 32] = slots();

const fn slots() -> [[u8; 16]; 32] {
    let mut out = [[0u8; 16]; 32];
    let mut o = 0;
    while o < 32 {
        let mut mask = 0;
        while mask < 16 {
            let mut slot = 0;
            while slot < 4 {
                if mask >> ORDERS[o][slot] & 1 != 0 {
                    out[o][mask] |= 1 << slot;
                }
                slot += 1;
            }
            mask += 1;
        }
        o += 1;
    }
    out
}

/// A binary child as the collapse sees it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BinaryChild {
    pub bounds: Aabb,
    pub index: u32,
    pub count: u32,
}

/// Collapses the binary tree of `binary_nodes` inner nodes (children of each via
/// `children`) below the inner root node `root` into wide nodes, the root wide node 0,
/// and its leaves into packets of the triangles `tris` (in leaf order).
pub(crate) fn collapse(
    root: u32,
    binary_nodes: usize,
    children: &dyn Fn(u32) -> [BinaryChild; 2],
    tris: &[[Vec3; 3]],
) -> (Vec<Node4>, Vec<Packet>) {
    // Reserved at their bounds (a wide node takes at least one inner node, a packet at
    // least one triangle) instead of grown by doubling, which on a large mesh copied
    // every array once more and faulted in its pages twice; the unused tail is never
    // touched, and is handed back in place.
    let mut nodes = Vec::with_capacity(binary_nodes.max(1));
    nodes.push(empty());
    let mut out = Collapsed {
        nodes,
        packets: Vec::with_capacity(tris.len()),
        children,
        tris,
    };
    out.fill(0, root);
    out.nodes.shrink_to_fit();
    out.packets.shrink_to_fit();
    (out.nodes, out.packets)
}

struct Collapsed<'a> {
    nodes: Vec<Node4>,
    packets: Vec<Packet>,
    children: &'a dyn Fn(u32) -> [BinaryChild; 2],
    tris: &'a [[Vec3; 3]],
}

/// The most entries a depth-first traversal of a wide tree of `depth` levels keeps on its
/// stack: three siblings left behind per level above, four children pushed at the bottom.
pub(crate) const fn stack_bound(depth: usize) -> usize {
    3 * depth + 1
}

/// A power of two above [`stack_bound`] of the deepest tree the builder makes (the
/// wide tree is no deeper than the binary one).
pub(crate) const MAX_WIDE_STACK: usize = 512;
const _: () = assert!(stack_bound(STACK) <= MAX_WIDE_STACK);

fn empty() -> Node4 {
    let (lo, hi) = (Vec4::INFINITY, Vec4::NEG_INFINITY);
    Node4 {
        planes: [lo, hi, lo, hi, lo, hi],
        link: [0; 4],
        order: [0; 8],
    }
}

/// The lanes' order, far to near, along each octant's diagonal: by the projection of the
/// box centres on it (ties by lane, so the order is deterministic). An octant's order is
/// the reverse of its opposite's, up to ties.
fn octant_orders(centres: &[Vec3]) -> [u8; 8] {
    let mut out = [0u8; 8];
    for (octant, slot) in out.iter_mut().enumerate() {
        let dir = Vec3::new(
            if octant & 1 != 0 { -1.0 } else { 1.0 },
            if octant & 2 != 0 { -1.0 } else { 1.0 },
            if octant & 4 != 0 { -1.0 } else { 1.0 },
        );
        // Unused lanes go first (farthest): they are never entered anyway.
        let keys: [f32; 4] =
            std::array::from_fn(|lane| centres.get(lane).map_or(f32::INFINITY, |c| c.dot(dir)));
        // Farther (larger key, then smaller lane) first: each lane's slot is the number of
        // lanes ahead of it.
        let mut code = 0usize;
        for lane in 0..4 {
            let ahead = (0..4)
                .filter(|&other| {
                    other != lane
                        && match keys[other].total_cmp(&keys[lane]) {
                            std::cmp::Ordering::Greater => true,
                            std::cmp::Ordering::Equal => other < lane,
                            std::cmp::Ordering::Less => false,
                        }
                })
                .count();
            code |= lane << (2 * ahead);
        }
        *slot = ORDER_OF_CODE[code & 255];
    }
    out
}

/// The index in [`ORDERS`] of the order packed as two bits per slot (0 for codes that
/// are no permutation).
const ORDER_OF_CODE: [u8; 256] = order_of_code();

const fn order_of_code() -> [u8; 256] {
    let mut out = [0u8; 256];
    let mut i = 0;
    while i < 24 {
        let o = ORDERS[i];
        let code =
            o[0] as usize | (o[1] as usize) << 2 | (o[2] as usize) << 4 | (o[3] as usize) << 6;
        out[code] = i as u8;
        i += 1;
    }
    out
}

impl Collapsed<'_> {
    fn fill(&mut self, slot: usize, binary: u32) {
        let children = self.children;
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
        let mut centres = [Vec3::ZERO; 4];
        for (lane, k) in kids[..n].iter().enumerate() {
            for axis in 0..3 {
                node.planes[2 * axis][lane] = k.bounds.min[axis];
                node.planes[2 * axis + 1][lane] = k.bounds.max[axis];
            }
            centres[lane] = k.bounds.center();
            if k.count > 0 {
                let (lo, hi) = (k.index as usize, (k.index + k.count) as usize);
                node.link[lane] = leaf_link(self.packets.len(), hi - lo);
                for start in (lo..hi).step_by(PACKET) {
                    let end = (start + PACKET).min(hi);
                    self.packets.push(packet(start, &self.tris[start..end]));
                }
            } else {
                node.link[lane] = self.nodes.len() as u32;
                pending[inner] = (self.nodes.len(), k.index);
                inner += 1;
                self.nodes.push(empty());
            }
        }
        node.order = octant_orders(&centres[..n]);
        self.nodes[slot] = node;
        for &(slot, binary) in &pending[..inner] {
            self.fill(slot, binary);
        }
    }
}

/// Triangles per [`Packet`].
pub(crate) const PACKET: usize = 4;

/// Marks a leaf link.
const LEAF: u32 = 1 << 31;

/// The most packets a leaf link can address.
pub(crate) const MAX_PACKETS: usize = 1 << 29;

/// The link of a leaf of `count` triangles (1 to 16) in the packets from `first`: the
/// leaf bit, the first packet, and the packet count less one in the low two bits.
pub(crate) fn leaf_link(first: usize, count: usize) -> u32 {
    LEAF | (first as u32) << 2 | (count.div_ceil(PACKET).clamp(1, 4) - 1) as u32
}

/// The packets of a leaf link; `None` for a wide-node link.
#[inline(always)]
pub(crate) fn leaf_packets(link: u32) -> Option<std::ops::Range<usize>> {
    (link & LEAF != 0).then(|| {
        let first = first_packet(link);
        first..first + (link & 3) as usize + 1
    })
}

/// The first packet of a leaf link.
#[inline(always)]
fn first_packet(link: u32) -> usize {
    ((link & !LEAF) >> 2) as usize
}

/// Asks the cache for the first line of what `link` points to (a wide node or a leaf's
/// first packet). A traversal pushes an entry and visits it only after the nearer
/// lanes' subtrees, by when the read has landed; on a tree larger than the caches the
/// reads of nodes and packets are most of a ray's time. One line measured as fast as
/// both of a node's: the neighbouring line arrives with it.
#[inline(always)]
pub(crate) fn prefetch(nodes: &[Node4], packets: &[Packet], link: u32) {
    #[cfg(target_arch = "x86_64")]
    {
        use core::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let at: *const i8 = if link & LEAF != 0 {
            packets.as_ptr().wrapping_add(first_packet(link)).cast()
        } else {
            nodes.as_ptr().wrapping_add(link as usize).cast()
        };
        // SAFETY: a prefetch is a hint that reads nothing; any address is allowed.
        unsafe {
            _mm_prefetch(at, _MM_HINT_T0);
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (nodes, packets, link);
}

/// Four triangles of a leaf in lanes, for the first-hit traversal's 4-wide watertight
/// test; 160 bytes.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub(crate) struct Packet {
    /// `corners[corner][axis]`: a coordinate of one corner of each lane's triangle. An
    /// unused lane holds NaN corners, which no ray hits.
    corners: [[Vec4; 3]; 3],
    /// Leaf position of each lane's triangle (`u32::MAX` for an unused lane).
    pub pos: [u32; 4],
}

/// The triangles at leaf positions `first..` (at most four) as a packet.
pub(crate) fn packet(first: usize, tris: &[[Vec3; 3]]) -> Packet {
    let mut p = Packet {
        corners: [[Vec4::NAN; 3]; 3],
        pos: [u32::MAX; 4],
    };
    for (lane, tri) in tris.iter().take(PACKET).enumerate() {
        for (corner, v) in tri.iter().enumerate() {
            for axis in 0..3 {
                p.corners[corner][axis][lane] = v[axis];
            }
        }
        p.pos[lane] = (first + lane) as u32;
    }
    p
}

impl Packet {
    /// Triangles in use.
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.pos.iter().filter(|&&p| p != u32::MAX).count()
    }

    /// The watertight test of [`triangle::cross`](crate::triangle::cross) on four
    /// triangles at once, with the same f32 operations in the same order, so a lane's
    /// `t` and barycentrics are bit for bit the scalar test's. Lanes the lanes cannot
    /// decide are marked `exact`: those with an edge function exactly zero (the ray
    /// through an edge or vertex, or an edge-on triangle), which need the scalar test's
    /// f64 recomputation and tie rules.
    #[inline(always)]
    pub fn hits(&self, ray: &WideRay, max_t: f32) -> LaneHits {
        let [kx, ky, kz] = ray.k;
        let [sx, sy, sz] = ray.shear;
        let o = &ray.origin;
        let project = |c: &[Vec4; 3]| {
            let z = c[kz] - o[kz];
            ((c[kx] - o[kx]) - sx * z, (c[ky] - o[ky]) - sy * z, sz * z)
        };
        let (ax, ay, az) = project(&self.corners[0]);
        let (bx, by, bz) = project(&self.corners[1]);
        let (cx, cy, cz) = project(&self.corners[2]);
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        let zero = Vec4::ZERO;
        let exact = u.cmpeq(zero) | v.cmpeq(zero) | w.cmpeq(zero);
        let inside = (u.cmpgt(zero) & v.cmpgt(zero) & w.cmpgt(zero))
            | (u.cmplt(zero) & v.cmplt(zero) & w.cmplt(zero));
        let mut out = LaneHits {
            t: zero,
            hit: 0,
            exact: exact.bitmask(),
            uvw: [u, v, w],
            det: zero,
        };
        // Most packets a ray reaches have no lane around it: skip the distances.
        if inside.bitmask() == 0 {
            return out;
        }
        let det = u + v + w;
        let flip = Vec4::select(det.cmplt(zero), Vec4::NEG_ONE, Vec4::ONE);
        let t_scaled = (u * az + v * bz + w * cz) * flip;
        let det_abs = det * flip;
        let max = Vec4::splat(max_t);
        let t = t_scaled / det_abs;
        let hit = inside
            & t_scaled.cmpge(zero)
            & t_scaled.cmple(max * det_abs)
            & t.cmpge(zero)
            & t.cmple(max);
        out.t = t;
        out.hit = hit.bitmask();
        out.det = det;
        out
    }
}

/// What [`Packet::hits`] found in each lane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LaneHits {
    /// Each hit lane's `t`.
    pub t: Vec4,
    /// Lanes hit within `[0, max_t]`.
    pub hit: u32,
    /// Lanes for the scalar test.
    pub exact: u32,
    uvw: [Vec4; 3],
    det: Vec4,
}

impl LaneHits {
    /// A hit lane's barycentrics, as the scalar test computes them.
    #[inline(always)]
    pub fn barycentric(&self, lane: usize) -> Vec3 {
        let inv = 1.0 / self.det[lane];
        let [u, v, w] = self.uvw;
        Vec3::new(u[lane] * inv, v[lane] * inv, w[lane] * inv)
    }
}

/// The triangles `ids` (at most four) as a packet whose lanes' positions are the ids.
pub(crate) fn packet_of_ids(ids: &[u32], tris: &[[Vec3; 3]]) -> Packet {
    let mut p = packet(0, &[]);
    for (lane, &id) in ids.iter().take(PACKET).enumerate() {
        for (corner, v) in tris[id as usize].iter().enumerate() {
            for axis in 0..3 {
                p.corners[corner][axis][lane] = v[axis];
            }
        }
        p.pos[lane] = id;
    }
    p
}

/// The best first hit so far: `t`, triangle index, the winner's position and its
/// barycentrics.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FirstHit {
    pub t: f32,
    pub id: u32,
    pub pos: Option<usize>,
    pub barycentric: Vec3,
}

impl FirstHit {
    /// No hit yet, within `max_t`.
    pub fn none(max_t: f32) -> FirstHit {
        FirstHit {
            t: max_t,
            id: u32::MAX,
            pos: None,
            barycentric: Vec3::ZERO,
        }
    }
}

impl Packet {
    /// Folds the packet's hits before `best` into it: the lanes' test, and the scalar
    /// test (f64 recomputation, tie rules) for the lanes it cannot decide. `tris` is
    /// indexed by position and `id_of` maps a position to its triangle index.
    #[inline(always)]
    pub(crate) fn fold_first(
        &self,
        ray: &WideRay,
        pr: &PreparedRay,
        tris: &[[Vec3; 3]],
        id_of: impl Fn(usize) -> u32,
        best: &mut FirstHit,
    ) {
        let lanes = self.hits(ray, best.t);
        let (mut hit, mut exact) = (lanes.hit, lanes.exact);
        while exact != 0 {
            let pos = self.pos[exact.trailing_zeros() as usize & 3] as usize;
            exact &= exact - 1;
            let [a, b, c] = tris[pos];
            if let Some(h) = crate::triangle::intersect(pr, a, b, c, best.t) {
                let id = id_of(pos);
                if crate::bvh::before(h.t, id, best.t, best.id) {
                    *best = FirstHit {
                        t: h.t,
                        id,
                        pos: Some(pos),
                        barycentric: h.barycentric,
                    };
                }
            }
        }
        while hit != 0 {
            let lane = hit.trailing_zeros() as usize & 3;
            hit &= hit - 1;
            let pos = self.pos[lane] as usize;
            let id = id_of(pos);
            if crate::bvh::before(lanes.t[lane], id, best.t, best.id) {
                *best = FirstHit {
                    t: lanes.t[lane],
                    id,
                    pos: Some(pos),
                    barycentric: lanes.barycentric(lane),
                };
            }
        }
    }
}

/// The ray in lane form.
pub(crate) struct WideRay {
    origin: [Vec4; 3],
    inv: [Vec4; 3],
    /// [`PreparedRay`]'s component permutation and shear, for [`Packet::hits`].
    k: [usize; 3],
    shear: [Vec4; 3],
    /// Per axis, the plane the ray enters the slab through (`2·axis`, the minimum, for a
    /// positive direction; `2·axis + 1` otherwise); the exit plane is the other one.
    entry: [usize; 3],
    /// The direction's octant, as [`Node4::order`] is indexed.
    pub octant: usize,
}

impl WideRay {
    #[inline(always)]
    pub fn new(ray: &PreparedRay) -> WideRay {
        let (o, i): (Vec3, Vec3) = (ray.ray.origin, ray.inv_dir);
        // The sign of `inv_dir`, which keeps the sign of a zero component of `dir`.
        let neg = i.is_negative_bitmask() as usize;
        WideRay {
            origin: [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)],
            inv: [Vec4::splat(i.x), Vec4::splat(i.y), Vec4::splat(i.z)],
            entry: [neg & 1, 2 + ((neg >> 1) & 1), 4 + ((neg >> 2) & 1)],
            // `min` proves the range to the compiler with a compare, not a division.
            k: ray.k.map(|k| k.min(2)),
            shear: [
                Vec4::splat(ray.shear.x),
                Vec4::splat(ray.shear.y),
                Vec4::splat(ray.shear.z),
            ],
            octant: neg & 7,
        }
    }
}

impl Node4 {
    /// The entry distance of each lane and the mask of lanes entered within `max_t`.
    #[inline(always)]
    pub fn entries(&self, ray: &WideRay, max_t: f32) -> (Vec4, u32) {
        let p = &self.planes;
        let [ex, ey, ez] = ray.entry;
        // `^ 1` turns an entry plane into the exit plane of its axis.
        let slab = |entry: usize, axis: usize| {
            let near = (p[entry] - ray.origin[axis]) * ray.inv[axis];
            let far = (p[entry ^ 1] - ray.origin[axis]) * ray.inv[axis];
            (near, far)
        };
        let (nx, fx) = slab(ex, 0);
        let (ny, fy) = slab(ey, 1);
        let (nz, fz) = slab(ez, 2);
        let near = nx.max(ny).max(nz).max(Vec4::ZERO);
        let far = (fx.min(fy).min(fz) * SLAB_FAR_SCALE).min(Vec4::splat(max_t));
        (near, near.cmple(far).bitmask())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn node4_fills_two_cache_lines_and_packets_two_and_a_half() {
        assert_eq!(std::mem::size_of::<Node4>(), 128);
        assert_eq!(std::mem::size_of::<Packet>(), 160);
    }

    #[test]
    fn leaf_links_round_trip() {
        for (first, count) in [(0, 1), (7, 4), (9, 5), (MAX_PACKETS - 4, 16)] {
            let packets = leaf_packets(leaf_link(first, count)).unwrap();
            assert_eq!(packets, first..first + count.div_ceil(PACKET));
        }
        assert_eq!(leaf_packets(12), None);
    }
}
