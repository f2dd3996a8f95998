//! Open-loop u_wg steps at WOT (docs/validation.md §2.2), through `Plant::advance`.

use wastegate_engine::plant::{Inputs, Parameters, Plant};

/// Step u_wg from `u0` to `u1` at `speed` from the steady state; returns
/// (p_ic before, p_ic final, overshoot, t63) in kPa and s. Overshoot = max − final
/// for an up-step, final − min for a down-step.
fn step(par: &Parameters, speed: f64, u0: f64, u1: f64, t_end: f64) -> (f64, f64, f64, f64) {
    let mut plant = Plant::new(par.clone());
    let a = Inputs {
        u_wg: u0,
        throttle: 100.0,
        speed,
    };
    let b = Inputs { u_wg: u1, ..a };
    plant.initialize_steady(&a).unwrap();
    let p0 = plant.outputs(&a).p_ic / 1e3;
    let dt = 2e-3;
    let n = (t_end / dt).round() as usize;
    let mut trace = Vec::with_capacity(n);
    for _ in 0..n {
        plant.advance(&b, dt).unwrap();
        trace.push(plant.outputs(&b).p_ic / 1e3);
    }
    let mut fin = Plant::new(par.clone());
    fin.initialize_steady(&b).unwrap();
    let p1 = fin.outputs(&b).p_ic / 1e3;
    assert!(
        (trace[n - 1] - p1).abs() < 0.05,
        "settled {} vs steady {p1}",
        trace[n - 1]
    );
    let up = p1 > p0;
    let os = if up {
        trace.iter().cloned().fold(f64::MIN, f64::max) - p1
    } else {
        p1 - trace.iter().cloned().fold(f64::MAX, f64::min)
    };
    let target = p0 + 0.632 * (p1 - p0);
    let i63 = trace
        .iter()
        .position(|&p| if up { p >= target } else { p <= target })
        .unwrap();
    (p0, p1, os.max(0.0), (i63 + 1) as f64 * dt)
}

#[test]
fn plant_spec_6_2_remaining_steps() {
    let par = Parameters::default();
    // (N, u0, u1, p_ic before, after, overshoot, t63) of docs/validation.md §2.2
    let cases = [
        (2500.0, 20.0, 44.0, 149.3, 179.4, 0.5, 0.50),
        (2500.0, 40.0, 44.0, 172.5, 179.4, 0.8, 0.27),
        (4500.0, 40.0, 44.0, 172.3, 178.9, 1.3, 0.25),
        (4500.0, 44.0, 30.0, 178.9, 158.9, 3.3, 0.24),
    ];
    for &(n, u0, u1, pb, pa, os_ref, t63_ref) in &cases {
        let (p0, p1, os, t63) = step(&par, n, u0, u1, 7.0);
        println!("{n} rpm {u0}->{u1}: {p0:.1} -> {p1:.1} kPa, overshoot {os:.2} kPa (spec {os_ref}), t63 {t63:.3} s (spec {t63_ref})");
        assert!((p0 - pb).abs() < 0.01 * pb && (p1 - pa).abs() < 0.01 * pa);
        assert!(
            (os - os_ref).abs() < 0.1 + 0.1 * os_ref,
            "overshoot {os} vs {os_ref}"
        );
        assert!((t63 - t63_ref).abs() < 0.03, "t63 {t63} vs {t63_ref}");
    }
}

#[test]
fn plant_spec_6_2_steps_with_and_without_position_dynamics() {
    let par = Parameters::default();
    let cases = [
        (2500.0, 30.0, 44.0, 159.1, 179.4, 1.4, 0.37),
        (4500.0, 30.0, 44.0, 158.9, 178.9, 4.2, 0.25),
    ];
    for &(n, u0, u1, pb, pa, os_ref, t63_ref) in &cases {
        let (p0, p1, os, t63) = step(&par, n, u0, u1, 4.0);
        println!("{n} rpm {u0}->{u1}: {p0:.1} -> {p1:.1} kPa, overshoot {os:.2} kPa (spec {os_ref}), t63 {t63:.3} s (spec {t63_ref})");
        assert!((p0 - pb).abs() < 0.01 * pb && (p1 - pa).abs() < 0.01 * pa);
        assert!(
            (os - os_ref).abs() < 0.15 * os_ref,
            "overshoot {os} vs {os_ref}"
        );
        assert!((t63 - t63_ref).abs() < 0.05, "t63 {t63} vs {t63_ref}");
        let off = Parameters {
            position_dynamics: false,
            ..par.clone()
        };
        let (_, _, os_off, t63_off) = step(&off, n, u0, u1, 4.0);
        println!("   dynamics off: overshoot {os_off:.3} kPa, t63 {t63_off:.3} s");
        assert!(os_off < 0.05, "overshoot without dynamics {os_off}");
    }
}

#[test]
fn plant_spec_6_2_variant_beta_2_5() {
    // β = 2.5, T = 0.2 s: for the 30 → 44 % steps, overshoot 0 at 2500 rpm and
    // 2.1 kPa at 4500 rpm.
    let par = Parameters {
        beta_wg: 2.5,
        t_wg: 0.2,
        ..Parameters::default()
    };
    let (_, _, os25, _) = step(&par, 2500.0, 30.0, 44.0, 4.0);
    let (_, _, os45, _) = step(&par, 4500.0, 30.0, 44.0, 4.0);
    println!("beta 2.5: overshoot {os25:.2} / {os45:.2} kPa");
    assert!(os25 < 0.1, "{os25}");
    assert!((os45 - 2.1).abs() < 0.2, "{os45}");
}

/// The RHS evaluated for the outputs at the end of an `advance` is reused as the
/// next step's f(x) when the inputs are unchanged, bit-identically to evaluating it
/// again; and a checkpoint/restore around a step gives the same continuation.
#[test]
fn reused_rhs_and_restore_are_bit_exact() {
    let lo = Inputs {
        u_wg: 30.0,
        throttle: 100.0,
        speed: 2500.0,
    };
    let hi = Inputs { u_wg: 60.0, ..lo };
    let mut a = Plant::new(Parameters::default());
    a.initialize_steady(&lo).unwrap();
    let mut b = a.clone();
    for k in 0..60 {
        let u = if k < 30 { hi } else { lo };
        a.advance(&u, 0.01).unwrap();
        // set_state drops b's cached evaluation: b evaluates f(x) afresh every step
        let x = *b.state();
        b.set_state(x).unwrap();
        b.advance(&u, 0.01).unwrap();
        assert_eq!(a.state(), b.state(), "step {k}");
        assert_eq!(a.outputs(&u), b.outputs(&u));
    }
    // the reuse happened: one evaluation per step fewer (except at the input change)
    assert_eq!(
        b.stats().rhs_evals - a.stats().rhs_evals,
        58,
        "{:?} vs {:?}",
        a.stats(),
        b.stats()
    );
    let cp = a.checkpoint();
    let mut c = a.clone();
    a.advance(&hi, 0.05).unwrap();
    c.advance(&lo, 0.3).unwrap();
    c.restore(&cp);
    c.advance(&hi, 0.05).unwrap();
    assert_eq!(a.state(), c.state());
    assert_eq!(a.outputs(&hi), c.outputs(&hi));
    assert_eq!(a.warm_state(), c.warm_state());
}
