//! Zero heap allocations per communication step in steady operation, in both solver
//! modes and through both C ABIs (the FMI layer's generic functions that fmi2DoStep,
//! fmi3DoStep and the typed Get/Set forward to; `alloc_count`): set u_wg, DoStep, get
//! the outputs, `solver_evaluations` and `fixed_cost_solver`, as a real-time master
//! does, on a square wave of u_wg between 30 % and 45 % at WOT, 2500 rpm (inside the
//! valid envelope, so no notice is due; a step outside it formats its once-per-excursion
//! notice), at 10 ms and 1 ms, after a warm-up, logging off.

use alloc_count::{allocations, allocations_of_steps, allocations_of_steps_both, Abi, Master};
use fmi_layer::instance::{Instance, Logger, Sink};
use wastegate_engine::model::WastegateEngine;

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

fn master(fixed_cost: bool, h: f64, half: usize) -> Master<'static> {
    Master {
        booleans: if fixed_cost {
            &[("fixed_cost_solver", true)]
        } else {
            &[]
        },
        inputs: &[("u_wg", 30.0, 45.0)],
        reals: &["p_ac", "x_wg", "p_wg", "p_im", "omega_tc", "Tq_e"],
        integers: &["solver_evaluations"],
        bools: &["fixed_cost_solver"],
        h,
        half,
    }
}

#[test]
fn steps_do_not_allocate_in_either_mode_or_abi() {
    the_counter_counts();
    for fixed_cost in [false, true] {
        // 10 ms: 4 s of the square wave (two u_wg steps) after 1 s; 1 ms: 2 s after 0.5 s.
        let m = master(fixed_cost, 0.01, 200);
        assert_eq!(
            allocations_of_steps_both::<WastegateEngine>(&m, 100, 400),
            (0, 0),
            "10 ms, fixed_cost_solver = {fixed_cost}"
        );
        let m = master(fixed_cost, 0.001, 1000);
        assert_eq!(
            allocations_of_steps_both::<WastegateEngine>(&m, 500, 2000),
            (0, 0),
            "1 ms, fixed_cost_solver = {fixed_cost}"
        );
    }
}

/// The counter counts: instantiation allocates, and so does a run whose envelope
/// notice formats a message (a speed square wave to 6500 rpm, above the valid 6000).
/// (Called from the one test: the counter is the process's, so no other test may run
/// beside a count.)
fn the_counter_counts() {
    let before = allocations();
    let logger = Logger::new(Sink::Capture(Vec::new()), "alloc", false);
    let inst = Instance::<WastegateEngine>::new(logger, None, None, None);
    assert!(inst.is_ok() && allocations() > before);
    let m = Master {
        inputs: &[("speed", 2500.0, 6500.0)],
        ..master(false, 0.01, 200)
    };
    assert!(allocations_of_steps::<WastegateEngine>(Abi::Fmi2, &m, 100, 400) > 0);
}
