//! Test support for the real-time hygiene of every FMU: zero heap allocations in
//! DoStep, Get* and Set* on values after initialization, with logging off.
//!
//! - [`Counting`]: a global allocator that forwards to the system allocator and counts
//!   allocations and reallocations. A test binary installs it with
//!   `#[global_allocator] static A: alloc_count::Counting = alloc_count::Counting;`
//!   (the one line each crate's test repeats; the allocator itself lives only here).
//! - [`allocations_of_steps`]: runs a model through the generic C functions of the FMI
//!   layer, as `fmi2DoStep`/`fmi3DoStep` and the typed Get/Set do (the exported
//!   functions of every FMU forward to exactly these), and returns the allocations
//!   counted during the steps after a warm-up.

use fmi_layer::ffi;
use fmi_layer::ffi::fmi3;
use fmi_layer::instance::{Instance, Logger, Sink};
use fmi_layer::types::Fmi3Boolean;
use fmi_layer::{Model, Status};
use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::CString;
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicU64, Ordering};

/// A counting global allocator (see the crate documentation).
pub struct Counting;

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

/// Allocations so far (of the whole process, when [`Counting`] is its allocator).
pub fn allocations() -> u64 {
    ALLOCATIONS.load(Ordering::Relaxed)
}

/// Which C ABI a run goes through.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Abi {
    Fmi2,
    Fmi3,
}

/// What a real-time master does: Boolean parameters set before initialization, then
/// per communication step of `h` the Real inputs set (each a square wave between its
/// two values, switching every `half` steps), one DoStep, and every listed Real,
/// Integer and Boolean variable read.
#[derive(Clone, Debug)]
pub struct Master<'a> {
    pub booleans: &'a [(&'a str, bool)],
    pub inputs: &'a [(&'a str, f64, f64)],
    pub reals: &'a [&'a str],
    pub integers: &'a [&'a str],
    pub bools: &'a [&'a str],
    pub h: f64,
    pub half: usize,
}

fn vr<M: Model>(name: &str) -> u32 {
    M::variables()
        .iter()
        .find(|v| v.name == name)
        .map(|v| v.vr)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

/// The model's GUID (instantiation token) at its built-in defaults (no resources).
fn guid<M: Model>() -> CString {
    let logger = Logger::new(Sink::Capture(Vec::new()), "token", false);
    let Ok(inst) = Instance::<M>::new(logger, None, None, None) else {
        panic!("instantiate")
    };
    CString::new(inst.guid()).expect("GUID")
}

/// The FMI 3 logMessage callback (never called with logging off and no warnings).
unsafe extern "C" fn quiet(
    _env: *mut std::ffi::c_void,
    _status: std::ffi::c_int,
    _category: *const std::ffi::c_char,
    _message: *const std::ffi::c_char,
) {
}

/// One instance as a master drives it: FMI 2 through the layer's `Instance` (what every
/// exported fmi2 function forwards to after its pointer checks: the engine's FMI 2 C
/// entry points take a variadic logger that Rust cannot define), FMI 3 through the
/// layer's generic C functions (those the exported fmi3 functions are).
enum Driven<M: Model> {
    Fmi2(Box<Instance<M>>),
    Fmi3(fmi_layer::types::Fmi2Component),
}

impl<M: Model> Driven<M> {
    fn new(abi: Abi) -> Self {
        let token = guid::<M>();
        match abi {
            Abi::Fmi2 => {
                let logger = Logger::new(Sink::Capture(Vec::new()), "count", false);
                let Ok(inst) = Instance::<M>::new(logger, None, None, None) else {
                    panic!("instantiate")
                };
                Driven::Fmi2(Box::new(inst))
            }
            // SAFETY: NUL-terminated strings, a valid callback, no intermediate variables.
            Abi::Fmi3 => Driven::Fmi3(unsafe {
                let c = fmi3::fmi3_instantiate_co_simulation::<M>(
                    c"count".as_ptr(),
                    token.as_ptr(),
                    null(),
                    0,
                    0,
                    0,
                    0,
                    null(),
                    0,
                    null_mut(),
                    Some(quiet),
                    null(),
                );
                assert!(!c.is_null(), "fmi3InstantiateCoSimulation");
                c
            }),
        }
    }
    fn set_bool(&mut self, r: u32, v: bool) -> Status {
        match self {
            Driven::Fmi2(i) => i.set(&[r], &[v]),
            // SAFETY: a live instance, one value.
            Driven::Fmi3(c) => unsafe {
                ffi::set_converted::<M, bool, Fmi3Boolean>(
                    *c,
                    &r,
                    1,
                    &Fmi3Boolean::from(v),
                    1,
                    fmi3::bool_of_fmi3,
                )
            },
        }
    }
    fn initialize(&mut self) -> Status {
        match self {
            Driven::Fmi2(i) => i
                .setup_experiment(None, 0.0, None)
                .worst(i.enter_initialization_mode())
                .worst(i.exit_initialization_mode()),
            // SAFETY: a live instance.
            Driven::Fmi3(c) => unsafe {
                fmi3::fmi3_enter_initialization_mode::<M>(*c, 0, 0.0, 0.0, 0, 0.0)
                    .worst(ffi::fmi2_exit_initialization_mode::<M>(*c))
            },
        }
    }
    fn set_real(&mut self, r: u32, v: f64) -> Status {
        match self {
            Driven::Fmi2(i) => i.set(&[r], &[v]),
            // SAFETY: a live instance, one value.
            Driven::Fmi3(c) => unsafe { ffi::set_values::<M, f64>(*c, &r, 1, &v, 1) },
        }
    }
    fn do_step(&mut self, t: f64, h: f64) -> Status {
        match self {
            Driven::Fmi2(i) => i.do_step(t, h),
            // SAFETY: a live instance, writable out-arguments.
            Driven::Fmi3(c) => unsafe {
                let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
                fmi3::fmi3_do_step::<M>(
                    *c,
                    t,
                    h,
                    1,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                )
            },
        }
    }
    fn get<T: fmi_layer::value::Value + Copy>(&mut self, r: &[u32], out: &mut [T]) -> Status {
        match self {
            Driven::Fmi2(i) => i.get(r, out),
            // SAFETY: a live instance, arrays of the lengths passed.
            Driven::Fmi3(c) => unsafe {
                ffi::get_values::<M, T>(*c, r.as_ptr(), r.len(), out.as_mut_ptr(), out.len())
            },
        }
    }
    fn get_bools(&mut self, r: &[u32], out: &mut [bool]) -> Status {
        match self {
            Driven::Fmi2(i) => i.get(r, out),
            // SAFETY: a live instance, arrays of the lengths passed.
            Driven::Fmi3(c) => unsafe {
                fmi3::fmi3_get_boolean::<M>(*c, r.as_ptr(), r.len(), out.as_mut_ptr(), out.len())
            },
        }
    }
}

impl<M: Model> Drop for Driven<M> {
    fn drop(&mut self) {
        if let Driven::Fmi3(c) = self {
            // SAFETY: the live instance, freed once.
            unsafe { ffi::fmi2_free_instance::<M>(*c) }
        }
    }
}

/// The heap allocations of `steps` communication steps of `master` through `abi`, after
/// `warmup` steps, with logging off and no resources (the built-in defaults). Panics
/// if a call fails (status above Warning).
pub fn allocations_of_steps<M: Model>(
    abi: Abi,
    master: &Master,
    warmup: usize,
    steps: usize,
) -> u64 {
    let ok = |s: Status, what: &str| assert!(s <= Status::Warning, "{what}: {s:?}");
    let names = |list: &[&str]| list.iter().map(|n| vr::<M>(n)).collect::<Vec<_>>();
    let (reals, integers, bools) = (
        names(master.reals),
        names(master.integers),
        names(master.bools),
    );
    let inputs: Vec<(u32, f64, f64)> = master
        .inputs
        .iter()
        .map(|&(n, lo, hi)| (vr::<M>(n), lo, hi))
        .collect();
    let mut yr = vec![0.0; reals.len()];
    let mut yi = vec![0i32; integers.len()];
    let mut yb = vec![false; bools.len()];
    let mut fmu = Driven::<M>::new(abi);
    for &(name, value) in master.booleans {
        ok(fmu.set_bool(vr::<M>(name), value), name);
    }
    ok(fmu.initialize(), "initialize");
    let h = master.h;
    let mut count = 0;
    for k in 0..warmup + steps {
        if k == warmup {
            count = allocations();
        }
        let high = (k / master.half.max(1)) % 2 == 1;
        for &(r, lo, hi) in &inputs {
            ok(fmu.set_real(r, if high { hi } else { lo }), "set");
        }
        ok(fmu.do_step(k as f64 * h, h), "do step");
        ok(fmu.get(&reals, &mut yr), "get reals");
        if !integers.is_empty() {
            ok(fmu.get(&integers, &mut yi), "get integers");
        }
        if !bools.is_empty() {
            ok(fmu.get_bools(&bools, &mut yb), "get booleans");
        }
        assert!(yr.iter().all(|v| v.is_finite()), "{yr:?}");
    }
    allocations() - count
}

/// [`allocations_of_steps`] through both ABIs, the numbers (FMI 2, FMI 3).
pub fn allocations_of_steps_both<M: Model>(
    master: &Master,
    warmup: usize,
    steps: usize,
) -> (u64, u64) {
    (
        allocations_of_steps::<M>(Abi::Fmi2, master, warmup, steps),
        allocations_of_steps::<M>(Abi::Fmi3, master, warmup, steps),
    )
}
