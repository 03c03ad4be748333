//! Broad phases against parry3d's `Bvh` on the same frames.
//!
//! A frame = update every moved body's AABB + report all overlapping pairs, sorted by
//! `(lo, hi)`. Scenes `mixed` and `uniform` move every body; `resting` moves one in ten.
//! Groups `broad/<scene>/<N>`; functions `sap`, `grid`, `bvh`, `brute_force` (N = 1,000
//! only) and `parry3d`. Scene generation (the new AABBs) is outside the timing.
//!
//! `cargo bench --bench broad` (all), or e.g. `cargo bench --bench broad -- broad/mixed/100000`.

use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion};
use impact_broad::{
    BroadPhase, BruteForce, DynamicBvh, Pair, PairSorter, SweepAndPrune, UniformGrid,
};
use impact_narrow::Aabb;
use impact_testkit::moving_boxes::{MovingBoxes, Sizes};
use parry3d::partitioning::{Bvh, BvhBuildStrategy, BvhWorkspace};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Fat-box margin of our `DynamicBvh`: about a fifth of the mean body size, ten frames
/// of drift; the best of 0.1-0.8 on the mixed scene.
const MARGIN: f32 = 0.3;

/// parry's change-detection margin (`PARRY_MARGIN` overrides it). Its pair pass
/// traverses the whole tree and reports fat pairs, so a smaller margin is faster for it:
/// 0.05 is about its best of 0-0.3 (0.03 and 0.1 were within noise, 0.3 was twice as slow).
fn parry_margin() -> f32 {
    std::env::var("PARRY_MARGIN")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.05)
}

/// parry3d's `Bvh` driven the way a broad phase drives it: partial update of moved
/// leaves with a change-detection margin, refit, incremental optimisation, then the
/// tree-vs-itself traversal, whose fat pairs are filtered by the tight boxes and sorted
/// like ours.
struct ParryBvh {
    tree: Bvh,
    workspace: BvhWorkspace,
    tight: Vec<Aabb>,
    sorter: PairSorter,
    margin: f32,
}

fn to_parry(b: &Aabb) -> parry3d::bounding_volume::Aabb {
    use parry3d::math::Vector;
    parry3d::bounding_volume::Aabb::new(
        Vector::new(b.min.x, b.min.y, b.min.z),
        Vector::new(b.max.x, b.max.y, b.max.z),
    )
}

impl ParryBvh {
    fn new(boxes: &[Aabb]) -> Self {
        let leaves: Vec<_> = boxes
            .iter()
            .map(|b| to_parry(&b.expanded(parry_margin())))
            .collect();
        ParryBvh {
            tree: Bvh::from_leaves(BvhBuildStrategy::default(), &leaves),
            workspace: BvhWorkspace::default(),
            tight: boxes.to_vec(),
            sorter: PairSorter::default(),
            margin: parry_margin(),
        }
    }
}

fn overlap(a: &Aabb, b: &Aabb) -> bool {
    a.min.cmple(b.max).all() && b.min.cmple(a.max).all()
}

impl BroadPhase for ParryBvh {
    fn insert(&mut self, id: u32, aabb: Aabb) {
        self.update(id, aabb);
    }
    fn update(&mut self, id: u32, aabb: Aabb) {
        let i = id as usize;
        if i >= self.tight.len() {
            self.tight.resize(i + 1, aabb);
        }
        self.tight[i] = aabb;
        self.tree
            .insert_or_update_partially(to_parry(&aabb), id, self.margin);
    }
    fn remove(&mut self, id: u32) {
        self.tree.remove(id);
    }
    fn pairs(&mut self, out: &mut Vec<Pair>) {
        out.clear();
        self.tree.refit(&mut self.workspace);
        self.tree.optimize_incremental(&mut self.workspace);
        let tight = &self.tight;
        self.tree
            .traverse_bvtt_single_tree::<false>(&mut self.workspace, &mut |a, b| {
                if overlap(&tight[a as usize], &tight[b as usize]) {
                    out.push(Pair::new(a, b));
                }
            });
        self.sorter.sort(out);
    }
    // Queries are not what this wrapper is benchmarked on: plain scans of the boxes.
    fn ray_traverse(
        &self,
        ray: &impact_narrow::Ray,
        mut max_t: f32,
        visit: &mut dyn FnMut(u32, f32) -> f32,
    ) {
        use impact_narrow::RayCast;
        for (id, b) in self.tight.iter().enumerate() {
            if let Some(hit) = b.ray_cast(ray, max_t) {
                max_t = visit(id as u32, hit.t).min(max_t);
            }
        }
    }
    fn aabb_traverse(&self, aabb: &Aabb, visit: &mut dyn FnMut(u32)) {
        for (id, b) in self.tight.iter().enumerate() {
            if overlap(b, aabb) {
                visit(id as u32);
            }
        }
    }
}

/// Warms `phase` up on the scene's first frames (checking it against `reference` when
/// given), then times frames one after another.
fn bench_phase(
    group: &mut BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    scene: &MovingBoxes,
    mut phase: Box<dyn BroadPhase>,
    reference: Option<&[Vec<Pair>]>,
) {
    let (mut boxes, mut out) = (Vec::new(), Vec::new());
    for frame in 0..WARM_UP_FRAMES {
        scene.aabbs_at(frame, &mut boxes);
        scene.feed(phase.as_mut(), &boxes, frame == 0);
        phase.pairs(&mut out);
        if let Some(r) = reference {
            assert_eq!(
                out, r[frame as usize],
                "{name} differs from sap at frame {frame}"
            );
        }
    }
    let mut frame = WARM_UP_FRAMES;
    group.bench_function(name, |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                scene.aabbs_at(frame, &mut boxes);
                frame += 1;
                let start = Instant::now();
                scene.feed(phase.as_mut(), &boxes, false);
                phase.pairs(&mut out);
                black_box(out.len());
                total += start.elapsed();
            }
            total
        })
    });
}

/// Frames run before timing: the fat boxes made at insertion take about ten frames to
/// start escaping, so earlier frames would flatter the trees.
const WARM_UP_FRAMES: u32 = 24;

fn reference_pairs(scene: &MovingBoxes) -> Vec<Vec<Pair>> {
    let mut sap = SweepAndPrune::new();
    let mut boxes = Vec::new();
    (0..WARM_UP_FRAMES)
        .map(|frame| {
            scene.aabbs_at(frame, &mut boxes);
            scene.feed(&mut sap, &boxes, frame == 0);
            let mut out = Vec::new();
            sap.pairs(&mut out);
            out
        })
        .collect()
}

fn broad(c: &mut Criterion) {
    for sizes in [Sizes::Mixed, Sizes::Uniform, Sizes::Resting] {
        for n in [1_000usize, 10_000, 100_000] {
            let scene = MovingBoxes::new(sizes, n, 1);
            let reference = reference_pairs(&scene);
            let r = Some(reference.as_slice());
            let mut group = c.benchmark_group(format!("broad/{}/{n}", sizes.name()));
            group.sample_size(10);
            group.warm_up_time(Duration::from_millis(500));
            group.measurement_time(Duration::from_millis(if n >= 100_000 {
                1500
            } else {
                1000
            }));
            bench_phase(
                &mut group,
                "sap",
                &scene,
                Box::new(SweepAndPrune::new()),
                None,
            );
            bench_phase(&mut group, "grid", &scene, Box::new(UniformGrid::new()), r);
            bench_phase(
                &mut group,
                "bvh",
                &scene,
                Box::new(DynamicBvh::new(MARGIN)),
                r,
            );
            if n <= 1_000 {
                bench_phase(
                    &mut group,
                    "brute_force",
                    &scene,
                    Box::new(BruteForce::new()),
                    r,
                );
            }
            let mut first = Vec::new();
            scene.aabbs_at(0, &mut first);
            bench_phase(
                &mut group,
                "parry3d",
                &scene,
                Box::new(ParryBvh::new(&first)),
                r,
            );
            group.finish();
        }
    }
}

criterion_group!(benches, broad);
criterion_main!(benches);
