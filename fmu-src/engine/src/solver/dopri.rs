//! Explicit Dormand–Prince 5(4) Runge–Kutta method (first same as last).
//!
//! J. R. Dormand, P. J. Prince, "A family of embedded Runge–Kutta formulae",
//! J. Comput. Appl. Math. 6 (1980) 19–26; coefficients as in Hairer, Nørsett &
//! Wanner, *Solving ODEs I*, 2nd ed., Table II.5.2 (DOPRI5).
//!
//! The non-stiff reference: its stability region ends near hλ ≈ −3.3, so on a
//! stiff problem the step is limited by stability, not accuracy.

use super::control::{Adaptive, JacobianCache, StepFailure, StepMethod, StepOutput, Tolerance};
use super::{OdeSystem, SolverStats};
use nalgebra::SVector;

/// Nodes c_i.
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
/// Coupling coefficients a_ij (row i = stage i; the last row = the 5th-order weights).
const A: [[f64; 6]; 7] = [
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Error weights e_i = b_i − b̂_i (5th-order minus embedded 4th-order weights).
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// The DOPRI5 step method.
#[derive(Clone, Copy, Debug, Default)]
pub struct Dopri5Method;

impl StepMethod for Dopri5Method {
    const NAME: &'static str = "DOPRI5";
    const ERROR_ORDER: f64 = 5.0;

    fn step<const N: usize, S: OdeSystem<N>>(
        &self,
        sys: &S,
        t: f64,
        h: f64,
        x: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        _tol: &Tolerance<N>,
        _cache: &mut JacobianCache<N>,
        stats: &mut SolverStats,
    ) -> Result<StepOutput<N>, StepFailure> {
        let mut k = [SVector::<f64, N>::zeros(); 7];
        k[0] = *f0;
        let mut xs = SVector::<f64, N>::zeros();
        for i in 1..7 {
            xs.copy_from(x);
            for j in 0..i {
                if A[i][j] != 0.0 {
                    xs.axpy(h * A[i][j], &k[j], 1.0);
                }
            }
            let mut f = SVector::<f64, N>::zeros();
            sys.rhs(t + C[i] * h, &xs, &mut f);
            stats.rhs_evals += 1;
            if !f.iter().all(|v| v.is_finite()) {
                return Err(StepFailure::NonFinite);
            }
            k[i] = f;
        }
        // Stage 7 is evaluated at the 5th-order solution: xs = x_new, k[6] = f(x_new).
        let mut err = SVector::<f64, N>::zeros();
        for (ki, ei) in k.iter().zip(E) {
            err.axpy(h * ei, ki, 1.0);
        }
        Ok(StepOutput {
            x_new: xs,
            err,
            f_new: Some(k[6]),
        })
    }
}

/// Adaptive DOPRI5 integrator for systems of dimension `N`.
pub type Dopri5<const N: usize> = Adaptive<N, Dopri5Method>;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::test_problems::*;
    use crate::solver::Integrator;

    #[test]
    fn dopri5_tableau_consistency() {
        for i in 0..7 {
            let row: f64 = A[i].iter().sum();
            assert!((row - C[i]).abs() < 1e-15, "row {i}");
        }
        assert!(E.iter().sum::<f64>().abs() < 1e-15);
    }

    common_tests!(Dopri5Method, order = 5.0, stiff = false);
}
