//! Plant API: advance over any step size, failure handling, state checks, mass
//! conservation at steady state, and the bigger-turbo set.

use wastegate_engine::plant::{derivatives, steady, Inputs, Parameters, Plant, State};

const U30: Inputs = Inputs {
    u_wg: 30.0,
    throttle: 100.0,
    speed: 2500.0,
};
const U44: Inputs = Inputs {
    u_wg: 44.0,
    throttle: 100.0,
    speed: 2500.0,
};

fn p_ic_after(h: f64, t_end: f64) -> f64 {
    let mut plant = Plant::new(Parameters::default());
    plant.initialize_steady(&U30).unwrap();
    let n = (t_end / h).round() as usize;
    for _ in 0..n {
        plant.advance(&U44, h).unwrap();
    }
    assert!((plant.time() - t_end).abs() < 1e-9);
    plant.outputs(&U44).p_ic
}

#[test]
fn plant_advance_independent_of_communication_step() {
    let reference = p_ic_after(1e-3, 1.0);
    for h in [0.01, 0.1, 0.5, 1.0] {
        let p = p_ic_after(h, 1.0);
        assert!((p - reference).abs() < 30.0, "h = {h}: {p} vs {reference}");
    }
    // tiny steps
    let mut a = Plant::new(Parameters::default());
    a.initialize_steady(&U30).unwrap();
    let mut b = a.clone();
    for _ in 0..1000 {
        a.advance(&U44, 1e-6).unwrap();
    }
    b.advance(&U44, 1e-3).unwrap();
    for i in 0..15 {
        let sc = [
            1e5, 300.0, 1e5, 300.0, 1e5, 300.0, 1e5, 300.0, 1e5, 1000.0, 1e5, 1000.0, 1e4, 10.0,
            10.0,
        ][i];
        assert!(
            ((a.state()[i] - b.state()[i]) / sc).abs() < 1e-5,
            "state {i}"
        );
    }
}

#[test]
fn plant_advance_100_s_reaches_steady_state() {
    let par = Parameters::default();
    let u = Inputs {
        u_wg: 44.0,
        throttle: 100.0,
        speed: 4500.0,
    };
    let mut plant = Plant::new(par.clone()); // cold state of docs/model.md §8.1
    plant.advance(&u, 100.0).unwrap();
    let s = steady::solve(&par, &u).unwrap();
    let o = plant.outputs(&u);
    assert!(
        (o.p_ic - s.x[4]).abs() < 1e-3 * s.x[4],
        "{} vs {}",
        o.p_ic,
        s.x[4]
    );
    assert!((o.omega_tc - s.x[12]).abs() < 1e-3 * s.x[12]);
}

#[test]
fn plant_integration_failure_reports_and_keeps_last_good_state() {
    let par = Parameters {
        j_tc: f64::NAN,
        ..Parameters::default()
    };
    let mut plant = Plant::new(par);
    let x0 = *plant.state();
    let e = plant.advance(&U44, 0.1).unwrap_err();
    assert!(e.to_string().contains("integration failed"), "{e}");
    assert!(plant.state().iter().all(|v| v.is_finite()));
    assert_eq!(*plant.state(), x0);
    assert_eq!(plant.time(), 0.0);
    assert!(plant.advance(&U44, -1.0).is_err());
    assert!(plant.advance(&U44, f64::NAN).is_err());
}

#[test]
fn plant_set_state_rejects_unphysical() {
    let mut plant = Plant::new(Parameters::default());
    let good = *plant.state();
    let mut x = good;
    x[3] = f64::NAN;
    assert!(plant.set_state(x).is_err());
    let mut x = good;
    x[8] = -1.0;
    assert!(plant.set_state(x).unwrap_err().to_string().contains('8'));
    let mut x = good;
    x[12] = 1e6;
    assert!(plant.set_state(x).is_err());
    assert_eq!(*plant.state(), good);
    plant.set_state(good).unwrap();
}

#[test]
fn plant_outputs_finite_at_extreme_states() {
    let par = Parameters::default();
    let extremes: [State; 3] = [
        State::from_column_slice(&[
            1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0, -1e3, 1e3,
        ]),
        State::from_column_slice(&[
            1e7, 3000.0, 1e7, 3000.0, 1e7, 3000.0, 1e7, 3000.0, 1e7, 3000.0, 1e7, 3000.0, 22896.5,
            1e3, -1e3,
        ]),
        State::from_column_slice(&[
            1e3, 200.0, 1e6, 500.0, 1e3, 200.0, 1e6, 500.0, 1e3, 2000.0, 1e6, 300.0, 5.0, 50.0,
            50.0,
        ]),
    ];
    for x in &extremes {
        for u in [
            U44,
            Inputs {
                u_wg: 0.0,
                throttle: 0.0,
                speed: 0.0,
            },
            Inputs {
                u_wg: 100.0,
                throttle: 100.0,
                speed: 9000.0,
            },
        ] {
            let (dx, o) = derivatives(&par, &u, x);
            assert!(dx.iter().all(|v| v.is_finite()), "{x:?} {u:?}");
            let vals = [
                o.p_ac, o.x_wg, o.p_wg, o.p_bc, o.p_ic, o.p_im, o.t_im, o.p_em, o.t_em, o.omega_tc,
                o.w_af, o.w_c, o.w_wg, o.tq_e,
            ];
            assert!(vals.iter().all(|v| v.is_finite()), "{o:?}");
            assert!((0.0..=100.0).contains(&o.x_wg));
        }
    }
}

#[test]
fn plant_steady_state_conserves_mass_and_lags_at_x_s() {
    let par = Parameters::default();
    for u in [
        U44,
        Inputs {
            u_wg: 20.0,
            throttle: 40.0,
            speed: 4500.0,
        },
    ] {
        let s = steady::solve(&par, &u).unwrap();
        let (dx, o) = derivatives(&par, &u, &s.x);
        assert!(
            dx.iter().map(|v| v.abs()).fold(0.0, f64::max) < 1e-1,
            "{dx:?}"
        );
        let w = o.w_ac;
        for (name, v) in [
            ("w_af", o.w_af),
            ("w_c", o.w_c),
            ("w_ic", o.w_ic),
            ("w_th", o.w_th),
        ] {
            assert!((v - w).abs() < 1e-7, "{name} {v} vs {w}");
        }
        assert!((o.w_t + o.w_wg - o.w_e).abs() < 1e-7 && (o.w_es - o.w_e).abs() < 1e-7);
        assert!((o.w_e - o.w_ac * (1.0 + 1.0 / (par.lambda * par.afs))).abs() < 1e-12);
        assert_eq!(s.x[13], o.x_s);
        assert_eq!(s.x[14], o.x_s);
        // turbine power = compressor power + friction
        assert!((o.tq_t - o.tq_c - par.xi_tc * o.omega_tc).abs() < 1e-6);
    }
}

#[test]
fn plant_big_turbo_variant() {
    // docs/validation.md §2.3 (variants): 3500 rpm u 30 → 44 gives 154.9 → 174.0 kPa, t63 = 0.62 s.
    let par = Parameters::big_turbo();
    let a = Inputs {
        u_wg: 30.0,
        throttle: 100.0,
        speed: 3500.0,
    };
    let b = Inputs { u_wg: 44.0, ..a };
    let mut plant = Plant::new(par.clone());
    plant.initialize_steady(&a).unwrap();
    let p0 = plant.outputs(&a).p_ic / 1e3;
    let p1 = steady::solve(&par, &b).unwrap().x[4] / 1e3;
    assert!((p0 - 154.9).abs() < 0.01 * 154.9, "{p0}");
    assert!((p1 - 174.0).abs() < 0.01 * 174.0, "{p1}");
    let target = p0 + 0.632 * (p1 - p0);
    let mut t63 = f64::NAN;
    for k in 1..=1500 {
        plant.advance(&b, 1e-3).unwrap();
        if plant.outputs(&b).p_ic / 1e3 >= target {
            t63 = k as f64 * 1e-3;
            break;
        }
    }
    println!("big turbo 3500 rpm: {p0:.1} -> {p1:.1} kPa, t63 {t63:.3} s");
    assert!((t63 - 0.62).abs() < 0.03, "t63 {t63}");
    // 4500 rpm: 152.3 → 170.3 kPa
    let c = Inputs { speed: 4500.0, ..a };
    let d = Inputs { speed: 4500.0, ..b };
    let pc = steady::solve(&par, &c).unwrap().x[4] / 1e3;
    let pd = steady::solve(&par, &d).unwrap().x[4] / 1e3;
    assert!(
        (pc - 152.3).abs() < 0.01 * 152.3 && (pd - 170.3).abs() < 0.01 * 170.3,
        "{pc} {pd}"
    );
}

#[test]
fn plant_trajectory_depends_only_on_state_and_warm_state() {
    // An FMUstate restore rebuilds the plant from (x, warm state) with its clock at 0.
    let mut a = Plant::new(Parameters::default());
    a.initialize_steady(&U30).unwrap();
    for _ in 0..37 {
        a.advance(&U44, 0.0137).unwrap();
    }
    let mut b = Plant::new(Parameters::default());
    b.set_state(*a.state()).unwrap();
    b.set_warm_state(a.warm_state());
    assert!(
        a.warm_state().jac_valid,
        "the Jacobian is reused across calls"
    );
    assert!(a.time() > 0.5 && b.time() == 0.0);
    for _ in 0..20 {
        a.advance(&U44, 0.01).unwrap();
        b.advance(&U44, 0.01).unwrap();
        assert_eq!(a.state(), b.state());
        assert_eq!(a.warm_state(), b.warm_state());
    }
}

#[test]
fn plant_steady_fallback_by_simulation() {
    // The pre-simulation fallback of initialize_steady, from the cold state, at WOT
    // and at closed throttle (the hardest case for PTC).
    let par = Parameters::default();
    for u in [
        U44,
        Inputs {
            u_wg: 30.0,
            throttle: 0.0,
            speed: 2500.0,
        },
    ] {
        let mut plant = Plant::new(par.clone());
        let cold = wastegate_engine::plant::engine::cold_state(&par, &u);
        plant
            .settle_by_simulation(&u, cold, wastegate_engine::plant::INIT_RHS_BUDGET)
            .unwrap();
        assert!(steady::is_steady(&par, &u, plant.state()));
        let mut direct = Plant::new(par.clone());
        direct.initialize_steady(&u).unwrap();
        for i in 0..13 {
            let (a, b) = (plant.state()[i], direct.state()[i]);
            assert!(
                (a - b).abs() <= 1e-4 * b.abs().max(1.0),
                "state {i}: {a} vs {b}"
            );
        }
    }
}
