//! `DynamicBvh` invariants after every operation, and its queries against `BruteForce`.

mod common;

use common::{moved_box, random_box, Style};
use glam::Vec3;
use impact_broad::{BroadPhase, BroadQuery, BruteForce, DynamicBvh};
use impact_narrow::{Aabb, Ray};
use impact_testkit::moving_boxes::{MovingBoxes, Sizes};
use impact_testkit::Rng;

fn check_queries(rng: &mut Rng, bvh: &DynamicBvh, oracle: &BruteForce, style: &Style) {
    let (mut a, mut b) = (Vec::new(), Vec::new());
    let q = random_box(rng, style);
    bvh.query_aabb(&q, &mut a);
    oracle.query_aabb(&q, &mut b);
    assert_eq!(a, b, "query_aabb {q:?}");
    let ray = Ray::new(rng.vec_in(1.0) * style.world, rng.direction() * style.world);
    let (mut ra, mut rb) = (Vec::new(), Vec::new());
    bvh.ray_cast(&ray, 2.0, &mut ra);
    oracle.ray_cast(&ray, 2.0, &mut rb);
    assert_eq!(ra, rb, "ray_cast {ray:?}");
}

#[test]
fn invariants_hold_after_every_operation() {
    let style = Style {
        decades: 2.0,
        world: 200.0,
        snap: 0.0,
    };
    let mut rng = Rng::new(7);
    let mut bvh = DynamicBvh::new(0.2);
    let mut oracle = BruteForce::new();
    let mut boxes: Vec<Option<Aabb>> = vec![None; 200];
    let mut pairs = Vec::new();
    for step in 0..4000 {
        let id = rng.below(200) as u32;
        match boxes[id as usize] {
            None => {
                let b = random_box(&mut rng, &style);
                boxes[id as usize] = Some(b);
                bvh.insert(id, b);
                oracle.insert(id, b);
            }
            Some(_) if rng.below(10) == 0 => {
                boxes[id as usize] = None;
                bvh.remove(id);
                oracle.remove(id);
            }
            Some(old) => {
                let b = moved_box(&mut rng, &old, &style);
                boxes[id as usize] = Some(b);
                bvh.update(id, b);
                oracle.update(id, b);
            }
        }
        // Queries see pending changes before any refit.
        check_queries(&mut rng, &bvh, &oracle, &style);
        if step % 7 == 0 {
            bvh.pairs(&mut pairs);
        } else {
            bvh.refit();
        }
        bvh.validate()
            .unwrap_or_else(|e| panic!("step {step}: {e}"));
        check_queries(&mut rng, &bvh, &oracle, &style);
    }
    let s = bvh.stats();
    assert!(s.refits > 0 && s.reinserts > 0 && s.rotations > 0, "{s:?}");
}

#[test]
fn height_bounded_after_sorted_insertions() {
    // Boxes inserted one by one along a line: the classic worst case for incremental
    // insertion. After the pair pass the height must be within 2·log2(n) + 2.
    let mut bvh = DynamicBvh::new(0.0);
    let mut pairs = Vec::new();
    for i in 0..4096u32 {
        let x = i as f32;
        bvh.insert(
            i,
            Aabb {
                min: Vec3::new(x, 0.0, 0.0),
                max: Vec3::new(x + 0.5, 1.0, 1.0),
            },
        );
        if i % 3 == 0 {
            bvh.pairs(&mut pairs); // small batches: incremental insertion, not bulk
        }
    }
    bvh.pairs(&mut pairs);
    bvh.validate().unwrap();
    assert!(
        bvh.height() <= bvh.height_bound(),
        "{} > {}",
        bvh.height(),
        bvh.height_bound()
    );
    assert!(pairs.is_empty());
}

#[test]
fn height_bounded_while_bodies_move_for_many_frames() {
    let scene = MovingBoxes::new(Sizes::Mixed, 3000, 3);
    let mut boxes = Vec::new();
    let mut bvh = DynamicBvh::new(0.1);
    let mut pairs = Vec::new();
    for frame in 0..300 {
        scene.aabbs_at(frame, &mut boxes);
        scene.feed(&mut bvh, &boxes, frame == 0);
        bvh.pairs(&mut pairs);
        bvh.validate()
            .unwrap_or_else(|e| panic!("frame {frame}: {e}"));
    }
    let n = 3000f32;
    assert!(bvh.height() as f32 <= 2.0 * n.log2() + 2.0);
}

#[test]
fn fat_margin_skips_tree_work_for_small_moves() {
    let mut bvh = DynamicBvh::new(0.5);
    let b = Aabb {
        min: Vec3::ZERO,
        max: Vec3::ONE,
    };
    bvh.insert(0, b);
    bvh.insert(
        1,
        Aabb {
            min: Vec3::splat(3.0),
            max: Vec3::splat(4.0),
        },
    );
    let mut pairs = Vec::new();
    bvh.pairs(&mut pairs);
    let before = bvh.stats();
    let nudged = Aabb {
        min: b.min + 0.3,
        max: b.max + 0.3,
    };
    bvh.update(0, nudged);
    bvh.pairs(&mut pairs);
    assert_eq!(
        bvh.stats(),
        before,
        "a move inside the fat box touched the tree"
    );
    assert_eq!(bvh.fat_aabb(0), Some(b.expanded(0.5)));
    bvh.update(
        0,
        Aabb {
            min: b.min + 0.6,
            max: b.max + 0.6,
        },
    );
    bvh.pairs(&mut pairs);
    assert_eq!(bvh.stats().refits, before.refits + 1);
}

#[test]
fn most_leaves_escaping_uses_the_self_traversal_and_matches_brute_force() {
    // Steps of 25 frames make nearly every body leave its fat box each frame: the pair
    // pass then runs the simultaneous self-traversal instead of per-leaf queries.
    let scene = MovingBoxes::new(Sizes::Mixed, 1500, 5);
    let mut boxes = Vec::new();
    let mut bvh = DynamicBvh::new(0.05);
    let mut oracle = BruteForce::new();
    let (mut got, mut want) = (Vec::new(), Vec::new());
    for frame in 0..30 {
        scene.aabbs_at(frame * 25, &mut boxes);
        scene.feed(&mut bvh, &boxes, frame == 0);
        scene.feed(&mut oracle, &boxes, frame == 0);
        bvh.pairs(&mut got);
        oracle.pairs(&mut want);
        assert_eq!(got, want, "frame {frame}");
        bvh.validate().unwrap();
    }
    let s = bvh.stats();
    assert!(s.refits + s.reinserts > 1500 * 20, "{s:?}");
    assert_eq!(s.self_traversal_passes, 30, "{s:?}");
    assert_eq!(s.leaf_query_passes, 0, "{s:?}");
}

#[test]
fn few_leaves_escaping_uses_per_leaf_queries_and_matches_brute_force() {
    // A lattice of unit boxes 1.5 apart, a row of ten of which jumps 0.75 along y each
    // frame, out of its fat boxes and onto the next row: one changed leaf in a hundred,
    // so every pass after the first (the bulk insertion) queries per changed leaf.
    let at = |id: u32, shift: f32| {
        let cell = Vec3::new((id % 10) as f32, (id / 10 % 10) as f32, (id / 100) as f32);
        let min = cell * 1.5 + Vec3::Y * shift;
        Aabb {
            min,
            max: min + Vec3::ONE,
        }
    };
    let mut bvh = DynamicBvh::new(0.1);
    let mut oracle = BruteForce::new();
    for id in 0..1000 {
        bvh.insert(id, at(id, 0.0));
        oracle.insert(id, at(id, 0.0));
    }
    let (mut got, mut want) = (Vec::new(), Vec::new());
    bvh.pairs(&mut got);
    oracle.pairs(&mut want);
    assert_eq!(got, want);
    let start = bvh.stats();
    assert_eq!(start.self_traversal_passes, 1, "{start:?}");
    let mut touching = 0;
    for frame in 0..40u32 {
        let shift = if frame < 20 { 0.75 } else { 0.0 };
        for id in (frame % 20) * 10..(frame % 20) * 10 + 10 {
            bvh.update(id, at(id, shift));
            oracle.update(id, at(id, shift));
        }
        bvh.pairs(&mut got);
        oracle.pairs(&mut want);
        assert_eq!(got, want, "frame {frame}");
        bvh.validate().unwrap();
        touching += want.len();
    }
    assert!(touching > 0, "the moved rows never reached the next");
    let s = bvh.stats();
    assert_eq!(s.leaf_query_passes - start.leaf_query_passes, 40, "{s:?}");
    assert_eq!(
        s.self_traversal_passes, start.self_traversal_passes,
        "{s:?}"
    );
}

#[test]
fn nan_boxes_never_pair_in_any_phase() {
    let nan = Aabb {
        min: Vec3::splat(f32::NAN),
        max: Vec3::splat(f32::NAN),
    };
    let half_nan = Aabb {
        min: Vec3::new(0.0, f32::NAN, 0.0),
        max: Vec3::ONE,
    };
    let unit = Aabb {
        min: Vec3::ZERO,
        max: Vec3::ONE,
    };
    let mut phases = every_phase();
    let mut out = Vec::new();
    for p in phases.iter_mut() {
        p.insert(0, unit);
        p.insert(1, nan);
        p.insert(2, half_nan);
        p.insert(3, unit);
        p.pairs(&mut out);
        assert_eq!(out, vec![impact_broad::Pair::new(0, 3)]);
        p.update(0, nan);
        p.pairs(&mut out);
        assert!(out.is_empty());
    }
}

#[test]
fn an_infinite_box_pairs_with_everything_in_every_phase() {
    let everything = Aabb {
        min: Vec3::splat(f32::NEG_INFINITY),
        max: Vec3::splat(f32::INFINITY),
    };
    let mut phases = every_phase();
    let mut out = Vec::new();
    for p in phases.iter_mut() {
        for i in 0..20u32 {
            let x = 3.0 * i as f32;
            p.insert(
                i,
                Aabb {
                    min: Vec3::new(x, 0.0, 0.0),
                    max: Vec3::new(x + 1.0, 1.0, 1.0),
                },
            );
        }
        p.insert(20, everything);
        p.pairs(&mut out);
        let want: Vec<_> = (0..20).map(|i| impact_broad::Pair::new(i, 20)).collect();
        assert_eq!(out, want);
    }
}

/// The oracle and every phase of `common::phases`.
fn every_phase() -> Vec<Box<dyn BroadPhase>> {
    let mut all: Vec<Box<dyn BroadPhase>> = vec![Box::new(BruteForce::new())];
    all.extend(common::phases().into_iter().map(|(_, p)| p));
    all
}

/// A body whose box is NaN has no entries in the grid or the sweep; when it becomes a
/// number again in the lowest cell or column (where a NaN coordinate's cell index also
/// clamps to), it must be binned again although its cell indices look unchanged.
#[test]
fn a_box_turning_nan_and_back_in_the_lowest_cell_pairs_again() {
    let unit = Aabb {
        min: Vec3::ZERO,
        max: Vec3::ONE,
    };
    let nan = Aabb {
        min: Vec3::splat(f32::NAN),
        max: Vec3::splat(f32::NAN),
    };
    let mut out = Vec::new();
    for p in every_phase().iter_mut() {
        p.insert(0, unit);
        p.insert(1, unit);
        p.pairs(&mut out);
        assert_eq!(out, vec![impact_broad::Pair::new(0, 1)]);
        p.update(0, nan);
        p.pairs(&mut out);
        assert!(out.is_empty());
        p.update(0, unit);
        p.pairs(&mut out);
        assert_eq!(out, vec![impact_broad::Pair::new(0, 1)]);
        // Inserted as NaN, then given a box.
        p.insert(2, nan);
        p.pairs(&mut out);
        assert_eq!(out, vec![impact_broad::Pair::new(0, 1)]);
        p.update(2, unit);
        p.pairs(&mut out);
        let all = [(0, 1), (0, 2), (1, 2)].map(|(a, b)| impact_broad::Pair::new(a, b));
        assert_eq!(out, all.to_vec());
    }
}
