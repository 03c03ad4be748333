//! `World::step` allocates nothing in steady state: a counting global allocator sees no
//! allocation over many steps once the buffers have grown; neither does recording them.
//! (Its own test binary with one test, so the counter sees only this test.)

use impact_sim::record::Recorder;
use impact_sim::{scene::Scene, World};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn steady_state_steps_allocate_nothing() {
    // Awake (no sleeping: every stage works every step) and with sleeping.
    for sleeping in ["", "Sleeping(),"] {
        check(sleeping);
    }
}

fn check(sleeping: &str) {
    let text = format!(
        "Scene(dt: 0.016666668, substeps: 4, steps: 1, broad_phase: SweepAndPrune,
           effects: [Gravity(0.0, -9.81, 0.0), Contact(), Friction(0.5), Restitution(0.3), {sleeping} Damping(linear: 0.1, angular: 0.1)],
           bodies: [Body(shape: Plane(normal: (0.0, 1.0, 0.0), offset: 0.0), kind: Static)],
           generators: [Grid(body: Body(shape: Sphere(radius: 0.25)), origin: (-1.0, 0.25, -1.0), counts: (5, 4, 5), spacing: (0.5, 0.5, 0.5))])"
    );
    let scene = Scene::from_ron_str(&text, "alloc").unwrap();
    let mut world = World::from_scene(&scene).unwrap();
    // Let the pile settle so the contact count (and so every buffer) stops growing.
    for _ in 0..600 {
        world.step().unwrap();
    }
    let touching = world.report().touching_pairs;
    assert!(touching > 20, "the scene has resting contacts ({touching})");
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for _ in 0..300 {
        world.step().unwrap();
    }
    let during = ALLOCATIONS.load(Ordering::Relaxed) - before;
    assert_eq!(
        during, 0,
        "{during} allocations in 300 steady-state steps ({sleeping:?})"
    );

    // The same steps recorded (a recording starts from the scene, so the world is rebuilt
    // and settled again with the recorder running).
    let mut world = World::from_scene(&scene).unwrap();
    let mut recorder = Recorder::new(std::io::sink(), &scene, &world).unwrap();
    let mut step = |world: &mut World| {
        world.step().unwrap();
        recorder.record(world).unwrap();
    };
    for _ in 0..600 {
        step(&mut world);
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for _ in 0..300 {
        step(&mut world);
    }
    let during = ALLOCATIONS.load(Ordering::Relaxed) - before;
    assert_eq!(
        during, 0,
        "{during} allocations in 300 recorded steady-state steps ({sleeping:?})"
    );
}
