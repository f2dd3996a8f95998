//! The FMI 3.0 C ABI of the engine, called as an importer calls it (the exported
//! `extern "C"` functions): the same results as the FMI 2.0 core bit for bit, start
//! values in Instantiated, `time`, nValues, NULL pointers, wrong states and types,
//! refusals, FMUstates (with the time) and corrupt bytes, exact directional and
//! adjoint derivatives, and independent instances on threads.

#[path = "../benches/common/standard.rs"]
#[allow(dead_code)] // the benches use the rest
mod standard;

use fmi_layer::instance::{Instance, Logger, Sink};
use fmi_layer::{Model, Status, FMI3_TIME_VALUE_REFERENCE};
use standard::{u_wg, U_LOW};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::Mutex;
use wastegate_engine::fmi3_exports::*;
use wastegate_engine::fmi3_me_exports::*;
use wastegate_engine::model::WastegateEngine;

/// What the FMU logged: (status, message).
struct Messages(Mutex<Vec<(c_int, String)>>);

/// `fmi3LogMessageCallback`: no varargs.
unsafe extern "C" fn log(env: *mut c_void, status: c_int, _cat: *const c_char, msg: *const c_char) {
    // SAFETY: `env` is the `Messages` of the instance (it outlives the instance) and
    // `msg` a NUL-terminated string for the duration of the call.
    let (m, text) = unsafe { (&*(env as *const Messages), CStr::from_ptr(msg)) };
    m.0.lock()
        .unwrap()
        .push((status, text.to_string_lossy().into_owned()));
}

fn vr(name: &str) -> u32 {
    WastegateEngine::variables()
        .iter()
        .find(|v| v.name == name)
        .map(|v| v.vr)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

/// The FMU's instantiation token (its GUID: the built-in parameter set, as without
/// resources).
fn token() -> CString {
    let logger = Logger::new(Sink::Capture(Vec::new()), "token", false);
    let Ok(inst) = Instance::<WastegateEngine>::new(logger, None, None, None) else {
        panic!("instantiate")
    };
    CString::new(inst.guid()).unwrap()
}

/// One FMI 3 instance and its log.
struct Fmu {
    c: *mut c_void,
    log: Box<Messages>,
}

impl Fmu {
    fn co_simulation() -> Fmu {
        Fmu::instantiate(false, false)
    }
    fn model_exchange() -> Fmu {
        Fmu::instantiate(true, false)
    }
    fn instantiate(me: bool, logging_on: bool) -> Fmu {
        let log = Box::new(Messages(Mutex::new(Vec::new())));
        let env = &*log as *const Messages as *mut c_void;
        let (name, token) = (c"engine", token());
        // SAFETY: valid strings, the callback and its environment outlive the instance.
        let c = unsafe {
            if me {
                fmi3InstantiateModelExchange(
                    name.as_ptr(),
                    token.as_ptr(),
                    null(),
                    0,
                    logging_on.into(),
                    env,
                    Some(log_cb()),
                )
            } else {
                fmi3InstantiateCoSimulation(
                    name.as_ptr(),
                    token.as_ptr(),
                    null(),
                    0,
                    logging_on.into(),
                    0,
                    0,
                    null(),
                    0,
                    env,
                    Some(log_cb()),
                    null(),
                )
            }
        };
        assert!(!c.is_null(), "{:?}", log.0.lock().unwrap());
        Fmu { c, log }
    }
    fn last(&self) -> String {
        self.log
            .0
            .lock()
            .unwrap()
            .last()
            .map(|m| m.1.clone())
            .unwrap_or_default()
    }
    fn enter_init(&self, start: f64) -> Status {
        // SAFETY: a live instance.
        unsafe { fmi3EnterInitializationMode(self.c, 0, 0.0, start, 0, 0.0) }
    }
    fn exit_init(&self) -> Status {
        // SAFETY: a live instance.
        unsafe { fmi3ExitInitializationMode(self.c) }
    }
    fn set(&self, vrs: &[u32], v: &[f64]) -> Status {
        // SAFETY: arrays of their lengths.
        unsafe { fmi3SetFloat64(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) }
    }
    fn get(&self, vrs: &[u32]) -> (Status, Vec<f64>) {
        let mut v = vec![0.0; vrs.len()];
        // SAFETY: arrays of their lengths.
        let s = unsafe { fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) };
        (s, v)
    }
    fn step(&self, t: f64, h: f64) -> (Status, f64) {
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
        // SAFETY: writable out-arguments.
        let s = unsafe {
            fmi3DoStep(
                self.c,
                t,
                h,
                0,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        assert!(!event && !terminate && !early, "no events, no early return");
        (s, last)
    }
}

fn log_cb() -> unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char) {
    log
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: the instance is live and freed once.
        unsafe { fmi3FreeInstance(self.c) }
    }
}

/// (status, p_ac bits) after each of `n` FMI 3 DoSteps of `h` on the standard
/// transient (always fmi3OK: envelope excursions are notices).
fn fmi3_run(n: usize, h: f64) -> Vec<(Status, u64)> {
    let f = Fmu::co_simulation();
    let (u, p) = (vr("u_wg"), vr("p_ac"));
    assert_eq!(f.enter_init(0.0), Status::Ok);
    assert_eq!(f.set(&[u], &[U_LOW]), Status::Ok);
    assert_eq!(f.exit_init(), Status::Ok);
    (0..n)
        .map(|k| {
            assert_eq!(f.set(&[u], &[u_wg(k, h)]), Status::Ok);
            let (s, last) = f.step(k as f64 * h, h);
            assert_eq!(s, Status::Ok, "{}", f.last());
            assert_eq!(last, (k as f64 * h) + h);
            (s, f.get(&[p]).1[0].to_bits())
        })
        .collect()
}

#[test]
fn fmi3_co_simulation_equals_the_fmi2_core_bit_for_bit() {
    let (n, h) = (500, 0.01);
    let logger = Logger::new(Sink::Capture(Vec::new()), "fmi2", false);
    let Ok(mut i) = Instance::<WastegateEngine>::new(logger, None, None, None) else {
        panic!("instantiate")
    };
    let (u, p) = (vr("u_wg"), vr("p_ac"));
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.set(&[u], &[U_LOW]), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let fmi2: Vec<(Status, u64)> = (0..n)
        .map(|k| {
            i.set(&[u], &[u_wg(k, h)]);
            let s = i.do_step(k as f64 * h, h);
            let mut y = [0.0];
            i.get(&[p], &mut y);
            (s, y[0].to_bits())
        })
        .collect();
    let fmi3 = fmi3_run(n, h);
    assert_eq!(fmi2, fmi3);
    assert!(fmi3[n - 1].1 != fmi3[0].1, "the transient moves p_ac");
}

#[test]
fn instances_on_threads_are_independent() {
    let alone = fmi3_run(300, 0.01);
    let runs: Vec<Vec<(Status, u64)>> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..3).map(|_| s.spawn(|| fmi3_run(300, 0.01))).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for r in runs {
        assert_eq!(r, alone);
    }
}

#[test]
fn get_in_instantiated_gives_start_values_and_time_is_readable_not_settable() {
    let f = Fmu::co_simulation();
    let (s, v) = f.get(&[vr("u_wg"), vr("throttle"), vr("speed")]);
    assert_eq!(
        (s, v),
        (Status::Ok, vec![30.0, 100.0, 2500.0]),
        "{}",
        f.last()
    );
    assert_eq!(f.enter_init(2.5), Status::Ok);
    assert_eq!(f.get(&[FMI3_TIME_VALUE_REFERENCE]), (Status::Ok, vec![2.5]));
    assert_eq!(f.exit_init(), Status::Ok);
    assert_eq!(f.step(2.5, 0.01), (Status::Ok, 2.51));
    let (s, t) = f.get(&[FMI3_TIME_VALUE_REFERENCE, vr("u_wg")]);
    assert_eq!((s, t[0]), (Status::Ok, 2.51));
    assert_eq!(f.set(&[FMI3_TIME_VALUE_REFERENCE], &[0.0]), Status::Error);
    assert!(f.last().contains("fmi3SetFloat64: time"), "{}", f.last());

    // An output has no start value: known after initialization only.
    let f = Fmu::co_simulation();
    assert_eq!(f.get(&[vr("p_ac")]).0, Status::Error);
    assert!(f.last().contains("no start value"), "{}", f.last());
}

#[test]
fn hostile_calls_get_an_error_and_a_message_never_a_crash() {
    let (u, p) = (vr("u_wg"), vr("p_ac"));
    let fresh = || {
        let f = Fmu::co_simulation();
        assert_eq!(f.enter_init(0.0), Status::Ok);
        assert_eq!(f.exit_init(), Status::Ok);
        f
    };
    // nValues must equal nValueReferences (every variable is a scalar)
    let f = fresh();
    let mut out = [0.0; 2];
    // SAFETY (all calls below): pointers NULL or valid for the lengths passed.
    let s = unsafe { fmi3GetFloat64(f.c, [p].as_ptr(), 1, out.as_mut_ptr(), 2) };
    assert_eq!(s, Status::Error);
    assert!(
        f.last()
            .contains("fmi3GetFloat64: 1 value references but 2 values"),
        "{}",
        f.last()
    );
    let f = fresh();
    let s = unsafe { fmi3SetFloat64(f.c, [u, u].as_ptr(), 2, [40.0].as_ptr(), 1) };
    assert_eq!(s, Status::Error);
    // NULL arrays, NULL instance, NULL out-arguments
    let f = fresh();
    assert_eq!(
        unsafe { fmi3GetFloat64(f.c, null(), 1, out.as_mut_ptr(), 1) },
        Status::Error
    );
    assert_eq!(
        unsafe { fmi3GetFloat64(null_mut(), [p].as_ptr(), 1, out.as_mut_ptr(), 1) },
        Status::Error
    );
    let f = fresh();
    let mut b = false;
    let s = unsafe { fmi3DoStep(f.c, 0.0, 0.01, 0, &mut b, null_mut(), &mut b, null_mut()) };
    assert_eq!(s, Status::Error);
    // wrong state, wrong type, unknown value reference
    let f = Fmu::co_simulation();
    assert_eq!(f.step(0.0, 0.01).0, Status::Error);
    assert!(
        f.last()
            .contains("fmi3DoStep: illegal call in state Instantiated"),
        "{}",
        f.last()
    );
    let f = fresh();
    let mut bools = [false];
    assert_eq!(
        unsafe { fmi3GetBoolean(f.c, [p].as_ptr(), 1, bools.as_mut_ptr(), 1) },
        Status::Error
    );
    assert!(f.last().contains("not a Boolean"), "{}", f.last());
    let f = fresh();
    assert_eq!(f.get(&[99_999]).0, Status::Error);
    assert!(
        f.last().contains("unknown value reference 99999"),
        "{}",
        f.last()
    );
    // value types the model has none of: fine for no value references, else an error
    let f = fresh();
    let mut x = [0f32];
    assert_eq!(
        unsafe { fmi3GetFloat32(f.c, null(), 0, x.as_mut_ptr(), 0) },
        Status::Ok
    );
    assert_eq!(
        unsafe { fmi3GetFloat32(f.c, [p].as_ptr(), 1, x.as_mut_ptr(), 1) },
        Status::Error
    );
    assert!(f.last().contains("no Float32 variables"), "{}", f.last());
    // what is not provided: fmi3Error with the reason
    let f = fresh();
    assert_eq!(unsafe { fmi3EnterEventMode(f.c) }, Status::Error);
    let f = fresh();
    assert_eq!(
        unsafe { fmi3GetClock(f.c, [p].as_ptr(), 1, bools.as_mut_ptr()) },
        Status::Error
    );
    assert!(f.last().contains("no clocks"), "{}", f.last());
    let f = fresh();
    assert_eq!(unsafe { fmi3EnterConfigurationMode(f.c) }, Status::Error);
    // after an error only Reset (and FreeInstance) bring it back
    assert_eq!(f.get(&[p]).0, Status::Error);
    assert_eq!(unsafe { fmi3Reset(f.c) }, Status::Ok);
    assert_eq!(f.get(&[u]), (Status::Ok, vec![30.0]));
}

#[test]
fn instantiate_refuses_what_is_not_provided() {
    let log = Messages(Mutex::new(Vec::new()));
    let env = &log as *const Messages as *mut c_void;
    let token = token();
    let name = c"engine";
    // SAFETY (all calls): valid strings and callback.
    let cs = |event_mode: u8, n_required: usize, token: &CStr, cb| unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            c"/nonexistent/resources/".as_ptr(),
            0,
            0,
            event_mode,
            1,
            [0u32].as_ptr(),
            n_required,
            env,
            cb,
            null(),
        )
    };
    assert!(cs(1, 0, &token, Some(log_cb())).is_null(), "eventModeUsed");
    assert!(log
        .0
        .lock()
        .unwrap()
        .last()
        .unwrap()
        .1
        .contains("eventModeUsed"));
    assert!(
        cs(0, 1, &token, Some(log_cb())).is_null(),
        "intermediate variables"
    );
    assert!(cs(0, 0, c"{wrong}", Some(log_cb())).is_null(), "token");
    assert!(cs(0, 0, &token, None).is_null(), "no logMessage");
    // SAFETY: valid strings and callback.
    let unnamed = unsafe {
        fmi3InstantiateCoSimulation(
            c"".as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            0,
            0,
            null(),
            0,
            env,
            Some(log_cb()),
            null(),
        )
    };
    assert!(unnamed.is_null());
    let last = log.0.lock().unwrap().last().unwrap().1.clone();
    assert_eq!(last, "fmi3Instantiate: instanceName is empty");
    let se = unsafe {
        fmi3InstantiateScheduledExecution(
            name.as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            env,
            Some(log_cb()),
            null(),
            null(),
            null(),
        )
    };
    assert!(se.is_null());
    // earlyReturnAllowed and a resource path that does not exist (as fmpy passes it)
    let c = cs(0, 0, &token, Some(log_cb()));
    assert!(!c.is_null());
    unsafe { fmi3FreeInstance(c) };
    let version = unsafe { CStr::from_ptr(fmi3GetVersion()) };
    assert_eq!(version.to_str(), Ok("3.0"));
}

#[test]
fn fmu_states_carry_the_time_and_corrupt_bytes_are_refused() {
    let f = Fmu::co_simulation();
    let (u, p) = (vr("u_wg"), vr("p_ac"));
    assert_eq!(f.enter_init(0.0), Status::Ok);
    assert_eq!(f.exit_init(), Status::Ok);
    for k in 0..10 {
        f.step(k as f64 * 0.01, 0.01);
    }
    let mut state = null_mut();
    // SAFETY (all calls): a live instance, FMUstates of it, buffers of their sizes.
    assert_eq!(unsafe { fmi3GetFMUState(f.c, &mut state) }, Status::Ok);
    let mut size = 0;
    assert_eq!(
        unsafe { fmi3SerializedFMUStateSize(f.c, state, &mut size) },
        Status::Ok
    );
    let mut bytes = vec![0u8; size];
    assert_eq!(
        unsafe { fmi3SerializeFMUState(f.c, state, bytes.as_mut_ptr().cast(), size) },
        Status::Ok
    );
    assert_eq!(unsafe { fmi3FreeFMUState(f.c, &mut state) }, Status::Ok);
    assert!(state.is_null(), "fmi3FreeFMUState sets the pointer to NULL");
    f.set(&[u], &[60.0]);
    let later: Vec<f64> = (10..20)
        .map(|k| {
            f.step(k as f64 * 0.01, 0.01);
            f.get(&[p]).1[0]
        })
        .collect();

    let g = Fmu::co_simulation();
    let mut restored = null_mut();
    assert_eq!(
        unsafe { fmi3DeserializeFMUState(g.c, bytes.as_ptr().cast(), size, &mut restored) },
        Status::Ok
    );
    assert_eq!(unsafe { fmi3SetFMUState(g.c, restored) }, Status::Ok);
    assert_eq!(
        g.get(&[FMI3_TIME_VALUE_REFERENCE]).1[0].to_bits(),
        (0..10).fold(0.0, |t: f64, _| t + 0.01).to_bits()
    );
    g.set(&[u], &[60.0]);
    let again: Vec<f64> = (10..20)
        .map(|k| {
            g.step(k as f64 * 0.01, 0.01);
            g.get(&[p]).1[0]
        })
        .collect();
    assert!(later
        .iter()
        .zip(&again)
        .all(|(a, b)| a.to_bits() == b.to_bits()));

    for i in [0, size / 2, size - 1] {
        let mut bad = bytes.clone();
        bad[i] ^= 0x55;
        let h = Fmu::co_simulation();
        let mut s = null_mut();
        assert_eq!(
            unsafe { fmi3DeserializeFMUState(h.c, bad.as_ptr().cast(), size, &mut s) },
            Status::Error
        );
        assert!(s.is_null());
    }
    let h = Fmu::co_simulation();
    let mut s = null_mut();
    assert_eq!(
        unsafe { fmi3DeserializeFMUState(h.c, bytes.as_ptr().cast(), size - 3, &mut s) },
        Status::Error
    );
    assert_eq!(
        unsafe { fmi3SetFMUState(h.c, 0x1234 as *mut c_void) },
        Status::Error,
        "a foreign pointer"
    );
}

/// The Jacobian of `unknowns` by `knowns`, one directional derivative per known.
fn jacobian(f: &Fmu, unknowns: &[u32], knowns: &[u32]) -> Vec<Vec<f64>> {
    let mut cols = Vec::new();
    for &k in knowns {
        let mut col = vec![0.0; unknowns.len()];
        // SAFETY: arrays of their lengths.
        let s = unsafe {
            fmi3GetDirectionalDerivative(
                f.c,
                unknowns.as_ptr(),
                unknowns.len(),
                [k].as_ptr(),
                1,
                [1.0].as_ptr(),
                1,
                col.as_mut_ptr(),
                col.len(),
            )
        };
        assert_eq!(s, Status::Ok, "{}", f.last());
        cols.push(col);
    }
    cols
}

/// `fmi3GetAdjointDerivative` with `seed` equals Jᵀ·seed of the directional columns.
/// With `mismatch`, then check that a wrong nSeed is refused (the instance is in the
/// Error state afterwards).
fn check_adjoint(f: &Fmu, unknowns: &[u32], knowns: &[u32], cols: &[Vec<f64>], mismatch: bool) {
    let seed: Vec<f64> = (0..unknowns.len()).map(|i| 1.0 + i as f64 * 0.37).collect();
    let mut out = vec![0.0; knowns.len()];
    // SAFETY: arrays of their lengths.
    let s = unsafe {
        fmi3GetAdjointDerivative(
            f.c,
            unknowns.as_ptr(),
            unknowns.len(),
            knowns.as_ptr(),
            knowns.len(),
            seed.as_ptr(),
            seed.len(),
            out.as_mut_ptr(),
            out.len(),
        )
    };
    assert_eq!(s, Status::Ok, "{}", f.last());
    for (j, col) in cols.iter().enumerate() {
        let jt_v: f64 = col.iter().zip(&seed).map(|(a, b)| a * b).sum();
        assert!(
            (out[j] - jt_v).abs() <= 1e-12 * jt_v.abs().max(1.0),
            "{j}: {} vs {jt_v}",
            out[j]
        );
    }
    if !mismatch {
        return;
    }
    // nSeed must be nUnknowns
    let s = unsafe {
        fmi3GetAdjointDerivative(
            f.c,
            unknowns.as_ptr(),
            unknowns.len(),
            knowns.as_ptr(),
            knowns.len(),
            seed.as_ptr(),
            seed.len() - 1,
            out.as_mut_ptr(),
            out.len(),
        )
    };
    assert_eq!(s, Status::Error);
}

#[test]
fn directional_and_adjoint_derivatives_agree_and_match_finite_differences() {
    let me = WastegateEngine::model_exchange().unwrap();
    let states: Vec<u32> = me.states.iter().map(|s| vr(s.state)).collect();
    let derivatives: Vec<u32> = me.states.iter().map(|s| vr(s.derivative)).collect();
    let inputs = [vr("u_wg"), vr("throttle"), vr("speed")];
    let outputs = [vr("p_ac"), vr("p_im")];

    // Co-Simulation: outputs and derivatives by inputs and states.
    let f = Fmu::co_simulation();
    assert_eq!(f.enter_init(0.0), Status::Ok);
    assert_eq!(f.exit_init(), Status::Ok);
    f.step(0.0, 0.01);
    let unknowns: Vec<u32> = outputs.iter().chain(&derivatives).copied().collect();
    let knowns: Vec<u32> = inputs.iter().chain(&states).copied().collect();
    let cols = jacobian(&f, &unknowns, &knowns);
    check_adjoint(&f, &unknowns, &knowns, &cols, true);

    // Model Exchange: the same, and against central differences of the derivatives.
    let f = Fmu::model_exchange();
    assert_eq!(f.enter_init(0.0), Status::Ok);
    assert_eq!(f.exit_init(), Status::Ok);
    assert_eq!(unsafe { fmi3EnterContinuousTimeMode(f.c) }, Status::Ok);
    let n = states.len();
    let mut nx = 0;
    assert_eq!(
        unsafe { fmi3GetNumberOfContinuousStates(f.c, &mut nx) },
        Status::Ok
    );
    assert_eq!(nx, n);
    let mut x = vec![0.0; n];
    assert_eq!(
        unsafe { fmi3GetContinuousStates(f.c, x.as_mut_ptr(), n) },
        Status::Ok
    );
    let cols = jacobian(&f, &derivatives, &states);
    check_adjoint(&f, &derivatives, &states, &cols, false);
    let dx_at = |x: &[f64]| {
        let mut dx = vec![0.0; n];
        assert_eq!(
            unsafe { fmi3SetContinuousStates(f.c, x.as_ptr(), n) },
            Status::Ok,
            "{}",
            f.last()
        );
        assert_eq!(
            unsafe { fmi3GetContinuousStateDerivatives(f.c, dx.as_mut_ptr(), n) },
            Status::Ok
        );
        dx
    };
    let mut worst: f64 = 0.0;
    for j in 0..n {
        let d = 1e-6 * x[j].abs().max(1.0);
        let (mut up, mut down) = (x.clone(), x.clone());
        up[j] += d;
        down[j] -= d;
        let (a, b) = (dx_at(&up), dx_at(&down));
        for i in 0..n {
            let fd = (a[i] - b[i]) / (2.0 * d);
            let scale: f64 = cols[j]
                .iter()
                .chain(std::iter::once(&fd))
                .map(|v| v.abs())
                .fold(1e-3, f64::max);
            worst = worst.max((fd - cols[j][i]).abs() / scale);
        }
    }
    assert!(
        worst < 1e-4,
        "directional derivative vs central difference: {worst:e}"
    );
}

/// Every message of an FMI 3.0 instance names FMI 3.0 functions, whatever logs it (the
/// layer, the model, a notice, an error), with every category on.
#[test]
fn fmi3_messages_name_no_fmi2_function() {
    let f = Fmu::instantiate(false, true);
    let (u, speed) = (vr("u_wg"), vr("speed"));
    // SAFETY: a live instance; the experiment's tolerance is defined.
    let s = unsafe { fmi3EnterInitializationMode(f.c, 1, 1e-6, 0.0, 0, 0.0) };
    assert_eq!(s, Status::Ok);
    assert_eq!(f.set(&[u], &[150.0]), Status::Ok, "clamped, a notice");
    assert_eq!(f.exit_init(), Status::Ok);
    assert_eq!(f.set(&[speed], &[1000.0]), Status::Ok);
    assert_eq!(
        f.step(0.0, 0.01).0,
        Status::Ok,
        "outside the envelope, a notice"
    );
    assert_eq!(f.exit_init(), Status::Error, "illegal in step mode");
    let messages = f.log.0.lock().unwrap().clone();
    for needle in [
        "integrator tolerance",
        "clamped to 100",
        "outside the valid envelope",
        "fmi3ExitInitializationMode",
    ] {
        assert!(
            messages.iter().any(|m| m.1.contains(needle)),
            "{needle}: {messages:?}"
        );
    }
    let fmi2: Vec<_> = messages.iter().filter(|m| m.1.contains("fmi2")).collect();
    assert!(fmi2.is_empty(), "{fmi2:?}");
}
