//! Time of impact, impact vs parry3d 0.31's `cast_shapes` on the same seeded linear
//! casts (`impact_oracle::casts`, the first 256 per pair of the oracle test's).
//!
//! Groups `toi/<a>_<b>`; functions `impact` (`time_of_impact`, default options: linear
//! slop 0.5 % of the smaller shape) and `parry3d` (`cast_shapes`, target distance 0,
//! stopping at penetration, no impact geometry on penetration). Shapes are converted to
//! parry's before timing. Each iteration is one cast, the next of 256, so the reported
//! time is per call.
//!
//! `cargo bench --bench toi`

use criterion::{criterion_group, criterion_main, Criterion};
use glam::Vec3;
use impact_narrow::toi::{time_of_impact, Sweep, ToiOptions};
use impact_oracle::casts::{random_case, Case, PAIRS};
use impact_oracle::shapes::to_parry;
use impact_rng::SplitMix64;
use parry3d::math::Pose as PPose;
use parry3d::query::{cast_shapes, ShapeCastOptions};
use parry3d::shape::Shape as PShape;
use std::hint::black_box;

const CASTS: usize = 256;

/// A cast in parry's terms: shape and pose of a, of b, and b's motion.
type ParryCast = (Box<dyn PShape>, PPose, Box<dyn PShape>, PPose, Vec3);

fn bench_pair(c: &mut Criterion, pair_index: usize) {
    let pair = PAIRS[pair_index];
    // The oracle's seed for this pair: the same casts it checks.
    let mut rng = SplitMix64::new(0x7013_0000 + pair_index as u64);
    let casts: Vec<Case> = (0..CASTS).map(|_| random_case(&mut rng, pair)).collect();
    let parry: Vec<ParryCast> = casts
        .iter()
        .map(|k| {
            let (sa, qa) = to_parry(&k.a, &k.pose_a);
            let (sb, qb) = to_parry(&k.b, &k.pose_b);
            (sa, qa, sb, qb, k.cast)
        })
        .collect();
    let sweeps: Vec<(Sweep, Sweep)> = casts
        .iter()
        .map(|k| (Sweep::still(k.pose_a), Sweep::linear(k.pose_b, k.cast)))
        .collect();
    let options = ShapeCastOptions {
        max_time_of_impact: 1.0,
        target_distance: 0.0,
        stop_at_penetration: true,
        compute_impact_geometry_on_penetration: false,
    };
    let mut group = c.benchmark_group(format!("toi/{}_{}", pair.0.name(), pair.1.name()));
    let mut i = 0;
    group.bench_function("impact", |bench| {
        bench.iter(|| {
            i = (i + 1) % CASTS;
            let k = &casts[i];
            let (sa, sb) = &sweeps[i];
            black_box(time_of_impact(&k.a, sa, &k.b, sb, ToiOptions::default()))
        })
    });
    let mut i = 0;
    group.bench_function("parry3d", |bench| {
        bench.iter(|| {
            i = (i + 1) % CASTS;
            let (sa, qa, sb, qb, cast) = &parry[i];
            black_box(cast_shapes(qa, Vec3::ZERO, &**sa, qb, *cast, &**sb, options).ok())
        })
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    for pair_index in 0..PAIRS.len() {
        bench_pair(c, pair_index);
    }
}

criterion_group! {
    name = toi_benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1));
    targets = benches
}
criterion_main!(toi_benches);
