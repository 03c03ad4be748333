//! Every phase reports exactly `BruteForce`'s pairs, in the same order, frame after frame.

mod common;

use common::{run_scenario, Style};

#[test]
fn sizes_spanning_one_to_ten_thousand_with_negative_coordinates() {
    let style = Style {
        decades: 4.0,
        world: 3.0e4,
        snap: 0.0,
    };
    for seed in 0..6 {
        run_scenario(seed, 300, 25, style);
    }
}

#[test]
fn tied_coordinates_on_an_integer_lattice() {
    // Snapping makes boxes share faces, edges and corners exactly: closed overlap.
    let style = Style {
        decades: 1.0,
        world: 20.0,
        snap: 1.0,
    };
    for seed in 10..16 {
        run_scenario(seed, 300, 25, style);
    }
}

#[test]
fn flat_and_point_boxes_with_ties() {
    // A coarse snap collapses many boxes to zero width on some axis.
    let style = Style {
        decades: 0.5,
        world: 6.0,
        snap: 2.0,
    };
    for seed in 20..24 {
        run_scenario(seed, 200, 20, style);
    }
}

#[test]
fn objects_much_larger_than_a_cell() {
    // Sizes up to 1e3 in a small world: bodies cover hundreds of cells and columns.
    let style = Style {
        decades: 3.0,
        world: 300.0,
        snap: 0.0,
    };
    for seed in 30..34 {
        run_scenario(seed, 250, 20, style);
    }
}

#[test]
fn dense_small_world_many_frames() {
    let style = Style {
        decades: 0.7,
        world: 12.0,
        snap: 0.0,
    };
    run_scenario(40, 400, 120, style);
}

#[test]
fn two_thousand_bodies_sparse() {
    let style = Style {
        decades: 1.5,
        world: 400.0,
        snap: 0.0,
    };
    run_scenario(50, 2000, 12, style);
}

#[test]
fn same_order_run_to_run() {
    let style = Style {
        decades: 2.0,
        world: 200.0,
        snap: 0.5,
    };
    let a = run_scenario(60, 300, 30, style);
    let b = run_scenario(60, 300, 30, style);
    assert_eq!(a, b);
    assert!(
        a.iter().any(|&d| d != common::digest(&[])),
        "scenario never had a pair"
    );
}

#[test]
fn single_body_and_empty() {
    let style = Style {
        decades: 0.0,
        world: 1.0,
        snap: 0.0,
    };
    run_scenario(70, 1, 10, style);
    run_scenario(71, 2, 30, style);
}

/// `pairs` replaces the caller's vector's contents: whatever it held before, more pairs or
/// fewer, none of it survives (a simulation passes the same vector every step).
#[test]
fn output_vector_holding_old_pairs_is_overwritten_exactly() {
    use glam::Vec3;
    use impact_broad::{BroadPhase, BruteForce, Pair};
    use impact_narrow::Aabb;
    let unit = |x: f32| Aabb::new(Vec3::new(x, 0.0, 0.0), Vec3::new(x + 1.0, 1.0, 1.0)).unwrap();
    let mut oracle = BruteForce::new();
    let mut phases = common::phases();
    for i in 0..20u32 {
        oracle.insert(i, unit(i as f32 * 0.9));
        for (_, p) in phases.iter_mut() {
            p.insert(i, unit(i as f32 * 0.9));
        }
    }
    let mut want = Vec::new();
    oracle.pairs(&mut want);
    assert_eq!(want.len(), 19);
    for junk in [0usize, 5, 19, 1_000] {
        for (name, p) in phases.iter_mut() {
            let mut out = vec![Pair::new(7, 1_000_000); junk];
            p.pairs(&mut out);
            assert_eq!(out, want, "{name} with {junk} old pairs in the vector");
        }
    }
}
