//! Internal edges: the machinery that keeps a body sliding over a tessellated surface
//! from catching on the edges between its triangles (ghost collisions).
//!
//! Each triangle edge knows its neighbour's normal ([`EdgeNormals`], built once per
//! mesh; a heightfield knows its neighbours from the grid). A contact on an edge is
//! judged in the plane perpendicular to the edge, by the angle φ of its normal from the
//! triangle's face normal towards the neighbour:
//!
//! * convex edge (the neighbour folds away by θ > 0): 0 ≤ φ ≤ θ is a real edge contact
//!   and is kept; φ < 0 points into the triangle, so the face contact replaces it; φ > θ
//!   belongs to the neighbour's face and is dropped (the neighbour reports it);
//! * flat or concave edge: every edge normal is a ghost, and the face contact replaces
//!   it;
//! * border edge (no neighbour): kept when φ ≥ 0.
//!
//! A vertex contact is kept only if one of the vertex's two edges of this triangle is
//! convex or a border and the normal is no further from the face normal than that
//! edge's neighbour normal; otherwise the face contact replaces it.
//!
//! "The face contact" is recomputed along the face normal with only the points over the
//! triangle ([`shape_triangle_face`]), never the old points with a new normal: that is
//! Bullet's failure (spurious deep contacts kept with corrected normals). Neighbours are
//! found by position, not vertex index, and an edge with no neighbour of the same
//! endpoints is matched to a collinear overlapping edge: a T-junction (a vertex in the
//! middle of another triangle's edge) is an internal edge, not a border, which is where
//! Jolt's active-edge detection fails.
//!
//! [`shape_triangle_face`]: impact_narrow::contact::triangle::shape_triangle_face

use crate::mesh::{triangle_normal, TriMesh};
use glam::Vec3;
use impact_narrow::contact::triangle::{Judged, TriangleContact, TriangleFeature, TriangleQuery};
use impact_narrow::contact::{Manifold, Shape};
use impact_narrow::Pose;

/// Sine of the fold angle below which an edge counts as flat (about 0.06°): a gently
/// curved surface keeps its real edge normals, a flat one has none.
pub const FLAT_SIN: f32 = 1e-3;

/// Per triangle, per edge `k` (corner `k` to `k + 1`), the unit normal of the
/// neighbour across it, or zero for a border edge.
#[derive(Clone, Debug, PartialEq)]
pub struct EdgeNormals {
    neighbours: Vec<[Vec3; 3]>,
}

/// The canonical bit pattern of a point (`-0.0` as `0.0`), for exact matching.
fn key(p: Vec3) -> [u32; 3] {
    [
        (p.x + 0.0).to_bits(),
        (p.y + 0.0).to_bits(),
        (p.z + 0.0).to_bits(),
    ]
}

impl EdgeNormals {
    /// Builds the adjacency of `mesh`, deterministically. Edges are matched by the
    /// positions of their endpoints (coincident vertices with different indices are
    /// one); a pair of triangles sharing an edge in the same direction (inconsistent
    /// winding) is matched too. An edge left without a partner is matched to the
    /// collinear edge overlapping it the most (T-junctions), lower triangle index on
    /// ties. Zero-area triangles take part in nothing.
    pub fn new(mesh: &TriMesh) -> EdgeNormals {
        let count = mesh.triangles().len();
        let normals: Vec<Vec3> = (0..count).map(|i| mesh.normal(i)).collect();
        let mut neighbours = vec![[Vec3::ZERO; 3]; count];
        // (undirected key, triangle, edge)
        let mut edges: Vec<([[u32; 3]; 2], u32, u8)> = Vec::with_capacity(3 * count);
        for (i, n) in normals.iter().enumerate() {
            if *n == Vec3::ZERO {
                continue;
            }
            let c = mesh.corners(i);
            for k in 0..3 {
                let (a, b) = (key(c[k]), key(c[(k + 1) % 3]));
                let pair = if a <= b { [a, b] } else { [b, a] };
                edges.push((pair, i as u32, k as u8));
            }
        }
        edges.sort_unstable();
        let mut matched = vec![false; edges.len()];
        let mut start = 0;
        while start < edges.len() {
            let mut end = start + 1;
            while end < edges.len() && edges[end].0 == edges[start].0 {
                end += 1;
            }
            if end - start >= 2 {
                // Each edge takes the next triangle of its group (the first one's
                // partner is the second): deterministic for non-manifold fans too.
                for e in start..end {
                    let other = if e + 1 < end { e + 1 } else { start };
                    let (_, t, k) = edges[e];
                    neighbours[t as usize][k as usize] = normals[edges[other].1 as usize];
                    matched[e] = true;
                }
            }
            start = end;
        }
        let open: Vec<(u32, u8)> = edges
            .iter()
            .zip(&matched)
            .filter(|(_, m)| !**m)
            .map(|(e, _)| (e.1, e.2))
            .collect();
        t_junctions(mesh, &normals, &open, &mut neighbours);
        EdgeNormals { neighbours }
    }

    /// The neighbour normals of triangle `i`'s three edges (zero on a border).
    #[inline]
    pub fn of(&self, i: usize) -> [Vec3; 3] {
        self.neighbours[i]
    }

    /// The number of border edges (no neighbour).
    pub fn border_edges(&self) -> usize {
        self.neighbours
            .iter()
            .flatten()
            .filter(|n| **n == Vec3::ZERO)
            .count()
    }
}

/// Matches the unpaired edges to collinear overlapping ones: a sweep over the edges
/// sorted by their lowest x.
fn t_junctions(mesh: &TriMesh, normals: &[Vec3], open: &[(u32, u8)], out: &mut [[Vec3; 3]]) {
    let tol = 1e-6 * mesh.scale();
    let ends = |&(t, k): &(u32, u8)| {
        let c = mesh.corners(t as usize);
        (c[k as usize], c[(k as usize + 1) % 3])
    };
    let mut order: Vec<usize> = (0..open.len()).collect();
    let lo = |i: usize| {
        let (a, b) = ends(&open[i]);
        a.x.min(b.x)
    };
    order.sort_by(|&i, &j| lo(i).total_cmp(&lo(j)).then(i.cmp(&j)));
    // best[i] = (overlap, triangle) of the best partner so far.
    let mut best: Vec<Option<(f32, u32)>> = vec![None; open.len()];
    for (oi, &i) in order.iter().enumerate() {
        let (a, b) = ends(&open[i]);
        let hi = a.x.max(b.x) + tol;
        for &j in &order[oi + 1..] {
            if lo(j) > hi {
                break;
            }
            let (c, d) = ends(&open[j]);
            let Some(overlap) = collinear_overlap(a, b, c, d, tol) else {
                continue;
            };
            for (x, y) in [(i, j), (j, i)] {
                let candidate = (overlap, open[y].0);
                let better =
                    best[x].is_none_or(|(o, t)| overlap > o || (overlap == o && candidate.1 < t));
                if better {
                    best[x] = Some(candidate);
                }
            }
        }
    }
    for (i, b) in best.iter().enumerate() {
        if let Some((_, t)) = b {
            let (tri, k) = open[i];
            out[tri as usize][k as usize] = normals[*t as usize];
        }
    }
}

/// The length over which segments `[a, b]` and `[c, d]` lie on one line, if they do
/// (within `tol`) and overlap by more than `tol`.
fn collinear_overlap(a: Vec3, b: Vec3, c: Vec3, d: Vec3, tol: f32) -> Option<f32> {
    let len = a.distance(b);
    if len.is_nan() || len <= tol {
        return None;
    }
    let u = (b - a) / len;
    let off = |p: Vec3| (p - a) - u * (p - a).dot(u);
    if off(c).length() > tol || off(d).length() > tol {
        return None;
    }
    let (s, t) = ((c - a).dot(u), (d - a).dot(u));
    let overlap = s.max(t).min(len) - s.min(t).max(0.0);
    (overlap > tol).then_some(overlap)
}

/// What to do with a contact normal on an edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Verdict {
    Keep,
    Face,
    Drop,
}

/// Rounding of normals computed from different corners: a hair of slack (radians) in
/// the convex-edge verdict.
const EDGE_SLACK: f32 = 1e-4;

/// The verdict for surface normal `v` (from the triangle to the shape) at the edge
/// `a → b` of a triangle with face normal `n` and neighbour normal `g` (zero: border).
fn edge_verdict(v: Vec3, n: Vec3, g: Vec3, a: Vec3, b: Vec3) -> Verdict {
    let t = (b - a).normalize_or_zero();
    let out = t.cross(n);
    // φ = atan2(y, x) in the plane across the edge.
    let (y, x) = (v.dot(out), v.dot(n));
    if g == Vec3::ZERO {
        // φ ≥ 0 is y's sign wherever y is not a zero or NaN.
        let keep = if y > 0.0 && !x.is_nan() {
            true
        } else if y < 0.0 && !x.is_nan() {
            false
        } else {
            y.atan2(x) >= 0.0
        };
        return if keep { Verdict::Keep } else { Verdict::Face };
    }
    let fold = n.cross(g).dot(t);
    if fold <= FLAT_SIN {
        return Verdict::Face;
    }
    let (gy, gx) = (g.dot(out), g.dot(n));
    convex_verdict_by_signs(y, x, gy, gx).unwrap_or_else(|| {
        let (phi, theta) = (y.atan2(x), gy.atan2(gx));
        if phi < -EDGE_SLACK {
            Verdict::Face
        } else if phi > theta + EDGE_SLACK {
            Verdict::Drop
        } else {
            Verdict::Keep
        }
    })
}

/// The convex-edge verdict of [`edge_verdict`] (φ = atan2(y, x) below −slack: face;
/// above θ = atan2(gy, gx) plus slack: drop; else keep) from products and signs alone,
/// where they settle it beyond any rounding of the angles: the angles are within an
/// ulp or two of exact, and these tests leave a factor of two of the slack either way.
/// `None` near a threshold, for a normal along the edge and for NaN: the caller then
/// takes the angles themselves, so the verdict is always the angles' one.
#[inline]
fn convex_verdict_by_signs(y: f32, x: f32, gy: f32, gx: f32) -> Option<Verdict> {
    // Both angles within (−π/2, π/2), so their difference has no wrap-around, and
    // lengths far from underflow.
    if !(x > 0.0 && gx > 0.0 && x * x + y * y >= 1e-20 && gx * gx + gy * gy >= 1e-20) {
        return None;
    }
    // tan φ = y / x against tan(−slack) ≈ −slack.
    if -y > 2.0 * EDGE_SLACK * x {
        return Some(Verdict::Face);
    }
    if -y >= 0.5 * EDGE_SLACK * x {
        return None;
    }
    // tan(φ − θ) = cross / dot of the two directions (both in the right half-plane,
    // the difference is within (−π, π) and its cosine is what `dot` says).
    let cross = gx * y - gy * x;
    let dot = gx * x + gy * y;
    if cross <= 0.0 {
        return Some(Verdict::Keep);
    }
    if dot <= 0.0 || cross > 2.0 * EDGE_SLACK * dot {
        return Some(Verdict::Drop);
    }
    if cross < 0.5 * EDGE_SLACK * dot {
        return Some(Verdict::Keep);
    }
    None
}

/// The contact after internal-edge handling: kept, replaced by the face contact, or
/// dropped. `tri` and `neighbours` are in the frame `pose` places the shape in, as is
/// `centre`, the middle of the shape's box, which says which side of the triangle the
/// shape is on; the face normal is the front normal `(b − a) × (c − a)` (for a shape
/// on the back side, both it and the neighbours' normals are reversed).
pub fn corrected(
    shape: &Shape,
    pose: &Pose,
    centre: Vec3,
    tri: &[Vec3; 3],
    neighbours: &[Vec3; 3],
    contact: TriangleContact,
    margin: f32,
) -> Option<Manifold> {
    corrected_with(
        &TriangleQuery::new(shape, pose),
        centre,
        tri,
        neighbours,
        contact,
        margin,
    )
}

/// [`corrected`] for a shape already placed for many triangles (a mesh or heightfield
/// query builds its [`TriangleQuery`] once).
pub fn corrected_with(
    query: &TriangleQuery,
    centre: Vec3,
    tri: &[Vec3; 3],
    neighbours: &[Vec3; 3],
    contact: TriangleContact,
    margin: f32,
) -> Option<Manifold> {
    let judgement = judge(
        centre,
        tri,
        triangle_normal(tri[0], tri[1], tri[2]),
        |k| neighbours[k],
        contact.manifold.normal,
        contact.feature,
    );
    apply(query, tri, judgement, contact.manifold, margin)
}

/// The verdict on a contact and the side of the triangle the shape is on: what
/// [`corrected`] decides from the contact's normal and feature alone, before the
/// contact's points are needed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Judgement {
    verdict: Verdict,
    side: f32,
    feature: TriangleFeature,
    front: Vec3,
}

impl Judgement {
    /// The judgement as the triangle query takes it.
    #[inline]
    pub(crate) fn judged(&self) -> Judged {
        match self.verdict {
            Verdict::Keep => Judged::Keep,
            Verdict::Face => Judged::Face {
                front: self.front,
                back: self.side < 0.0,
            },
            Verdict::Drop => Judged::Drop,
        }
    }
}

/// The judgement of [`corrected`] on a contact with `normal` (from the shape to the
/// triangle) on `feature`; `front` is the triangle's front normal
/// ([`triangle_normal`]) and `neighbour(k)` the neighbour normal across edge `k`,
/// asked only for the edges the feature touches (a heightfield makes it on demand).
pub(crate) fn judge(
    centre: Vec3,
    tri: &[Vec3; 3],
    front: Vec3,
    neighbour: impl Fn(usize) -> Vec3,
    normal: Vec3,
    feature: TriangleFeature,
) -> Judgement {
    if front == Vec3::ZERO {
        return Judgement {
            verdict: Verdict::Drop,
            side: 1.0,
            feature,
            front,
        };
    }
    let v = -normal;
    // The side is where the shape is, not where the normal points: a ghost normal
    // below the horizon must not turn a floor contact into a back-face one.
    let side = if (centre - tri[0]).dot(front) >= 0.0 {
        1.0
    } else {
        -1.0
    };
    let n = front * side;
    let g = |k: usize| neighbour(k) * side;
    let edge = |k: usize| {
        let (a, b) = (tri[k], tri[(k + 1) % 3]);
        // On the back side the edge runs the other way round the reversed normal.
        if side > 0.0 {
            edge_verdict(v, n, g(k), a, b)
        } else {
            edge_verdict(v, n, g(k), b, a)
        }
    };
    let verdict = match feature {
        TriangleFeature::Face => Verdict::Keep,
        TriangleFeature::Edge(k) => edge(k as usize),
        TriangleFeature::Vertex(k) => {
            let k = k as usize;
            let incident = [k, (k + 2) % 3];
            let cos = v.dot(n);
            let open = incident.iter().any(|&e| {
                let ge = g(e);
                let convex = ge == Vec3::ZERO || n.cross(ge).dot(edge_dir(tri, e, side)) > FLAT_SIN;
                convex && (ge == Vec3::ZERO || cos >= ge.dot(n) - 1e-4)
            });
            if cos >= 1.0 - 1e-6 || open {
                Verdict::Keep
            } else {
                Verdict::Face
            }
        }
    };
    Judgement {
        verdict,
        side,
        feature,
        front,
    }
}

/// The contact after its judgement: `manifold` kept, the face contact made in its
/// place, or nothing.
#[inline]
fn apply(
    query: &TriangleQuery,
    tri: &[Vec3; 3],
    judgement: Judgement,
    manifold: Manifold,
    margin: f32,
) -> Option<Manifold> {
    match judgement.verdict {
        Verdict::Keep => Some(manifold),
        // Corners as seen from the contact's side, so that edges keep their numbering.
        Verdict::Face => query.face_for(tri, margin, judgement.feature, judgement.side < 0.0),
        Verdict::Drop => None,
    }
}

/// Unit direction of edge `k` as it runs around the normal of the contact's side.
fn edge_dir(tri: &[Vec3; 3], k: usize, side: f32) -> Vec3 {
    ((tri[(k + 1) % 3] - tri[k]) * side).normalize_or_zero()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Degenerate;

    #[test]
    fn shared_edges_know_the_neighbour_normal() {
        let v = vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        let mesh = TriMesh::new(v, vec![[0, 1, 2], [0, 2, 3]], Degenerate::Keep).unwrap();
        let e = EdgeNormals::new(&mesh);
        assert_eq!(e.of(0)[1], Vec3::ZERO);
        assert_eq!(e.of(0)[2], Vec3::Z);
        assert_eq!(e.of(1)[0], Vec3::Z);
        assert_eq!(e.border_edges(), 4);
    }

    /// Jolt's active edges are found by shared vertex indices, so a T-junction's long
    /// edge stays a border (an active edge); here it is matched to the short edges'
    /// triangles.
    #[test]
    fn t_junction_long_edge_is_internal_jolt_active_edges() {
        // A big triangle whose edge x = 1 is met by two small ones meeting at (1, 0.5).
        let v = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(1.0, 0.5, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.0, 1.0, 0.0),
        ];
        let tris = vec![[0, 1, 2], [1, 4, 3], [3, 4, 5], [3, 5, 2]];
        let mesh = TriMesh::new(v, tris, Degenerate::Keep).unwrap();
        let e = EdgeNormals::new(&mesh);
        // Edge 1 of the big triangle runs (1,0) → (1,1); edge 2 of each small one lies
        // along it.
        assert_eq!(e.of(0)[1], Vec3::Z);
        assert_eq!(e.of(1)[2], Vec3::Z);
        assert_eq!(e.of(3)[2], Vec3::Z);
        // The outer border stays a border.
        assert_eq!(e.of(3)[1], Vec3::ZERO);
        assert_eq!(e.border_edges(), 5);
    }

    #[test]
    fn edge_verdicts_follow_the_voronoi_region() {
        let (n, a, b) = (Vec3::Z, Vec3::ZERO, Vec3::Y);
        // Edge along +y with the face on -x: outside is +x. A ridge folding down 30°.
        let g = Vec3::new(0.5, 0.0, 0.75f32.sqrt());
        let tilt = |deg: f32| Vec3::new(deg.to_radians().sin(), 0.0, deg.to_radians().cos());
        assert_eq!(edge_verdict(tilt(10.0), n, g, a, b), Verdict::Keep);
        assert_eq!(edge_verdict(tilt(-10.0), n, g, a, b), Verdict::Face);
        assert_eq!(edge_verdict(tilt(60.0), n, g, a, b), Verdict::Drop);
        assert_eq!(edge_verdict(tilt(10.0), n, Vec3::Z, a, b), Verdict::Face);
        assert_eq!(edge_verdict(tilt(80.0), n, Vec3::ZERO, a, b), Verdict::Keep);
        // A valley (the neighbour folds up) never has edge normals.
        let valley = Vec3::new(-0.5, 0.0, 0.75f32.sqrt());
        assert_eq!(edge_verdict(tilt(10.0), n, valley, a, b), Verdict::Face);
    }
}
