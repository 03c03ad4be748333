//! Once warmed up, a frame (update every body, report all pairs) allocates nothing: a
//! counting global allocator watches the frames of this thread.

use impact_broad::{BroadPhase, DynamicBvh, SweepAndPrune, UniformGrid};
use impact_testkit::moving_boxes::{MovingBoxes, Sizes, PERIOD};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // Per thread, so the test harness's other threads are not counted.
    static WATCHING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    if WATCHING.with(|w| w.get()) {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
    }
}

fn allocations() -> usize {
    ALLOCATIONS.with(|a| a.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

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
        let watch = frame >= 2 * period;
        let before = allocations();
        WATCHING.with(|w| w.set(watch));
        scene.feed(phase, &boxes, frame == 0);
        phase.pairs(&mut pairs);
        WATCHING.with(|w| w.set(false));
        counted += allocations() - before;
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
    WATCHING.with(|w| w.set(true));
    let before = allocations();
    let v: Vec<u64> = std::hint::black_box(Vec::with_capacity(10));
    WATCHING.with(|w| w.set(false));
    assert!(allocations() > before);
    drop(v);
}
