//! Zero heap allocations per communication step of the controller through both C ABIs
//! (`alloc_count`), logging off: set p_ref, p_ac and speed (square waves that step the
//! reference and the measurement), DoStep, get the command and the diagnostics, at
//! 10 ms (one sample per step) and 1 ms (a sample every tenth step), after a warm-up.
//! Answers the question whether the controller allocates per step: it does not.

use alloc_count::{allocations_of_steps_both, Master};
use boost_controller::model::BoostController;

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

#[test]
fn steps_do_not_allocate() {
    for (h, warmup, steps, half) in [(0.01, 100, 400, 100), (0.001, 500, 2000, 500)] {
        let m = Master {
            booleans: &[],
            inputs: &[
                ("p_ref", 150e3, 180e3),
                ("p_ac", 148e3, 176e3),
                ("speed", 2500.0, 3000.0),
            ],
            reals: &[
                "u_wg",
                "u_ff",
                "u_fb",
                "u_i",
                "Kp",
                "p_ref_filtered",
                "p_ref_excess",
            ],
            integers: &[],
            bools: &[],
            h,
            half,
        };
        assert_eq!(
            allocations_of_steps_both::<BoostController>(&m, warmup, steps),
            (0, 0),
            "h = {h}"
        );
    }
}
