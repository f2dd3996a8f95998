//! TEMPORARY stand-in for `crate::solver::DefaultIntegrator` until the solver branch
//! is merged: a 2-stage L-stable Rosenbrock method (ROS2, Verwer et al. 1999) with an
//! embedded first-order error estimate and the system's Jacobian. Removed once the
//! real integrator is available.

use crate::solver::{Integrator, OdeSystem, SolverError, SolverStats};
use nalgebra::{SMatrix, SVector};

/// Stand-in integrator (see module doc).
#[derive(Clone, Debug)]
pub struct StandInIntegrator {
    rtol: f64,
    h_next: f64,
    stats: SolverStats,
}

impl Default for StandInIntegrator {
    fn default() -> Self {
        StandInIntegrator {
            rtol: 1e-6,
            h_next: 0.0,
            stats: SolverStats::default(),
        }
    }
}

/// State dimension (nalgebra's LU needs a concrete size).
const N: usize = super::N_STATES;
const H_MIN: f64 = 1e-12;
const MAX_STEPS: u64 = 1_000_000;

impl Integrator<N> for StandInIntegrator {
    fn integrate<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t0: f64,
        t1: f64,
        x: &mut SVector<f64, N>,
    ) -> Result<(), SolverError> {
        let gamma = 1.0 + std::f64::consts::FRAC_1_SQRT_2;
        let nom = sys.nominal();
        let mut t = t0;
        let mut h = if self.h_next > 0.0 { self.h_next } else { 1e-5 };
        let mut f0 = SVector::<f64, N>::zeros();
        let mut f1 = SVector::<f64, N>::zeros();
        let mut jac = SMatrix::<f64, N, N>::zeros();
        let mut steps = 0;
        while t < t1 {
            steps += 1;
            if steps > MAX_STEPS {
                return Err(SolverError::TooManySteps { t });
            }
            let last = t + h >= t1 * (1.0 - 1e-15) || t + 1.01 * h > t1;
            let hs = if last { t1 - t } else { h };
            sys.rhs(t, x, &mut f0);
            self.stats.rhs_evals += 1;
            self.stats.rhs_evals += sys.jacobian(t, x, &f0, &mut jac) as u64;
            self.stats.jac_evals += 1;
            let w = SMatrix::<f64, N, N>::identity() - jac * (gamma * hs);
            self.stats.lu_decomps += 1;
            let lu = w.lu();
            let Some(k1) = lu.solve(&f0) else {
                return Err(SolverError::Singular { t });
            };
            let x1 = *x + k1 * hs;
            sys.rhs(t + hs, &x1, &mut f1);
            self.stats.rhs_evals += 1;
            let Some(k2) = lu.solve(&(f1 - k1 * 2.0)) else {
                return Err(SolverError::Singular { t });
            };
            let xn = *x + k1 * (1.5 * hs) + k2 * (0.5 * hs);
            let err_v = (k1 + k2) * (0.5 * hs);
            let mut err = 0.0;
            for i in 0..N {
                let sc = self.rtol * (nom[i] + x[i].abs().max(xn[i].abs()));
                err += (err_v[i] / sc).powi(2);
            }
            let err = (err / N as f64).sqrt();
            if err.is_finite() && err <= 1.0 && xn.iter().all(|v| v.is_finite()) {
                *x = xn;
                t = if last { t1 } else { t + hs };
                self.stats.steps += 1;
                let fac = (0.9 / err.max(1e-10).sqrt()).clamp(0.2, 5.0);
                h = hs * fac;
                if !last {
                    self.h_next = h;
                }
            } else {
                self.stats.rejected += 1;
                let fac = if err.is_finite() {
                    (0.9 / err.sqrt()).clamp(0.1, 0.5)
                } else {
                    0.1
                };
                h = hs * fac;
                if h < H_MIN {
                    return Err(if err.is_finite() {
                        SolverError::StepTooSmall { t }
                    } else {
                        SolverError::NonFinite { t }
                    });
                }
            }
        }
        Ok(())
    }
    fn set_rtol(&mut self, rtol: f64) {
        self.rtol = rtol;
    }
    fn stats(&self) -> SolverStats {
        self.stats
    }
    fn reset_stats(&mut self) {
        self.stats = SolverStats::default();
    }
    fn h_next(&self) -> f64 {
        self.h_next
    }
    fn set_h_next(&mut self, h: f64) {
        self.h_next = h;
    }
}
