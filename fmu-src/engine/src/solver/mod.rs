//! Generic ODE integrators for small, fixed-size, possibly stiff systems.
//!
//! Nothing here knows about engines or FMI. A system implements [`OdeSystem`];
//! an integrator advances it from `t0` to `t1` with error control.
//!
//! Interface (used by `plant` and `model`):
//! - [`OdeSystem`] with `rhs`, optional analytic `jacobian`, `nominal`.
//! - [`Integrator`]: `integrate`, `set_rtol`, `stats`, `h_next`/`set_h_next`,
//!   `warm_state`/`set_warm_state`. The future trajectory depends only on
//!   (x, t, warm state, rtol) (and the fixed configuration: method, Jacobian reuse
//!   limit, max steps). The [`WarmState`] is h_next plus the Jacobian and ∂f/∂t
//!   that the driver reuses across `integrate` calls, with their age; saving x and
//!   the warm state is enough for a bit-exact restore. (Cached LU factors are a pure
//!   function of the Jacobian and the step size and are not part of it.)
//! - No heap allocation in `integrate`.
//!
//! Methods (one file each; step control shared in [`control`]):
//! - [`Ros34pw2`] (`rosenbrock.rs`): L-stable Rosenbrock-W method of order 3(2),
//!   4 stages, at most one LU per step; as a W-method it keeps order 3 with a stale
//!   Jacobian, so the driver reuses one Jacobian for up to
//!   [`rosenbrock::ROS34PW2_JAC_REUSE`] accepted steps or until the state has moved
//!   by [`control::JAC_MOVE_MAX`] (policy in [`Adaptive`]).
//!   **The default** above [`rosenbrock::ROS2_MAX_SPAN`].
//! - [`Ros2`] (`rosenbrock.rs`): L-stable Rosenbrock-W method of order 2(1), 2
//!   stages (Verwer et al. 1999), same Jacobian reuse. [`Ros2Ros34pw2`] uses it for
//!   `integrate` spans up to [`rosenbrock::ROS2_MAX_SPAN`] = 4 ms at rtol 1e-5 (scaled
//!   by sqrt(rtol/1e-5)), ROS34PW2 above: **the default** ([`DefaultIntegrator`]).
//!   The 4 ms switch point comes from a scan of both methods on the plant's
//!   standard transient (figures in `benches/transient-results.txt`).
//! - [`TrBdf2`] (`esdirk.rs`): L-stable ESDIRK of order 2(3) with simplified Newton.
//! - [`Dopri5`] (`dopri.rs`): explicit Dormand–Prince 5(4), the non-stiff reference.
//! - [`FixedStep`] (`fixed.rs`): not error-controlled: fixed internal steps of the
//!   linearly implicit Euler method ([`LinearlyImplicitEuler`], L-stable, a W-method)
//!   with the same work in every step (the FMU's `fixed_cost_solver` mode for
//!   real-time targets).
//!
//! Choice: on the plant's standard transient (`benches/transient.rs`, figures in
//! `benches/transient-results.txt`) the implicit methods take about one step per
//! 10 ms communication step, so the cost per step sets the speed and the accuracy
//! picks the method. ROS34PW2 with Jacobian reuse (at most
//! [`rosenbrock::ROS34PW2_JAC_REUSE`] accepted steps per Jacobian, refreshed when
//! the state has moved by more than [`control::JAC_MOVE_MAX`]) needs the fewest
//! right-hand-side evaluations per step at the accuracy target (0.05 kPa on p_ac,
//! 1 ms vs 100 ms communication steps within 10 Pa); K and δ were chosen by the
//! scans in that benchmark. TR-BDF2 is less accurate at equal cost, DOPRI5 is
//! stability-limited. Hence ROS34PW2 with Jacobian reuse, ROS2 for short spans,
//! and [`DEFAULT_RTOL`] = 1e-5.
//!
//! The modules import one way, in the groups of `mod` declarations below, lowest
//! first: [`jacobian`] and `linalg`, then [`control`] (the error control and the
//! stepping loop all methods share), the test problems, the methods, then [`fixed`]
//! (the fixed-cost mode, on a method's stages).
//!

use nalgebra::{SMatrix, SVector};

pub mod jacobian;
mod linalg;

pub mod control;

#[cfg(test)]
mod test_problems;

pub mod dopri;
pub mod esdirk;
pub mod rosenbrock;

pub mod fixed;

pub use control::{Adaptive, StepMethod, Tolerance, WarmState, WorkAllowance, DEFAULT_RTOL};
pub use dopri::{Dopri5, Dopri5Method};
pub use esdirk::{TrBdf2, TrBdf2Method};
pub use fixed::FixedStep;
pub use rosenbrock::{
    LinearlyImplicitEuler, Ros2, Ros2Method, Ros2Ros34, Ros2Ros34pw2, Ros2Tableau, Ros34pw2,
    Ros34pw2Method, Ros34pw2Tableau, Rosenbrock, RosenbrockTableau,
};

/// The integrator the plant uses: ROS2 for communication steps up to
/// [`rosenbrock::ROS2_MAX_SPAN`] (scaled by sqrt(rtol/1e-5)), ROS34PW2 above, with
/// rtol [`DEFAULT_RTOL`] (chosen by the benchmark data summarised in the module
/// documentation).
pub type DefaultIntegrator<const N: usize> = Ros2Ros34pw2<N>;

/// A system of ordinary differential equations dx/dt = f(t, x) of dimension `N`.
pub trait OdeSystem<const N: usize> {
    /// Right-hand side f(t, x), written into `dxdt`. Must not allocate.
    fn rhs(&self, t: f64, x: &SVector<f64, N>, dxdt: &mut SVector<f64, N>);

    /// Typical magnitude of each state component (same unit as the state); used for
    /// absolute tolerances (atol_i = rtol * nominal_i) and finite-difference increments.
    fn nominal(&self) -> SVector<f64, N>;

    /// Jacobian ∂f/∂x at (t, x), where `f0` = f(t, x) is already known.
    /// Returns the number of `rhs` evaluations spent. The default is forward
    /// finite differences with increment sqrt(eps)·max(|x_i|, nominal_i): dense
    /// (N evaluations), or column-grouped if [`OdeSystem::jacobian_sparsity`] gives a
    /// pattern (one evaluation per group, see [`jacobian::grouped_fd`]).
    fn jacobian(
        &self,
        t: f64,
        x: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        jac: &mut SMatrix<f64, N, N>,
    ) -> usize {
        match self.jacobian_sparsity() {
            Some(pattern) => jacobian::grouped_fd(self, &pattern, t, x, f0, jac),
            None => jacobian::dense_fd(self, t, x, f0, jac),
        }
    }

    /// Optional structural sparsity of ∂f/∂x (`p[i][j]`: f_i may depend on x_j),
    /// used by the default [`OdeSystem::jacobian`] to cut the cost of the finite
    /// differences. Must be conservative: entries missing here are taken as zero.
    /// Default: `None` (dense).
    fn jacobian_sparsity(&self) -> Option<jacobian::Sparsity<N>> {
        None
    }

    /// Partial time derivative ∂f/∂t at (t, x), where `f0` = f(t, x) is already
    /// known; used by the Rosenbrock methods. Returns the number of `rhs` evaluations
    /// spent. The default is a forward difference with increment
    /// sqrt(eps)·max(|t|, 1 s) (1 evaluation); autonomous systems (inputs held, no
    /// explicit t) may override it to write zeros and return 0.
    fn time_derivative(
        &self,
        t: f64,
        x: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        dfdt: &mut SVector<f64, N>,
    ) -> usize {
        let tp = t + f64::EPSILON.sqrt() * t.abs().max(1.0);
        let dt = tp - t;
        self.rhs(tp, x, dfdt);
        for i in 0..N {
            dfdt[i] = (dfdt[i] - f0[i]) / dt;
        }
        1
    }
}

/// Counters of the work an integrator has done (diagnostics only; not part of the
/// trajectory-determining state).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SolverStats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (error test or non-finite stage).
    pub rejected: u64,
    /// Right-hand-side evaluations, including those spent on Jacobians.
    pub rhs_evals: u64,
    /// Jacobian evaluations.
    pub jac_evals: u64,
    /// LU decompositions.
    pub lu_decomps: u64,
}

/// Why an integration failed. The state passed to `integrate` is left at the last
/// accepted point (`t`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolverError {
    /// The step size fell below the minimum at time `t` \[s\].
    StepTooSmall { t: f64 },
    /// More than the allowed number of steps in one `integrate` call, at time `t` \[s\].
    TooManySteps { t: f64 },
    /// The right-hand side stayed non-finite at time `t` \[s\] even at the minimum step.
    NonFinite { t: f64 },
    /// The iteration matrix was singular at time `t` \[s\].
    Singular { t: f64 },
}

impl std::fmt::Display for SolverError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SolverError::StepTooSmall { t } => write!(f, "step size too small at t = {t} s"),
            SolverError::TooManySteps { t } => write!(f, "too many internal steps at t = {t} s"),
            SolverError::NonFinite { t } => write!(f, "non-finite derivatives at t = {t} s"),
            SolverError::Singular { t } => write!(f, "singular iteration matrix at t = {t} s"),
        }
    }
}

/// An error-controlled integrator for systems of dimension `N`.
pub trait Integrator<const N: usize>: Clone {
    /// Advance `x` from `t0` to exactly `t1` (> t0) \[s\], with the inputs of `sys` held.
    fn integrate<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t0: f64,
        t1: f64,
        x: &mut SVector<f64, N>,
    ) -> Result<(), SolverError>;
    /// [`Integrator::integrate`] when f(t0, x) is already known (`f0`, e.g. evaluated
    /// for the outputs at the end of the previous call with the same inputs): saves
    /// one rhs evaluation; the trajectory is the same as with `integrate` if `f0` is
    /// exactly `sys.rhs(t0, x)`. The default ignores `f0`.
    fn integrate_from<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t0: f64,
        t1: f64,
        x: &mut SVector<f64, N>,
        f0: &SVector<f64, N>,
    ) -> Result<(), SolverError> {
        let _ = f0;
        self.integrate(sys, t0, t1, x)
    }
    /// Relative tolerance (absolute tolerance is rtol * nominal).
    fn set_rtol(&mut self, rtol: f64);
    /// Work counters since construction (or the last `reset_stats`).
    fn stats(&self) -> SolverStats;
    /// Reset the work counters.
    fn reset_stats(&mut self);
    /// The step size \[s\] the next `integrate` call will try first (0 = choose).
    fn h_next(&self) -> f64;
    /// Set the step size \[s\] the next `integrate` call tries first (0 = choose).
    /// Leaves the cached derivatives of the warm state alone.
    fn set_h_next(&mut self, h: f64);
    /// Everything besides x, t and rtol that the future trajectory depends on
    /// (h_next and the reused Jacobian with its age); save it with x for a bit-exact
    /// restore.
    fn warm_state(&self) -> WarmState<N>;
    /// Restore a [`WarmState`] (non-finite derivatives are dropped, a bad h_next
    /// becomes 0). `WarmState::default()` gives a cold start.
    fn set_warm_state(&mut self, w: WarmState<N>);
}
