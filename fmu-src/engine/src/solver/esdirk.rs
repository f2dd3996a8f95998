//! TR-BDF2: a 3-stage, stiffly accurate, L-stable ESDIRK method of order 2 with an
//! embedded order-3 solution, solved by simplified Newton iteration.
//!
//! R. E. Bank, W. M. Coughran, W. Fichtner, E. H. Grosse, D. J. Rose, R. K. Smith,
//! "Transient simulation of silicon devices and circuits", IEEE Trans. CAD 4 (1985)
//! 436–451 (the method); M. E. Hosea, L. F. Shampine, "Analysis and implementation
//! of TR-BDF2", Appl. Numer. Math. 20 (1996) 21–37 (the one-step ESDIRK form with
//! γ = 2 − √2, the embedded weights, and the error filter (I − h d J)⁻¹ used here,
//! as in MATLAB's ode23tb).
//!
//! Butcher tableau (d = γ/2, w = √2/4):
//! ```text
//!  0 |  0   0   0
//!  γ |  d   d   0
//!  1 |  w   w   d
//! ---+-----------
//!  b |  w   w   d              (order 2, = last row: stiffly accurate)
//!  b̂ | (1−w)/3 (3w+1)/3 d/3    (order 3)
//! ```
//! Both implicit stages have the same diagonal d, so one Jacobian and one LU of
//! I − h d J per step serve both Newton iterations and the error filter.

use super::control::{Adaptive, JacobianCache, StepFailure, StepMethod, StepOutput, Tolerance};
use super::linalg::Lu;
use super::{OdeSystem, SolverStats};
use nalgebra::SVector;
use std::f64::consts::SQRT_2;

/// γ = 2 − √2: the trapezoidal stage ends at t + γh.
const GAMMA: f64 = 2.0 - SQRT_2;
/// Diagonal coefficient d = γ/2.
const D: f64 = GAMMA / 2.0;
/// Weight w = √2/4 of the first two stages in the BDF2 stage.
const W: f64 = SQRT_2 / 4.0;
/// Error weights b̂ − b (Hosea & Shampine 1996): ((1 − 4w)/3, 1/3, −2d/3).
const E: [f64; 3] = [(1.0 - 4.0 * W) / 3.0, 1.0 / 3.0, -2.0 * D / 3.0];
/// Newton stopping test η·‖Δ‖ ≤ κ in the error norm (Hairer & Wanner II, §IV.8,
/// (8.10)–(8.11); κ between 0.01 and 0.1).
const NEWTON_KAPPA: f64 = 0.03;
/// Maximum simplified Newton iterations per stage before the step is retried smaller.
const NEWTON_MAX_ITER: usize = 8;

/// The TR-BDF2 step method.
#[derive(Clone, Copy, Debug, Default)]
pub struct TrBdf2Method;

/// Solve z = base + hd·f(ts, z) by simplified Newton with the factorised
/// M = I − hd·J, starting from `z`. Returns f at the solution, recovered from the
/// stage equation as (z − base)/(hd) (avoids amplifying the Newton residual).
#[allow(clippy::too_many_arguments)]
fn newton<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    ts: f64,
    base: &SVector<f64, N>,
    hd: f64,
    lu: &Lu<N>,
    tol: &Tolerance<N>,
    z: &mut SVector<f64, N>,
    stats: &mut SolverStats,
) -> Result<SVector<f64, N>, StepFailure> {
    let mut f = SVector::<f64, N>::zeros();
    let mut prev_norm = f64::INFINITY;
    let mut eta: f64 = 1.0;
    for it in 0..NEWTON_MAX_ITER {
        sys.rhs(ts, z, &mut f);
        stats.rhs_evals += 1;
        if !f.iter().all(|v| v.is_finite()) {
            return Err(StepFailure::NonFinite);
        }
        // Residual of z − base − hd·f(z) = 0, negated: M·Δ = base + hd·f − z.
        let mut delta = base + f * hd - *z;
        lu.solve_mut(&mut delta);
        *z += delta;
        let dn = tol.norm(&delta, base, z);
        if !dn.is_finite() {
            return Err(StepFailure::NonFinite);
        }
        if it > 0 {
            let theta = dn / prev_norm;
            if theta >= 1.0 {
                return Err(StepFailure::NoConvergence);
            }
            eta = theta / (1.0 - theta);
        }
        if eta * dn <= NEWTON_KAPPA || dn == 0.0 {
            return Ok((*z - base) / hd);
        }
        prev_norm = dn;
    }
    Err(StepFailure::NoConvergence)
}

impl StepMethod for TrBdf2Method {
    const NAME: &'static str = "TR-BDF2";
    const ERROR_ORDER: f64 = 3.0;

    fn step<const N: usize, S: OdeSystem<N>>(
        &self,
        sys: &S,
        t: f64,
        h: f64,
        x: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        tol: &Tolerance<N>,
        cache: &mut JacobianCache<N>,
        stats: &mut SolverStats,
    ) -> Result<StepOutput<N>, StepFailure> {
        let hd = h * D;
        // Iteration matrix I − hd·J.
        let lu = cache.iteration_lu(sys, t, x, f0, 1.0, hd, stats)?;

        // Stage 2 (trapezoidal rule to t + γh), predictor: explicit Euler.
        let base2 = x + f0 * hd;
        let mut z2 = x + f0 * (GAMMA * h);
        let f2 = newton(sys, t + GAMMA * h, &base2, hd, lu, tol, &mut z2, stats)?;

        // Stage 3 (BDF2 to t + h), predictor: the stage-2 slope continued.
        let base3 = x + (f0 + f2) * (W * h);
        let mut z3 = base3 + f2 * hd;
        let f3 = newton(sys, t + h, &base3, hd, lu, tol, &mut z3, stats)?;

        let mut err = (f0 * E[0] + f2 * E[1] + f3 * E[2]) * h;
        lu.solve_mut(&mut err);
        Ok(StepOutput {
            x_new: z3,
            err,
            f_new: None,
        })
    }
}

/// Adaptive TR-BDF2 integrator for systems of dimension `N`.
pub type TrBdf2<const N: usize> = Adaptive<N, TrBdf2Method>;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::test_problems::*;
    use crate::solver::Integrator;

    #[test]
    fn trbdf2_tableau_order_conditions() {
        let b = [W, W, D];
        let bh = [(1.0 - W) / 3.0, (3.0 * W + 1.0) / 3.0, D / 3.0];
        let c = [0.0, GAMMA, 1.0];
        let a = [[0.0, 0.0, 0.0], [D, D, 0.0], [W, W, D]];
        let dot = |u: &[f64; 3], v: &[f64; 3]| u.iter().zip(v).map(|(p, q)| p * q).sum::<f64>();
        let ac: [f64; 3] = std::array::from_fn(|i| dot(&a[i], &c));
        let c2: [f64; 3] = std::array::from_fn(|i| c[i] * c[i]);
        let tol = 1e-15;
        // b: order 2.
        assert!((b.iter().sum::<f64>() - 1.0).abs() < tol);
        assert!((dot(&b, &c) - 0.5).abs() < tol);
        // b̂: order 3.
        assert!((bh.iter().sum::<f64>() - 1.0).abs() < tol);
        assert!((dot(&bh, &c) - 0.5).abs() < tol);
        assert!((dot(&bh, &c2) - 1.0 / 3.0).abs() < tol);
        assert!((dot(&bh, &ac) - 1.0 / 6.0).abs() < tol);
        // Row sums = nodes.
        for i in 0..3 {
            assert!((a[i].iter().sum::<f64>() - c[i]).abs() < tol);
        }
        for i in 0..3 {
            assert!((E[i] - (bh[i] - b[i])).abs() < tol);
        }
    }

    common_tests!(TrBdf2Method, order = 2.0, stiff = true);
    stiff_tests!(TrBdf2Method);
}
