//! Cost of one fmi2DoStep through the FMU's own entry layer.
//!
//! Drives `fmi_layer::instance::Instance<WastegateEngine>` — the safe API every exported
//! C function forwards to (state machine, value checks, the model's step with its
//! rollback copy, outputs, envelope check) — on the standard transient: throttle
//! 100 %, 2500 rpm, u_wg square wave 30 % / 60 % with a 4 s period (30 % first),
//! 100 s, starting at the steady state for u_wg = 30 %. Per communication step it
//! sets u_wg, steps and reads p_ac, as a master would. Reports the real-time factor
//! and the cost per DoStep at 10 ms and 1 ms communication steps, default tolerance.
//!
//! Run: `cargo bench -p wastegate-engine --bench fmu_step`.
//!
//! Instruction counts (stable on a shared machine): `--single H T [RTOL]` runs one
//! pass of T seconds at communication step H (tolerance RTOL, default the FMU's)
//! and prints p_ac; with valgrind,
//! `valgrind --tool=callgrind <bench binary> --single 0.01 100` minus the same with
//! T = 0 (instantiation and initialization only), divided by T/H, is the cost per
//! DoStep (script: `fmu-src/engine/benches/callgrind.sh`). With `--fmi3` the pass
//! goes through the exported FMI 3.0 functions instead (fmi3InstantiateCoSimulation,
//! fmi3SetFloat64, fmi3DoStep, fmi3GetFloat64): the same core under the other ABI
//! (`callgrind.sh --fmi3`). With `--fixed` the FMU runs its fixed-cost solver
//! (`fixed_cost_solver = true`, set before initialization; `callgrind.sh --fixed`).

#[path = "common/standard.rs"]
mod standard;

use fmi_layer::instance::{Instance, Logger, Sink};
use fmi_layer::{Model, Status};
use standard::{u_wg, T_END, U_LOW};
use std::time::Instant;
use wastegate_engine::model::WastegateEngine;

const REPEATS: usize = 3;

fn vr(name: &str) -> u32 {
    WastegateEngine::variables()
        .iter()
        .find(|v| v.name == name)
        .map(|v| v.vr)
        .expect("variable")
}

/// One run of `t_end` seconds at tolerance `rtol` (None: the FMU's default);
/// returns (wall seconds, final p_ac).
fn run(h: f64, t_end: f64, rtol: Option<f64>, fixed: bool) -> (f64, f64) {
    let logger = Logger::new(Sink::Capture(Vec::new()), "bench", false);
    let Ok(mut inst) = Instance::<WastegateEngine>::new(logger, None, None, None) else {
        panic!("instantiate")
    };
    let (u, p) = (vr("u_wg"), vr("p_ac"));
    assert_eq!(inst.set(&[vr("fixed_cost_solver")], &[fixed]), Status::Ok);
    assert_eq!(inst.setup_experiment(rtol, 0.0, None), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    assert_eq!(inst.set(&[u], &[U_LOW]), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    let n = (t_end / h).round() as usize;
    let mut y = [0.0];
    // FMU_STEP_DUMP=path: write p_ac after every step (little-endian f64) to compare
    // trajectories between builds.
    let dump = std::env::var_os("FMU_STEP_DUMP");
    let mut trace = Vec::with_capacity(if dump.is_some() { n } else { 0 });
    let start = Instant::now();
    for k in 0..n {
        let t = k as f64 * h;
        inst.set(&[u], &[u_wg(k, h)]);
        let s = inst.do_step(t, h);
        assert!(s <= Status::Warning, "DoStep at t = {t}: {s:?}");
        inst.get(&[p], &mut y);
        if dump.is_some() {
            trace.push(y[0]);
        }
    }
    let wall = start.elapsed().as_secs_f64();
    if let Some(path) = dump {
        let bytes: Vec<u8> = trace.iter().flat_map(|v| v.to_le_bytes()).collect();
        std::fs::write(path, bytes).expect("write FMU_STEP_DUMP");
    }
    (wall, y[0])
}

/// The FMI 3 logMessage callback of the pass (nothing is logged at the default
/// settings).
unsafe extern "C" fn quiet(
    _env: *mut std::ffi::c_void,
    _status: std::ffi::c_int,
    _category: *const std::ffi::c_char,
    _message: *const std::ffi::c_char,
) {
}

/// [`run`] through the exported FMI 3.0 functions.
fn run_fmi3(h: f64, t_end: f64, rtol: Option<f64>, fixed: bool) -> (f64, f64) {
    use std::ptr::null;
    use wastegate_engine::fmi3_exports::*;
    let logger = Logger::new(Sink::Capture(Vec::new()), "token", false);
    let Ok(probe) = Instance::<WastegateEngine>::new(logger, None, None, None) else {
        panic!("instantiate")
    };
    let token = std::ffi::CString::new(probe.guid()).expect("token");
    let (u, p) = (vr("u_wg"), vr("p_ac"));
    let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
    let mut y = [0.0];
    // SAFETY: the FMI 3 contract: valid strings, callback, arrays of the lengths
    // passed, writable out-arguments, one live instance freed once.
    unsafe {
        let c = fmi3InstantiateCoSimulation(
            c"bench".as_ptr(),
            token.as_ptr(),
            null(),
            0,
            0,
            0,
            0,
            null(),
            0,
            std::ptr::null_mut(),
            Some(quiet),
            null(),
        );
        assert!(!c.is_null());
        let on = u8::from(fixed);
        assert_eq!(
            fmi3SetBoolean(c, &vr("fixed_cost_solver"), 1, &on, 1),
            Status::Ok
        );
        let (tol_def, tol) = (u8::from(rtol.is_some()), rtol.unwrap_or(0.0));
        assert_eq!(
            fmi3EnterInitializationMode(c, tol_def, tol, 0.0, 0, 0.0),
            Status::Ok
        );
        assert_eq!(fmi3SetFloat64(c, &u, 1, &U_LOW, 1), Status::Ok);
        assert_eq!(fmi3ExitInitializationMode(c), Status::Ok);
        let n = (t_end / h).round() as usize;
        let start = Instant::now();
        for k in 0..n {
            let t = k as f64 * h;
            fmi3SetFloat64(c, &u, 1, &u_wg(k, h), 1);
            let s = fmi3DoStep(
                c,
                t,
                h,
                0,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            );
            assert!(s <= Status::Warning, "DoStep at t = {t}: {s:?}");
            fmi3GetFloat64(c, &p, 1, y.as_mut_ptr(), 1);
        }
        let wall = start.elapsed().as_secs_f64();
        fmi3FreeInstance(c);
        (wall, y[0])
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--single") {
        let num = |k: usize| -> f64 {
            args.get(i + k)
                .and_then(|s| s.parse().ok())
                .expect("--single H T")
        };
        let (h, t_end) = (num(1), num(2));
        let rtol = args.get(i + 3).and_then(|s| s.parse().ok());
        let fmi3 = args.iter().any(|a| a == "--fmi3");
        let fixed = args.iter().any(|a| a == "--fixed");
        let (wall, p) = if fmi3 {
            run_fmi3(h, t_end, rtol, fixed)
        } else {
            run(h, t_end, rtol, fixed)
        };
        let abi = if fmi3 { "FMI 3" } else { "FMI 2 core" };
        println!(
            "single run ({abi}) h = {h} s, {t_end} s: {wall:.3} s wall, p_ac(end) = {p:.6} Pa"
        );
        return;
    }
    println!("fmi2DoStep through Instance<WastegateEngine>, standard transient, default tolerance");
    println!(
        "{:>8} {:>10} {:>12} {:>12} {:>14}",
        "h_comm", "steps", "RTF", "us/DoStep", "p_ac(end) kPa"
    );
    for h in [0.01, 0.001] {
        let mut best = f64::INFINITY;
        let mut p_end = 0.0;
        for _ in 0..REPEATS {
            let (wall, p) = run(h, T_END, None, false);
            best = best.min(wall);
            p_end = p;
        }
        let n = (T_END / h).round();
        println!(
            "{:>7}s {:>10} {:>11.0}x {:>12.2} {:>14.3}",
            h,
            n,
            T_END / best,
            best / n * 1e6,
            p_end / 1e3
        );
    }
}
