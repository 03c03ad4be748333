//! Random bounding volumes of every kind, and the edits the oracle tests make to them
//! (moving, growing, shrinking).

use crate::Rng;
use glam::Vec3;
use impact_narrow::{Aabb, Capsule, Kdop, Obb, Sphere, Volume};

/// The five volume kinds of the pair tables; k-DOPs cycle through K per case.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// [`Sphere`].
    Sphere,
    /// [`Aabb`].
    Aabb,
    /// [`Obb`].
    Obb,
    /// [`Capsule`].
    Capsule,
    /// [`Kdop`] with K = 6, 14, 18 or 26.
    Kdop,
}

impl Kind {
    /// Every kind, in table order.
    pub const ALL: [Kind; 5] = [
        Kind::Sphere,
        Kind::Aabb,
        Kind::Obb,
        Kind::Capsule,
        Kind::Kdop,
    ];
    /// The kind's name in tables and messages.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Sphere => "sphere",
            Kind::Aabb => "aabb",
            Kind::Obb => "obb",
            Kind::Capsule => "capsule",
            Kind::Kdop => "kdop",
        }
    }
}

/// The 15 unordered pairs, in table order.
pub fn all_pairs() -> Vec<(Kind, Kind)> {
    let mut v = Vec::new();
    for (i, a) in Kind::ALL.iter().enumerate() {
        for b in &Kind::ALL[i..] {
            v.push((*a, *b));
        }
    }
    v
}

/// A random volume of the kind, centred near the origin, of overall size ~`size`.
/// `variant` picks the k-DOP's K (6, 14, 18, 26 in turn).
pub fn random_volume(kind: Kind, rng: &mut Rng, size: f32, variant: usize) -> Volume {
    // Aspect ratios up to 10:1 so thin and long shapes are covered.
    let half = |rng: &mut Rng| size * rng.log_uniform(0.1, 1.0);
    match kind {
        Kind::Sphere => {
            Volume::Sphere(Sphere::new(Vec3::ZERO, size * 0.5 + 0.5 * half(rng)).unwrap())
        }
        Kind::Aabb => {
            let h = Vec3::new(half(rng), half(rng), half(rng));
            Volume::Aabb(Aabb::from_center_half_extents(Vec3::ZERO, h).unwrap())
        }
        Kind::Obb => {
            let h = Vec3::new(half(rng), half(rng), half(rng));
            let q = rng.rotation();
            Volume::Obb(Obb::new(Vec3::ZERO, h, q).unwrap())
        }
        Kind::Capsule => {
            let r = half(rng) * 0.5;
            let l = half(rng);
            let d = rng.direction() * l;
            Volume::Capsule(Capsule::new(-d, d, r).unwrap())
        }
        Kind::Kdop => {
            // The k-DOP of a random rotated box of points: non-degenerate, with every kind
            // of slab active.
            let h = Vec3::new(half(rng), half(rng), half(rng));
            let q = rng.rotation();
            let pts: Vec<Vec3> = (0..12).map(|_| q * (rng.vec_in(1.0) * h)).collect();
            match variant % 4 {
                0 => Volume::Kdop6(Kdop::<6>::from_points(pts).unwrap()),
                1 => Volume::Kdop14(Kdop::<14>::from_points(pts).unwrap()),
                2 => Volume::Kdop18(Kdop::<18>::from_points(pts).unwrap()),
                _ => Volume::Kdop26(Kdop::<26>::from_points(pts).unwrap()),
            }
        }
    }
}

fn shift_kdop<const K: usize>(k: &Kdop<K>, d: Vec3) -> Kdop<K> {
    let mut out = *k;
    for i in 0..Kdop::<K>::AXIS_COUNT {
        let s = Kdop::<K>::axis(i).dot(d);
        out.slabs[2 * i] += s;
        out.slabs[2 * i + 1] += s;
    }
    out
}

/// The volume moved by `d`.
pub fn translated(v: &Volume, d: Vec3) -> Volume {
    match v {
        Volume::Sphere(s) => Volume::Sphere(Sphere {
            center: s.center + d,
            ..*s
        }),
        Volume::Aabb(b) => Volume::Aabb(Aabb {
            min: b.min + d,
            max: b.max + d,
        }),
        Volume::Obb(b) => Volume::Obb(Obb {
            center: b.center + d,
            ..*b
        }),
        Volume::Capsule(c) => Volume::Capsule(Capsule {
            a: c.a + d,
            b: c.b + d,
            radius: c.radius,
        }),
        Volume::Kdop6(k) => Volume::Kdop6(shift_kdop(k, d)),
        Volume::Kdop14(k) => Volume::Kdop14(shift_kdop(k, d)),
        Volume::Kdop18(k) => Volume::Kdop18(shift_kdop(k, d)),
        Volume::Kdop26(k) => Volume::Kdop26(shift_kdop(k, d)),
    }
}

/// Half the diagonal of the volume's bounding box: the length that tolerances scale by.
pub fn size(v: &Volume) -> f32 {
    v.aabb().half_extents().length()
}

/// The vertices of a k-DOP's polytope by brute force over plane triples in f64 —
/// deliberately independent of the engine's own polytope code, since it feeds the oracle.
pub fn kdop_vertices<const K: usize>(k: &Kdop<K>) -> Vec<Vec3> {
    let n = Kdop::<K>::AXIS_COUNT;
    let mut planes: Vec<([f64; 3], f64)> = Vec::new();
    for i in 0..n {
        let a = Kdop::<K>::axis(i);
        let a = [a.x as f64, a.y as f64, a.z as f64];
        planes.push((a, k.max(i) as f64));
        planes.push(([-a[0], -a[1], -a[2]], -(k.min(i) as f64)));
    }
    let scale = planes.iter().map(|p| p.1.abs()).fold(1e-30, f64::max);
    let det3 = |a: [f64; 3], b: [f64; 3], c: [f64; 3]| {
        a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
            + a[2] * (b[0] * c[1] - b[1] * c[0])
    };
    let mut out: Vec<[f64; 3]> = Vec::new();
    for i in 0..planes.len() {
        for j in i + 1..planes.len() {
            for l in j + 1..planes.len() {
                let (a, b, c) = (planes[i].0, planes[j].0, planes[l].0);
                let det = det3(a, b, c);
                if det.abs() < 1e-9 {
                    continue;
                }
                let d = [planes[i].1, planes[j].1, planes[l].1];
                let x = [
                    det3([d[0], a[1], a[2]], [d[1], b[1], b[2]], [d[2], c[1], c[2]]) / det,
                    det3([a[0], d[0], a[2]], [b[0], d[1], b[2]], [c[0], d[2], c[2]]) / det,
                    det3([a[0], a[1], d[0]], [b[0], b[1], d[1]], [c[0], c[1], d[2]]) / det,
                ];
                let inside = planes.iter().all(|(nrm, off)| {
                    nrm[0] * x[0] + nrm[1] * x[1] + nrm[2] * x[2] <= off + 1e-9 * scale
                });
                let dup = out
                    .iter()
                    .any(|y| (0..3).all(|c| (y[c] - x[c]).abs() <= 1e-9 * scale));
                if inside && !dup {
                    out.push(x);
                }
            }
        }
    }
    out.iter()
        .map(|x| Vec3::new(x[0] as f32, x[1] as f32, x[2] as f32))
        .collect()
}

fn inflate_kdop<const K: usize>(k: &Kdop<K>, delta: f32) -> Kdop<K> {
    let mut out = *k;
    for i in 0..Kdop::<K>::AXIS_COUNT {
        // Slabs are in units of the unnormalised axis: a distance δ is δ·|axis|.
        let d = delta * Kdop::<K>::axis(i).length();
        out.slabs[2 * i] -= d;
        out.slabs[2 * i + 1] += d;
        if out.slabs[2 * i] > out.slabs[2 * i + 1] {
            let m = 0.5 * (out.slabs[2 * i] + out.slabs[2 * i + 1]);
            out.slabs[2 * i] = m;
            out.slabs[2 * i + 1] = m;
        }
    }
    out
}

/// The volume grown (`delta > 0`) or shrunk (`delta < 0`) by about `|delta|` on every side;
/// sizes are clamped at zero. Used to tell robust verdicts from ones decided by rounding.
pub fn inflated(v: &Volume, delta: f32) -> Volume {
    let grow = |h: Vec3| (h + Vec3::splat(delta)).max(Vec3::ZERO);
    match v {
        Volume::Sphere(s) => Volume::Sphere(Sphere {
            center: s.center,
            radius: (s.radius + delta).max(0.0),
        }),
        Volume::Aabb(b) => {
            let h = grow(b.half_extents());
            Volume::Aabb(Aabb {
                min: b.center() - h,
                max: b.center() + h,
            })
        }
        Volume::Obb(b) => Volume::Obb(Obb {
            half_extents: grow(b.half_extents),
            ..*b
        }),
        Volume::Capsule(c) => Volume::Capsule(Capsule {
            radius: (c.radius + delta).max(0.0),
            ..*c
        }),
        Volume::Kdop6(k) => Volume::Kdop6(inflate_kdop(k, delta)),
        Volume::Kdop14(k) => Volume::Kdop14(inflate_kdop(k, delta)),
        Volume::Kdop18(k) => Volume::Kdop18(inflate_kdop(k, delta)),
        Volume::Kdop26(k) => Volume::Kdop26(inflate_kdop(k, delta)),
    }
}
