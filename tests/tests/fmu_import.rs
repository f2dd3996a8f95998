//! Loads the built `target/fmu/WastegateEngine.fmu` and `target/fmu/BoostController.fmu`
//! with the `fmi` crate, as an importer would, and runs co-simulations, FMUstate round
//! trips, resets and bad calls. Build the FMUs first: `cargo run --release -p build-fmu`.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, Instance};
use fmi::traits::{FmiImport, FmiStatus};
use fmi::CS;
use std::path::PathBuf;

fn fmu_path(id: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../target/fmu/{id}.fmu"));
    assert!(
        p.exists(),
        "{} missing: run `cargo run --release -p build-fmu` first",
        p.display()
    );
    p
}

fn import() -> Fmi2Import {
    import_fmu("WastegateEngine")
}

fn import_fmu(id: &str) -> Fmi2Import {
    fmi::import::from_path::<Fmi2Import>(fmu_path(id)).expect("import the FMU")
}

fn vr(imp: &Fmi2Import, name: &str) -> u32 {
    imp.model_description()
        .model_variable_by_name(name)
        .unwrap_or_else(|_| panic!("variable {name} missing"))
        .value_reference
}

/// Instantiate, initialize at (u_wg, WOT, 2500 rpm) with a stop time.
fn started(imp: &Fmi2Import, name: &str, u_wg: f64) -> Instance<CS> {
    let mut inst = imp.instantiate_cs(name, false, true).expect("instantiate");
    Common::setup_experiment(&mut inst, None, 0.0, Some(100.0)).unwrap();
    Common::enter_initialization_mode(&mut inst).unwrap();
    let vrs = [vr(imp, "u_wg"), vr(imp, "throttle"), vr(imp, "speed")];
    inst.set_real(&vrs, &[u_wg, 100.0, 2500.0]).unwrap();
    Common::exit_initialization_mode(&mut inst).unwrap();
    inst
}

/// Step from `t0` with `n` steps of `h`, with u_wg switched to `u_wg`, recording
/// (p_ac, x_wg, p_wg).
fn run(
    imp: &Fmi2Import,
    inst: &mut Instance<CS>,
    t0: f64,
    n: usize,
    h: f64,
    u_wg: f64,
) -> Vec<[f64; 3]> {
    let out = [vr(imp, "p_ac"), vr(imp, "x_wg"), vr(imp, "p_wg")];
    inst.set_real(&[vr(imp, "u_wg")], &[u_wg]).unwrap();
    let mut rec = Vec::with_capacity(n);
    for k in 0..n {
        inst.do_step(t0 + k as f64 * h, h, true).expect("do_step");
        let mut y = [0.0; 3];
        inst.get_real(&out, &mut y).unwrap();
        rec.push(y);
    }
    rec
}

fn bits(v: &[[f64; 3]]) -> Vec<[u64; 3]> {
    v.iter().map(|r| r.map(f64::to_bits)).collect()
}

#[test]
fn co_simulation_runs_and_stays_physical() {
    let imp = import();
    assert_eq!(imp.model_description().model_name, "WastegateEngine");
    let mut inst = started(&imp, "cosim", 30.0);
    let rec = run(&imp, &mut inst, 0.0, 200, 0.01, 44.0);
    for [p_ac, x_wg, p_wg] in &rec {
        assert!(
            p_ac.is_finite() && *p_ac > 5e4 && *p_ac < 5e5,
            "p_ac = {p_ac}"
        );
        assert!((0.0..=100.0).contains(x_wg), "x_wg = {x_wg}");
        assert!(p_wg.is_finite() && *p_wg > 0.0, "p_wg = {p_wg}");
    }
    Common::terminate(&mut inst).unwrap();
}

#[test]
fn fmu_state_round_trip_is_bit_exact_also_in_another_instance() {
    let imp = import();
    let mut a = started(&imp, "a", 30.0);
    run(&imp, &mut a, 0.0, 50, 0.01, 44.0);
    let state = a.get_fmu_state().unwrap();
    let first = run(&imp, &mut a, 0.5, 100, 0.01, 60.0);
    a.set_fmu_state(&state).ok().expect("set state");
    let again = run(&imp, &mut a, 0.5, 100, 0.01, 60.0);
    assert_eq!(bits(&first), bits(&again), "restored trajectory differs");

    let bytes = a.serialize_fmu_state(&state).unwrap();
    let mut b = started(&imp, "b", 80.0);
    let restored = b.deserialize_fmu_state(&bytes).unwrap();
    b.set_fmu_state(&restored).ok().expect("set state");
    let other = run(&imp, &mut b, 0.5, 100, 0.01, 60.0);
    assert_eq!(
        bits(&first),
        bits(&other),
        "trajectory in the second instance differs"
    );

    // Corrupt bytes are refused with an error, never a crash.
    let mut bad = bytes.clone();
    let mid = bad.len() / 2;
    bad[mid] ^= 0x10;
    let mut c = started(&imp, "c", 30.0);
    assert!(c.deserialize_fmu_state(&bad).is_err());
    assert!(c.deserialize_fmu_state(&bytes[..bytes.len() - 1]).is_err());
}

#[test]
fn reset_repeats_the_first_run_bit_for_bit() {
    let imp = import();
    let mut inst = started(&imp, "reset", 30.0);
    let first = run(&imp, &mut inst, 0.0, 100, 0.01, 50.0);
    Common::reset(&mut inst).unwrap();
    Common::setup_experiment(&mut inst, None, 0.0, Some(100.0)).unwrap();
    Common::enter_initialization_mode(&mut inst).unwrap();
    let vrs = [vr(&imp, "u_wg"), vr(&imp, "throttle"), vr(&imp, "speed")];
    inst.set_real(&vrs, &[30.0, 100.0, 2500.0]).unwrap();
    Common::exit_initialization_mode(&mut inst).unwrap();
    let second = run(&imp, &mut inst, 0.0, 100, 0.01, 50.0);
    assert_eq!(bits(&first), bits(&second));
}

#[test]
fn bad_calls_are_errors_and_reset_recovers() {
    let imp = import();
    let mut inst = imp.instantiate_cs("bad", false, true).expect("instantiate");
    // DoStep before initialization: illegal in state Instantiated.
    assert!(inst.do_step(0.0, 0.01, true).is_err());
    // The instance is now in Error: only Reset helps.
    assert!(Common::enter_initialization_mode(&mut inst).is_err());
    Common::reset(&mut inst).unwrap();
    Common::setup_experiment(&mut inst, None, 0.0, None).unwrap();
    // NaN input is refused.
    assert!(inst.set_real(&[vr(&imp, "u_wg")], &[f64::NAN]).is_err());
    Common::reset(&mut inst).unwrap();
    // Unknown value reference is refused.
    assert!(inst.set_real(&[100_000], &[1.0]).is_err());
    Common::reset(&mut inst).unwrap();
    // Outputs cannot be set.
    assert!(inst.set_real(&[vr(&imp, "p_ac")], &[1e5]).is_err());
    Common::reset(&mut inst).unwrap();
    // Out-of-range input: clamped with a warning, not an error.
    Common::setup_experiment(&mut inst, None, 0.0, None).unwrap();
    Common::enter_initialization_mode(&mut inst).unwrap();
    assert!(inst.set_real(&[vr(&imp, "u_wg")], &[150.0]).is_ok());
    let mut u = [0.0];
    inst.get_real(&[vr(&imp, "u_wg")], &mut u).unwrap();
    assert_eq!(u[0], 100.0);
    Common::exit_initialization_mode(&mut inst).unwrap();
    // A wrong communication point is refused.
    assert!(inst.do_step(5.0, 0.01, true).is_err());
}

/// BoostController initialized at a 150 kPa reference and boost, 2500 rpm.
fn controller_started(imp: &Fmi2Import, name: &str) -> Instance<CS> {
    let mut inst = imp.instantiate_cs(name, false, true).expect("instantiate");
    Common::setup_experiment(&mut inst, None, 0.0, Some(100.0)).unwrap();
    Common::enter_initialization_mode(&mut inst).unwrap();
    let vrs = [vr(imp, "p_ref"), vr(imp, "p_ac"), vr(imp, "speed")];
    inst.set_real(&vrs, &[150e3, 150e3, 2500.0]).unwrap();
    Common::exit_initialization_mode(&mut inst).unwrap();
    inst
}

/// `n` controller steps of 10 ms from `t0` with reference `p_ref` [Pa] and a boost
/// rising 100 Pa per step; records (u_wg, u_i, p_ref_filtered).
fn run_controller(
    imp: &Fmi2Import,
    inst: &mut Instance<CS>,
    t0: f64,
    n: usize,
    p_ref: f64,
) -> Vec<[f64; 3]> {
    let out = [vr(imp, "u_wg"), vr(imp, "u_i"), vr(imp, "p_ref_filtered")];
    inst.set_real(&[vr(imp, "p_ref")], &[p_ref]).unwrap();
    let mut rec = Vec::with_capacity(n);
    for k in 0..n {
        let t = t0 + k as f64 * 0.01;
        inst.set_real(&[vr(imp, "p_ac")], &[150e3 + 100.0 * (t / 0.01)])
            .unwrap();
        inst.do_step(t, 0.01, true).expect("do_step");
        let mut y = [0.0; 3];
        inst.get_real(&out, &mut y).unwrap();
        rec.push(y);
    }
    rec
}

#[test]
fn controller_steps_round_trips_its_state_and_resets() {
    let imp = import_fmu("BoostController");
    assert_eq!(imp.model_description().model_name, "BoostController");
    let mut a = controller_started(&imp, "ctl-a");
    // The first (bumpless) sample at the start reference, then a step to 170 kPa.
    let head_run = |inst: &mut Instance<CS>| {
        let mut rec = run_controller(&imp, inst, 0.0, 1, 150e3);
        rec.extend(run_controller(&imp, inst, 0.01, 29, 170e3));
        rec
    };
    let head = head_run(&mut a);
    assert!(head
        .iter()
        .all(|[u, i, r]| (0.0..=100.0).contains(u) && i.is_finite() && *r > 1e5));
    assert!(
        head[29][0] > head[0][0],
        "a higher reference raises the duty"
    );
    let state = a.get_fmu_state().unwrap();
    let first = run_controller(&imp, &mut a, 0.3, 100, 160e3);
    a.set_fmu_state(&state).ok().expect("set state");
    let again = run_controller(&imp, &mut a, 0.3, 100, 160e3);
    assert_eq!(bits(&first), bits(&again), "restored trajectory differs");
    let bytes = a.serialize_fmu_state(&state).unwrap();
    let mut b = controller_started(&imp, "ctl-b");
    let restored = b.deserialize_fmu_state(&bytes).unwrap();
    b.set_fmu_state(&restored).ok().expect("set state");
    assert_eq!(
        bits(&first),
        bits(&run_controller(&imp, &mut b, 0.3, 100, 160e3))
    );
    let mut bad = bytes.clone();
    let mid = bad.len() / 2;
    bad[mid] ^= 0x10;
    assert!(b.deserialize_fmu_state(&bad).is_err());

    Common::reset(&mut a).unwrap();
    Common::setup_experiment(&mut a, None, 0.0, Some(100.0)).unwrap();
    Common::enter_initialization_mode(&mut a).unwrap();
    let vrs = [vr(&imp, "p_ref"), vr(&imp, "p_ac"), vr(&imp, "speed")];
    a.set_real(&vrs, &[150e3, 150e3, 2500.0]).unwrap();
    Common::exit_initialization_mode(&mut a).unwrap();
    assert_eq!(bits(&head), bits(&head_run(&mut a)));
}

#[test]
fn controller_refuses_bad_calls() {
    let imp = import_fmu("BoostController");
    let mut inst = imp
        .instantiate_cs("ctl-bad", false, true)
        .expect("instantiate");
    assert!(inst.do_step(0.0, 0.01, true).is_err());
    Common::reset(&mut inst).unwrap();
    assert!(inst.set_real(&[vr(&imp, "p_ac")], &[f64::NAN]).is_err());
    Common::reset(&mut inst).unwrap();
    assert!(inst.set_real(&[vr(&imp, "u_wg")], &[50.0]).is_err());
    Common::reset(&mut inst).unwrap();
    assert!(inst.set_real(&[vr(&imp, "Ts")], &[-1.0]).is_err());
    Common::reset(&mut inst).unwrap();
    let mut c = controller_started(&imp, "ctl-bad2");
    assert!(c.set_real(&[vr(&imp, "Ts")], &[0.02]).is_err());
}
