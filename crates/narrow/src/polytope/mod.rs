//! Convex polytopes built from half-spaces: the exact shape of a k-DOP, an AABB or an
//! OBB, and their intersections.
//!
//! [`ConvexPolytope`] stores its vertices, supporting planes, faces and edges inline
//! (`smallvec`) with room for the worst case of a 26-DOP (26 faces, 48 vertices, 72
//! edges), so building one allocates nothing. Construction runs in f64 around a local
//! origin and merges vertices closer than a tolerance relative to the polytope's size
//! (and to the f32 precision of its coordinates), so degenerate inputs (a k-DOP of one
//! point, a segment or a flat quad) give a flat polytope with the right vertices.
//!
//! ```
//! use impact_narrow::{polytope::ConvexPolytope, Kdop};
//! use glam::Vec3;
//! // The 14-DOP of the corners of the unit cube is the cube (each corner plane only
//! // touches a corner); of a segment along x it is that segment.
//! let corners = (0..8).map(|i| Vec3::new((i & 1) as f32, (i >> 1 & 1) as f32, (i >> 2) as f32));
//! let cube = ConvexPolytope::from_kdop(&Kdop::<14>::from_points(corners).unwrap());
//! assert_eq!((cube.vertices().len(), cube.faces().count()), (8, 6));
//! assert!((cube.volume() - 1.0).abs() < 1e-6);
//! let rod = ConvexPolytope::from_kdop(&Kdop::<14>::from_points([Vec3::ZERO, Vec3::X]).unwrap());
//! assert_eq!(rod.vertices().len(), 2);
//! assert_eq!(rod.edges().len(), 1);
//! ```

mod build;
pub(crate) mod closest;
mod distance;
pub(crate) mod feasible;

use crate::{Aabb, Kdop, Obb, Pose};
use build::{Builder, Plane64};
use glam::{DVec3, Vec3, Vec4};
use smallvec::SmallVec;

/// A face of a [`ConvexPolytope`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Face<'a> {
    /// Outward unit normal.
    pub normal: Vec3,
    /// The face's plane is `normal · x = offset`; the polytope is on `normal · x <= offset`.
    pub offset: f32,
    /// Indices into [`ConvexPolytope::vertices`], counter-clockwise seen from outside.
    pub vertices: &'a [u8],
}

#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub(crate) struct FaceRecord {
    pub plane: u8,
    pub start: u16,
    pub len: u8,
}

/// A closed convex polytope: vertices, faces (plane plus counter-clockwise vertex
/// cycle) and edges. It may be empty, or flat (a polygon, a segment, a point), in which
/// case [`volume`](Self::volume) is 0 and faces/edges describe what is left (a flat
/// polygon has its two faces back to back; a segment has one edge and no face).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ConvexPolytope {
    vertices: SmallVec<[Vec3; 48]>,
    /// Every plane of the input that touches the polytope (faces, and planes touching it
    /// only along an edge or at a vertex): unit normal and offset.
    planes: SmallVec<[(Vec3, f32); 26]>,
    faces: SmallVec<[FaceRecord; 26]>,
    face_indices: SmallVec<[u8; 144]>,
    edges: SmallVec<[[u8; 2]; 72]>,
    /// The distinct unit edge directions (up to sign), in order of first appearance in
    /// `edges`: a k-DOP's edges run along few directions, and the contact SAT crosses
    /// them pairwise, so they are found once here rather than per query.
    edge_dirs: SmallVec<[Vec3; 32]>,
    /// `edge_faces[e]`: the indices (into `faces`) of the two faces meeting at edge `e`,
    /// `NO_FACE` where there is none (a segment's edge, degenerate input).
    edge_faces: SmallVec<[[u8; 2]; 72]>,
    /// The vertices as four-wide columns `[x, y, z]`, four vertices per block, the last
    /// block padded with copies of vertex 0: projections on an axis take a step per four
    /// vertices.
    columns: SmallVec<[[Vec4; 3]; 12]>,
    /// The length of the vertices' bounding box diagonal, set with `columns`: the size
    /// the distance and time-of-impact queries scale their tolerances by, once rather
    /// than a pass over the vertices per query.
    diagonal: f32,
    tolerance: f32,
}

/// The vertices as blocks of four `[x, y, z]` columns, padded with vertex 0.
fn columns_of(verts: &[Vec3]) -> SmallVec<[[Vec4; 3]; 12]> {
    let pad = verts.first().copied().unwrap_or(Vec3::ZERO);
    verts
        .chunks(4)
        .map(|c| {
            let at = |k: usize| c.get(k).copied().unwrap_or(pad);
            let (p, q, r, s) = (at(0), at(1), at(2), at(3));
            [
                Vec4::new(p.x, q.x, r.x, s.x),
                Vec4::new(p.y, q.y, r.y, s.y),
                Vec4::new(p.z, q.z, r.z, s.z),
            ]
        })
        .collect()
}

/// The entry of [`ConvexPolytope::edge_faces`] for a missing face.
pub(crate) const NO_FACE: u8 = u8::MAX;

/// The unit normal and offset (f64) of k-DOP slab `i` of `kdop`, max side and min side.
#[inline]
pub(crate) fn kdop_planes<const K: usize>(kdop: &Kdop<K>, i: usize) -> (DVec3, f64, f64) {
    let id = Kdop::<K>::axis_ids()[i] as usize;
    let inv = INV_AXIS_LEN[id];
    (
        UNIT_AXES[id],
        kdop.max(i) as f64 * inv,
        kdop.min(i) as f64 * inv,
    )
}

/// `1 / |KDOP_AXES[i]|`.
pub(crate) const INV_AXIS_LEN: [f64; 13] = {
    let s2 = std::f64::consts::FRAC_1_SQRT_2;
    let s3 = 0.577_350_269_189_625_8;
    [1.0, 1.0, 1.0, s3, s3, s3, s3, s2, s2, s2, s2, s2, s2]
};

/// [`KDOP_AXES`](crate::KDOP_AXES) normalised, in f64.
pub(crate) const UNIT_AXES: [DVec3; 13] = {
    let mut out = [DVec3::ZERO; 13];
    let mut i = 0;
    while i < 13 {
        let a = crate::KDOP_AXES[i];
        let s = INV_AXIS_LEN[i];
        out[i] = DVec3::new(a.x as f64 * s, a.y as f64 * s, a.z as f64 * s);
        i += 1;
    }
    out
};

/// The construction/overlap tolerance of a k-DOP, from its face box (see
/// [`ConvexPolytope::tolerance`]).
#[inline]
pub(crate) fn kdop_tolerance<const K: usize>(kdop: &Kdop<K>) -> f64 {
    let b = kdop.aabb();
    let size = (b.max - b.min).abs().as_dvec3().length();
    let magnitude = b.min.abs().max(b.max.abs()).max_element() as f64;
    build::tolerance(size, magnitude)
}

/// Whether the half-spaces `n · x <= d` (unit normals, f64, world frame) have a common
/// point inside the box `[lo, hi]`: the exact overlap test of two convex polytopes given
/// by their faces (pass both face sets and the intersection of their bounding boxes).
/// Seidel's linear program, closed sets, relaxed only by f64 rounding noise. Its
/// expected time is linear when the half-spaces come in random order; a spatially
/// sorted list (faces of a hull in construction order) can make it quadratic.
///
/// ```
/// use impact_narrow::polytope::halfspaces_meet;
/// use glam::DVec3;
/// let (lo, hi) = (DVec3::ZERO, DVec3::ONE);
/// let s = 3f64.sqrt();
/// // x + y + z <= 0.3 still cuts a corner off the unit cube; x + y + z <= -0.1 misses it.
/// assert!(halfspaces_meet(lo, hi, &[(DVec3::ONE / s, 0.3 / s)]));
/// assert!(!halfspaces_meet(lo, hi, &[(DVec3::ONE / s, -0.1 / s)]));
/// ```
pub fn halfspaces_meet(lo: DVec3, hi: DVec3, planes: &[(DVec3, f64)]) -> bool {
    if !(lo.is_finite() && hi.is_finite()) || lo.cmpgt(hi).any() {
        return false;
    }
    // Work about the box centre, so the rounding noise is relative to the box.
    let origin = (lo + hi) * 0.5;
    let tol = 1e-12 * ((hi - lo).length() + origin.abs().max_element()) + f64::MIN_POSITIVE;
    let local: Vec<Plane64> = planes
        .iter()
        .map(|&(n, d)| Plane64 {
            n,
            d: d - n.dot(origin),
        })
        .collect();
    feasible::feasible(lo - origin, hi - origin, &local, tol)
}

impl ConvexPolytope {
    /// The polytope of a k-DOP: the intersection of its slabs. Empty when the slabs are
    /// inconsistent (or not finite, which only direct writes to `slabs` can cause).
    ///
    /// ```
    /// use impact_narrow::{polytope::ConvexPolytope, Kdop};
    /// use glam::Vec3;
    /// let cube = Kdop::<6>::from_points([Vec3::ZERO, Vec3::splat(2.0)]).unwrap();
    /// let p = ConvexPolytope::from_kdop(&cube);
    /// assert_eq!((p.vertices().len(), p.faces().count(), p.edges().len()), (8, 6, 12));
    /// assert!((p.volume() - 8.0).abs() < 1e-5);
    /// ```
    pub fn from_kdop<const K: usize>(kdop: &Kdop<K>) -> ConvexPolytope {
        if kdop.slabs.iter().any(|s| !s.is_finite()) {
            return ConvexPolytope::default();
        }
        let aabb = kdop.aabb();
        if aabb.min.cmpgt(aabb.max).any() {
            return ConvexPolytope::default();
        }
        let lo = aabb.min.as_dvec3();
        let hi = aabb.max.as_dvec3();
        let mut b = Builder::from_box(
            (lo + hi) * 0.5,
            [DVec3::X, DVec3::Y, DVec3::Z],
            (hi - lo) * 0.5,
        );
        for i in 3..Kdop::<K>::AXIS_COUNT {
            let (n, dmax, dmin) = kdop_planes(kdop, i);
            let o = n.dot(b.origin);
            b.clip(Plane64 { n, d: dmax - o });
            b.clip(Plane64 { n: -n, d: o - dmin });
        }
        b.finish()
    }

    /// The polytope of an axis-aligned box.
    pub fn from_aabb(aabb: &Aabb) -> ConvexPolytope {
        let lo = aabb.min.as_dvec3();
        let hi = aabb.max.as_dvec3();
        Builder::from_box(
            (lo + hi) * 0.5,
            [DVec3::X, DVec3::Y, DVec3::Z],
            (hi - lo) * 0.5,
        )
        .finish()
    }

    /// The polytope of an oriented box.
    pub fn from_obb(obb: &Obb) -> ConvexPolytope {
        let axes =
            [obb.axes.x_axis, obb.axes.y_axis, obb.axes.z_axis].map(|a| a.as_dvec3().normalize());
        let (center, half) = (obb.center.as_dvec3(), obb.half_extents.as_dvec3());
        let size = 2.0 * half.length();
        let magnitude = center.abs().max_element() + half.length();
        let tol = build::build_tolerance(size, magnitude);
        // A box no thinner than the merge tolerance has the cube's topology, which is
        // written out rather than derived: box–convex contacts build one per query. The
        // builder's incidence derivation would give the same vertices, planes, faces
        // and edges (face cycles may start at another vertex).
        if half.min_element() > tol
            && (center + half).is_finite()
            && axes.iter().all(|a| a.is_finite())
        {
            return Self::cube_topology(center, axes, half, tol);
        }
        Builder::from_box(center, axes, half).finish()
    }

    /// The box `center + Σ axes_k s_k`, `|s_k| <= half_k`, with the builder's numbering:
    /// vertex bit `k` set on the `+` side of axis `k`, plane `2k` the `-k` side and
    /// `2k + 1` the `+k` side, faces in plane order, edges by vertex pair.
    fn cube_topology(center: DVec3, axes: [DVec3; 3], half: DVec3, tol: f64) -> ConvexPolytope {
        // Counter-clockwise seen from outside.
        const CYCLES: [[u8; 4]; 6] = [
            [4, 6, 2, 0],
            [1, 3, 7, 5],
            [1, 5, 4, 0],
            [2, 6, 7, 3],
            [2, 3, 1, 0],
            [4, 5, 7, 6],
        ];
        const EDGES: [[u8; 2]; 12] = [
            [0, 1],
            [0, 2],
            [0, 4],
            [1, 3],
            [1, 5],
            [2, 3],
            [2, 6],
            [3, 7],
            [4, 5],
            [4, 6],
            [5, 7],
            [6, 7],
        ];
        let mut poly = ConvexPolytope::default();
        for corner in 0..8 {
            let mut p = DVec3::ZERO;
            for k in 0..3 {
                p += axes[k]
                    * if corner & (1 << k) != 0 {
                        half[k]
                    } else {
                        -half[k]
                    };
            }
            poly.vertices.push((p + center).as_vec3());
        }
        for k in 0..3 {
            for n in [-axes[k], axes[k]] {
                poly.planes
                    .push((n.as_vec3(), (half[k] + n.dot(center)) as f32));
            }
        }
        for (plane, cycle) in CYCLES.iter().enumerate() {
            poly.faces.push(FaceRecord {
                plane: plane as u8,
                start: poly.face_indices.len() as u16,
                len: 4,
            });
            poly.face_indices.extend_from_slice(cycle);
        }
        // The two faces at each edge, as `derive_query_data` finds them.
        const EDGE_FACES: [[u8; 2]; 12] = [
            [2, 4],
            [0, 4],
            [0, 2],
            [1, 4],
            [1, 2],
            [3, 4],
            [0, 3],
            [1, 3],
            [2, 5],
            [0, 5],
            [1, 5],
            [3, 5],
        ];
        poly.edges.extend_from_slice(&EDGES);
        poly.tolerance = tol as f32;
        poly.edge_dirs = build::distinct_directions(&poly.vertices, &poly.edges);
        poly.edge_faces.extend_from_slice(&EDGE_FACES);
        poly.set_columns();
        poly
    }

    /// The data the contact queries use, derived from vertices, faces and edges: edge
    /// directions, the faces at each edge, the vertex columns.
    pub(crate) fn derive_query_data(&mut self) {
        self.edge_dirs = build::distinct_directions(&self.vertices, &self.edges);
        let mut edge_faces: SmallVec<[[u8; 2]; 72]> = SmallVec::new();
        for &[a, c] in &self.edges {
            let mut at = [NO_FACE; 2];
            let mut found = 0;
            for (fi, f) in self.faces().enumerate() {
                let ids = f.vertices;
                let holds = (0..ids.len()).any(|k| {
                    let (u, w) = (ids[k], ids[(k + 1) % ids.len()]);
                    (u, w) == (a, c) || (u, w) == (c, a)
                });
                if holds && found < 2 {
                    at[found] = fi as u8;
                    found += 1;
                }
            }
            edge_faces.push(at);
        }
        self.edge_faces = edge_faces;
        self.set_columns();
    }

    /// For each edge (as in [`edges`](Self::edges)), the indices of the two faces
    /// meeting there, [`NO_FACE`] where there is none.
    #[inline]
    pub(crate) fn edge_faces(&self) -> &[[u8; 2]] {
        &self.edge_faces
    }

    /// `(min, max)` of the vertices' projections on `n` (`(inf, -inf)` when empty).
    #[inline]
    pub(crate) fn extent(&self, n: Vec3) -> (f32, f32) {
        let (x, y, z) = (Vec4::splat(n.x), Vec4::splat(n.y), Vec4::splat(n.z));
        let mut lo = Vec4::INFINITY;
        let mut hi = Vec4::NEG_INFINITY;
        for [bx, by, bz] in &self.columns {
            // The products and sums of `Vec3::dot`, in its order.
            let d = *bx * x + *by * y + *bz * z;
            lo = lo.min(d);
            hi = hi.max(d);
        }
        (lo.min_element(), hi.max_element())
    }

    /// The smallest projection of a vertex on `n` (`inf` when empty).
    #[inline]
    pub(crate) fn min_projection(&self, n: Vec3) -> f32 {
        let (x, y, z) = (Vec4::splat(n.x), Vec4::splat(n.y), Vec4::splat(n.z));
        let mut lo = Vec4::INFINITY;
        for [bx, by, bz] in &self.columns {
            lo = lo.min(*bx * x + *by * y + *bz * z);
        }
        lo.min_element()
    }

    /// The vertex columns and the bounding box diagonal, from the vertices.
    fn set_columns(&mut self) {
        self.columns = columns_of(&self.vertices);
        let b = self.aabb();
        self.diagonal = (b.max - b.min).max(Vec3::ZERO).length();
    }

    /// The length of the vertices' bounding box diagonal (0 without vertices).
    #[inline]
    pub(crate) fn diagonal(&self) -> f32 {
        self.diagonal
    }

    /// The vertex columns (see the field).
    #[inline]
    pub(crate) fn columns(&self) -> &[[Vec4; 3]] {
        &self.columns
    }

    /// The intersection of the half-spaces `normal · x <= offset` (normals need not be
    /// unit). The caller makes sure the set is bounded; an unbounded set gives only the
    /// vertices it has (possibly none). At most 128 half-spaces are used; zero normals
    /// are vacuous (offset >= 0) or make the set empty. Runs in `O(n^4)`: for k-DOPs and
    /// boxes the dedicated constructors are much faster.
    ///
    /// ```
    /// use impact_narrow::polytope::ConvexPolytope;
    /// use glam::Vec3;
    /// // The tetrahedron x, y, z >= 0, x + y + z <= 1.
    /// let t = ConvexPolytope::from_planes(&[
    ///     (-Vec3::X, 0.0), (-Vec3::Y, 0.0), (-Vec3::Z, 0.0), (Vec3::ONE, 1.0),
    /// ]);
    /// assert_eq!(t.vertices().len(), 4);
    /// assert!((t.volume() - 1.0 / 6.0).abs() < 1e-6);
    /// ```
    pub fn from_planes(planes: &[(Vec3, f32)]) -> ConvexPolytope {
        Builder::from_planes(planes).finish()
    }

    /// This polytope cut by the half-space `normal · x <= offset` (normal need not be unit;
    /// a zero normal keeps the polytope when `offset >= 0` and empties it otherwise).
    ///
    /// ```
    /// use impact_narrow::{polytope::ConvexPolytope, Aabb};
    /// use glam::Vec3;
    /// let cube = ConvexPolytope::from_aabb(&Aabb::new(Vec3::ZERO, Vec3::ONE).unwrap());
    /// let half = cube.clipped(Vec3::new(1.0, 1.0, 0.0), 1.0); // a triangular prism
    /// assert_eq!(half.vertices().len(), 6);
    /// assert!((half.volume() - 0.5).abs() < 1e-6);
    /// ```
    pub fn clipped(&self, normal: Vec3, offset: f32) -> ConvexPolytope {
        let n = normal.as_dvec3();
        let len = n.length();
        if len.is_nan() || len <= 0.0 || !len.is_finite() || !offset.is_finite() {
            return if offset >= 0.0 {
                self.clone()
            } else {
                ConvexPolytope::default()
            };
        }
        if self.is_empty() {
            return ConvexPolytope::default();
        }
        let mut b = Builder::from_polytope(self);
        let n = n / len;
        b.clip(Plane64 {
            n,
            d: offset as f64 / len - n.dot(b.origin),
        });
        b.finish()
    }

    /// The vertices, each once.
    #[inline]
    pub fn vertices(&self) -> &[Vec3] {
        &self.vertices
    }

    /// The faces (planes holding a polygon of non-zero area).
    pub fn faces(&self) -> impl Iterator<Item = Face<'_>> + '_ {
        self.faces.iter().map(move |f| {
            let (normal, offset) = self.planes[f.plane as usize];
            Face {
                normal,
                offset,
                vertices: &self.face_indices[f.start as usize..f.start as usize + f.len as usize],
            }
        })
    }

    /// Every plane that touches the polytope, as `(unit normal, offset)`: the faces'
    /// planes and those touching only along an edge or at a vertex. The polytope is
    /// exactly the intersection of their half-spaces.
    #[inline]
    pub fn planes(&self) -> &[(Vec3, f32)] {
        &self.planes
    }

    /// The edges, each once, as pairs of vertex indices.
    #[inline]
    pub fn edges(&self) -> &[[u8; 2]] {
        &self.edges
    }

    /// The distinct edge directions, unit length, each once up to sign (directions
    /// within about 1e-6 rad of each other count as one), in order of first appearance
    /// in [`edges`](Self::edges).
    ///
    /// ```
    /// use impact_narrow::{polytope::ConvexPolytope, Aabb};
    /// use glam::Vec3;
    /// let cube = ConvexPolytope::from_aabb(&Aabb::new(Vec3::ZERO, Vec3::ONE).unwrap());
    /// assert_eq!(cube.edges().len(), 12);
    /// assert_eq!(cube.edge_directions().len(), 3);
    /// ```
    #[inline]
    pub fn edge_directions(&self) -> &[Vec3] {
        &self.edge_dirs
    }

    /// Whether the polytope has no point at all.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    /// The distance under which construction merged vertices and counted a vertex as on
    /// a plane: a small multiple of f32 precision, relative to the polytope's size and
    /// coordinates.
    #[inline]
    pub fn tolerance(&self) -> f32 {
        self.tolerance
    }

    /// Exact volume from the faces (a fan of tetrahedra from one vertex, in f64); 0 for
    /// flat and empty polytopes.
    pub fn volume(&self) -> f32 {
        let Some(&apex) = self.vertices.first() else {
            return 0.0;
        };
        let apex = apex.as_dvec3();
        let at = |i: u8| self.vertices[i as usize].as_dvec3() - apex;
        let mut six_v = 0.0f64;
        for f in self.faces() {
            let ids = f.vertices;
            let a = at(ids[0]);
            for k in 1..ids.len() - 1 {
                six_v += a.dot(at(ids[k]).cross(at(ids[k + 1])));
            }
        }
        (six_v / 6.0).max(0.0) as f32
    }

    /// The vertex furthest along `dir` (the first one on ties); the origin when empty.
    pub fn support(&self, dir: Vec3) -> Vec3 {
        let mut best = Vec3::ZERO;
        let mut best_d = f32::NEG_INFINITY;
        for &v in &self.vertices {
            let d = v.dot(dir);
            if d > best_d {
                best_d = d;
                best = v;
            }
        }
        best
    }

    /// Closed containment, within [`tolerance`](Self::tolerance) of the planes.
    pub fn contains(&self, p: Vec3) -> bool {
        !self.is_empty()
            && self
                .planes
                .iter()
                .all(|&(n, d)| n.dot(p) - d <= self.tolerance)
    }

    /// The same polytope moved by `pose`.
    pub fn transformed(&self, pose: &Pose) -> ConvexPolytope {
        let mut out = self.clone();
        for v in out.vertices.iter_mut() {
            *v = pose.transform_point(*v);
        }
        for (n, d) in out.planes.iter_mut() {
            *n = pose.transform_vector(*n);
            *d += n.dot(pose.translation);
        }
        for e in out.edge_dirs.iter_mut() {
            *e = pose.transform_vector(*e);
        }
        out.set_columns();
        let magnitude = out.aabb().min.abs().max(out.aabb().max.abs()).max_element();
        out.tolerance = self
            .tolerance
            .max(build::build_tolerance(0.0, magnitude as f64) as f32);
        out
    }

    /// The tightest box around the vertices; a point box at the origin when empty.
    pub fn aabb(&self) -> Aabb {
        let Some(&first) = self.vertices.first() else {
            return Aabb {
                min: Vec3::ZERO,
                max: Vec3::ZERO,
            };
        };
        let (min, max) = self
            .vertices
            .iter()
            .fold((first, first), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        Aabb { min, max }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    /// Whether `a` is `b` rotated (the same cyclic sequence from another start).
    fn same_cycle(a: &[u8], b: &[u8]) -> bool {
        a.len() == b.len()
            && (0..b.len()).any(|s| (0..a.len()).all(|k| a[k] == b[(k + s) % b.len()]))
    }

    #[test]
    fn written_out_box_topology_matches_the_builder() {
        let mut seed = 7u32;
        let mut r = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0
        };
        for _ in 0..200 {
            let rot = Quat::from_xyzw(r(), r(), r(), r()).normalize();
            let half = Vec3::new(r(), r(), r()).abs() * 3.0 + Vec3::splat(1e-3);
            let obb = Obb::new(Vec3::new(r(), r(), r()) * 10.0, half, rot).unwrap();
            let fast = ConvexPolytope::from_obb(&obb);
            let axes = [obb.axes.x_axis, obb.axes.y_axis, obb.axes.z_axis]
                .map(|a| a.as_dvec3().normalize());
            let built = Builder::from_box(obb.center.as_dvec3(), axes, obb.half_extents.as_dvec3())
                .finish();
            assert_eq!(fast.vertices, built.vertices);
            assert_eq!(fast.planes, built.planes);
            assert_eq!(fast.edges, built.edges);
            assert_eq!(fast.edge_dirs, built.edge_dirs);
            assert_eq!(fast.edge_faces, built.edge_faces);
            assert_eq!(fast.columns, built.columns);
            assert_eq!(fast.tolerance, built.tolerance);
            assert_eq!(fast.faces.len(), built.faces.len());
            for (f, g) in fast.faces().zip(built.faces()) {
                assert_eq!((f.normal, f.offset), (g.normal, g.offset));
                assert!(
                    same_cycle(f.vertices, g.vertices),
                    "{:?} {:?}",
                    f.vertices,
                    g.vertices
                );
            }
        }
    }
}
