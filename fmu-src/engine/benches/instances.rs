//! Instance scaling: the cost of one fmi2DoStep per instance with 1, 10 and 100
//! instances stepped round-robin (as a master with many engines would), and the
//! memory per instance (the `Instance<WastegateEngine>` value plus its heap, counted
//! by a global allocator). Standard transient at 10 ms, each instance 10 s
//! (1 instance: 100 s), default tolerance; best of 3 by wall time.
//!
//! Run: `cargo bench -p wastegate-engine --bench instances`.

#[path = "common/standard.rs"]
mod standard;

use fmi_layer::instance::{Instance, Logger, Sink};
use fmi_layer::{Model, Status};
use standard::{u_wg, T_END, U_LOW};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicIsize, Ordering};
use std::time::Instant;
use wastegate_engine::model::WastegateEngine;

/// Live heap bytes.
static LIVE: AtomicIsize = AtomicIsize::new(0);

struct Counting;

// SAFETY: forwards to the system allocator; only counts the live bytes.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LIVE.fetch_add(layout.size() as isize, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size() as isize, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const H: f64 = 0.01;
const REPEATS: usize = 3;

fn vr(name: &str) -> u32 {
    WastegateEngine::variables()
        .iter()
        .find(|v| v.name == name)
        .map(|v| v.vr)
        .expect("variable")
}

fn initialized() -> Box<Instance<WastegateEngine>> {
    let logger = Logger::new(Sink::Capture(Vec::new()), "bench", false);
    let Ok(mut inst) = Instance::<WastegateEngine>::new(logger, None, None, None) else {
        panic!("instantiate")
    };
    assert_eq!(inst.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(inst.set(&[vr("u_wg")], &[U_LOW]), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    Box::new(inst)
}

/// Wall seconds per DoStep with `n` instances, `steps` steps each.
fn per_step(n: usize, steps: usize) -> f64 {
    let (u, p) = (vr("u_wg"), vr("p_ac"));
    let mut insts: Vec<_> = (0..n).map(|_| initialized()).collect();
    let mut y = [0.0];
    let start = Instant::now();
    for k in 0..steps {
        for inst in insts.iter_mut() {
            inst.set(&[u], &[u_wg(k, H)]);
            let s = inst.do_step(k as f64 * H, H);
            assert!(s <= Status::Warning);
            inst.get(&[p], &mut y);
        }
    }
    start.elapsed().as_secs_f64() / (n * steps) as f64
}

fn main() {
    let live0 = LIVE.load(Ordering::Relaxed);
    let one = initialized();
    let heap = LIVE.load(Ordering::Relaxed) - live0;
    let value = std::mem::size_of::<Instance<WastegateEngine>>();
    println!(
        "memory per instance: {value} B value + {heap} B heap = {:.1} kB (initialized)",
        (value as f64 + heap as f64) / 1e3
    );
    drop(one);
    println!("10 ms DoSteps round-robin over n instances (standard transient), best of {REPEATS}");
    println!(
        "{:>10} {:>12} {:>12}",
        "instances", "us/DoStep", "RTF/instance"
    );
    let full = (T_END / H).round() as usize;
    for (n, steps) in [(1, full), (10, full / 10), (100, full / 10)] {
        let best = (0..REPEATS)
            .map(|_| per_step(n, steps))
            .fold(f64::INFINITY, f64::min);
        println!("{n:>10} {:>12.2} {:>11.0}x", best * 1e6, H / best);
    }
}
