//! Issue 12 (speed table, row "allocations"): how many heap allocations the run loop's
//! [`step`] makes after setup, in every built-in run. The goal is 0 (events and switches
//! streamed to the observer); today the episode and switch lists grow at mode switches and
//! the termination message is built in the last step. This test pins what is true today —
//! every allocation falls on the first step, a step that switched mode or one that ended the
//! run, never on an ordinary step — and prints the counts for BENCHMARKS.md:
//!
//! ```sh
//! cargo test --release -p forcenav-sim --test step_allocations -- --nocapture
//! ```
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use forcenav_sim::run::{step, State};
use forcenav_sim::scenario::{Spec, BUILTIN};

static ALLOCS: AtomicUsize = AtomicUsize::new(0);

// Only the test's own thread counts. Regression: the counter was global, so an allocation
// on any other thread of the process (the test harness's, which waits for the test thread)
// that fell inside a step was charged to that step. fig05 failed once this way, from a fresh
// clone under ./test.sh: 4 stray allocations at step 2245. Rerun in the same clone it passed
// with 3, as it does everywhere else; the step itself allocates nothing there.
thread_local! {
    static COUNTING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn counting() -> bool {
    COUNTING.try_with(|c| c.get()).unwrap_or(false)
}

struct Counting;

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if counting() {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        if counting() {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static A: Counting = Counting;

#[test]
fn step_allocates_only_at_mode_switches_and_the_end() {
    COUNTING.with(|c| c.set(true));
    let mut total = 0;
    for (name, src) in BUILTIN {
        let mut spec = Spec::from_toml(src).unwrap();
        // The whole horizon of the paper's runs would take minutes in a debug build; the
        // first 30 s hold every kind of step (free, hit, contact, exit) of every built-in.
        spec.sim.horizon = spec.sim.horizon.min(30.0);
        let model = spec.compile().unwrap();
        let mut state = State::new(&model);
        let (mut steps, mut allocs, mut at_switches) = (0usize, 0usize, 0usize);
        let mut stray = Vec::new();
        loop {
            let mode_before = state.controller.supervisor().mode();
            let before = ALLOCS.load(Ordering::Relaxed);
            let ended = step(&model, &mut state, &mut ());
            let n = ALLOCS.load(Ordering::Relaxed) - before;
            steps += 1;
            if n > 0 {
                allocs += n;
                let switched = state.controller.supervisor().mode() != mode_before;
                // The arm's first step builds its touch memory's cell table: setup that
                // `State::new` leaves to the first sample (counted, not exempt from the goal).
                if switched || ended.is_some() || steps == 1 {
                    at_switches += n;
                } else if stray.len() < 5 {
                    stray.push(steps);
                }
            }
            if ended.is_some() {
                break;
            }
        }
        println!("{name}: {allocs} allocations in {steps} steps ({at_switches} at mode switches or the end)");
        total += allocs;
        assert!(
            stray.is_empty(),
            "{name}: allocations on steps that neither switched mode nor ended the run: {stray:?}"
        );
    }
    println!("all built-ins: {total} allocations after setup");
}
