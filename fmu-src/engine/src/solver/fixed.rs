//! A fixed-cost integrator for real-time targets: a call over a span runs a number of
//! internal steps that depends only on the span and the step limit, and every internal
//! step costs the same work.
//!
//! Each internal step of size h from (t, x):
//! 1. f0 = f(t, x) (one rhs evaluation; never reused from an earlier call, so that a
//!    call with new inputs costs what a call with the old ones does);
//! 2. the columns of column groups of the sparsity pattern (Curtis, Powell and Reid,
//!    see [`super::jacobian`]) of the held Jacobian are re-evaluated at (t, x) by
//!    forward differences from f0, one rhs evaluation per group: `groups_per_step`
//!    groups taken in turn (the whole matrix renewed every ⌈groups/k⌉ steps, the work
//!    spread evenly instead of one expensive step), plus the groups set by
//!    [`FixedStep::set_every_step_columns`] at every step;
//! 3. the iteration matrix is factorised (one LU per step, for the same reason);
//! 4. one step of the one-step method `M` (a Rosenbrock method: its stages' rhs
//!    evaluations and linear solves), the error estimate ignored.
//!
//! No error control, no retries: a non-finite f0 or result is
//! [`SolverError::NonFinite`], a singular matrix [`SolverError::Singular`]. The method
//! must be L-stable with the exact Jacobian (the plant's fastest eigenvalue is about
//! −13 000 1/s) and keep its order with an approximate one (a W-method), since the
//! matrix is partly several steps old: the linearly implicit Euler method (the type's
//! default, order 1) or ROS2 (order 2; what the plant uses, with the p_ic and p_im
//! columns every step: `plant::FIXED_COST_EVERY_STEP_COLUMNS`, chosen by the throttle
//! slam, figures in `benches/transient-results.txt`).
//!
//! Needs a held Jacobian: [`FixedStep::prime`] evaluates the whole matrix once (at
//! initialization), else the first step does.

use super::control::{JacobianCache, StepFailure, StepMethod, Tolerance, WarmState};
use super::jacobian::ColumnGroups;
use super::rosenbrock::LinearlyImplicitEuler;
use super::{Integrator, OdeSystem, SolverError, SolverStats};
use nalgebra::SVector;

/// Default internal step of the fixed-cost integrator \[s\] (see the FMU's
/// `fixed_step_size`).
pub const FIXED_STEP_DEFAULT: f64 = 1e-3;

/// The number of internal steps of a call over `span` \[s\] with steps of at most `h_max`:
/// ⌈span/h_max⌉ (a span within 1e-9 relative of a multiple of h_max counts as that
/// multiple), at least 1. A function of (span, h_max) only.
pub fn internal_steps(span: f64, h_max: f64) -> u64 {
    let r = span / h_max;
    if !(r.is_finite() && r > 0.0) {
        return 1;
    }
    ((r * (1.0 - 1e-9)).ceil() as u64).max(1)
}

/// The fixed-cost integrator: method `M` with internal steps of at most `h_max`.
#[derive(Clone, Debug)]
pub struct FixedStep<const N: usize, M: StepMethod = LinearlyImplicitEuler> {
    method: M,
    h_max: f64,
    groups: ColumnGroups<N>,
    /// Column groups re-evaluated per internal step in turn (≥ 1).
    groups_per_step: usize,
    /// Bit g set: group g is re-evaluated at every internal step as well.
    every_step: u64,
    cache: JacobianCache<N>,
    stats: SolverStats,
}

impl<const N: usize, M: StepMethod> FixedStep<N, M> {
    /// Internal steps of at most `h_max` \[s\] (> 0), the Jacobian refreshed by the column
    /// groups `groups` of the system's sparsity pattern.
    pub fn new(h_max: f64, groups: ColumnGroups<N>) -> Self {
        FixedStep {
            method: M::default(),
            h_max,
            groups,
            groups_per_step: 1,
            every_step: 0,
            cache: JacobianCache::default(),
            stats: SolverStats::default(),
        }
    }
    /// Re-evaluate `k` column groups per internal step (default 1; clamped to
    /// [1, groups]): the Jacobian is whole again every ⌈groups/k⌉ steps, for k more rhs
    /// evaluations per step.
    pub fn set_groups_per_step(&mut self, k: usize) {
        self.groups_per_step = k.clamp(1, self.groups.n_groups.max(1));
    }
    /// Re-evaluate the groups of `columns` at every internal step (besides the groups
    /// taken in turn), one more rhs evaluation per such group: for the columns whose
    /// entries change fastest (those an input acts through).
    pub fn set_every_step_columns(&mut self, columns: &[usize]) {
        self.every_step = 0;
        for &j in columns {
            if j < N && self.groups.group[j] < 64 {
                self.every_step |= 1 << self.groups.group[j];
            }
        }
    }
    /// The internal step limit \[s\].
    pub fn h_max(&self) -> f64 {
        self.h_max
    }
    /// Internal steps per full Jacobian refresh (the number of column groups).
    pub fn refresh_period(&self) -> usize {
        self.groups.n_groups
    }
    /// Evaluate the whole Jacobian at (t, x) if none is held (at initialization, so that
    /// the first step costs what the others do).
    pub fn prime<S: OdeSystem<N>>(&mut self, sys: &S, t: f64, x: &SVector<f64, N>) {
        if !self.cache.has_jacobian() {
            let mut f0 = SVector::<f64, N>::zeros();
            sys.rhs(t, x, &mut f0);
            self.stats.rhs_evals += 1;
            self.cache.jacobian(sys, t, x, &f0, &mut self.stats);
            self.cache.time_derivative(sys, t, x, &f0, &mut self.stats);
            self.cache.set_age(0);
        }
    }

    /// One internal step of `h` from (t, x).
    fn step<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t: f64,
        h: f64,
        x: &mut SVector<f64, N>,
        tol: &Tolerance<N>,
    ) -> Result<(), SolverError> {
        let mut f0 = SVector::<f64, N>::zeros();
        sys.rhs(t, x, &mut f0);
        self.stats.rhs_evals += 1;
        if !f0.iter().all(|v| v.is_finite()) {
            return Err(SolverError::NonFinite { t });
        }
        let n_groups = self.groups.n_groups.max(1);
        let mut g = self.cache.age() as usize % n_groups;
        let mut done = 0u64;
        for _ in 0..self.groups_per_step {
            for _ in 0..n_groups {
                if self.every_step & (1 << g) == 0 {
                    break;
                }
                g = (g + 1) % n_groups;
            }
            self.cache
                .refresh_column_group(sys, &self.groups, g, t, x, &f0, &mut self.stats);
            done |= 1 << g;
            g = (g + 1) % n_groups;
        }
        self.cache.set_age(g as u32);
        for e in 0..n_groups.min(64) {
            if self.every_step & (1 << e) != 0 && done & (1 << e) == 0 {
                self.cache
                    .refresh_column_group(sys, &self.groups, e, t, x, &f0, &mut self.stats);
            }
        }
        let out = self
            .method
            .step(sys, t, h, x, &f0, tol, &mut self.cache, &mut self.stats)
            .map_err(|e| match e {
                StepFailure::Singular => SolverError::Singular { t },
                StepFailure::NonFinite | StepFailure::NoConvergence => SolverError::NonFinite { t },
            })?;
        if !out.x_new.iter().all(|v| v.is_finite()) {
            return Err(SolverError::NonFinite { t });
        }
        *x = out.x_new;
        self.stats.steps += 1;
        Ok(())
    }
}

impl<const N: usize, M: StepMethod> Integrator<N> for FixedStep<N, M> {
    /// [`internal_steps`] steps of (t1 − t0)/n; the state is left at the last
    /// completed internal step on failure.
    fn integrate<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t0: f64,
        t1: f64,
        x: &mut SVector<f64, N>,
    ) -> Result<(), SolverError> {
        let span = t1 - t0;
        if span.is_nan() || span <= 0.0 {
            return Ok(());
        }
        let n = internal_steps(span, self.h_max);
        let h = span / n as f64;
        // The Rosenbrock step ignores the tolerance; the method's signature asks for one.
        let tol = Tolerance::new(1.0, &sys.nominal());
        for i in 0..n {
            self.step(sys, t0 + i as f64 * h, h, x, &tol)?;
        }
        Ok(())
    }
    /// No error control: the tolerance is not used.
    fn set_rtol(&mut self, _rtol: f64) {}
    fn stats(&self) -> SolverStats {
        self.stats
    }
    fn reset_stats(&mut self) {
        self.stats = SolverStats::default();
    }
    /// The internal step is fixed: always 0 (nothing to propose).
    fn h_next(&self) -> f64 {
        0.0
    }
    fn set_h_next(&mut self, _h: f64) {}
    /// The held Jacobian with the column-group cursor as its age.
    fn warm_state(&self) -> WarmState<N> {
        self.cache.warm_state(0.0)
    }
    fn set_warm_state(&mut self, w: WarmState<N>) {
        let n_groups = self.groups.n_groups.max(1) as u32;
        let mut w = w;
        w.jac_age %= n_groups;
        self.cache = JacobianCache::from_warm_state(&w);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::jacobian::Sparsity;
    use crate::solver::test_problems::*;

    fn dense<const N: usize>() -> ColumnGroups<N> {
        let p: Sparsity<N> = [[true; N]; N];
        ColumnGroups::new(&p)
    }

    #[test]
    fn internal_steps_depend_on_span_and_limit_only() {
        assert_eq!(internal_steps(0.01, 1e-3), 10);
        assert_eq!(internal_steps(1e-3, 1e-3), 1);
        assert_eq!(internal_steps(1.5e-3, 1e-3), 2);
        assert_eq!(internal_steps(1e-4, 1e-3), 1);
        assert_eq!(internal_steps(0.1, 1e-3), 100);
        assert_eq!(internal_steps(f64::NAN, 1e-3), 1);
    }

    /// Every call of the same span costs the same rhs evaluations, LU factorisations
    /// and steps (2 evaluations, 1 LU per internal step), and the Jacobian is
    /// refreshed one column per step on the dense pattern.
    #[test]
    fn cost_per_call_is_constant() {
        let mut integ = FixedStep::<2>::new(1e-3, dense());
        let mut x = StiffLinear::exact(0.0);
        integ.prime(&StiffLinear, 0.0, &x);
        let mut last = None;
        for k in 0..50 {
            integ.reset_stats();
            let t = k as f64 * 0.01;
            integ.integrate(&StiffLinear, t, t + 0.01, &mut x).unwrap();
            let s = integ.stats();
            assert_eq!((s.rhs_evals, s.lu_decomps, s.steps), (20, 10, 10), "{s:?}");
            assert_eq!(s.jac_evals, 0);
            if let Some(l) = last {
                assert_eq!(s, l);
            }
            last = Some(s);
        }
        assert_eq!(integ.refresh_period(), 2);
    }

    /// First order: halving the step halves the error; stable far beyond the explicit
    /// limit on λ = −1e4 (h·λ = −100) and accurate to the step's order.
    #[test]
    fn first_order_and_l_stable() {
        let err = |h: f64| {
            let mut integ = FixedStep::<2>::new(h, dense());
            let mut x = StiffLinear::exact(0.0);
            integ.prime(&StiffLinear, 0.0, &x);
            integ.integrate(&StiffLinear, 0.0, 1.0, &mut x).unwrap();
            (x - StiffLinear::exact(1.0)).amax()
        };
        let (e1, e2) = (err(0.01), err(0.005));
        let q = observed_order(e1, e2);
        assert!((q - 1.0).abs() < 0.2, "observed order {q} ({e1}, {e2})");
        assert!(e1 < 0.05, "{e1}");
    }

    /// A non-finite state is an error, not a retry.
    #[test]
    fn non_finite_is_an_error() {
        let mut integ = FixedStep::<2>::new(1e-3, dense());
        let mut x = SVector::<f64, 2>::new(f64::NAN, 0.0);
        let r = integ.integrate(&StiffLinear, 0.0, 0.01, &mut x);
        assert!(matches!(r, Err(SolverError::NonFinite { t: 0.0 })), "{r:?}");
        assert_eq!(integ.stats().rejected, 0);
    }

    /// The warm state (Jacobian and cursor) restores the continuation bit for bit.
    #[test]
    fn warm_state_restores_bit_exactly() {
        let mut a = FixedStep::<2>::new(1e-3, dense());
        let mut x = StiffLinear::exact(0.0);
        a.prime(&StiffLinear, 0.0, &x);
        a.integrate(&StiffLinear, 0.0, 0.003, &mut x).unwrap();
        let (xs, ws) = (x, a.warm_state());
        assert_eq!(ws.jac_age, 1);
        a.integrate(&StiffLinear, 0.003, 0.01, &mut x).unwrap();
        let mut b = FixedStep::<2>::new(1e-3, dense());
        b.set_warm_state(ws);
        let mut y = xs;
        b.integrate(&StiffLinear, 0.003, 0.01, &mut y).unwrap();
        assert_eq!(x, y);
    }
}
