//! Once warmed up, a frame (update every body, report all pairs) allocates nothing: a
//! counting global allocator watches the frames of this thread.

use impact_broad::{BroadPhase, DynamicBvh, SweepAndPrune, UniformGrid};
use impact_testkit::alloc::allocations;
use impact_testkit::moving_boxes::{MovingBoxes, Sizes, PERIOD};

#[global_allocator]
static GLOBAL: impact_testkit::alloc::Counting = impact_testkit::alloc::Counting;

/// Allocations during the third and fourth periods of the (periodic) scene.
fn steady_state_allocations(phase: &mut dyn BroadPhase) -> usize {
    let scene = MovingBoxes::new(Sizes::Mixed, 3000, 11);
    let period = PERIOD as u32;
    let mut boxes = Vec::new();
    let mut pairs = Vec::new();
    let mut total_pairs = 0;
    let mut counted = 0;
    for frame in 0..4 * period {
        // Poses repeat every period, so the warm-up sees every frame's buffer sizes.
        scene.aabbs_at(frame % period, &mut boxes);
        let before = allocations();
        scene.feed(phase, &boxes, frame == 0);
        phase.pairs(&mut pairs);
        if frame >= 2 * period {
            counted += allocations() - before;
        }
        total_pairs += pairs.len();
    }
    assert!(total_pairs > 0, "scene has no pairs");
    counted
}

#[test]
fn steady_state_frames_allocate_nothing() {
    let mut phases: Vec<(&str, Box<dyn BroadPhase>)> = vec![
        ("sap", Box::new(SweepAndPrune::new())),
        ("grid", Box::new(UniformGrid::new())),
        ("bvh", Box::new(DynamicBvh::new(0.1))),
    ];
    for (name, phase) in phases.iter_mut() {
        let n = steady_state_allocations(phase.as_mut());
        assert_eq!(n, 0, "{name} allocated {n} times in steady state");
    }
}

#[test]
fn the_counter_sees_allocations() {
    let before = allocations();
    let v: Vec<u64> = std::hint::black_box(Vec::with_capacity(10));
    assert!(allocations() > before);
    drop(v);
}
