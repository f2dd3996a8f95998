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
//! A step uses the matrix J and ∂f/∂t held by the driver's [`JacobianCache`]: for a
//! classical Rosenbrock method they must be fresh (evaluated at the step start);
//! for a W-method (order conditions independent of J, Hairer & Wanner II, §IV.7,
//! Table 7.3 and (7.30)) they may be stale, and the driver reuses them across steps
//! and communication intervals ([`RosenbrockTableau::JAC_REUSE`]). A stale ∂f/∂t is
//! covered too: for the autonomised system (x, t)' = (f, 1) the pair (J, ∂f/∂t) is
//! just an approximate Jacobian of that system. A step depends only on
//! (t, x, h, cache).

use super::control::{Adaptive, JacobianCache, StepFailure, StepMethod, StepOutput, Tolerance};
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
    /// [`StepMethod::JAC_REUSE`] for this tableau: 1 (a fresh Jacobian every step)
    /// unless the method is a W-method, i.e. keeps its order with any matrix in
    /// place of ∂f/∂x.
    const JAC_REUSE: u32 = 1;
}

/// Accepted ROS34PW2 steps per Jacobian evaluation (see [`Ros34pw2Tableau`] for why
/// reuse is legitimate). Chosen by the K scan of `benches/transient.rs` on the plant
/// (figures in `benches/transient-results.txt`): larger K are no faster there, and
/// on the strongly nonlinear van der Pol test (μ = 1000) they cost steps, so the
/// smaller of the fast values.
pub const ROS34PW2_JAC_REUSE: u32 = 20;

/// ROS34PW2: 4 stages, order 3, embedded order 2, L-stable (R(∞) = 0), stiffly
/// accurate, and a W-method.
/// J. Rang, L. Angermann, "New Rosenbrock W-methods of order 3 for partial
/// differential algebraic equations of index 1", BIT Numer. Math. 45 (2005)
/// 761–787, Table "ROS34PW2" (the "W" in the name: constructed to satisfy the
/// W-method conditions).
///
/// With an arbitrary matrix A in place of ∂f/∂x, the step (I − hγA)k_i =
/// h f(x + Σ α_ij k_j) + hA Σ_{j<i} γ_ij k_j has separate elementary differentials
/// for f′ and A; its conditions up to order 3 (Hairer & Wanner II, §IV.7, Table 7.3;
/// Γ lower triangular with diagonal γ, α strictly lower, 𝟙 = ones) are
/// bᵀ𝟙 = 1; bᵀα𝟙 = 1/2, bᵀΓ𝟙 = 0; bᵀ(α𝟙)² = 1/3, bᵀαα𝟙 = 1/6, bᵀαΓ𝟙 = bᵀΓα𝟙 =
/// bᵀΓΓ𝟙 = 0. ROS34PW2's b satisfies all eight (to 5e-16, checked in
/// `ros34pw2_w_order_conditions`), so it keeps **order 3 with any Jacobian
/// approximation**; the embedded b̂ satisfies the first three, so the error estimate
/// stays an order-2 W-method estimate (err ∝ h³) and step control remains valid.
/// What a stale Jacobian costs is stability (L-stability holds only for A = ∂f/∂x):
/// if the stiff eigenvalues have drifted the error test rejects the step and the
/// driver refreshes the Jacobian. Hence [`ROS34PW2_JAC_REUSE`] > 1.
#[derive(Clone, Copy, Debug, Default)]
pub struct Ros34pw2Tableau;

// Digits as published (16 significant), even where they exceed f64 precision.
#[allow(clippy::excessive_precision)]
impl RosenbrockTableau<4> for Ros34pw2Tableau {
    const NAME: &'static str = "ROS34PW2";
    const ERROR_ORDER: f64 = 3.0;
    const JAC_REUSE: u32 = ROS34PW2_JAC_REUSE;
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
    const JAC_REUSE: u32 = T::JAC_REUSE;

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
        // Iteration matrix I/(hγ) − J.
        let lu = cache.iteration_lu(sys, t, x, f0, 1.0 / (h * T::GAMMA_DIAG), 1.0, stats)?;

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

/// ROS2: 2 stages, order 2, embedded order 1, L-stable, a W-method (order 2 for any
/// matrix in place of ∂f/∂x). J. G. Verwer, E. J. Spee, J. G. Blom, W. Hundsdorfer,
/// "A second-order Rosenbrock method applied to photochemical dispersion problems",
/// SIAM J. Sci. Comput. 20 (1999) 1456–1480, eq. (2.2): (I − γhA)k₁ = f(x),
/// (I − γhA)k₂ = f(x + hk₁) − 2k₁, x_new = x + 3/2·hk₁ + 1/2·hk₂,
/// γ = 1 − 1/√2. In the (α, γ) form of Hairer & Wanner II (7.4): α₂₁ = 1,
/// γ₂₁ = −2γ, b = (1/2, 1/2) (with k₂ here = k₂ there + 2k₁). The W-conditions up
/// to order 2 (bᵀ𝟙 = 1, bᵀα𝟙 = 1/2, bᵀΓ𝟙 = 0) hold for any γ; γ = 1 − 1/√2 makes
/// it L-stable. Embedded: b̂ = (1, 0), the linearly implicit Euler step (order 1).
///
/// Two stages instead of four: at small communication steps (one or two internal
/// steps per call) it is the cheaper method at the same tolerance (see
/// [`Ros2Ros34`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Ros2Tableau;

impl RosenbrockTableau<2> for Ros2Tableau {
    const NAME: &'static str = "ROS2";
    const ERROR_ORDER: f64 = 2.0;
    const JAC_REUSE: u32 = ROS34PW2_JAC_REUSE;
    const GAMMA_DIAG: f64 = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
    const ALPHA: [[f64; 2]; 2] = [[0.0, 0.0], [1.0, 0.0]];
    const GAMMA: [[f64; 2]; 2] = [[0.0, 0.0], [-2.0 * Self::GAMMA_DIAG, 0.0]];
    const B: [f64; 2] = [0.5, 0.5];
    const B_HAT: [f64; 2] = [1.0, 0.0];
}

/// The linearly implicit Euler method as a one-stage Rosenbrock method:
/// (I − hJ)k = h f(x), x_new = x + k (Hairer & Wanner II, §IV.7, (7.2) with s = 1,
/// γ = 1). Order 1 with any matrix in place of ∂f/∂x (the one order condition
/// b₁ = 1 does not involve J, so it is a W-method), L-stable with the exact Jacobian:
/// R(z) = 1/(1 − z) → 0 as z → −∞. No embedded solution (b̂ = b: the error estimate is
/// zero), so it is for fixed steps only ([`super::fixed::FixedStep`]): one rhs
/// evaluation (the f(x) the driver evaluates anyway) and one linear solve per step.
#[derive(Clone, Copy, Debug, Default)]
pub struct LinearlyImplicitEulerTableau;

impl RosenbrockTableau<1> for LinearlyImplicitEulerTableau {
    const NAME: &'static str = "linearly implicit Euler";
    const ERROR_ORDER: f64 = 1.0;
    const GAMMA_DIAG: f64 = 1.0;
    const ALPHA: [[f64; 1]; 1] = [[0.0]];
    const GAMMA: [[f64; 1]; 1] = [[0.0]];
    const B: [f64; 1] = [1.0];
    const B_HAT: [f64; 1] = [1.0];
}

/// Linearly implicit Euler step method.
pub type LinearlyImplicitEuler = Rosenbrock<1, LinearlyImplicitEulerTableau>;
/// ROS34PW2 step method.
pub type Ros34pw2Method = Rosenbrock<4, Ros34pw2Tableau>;
/// ROS2 step method.
pub type Ros2Method = Rosenbrock<2, Ros2Tableau>;
/// Adaptive ROS2 integrator for systems of dimension `N`.
pub type Ros2<const N: usize> = Adaptive<N, Ros2Method>;

/// Largest communication step \[s\] at rtol 1e-5 for which [`Ros2Ros34`] uses ROS2;
/// it scales as sqrt(rtol/1e-5) (ROS2's error estimate is O(h²), so the step it
/// can take at a given tolerance goes as rtol^(1/2)). Chosen by the benchmark
/// (fmu_step at 1–10 ms on the standard transient, see `benches/transient-results.txt`).
pub const ROS2_MAX_SPAN: f64 = 4e-3;
/// The reference tolerance of [`ROS2_MAX_SPAN`].
const ROS2_RTOL_REF: f64 = 1e-5;

/// ROS2 for short `integrate` spans (≤ [`ROS2_MAX_SPAN`]·sqrt(rtol/1e-5)), ROS34PW2
/// for longer ones: both W-methods sharing the driver's Jacobian, so switching keeps
/// the reused matrix. The choice depends only on (span, rtol).
#[derive(Clone, Debug, Default)]
pub struct Ros2Ros34 {
    ros2: Ros2Method,
    ros34: Ros34pw2Method,
    short: bool,
}

impl Ros2Ros34 {
    /// Whether a call of `span` \[s\] at `rtol` uses ROS2.
    pub fn uses_ros2(span: f64, rtol: f64) -> bool {
        span <= ROS2_MAX_SPAN * (rtol / ROS2_RTOL_REF).sqrt()
    }
}

impl StepMethod for Ros2Ros34 {
    const NAME: &'static str = "ROS2/ROS34PW2";
    const ERROR_ORDER: f64 = Ros34pw2Tableau::ERROR_ORDER;
    const JAC_REUSE: u32 = ROS34PW2_JAC_REUSE;

    fn error_order(&self) -> f64 {
        if self.short {
            Ros2Tableau::ERROR_ORDER
        } else {
            Ros34pw2Tableau::ERROR_ORDER
        }
    }

    fn select(&mut self, span: f64, rtol: f64) {
        self.short = Self::uses_ros2(span, rtol);
    }

    fn step<const N: usize, Sys: OdeSystem<N>>(
        &self,
        sys: &Sys,
        t: f64,
        h: f64,
        x: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        tol: &Tolerance<N>,
        cache: &mut JacobianCache<N>,
        stats: &mut SolverStats,
    ) -> Result<StepOutput<N>, StepFailure> {
        if self.short {
            self.ros2.step(sys, t, h, x, f0, tol, cache, stats)
        } else {
            self.ros34.step(sys, t, h, x, f0, tol, cache, stats)
        }
    }
}

/// Adaptive ROS2/ROS34PW2 integrator (by communication step) for dimension `N`.
pub type Ros2Ros34pw2<const N: usize> = Adaptive<N, Ros2Ros34>;
/// Adaptive ROS34PW2 integrator for systems of dimension `N`.
pub type Ros34pw2<const N: usize> = Adaptive<N, Ros34pw2Method>;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::linalg::Lu;
    use crate::solver::test_problems::*;
    use crate::solver::{Integrator, WarmState};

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

    /// W-method conditions up to order 3 for b and up to order 2 for b̂ (see
    /// [`Ros34pw2Tableau`]): the method keeps order 3 with an inexact Jacobian.
    #[test]
    fn ros34pw2_w_order_conditions() {
        type T = Ros34pw2Tableau;
        let mut al = SMatrix::<f64, 4, 4>::zeros();
        let mut ga = SMatrix::<f64, 4, 4>::zeros();
        for i in 0..4 {
            for j in 0..i {
                al[(i, j)] = T::ALPHA[i][j];
                ga[(i, j)] = T::GAMMA[i][j];
            }
            ga[(i, i)] = T::GAMMA_DIAG;
        }
        let one = SVector::<f64, 4>::from_element(1.0);
        let a1 = al * one;
        let g1 = ga * one;
        let tol = 1e-14;
        for (w, order) in [(T::B, 3), (T::B_HAT, 2)] {
            let b = SVector::<f64, 4>::from(w);
            assert!((b.dot(&one) - 1.0).abs() < tol);
            assert!((b.dot(&a1) - 0.5).abs() < tol);
            assert!(b.dot(&g1).abs() < tol);
            let third = [
                b.dot(&a1.component_mul(&a1)) - 1.0 / 3.0,
                b.dot(&(al * a1)) - 1.0 / 6.0,
                b.dot(&(al * g1)),
                b.dot(&(ga * a1)),
                b.dot(&(ga * g1)),
            ];
            if order == 3 {
                assert!(third.iter().all(|c| c.abs() < tol), "{third:?}");
            } else {
                assert!(third.iter().any(|c| c.abs() > 1e-2), "{third:?}");
            }
        }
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

    /// ROS34PW2 integrator with a Jacobian reuse limit `k` (1 = fresh every step).
    fn ros(rtol: f64, k: u32) -> Ros34pw2<3> {
        let mut i = Ros34pw2::<3>::with_rtol(rtol);
        i.set_jac_reuse(k);
        i
    }

    /// With Jacobian reuse the stiff reference problems stay in the same accuracy
    /// class as with a fresh Jacobian every step, with far fewer Jacobians.
    #[test]
    fn jacobian_reuse_keeps_accuracy_on_stiff_problems() {
        const { assert!(ROS34PW2_JAC_REUSE > 1) };
        assert_eq!(Ros34pw2::<3>::default().jac_reuse(), ROS34PW2_JAC_REUSE);
        let [r1, r2] = ROBERTSON_T40;
        let mut errs = [0.0; 2];
        let mut jacs = [0; 2];
        for (n, k) in [1, ROS34PW2_JAC_REUSE].into_iter().enumerate() {
            let mut integ = ros(1e-7, k);
            let mut y = SVector::<f64, 3>::new(1.0, 0.0, 0.0);
            // In 40 calls, so the Jacobian is carried across calls.
            integrate_in_calls(&mut integ, &Robertson, 0.0, 40.0, 40, &mut y).unwrap();
            errs[n] = (y[0] - r1).abs().max((y[1] / r2 - 1.0).abs() * r2);
            jacs[n] = integ.stats().jac_evals;
            assert!((y.sum() - 1.0).abs() < 1e-10);
        }
        assert!(
            errs[1] < 1e-5 && errs[1] < 10.0 * errs[0].max(1e-7),
            "{errs:?}"
        );
        assert!(jacs[1] * 3 < jacs[0], "Jacobians {jacs:?}");

        // Van der Pol μ = 1000 (strongly nonlinear: the Jacobian changes fast).
        let mut v = Ros34pw2::<2>::with_rtol(1e-8);
        let mut y = SVector::<f64, 2>::new(2.0, -0.66);
        integrate_in_calls(&mut v, &VanDerPol, 0.0, 2.0, 200, &mut y).unwrap();
        let [v1, v2] = VDPOL_T2;
        assert!(
            (y[0] - v1).abs() < 1e-4 && (y[1] - v2).abs() < 1e-3,
            "{y:?}"
        );
        assert!(v.stats().jac_evals < v.stats().steps, "{:?}", v.stats());

        // Stiff linear problem in many calls: tolerance-level error.
        let mut s = Ros34pw2::<2>::with_rtol(1e-6);
        let mut x = StiffLinear::exact(0.0);
        integrate_in_calls(&mut s, &StiffLinear, 0.0, 10.0, 1000, &mut x).unwrap();
        assert!((x - StiffLinear::exact(10.0)).amax() < 1e-4);
        assert!(s.stats().jac_evals * 5 < s.stats().steps, "{:?}", s.stats());
    }

    /// The warm state carries the Jacobian: a restart from (x, warm state) is bit
    /// exact, and perturbing only the saved Jacobian changes the trajectory (so the
    /// Jacobian really is reused and the restart test can fail).
    #[test]
    fn restart_needs_the_saved_jacobian() {
        let sys = VanDerPol;
        let mut a = Ros34pw2::<2>::with_rtol(1e-6);
        let mut x = SVector::<f64, 2>::new(2.0, -0.66);
        integrate_in_calls(&mut a, &sys, 0.0, 0.5, 50, &mut x).unwrap();
        let (xs, ws) = (x, a.warm_state());
        assert!(ws.jac_valid && ws.jac_age > 0, "{ws:?}");
        integrate_in_calls(&mut a, &sys, 0.5, 0.6, 10, &mut x).unwrap();

        let mut b = Ros34pw2::<2>::with_rtol(1e-6);
        b.set_warm_state(ws);
        let mut y = xs;
        integrate_in_calls(&mut b, &sys, 0.5, 0.6, 10, &mut y).unwrap();
        assert_eq!(x, y);
        assert_eq!(a.warm_state(), b.warm_state());

        let mut c = Ros34pw2::<2>::with_rtol(1e-6);
        let mut wc = ws;
        wc.jac[(1, 1)] *= 1.0 + 1e-6;
        c.set_warm_state(wc);
        let mut z = xs;
        integrate_in_calls(&mut c, &sys, 0.5, 0.6, 10, &mut z).unwrap();
        assert_ne!(x, z);
        // Same trajectory class though.
        assert!((x - z).amax() < 1e-4, "{x:?} vs {z:?}");

        // Only h_next (cold Jacobian) also differs: the old contract no longer holds.
        let mut d = Ros34pw2::<2>::with_rtol(1e-6);
        d.set_h_next(ws.h_next);
        let mut w = xs;
        integrate_in_calls(&mut d, &sys, 0.5, 0.6, 10, &mut w).unwrap();
        assert_ne!(x, w);
    }

    /// A wrong (stale) Jacobian that makes the step unstable is replaced after the
    /// first rejection, and the result is still accurate.
    #[test]
    fn stale_jacobian_is_refreshed_after_a_rejection() {
        let sys = StiffLinear;
        let mut integ = Ros34pw2::<2>::with_rtol(1e-6);
        // A "Jacobian" with the wrong sign of the stiff eigenvalue, age 1 (stale).
        let mut w = WarmState::<2> {
            h_next: 0.01,
            jac_valid: true,
            dfdt_valid: true,
            jac_age: 1,
            // Evaluated "here", so that the state-move test does not replace it.
            x_jac: StiffLinear::exact(0.0),
            ..Default::default()
        };
        w.jac[(0, 0)] = -LAMBDA;
        w.jac[(1, 1)] = -1.0;
        integ.set_warm_state(w);
        let mut x = StiffLinear::exact(0.0);
        integ.integrate(&sys, 0.0, 0.1, &mut x).unwrap();
        let st = integ.stats();
        assert!(st.rejected >= 1, "{st:?}");
        assert_eq!(st.jac_evals, 1, "{st:?}");
        let ws = integ.warm_state();
        assert!(
            ws.jac_valid && (ws.jac[(0, 0)] / LAMBDA - 1.0).abs() < 1e-6,
            "{ws:?}"
        );
        assert!((x - StiffLinear::exact(0.1)).amax() < 1e-5);

        // A fresh Jacobian (age 0) is not re-evaluated after a rejection: from off
        // the slow manifold with a far too large first step, the rejections at the
        // first point reuse the one Jacobian.
        let mut f = Ros34pw2::<2>::with_rtol(1e-6);
        f.set_jac_reuse(u32::MAX);
        f.set_jac_move(f64::INFINITY);
        f.set_h_next(1.0);
        let mut y = SVector::<f64, 2>::new(2.0, 1.0);
        f.integrate(&sys, 0.0, 1.0, &mut y).unwrap();
        let st = f.stats();
        assert!(st.rejected >= 1 && st.jac_evals == 1, "{st:?}");
    }

    /// A Jacobian from a point far from the current state is re-evaluated before
    /// the step (state-move test), one from nearby is reused.
    #[test]
    fn jacobian_is_refreshed_after_a_large_state_move() {
        let sys = StiffLinear;
        let mut a = Ros34pw2::<2>::with_rtol(1e-6);
        let mut x = StiffLinear::exact(0.0);
        a.integrate(&sys, 0.0, 0.1, &mut x).unwrap();
        let w = a.warm_state();
        assert!(w.jac_valid && w.jac_age > 0);
        let step = |w: WarmState<2>| {
            let mut b = Ros34pw2::<2>::with_rtol(1e-6);
            b.set_warm_state(w);
            let mut y = x;
            b.integrate(&sys, 0.1, 0.1 + 1e-4, &mut y).unwrap();
            b.stats().jac_evals
        };
        assert_eq!(step(w), 0);
        let mut far = w;
        far.x_jac[1] *= 1.0 + 2.0 * crate::solver::control::JAC_MOVE_MAX;
        assert_eq!(step(far), 1);
    }

    /// After K accepted steps the Jacobian is re-evaluated.
    #[test]
    fn jacobian_is_refreshed_after_k_steps() {
        let mut integ = Ros34pw2::<3>::with_rtol(1e-6);
        integ.set_jac_reuse(4);
        let mut x = Linear::exact(0.0);
        integrate_in_calls(&mut integ, &Linear, 0.0, 1.0, 40, &mut x).unwrap();
        let st = integ.stats();
        assert_eq!(st.rejected, 0, "{st:?}");
        assert_eq!(st.jac_evals, st.steps.div_ceil(4), "{st:?}");
        assert!(integ.warm_state().jac_age < 4);
    }

    /// Serialised warm states are validated.
    #[test]
    fn warm_state_round_trip_and_validation() {
        let mut w = WarmState::<2> {
            h_next: 1e-3,
            jac_valid: true,
            jac_age: 7,
            ..Default::default()
        };
        w.jac[(0, 1)] = -3.5;
        let v = w.to_f64s();
        assert_eq!(v.len(), WarmState::<2>::LEN);
        assert_eq!(WarmState::<2>::from_f64s(&v).unwrap(), w);
        let bad = |i: usize, val: f64| {
            let mut b = v.clone();
            b[i] = val;
            WarmState::<2>::from_f64s(&b).is_err()
        };
        let n = WarmState::<2>::LEN;
        assert!(bad(0, -1.0) && bad(0, f64::NAN) && bad(2, f64::INFINITY));
        assert!(bad(n - 3, 0.5) && bad(n - 2, 2.0) && bad(n - 1, 1.5) && bad(n - 1, -1.0));
        assert!(WarmState::<2>::from_f64s(&v[1..]).is_err());
    }

    common_tests!(Ros34pw2Method, order = 3.0, stiff = true);
    stiff_tests!(Ros34pw2Method);

    mod ros2 {
        use super::*;

        /// W-method conditions up to order 2 for b (any Jacobian approximation), only
        /// the first for the embedded b̂, and R(−∞) = 0, |R| ≤ 1 on the negative axis.
        #[test]
        fn ros2_w_order_conditions_and_l_stability() {
            type T = Ros2Tableau;
            let g = T::GAMMA_DIAG;
            let b = T::B;
            let tol = 1e-15;
            assert!((b[0] + b[1] - 1.0).abs() < tol);
            assert!((b[1] * T::ALPHA[1][0] - 0.5).abs() < tol);
            assert!((b[0] * g + b[1] * (T::GAMMA[1][0] + g)).abs() < tol);
            assert_eq!(T::B_HAT[0] + T::B_HAT[1], 1.0);
            assert!((T::B_HAT[1] * T::ALPHA[1][0] - 0.5).abs() > 0.1);
            // R(z) = 1 + z bᵀ(I − zB)⁻¹𝟙, B = α + Γ (lower triangular, diagonal γ)
            let r = |z: f64| {
                let b21 = T::ALPHA[1][0] + T::GAMMA[1][0];
                let y1 = 1.0 / (1.0 - z * g);
                let y2 = (1.0 + z * b21 * y1) / (1.0 - z * g);
                1.0 + z * (b[0] * y1 + b[1] * y2)
            };
            assert!(r(-1e12).abs() < 1e-9, "R(-inf) = {}", r(-1e12));
            for k in 0..200 {
                let z = -10f64.powf(-3.0 + 0.05 * k as f64);
                assert!(r(z).abs() <= 1.0 + 1e-12, "|R({z})| > 1");
            }
        }

        /// The combined method is ROS2 for short calls and ROS34PW2 for long ones,
        /// bit for bit, with the threshold scaling as sqrt(rtol).
        #[test]
        fn ros2_ros34_switches_by_span_and_tolerance() {
            assert!(Ros2Ros34::uses_ros2(ROS2_MAX_SPAN, 1e-5));
            assert!(!Ros2Ros34::uses_ros2(1.01 * ROS2_MAX_SPAN, 1e-5));
            assert!(Ros2Ros34::uses_ros2(1.9 * ROS2_MAX_SPAN, 4e-5));
            assert!(!Ros2Ros34::uses_ros2(0.49 * ROS2_MAX_SPAN, 1e-6 * 0.2));
            for (span, short) in [(0.5 * ROS2_MAX_SPAN, true), (4.0 * ROS2_MAX_SPAN, false)] {
                let mut c = Ros2Ros34pw2::<2>::with_rtol(1e-5);
                let mut a = Ros2::<2>::with_rtol(1e-5);
                let mut b = Ros34pw2::<2>::with_rtol(1e-5);
                let (mut xc, mut xa, mut xb) = (
                    StiffLinear::exact(0.0),
                    StiffLinear::exact(0.0),
                    StiffLinear::exact(0.0),
                );
                integrate_in_calls(&mut c, &StiffLinear, 0.0, 40.0 * span, 40, &mut xc).unwrap();
                integrate_in_calls(&mut a, &StiffLinear, 0.0, 40.0 * span, 40, &mut xa).unwrap();
                integrate_in_calls(&mut b, &StiffLinear, 0.0, 40.0 * span, 40, &mut xb).unwrap();
                assert_eq!(xc, if short { xa } else { xb });
                assert_ne!(xa, xb);
                assert!((xc - StiffLinear::exact(40.0 * span)).amax() < 1e-4);
            }
        }

        /// Observed order 2 with fixed steps, error estimate O(h²).
        #[test]
        fn ros2_orders() {
            let (e1, e2) = (
                fixed_step_error::<Ros2Method>(16),
                fixed_step_error::<Ros2Method>(32),
            );
            let q = observed_order(e1, e2);
            assert!((q - 2.0).abs() < 0.35, "observed order {q}");
            let (e1, e2) = (
                one_step_estimate::<Ros2Method>(0.1),
                one_step_estimate::<Ros2Method>(0.05),
            );
            let q = observed_order(e1, e2);
            assert!((q - 2.0).abs() < 0.4, "estimate order {q}");
        }

        /// Not stability-limited on λ = −1e4: at a loose tolerance the step count is
        /// set by the slow component (an explicit method needs ≳ 3e4 steps).
        #[test]
        fn ros2_stiff_linear_is_not_stability_limited() {
            let mut integ = Ros2::<2>::with_rtol(1e-4);
            let mut x = StiffLinear::exact(0.0);
            integ.integrate(&StiffLinear, 0.0, 10.0, &mut x).unwrap();
            let st = integ.stats();
            assert!((x - StiffLinear::exact(10.0)).amax() < 1e-3);
            assert!(st.steps < 5_000, "{st:?}");
        }
    }
}
