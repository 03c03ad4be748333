//! An f64 reference distance for the pairs whose cores are points or segments (sphere,
//! capsule) against spheres, boxes and capsules: the third check where parry3d and we
//! disagree. Deliberately a different method from the engine's: the distance from a point
//! of the core segment to the other volume is convex along the segment, so a ternary search
//! finds its minimum to f64 precision.

use impact_narrow::Volume;

type V = [f64; 3];

fn v(x: glam::Vec3) -> V {
    [x.x as f64, x.y as f64, x.z as f64]
}
fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn lerp(a: V, b: V, s: f64) -> V {
    [
        a[0] + (b[0] - a[0]) * s,
        a[1] + (b[1] - a[1]) * s,
        a[2] + (b[2] - a[2]) * s,
    ]
}
fn len(a: V) -> f64 {
    dot(a, a).sqrt()
}

/// Distance from a point to the volume (0 inside), for sphere, AABB, OBB and capsule.
fn point_distance(p: V, vol: &Volume) -> Option<f64> {
    Some(match vol {
        Volume::Sphere(s) => (len(sub(p, v(s.center))) - s.radius as f64).max(0.0),
        Volume::Aabb(b) => box_excess(sub(p, v(b.center())), v(b.half_extents())),
        Volume::Obb(b) => {
            let d = sub(p, v(b.center));
            let local = [
                dot(d, v(b.axes.x_axis)),
                dot(d, v(b.axes.y_axis)),
                dot(d, v(b.axes.z_axis)),
            ];
            box_excess(local, v(b.half_extents))
        }
        Volume::Capsule(c) => {
            let (a, b) = (v(c.a), v(c.b));
            let ab = sub(b, a);
            let l2 = dot(ab, ab);
            let t = if l2 > 0.0 {
                (dot(sub(p, a), ab) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (len(sub(p, lerp(a, b, t))) - c.radius as f64).max(0.0)
        }
        _ => return None,
    })
}

fn box_excess(local: V, h: V) -> f64 {
    let e = [
        (local[0].abs() - h[0]).max(0.0),
        (local[1].abs() - h[1]).max(0.0),
        (local[2].abs() - h[2]).max(0.0),
    ];
    len(e)
}

/// The f64 distance between two volumes (0 when they overlap), when one of them is a
/// sphere or capsule and the other is not a k-DOP; `None` otherwise.
pub fn distance(a: &Volume, b: &Volume) -> Option<f64> {
    let (core, radius, other) = match (a, b) {
        (Volume::Sphere(s), o) | (o, Volume::Sphere(s)) => {
            ((v(s.center), v(s.center)), s.radius, o)
        }
        (Volume::Capsule(c), o) | (o, Volume::Capsule(c)) => ((v(c.a), v(c.b)), c.radius, o),
        _ => return None,
    };
    let f = |s: f64| point_distance(lerp(core.0, core.1, s), other);
    f(0.0)?;
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let m1 = lo + (hi - lo) / 3.0;
        let m2 = hi - (hi - lo) / 3.0;
        if f(m1)? <= f(m2)? {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    let best = f(0.5 * (lo + hi))?.min(f(0.0)?).min(f(1.0)?);
    Some((best - radius as f64).max(0.0))
}
