//! Scenario driver shared by the integration tests: random insert/update/remove
//! sequences, every phase checked against `BruteForce` after every frame.
#![allow(dead_code)]

use glam::Vec3;
use impact_broad::{
    BroadPhase, BroadQuery, BruteForce, DynamicBvh, Pair, RayCandidate, SweepAndPrune, UniformGrid,
};
use impact_narrow::{Aabb, Ray};
use impact_testkit::Rng;

/// Every phase under test, by name.
pub fn phases() -> Vec<(&'static str, Box<dyn BroadPhase>)> {
    vec![
        ("sap", Box::new(SweepAndPrune::new())),
        ("grid", Box::new(UniformGrid::new())),
        // A cell far smaller than most bodies: exercises multi-cell bodies and overflow.
        (
            "grid_small_cells",
            Box::new(UniformGrid::with_cell_size(0.7)),
        ),
        ("bvh", Box::new(DynamicBvh::new(0.1))),
        ("bvh_no_margin", Box::new(DynamicBvh::new(0.0))),
    ]
}

/// How a scenario draws its boxes.
#[derive(Clone, Copy, Debug)]
pub struct Style {
    /// Box sizes are `10^(u · decades)` for uniform `u`: 1 to 1e4 with 4 decades.
    pub decades: f32,
    /// Half the world's side, in units of the smallest size.
    pub world: f32,
    /// Snap coordinates to multiples of this (ties on every axis), 0 for none.
    pub snap: f32,
}

pub fn random_box(rng: &mut Rng, style: &Style) -> Aabb {
    let size = 10f32.powf(rng.unit() * style.decades) * rng.range(0.0, 1.0);
    let centre = rng.vec_in(style.world);
    let half = rng.vec(0.0, 1.0) * size;
    snap_box(centre - half, centre + half, style.snap)
}

pub fn snap_box(min: Vec3, max: Vec3, snap: f32) -> Aabb {
    if snap > 0.0 {
        let s = |v: Vec3| (v / snap).round() * snap;
        let (a, b) = (s(min), s(max));
        Aabb {
            min: a.min(b),
            max: a.max(b),
        }
    } else {
        Aabb { min, max }
    }
}

/// Moves a box a little (coherent motion) or, rarely, somewhere else.
pub fn moved_box(rng: &mut Rng, b: &Aabb, style: &Style) -> Aabb {
    match rng.below(10) {
        0 => random_box(rng, style),
        1 => {
            // Grow or shrink about the centre, as a rotating body's AABB does.
            let c = b.center();
            let h = b.half_extents() * rng.range(0.8, 1.25);
            snap_box(c - h, c + h, style.snap)
        }
        _ => {
            let step = (b.max - b.min).max_element().max(1.0) * 0.05;
            let d = rng.direction() * step * rng.unit();
            snap_box(b.min + d, b.max + d, style.snap)
        }
    }
}

/// `lo < hi` in every pair and strictly increasing: sorted and no duplicates.
pub fn assert_canonical(name: &str, pairs: &[Pair]) {
    for p in pairs {
        assert!(p.lo < p.hi, "{name}: pair {p:?} not canonical");
    }
    for w in pairs.windows(2) {
        assert!(
            w[0] < w[1],
            "{name}: {:?} then {:?}: unsorted or duplicate",
            w[0],
            w[1]
        );
    }
}

/// Runs `frames` frames of random operations on up to `max_bodies` ids, checking every
/// phase against the oracle after each frame. Returns a digest of every frame's pairs.
pub fn run_scenario(seed: u64, max_bodies: u32, frames: u32, style: Style) -> Vec<u64> {
    let mut rng = Rng::new(seed);
    let mut oracle = BruteForce::new();
    let mut phases = phases();
    let mut boxes: Vec<Option<Aabb>> = vec![None; max_bodies as usize];
    let (mut want, mut got) = (Vec::new(), Vec::new());
    let mut digests = Vec::new();
    for frame in 0..frames {
        // The first frame inserts in bulk; later frames mix small edits.
        let ops = if frame == 0 {
            max_bodies * 3 / 4
        } else {
            1 + max_bodies / 4
        };
        for _ in 0..ops {
            let id = rng.below(max_bodies as usize) as u32;
            let slot = &mut boxes[id as usize];
            let roll = rng.below(100);
            let apply = |p: &mut dyn BroadPhase, op: u8, b: &Aabb| match op {
                0 => p.insert(id, *b),
                1 => p.update(id, *b),
                _ => p.remove(id),
            };
            let (op, b) = match slot {
                None if roll < 80 || frame == 0 => (0, random_box(&mut rng, &style)),
                None => (1, random_box(&mut rng, &style)), // update of an absent id: no-op
                Some(_) if roll < 8 => (
                    2,
                    Aabb {
                        min: Vec3::ZERO,
                        max: Vec3::ZERO,
                    },
                ),
                Some(_) if roll < 10 => (0, random_box(&mut rng, &style)), // re-insert
                Some(old) => (1, moved_box(&mut rng, old, &style)),
            };
            match op {
                0 => *slot = Some(b),
                1 if slot.is_some() => *slot = Some(b),
                2 => *slot = None,
                _ => {}
            }
            apply(&mut oracle, op, &b);
            for (_, p) in phases.iter_mut() {
                apply(p.as_mut(), op, &b);
            }
        }
        // Queries see the boxes as last set, before a pair pass places them and after.
        check_queries(&mut rng, &oracle, &phases, &style, seed, frame);
        oracle.pairs(&mut want);
        assert_canonical("brute_force", &want);
        for (name, p) in phases.iter_mut() {
            p.pairs(&mut got);
            assert_canonical(name, &got);
            if got != want {
                let missing: Vec<_> = want
                    .iter()
                    .filter(|p| got.binary_search(p).is_err())
                    .take(5)
                    .collect();
                let extra: Vec<_> = got
                    .iter()
                    .filter(|p| want.binary_search(p).is_err())
                    .take(5)
                    .collect();
                panic!(
                    "{name}, seed {seed}, frame {frame}: {} pairs, oracle {}; missing {missing:?}, extra {extra:?}",
                    got.len(),
                    want.len()
                );
            }
        }
        check_queries(&mut rng, &oracle, &phases, &style, seed, frame);
        digests.push(digest(&want));
    }
    digests
}

/// Random rays (some along an axis, some segments) and boxes: every phase's sorted ray
/// candidates and box overlaps equal the oracle's, and a closest-hit traversal (which
/// shrinks `max_t` to each hit) finds the oracle's first candidate.
pub fn check_queries(
    rng: &mut Rng,
    oracle: &BruteForce,
    phases: &[(&'static str, Box<dyn BroadPhase>)],
    style: &Style,
    seed: u64,
    frame: u32,
) {
    let (mut want, mut got) = (Vec::new(), Vec::new());
    let (mut want_ids, mut got_ids) = (Vec::new(), Vec::new());
    for q in 0..8 {
        let origin = rng.vec_in(style.world * 1.2);
        let dir = match q % 4 {
            // Along an axis: the parallel slabs' containment test.
            0 => glam::Vec3::AXES[rng.below(3)] * if rng.below(2) == 0 { 1.0 } else { -1.0 },
            _ => rng.direction(),
        };
        let max_t = if q % 2 == 0 {
            f32::INFINITY
        } else {
            style.world * rng.unit()
        };
        let ray = Ray::new(snap_box(origin, origin, style.snap).min, dir);
        oracle.ray_cast(&ray, max_t, &mut want);
        for (name, p) in phases {
            p.ray_cast(&ray, max_t, &mut got);
            assert_eq!(got, want, "{name}, seed {seed}, frame {frame}: ray {ray:?}");
            let mut first: Option<RayCandidate> = None;
            p.ray_traverse(&ray, max_t, &mut |id, t| {
                let better = first.is_none_or(|f| (t, id) < (f.t, f.id));
                if better {
                    first = Some(RayCandidate { id, t });
                }
                first.map_or(max_t, |f| f.t)
            });
            assert_eq!(
                first,
                want.first().copied(),
                "{name}, seed {seed}, frame {frame}: closest along {ray:?}"
            );
        }
        let query = random_box(rng, style);
        oracle.query_aabb(&query, &mut want_ids);
        for (name, p) in phases {
            p.query_aabb(&query, &mut got_ids);
            assert_eq!(
                got_ids, want_ids,
                "{name}, seed {seed}, frame {frame}: box {query:?}"
            );
        }
    }
}

pub fn digest(pairs: &[Pair]) -> u64 {
    pairs.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, p| {
        (h ^ ((p.lo as u64) << 32 | p.hi as u64)).wrapping_mul(0x100_0000_01b3)
    })
}
