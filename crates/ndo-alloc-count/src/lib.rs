//! A global allocator that counts each thread's heap allocations.
//!
//! ndo's tests prove that an observer step allocates nothing by counting the
//! allocations a piece of code makes. A process-wide count would also see
//! whatever other threads allocate meanwhile (the test harness runs tests
//! and prints results on threads of its own), so the count is kept per
//! thread: code running on the calling thread is all it sees.
//!
//! ```ignore
//! ndo_alloc_count::install!();
//!
//! let n = ndo_alloc_count::allocations_of(|| { /* code under test */ });
//! assert_eq!(n, 0);
//! ```

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    // A `const` initialiser and a type without a destructor: reading it
    // never allocates and never registers a destructor, so the allocator
    // can use it without recursing.
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

/// Forwards every call to the system allocator and counts allocations,
/// reallocations and zeroed allocations on the calling thread.
#[derive(Debug, Clone, Copy, Default)]
pub struct CountingAllocator;

#[inline]
fn count_one() {
    // After the thread's locals are torn down there is nothing to count.
    let _ = COUNT.try_with(|c| c.set(c.get().saturating_add(1)));
}

// SAFETY: every method forwards to `System` with the caller's arguments
// unchanged; counting touches only a thread-local `Cell`, which cannot fail,
// allocate or unwind.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count_one();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// How many allocations the calling thread has made so far (0 unless
/// [`CountingAllocator`] is the global allocator).
pub fn allocations() -> u64 {
    COUNT.try_with(Cell::get).unwrap_or(0)
}

/// Runs `f` and returns its result with the number of allocations it made on
/// the calling thread.
pub fn allocations_in<R>(f: impl FnOnce() -> R) -> (R, u64) {
    let before = allocations();
    let out = f();
    (out, allocations() - before)
}

/// The number of allocations `f` makes on the calling thread: what a
/// no-allocation test asserts to be 0.
pub fn allocations_of(f: impl FnOnce()) -> u64 {
    allocations_in(f).1
}

/// Installs [`CountingAllocator`] as the global allocator of the binary (a
/// test, an example, a benchmark) it is written in, at module level. A
/// binary has one global allocator, so each binary that counts says this
/// once; without it [`allocations`] stays 0.
#[macro_export]
macro_rules! install {
    () => {
        #[global_allocator]
        static NDO_ALLOC_COUNT: $crate::CountingAllocator = $crate::CountingAllocator;
    };
}
