//! The watertight ray–triangle test (Woop, Benthin and Wald 2013, "Watertight
//! Ray/Triangle Intersection", JCGT 2(1)).
//!
//! The ray is sheared so that it runs along +z through the origin; each vertex is then
//! transformed *on its own*, so two triangles sharing an edge see bit-identical projected
//! corners, and the three 2D edge functions of a shared edge are exact negations of each
//! other (a zero in f32 is recomputed in f64, where the products of f32 values are exact
//! and the sign of the difference is right). A ray can therefore never slip between two
//! triangles. To make it also never hit *both*, an edge function that is exactly zero
//! counts as inside for one side of the edge only (the rasteriser's top-left rule, applied
//! to the projected edge): a ray through a shared edge of a closed mesh hits exactly one of
//! its two triangles, and a ray through a shared vertex exactly one triangle of its fan.
//! A ray that only touches the surface (a silhouette edge) hits both or neither, which
//! keeps crossing parity right.
//!
//! Triangles seen edge-on (zero projected area: the ray lies in their plane, or the
//! triangle has no area) are never hit. A zero `dir` hits nothing.

use glam::{Vec3, Vec3A};
use impact_narrow::Ray;

/// A ray prepared for the watertight test and for slab tests against boxes.
#[derive(Clone, Copy, Debug)]
pub struct PreparedRay {
    /// The ray.
    pub ray: Ray,
    /// Component indices: `kz` of the largest |dir| component, `kx`, `ky` the others
    /// (swapped when `dir[kz] < 0`, keeping the winding).
    pub(crate) k: [usize; 3],
    /// The shear `(dir[kx] / dir[kz], dir[ky] / dir[kz], 1 / dir[kz])`.
    pub(crate) shear: Vec3,
    /// `1 / dir` per component, a zero component replaced by a huge finite value of its
    /// sign so that slab products never give NaN.
    pub inv_dir: Vec3,
    /// Whether the ray can hit anything (finite, non-zero direction).
    pub valid: bool,
}

impl PreparedRay {
    /// Prepares `ray`.
    #[inline]
    pub fn new(ray: &Ray) -> PreparedRay {
        let d = ray.dir;
        let a = d.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let [kx, ky] = match (kz, d[kz] < 0.0) {
            (0, false) => [1, 2],
            (0, true) => [2, 1],
            (1, false) => [2, 0],
            (1, true) => [0, 2],
            (_, false) => [0, 1],
            (_, true) => [1, 0],
        };
        // Four lanes at once: one division for `1 / dir`, one for the shear.
        let (o, da) = (Vec3A::from(ray.origin), Vec3A::from(d));
        let valid = (o.is_finite_mask() & da.is_finite_mask()).all() && d[kz] != 0.0;
        let shear = if valid {
            Vec3::from(Vec3A::new(d[kx], d[ky], 1.0) / Vec3A::splat(d[kz]))
        } else {
            Vec3::ZERO
        };
        let r = Vec3A::ONE / da;
        let inv = Vec3A::select(r.is_finite_mask(), r, Vec3A::splat(f32::MAX).copysign(da));
        PreparedRay {
            ray: *ray,
            k: [kx, ky, kz],
            shear,
            inv_dir: inv.into(),
            valid,
        }
    }
}

/// A ray–triangle hit: `t` in units of `dir`, barycentrics of the corners `(a, b, c)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    /// Ray parameter, `0 <= t <= max_t`.
    pub t: f32,
    /// Weights of the corners: the hit point is `u·a + v·b + w·c`, `u + v + w = 1`.
    pub barycentric: Vec3,
}

/// What the test saw, for queries that must know about edge-on triangles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Crossing {
    /// A hit.
    Hit(TriangleHit),
    /// No hit.
    Miss,
    /// The triangle is seen edge-on (zero projected area) and the ray's line passes
    /// within its projected extent ahead of the origin: a ray through such a triangle
    /// grazes the surface and crossing parity cannot be trusted.
    EdgeOn,
}

/// The 2D edge function of the sheared corners, recomputed in f64 when it is zero in f32.
#[inline(always)]
fn edge(px: f32, py: f32, qx: f32, qy: f32) -> f32 {
    let e = px * qy - py * qx;
    if e != 0.0 {
        return e;
    }
    // Below f32's range the value is kept as the smallest subnormal of its sign: only
    // its sign matters then.
    let e = px as f64 * qy as f64 - py as f64 * qx as f64;
    if e > 0.0 {
        (e as f32).max(f32::from_bits(1))
    } else if e < 0.0 {
        (e as f32).min(-f32::from_bits(1))
    } else {
        0.0
    }
}

/// Whether an exactly-zero edge function counts as inside: the top-left rule on the
/// projected edge `(ex, ey)`, oriented so that the triangle's inside has positive edge
/// functions. It owns a half-open half-plane of edge directions, so of the two triangles
/// on a shared edge (which see it in opposite directions) exactly one owns it, and going
/// around a vertex's fan the owned/not-owned sequence of its edges switches exactly once,
/// giving the vertex to exactly one triangle.
#[inline(always)]
fn owns(ex: f32, ey: f32) -> bool {
    ey < 0.0 || (ey == 0.0 && ex > 0.0)
}

/// A vector as four lanes, for indexing by a component number without a bounds check.
#[inline(always)]
fn lanes(v: Vec3) -> [f32; 4] {
    [v.x, v.y, v.z, 0.0]
}

/// The watertight test of `ray` against the triangle `(a, b, c)`, hits within
/// `[0, max_t]`.
#[inline(always)]
pub fn intersect(ray: &PreparedRay, a: Vec3, b: Vec3, c: Vec3, max_t: f32) -> Option<TriangleHit> {
    match cross(ray, a, b, c, max_t) {
        Crossing::Hit(h) => Some(h),
        _ => None,
    }
}

/// [`intersect`], also telling an edge-on triangle from a plain miss.
#[inline(always)]
pub fn cross(ray: &PreparedRay, a: Vec3, b: Vec3, c: Vec3, max_t: f32) -> Crossing {
    if !ray.valid {
        return Crossing::Miss;
    }
    let [kx, ky, kz] = ray.k;
    let s = ray.shear;
    let o = ray.ray.origin;
    let (a, b, c) = (lanes(a - o), lanes(b - o), lanes(c - o));
    // `k & 3` proves the index in range, so the hot loop carries no bounds checks.
    let (kx, ky, kz) = (kx & 3, ky & 3, kz & 3);
    let (ax, ay) = (a[kx] - s.x * a[kz], a[ky] - s.y * a[kz]);
    let (bx, by) = (b[kx] - s.x * b[kz], b[ky] - s.y * b[kz]);
    let (cx, cy) = (c[kx] - s.x * c[kz], c[ky] - s.y * c[kz]);
    let u = edge(cx, cy, bx, by);
    let v = edge(ax, ay, cx, cy);
    let w = edge(bx, by, ax, ay);
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return Crossing::Miss;
    }
    let det = u + v + w;
    if det == 0.0 {
        // Edge-on: does the origin lie within the projected extent, with part of the
        // triangle ahead?
        let lo = (ax.min(bx).min(cx), ay.min(by).min(cy));
        let hi = (ax.max(bx).max(cx), ay.max(by).max(cy));
        let ahead = a[kz].max(b[kz]).max(c[kz]) * s.z >= 0.0;
        return if lo.0 <= 0.0 && 0.0 <= hi.0 && lo.1 <= 0.0 && 0.0 <= hi.1 && ahead {
            Crossing::EdgeOn
        } else {
            Crossing::Miss
        };
    }
    let flip = if det < 0.0 { -1.0 } else { 1.0 };
    // Zero edge functions: the ray passes through an edge or a vertex.
    if u == 0.0 && !owns(flip * (cx - bx), flip * (cy - by)) {
        return Crossing::Miss;
    }
    if v == 0.0 && !owns(flip * (ax - cx), flip * (ay - cy)) {
        return Crossing::Miss;
    }
    if w == 0.0 && !owns(flip * (bx - ax), flip * (by - ay)) {
        return Crossing::Miss;
    }
    let (az, bz, cz) = (s.z * a[kz], s.z * b[kz], s.z * c[kz]);
    let t_scaled = u * az + v * bz + w * cz;
    let (t_scaled, det_abs) = (t_scaled * flip, det * flip);
    if t_scaled < 0.0 || t_scaled > max_t * det_abs {
        return Crossing::Miss;
    }
    let inv = 1.0 / det;
    let t = t_scaled / det_abs;
    if !(t >= 0.0 && t <= max_t) {
        return Crossing::Miss;
    }
    Crossing::Hit(TriangleHit {
        t,
        barycentric: Vec3::new(u * inv, v * inv, w * inv),
    })
}
