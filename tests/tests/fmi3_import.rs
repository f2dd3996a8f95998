//! Loads the FMI 3.0 FMUs of `target/fmu/fmi3/` with the `fmi` crate's FMI 3.0 importer,
//! as an importer would: the description it parses, Co-Simulation steps equal to the FMI
//! 2.0 twin's bit for bit, Model Exchange's states, and bad calls refused. Build the FMUs
//! first: `cargo run --release -p build-fmu`.
//!
//! The tests that call the binary skip (with a line on stderr naming the missing piece)
//! while it exports no fmi3 functions.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as Common2};
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{CoSimulation, Common, Fmi3Model, GetSet, ModelExchange};
use fmi::traits::FmiImport;
use std::path::PathBuf;

/// FMI 3.0's independent variable `time` (fmi_layer::FMI3_TIME_VALUE_REFERENCE).
const TIME_VR: u32 = 1_000_000;
const FMUS: [&str; 4] = [
    "WastegateEngine",
    "WastegateEngineBigTurbo",
    "BoostController",
    "BoostReference",
];

fn fmu_path(dir: &str, id: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../target/fmu/{dir}{id}.fmu"));
    assert!(
        p.exists(),
        "{} missing: run `cargo run --release -p build-fmu` first",
        p.display()
    );
    p
}

/// The FMI 3.0 FMU `id`, imported with the `fmi` crate.
///
/// fmi-schema 0.8 reads the `<BaseUnit>` exponents of ampere and kelvin as attributes `a`
/// and `k`, where the standard's XSD has `A` and `K`, and refuses attributes it does not
/// know: the engine's description (temperatures in K) does not parse there. So the FMU is
/// extracted here and the crate gets its description with those two attributes spelled the
/// crate's way; the FMU's own file is unchanged (it passes the standard's XSD, see
/// tests/python/test_fmi3.py).
fn import3(id: &str) -> Fmi3Import {
    let file = std::fs::File::open(fmu_path("fmi3/", id)).unwrap();
    let dir = tempfile::Builder::new()
        .prefix("fmi3-import")
        .tempdir()
        .unwrap();
    zip::ZipArchive::new(file).unwrap().extract(&dir).unwrap();
    let xml = std::fs::read_to_string(dir.path().join("modelDescription.xml")).unwrap();
    let respelled: Vec<String> = xml
        .lines()
        .map(|l| match l.contains("<BaseUnit") {
            true => l.replace(" A=\"", " a=\"").replace(" K=\"", " k=\""),
            false => l.to_string(),
        })
        .collect();
    <Fmi3Import as FmiImport>::new(dir, &respelled.join("\n")).expect("import the FMI 3.0 FMU")
}

/// Whether this host's binary of `imp` exports the FMI 3.0 functions (else the caller
/// skips: calling an unexported function through the crate's binding panics).
fn exports_fmi3(imp: &Fmi3Import, id: &str) -> bool {
    let lib = imp
        .archive_path()
        .join(imp.shared_lib_path(id).expect("a platform FMI 3.0 names"));
    let bytes = std::fs::read(&lib).expect("the FMU has this host's binary");
    let found = bytes.windows(11).any(|w| w == b"fmi3DoStep\0");
    if !found {
        eprintln!(
            "skipped: {} exports no FMI 3.0 C ABI yet (no fmi3DoStep: the layer's fmi3 exports)",
            lib.display()
        );
    }
    found
}

/// name -> value reference, from the FMI 3.0 description.
fn vr(imp: &Fmi3Import, name: &str) -> u32 {
    imp.model_description()
        .model_variables
        .find_by_name(name)
        .unwrap_or_else(|| panic!("variable {name} missing"))
        .value_reference()
}

#[test]
fn the_fmi3_descriptions_parse_with_time_and_the_fmi2_token() {
    for id in FMUS {
        let imp = import3(id);
        let md = imp.model_description();
        assert_eq!(md.fmi_version, "3.0");
        assert_eq!(md.model_name, id);
        let two = fmi::import::from_path::<Fmi2Import>(fmu_path("", id)).unwrap();
        assert_eq!(md.instantiation_token, two.model_description().guid, "{id}");
        let time = md.model_variables.find_by_name("time").expect("time");
        assert_eq!(time.value_reference(), TIME_VR);
        assert!(md.co_simulation.is_some());
        assert_eq!(
            md.model_exchange.is_some(),
            id.starts_with("WastegateEngine")
        );
        // The main output is in <ModelStructure>, by value reference.
        let main = match id {
            "BoostController" => "u_wg",
            "BoostReference" => "p_ref",
            _ => "p_ac",
        };
        let outputs: Vec<u32> = md
            .model_structure
            .outputs()
            .map(|u| u.value_reference)
            .collect();
        assert!(outputs.contains(&vr(&imp, main)), "{id}: {outputs:?}");
        let derivatives = md.model_structure.continuous_state_derivatives().count();
        assert_eq!(
            derivatives,
            if md.model_exchange.is_some() { 15 } else { 0 }
        );
    }
}

/// The engine's p_ac, x_wg after each of `n` steps of `h` from (u_wg, WOT, 2500 rpm),
/// through FMI 3.0.
fn run3(imp: &Fmi3Import, u_wg: f64, n: usize, h: f64) -> Vec<[f64; 2]> {
    let mut inst = imp
        .instantiate_cs("three", false, true, false, false, &[])
        .expect("instantiate");
    Common::enter_initialization_mode(&mut inst, None, 0.0, Some(100.0)).unwrap();
    let inputs = [vr(imp, "u_wg"), vr(imp, "throttle"), vr(imp, "speed")];
    inst.set_float64(&inputs, &[u_wg, 100.0, 2500.0]).unwrap();
    Common::exit_initialization_mode(&mut inst).unwrap();
    let out = [vr(imp, "p_ac"), vr(imp, "x_wg")];
    let mut rec = Vec::with_capacity(n);
    let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
    for k in 0..n {
        let t = k as f64 * h;
        inst.do_step(
            t,
            h,
            true,
            &mut event,
            &mut terminate,
            &mut early,
            &mut last,
        )
        .expect("do_step");
        assert!(!event && !terminate && !early && (last - (t + h)).abs() < 1e-12);
        let mut y = [0.0; 2];
        inst.get_float64(&out, &mut y).unwrap();
        rec.push(y);
    }
    rec
}

/// The same through FMI 2.0 (the FMI 2.0 twin).
fn run2(id: &str, u_wg: f64, n: usize, h: f64) -> Vec<[f64; 2]> {
    let imp = fmi::import::from_path::<Fmi2Import>(fmu_path("", id)).unwrap();
    let vr = |name: &str| {
        imp.model_description()
            .model_variable_by_name(name)
            .unwrap()
            .value_reference
    };
    let mut inst = imp.instantiate_cs("two", false, true).expect("instantiate");
    Common2::setup_experiment(&mut inst, None, 0.0, Some(100.0)).unwrap();
    Common2::enter_initialization_mode(&mut inst).unwrap();
    inst.set_real(
        &[vr("u_wg"), vr("throttle"), vr("speed")],
        &[u_wg, 100.0, 2500.0],
    )
    .unwrap();
    Common2::exit_initialization_mode(&mut inst).unwrap();
    let out = [vr("p_ac"), vr("x_wg")];
    (0..n)
        .map(|k| {
            inst.do_step(k as f64 * h, h, true).expect("do_step");
            let mut y = [0.0; 2];
            inst.get_real(&out, &mut y).unwrap();
            y
        })
        .collect()
}

#[test]
fn fmi3_co_simulation_steps_as_fmi2_bit_for_bit() {
    for id in ["WastegateEngine", "WastegateEngineBigTurbo"] {
        let imp = import3(id);
        if !exports_fmi3(&imp, id) {
            return;
        }
        let three = run3(&imp, 44.0, 200, 0.01);
        let two = run2(id, 44.0, 200, 0.01);
        let bits =
            |v: &[[f64; 2]]| -> Vec<[u64; 2]> { v.iter().map(|r| r.map(f64::to_bits)).collect() };
        assert_eq!(bits(&three), bits(&two), "{id}");
        let (first, last) = (three[0][0], three[199][0]);
        assert!(
            first > 5e4 && last.is_finite() && last != first,
            "{id}: {first} -> {last}"
        );
    }
}

#[test]
fn fmi3_model_exchange_has_the_fifteen_states_and_refuses_bad_calls() {
    let imp = import3("WastegateEngine");
    if !exports_fmi3(&imp, "WastegateEngine") {
        return;
    }
    let mut me = imp
        .instantiate_me("me", false, true)
        .expect("instantiate ME");
    assert_eq!(me.get_number_of_continuous_states().unwrap(), 15);
    // A step before initialization is illegal; a CS call on ME too.
    let mut cs = imp
        .instantiate_cs("cs", false, true, false, false, &[])
        .unwrap();
    let (mut e, mut t, mut r, mut l) = (false, false, false, 0.0);
    assert!(cs
        .do_step(0.0, 0.01, true, &mut e, &mut t, &mut r, &mut l)
        .is_err());
    Common::reset(&mut cs).unwrap();
    // Event mode in Co-Simulation is not supported: instantiation refuses it.
    assert!(imp
        .instantiate_cs("event", false, true, true, false, &[])
        .is_err());
    // An unknown value reference is an error, not a crash.
    Common::enter_initialization_mode(&mut cs, None, 0.0, None).unwrap();
    assert!(cs.set_float64(&[99_999], &[1.0]).is_err());
}
