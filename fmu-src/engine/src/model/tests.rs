use super::*;
use crate::plant::parameters::BIG_TURBO_JSON;
use fmi_layer::variables::validate_table;

#[test]
fn table_is_consistent() {
    validate_table(&WastegateEngine::variables(), UNITS).unwrap();
}

struct Quiet;
impl Log for Quiet {
    fn log(&mut self, _: Status, _: &str) {}
}

fn binding(name: &str) -> Binding {
    WastegateEngine::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap()
        .binding
}

/// Exact directional derivatives (dual numbers) of the derivatives and of every
/// output w.r.t. every state and input, against central differences (Richardson-
/// extrapolated, step 1e-4 of the known's nominal) at 50 seeded operating points:
/// random inputs, the steady state with every pressure, temperature and ω_tc moved
/// by up to ±3 % and the lags by up to ±5 %. An entry is smooth where the exact
/// derivative changes by less than 1e-3 (relative) across the difference stencil
/// x ± h (a kink or branch switch of max/min/clamp/flow direction inside the
/// stencil changes it by O(1)); those entries must agree within 1e-6, relative to
/// max(|exact|, 1e-4 · the row's largest entry scaled by the nominals).
#[test]
fn directional_derivatives_match_central_differences() {
    let par = Parameters::default();
    let d = crate::plant::Derived::new(&par);
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = move |lo: f64, hi: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        lo + (hi - lo) * (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let nominal = rhs::nominal();
    const N_KNOWNS: usize = N_STATES + 3;
    let input_nominal = [10.0, 10.0, 1000.0];
    let known_nominal = |j: usize| {
        if j < N_STATES {
            nominal[j]
        } else {
            input_nominal[j - N_STATES]
        }
    };
    let direction = |j: usize| {
        let mut v = State::zeros();
        let mut w = [0.0; 3];
        if j < N_STATES {
            v[j] = 1.0;
        } else {
            w[j - N_STATES] = 1.0;
        }
        (v, w)
    };
    let unknowns = |f: &State, o: &Outputs| -> Vec<f64> {
        f.iter()
            .copied()
            .chain(OUTPUTS.iter().map(|out| (out.get)(o)))
            .collect()
    };
    let (mut points, mut smooth, mut kinks, mut worst) = (0, 0, 0, 0.0_f64);
    while points < 50 {
        let u = Inputs {
            u_wg: uniform(0.0, 100.0),
            throttle: uniform(10.0, 100.0),
            speed: uniform(1500.0, 6000.0),
        };
        let Some(s) = crate::plant::steady::solve(&par, &u) else {
            continue;
        };
        let mut x = s.x;
        for j in 0..=OMEGA_TC {
            x[j] *= 1.0 + uniform(-0.03, 0.03);
        }
        x[Z1] += uniform(-5.0, 5.0);
        x[Z2] += uniform(-5.0, 5.0);
        points += 1;
        // columns of the exact Jacobian at x and at the stencil's ends, and the
        // extrapolated central difference
        let mut exact = vec![];
        let mut ends = vec![];
        let mut fd = vec![];
        for j in 0..N_KNOWNS {
            let (v, w) = direction(j);
            let h = 1e-4 * known_nominal(j);
            let at = |s: f64| {
                let ui = Inputs {
                    u_wg: u.u_wg + s * w[0],
                    throttle: u.throttle + s * w[1],
                    speed: u.speed + s * w[2],
                };
                (x + v * s, ui)
            };
            let dual = |s: f64| {
                let (xs, us) = at(s);
                let wi = Inputs {
                    u_wg: w[0],
                    throttle: w[1],
                    speed: w[2],
                };
                let (f, o) = rhs::directional_derivative(&par, &d, &us, &xs, &v, &wi);
                unknowns(&f, &o)
            };
            let value = |s: f64| {
                let (xs, us) = at(s);
                let (f, o) = rhs::derivatives(&par, &us, &xs);
                unknowns(&f, &o)
            };
            let central = |k: f64| -> Vec<f64> {
                let (a, b) = (value(k * h), value(-k * h));
                a.iter()
                    .zip(&b)
                    .map(|(a, b)| (a - b) / (2.0 * k * h))
                    .collect()
            };
            let (c1, c2) = (central(1.0), central(0.5));
            fd.push(
                c1.iter()
                    .zip(&c2)
                    .map(|(c1, c2)| (4.0 * c2 - c1) / 3.0)
                    .collect::<Vec<_>>(),
            );
            exact.push(dual(0.0));
            ends.push((dual(-h), dual(h)));
        }
        for i in 0..exact[0].len() {
            let row = (0..N_KNOWNS)
                .map(|j| exact[j][i].abs() * known_nominal(j))
                .fold(0.0, f64::max);
            for j in 0..N_KNOWNS {
                let a = exact[j][i];
                let scale = a.abs().max(1e-4 * row / known_nominal(j));
                let (lo, hi) = (ends[j].0[i], ends[j].1[i]);
                if (lo - a).abs() > 1e-3 * scale || (hi - a).abs() > 1e-3 * scale {
                    kinks += 1;
                    continue;
                }
                smooth += 1;
                let e = if scale > 0.0 {
                    (a - fd[j][i]).abs() / scale
                } else {
                    fd[j][i].abs()
                };
                assert!(
                    a.is_finite() && e <= 1e-6,
                    "entry ({i}, {j}): {a} vs {}",
                    fd[j][i]
                );
                worst = worst.max(e);
            }
        }
    }
    eprintln!("{smooth} smooth entries, worst relative error {worst:.2e}; {kinks} at kinks");
    // most of the Jacobian is smooth: the test cannot pass by skipping
    assert!(kinks * 20 < smooth, "{kinks} kinks, {smooth} smooth");
}

/// The declared dependencies of the derivatives and outputs are conservative: a
/// perturbation of a state or input that is not declared changes nothing, at
/// operating points across the envelope, with and without position dynamics.
#[test]
fn declared_dependencies_are_conservative() {
    let vars = WastegateEngine::variables();
    let declared = |b: Binding| WastegateEngine::dependencies(b).unwrap();
    let input_names = ["u_wg", "throttle", "speed"];
    for dynamics in [true, false] {
        for (u_wg, throttle, speed) in [
            (30.0, 100.0, 2500.0),
            (80.0, 40.0, 4500.0),
            (5.0, 100.0, 6000.0),
        ] {
            let par = Parameters {
                position_dynamics: dynamics,
                ..Parameters::default()
            };
            let u = Inputs {
                u_wg,
                throttle,
                speed,
            };
            let mut x = crate::plant::steady::solve(&par, &u).unwrap().x;
            // off the steady state, lags apart, so that every path is active
            x[Z1] += 3.0;
            x[Z2] -= 2.0;
            x[P_ES] *= 1.02;
            let (f0, o0) = rhs::derivatives(&par, &u, &x);
            let check = |what: &str, f: State, o: Outputs| {
                for (i, d) in DERIVATIVES.iter().enumerate() {
                    if f[i] != f0[i] {
                        assert!(
                            declared(Binding::Derivative(i)).contains(&what),
                            "{} depends on {what}",
                            d.0
                        );
                    }
                }
                for (i, Output { row, get, .. }) in OUTPUTS.iter().enumerate() {
                    if get(&o) != get(&o0) {
                        assert!(
                            declared(Binding::Output(i)).contains(&what),
                            "{} depends on {what}",
                            row.name
                        );
                    }
                }
            };
            for j in 0..N_STATES {
                let mut y = x;
                y[j] += 1e-4 * rhs::nominal()[j];
                let (f, o) = rhs::derivatives(&par, &u, &y);
                check(STATE_NAMES[j], f, o);
            }
            for name in input_names {
                let mut v = u;
                match name {
                    "u_wg" => v.u_wg += 0.5,
                    "throttle" => v.throttle -= 0.5,
                    _ => v.speed += 5.0,
                }
                let (f, o) = rhs::derivatives(&par, &v, &x);
                check(name, f, o);
            }
        }
    }
    // and the names are variables of the table
    for v in &vars {
        for n in WastegateEngine::dependencies(v.binding).unwrap_or_default() {
            assert!(vars.iter().any(|k| k.name == n), "{n}");
        }
    }
}

#[test]
fn model_exchange_states_match_the_table_and_the_solver() {
    let vars = WastegateEngine::variables();
    fmi_layer::variables::validate_states(&vars, &MODEL_EXCHANGE).unwrap();
    let nominal = rhs::nominal();
    let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
    m.use_model_exchange();
    m.initialize(0.0, &mut Quiet).unwrap();
    let mut x = [0.0; N_STATES];
    m.continuous_states(&mut x);
    let mut n = [0.0; N_STATES];
    m.nominals(&mut n);
    for (i, name) in STATE_NAMES.iter().enumerate() {
        let v = vars.iter().find(|v| v.name == *name).unwrap();
        let Kind::Real {
            nominal: declared, ..
        } = v.kind
        else {
            panic!()
        };
        assert_eq!(declared, nominal[i], "{name}");
        assert_eq!(n[i], nominal[i]);
        assert_eq!(m.get_real(v.binding), x[i], "{name} reads the state");
    }
    // the derivative variables read the derivatives
    let mut dx = [0.0; N_STATES];
    x[P_C] *= 1.05;
    m.set_continuous_states(&x, &mut Quiet).unwrap();
    m.derivatives(&mut dx);
    let d = vars.iter().find(|v| v.name == "der(p_ac)").unwrap();
    assert_eq!(m.get_real(d.binding), dx[P_C]);
    assert!(dx[P_C] < 0.0, "a raised boost pressure falls back");
    assert_eq!(
        m.get_real(binding("p_ac")),
        x[P_C],
        "outputs follow the states"
    );
    // ω_tc past the limit is taken at the limit
    x[OMEGA_TC] = 1e9;
    m.set_continuous_states(&x, &mut Quiet).unwrap();
    let mut y = [0.0; N_STATES];
    m.continuous_states(&mut y);
    assert_eq!(y[OMEGA_TC], m.params.omega_max);
    assert!(m.completed_integrator_step(&mut Quiet).is_ok());
    // a negative pressure (an integrator's trial point) is held at the floor, 1e-3 of
    // its nominal 1e5 Pa, with finite derivatives; accepted as a step, it is an error
    x[OMEGA_TC] = 1e4;
    x[P_IM] = -5.0;
    m.set_continuous_states(&x, &mut Quiet).unwrap();
    m.continuous_states(&mut y);
    assert_eq!(y[P_IM], 100.0);
    m.derivatives(&mut dx);
    assert!(dx.iter().all(|d| d.is_finite()), "{dx:?}");
    assert!(dx[P_IM] > 0.0, "an intake manifold at 100 Pa fills");
    let e = m.completed_integrator_step(&mut Quiet).unwrap_err();
    assert!(e.to_string().contains("the state p_im = -5"), "{e}");
    x[P_IM] = 1.5e5;
    m.set_continuous_states(&x, &mut Quiet).unwrap();
    assert!(m.completed_integrator_step(&mut Quiet).is_ok());
    x[P_IM] = f64::NAN;
    assert!(m.set_continuous_states(&x, &mut Quiet).is_err());
}

#[test]
fn checked_in_model_description_is_current() {
    let checked_in = include_str!("../../../../modelDescription/WastegateEngine.xml");
    // The baseline FMU's: the built-in set, whose fingerprint its GUID carries.
    let m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
    let table = m.table();
    let xml = fmi_layer::model_description_of::<WastegateEngine>(
        WastegateEngine::info(),
        &table,
        &fmi_layer::guid_of(&m),
    );
    assert!(
        checked_in == xml,
        "modelDescription/WastegateEngine.xml is stale: run \
         `cargo run --release -p build-fmu -- --update-model-description`"
    );
}

#[test]
fn resources_are_read_and_a_bad_key_is_named() {
    let dir = std::env::temp_dir().join(format!("wge-res-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(PARAMETER_FILE), BIG_TURBO_JSON).unwrap();
    let m = WastegateEngine::instantiate(Some(&dir), &mut Quiet).unwrap();
    assert_eq!(m.base.j_tc, 1.252e-4, "big_turbo's J_tc");
    let mut v: serde_json::Value = serde_json::from_str(BIG_TURBO_JSON).unwrap();
    v.as_object_mut().unwrap().remove("v_im");
    std::fs::write(dir.join(PARAMETER_FILE), v.to_string()).unwrap();
    let e = WastegateEngine::instantiate(Some(&dir), &mut Quiet).unwrap_err();
    assert!(
        e.to_string().contains(PARAMETER_FILE) && e.to_string().contains("v_im"),
        "{e}"
    );
    std::fs::write(dir.join(PARAMETER_FILE), "{ not json").unwrap();
    assert!(WastegateEngine::instantiate(Some(&dir), &mut Quiet).is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// What an importer that writes every start value of the description back
/// before initialization gets: exactly the FMU's own set, never a hybrid.
#[test]
fn writing_every_start_value_back_gives_exactly_the_fmus_set() {
    let dir = std::env::temp_dir().join(format!("wge-big-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(PARAMETER_FILE), BIG_TURBO_JSON).unwrap();
    let mut m = WastegateEngine::instantiate(Some(&dir), &mut Quiet).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let big = Parameters::from_json(BIG_TURBO_JSON).unwrap();
    assert_ne!(big.d_c, Parameters::default().d_c);
    for v in m.table() {
        match (v.causality, v.kind) {
            (Causality::Parameter, Kind::Real { start: Some(x), .. }) => {
                m.set_real(v.binding, x, &mut Quiet).unwrap()
            }
            (Causality::Parameter, Kind::Boolean { start: Some(x) }) => {
                m.set_boolean(v.binding, x, &mut Quiet).unwrap()
            }
            _ => {}
        }
    }
    assert_eq!(m.params, big);
    assert_eq!(m.get_real(binding("D_c")), big.d_c);
    assert_eq!(m.get_real(binding("J_tc")), big.j_tc);
    // The two descriptions differ in their start values and in the last 16 hex
    // digits of their GUIDs (the fingerprint of the parameter file: issue 22),
    // and an FMUstate of one set is refused by the other.
    let base = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
    let xml = |m: &WastegateEngine| {
        fmi_layer::model_description_of::<WastegateEngine>(
            WastegateEngine::info(),
            &m.table(),
            &fmi_layer::guid_of(m),
        )
    };
    assert_ne!(xml(&m), xml(&base));
    let (g_big, g_base) = (fmi_layer::guid_of(&m), fmi_layer::guid_of(&base));
    assert!(xml(&m).contains(&g_big) && xml(&base).contains(&g_base));
    assert_ne!(g_big, g_base);
    let interface = fmi_layer::guid::<WastegateEngine>();
    assert_eq!(g_big[..20], interface[..20]);
    assert!(g_big.ends_with(&format!(
        "{:04x}-{:012x}}}",
        file_fingerprint(BIG_TURBO_JSON) >> 48,
        file_fingerprint(BIG_TURBO_JSON) & 0xffff_ffff_ffff
    )));
    // The built-in set is the baseline file's: the baseline FMU's GUID.
    assert_eq!(
        base.loaded().unwrap().fingerprint,
        file_fingerprint(BASELINE_JSON)
    );
    assert!(base.loaded().unwrap().origin.contains("built-in baseline"));
    assert!(m.loaded().unwrap().origin.contains(PARAMETER_FILE));
    let mut w = Writer::new();
    m.save(&mut w);
    let bytes = w.into_bytes();
    let mut other = base.clone();
    let e = other.load(&mut Reader::new(&bytes)).unwrap_err();
    assert!(e.to_string().contains("another parameter set"), "{e}");
    let mut same = m.clone();
    same.load(&mut Reader::new(&bytes)).unwrap();
}

#[test]
fn explicit_parameters_are_applied_over_the_base_set() {
    let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
    m.set_real(binding("J_tc"), 5e-5, &mut Quiet).unwrap();
    assert_eq!(m.get_real(binding("J_tc")), 5e-5);
    assert_eq!(m.get_real(binding("D_c")), m.base.d_c);
    m.set_boolean(binding("position_dynamics"), false, &mut Quiet)
        .unwrap();
    assert!(!m.get_boolean(binding("position_dynamics")));
    assert!(m.get_boolean(binding("small_opening_correction")));
}

#[test]
fn the_experiment_tolerance_wins_whichever_is_set_last() {
    for parameter_last in [false, true] {
        let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
        if parameter_last {
            m.set_experiment_tolerance(1e-7, &mut Quiet).unwrap();
            m.set_real(binding("tolerance"), 1e-3, &mut Quiet).unwrap();
        } else {
            m.set_real(binding("tolerance"), 1e-3, &mut Quiet).unwrap();
            m.set_experiment_tolerance(1e-7, &mut Quiet).unwrap();
        }
        assert_eq!(m.rtol(), 1e-7, "parameter set last: {parameter_last}");
        assert_eq!(
            m.get_real(binding("tolerance")),
            1e-3,
            "the parameter reads back"
        );
        // and it survives an FMUstate
        let mut w = Writer::new();
        m.save(&mut w);
        let bytes = w.into_bytes();
        let mut n = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
        n.load(&mut Reader::new(&bytes)).unwrap();
        assert_eq!(n.rtol(), 1e-7);
    }
    let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
    m.set_real(binding("tolerance"), 1e-3, &mut Quiet).unwrap();
    assert_eq!(
        m.rtol(),
        1e-3,
        "without an experiment tolerance the parameter rules"
    );
}

#[test]
fn initialization_is_at_steady_state_and_save_load_round_trips() {
    let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
    m.initialize(0.0, &mut Quiet).unwrap();
    let p0 = m.get_real(binding("p_ac"));
    assert!((p0 / 1e3 - 162.7).abs() < 0.02 * 162.7, "p_ac = {p0}");
    m.do_step(0.0, 0.1, &mut Quiet).unwrap();
    assert!((m.get_real(binding("p_ac")) - p0).abs() < 1.0);
    // The saved state must carry a reused Jacobian for this test to mean much.
    assert!(m.plant.as_ref().unwrap().warm_state().jac_valid);
    let mut w = Writer::new();
    m.save(&mut w);
    let bytes = w.into_bytes();
    let mut n = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
    let mut r = Reader::new(&bytes);
    n.load(&mut r).unwrap();
    r.finish().unwrap();
    m.set_real(binding("u_wg"), 50.0, &mut Quiet).unwrap();
    n.set_real(binding("u_wg"), 50.0, &mut Quiet).unwrap();
    m.do_step(0.1, 0.5, &mut Quiet).unwrap();
    n.do_step(0.1, 0.5, &mut Quiet).unwrap();
    assert_eq!(
        m.get_real(binding("p_ac")).to_bits(),
        n.get_real(binding("p_ac")).to_bits()
    );
    // A truncated payload leaves the model untouched.
    let before = format!("{n:?}");
    assert!(n.load(&mut Reader::new(&bytes[..bytes.len() - 3])).is_err());
    assert_eq!(before, format!("{n:?}"));
}

/// Envelope notices: one per excursion (none while it lasts), with the limits of
/// the parameters in use in the text; a notice, never a warning.
#[test]
fn envelope_notice_once_with_the_limits_in_use() {
    struct Capture(Vec<String>);
    impl Log for Capture {
        fn log(&mut self, s: Status, m: &str) {
            assert!(s < Status::Warning, "{s:?} {m}");
        }
        fn notice(&mut self, m: &str) {
            self.0.push(m.to_string());
        }
    }
    let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
    m.params.n_env_max = 3000.0;
    m.set_real(binding("speed"), 3500.0, &mut Quiet).unwrap();
    let mut log = Capture(Vec::new());
    m.initialize(0.0, &mut log).unwrap();
    for k in 0..5 {
        m.do_step(0.01 * k as f64, 0.01, &mut log).unwrap();
    }
    assert_eq!(log.0.len(), 1, "{:?}", log.0);
    assert!(
        log.0[0].contains("3500 rpm outside the valid envelope 1500-3000 rpm"),
        "{:?}",
        log.0
    );
    m.set_real(binding("speed"), 2800.0, &mut Quiet).unwrap();
    m.do_step(0.05, 0.01, &mut log).unwrap();
    m.set_real(binding("speed"), 3100.0, &mut Quiet).unwrap();
    m.do_step(0.06, 0.01, &mut log).unwrap();
    assert_eq!(log.0.len(), 2, "{:?}", log.0);
}

#[test]
fn fmi_parameters_have_the_ranges_of_the_parameter_table() {
    let vars = WastegateEngine::variables();
    let mut n = 0;
    for v in &vars {
        if let (Binding::Param(i), Kind::Real { min, max, unit, .. }) = (v.binding, v.kind) {
            let s = &REALS[i];
            assert_eq!((min, max, unit), (s.min, s.max, s.unit), "{}", v.name);
            assert_eq!(Some(v.name), s.fmi.map(|f| f.name));
            n += 1;
        }
    }
    assert_eq!(n, REALS.iter().filter(|s| s.fmi.is_some()).count());
    // a value outside the range is refused by the model too (not only by fmi2SetReal)
    let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
    let e = m.set_real(binding("k_wg"), 0.5, &mut Quiet).unwrap_err();
    assert!(
        e.to_string().contains("`k_wg`") && e.to_string().contains("0.5"),
        "{e}"
    );
}

#[test]
fn a_forged_state_outside_the_ranges_is_refused() {
    let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
    m.initialize(0.0, &mut Quiet).unwrap();
    let save = |m: &WastegateEngine| {
        let mut w = Writer::new();
        m.save(&mut w);
        w.into_bytes()
    };
    let good = save(&m);
    let mut n = m.clone();
    n.load(&mut Reader::new(&good)).unwrap();
    // an input outside its range
    let mut forged = m.clone();
    forged.inputs.u_wg = -1.7e308;
    let e = n.load(&mut Reader::new(&save(&forged))).unwrap_err();
    assert!(e.to_string().contains("u_wg"), "{e}");
    let mut forged = m.clone();
    forged.inputs.speed = 0.0;
    assert!(n.load(&mut Reader::new(&save(&forged))).is_err());
    // an explicit parameter outside its range
    let mut forged = m.clone();
    let i = REALS.iter().position(|s| s.key == "v_im").unwrap();
    forged.overrides.push(Override::Real(i, 1e308));
    let e = n.load(&mut Reader::new(&save(&forged))).unwrap_err();
    assert!(
        e.to_string().contains("`v_im`") && e.to_string().contains("1e308"),
        "{e}"
    );
    // an index past the table
    let mut forged = m.clone();
    forged.overrides.push(Override::Real(REALS.len(), 1.0));
    assert!(n.load(&mut Reader::new(&save(&forged))).is_err());
}

#[test]
fn an_output_outside_its_range_is_reported_once_per_excursion() {
    struct Count(usize);
    impl Log for Count {
        fn log(&mut self, s: Status, m: &str) {
            assert!(s < Status::Warning, "{s:?} {m}");
        }
        fn notice(&mut self, m: &str) {
            if m.contains("declared range") {
                self.0 += 1;
            }
        }
    }
    let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
    m.initialize(0.0, &mut Quiet).unwrap();
    let mut log = Count(0);
    m.outputs.tq_e = 2e4;
    m.report_outputs(&mut log);
    m.report_outputs(&mut log);
    assert_eq!(log.0, 1);
    m.outputs.tq_e = 100.0;
    m.report_outputs(&mut log);
    m.outputs.tq_e = -2e4;
    m.report_outputs(&mut log);
    assert_eq!(log.0, 2);
}

/// The fixed-cost mode: `solver_evaluations` is 5 per internal step + 1 in every step
/// (whatever the inputs do), an FMUstate round trip continues bit for bit (it carries
/// the mode, the Jacobian and the column-group cursor), the default mode reports its
/// own varying count, and a non-finite state is an error (no discard).
#[test]
fn fixed_cost_mode_has_constant_work_restores_exactly_and_errs_on_non_finite() {
    let (evals, fixed) = (binding("solver_evaluations"), binding("fixed_cost_solver"));
    let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
    assert!(!m.get_boolean(fixed));
    m.set_boolean(fixed, true, &mut Quiet).unwrap();
    m.set_real(binding("fixed_step_size"), 2e-3, &mut Quiet)
        .unwrap();
    m.initialize(0.0, &mut Quiet).unwrap();
    assert_eq!(m.get_integer(evals), 0);
    let per_step = crate::plant::FIXED_COST_RHS_PER_STEP as i32;
    for (k, (h, u)) in [(0.01, 30.0), (0.01, 60.0), (0.001, 60.0), (0.003, 10.0)]
        .into_iter()
        .enumerate()
    {
        m.set_real(binding("u_wg"), u, &mut Quiet).unwrap();
        m.do_step(k as f64 * 0.01, h, &mut Quiet).unwrap();
        let n = crate::solver::fixed::internal_steps(h, 2e-3) as i32;
        assert_eq!(m.get_integer(evals), per_step * n + 1, "h = {h}");
    }
    let mut w = Writer::new();
    m.save(&mut w);
    let bytes = w.into_bytes();
    let mut n = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
    n.load(&mut Reader::new(&bytes)).unwrap();
    assert!(n.get_boolean(fixed) && n.get_real(binding("fixed_step_size")) == 2e-3);
    for x in [&mut m, &mut n] {
        x.set_real(binding("throttle"), 20.0, &mut Quiet).unwrap();
        x.do_step(0.1, 0.05, &mut Quiet).unwrap();
    }
    assert_eq!(
        m.get_real(binding("p_ac")).to_bits(),
        n.get_real(binding("p_ac")).to_bits()
    );

    // The default mode: its own count, not the fixed one.
    let mut a = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
    a.initialize(0.0, &mut Quiet).unwrap();
    a.do_step(0.0, 0.01, &mut Quiet).unwrap();
    assert!((1..100).contains(&a.get_integer(evals)));

    // A state that makes the RHS non-finite: an error with a message, not a discard.
    let mut p = m.plant.take().unwrap();
    let mut x = *p.state();
    x[crate::plant::engine::T_EM] = 1e300;
    p.set_state(x).unwrap();
    m.plant = Some(p);
    match m.do_step(0.15, 0.01, &mut Quiet) {
        Err(StepError::Error(e)) => assert!(e.to_string().contains("fixed-cost"), "{e}"),
        other => panic!("expected an error, got {other:?}"),
    }
}
