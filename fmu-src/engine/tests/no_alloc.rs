//! Zero heap allocations per fmi2DoStep in steady operation: a counting global
//! allocator around the FMU's entry layer (`Instance<WastegateEngine>`, what every
//! exported C function forwards to), on a square wave of u_wg between 30 % and 45 %
//! at WOT, 2500 rpm (inside the validated envelope, so no warning is due; the
//! standard transient's 60 % takes p_im above 200 kPa, whose once-per-excursion
//! warning formats a message), at 10 ms and 1 ms (set u_wg, doStep, get p_ac, as a
//! master does), after a warm-up.

use fmi_layer::instance::{Instance, Logger, Sink};
use fmi_layer::{Model, Status};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};
use wastegate_engine::model::WastegateEngine;

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn vr(name: &str) -> u32 {
    WastegateEngine::variables()
        .iter()
        .find(|v| v.name == name)
        .map(|v| v.vr)
        .expect("variable")
}

/// Allocations during `steps` DoSteps of `h` after `warmup` steps; u_wg alternates
/// 30 / 45 % every `half` steps.
fn allocations(h: f64, warmup: usize, steps: usize, half: usize) -> u64 {
    let logger = Logger::new(Sink::Capture(Vec::new()), "alloc", false);
    let Ok(mut inst) = Instance::<WastegateEngine>::new(logger, None, None, None) else {
        panic!("instantiate")
    };
    let (u, p) = (vr("u_wg"), vr("p_ac"));
    assert_eq!(inst.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(inst.set(&[u], &[30.0]), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    let mut y = [0.0];
    let mut count = 0;
    for k in 0..warmup + steps {
        if k == warmup {
            count = ALLOCATIONS.load(Ordering::Relaxed);
        }
        let duty = if (k / half).is_multiple_of(2) {
            30.0
        } else {
            45.0
        };
        assert_eq!(inst.set(&[u], &[duty]), Status::Ok);
        assert_eq!(inst.do_step(k as f64 * h, h), Status::Ok);
        assert_eq!(inst.get(&[p], &mut y), Status::Ok);
        assert!(y[0] > 1e5);
    }
    ALLOCATIONS.load(Ordering::Relaxed) - count
}

#[test]
fn do_step_does_not_allocate() {
    // 10 ms: 4 s of the square wave (two u_wg steps) after 1 s; 1 ms likewise.
    assert_eq!(allocations(0.01, 100, 400, 200), 0);
    assert_eq!(allocations(0.001, 1000, 4000, 2000), 0);
    // The counter counts: instantiation allocates.
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let logger = Logger::new(Sink::Capture(Vec::new()), "alloc", false);
    let inst = Instance::<WastegateEngine>::new(logger, None, None, None);
    assert!(inst.is_ok() && ALLOCATIONS.load(Ordering::Relaxed) > before);
}
