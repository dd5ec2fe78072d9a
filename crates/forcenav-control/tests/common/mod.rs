//! A counting global allocator shared by the no-allocation tests: each test binary that
//! declares `mod common;` counts the allocations and reallocations that [`allocations`] makes
//! on its own thread.
//!
//! Only the calling thread counts, on a thread-local counter (as forcenav-sim's
//! `step_allocations` counts only with its thread-local flag set): a process-wide counter also
//! charges whatever another thread of the process allocates meanwhile (the test harness's, or
//! a second test running in parallel) to the code under test.
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    /// While this thread counts: its allocations and reallocations so far; `None` while it
    /// does not. Const-initialised and without a destructor, so the allocator may read it.
    static COUNT: Cell<Option<usize>> = const { Cell::new(None) };
}

/// Counts one allocation on the calling thread if it is counting (not while its
/// thread-local is being torn down: `try_with` fails then).
fn count() {
    let _ = COUNT.try_with(|c| {
        if let Some(k) = c.get() {
            c.set(Some(k + 1));
        }
    });
}

/// Runs `f` and returns its result with the allocations and reallocations it made on this
/// thread.
pub fn allocations<R>(f: impl FnOnce() -> R) -> (R, usize) {
    COUNT.with(|c| c.set(Some(0)));
    let r = f();
    let n = COUNT.with(|c| c.take()).unwrap_or(0);
    (r, n)
}

struct Counting;

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;
