//! Test problems and the test suite shared by all methods (`common_tests!`).

use super::control::{Adaptive, JacobianCache, StepMethod, Tolerance};
use super::{Integrator, OdeSystem, SolverError, SolverStats};
use nalgebra::SVector;

/// x1' = x2, x2' = −x1, x3' = −x3 + t; x(0) = (1, 0, 1):
/// x = (cos t, −sin t, t − 1 + 2e^{−t}). Linear, non-autonomous.
pub struct Linear;

impl Linear {
    pub fn exact(t: f64) -> SVector<f64, 3> {
        SVector::<f64, 3>::new(t.cos(), -t.sin(), t - 1.0 + 2.0 * (-t).exp())
    }
}

impl OdeSystem<3> for Linear {
    fn rhs(&self, t: f64, x: &SVector<f64, 3>, d: &mut SVector<f64, 3>) {
        d[0] = x[1];
        d[1] = -x[0];
        d[2] = -x[2] + t;
    }
    fn nominal(&self) -> SVector<f64, 3> {
        SVector::<f64, 3>::from_element(1.0)
    }
}

/// x' = 1: the solution is x(t) = x(0) + t for every consistent method, so x
/// after `integrate` shows where the integration ended.
pub struct Clock;

impl OdeSystem<1> for Clock {
    fn rhs(&self, _t: f64, _x: &SVector<f64, 1>, d: &mut SVector<f64, 1>) {
        d[0] = 1.0;
    }
    fn nominal(&self) -> SVector<f64, 1> {
        SVector::<f64, 1>::from_element(1.0)
    }
}

/// Stiff eigenvalue of [`StiffLinear`] \[1/s\].
pub const LAMBDA: f64 = -1.0e4;

/// Prothero–Robinson component with λ = −1e4 plus a slow decaying component:
/// x1' = λ(x1 − cos t) − sin t, x2' = −x2; x(0) = (1, 1):
/// x = (cos t, e^{−t}).
pub struct StiffLinear;

impl StiffLinear {
    pub fn exact(t: f64) -> SVector<f64, 2> {
        SVector::<f64, 2>::new(t.cos(), (-t).exp())
    }
}

impl OdeSystem<2> for StiffLinear {
    fn rhs(&self, t: f64, x: &SVector<f64, 2>, d: &mut SVector<f64, 2>) {
        d[0] = LAMBDA * (x[0] - t.cos()) - t.sin();
        d[1] = -x[1];
    }
    fn nominal(&self) -> SVector<f64, 2> {
        SVector::<f64, 2>::from_element(1.0)
    }
}

/// Robertson's chemical kinetics (Hairer & Wanner II, §IV.1, (1.3)).
pub struct Robertson;

/// Robertson reference at t = 40 (Hairer & Wanner II, §IV.10 / the CWI "Test Set
/// for IVP Solvers"): y1, y2 (y3 = 1 − y1 − y2).
pub const ROBERTSON_T40: [f64; 2] = [0.715_827_068_719_313_5, 9.185_534_764_557e-6];

impl OdeSystem<3> for Robertson {
    fn rhs(&self, _t: f64, y: &SVector<f64, 3>, d: &mut SVector<f64, 3>) {
        let r1 = 0.04 * y[0];
        let r2 = 1.0e4 * y[1] * y[2];
        let r3 = 3.0e7 * y[1] * y[1];
        d[0] = -r1 + r2;
        d[1] = r1 - r2 - r3;
        d[2] = r3;
    }
    fn nominal(&self) -> SVector<f64, 3> {
        SVector::<f64, 3>::new(1.0, 1e-5, 1.0)
    }
}

/// Van der Pol oscillator in the scaled form of Hairer & Wanner II, §IV.10
/// ("VDPOL", ε = 1e-6, i.e. μ = 1000): y1' = y2, y2' = ((1 − y1²)y2 − y1)/ε,
/// y(0) = (2, −0.66).
pub struct VanDerPol;

/// VDPOL reference at t = 2 (CWI "Test Set for IVP Solvers", problem VDPOL).
pub const VDPOL_T2: [f64; 2] = [1.706_167_732_170_483, -0.892_809_701_024_797_5];

impl OdeSystem<2> for VanDerPol {
    fn rhs(&self, _t: f64, y: &SVector<f64, 2>, d: &mut SVector<f64, 2>) {
        d[0] = y[1];
        d[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / 1e-6;
    }
    fn nominal(&self) -> SVector<f64, 2> {
        SVector::<f64, 2>::from_element(1.0)
    }
}

/// x' = −x for t < 0.5; NaN afterwards (models a model that breaks down).
pub struct NanAfterHalf;

impl OdeSystem<1> for NanAfterHalf {
    fn rhs(&self, t: f64, x: &SVector<f64, 1>, d: &mut SVector<f64, 1>) {
        d[0] = if t < 0.5 { -x[0] } else { f64::NAN };
    }
    fn nominal(&self) -> SVector<f64, 1> {
        SVector::<f64, 1>::from_element(1.0)
    }
}

/// x' = x², x(0) = 1: blows up at t = 1.
pub struct BlowUp;

impl OdeSystem<1> for BlowUp {
    fn rhs(&self, _t: f64, x: &SVector<f64, 1>, d: &mut SVector<f64, 1>) {
        d[0] = x[0] * x[0];
    }
    fn nominal(&self) -> SVector<f64, 1> {
        SVector::<f64, 1>::from_element(1.0)
    }
}

/// Global error at t = 1 of `n` fixed steps of `M` on [`Linear`].
pub fn fixed_step_error<M: StepMethod>(n: usize) -> f64 {
    let m = M::default();
    let sys = Linear;
    let tol = Tolerance::new(1e-6, &sys.nominal());
    let mut stats = SolverStats::default();
    let h = 1.0 / n as f64;
    let mut x = Linear::exact(0.0);
    let mut f = SVector::<f64, 3>::zeros();
    for k in 0..n {
        let t = k as f64 * h;
        sys.rhs(t, &x, &mut f);
        x = m
            .step(
                &sys,
                t,
                h,
                &x,
                &f,
                &tol,
                &mut JacobianCache::default(),
                &mut stats,
            )
            .unwrap()
            .x_new;
    }
    (x - Linear::exact(1.0)).amax()
}

/// Norm of the error estimate of one step of size h from t = 0 on [`Linear`].
pub fn one_step_estimate<M: StepMethod>(h: f64) -> f64 {
    let m = M::default();
    let sys = Linear;
    let tol = Tolerance::new(1e-6, &sys.nominal());
    let mut stats = SolverStats::default();
    let x = Linear::exact(0.0);
    let mut f = SVector::<f64, 3>::zeros();
    sys.rhs(0.0, &x, &mut f);
    m.step(
        &sys,
        0.0,
        h,
        &x,
        &f,
        &tol,
        &mut JacobianCache::default(),
        &mut stats,
    )
    .unwrap()
    .err
    .amax()
}

/// The global accuracy expected at `rtol` for a method of order `p`: rtol^(p/k)
/// with k = ERROR_ORDER. Methods that propagate the higher-order solution (local
/// extrapolation: DOPRI5, ROS34PW2) have p = k, so this is rtol; TR-BDF2 propagates
/// the order-2 solution and estimates its h³ local error, so it is rtol^(2/3).
pub fn accuracy_scale<M: StepMethod>(rtol: f64, p: f64) -> f64 {
    rtol.powf(p / M::ERROR_ORDER)
}

/// Observed order of convergence log2(e(h)/e(h/2)).
pub fn observed_order(e_h: f64, e_h2: f64) -> f64 {
    (e_h / e_h2).log2()
}

/// Integrate `sys` over [t0, t1] in `n` equal calls.
pub fn integrate_in_calls<const N: usize, I: Integrator<N>, S: OdeSystem<N>>(
    integ: &mut I,
    sys: &S,
    t0: f64,
    t1: f64,
    n: usize,
    x: &mut SVector<f64, N>,
) -> Result<(), SolverError> {
    for k in 0..n {
        let a = t0 + (t1 - t0) * k as f64 / n as f64;
        let b = if k + 1 == n {
            t1
        } else {
            t0 + (t1 - t0) * (k + 1) as f64 / n as f64
        };
        integ.integrate(sys, a, b, x)?;
    }
    Ok(())
}

/// An adaptive integrator of method `M` with tolerance `rtol`.
pub fn adaptive<const N: usize, M: StepMethod>(rtol: f64) -> Adaptive<N, M> {
    Adaptive::<N, M>::with_rtol(rtol)
}

/// Tests every method must pass. `order` = classical order of the propagated
/// solution; `stiff` = whether the method is meant for stiff problems.
macro_rules! common_tests {
    ($m:ty, order = $p:expr, stiff = $stiff:expr) => {
        #[test]
        fn common_fixed_step_order_of_accuracy() {
            let (e1, e2) = (fixed_step_error::<$m>(16), fixed_step_error::<$m>(32));
            let q = observed_order(e1, e2);
            assert!(
                (q - $p).abs() < 0.35,
                "observed order {q} (errors {e1:e}, {e2:e}), expected {}",
                $p
            );
        }

        #[test]
        fn common_error_estimate_order() {
            // Local error estimate ∝ h^ERROR_ORDER.
            let (e1, e2) = (one_step_estimate::<$m>(0.1), one_step_estimate::<$m>(0.05));
            let q = observed_order(e1, e2);
            let k = <$m as $crate::solver::StepMethod>::ERROR_ORDER;
            assert!((q - k).abs() < 0.4, "estimate order {q}, expected {k}");
        }

        #[test]
        fn common_tolerance_proportionality() {
            let sys = Linear;
            let mut errs = [0.0; 3];
            for (i, rtol) in [1e-4, 1e-6, 1e-8].into_iter().enumerate() {
                let mut integ = adaptive::<3, $m>(rtol);
                let mut x = Linear::exact(0.0);
                integ.integrate(&sys, 0.0, 5.0, &mut x).unwrap();
                errs[i] = (x - Linear::exact(5.0)).amax();
                let scale = accuracy_scale::<$m>(rtol, $p);
                assert!(errs[i] < 50.0 * scale, "rtol {rtol}: error {:e}", errs[i]);
            }
            // Tightening the tolerance 100× must gain at least 10× in accuracy.
            assert!(
                errs[1] < errs[0] / 10.0 && errs[2] < errs[1] / 10.0,
                "{errs:?}"
            );
        }

        #[test]
        fn common_ends_exactly_at_t1() {
            let mut integ = adaptive::<1, $m>(1e-6);
            let mut x = SVector::<f64, 1>::zeros();
            let t1 = 0.734_5;
            integ.integrate(&Clock, 0.0, t1, &mut x).unwrap();
            assert!((x[0] - t1).abs() <= 4.0 * f64::EPSILON, "{} vs {t1}", x[0]);
            // A tiny interval after a long one still ends exactly.
            integ.integrate(&Clock, t1, t1 + 1e-9, &mut x).unwrap();
            assert!((x[0] - (t1 + 1e-9)).abs() <= 4.0 * f64::EPSILON);
        }

        #[test]
        fn common_empty_interval_and_bad_h_next_are_harmless() {
            let mut integ = adaptive::<3, $m>(1e-6);
            let mut x = Linear::exact(0.0);
            integ.integrate(&Linear, 1.0, 1.0, &mut x).unwrap();
            assert_eq!(x, Linear::exact(0.0));
            assert_eq!(integ.stats().rhs_evals, 0);
            integ.set_h_next(f64::NAN);
            assert_eq!(integ.h_next(), 0.0);
            integ.set_h_next(-1.0);
            assert_eq!(integ.h_next(), 0.0);
            // h_next = 0 → the starting-step heuristic; still accurate.
            integ.integrate(&Linear, 0.0, 1.0, &mut x).unwrap();
            assert!((x - Linear::exact(1.0)).amax() < 1e-3);
            assert!(integ.h_next() > 0.0);
        }

        #[test]
        fn common_h_next_is_the_proposal_not_the_shortened_step() {
            // Over [0, 10] of the slowly varying Linear problem the controller grows
            // the step well beyond a 1e-3 communication interval; a short call must
            // not collapse h_next to the interval length.
            let sys = Linear;
            let mut integ = adaptive::<3, $m>(1e-4);
            let mut x = Linear::exact(0.0);
            integ.integrate(&sys, 0.0, 1.0, &mut x).unwrap();
            let h_long = integ.h_next();
            integ.integrate(&sys, 1.0, 1.001, &mut x).unwrap();
            assert!(
                integ.h_next() > 0.01,
                "h_next {} (before {h_long})",
                integ.h_next()
            );
        }

        #[test]
        fn common_bit_exact_restart_from_x_and_warm_state() {
            let sys = StiffLinear;
            let mut a = adaptive::<2, $m>(1e-5);
            let mut x = StiffLinear::exact(0.0);
            a.integrate(&sys, 0.0, 0.3, &mut x).unwrap();
            // Save the FMU state: x and the warm state (and rtol), through the
            // serialised form.
            let (xs, ws) = (x, a.warm_state());
            let hs = ws.h_next;
            a.integrate(&sys, 0.3, 0.7, &mut x).unwrap();
            let mut b = adaptive::<2, $m>(1e-5);
            b.set_warm_state($crate::solver::WarmState::from_f64s(&ws.to_f64s()).unwrap());
            let mut y = xs;
            b.integrate(&sys, 0.3, 0.7, &mut y).unwrap();
            assert_eq!(x, y);
            assert_eq!(a.h_next().to_bits(), b.h_next().to_bits());
            assert_eq!(a.warm_state(), b.warm_state());
            // And a different h_next gives a (slightly) different trajectory, so the
            // test above can fail.
            let mut c = adaptive::<2, $m>(1e-5);
            c.set_h_next(hs * 0.37);
            let mut z = xs;
            c.integrate(&sys, 0.3, 0.7, &mut z).unwrap();
            assert_ne!(x, z);
        }

        #[test]
        fn common_split_calls_match_one_call() {
            let sys = Linear;
            let rtol = 1e-7;
            let mut one = adaptive::<3, $m>(rtol);
            let mut x1 = Linear::exact(0.0);
            one.integrate(&sys, 0.0, 2.0, &mut x1).unwrap();
            let mut many = adaptive::<3, $m>(rtol);
            let mut x2 = Linear::exact(0.0);
            integrate_in_calls(&mut many, &sys, 0.0, 2.0, 200, &mut x2).unwrap();
            let d = (x1 - x2).amax();
            let scale = accuracy_scale::<$m>(rtol, $p);
            assert!(d < 20.0 * scale, "one call vs 200 calls differ by {d:e}");
            let exact = Linear::exact(2.0);
            assert!((x2 - exact).amax() < 20.0 * scale);
        }

        #[test]
        fn common_non_finite_rhs_is_an_error() {
            let mut integ = adaptive::<1, $m>(1e-6);
            let mut x = SVector::<f64, 1>::new(1.0);
            match integ.integrate(&NanAfterHalf, 0.0, 1.0, &mut x) {
                Err($crate::solver::SolverError::NonFinite { t }) => {
                    assert!((0.45..=0.5).contains(&t), "t = {t}");
                }
                other => panic!("expected NonFinite, got {other:?}"),
            }
            // x is left at the last accepted point, finite and ≈ e^{-t}.
            assert!(x[0].is_finite() && (x[0] - (-0.5f64).exp()).abs() < 0.05);
            // Non-finite already at t0.
            let mut y = SVector::<f64, 1>::new(1.0);
            assert_eq!(
                integ.integrate(&NanAfterHalf, 0.6, 1.0, &mut y),
                Err($crate::solver::SolverError::NonFinite { t: 0.6 })
            );
        }

        #[test]
        fn common_blow_up_is_an_error() {
            let mut integ = adaptive::<1, $m>(1e-6);
            let mut x = SVector::<f64, 1>::new(1.0);
            let r = integ.integrate(&BlowUp, 0.0, 2.0, &mut x);
            match r {
                Err($crate::solver::SolverError::StepTooSmall { t })
                | Err($crate::solver::SolverError::NonFinite { t })
                | Err($crate::solver::SolverError::Singular { t }) => {
                    assert!((0.9..=1.01).contains(&t), "t = {t}")
                }
                other => panic!("expected an error, got {other:?}"),
            }
        }

        #[test]
        fn common_too_many_steps_is_an_error() {
            let mut integ = adaptive::<3, $m>(1e-8);
            integ.set_max_steps(10);
            let mut x = Linear::exact(0.0);
            assert!(matches!(
                integ.integrate(&Linear, 0.0, 10.0, &mut x),
                Err($crate::solver::SolverError::TooManySteps { .. })
            ));
        }

        #[test]
        fn common_stiff_linear_step_count() {
            // λ = −1e4 with a slow component over 10 s.
            let sys = StiffLinear;
            let mut integ = adaptive::<2, $m>(1e-6);
            let mut x = StiffLinear::exact(0.0);
            integ.integrate(&sys, 0.0, 10.0, &mut x).unwrap();
            let st = integ.stats();
            let err = (x - StiffLinear::exact(10.0)).amax();
            assert!(err < 1e-4, "error {err:e}");
            if $stiff {
                assert!(st.steps < 2_000, "stiff method took {} steps", st.steps);
            } else {
                // Explicit: stability-limited, h ≲ 3.3/|λ| → ≳ 3e4 steps over 10 s.
                assert!(st.steps > 20_000, "explicit method took {} steps", st.steps);
            }
        }
    };
}
pub(crate) use common_tests;

/// Tests only for the stiff methods.
macro_rules! stiff_tests {
    ($m:ty) => {
        #[test]
        fn stiff_robertson_against_reference() {
            let mut integ = adaptive::<3, $m>(1e-7);
            let mut y = SVector::<f64, 3>::new(1.0, 0.0, 0.0);
            integ.integrate(&Robertson, 0.0, 40.0, &mut y).unwrap();
            let [y1, y2] = ROBERTSON_T40;
            assert!((y[0] - y1).abs() < 1e-5, "y1 {} vs {y1}", y[0]);
            assert!((y[1] / y2 - 1.0).abs() < 1e-3, "y2 {} vs {y2}", y[1]);
            assert!((y.sum() - 1.0).abs() < 1e-10, "mass {}", y.sum());
            assert!(integ.stats().steps < 1_000, "{:?}", integ.stats());
        }

        #[test]
        fn stiff_van_der_pol_mu_1000_against_reference() {
            let mut integ = adaptive::<2, $m>(1e-8);
            let mut y = SVector::<f64, 2>::new(2.0, -0.66);
            integ.integrate(&VanDerPol, 0.0, 2.0, &mut y).unwrap();
            let [y1, y2] = VDPOL_T2;
            assert!((y[0] - y1).abs() < 1e-4, "y1 {} vs {y1}", y[0]);
            assert!((y[1] - y2).abs() < 1e-3, "y2 {} vs {y2}", y[1]);
            // A work bound (rhs evaluations, including Jacobians) rather than a step
            // bound: with Jacobian reuse a W-method takes more, cheaper steps here
            // (ROS34PW2: 16.7k steps / 117k rhs with a fresh Jacobian every step,
            // 27.3k steps / 115k rhs with the default reuse).
            assert!(integ.stats().rhs_evals < 150_000, "{:?}", integ.stats());
        }

        #[test]
        fn stiff_large_steps_are_stable() {
            // One call with a step 1e4 × beyond the explicit stability limit.
            let sys = StiffLinear;
            let mut integ = adaptive::<2, $m>(1e-3);
            integ.set_h_next(1.0);
            let mut x = SVector::<f64, 2>::new(2.0, 1.0); // off the slow manifold
            integ.integrate(&sys, 0.0, 1.0, &mut x).unwrap();
            assert!((x - StiffLinear::exact(1.0)).amax() < 1e-2, "{x:?}");
        }
    };
}
pub(crate) use stiff_tests;
