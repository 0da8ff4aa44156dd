//! Measuring at the edges: a counting global allocator, a wall-clock
//! meter for the replanning scenario and the one percentile definition of
//! every reported figure. Not a pure core: the clock and the `unsafe`
//! allocator live here, behind the `harness` feature, so that `plan` never
//! touches them (ARCHITECTURE.md, "Pure cores"). The binary, the
//! benchmarks and the allocation test use it.
//!
//! A binary or test opts in with
//! `#[global_allocator] static A: CountingAllocator = CountingAllocator;`.
//! Counts are per thread, so a test harness's other threads do not show up
//! in a measurement; the cost is one thread-local add per allocation.
#![expect(
    unsafe_code,
    reason = "GlobalAlloc is an unsafe trait; every call is forwarded unchanged to System"
)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::time::Instant;

thread_local! {
    // const-initialised and without a destructor: touching it never allocates.
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn note() {
    // `try_with` fails only while the thread is being torn down.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

/// Heap allocations (including reallocations) made so far on this thread
/// while [`CountingAllocator`] is the global allocator; 0 otherwise.
pub fn allocations_on_this_thread() -> u64 {
    ALLOCATIONS.try_with(Cell::get).unwrap_or(0)
}

/// Counts allocations, then defers to the system allocator.
#[derive(Debug, Clone, Copy, Default)]
pub struct CountingAllocator;

// SAFETY: every call is forwarded unchanged to `System`, which upholds the
// `GlobalAlloc` contract; the counter has no effect on the memory returned.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: the caller's layout contract is passed on unchanged.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: the caller's layout contract is passed on unchanged.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        // SAFETY: `ptr` came from `System` with `layout`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// What one measurement returned.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measured {
    /// Wall time of the closure, milliseconds.
    pub elapsed_ms: f64,
    /// Heap allocations during the closure (0 when the meter cannot count).
    pub allocations: u64,
}

/// Times closures: the benchmark driver (`bench::scenario`) decides what
/// runs inside each measurement, the meter how it is measured.
pub trait Meter {
    /// Runs `work` once and says what it took.
    fn measure<R>(&mut self, work: impl FnOnce() -> R) -> (R, Measured);
}

/// Wall-clock meter with this thread's allocation count.
#[derive(Debug, Default)]
pub struct ClockMeter;

impl Meter for ClockMeter {
    fn measure<R>(&mut self, work: impl FnOnce() -> R) -> (R, Measured) {
        let before = allocations_on_this_thread();
        let t0 = Instant::now();
        let out = work();
        let elapsed_ms = t0.elapsed().as_secs_f64() * 1e3;
        let allocations = allocations_on_this_thread() - before;
        (
            out,
            Measured {
                elapsed_ms,
                allocations,
            },
        )
    }
}

/// Nearest-rank percentile of ascending `sorted` samples: the smallest
/// sample with at least a fraction `q` of all samples at or below it,
/// `sorted[ceil(q * n) - 1]` (`q` is clamped to `[0, 1]`, and `q = 0` gives
/// the minimum). Every figure slipnav reports as p50 or p99 is this one, so
/// that figures compare. `None` without samples.
pub fn nearest_rank(sorted: &[f64], q: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    // A NaN q casts to 0 and lands on the minimum.
    let rank = (q.clamp(0.0, 1.0) * n as f64).ceil() as usize;
    sorted.get(rank.clamp(1, n) - 1).copied()
}
