//! No heap allocation on the per-sample path: a counting global allocator watches
//! `Tracker::step` on scenarios with obstacles (static and moving) after set-up.

#![expect(
    unsafe_code,
    reason = "a global allocator that counts allocations must implement the unsafe GlobalAlloc trait"
)]
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static COUNT: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // Only the test's own thread is watched: the test harness's threads may allocate meanwhile.
    // (A `const` thread-local `Cell` needs no allocation and no destructor.)
    static ARMED: Cell<bool> = const { Cell::new(false) };
}

fn armed() -> bool {
    ARMED.try_with(Cell::get).unwrap_or(false)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if armed() {
            COUNT.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if armed() {
            COUNT.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_per_run(name: &str, variant: &str) -> (usize, usize) {
    let file = elude::suite::builtin(name).unwrap();
    let built = file.resolve(Some(variant)).unwrap().build().unwrap();
    let monitor = built.scene.monitor(&built.problem.chain).unwrap();
    let mut t = elude::tracker::Tracker::new(
        built.problem,
        built.settings,
        built.path,
        built.dt,
        &built.q0,
        built.rotation,
    )
    .unwrap();
    if let Some(m) = monitor {
        t = t.with_monitor(Box::new(m));
    }
    let mut steps = 0;
    COUNT.store(0, Ordering::SeqCst);
    ARMED.with(|a| a.set(true));
    while t.step().is_some() {
        steps += 1;
    }
    ARMED.with(|a| a.set(false));
    (COUNT.load(Ordering::SeqCst), steps)
}

#[test]
fn tracking_with_obstacles_allocates_nothing_per_sample() {
    // One test function: the counter is global, tests in one binary would share it.
    for (name, variant) in [
        ("s61_euclid_limited", "avoid"),
        ("s61_euclid_limited", "reuse"),
        ("s61_euclid_limited", "predict"),
        ("s61_euclid_limited", "fast"),
        ("s622_superquadric_rect_limited", "avoid"),
        ("s621_pseudo_circle_internal", "avoid"),
        ("s64_moving_linear", "avoid"),
        ("s64_moving_linear", "inversion_free"),
    ] {
        let (allocs, steps) = allocations_per_run(name, variant);
        assert!(steps >= 3000);
        assert_eq!(allocs, 0, "{name}/{variant}: {allocs} allocations over {steps} samples");
    }
}
