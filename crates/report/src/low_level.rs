//! Section "Low-level optimisation": two classic small kernels, measured.
//!
//! 1. `n` points on a circle: `sin`/`cos` per point against the rotation recurrence
//!    `p ← R·p` (two trig calls in all), its drift in f32 and f64 after a full turn, and
//!    the cheap fixes: renormalising every [`RENORM_EVERY`] steps, or the second-order
//!    recurrence `p_{k+1} = 2 cos θ · p_k − p_{k−1}`.
//! 2. Ray–sphere: the algebraic form (solve `a t² + b t + c = 0`) against the geometric
//!    form (`h² = |c − o|² − ((c − o)·d)²`, out early when `h² > r²`), each with unit and
//!    arbitrary directions: ns per ray on hit-heavy and miss-heavy batches, flop counts,
//!    and the f32 error near grazing and for far spheres against the f64 geometric form.

use crate::table::{sig, Table};
use crate::timing::ns_per_call;
use crate::ReportConfig;
use glam::Vec3;
use impact_testkit::Rng;
use std::f64::consts::TAU;
use std::hint::black_box;

/// Steps between two renormalisations of the fixed recurrence.
pub const RENORM_EVERY: usize = 64;

/// One circle size: ns per point of each way, and the f32/f64 errors after a full turn.
#[derive(Clone, Debug, PartialEq)]
pub struct CircleRow {
    /// Points on the circle.
    pub n: usize,
    /// ns per point: `sin`/`cos` per point, recurrence, renormalised, second order (f32).
    pub ns: [f64; 4],
    /// Radius error `| |p_n| − 1 |` after `n` steps: f32 recurrence, f32 renormalised,
    /// f32 second order, f64 recurrence.
    pub radius_error: [f64; 4],
    /// Angle error (radians) after `n` steps, same order.
    pub angle_error: [f64; 4],
}

/// The four ray–sphere forms.
const FORMS: [&str; 4] = [
    "algebraic, any d",
    "algebraic, unit d",
    "geometric, unit d",
    "geometric, any d",
];

/// Flops (add, mul, div, sqrt) on the miss and the hit path of each form, counted in
/// the code below; the geometric forms' early out (sphere behind the origin) costs
/// 14 and 19.
const FLOPS: [(u32, u32); 4] = [(25, 29), (17, 19), (16, 19), (22, 27)];

/// Grazing rays at one δ: δ, the largest relative error of each form, and its hit/miss
/// answers that differ from the reference.
pub type Grazing = (f64, [f64; 4], [u32; 4]);

/// Everything the section measured.
#[derive(Clone, Debug, PartialEq)]
pub struct LowLevel {
    /// One row per circle size.
    pub circle: Vec<CircleRow>,
    /// ns per ray of each form: hit-heavy (90 % hits), miss-heavy (10 %).
    pub sphere_ns: [[f64; 2]; 4],
    /// Grazing rays: impact parameter `r (1 − δ)`; per δ, the largest relative error of
    /// `t` of each form and the hit/miss answers that differ from the reference.
    pub grazing: Vec<Grazing>,
    /// Far spheres: distance `D` radii; per `D`, the largest relative error of each form.
    pub far: Vec<(f64, [f64; 4])>,
}

fn trig(n: usize, out: &mut [(f32, f32)]) {
    let step = (TAU / n as f64) as f32;
    for (k, p) in out.iter_mut().enumerate().take(n) {
        let (s, c) = (k as f32 * step).sin_cos();
        *p = (c, s);
    }
}

fn recurrence(n: usize, out: &mut [(f32, f32)], renorm: bool) -> (f32, f32) {
    let (s, c) = ((TAU / n as f64) as f32).sin_cos();
    let (mut x, mut y) = (1.0f32, 0.0f32);
    for (k, p) in out.iter_mut().enumerate().take(n) {
        *p = (x, y);
        (x, y) = (c * x - s * y, s * x + c * y);
        if renorm && k % RENORM_EVERY == RENORM_EVERY - 1 {
            let inv = 1.0 / (x * x + y * y).sqrt();
            (x, y) = (x * inv, y * inv);
        }
    }
    (x, y)
}

fn second_order(n: usize, out: &mut [(f32, f32)]) -> (f32, f32) {
    let (s, c) = ((TAU / n as f64) as f32).sin_cos();
    let k2 = 2.0 * c;
    let (mut p0, mut p1) = ((1.0f32, 0.0f32), (c, s));
    for p in out.iter_mut().take(n) {
        *p = p0;
        let next = (k2 * p1.0 - p0.0, k2 * p1.1 - p0.1);
        (p0, p1) = (p1, next);
    }
    p0
}

fn recurrence_f64(n: usize) -> (f64, f64) {
    let (s, c) = (TAU / n as f64).sin_cos();
    let (mut x, mut y) = (1.0f64, 0.0f64);
    for _ in 0..n {
        (x, y) = (c * x - s * y, s * x + c * y);
    }
    (x, y)
}

/// Radius and angle error of the point reached after a full turn (it should be (1, 0)).
fn turn_error((x, y): (f64, f64)) -> (f64, f64) {
    ((x.hypot(y) - 1.0).abs(), y.atan2(x).abs())
}

fn circle(config: &ReportConfig) -> Vec<CircleRow> {
    let sizes: &[usize] = if config.quick {
        &[10, 100, 1_000, 10_000]
    } else {
        &[10, 100, 1_000, 10_000, 100_000, 1_000_000]
    };
    let mut out = vec![(0f32, 0f32); *sizes.last().unwrap_or(&1)];
    sizes
        .iter()
        .map(|&n| {
            let per = |ns: f64| ns / n as f64;
            let b = config.timing_budget;
            let ns = [
                per(ns_per_call(b, || trig(black_box(n), &mut out))),
                per(ns_per_call(b, || recurrence(black_box(n), &mut out, false))),
                per(ns_per_call(b, || recurrence(black_box(n), &mut out, true))),
                per(ns_per_call(b, || second_order(black_box(n), &mut out))),
            ];
            let wide = |(x, y): (f32, f32)| (x as f64, y as f64);
            let errors = [
                turn_error(wide(recurrence(n, &mut out, false))),
                turn_error(wide(recurrence(n, &mut out, true))),
                turn_error(wide(second_order(n, &mut out))),
                turn_error(recurrence_f64(n)),
            ];
            CircleRow {
                n,
                ns,
                radius_error: errors.map(|e| e.0),
                angle_error: errors.map(|e| e.1),
            }
        })
        .collect()
}

/// Entry `t` of the ray `o + t d` into the sphere `(c, r)`, origin outside, by `form`.
#[inline(always)]
fn ray_sphere(form: usize, o: Vec3, d: Vec3, c: Vec3, r: f32) -> Option<f32> {
    match form {
        0 => {
            // oc 3, a 5, b 6, cc 7, disc 4: 25; hit: sqrt, sub, 2a, div: 29.
            let oc = o - c;
            let a = d.dot(d);
            let b = 2.0 * d.dot(oc);
            let cc = oc.dot(oc) - r * r;
            let disc = b * b - 4.0 * a * cc;
            (disc >= 0.0).then(|| (-b - disc.sqrt()) / (2.0 * a))
        }
        1 => {
            // oc 3, b 5, cc 7, disc 2: 17; hit: sqrt, sub: 19.
            let oc = o - c;
            let b = d.dot(oc);
            let cc = oc.dot(oc) - r * r;
            let disc = b * b - cc;
            (disc >= 0.0).then(|| -b - disc.sqrt())
        }
        2 => {
            // l 3, tca 5, l2 5, r2 1 (early out: 14), h2 2: 16; hit: sub, sqrt, sub: 19.
            let l = c - o;
            let tca = l.dot(d);
            let (l2, r2) = (l.dot(l), r * r);
            if tca < 0.0 && l2 > r2 {
                return None;
            }
            let h2 = l2 - tca * tca;
            (h2 <= r2).then(|| tca - (r2 - h2).sqrt())
        }
        _ => {
            // l 3, dd 5, tca 5, l2 5, r2 1 (early out: 19), h2 3: 22; hit: 5: 27.
            let l = c - o;
            let dd = d.dot(d);
            let tca = l.dot(d);
            let (l2, r2) = (l.dot(l), r * r);
            if tca < 0.0 && l2 > r2 {
                return None;
            }
            let h2 = l2 - tca * tca / dd;
            (h2 <= r2).then(|| (tca - ((r2 - h2) * dd).sqrt()) / dd)
        }
    }
}

/// The geometric form in f64 on the same (f32) inputs: the reference.
fn reference(o: Vec3, d: Vec3, c: Vec3, r: f32) -> Option<f64> {
    let (o, d, c, r) = (o.as_dvec3(), d.as_dvec3(), c.as_dvec3(), r as f64);
    let dd = d.dot(d);
    let l = c - o;
    let tca = l.dot(d) / dd.sqrt();
    let h2 = l.dot(l) - tca * tca;
    (h2 <= r * r && tca >= 0.0).then(|| (tca - (r * r - h2).sqrt()) / dd.sqrt())
}

/// A direction of the form: unit for forms 1 and 2, scaled by `s` otherwise.
fn dir_for(form: usize, d: Vec3, s: f32) -> Vec3 {
    if form == 1 || form == 2 {
        d
    } else {
        d * s
    }
}

fn unit(rng: &mut Rng) -> Vec3 {
    loop {
        let v = rng.vec_in(1.0);
        let l = v.length();
        if l > 0.1 && l <= 1.0 {
            return v / l;
        }
    }
}

/// A ray at impact parameter `b` from a unit sphere at distance `dist`, in a random
/// orientation: (origin, unit direction, centre).
fn aimed(rng: &mut Rng, dist: f32, b: f32) -> (Vec3, Vec3, Vec3) {
    let d = unit(rng);
    let side = d.any_orthonormal_vector();
    let c = rng.vec_in(10.0);
    let o = c - d * dist + side * b;
    (o, d, c)
}

fn sphere_timing(config: &ReportConfig, rng: &mut Rng) -> [[f64; 2]; 4] {
    const BATCH: usize = 4096;
    let batch = |rng: &mut Rng, hits: f32| -> Vec<(Vec3, Vec3, Vec3, f32)> {
        (0..BATCH)
            .map(|_| {
                let s = rng.range(0.5, 2.0);
                if rng.unit() < hits {
                    let b = 0.9 * rng.unit();
                    let (o, d, c) = aimed(rng, 5.0, b);
                    (o, d, c, s)
                } else if rng.unit() < 0.5 {
                    let b = 1.1 + rng.unit();
                    let (o, d, c) = aimed(rng, 5.0, b);
                    (o, d, c, s)
                } else {
                    // Behind the origin: the geometric forms' early out.
                    let b = 0.5 * rng.unit();
                    let (o, d, c) = aimed(rng, 5.0, b);
                    (o, -d, c, s)
                }
            })
            .collect()
    };
    let heavy = [batch(rng, 0.9), batch(rng, 0.1)];
    let mut out = [[0.0; 2]; 4];
    for (form, row) in out.iter_mut().enumerate() {
        for (k, rays) in heavy.iter().enumerate() {
            let rays: Vec<(Vec3, Vec3, Vec3)> = rays
                .iter()
                .map(|&(o, d, c, s)| (o, dir_for(form, d, s), c))
                .collect();
            let ns = ns_per_call(config.timing_budget, || {
                let mut sum = 0.0f32;
                for &(o, d, c) in black_box(&rays) {
                    if let Some(t) = ray_sphere(black_box(form), o, d, c, 1.0) {
                        sum += t;
                    }
                }
                sum
            });
            row[k] = ns / BATCH as f64;
        }
    }
    out
}

/// Largest relative error of `t` of each form, and the answers whose hit or miss differs
/// from the reference, over `rays`.
fn errors(rays: &[(Vec3, Vec3, Vec3, f32)]) -> ([f64; 4], [u32; 4]) {
    let (mut worst, mut flips) = ([0.0f64; 4], [0u32; 4]);
    for &(o, d, c, s) in rays {
        for form in 0..4 {
            let d = dir_for(form, d, s);
            let got = ray_sphere(form, o, d, c, 1.0);
            match (got, reference(o, d, c, 1.0)) {
                (Some(t), Some(e)) => {
                    worst[form] = worst[form].max(((t as f64 - e) / e).abs());
                }
                (None, None) => {}
                _ => flips[form] += 1,
            }
        }
    }
    (worst, flips)
}

fn sphere_precision(config: &ReportConfig, rng: &mut Rng) -> (Vec<Grazing>, Vec<(f64, [f64; 4])>) {
    let count = if config.quick { 200 } else { 4000 };
    let grazing = [1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6]
        .iter()
        .map(|&delta| {
            let rays: Vec<_> = (0..count)
                .map(|_| {
                    let (o, d, c) = aimed(rng, 5.0, (1.0 - delta) as f32);
                    (o, d, c, rng.range(0.5, 2.0))
                })
                .collect();
            let (worst, flips) = errors(&rays);
            (delta, worst, flips)
        })
        .collect();
    let far = [1e1, 1e2, 1e3, 1e4, 1e5]
        .iter()
        .map(|&dist| {
            let rays: Vec<_> = (0..count)
                .map(|_| {
                    let (o, d, c) = aimed(rng, dist as f32, 0.5);
                    (o, d, c, rng.range(0.5, 2.0))
                })
                .collect();
            (dist, errors(&rays).0)
        })
        .collect();
    (grazing, far)
}

/// Measures the section.
pub(crate) fn measure(config: &ReportConfig) -> LowLevel {
    let mut rng = Rng::new(config.seed ^ 0x10e1);
    let circle = circle(config);
    let sphere_ns = sphere_timing(config, &mut rng);
    let (grazing, far) = sphere_precision(config, &mut rng);
    LowLevel {
        circle,
        sphere_ns,
        grazing,
        far,
    }
}

/// The markdown of the section.
pub(crate) fn section(config: &ReportConfig, m: &LowLevel) -> String {
    let mut s = String::from("## 7. Low-level optimisation\n\n");
    s.push_str(&format!(
        "`n` points on a unit circle (f32). *sin/cos*: `sin_cos(k·θ)` per point; \
         *recurrence*: `p ← R(θ)·p` with `R` from one `sin_cos`; *renormalised*: the same, \
         divided by its length every {RENORM_EVERY} steps; *second order*: \
         `p_{{k+1}} = 2 cos θ · p_k − p_{{k−1}}`. ns per point, then the error of the point \
         reached after the full turn (it should be `(1, 0)`).\n\n"
    ));
    let mut t = Table::new(&["n", "sin/cos", "recurrence", "renormalised", "second order"]);
    for r in &m.circle {
        t.row(
            std::iter::once(r.n.to_string())
                .chain(r.ns.iter().map(|&x| sig(x)))
                .collect(),
        );
    }
    s.push_str(&t.render());
    let mut t = Table::new(&[
        "n",
        "f32 recurrence: radius / angle",
        "f32 renormalised",
        "f32 second order",
        "f64 recurrence",
    ]);
    for r in &m.circle {
        t.row(
            std::iter::once(r.n.to_string())
                .chain(
                    (0..4).map(|k| format!("{:.1e} / {:.1e}", r.radius_error[k], r.angle_error[k])),
                )
                .collect(),
        );
    }
    s.push_str(&t.render());
    s.push_str(
        "The plain recurrence's radius is a product of `n` roundings of `|R|`, so its error \
         wanders with `n`; renormalising bounds it for one square root and division per \
         block and leaves the angle error, which comes from the rounding of `θ`'s sine \
         and cosine. The second-order recurrence needs only `2 cos θ`, which rounds to 2 \
         in f32 once `θ² < 2⁻²²` (`n` above about 2·10⁴): from there it drifts off the \
         circle altogether. In f64 the plain recurrence stays within 10⁻¹¹ at 10⁶ points.\n\n",
    );
    s.push_str(
        "Ray–sphere (f32, unit sphere, origins outside): *algebraic* solves \
         `a t² + b t + c = 0` (one division, none when `d` is unit); *geometric* projects \
         `c − o` on `d`, leaves when the sphere is behind the origin or `h² > r²`. Flops \
         counted on the miss / hit path of each form (the course quotes about 21 / 34 \
         for the algebraic form and 15 / 21 for the geometric one); ns per ray on \
         batches of 4096 rays with 90 % and 10 % hits (half the misses behind the \
         origin).\n\n",
    );
    let mut t = Table::new(&["form", "flops miss / hit", "ns, 90 % hits", "ns, 10 % hits"]);
    for (k, name) in FORMS.iter().enumerate() {
        t.row(vec![
            name.to_string(),
            format!("{} / {}", FLOPS[k].0, FLOPS[k].1),
            sig(m.sphere_ns[k][0]),
            sig(m.sphere_ns[k][1]),
        ]);
    }
    s.push_str(&t.render());
    s.push_str(
        "Precision against the geometric form in f64 on the same f32 inputs: the largest \
         relative error of `t`, with the count of rays whose hit or miss differs \
         (grazing: impact parameter `r (1 − δ)` at 5 radii; far: the sphere `D` radii \
         away, hit at half a radius off centre). Both forms end in the same small \
         difference, `b² − 4ac = 4a (r² − h²)`, formed from terms of size `|c − o|²`: it \
         cancels when the ray grazes (the relative error grows as δ shrinks, and at \
         δ ≈ 10⁻⁶, below f32's resolution at 5 radii, hit or miss is a coin toss) and when \
         the sphere is far (the error grows as `D`). The forms differ in cost, not in \
         this precision: recentring the ray origin near the sphere is the fix.\n\n",
    );
    let mut head = vec!["grazing δ".to_string()];
    head.extend(FORMS.iter().map(|f| f.to_string()));
    let head: Vec<&str> = head.iter().map(|h| h.as_str()).collect();
    let mut t = Table::new(&head);
    for (delta, worst, flips) in &m.grazing {
        t.row(
            std::iter::once(format!("{delta:.0e}"))
                .chain((0..4).map(|k| format!("{:.1e} ({} flips)", worst[k], flips[k])))
                .collect(),
        );
    }
    s.push_str(&t.render());
    let mut head = vec!["far D".to_string()];
    head.extend(FORMS.iter().map(|f| f.to_string()));
    let head: Vec<&str> = head.iter().map(|h| h.as_str()).collect();
    let mut t = Table::new(&head);
    for (dist, worst) in &m.far {
        t.row(
            std::iter::once(format!("{dist:.0e}"))
                .chain(worst.iter().map(|w| format!("{w:.1e}")))
                .collect(),
        );
    }
    s.push_str(&t.render());
    if config.quick {
        s.push_str("*(quick mode: small sizes)*\n\n");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renormalising_stops_the_recurrence_radius_drift() {
        let n = 100_000;
        let mut out = vec![(0f32, 0f32); n];
        let wide = |(x, y): (f32, f32)| (x as f64, y as f64);
        let plain = turn_error(wide(recurrence(n, &mut out, false)));
        let fixed = turn_error(wide(recurrence(n, &mut out, true)));
        let exact = turn_error(recurrence_f64(n));
        assert!(fixed.0 < 1e-6, "{fixed:?}");
        assert!(plain.0 > 10.0 * fixed.0, "{plain:?} {fixed:?}");
        assert!(exact.0 < 1e-9 && exact.1 < 1e-6, "{exact:?}");
    }

    #[test]
    fn every_ray_sphere_form_agrees_with_the_reference_on_plain_hits() {
        let mut rng = Rng::new(3);
        for _ in 0..1000 {
            let (o, d, c) = aimed(&mut rng, 5.0, 0.5);
            let s = rng.range(0.5, 2.0);
            for form in 0..4 {
                let d = dir_for(form, d, s);
                let e = reference(o, d, c, 1.0).unwrap();
                let t = ray_sphere(form, o, d, c, 1.0).unwrap() as f64;
                assert!(((t - e) / e).abs() < 1e-4, "form {form}: {t} against {e}");
            }
            // Pointing away: every form misses.
            for form in 0..4 {
                assert_eq!(
                    ray_sphere(form, o, -dir_for(form, d, s), c, 1.0).filter(|t| *t >= 0.0),
                    None
                );
            }
        }
    }

    #[test]
    fn far_spheres_lose_precision_in_every_form() {
        let mut rng = Rng::new(5);
        let mut at = |dist: f32| {
            let rays: Vec<_> = (0..300)
                .map(|_| {
                    let (o, d, c) = aimed(&mut rng, dist, 0.5);
                    (o, d, c, 1.0)
                })
                .collect();
            errors(&rays).0
        };
        let (near, far) = (at(10.0), at(1e4));
        for form in 0..4 {
            assert!(
                far[form] > 100.0 * near[form],
                "form {form}: {near:?} {far:?}"
            );
        }
    }
}
