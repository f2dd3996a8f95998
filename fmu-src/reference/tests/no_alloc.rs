//! Zero heap allocations per communication step of the reference through both C ABIs
//! (`alloc_count`), logging off: DoStep and get p_ref and speed (its parameters are
//! fixed: it has nothing to set after initialization), at 10 ms and 1 ms, across the
//! default schedule's step, after a warm-up.

use alloc_count::{allocations_of_steps_both, Master};
use boost_reference::model::BoostReference;

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

#[test]
fn steps_do_not_allocate() {
    for (h, warmup, steps) in [(0.01, 100, 1000), (0.001, 500, 5000)] {
        let m = Master {
            booleans: &[],
            inputs: &[],
            reals: &["p_ref", "speed"],
            integers: &[],
            bools: &[],
            h,
            half: 1,
        };
        assert_eq!(
            allocations_of_steps_both::<BoostReference>(&m, warmup, steps),
            (0, 0),
            "h = {h}"
        );
    }
}
