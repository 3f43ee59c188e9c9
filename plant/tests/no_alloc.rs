//! The plant step allocates nothing: counted with a global allocator wrapper.

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use plant::aircraft::Aircraft;
use plant::controls::Controls;
use plant::dynamics::{Initial, Plant};
use plant::surface::{Runway, Surface};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    // Only the test's own thread is counted: the harness may allocate on others.
    static COUNTING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

// SAFETY: forwards to the system allocator, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn stepping_the_plant_does_not_allocate() {
    for name in ["sgs_1_34", "weick_tailwheel", "boeing_747_100"] {
        let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join(format!("../configs/aircraft/{name}.toml"));
        let ac = Aircraft::load(&p).unwrap();
        let ic = Initial {
            heading_rad: 0.1,
            settle_pitch: false,
            ..Initial::rolling(20.0)
        };
        let mut plant = Plant::new(&ac, &ic, &Runway::of(Surface::Dry)).unwrap();
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        COUNTING.with(|c| c.set(true));
        for k in 0..2000 {
            plant.set_controls(Controls {
                rudder_rad: 0.01 * (k as f64 * 0.01).sin(),
                ..Controls::default()
            });
            plant.step(0.001);
            std::hint::black_box(plant.wheel_outputs());
        }
        COUNTING.with(|c| c.set(false));
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert_eq!(
            after,
            before,
            "{name}: {} allocations in 2000 steps",
            after - before
        );
    }
}
