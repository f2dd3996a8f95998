//! Bounded work: the initialization and a step end within their budgets (counted in
//! RHS evaluations, so the outcome is the same on every machine) with a message that
//! names the inputs, the state that does not settle and the parameters to check. A
//! step's allowance grows with its progress (`plant::step_allowance`): a crawling
//! step ends after about 500 evaluations whatever its length, a long step that
//! progresses may take what it needs.

use wastegate_engine::plant::{step_allowance, step_budget, Inputs, Parameters, Plant};

/// The slow initialization of the robustness report (50-95 s before the budget):
/// the bigger turbo with the compressor wheel and the exhaust system volume at what
/// were their maxima, near the lowest speed. D_c = 0.2 m is now outside its range
/// (the model finds no steady state for such wheels at closed throttle), so this
/// drives the plant directly.
fn huge_compressor() -> Parameters {
    Parameters {
        d_c: 0.2,
        v_es: 0.2,
        ..Parameters::big_turbo()
    }
}

#[test]
fn initialization_stops_at_its_budget_and_says_why() {
    let par = huge_compressor();
    assert!(par.validate().unwrap_err().contains("`d_c` = 0.2"));
    let u = Inputs {
        u_wg: 30.0,
        throttle: 100.0,
        speed: 557.5,
    };
    let mut plant = Plant::new(par.clone());
    let e = plant
        .initialize_steady_within(&u, 20_000)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no steady state found"), "{e}");
    assert!(e.contains("557.5 rpm") && e.contains("30 %"), "{e}");
    assert!(
        e.contains("work budget") && e.contains("of 20000 RHS"),
        "{e}"
    );
    assert!(e.contains("moves fastest") && e.contains("check"), "{e}");
    // the state is left where the pre-simulation stopped: finite, usable
    assert!(plant.state().iter().all(|v| v.is_finite()));
    // the spent count in the message does not exceed the budget by more than one
    // integrator step (≤ 20 evaluations)
    let spent: u64 = e
        .split(" of 20000 RHS")
        .next()
        .and_then(|s| s.rsplit('(').next())
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or_else(|| panic!("no count in {e}"));
    assert!(spent <= 20_020, "{spent}");
}

#[test]
fn a_step_stops_at_its_budget_and_says_why() {
    // a1 = -1 m²/rad makes the throttle area negative: the parameter check refuses
    // it, so this drives the plant directly to get a step that would crawl (before
    // the budget: up to 10^6 internal steps, 2.7 s for one 10 ms step). It falls
    // behind the allowance after about 500 evaluations, for a 10 ms or a 6 s step.
    let par = Parameters {
        a1: -1.0,
        ..Parameters::default()
    };
    assert!(par.validate().unwrap_err().contains("`a1`"));
    let mut plant = Plant::new(par);
    let start = Inputs {
        u_wg: 0.0,
        throttle: 100.0,
        speed: 2500.0,
    };
    plant.initialize_steady(&start).unwrap();
    let closed = Inputs {
        throttle: 0.0,
        ..start
    };
    for h in [0.01, 1.0, 6.0] {
        let mut plant = plant.clone();
        let mut failed = None;
        for _ in 0..100 {
            let before = plant.stats().rhs_evals;
            let r = plant.advance(&closed, h);
            let spent = plant.stats().rhs_evals - before;
            assert!(spent <= 500 + 25, "h = {h}: {spent}");
            if let Err(e) = r {
                failed = Some(e.to_string());
                break;
            }
        }
        let e = failed.expect("the closed throttle with a1 = -1 falls behind the allowance");
        assert!(
            e.contains("fell behind its work allowance of 500 + 20000/s of progress"),
            "{e}"
        );
        assert!(e.contains("throttle = 0 %") && e.contains("check"), "{e}");
    }
}

#[test]
fn step_budget_grows_with_the_step_and_a_tighter_tolerance() {
    assert_eq!(step_budget(0.01, 1e-5), 700);
    assert_eq!(step_budget(1.0, 1e-5), 20_500);
    assert_eq!(step_allowance(1e-5).at(0.5), 10_500.0);
    // looser than the default: no less than at the default
    assert_eq!(step_budget(0.01, 1e-3), 700);
    // 1000x tighter: 10x the budget (rtol^(-1/3))
    assert_eq!(step_budget(0.01, 1e-8), 7000);
}

#[test]
fn the_standard_transient_never_comes_near_the_budget() {
    let mut plant = Plant::new(Parameters::default());
    let u = |u_wg, throttle| Inputs {
        u_wg,
        throttle,
        speed: 2500.0,
    };
    plant.initialize_steady(&u(30.0, 100.0)).unwrap();
    let mut worst = 0;
    for k in 0..600 {
        let (uw, th) = match k / 100 {
            0 | 2 | 4 => (30.0, 100.0),
            1 => (60.0, 100.0),
            3 => (60.0, 20.0),
            _ => (100.0, 0.0),
        };
        let before = plant.stats().rhs_evals;
        plant.advance(&u(uw, th), 0.01).unwrap();
        worst = worst.max(plant.stats().rhs_evals - before);
    }
    assert!(worst * 2 < step_budget(0.01, 1e-5), "worst {worst}");
}

/// Small deterministic generator (64-bit LCG).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[(self.next() * xs.len() as f64) as usize % xs.len()]
    }
}

#[test]
fn random_parameter_sets_stay_within_their_budgets() {
    use wastegate_engine::plant::parameters::REALS;
    let mut rng = Lcg(13);
    let (mut inits, mut steps) = (0, 0);
    for case in 0..12 {
        let mut par = if rng.next() < 0.5 {
            Parameters::default()
        } else {
            Parameters::big_turbo()
        };
        let mut changed = vec![];
        for _ in 0..4 {
            let s = &REALS[(rng.next() * REALS.len() as f64) as usize % REALS.len()];
            let inside = s.min + (s.max - s.min) * rng.next();
            let v = rng.pick(&[s.min, s.max, inside]);
            (s.set)(&mut par, v);
            changed.push((s.key, v));
        }
        if par.validate().is_err() {
            continue; // e.g. a negative throttle area: refused before any work
        }
        let throttle = 100.0 * rng.next();
        let mut u = Inputs {
            u_wg: 100.0 * rng.next(),
            throttle: rng.pick(&[0.0, 5.0, throttle, 100.0]),
            speed: 500.0 + 6500.0 * rng.next(),
        };
        let mut plant = Plant::new(par);
        if plant.initialize_steady_within(&u, 20_000).is_err() {
            continue;
        }
        inits += 1;
        for _ in 0..10 {
            let u_wg = 100.0 * rng.next();
            u.u_wg = rng.pick(&[0.0, 100.0, u_wg]);
            u.throttle = rng.pick(&[0.0, 5.0, 100.0]);
            let before = plant.stats().rhs_evals;
            let r = plant.advance(&u, 0.01);
            let spent = plant.stats().rhs_evals - before;
            assert!(
                spent <= step_budget(0.01, 1e-5) + 25,
                "case {case} {changed:?}: {spent}"
            );
            match r {
                Ok(()) => {
                    let o = plant.outputs(&u);
                    assert!(
                        [o.p_ac, o.p_im, o.t_em, o.omega_tc, o.x_wg, o.tq_e]
                            .iter()
                            .all(|v| v.is_finite()),
                        "case {case} {changed:?}: {o:?}"
                    );
                    steps += 1;
                }
                Err(e) => {
                    assert!(e.to_string().contains("check"), "{e}");
                    break;
                }
            }
        }
    }
    assert!(
        inits >= 6 && steps >= 50,
        "{inits} initializations, {steps} steps"
    );
}

/// Issue 22: the throttle slam at 7000 rpm (wastegate open, throttle 100 % → 0 %) is a
/// stiff transient of several seconds that one long step integrates in about 8 600
/// RHS evaluations per second (the old fixed budget of 500 + 6000·h discarded it at
/// 0.77 s of 1 s). One step of h = 1, 2, 4 and 6 s succeeds, within its allowance,
/// and lands where 1 ms steps do.
#[test]
fn the_throttle_slam_takes_one_long_step() {
    let start = Inputs {
        u_wg: 100.0,
        throttle: 100.0,
        speed: 7000.0,
    };
    let closed = Inputs {
        throttle: 0.0,
        ..start
    };
    let mut plant = Plant::new(Parameters::default());
    plant.initialize_steady(&start).unwrap();
    // (h, p_ac tolerance [Pa]): through 5 s the long step stays within 40 Pa; between
    // 5 and 5.5 s it drifts to about 0.45 kPa (0.3 %) from the short steps.
    for (h, tol_pa) in [(1.0, 50.0), (2.0, 50.0), (4.0, 50.0), (6.0, 1000.0)] {
        let mut long = plant.clone();
        let before = long.stats().rhs_evals;
        long.advance(&closed, h).unwrap();
        let spent = long.stats().rhs_evals - before;
        assert!(spent <= step_budget(h, 1e-5), "h = {h}: {spent}");
        assert!(
            spent as f64 > 4000.0 * h,
            "h = {h}: {spent} (the slam is not stiff?)"
        );
        let mut short = plant.clone();
        for _ in 0..(h * 1000.0) as usize {
            short.advance(&closed, 0.001).unwrap();
        }
        let (a, b) = (long.outputs(&closed), short.outputs(&closed));
        assert!(
            (a.p_ac - b.p_ac).abs() < tol_pa,
            "h = {h}: {} vs {}",
            a.p_ac,
            b.p_ac
        );
        assert!(
            (a.p_im - b.p_im).abs() < 20.0,
            "h = {h}: {} vs {}",
            a.p_im,
            b.p_im
        );
        assert!(
            (a.omega_tc - b.omega_tc).abs() < 5e-3 * b.omega_tc,
            "h = {h}: {} vs {}",
            a.omega_tc,
            b.omega_tc
        );
        // the manifold has emptied and the turbo slows: the step covered the transient
        let s = plant.outputs(&start);
        assert!(
            a.p_im < 0.5 * s.p_im && a.omega_tc < s.omega_tc,
            "h = {h}: {a:?}"
        );
    }
}
