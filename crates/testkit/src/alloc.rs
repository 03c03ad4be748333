//! A counting global allocator for the allocation-free tests. A test binary installs it
//! and reads [`allocations`] around the work it checks:
//!
//! ```
//! #[global_allocator]
//! static GLOBAL: impact_testkit::alloc::Counting = impact_testkit::alloc::Counting;
//!
//! let before = impact_testkit::alloc::allocations();
//! let v: Vec<u8> = Vec::with_capacity(8);
//! assert!(impact_testkit::alloc::allocations() > before);
//! drop(v);
//! ```
//!
//! Counts are per thread, so tests running side by side in one binary (and the test
//! harness's own threads) never see each other's allocations.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The system allocator, counting every allocation and reallocation on the calling
/// thread.
pub struct Counting;

thread_local! {
    // Const-initialised and without a destructor: safe to touch from inside the
    // allocator, at any point of a thread's life.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    ALLOCATIONS.with(|a| a.set(a.get() + 1));
}

/// Allocations and reallocations made by the calling thread so far (only counted while
/// [`Counting`] is the global allocator).
pub fn allocations() -> usize {
    ALLOCATIONS.with(|a| a.get())
}

// SAFETY: every call is forwarded unchanged to `System`; counting touches only a
// thread-local `Cell`.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}
