//! Linearly implicit Rosenbrock(-W) methods with an embedded error estimate.
//!
//! A method is given by its tableau in the form of Hairer & Wanner, *Solving
//! Ordinary Differential Equations II*, 2nd ed., Springer 1996, §IV.7, eq. (7.4):
//! coefficients α_ij (strictly lower), γ_ij (lower, constant diagonal γ), weights
//! b_i and embedded weights b̂_i. [`Rosenbrock::default`] converts it once to the
//! transformed form (7.25) that needs no matrix–vector products with J:
//!
//! (I/(hγ) − J) U_i = f(t + α_i h, x + Σ_j a_ij U_j) + Σ_j (c_ij/h) U_j + γ_i h ∂f/∂t,
//! x_new = x + Σ m_i U_i,  err = Σ (m_i − m̂_i) U_i,
//!
//! with (a_ij) = (α_ij) Γ⁻¹, (c_ij) = diag(1/γ) − Γ⁻¹, m = b Γ⁻¹, m̂ = b̂ Γ⁻¹,
//! α_i = Σ_j α_ij, γ_i = Σ_j γ_ij.
//!
//! Each step evaluates a fresh finite-difference (or analytic) Jacobian and ∂f/∂t at
//! the step start and factorises the iteration matrix once; nothing is cached
//! between steps, so a step depends only on (t, x, h).

use super::control::{Adaptive, JacobianCache, StepFailure, StepMethod, StepOutput, Tolerance};
use super::linalg::Lu;
use super::{OdeSystem, SolverStats};
use nalgebra::{SMatrix, SVector};
use std::marker::PhantomData;

/// The coefficients of an `S`-stage Rosenbrock method in the (α, γ, b, b̂) form of
/// Hairer & Wanner II, (7.4).
pub trait RosenbrockTableau<const S: usize>: Clone + Default + std::fmt::Debug {
    /// Short name.
    const NAME: &'static str;
    /// Error-estimate exponent min(p, p̂) + 1.
    const ERROR_ORDER: f64;
    /// Diagonal γ = γ_ii.
    const GAMMA_DIAG: f64;
    /// α_ij, strictly lower triangular (row i = stage i).
    const ALPHA: [[f64; S]; S];
    /// γ_ij below the diagonal (the diagonal entries are ignored).
    const GAMMA: [[f64; S]; S];
    /// Weights b_i of the propagated solution.
    const B: [f64; S];
    /// Weights b̂_i of the embedded solution.
    const B_HAT: [f64; S];
}

/// ROS34PW2: 4 stages, order 3, embedded order 2, L-stable (R(∞) = 0), stiffly
/// accurate, and a W-method (order 3 also with an approximate Jacobian).
/// J. Rang, L. Angermann, "New Rosenbrock W-methods of order 3 for partial
/// differential algebraic equations of index 1", BIT Numer. Math. 45 (2005)
/// 761–787, Table "ROS34PW2".
#[derive(Clone, Copy, Debug, Default)]
pub struct Ros34pw2Tableau;

// Digits as published (16 significant), even where they exceed f64 precision.
#[allow(clippy::excessive_precision)]
impl RosenbrockTableau<4> for Ros34pw2Tableau {
    const NAME: &'static str = "ROS34PW2";
    const ERROR_ORDER: f64 = 3.0;
    const GAMMA_DIAG: f64 = 4.358_665_215_084_590e-1;
    const ALPHA: [[f64; 4]; 4] = [
        [0.0, 0.0, 0.0, 0.0],
        [8.717_330_430_169_180e-1, 0.0, 0.0, 0.0],
        [
            8.445_706_001_536_942e-1,
            -1.129_906_423_648_418e-1,
            0.0,
            0.0,
        ],
        [0.0, 0.0, 1.0, 0.0],
    ];
    const GAMMA: [[f64; 4]; 4] = [
        [0.0, 0.0, 0.0, 0.0],
        [-8.717_330_430_169_180e-1, 0.0, 0.0, 0.0],
        [
            -9.033_805_701_304_408e-1,
            5.418_067_238_809_533e-2,
            0.0,
            0.0,
        ],
        [
            2.421_238_070_609_535e-1,
            -1.223_250_583_904_515,
            5.452_602_553_351_021e-1,
            0.0,
        ],
    ];
    const B: [f64; 4] = [
        2.421_238_070_609_535e-1,
        -1.223_250_583_904_515,
        1.545_260_255_335_102,
        4.358_665_215_084_590e-1,
    ];
    const B_HAT: [f64; 4] = [
        3.781_090_314_581_937e-1,
        -9.604_229_221_242_318e-2,
        0.5,
        2.179_332_607_542_295e-1,
    ];
}

/// A Rosenbrock step method with `S` stages and tableau `T`, holding the
/// transformed coefficients (computed once in `default`).
#[derive(Clone, Debug)]
pub struct Rosenbrock<const S: usize, T: RosenbrockTableau<S>> {
    /// a_ij = (α Γ⁻¹)_ij.
    a: [[f64; S]; S],
    /// c_ij = (diag(1/γ) − Γ⁻¹)_ij.
    c: [[f64; S]; S],
    /// m = b Γ⁻¹.
    m: [f64; S],
    /// m − m̂.
    e: [f64; S],
    /// α_i = Σ_j α_ij (stage times).
    alpha_sum: [f64; S],
    /// γ_i = Σ_j γ_ij including the diagonal.
    gamma_sum: [f64; S],
    _tableau: PhantomData<T>,
}

impl<const S: usize, T: RosenbrockTableau<S>> Default for Rosenbrock<S, T> {
    fn default() -> Self {
        let g = T::GAMMA_DIAG;
        let mut gam = SMatrix::<f64, S, S>::zeros();
        let mut alp = SMatrix::<f64, S, S>::zeros();
        for i in 0..S {
            for j in 0..i {
                gam[(i, j)] = T::GAMMA[i][j];
                alp[(i, j)] = T::ALPHA[i][j];
            }
            gam[(i, i)] = g;
        }
        // Inverse of the lower-triangular Γ by forward substitution, column by column.
        let mut ginv = SMatrix::<f64, S, S>::zeros();
        for col in 0..S {
            for i in 0..S {
                let mut s = if i == col { 1.0 } else { 0.0 };
                for j in 0..i {
                    s -= gam[(i, j)] * ginv[(j, col)];
                }
                ginv[(i, col)] = s / gam[(i, i)];
            }
        }
        let amat = alp * ginv;
        let mut a = [[0.0; S]; S];
        let mut c = [[0.0; S]; S];
        let mut m = [0.0; S];
        let mut e = [0.0; S];
        let mut alpha_sum = [0.0; S];
        let mut gamma_sum = [0.0; S];
        for i in 0..S {
            for j in 0..i {
                a[i][j] = amat[(i, j)];
                c[i][j] = -ginv[(i, j)];
            }
            for j in 0..S {
                m[i] += T::B[j] * ginv[(j, i)];
                e[i] += (T::B[j] - T::B_HAT[j]) * ginv[(j, i)];
                alpha_sum[i] += alp[(i, j)];
                gamma_sum[i] += gam[(i, j)];
            }
        }
        Rosenbrock {
            a,
            c,
            m,
            e,
            alpha_sum,
            gamma_sum,
            _tableau: PhantomData,
        }
    }
}

impl<const S: usize, T: RosenbrockTableau<S>> StepMethod for Rosenbrock<S, T> {
    const NAME: &'static str = T::NAME;
    const ERROR_ORDER: f64 = T::ERROR_ORDER;

    fn step<const N: usize, Sys: OdeSystem<N>>(
        &self,
        sys: &Sys,
        t: f64,
        h: f64,
        x: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        _tol: &Tolerance<N>,
        cache: &mut JacobianCache<N>,
        stats: &mut SolverStats,
    ) -> Result<StepOutput<N>, StepFailure> {
        let dfdt = *cache.time_derivative(sys, t, x, f0, stats);
        let mut iter = -*cache.jacobian(sys, t, x, f0, stats);
        let d = 1.0 / (h * T::GAMMA_DIAG);
        for i in 0..N {
            iter[(i, i)] += d;
        }
        let lu = Lu::new(iter).ok_or(StepFailure::Singular)?;
        stats.lu_decomps += 1;

        let mut u = [SVector::<f64, N>::zeros(); S];
        let mut xs = SVector::<f64, N>::zeros();
        let mut rhs = SVector::<f64, N>::zeros();
        for i in 0..S {
            if i == 0 {
                rhs.copy_from(f0);
            } else {
                xs.copy_from(x);
                for (j, uj) in u.iter().enumerate().take(i) {
                    xs.axpy(self.a[i][j], uj, 1.0);
                }
                sys.rhs(t + self.alpha_sum[i] * h, &xs, &mut rhs);
                stats.rhs_evals += 1;
                if !rhs.iter().all(|v| v.is_finite()) {
                    return Err(StepFailure::NonFinite);
                }
                for (j, uj) in u.iter().enumerate().take(i) {
                    rhs.axpy(self.c[i][j] / h, uj, 1.0);
                }
            }
            rhs.axpy(self.gamma_sum[i] * h, &dfdt, 1.0);
            lu.solve_mut(&mut rhs);
            if !rhs.iter().all(|v| v.is_finite()) {
                return Err(StepFailure::NonFinite);
            }
            u[i] = rhs;
        }
        let mut x_new = *x;
        let mut err = SVector::<f64, N>::zeros();
        for ((ui, mi), ei) in u.iter().zip(self.m).zip(self.e) {
            x_new.axpy(mi, ui, 1.0);
            err.axpy(ei, ui, 1.0);
        }
        Ok(StepOutput {
            x_new,
            err,
            f_new: None,
        })
    }
}

/// ROS34PW2 step method.
pub type Ros34pw2Method = Rosenbrock<4, Ros34pw2Tableau>;
/// Adaptive ROS34PW2 integrator for systems of dimension `N`.
pub type Ros34pw2<const N: usize> = Adaptive<N, Ros34pw2Method>;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::test_problems::*;
    use crate::solver::Integrator;

    /// Classical order conditions up to order 3 (Hairer & Wanner II, Table 7.1) with
    /// β_ij = α_ij + γ_ij, β_i = Σ_j β_ij, and order 2 for the embedded weights.
    #[test]
    fn ros34pw2_order_conditions() {
        type T = Ros34pw2Tableau;
        let g = T::GAMMA_DIAG;
        let mut beta = [0.0; 4];
        let mut alpha = [0.0; 4];
        for i in 0..4 {
            for j in 0..i {
                beta[i] += T::ALPHA[i][j] + T::GAMMA[i][j];
                alpha[i] += T::ALPHA[i][j];
            }
        }
        let b = T::B;
        let bh = T::B_HAT;
        let sum = |w: &[f64; 4], f: &dyn Fn(usize) -> f64| (0..4).map(|i| w[i] * f(i)).sum::<f64>();
        let tol = 1e-14;
        assert!((sum(&b, &|_| 1.0) - 1.0).abs() < tol);
        assert!((sum(&b, &|i| beta[i]) - (0.5 - g)).abs() < tol);
        assert!((sum(&b, &|i| alpha[i] * alpha[i]) - 1.0 / 3.0).abs() < tol);
        let bbb = sum(&b, &|i| {
            (0..i)
                .map(|j| (T::ALPHA[i][j] + T::GAMMA[i][j]) * beta[j])
                .sum::<f64>()
        });
        assert!((bbb - (1.0 / 6.0 - g + g * g)).abs() < tol);
        assert!((sum(&bh, &|_| 1.0) - 1.0).abs() < tol);
        assert!((sum(&bh, &|i| beta[i]) - (0.5 - g)).abs() < tol);
        // The embedded method is only order 2: its third-order condition fails.
        assert!((sum(&bh, &|i| alpha[i] * alpha[i]) - 1.0 / 3.0).abs() > 1e-3);
    }

    /// L-stability: the stability function R(z) = 1 + z bᵀ(I − z(α+Γ))⁻¹𝟙 vanishes
    /// at z → −∞ and |R| ≤ 1 on the negative real axis.
    #[test]
    fn ros34pw2_is_l_stable_on_the_real_axis() {
        type T = Ros34pw2Tableau;
        let mut bm = SMatrix::<f64, 4, 4>::zeros();
        for i in 0..4 {
            for j in 0..i {
                bm[(i, j)] = T::ALPHA[i][j] + T::GAMMA[i][j];
            }
            bm[(i, i)] = T::GAMMA_DIAG;
        }
        let b = SVector::<f64, 4>::from(T::B);
        let r = |z: f64| {
            let m = SMatrix::<f64, 4, 4>::identity() - bm * z;
            let y = Lu::new(m).unwrap();
            let mut one = SVector::<f64, 4>::from_element(1.0);
            y.solve_mut(&mut one);
            1.0 + z * b.dot(&one)
        };
        assert!(r(-1e12).abs() < 1e-9, "R(-inf) = {}", r(-1e12));
        for k in 0..200 {
            let z = -10f64.powf(-3.0 + 0.05 * k as f64);
            assert!(r(z).abs() <= 1.0 + 1e-12, "|R({z})| > 1");
        }
    }

    common_tests!(Ros34pw2Method, order = 3.0, stiff = true);
    stiff_tests!(Ros34pw2Method);
}
