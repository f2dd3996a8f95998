//! Step-size control shared by all methods: the weighted error norm, the PI
//! controller, the starting-step heuristic and the driver [`Adaptive`] that turns a
//! one-step method ([`StepMethod`]) into an [`Integrator`].
//!
//! References:
//! - E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary Differential Equations I*,
//!   2nd ed., Springer 1993, §II.4 (error norm (4.11), starting step size, step
//!   control (4.12)–(4.13)).
//! - K. Gustafsson, "Control theoretic techniques for stepsize selection in explicit
//!   Runge–Kutta methods", ACM TOMS 17 (1991) 533–554 (the PI controller), in the
//!   form of Hairer & Wanner, *Solving ODEs II*, §IV.2 / DOPRI5 code.

use super::linalg::Lu;
use super::{Integrator, OdeSystem, SolverError, SolverStats};
use nalgebra::{SMatrix, SVector};

/// Safety factor on the optimal step (Hairer–Nørsett–Wanner I, (4.13): 0.8–0.9).
pub const SAFETY: f64 = 0.9;
/// Largest step growth factor per accepted step.
pub const FAC_MAX: f64 = 5.0;
/// Smallest step reduction factor per step (accepted or rejected).
pub const FAC_MIN: f64 = 0.2;
/// Step reduction after a failed attempt (non-finite stage, singular matrix,
/// Newton divergence), where no error estimate is available.
pub const FAIL_SHRINK: f64 = 0.25;
/// PI controller: integral gain numerator, β₁ = `PI_KI` / k (Gustafsson 1991;
/// Hairer–Wanner II, §IV.2 use 0.7/k for Rosenbrock-type codes).
pub const PI_KI: f64 = 0.7;
/// PI controller: proportional gain numerator, β₂ = `PI_KP` / k.
pub const PI_KP: f64 = 0.4;
/// Minimum step relative to max(|t0|, |t1|, t1 − t0, 1 s) before
/// [`SolverError::StepTooSmall`] is returned.
pub const H_MIN_REL: f64 = 1e-12;
/// Maximum accepted + rejected steps in one `integrate` call before
/// [`SolverError::TooManySteps`].
pub const MAX_STEPS: u64 = 1_000_000;
/// A step that reaches within this fraction of itself of `t1` is stretched to end
/// exactly at `t1` (avoids a sliver of a last step).
pub const STRETCH: f64 = 0.01;
/// Smallest accepted relative tolerance (`set_rtol` clamps; NaN → [`DEFAULT_RTOL`]).
pub const RTOL_MIN: f64 = 1e-14;
/// Largest accepted relative tolerance.
pub const RTOL_MAX: f64 = 1.0;
/// Default relative tolerance of a fresh integrator (chosen by the benchmark, see
/// the module documentation of `solver`).
pub const DEFAULT_RTOL: f64 = 1e-5;

/// Jacobian reuse: largest relative state change since the Jacobian evaluation
/// (max_i |x_i − x_jac,i| / max(|x_jac,i|, nominal_i), dimensionless) before it is
/// re-evaluated. Without it the stale Jacobian after the wastegate steps costs
/// accuracy at loose tolerances; 0.3 is the scan's compromise between that error
/// and the extra Jacobians (`benches/transient.rs`; figures in
/// `benches/transient-results.txt`).
pub const JAC_MOVE_MAX: f64 = 0.3;

/// Why a step attempt produced no usable error estimate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepFailure {
    /// A stage or the result was NaN or infinite.
    NonFinite,
    /// The iteration matrix could not be factorised.
    Singular,
    /// The (simplified) Newton iteration did not converge.
    NoConvergence,
}

/// The result of one step attempt of a [`StepMethod`].
#[derive(Clone, Copy, Debug)]
pub struct StepOutput<const N: usize> {
    /// The solution at t + h.
    pub x_new: SVector<f64, N>,
    /// The local error estimate (same unit as the state).
    pub err: SVector<f64, N>,
    /// f(t + h, x_new) if the method evaluated it exactly (first-same-as-last).
    pub f_new: Option<SVector<f64, N>>,
}

/// ∂f/∂x and ∂f/∂t as used by the step method, with their age.
///
/// Evaluated on first use at a step start (t, x). The driver [`Adaptive`] keeps it
/// across steps *and* across `integrate` calls (it is part of the [`WarmState`]):
/// a method whose order does not depend on the Jacobian being exact (a W-method such
/// as ROS34PW2, or a simplified-Newton method such as TR-BDF2) may then step with a
/// Jacobian from an earlier point. The reuse policy (refresh after
/// [`StepMethod::JAC_REUSE`] accepted steps and after a rejection with a stale
/// matrix) lives in the driver; `age` counts the accepted steps since the
/// evaluation (0 = evaluated at the current step start).
///
/// `x_jac` (the state of the evaluation) serves the driver's state-move test.
///
/// The LU factors of the iteration matrix are cached too, keyed by the exact bits of
/// its two coefficients; they are a pure function of (J, coefficients), so they are
/// not part of the warm state and dropping them never changes the trajectory.
#[derive(Clone, Copy, Debug)]
pub struct JacobianCache<const N: usize> {
    jac: SMatrix<f64, N, N>,
    dfdt: SVector<f64, N>,
    have_jac: bool,
    have_dfdt: bool,
    age: u32,
    /// The state at which `jac` was evaluated.
    x_jac: SVector<f64, N>,
    /// LU of `a·I − b·J` for `lu_key = (a, b)` bits, valid only with `have_jac`.
    lu: Option<([u64; 2], Lu<N>)>,
}

impl<const N: usize> Default for JacobianCache<N> {
    fn default() -> Self {
        JacobianCache {
            jac: SMatrix::zeros(),
            dfdt: SVector::zeros(),
            have_jac: false,
            have_dfdt: false,
            age: 0,
            x_jac: SVector::zeros(),
            lu: None,
        }
    }
}

impl<const N: usize> JacobianCache<N> {
    /// Forget the cached values (the next use evaluates them afresh).
    pub fn invalidate(&mut self) {
        self.have_jac = false;
        self.have_dfdt = false;
        self.age = 0;
        self.lu = None;
    }
    /// Accepted steps since the cached derivatives were evaluated.
    pub fn age(&self) -> u32 {
        self.age
    }
    /// Whether a Jacobian is held.
    pub fn has_jacobian(&self) -> bool {
        self.have_jac
    }
    /// ∂f/∂x for a step from (t, x) with f0 = f(t, x): the cached matrix if there is
    /// one (possibly from an earlier point), else evaluated here. Counts the work in
    /// `stats`.
    pub fn jacobian<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t: f64,
        x: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        stats: &mut SolverStats,
    ) -> &SMatrix<f64, N, N> {
        if !self.have_jac {
            stats.rhs_evals += sys.jacobian(t, x, f0, &mut self.jac) as u64;
            stats.jac_evals += 1;
            self.have_jac = true;
            self.x_jac = *x;
            self.lu = None;
        }
        &self.jac
    }
    /// ∂f/∂t for a step from (t, x) with f0 = f(t, x) (cached like the Jacobian).
    /// Counts the work in `stats`.
    pub fn time_derivative<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t: f64,
        x: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        stats: &mut SolverStats,
    ) -> &SVector<f64, N> {
        if !self.have_dfdt {
            stats.rhs_evals += sys.time_derivative(t, x, f0, &mut self.dfdt) as u64;
            self.have_dfdt = true;
        }
        &self.dfdt
    }
    /// The fixed-cost refresh ([`super::fixed::FixedStep`]): re-evaluate the columns of
    /// group `g` of the held Jacobian at (t, x) by forward differences from f0 (one rhs
    /// evaluation) and drop the LU factors, so that the next [`JacobianCache::iteration_lu`]
    /// factorises the updated matrix. Without a held Jacobian, the whole matrix is
    /// evaluated ([`OdeSystem::jacobian`]). Counts the work in `stats`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn refresh_column_group<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        groups: &super::jacobian::ColumnGroups<N>,
        g: usize,
        t: f64,
        x: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        stats: &mut SolverStats,
    ) {
        if self.have_jac {
            stats.rhs_evals +=
                super::jacobian::grouped_fd_column_group(sys, groups, g, t, x, f0, &mut self.jac)
                    as u64;
            self.x_jac = *x;
        } else {
            self.jacobian(sys, t, x, f0, stats);
        }
        self.lu = None;
    }
    /// The held derivatives as a [`WarmState`] with step proposal `h_next`.
    pub(crate) fn warm_state(&self, h_next: f64) -> WarmState<N> {
        WarmState {
            h_next,
            jac: self.jac,
            dfdt: self.dfdt,
            jac_valid: self.have_jac,
            dfdt_valid: self.have_dfdt,
            x_jac: if self.have_jac {
                self.x_jac
            } else {
                SVector::zeros()
            },
            jac_age: if self.have_jac || self.have_dfdt {
                self.age
            } else {
                0
            },
        }
    }
    /// The cache of a [`WarmState`] (non-finite derivatives are dropped; no LU).
    pub(crate) fn from_warm_state(w: &WarmState<N>) -> Self {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        let jac_ok = w.jac_valid && finite(w.jac.as_slice()) && finite(w.x_jac.as_slice());
        let dfdt_ok = w.dfdt_valid && finite(w.dfdt.as_slice());
        JacobianCache {
            jac: if jac_ok { w.jac } else { SMatrix::zeros() },
            dfdt: if dfdt_ok { w.dfdt } else { SVector::zeros() },
            have_jac: jac_ok,
            have_dfdt: dfdt_ok,
            age: if jac_ok || dfdt_ok { w.jac_age } else { 0 },
            x_jac: if jac_ok { w.x_jac } else { SVector::zeros() },
            lu: None,
        }
    }
    /// Set the age counter (the fixed-cost integrator keeps its column-group cursor there).
    pub(crate) fn set_age(&mut self, age: u32) {
        self.age = age;
    }
    /// LU factors of the iteration matrix a·I − b·J with J from
    /// [`JacobianCache::jacobian`] (evaluated here if not held). Reuses the last
    /// factorisation if (a, b) are bit-identical (e.g. the equal last steps of
    /// equal communication intervals); counts new factorisations in `stats`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn iteration_lu<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t: f64,
        x: &SVector<f64, N>,
        f0: &SVector<f64, N>,
        a: f64,
        b: f64,
        stats: &mut SolverStats,
    ) -> Result<&Lu<N>, StepFailure> {
        let key = [a.to_bits(), b.to_bits()];
        self.jacobian(sys, t, x, f0, stats);
        let fresh = !matches!(&self.lu, Some((k, _)) if *k == key);
        if fresh {
            let mut m = self.jac * (-b);
            for i in 0..N {
                m[(i, i)] += a;
            }
            let lu = Lu::new(m).ok_or(StepFailure::Singular)?;
            stats.lu_decomps += 1;
            self.lu = Some((key, lu));
        }
        match &self.lu {
            Some((_, lu)) => Ok(lu),
            None => Err(StepFailure::Singular),
        }
    }
}

/// Everything an [`Adaptive`] integrator carries from one `integrate` call to the
/// next that can change the trajectory (besides rtol): the proposed step and the
/// cached derivatives with their age. Saving and restoring it (with x) gives a
/// bit-exact continuation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WarmState<const N: usize> {
    /// The step size \[s\] the next call tries first (0 = choose by the heuristic).
    pub h_next: f64,
    /// Cached ∂f/∂x (unit: state unit / (state unit · s)), meaningful if `jac_valid`.
    pub jac: SMatrix<f64, N, N>,
    /// Cached ∂f/∂t (state unit / s²), meaningful if `dfdt_valid`.
    pub dfdt: SVector<f64, N>,
    /// Whether `jac` holds a Jacobian to (re)use.
    pub jac_valid: bool,
    /// Whether `dfdt` holds a time derivative to (re)use.
    pub dfdt_valid: bool,
    /// The state at which `jac` was evaluated (for the state-move test).
    pub x_jac: SVector<f64, N>,
    /// Accepted steps since `jac`/`dfdt` were evaluated.
    pub jac_age: u32,
}

impl<const N: usize> Default for WarmState<N> {
    /// Cold: no step proposal, no Jacobian.
    fn default() -> Self {
        WarmState {
            h_next: 0.0,
            jac: SMatrix::zeros(),
            dfdt: SVector::zeros(),
            jac_valid: false,
            dfdt_valid: false,
            x_jac: SVector::zeros(),
            jac_age: 0,
        }
    }
}

/// Largest `jac_age` accepted by [`WarmState::from_f64s`] (a sanity bound; the
/// policy refreshes long before).
pub const JAC_AGE_MAX: u32 = 1_000_000;

impl<const N: usize> WarmState<N> {
    /// Length of [`WarmState::to_f64s`]: h_next, J (column-major), ∂f/∂t, x_jac, and
    /// the two flags and the age as exact small integers.
    pub const LEN: usize = 1 + N * N + 2 * N + 3;

    /// Flatten for serialisation (bit exact; see [`WarmState::LEN`] for the layout).
    pub fn to_f64s(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(Self::LEN);
        v.push(self.h_next);
        v.extend_from_slice(self.jac.as_slice());
        v.extend_from_slice(self.dfdt.as_slice());
        v.extend_from_slice(self.x_jac.as_slice());
        v.push(f64::from(u8::from(self.jac_valid)));
        v.push(f64::from(u8::from(self.dfdt_valid)));
        v.push(f64::from(self.jac_age));
        v
    }

    /// Inverse of [`WarmState::to_f64s`], validating: length, all values finite,
    /// h_next ≥ 0, flags 0 or 1, age an integer in [0, [`JAC_AGE_MAX`]].
    pub fn from_f64s(v: &[f64]) -> Result<Self, String> {
        if v.len() != Self::LEN {
            return Err(format!(
                "warm state: expected {} values, got {}",
                Self::LEN,
                v.len()
            ));
        }
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(format!("warm state: value {i} is not finite"));
        }
        let h_next = v[0];
        if h_next < 0.0 {
            return Err(format!("warm state: negative step {h_next}"));
        }
        let flag = |x: f64, what: &str| match x {
            0.0 => Ok(false),
            1.0 => Ok(true),
            _ => Err(format!("warm state: invalid {what} flag {x}")),
        };
        let tail = &v[1 + N * N + 2 * N..];
        let jac_valid = flag(tail[0], "Jacobian")?;
        let dfdt_valid = flag(tail[1], "time-derivative")?;
        let age = tail[2];
        if !(age.fract() == 0.0 && (0.0..=f64::from(JAC_AGE_MAX)).contains(&age)) {
            return Err(format!("warm state: invalid Jacobian age {age}"));
        }
        Ok(WarmState {
            h_next,
            jac: SMatrix::from_column_slice(&v[1..1 + N * N]),
            dfdt: SVector::from_column_slice(&v[1 + N * N..1 + N * N + N]),
            x_jac: SVector::from_column_slice(&v[1 + N * N + N..1 + N * N + 2 * N]),
            jac_valid,
            dfdt_valid,
            jac_age: age as u32,
        })
    }
}

/// A one-step method with an embedded error estimate.
pub trait StepMethod: Clone + Default + std::fmt::Debug {
    /// Short name for tables and logs.
    const NAME: &'static str;
    /// Exponent k with err ∝ h^k of the error estimate (min(p, p̂) + 1); it sets the
    /// controller gains.
    const ERROR_ORDER: f64;
    /// Default of the Jacobian reuse policy of [`Adaptive`]: at most this many
    /// accepted steps per Jacobian evaluation (1 = a fresh Jacobian every step).
    /// Only a method whose order survives an inexact Jacobian may set it above 1.
    const JAC_REUSE: u32 = 1;

    /// The error exponent in use (default [`StepMethod::ERROR_ORDER`]; a method that
    /// switches between schemes reports the current one's).
    fn error_order(&self) -> f64 {
        Self::ERROR_ORDER
    }

    /// Called at the start of every `integrate` call with its span t1 − t0 \[s\] and
    /// the relative tolerance, for a method that picks its scheme by them (default:
    /// nothing). The choice must depend on these arguments only, so that the
    /// trajectory stays a function of (x, warm state, rtol, span).
    fn select(&mut self, span: f64, rtol: f64) {
        let _ = (span, rtol);
    }

    /// Attempt one step of size `h` \[s\] from (t, x), where `f0` = f(t, x).
    /// `tol` is passed so implicit methods can scale their Newton test.
    /// Derivatives come from `cache` (which may hold values from an earlier point,
    /// see [`StepMethod::JAC_REUSE`]). Counts its own work in `stats` (rhs,
    /// Jacobian, LU); not steps.
    #[allow(clippy::too_many_arguments)]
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
    ) -> Result<StepOutput<N>, StepFailure>;
}

/// Error weights: atol_i = rtol · nominal_i.
#[derive(Clone, Copy, Debug)]
pub struct Tolerance<const N: usize> {
    /// Relative tolerance \[-\].
    pub rtol: f64,
    /// Absolute tolerance per component (unit of the state).
    pub atol: SVector<f64, N>,
}

impl<const N: usize> Tolerance<N> {
    /// Tolerances for `rtol` and nominal magnitudes `nominal`.
    pub fn new(rtol: f64, nominal: &SVector<f64, N>) -> Self {
        Tolerance {
            rtol,
            atol: nominal.map(|v| rtol * v.abs()),
        }
    }

    /// Weighted RMS norm of `e`, scale_i = atol_i + rtol · max(|x_i|, |y_i|)
    /// (Hairer–Nørsett–Wanner I, (4.11)). 1 = exactly at tolerance.
    pub fn norm(&self, e: &SVector<f64, N>, x: &SVector<f64, N>, y: &SVector<f64, N>) -> f64 {
        let mut s = 0.0;
        for i in 0..N {
            let sc = self.atol[i] + self.rtol * x[i].abs().max(y[i].abs());
            let r = e[i] / sc;
            s += r * r;
        }
        (s / N.max(1) as f64).sqrt()
    }
}

/// Floor on error norms in the controller, so that a zero estimate gives the
/// maximum growth instead of infinity.
const ERR_FLOOR: f64 = 1e-10;

/// Step-size factor after an accepted step with error `err` (≤ 1), previous
/// accepted error `err_prev` (None on the first step of a call → elementary
/// controller), exponent `k`. Growth is capped at 1 right after a rejection.
pub fn accept_factor(err: f64, err_prev: Option<f64>, k: f64, after_reject: bool) -> f64 {
    let e = err.max(ERR_FLOOR);
    let fac = match err_prev {
        // e^(−β₁)·ep^(β₂) with one exp
        Some(ep) => SAFETY * ((PI_KP * ep.max(ERR_FLOOR).ln() - PI_KI * e.ln()) / k).exp(),
        None => SAFETY * e.powf(-1.0 / k),
    };
    let cap = if after_reject { 1.0 } else { FAC_MAX };
    fac.clamp(FAC_MIN, cap)
}

/// Step-size factor after a rejected step with error `err` (> 1).
pub fn reject_factor(err: f64, k: f64) -> f64 {
    (SAFETY * err.powf(-1.0 / k)).clamp(FAC_MIN, SAFETY)
}

/// Starting step (Hairer–Nørsett–Wanner I, §II.4, "Starting step size", algorithm
/// HINIT), limited to `h_max`. Spends one rhs evaluation. The literals below
/// (1e-5, 1e-6, 0.01, 100, 1e-15, 1e-3) are the constants of that algorithm.
#[allow(clippy::too_many_arguments)]
pub fn initial_step<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t: f64,
    x: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    tol: &Tolerance<N>,
    k: f64,
    h_max: f64,
    stats: &mut SolverStats,
) -> f64 {
    let d0 = tol.norm(x, x, x);
    let d1 = tol.norm(f0, x, x);
    let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h0 = h0.min(h_max);
    let x1 = x + f0 * h0;
    let mut f1 = SVector::<f64, N>::zeros();
    sys.rhs(t + h0, &x1, &mut f1);
    stats.rhs_evals += 1;
    let d2 = tol.norm(&(f1 - f0), x, x) / h0;
    if !d2.is_finite() {
        return (h0 * 0.01).min(h_max);
    }
    let dmax = d1.max(d2);
    let h1 = if dmax <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / dmax).powf(1.0 / k)
    };
    (100.0 * h0).min(h1).min(h_max)
}

/// An adaptive integrator built from a one-step method `M` and the shared step
/// control above. State between calls that determines the trajectory: the
/// configuration (rtol, Jacobian reuse limit, max steps) and the [`WarmState`]
/// (h_next and the cached derivatives); plus work counters.
///
/// Jacobian reuse policy (a W-method strategy, cf. Hairer & Wanner II, §IV.7,
/// "W-methods", and the Jacobian reuse of ROS34PW-type codes): the cached ∂f/∂x and
/// ∂f/∂t are used for every step, across `integrate` calls, until (a) a step with a
/// stale matrix (age > 0) is rejected or fails — the retry evaluates them afresh at
/// the current point; (b) `jac_reuse` steps were accepted with them; (c) the state
/// has moved by more than `jac_move` ([`JAC_MOVE_MAX`]) since. A rejection
/// with a fresh matrix retries with it (re-evaluating would give the same values).
#[derive(Clone, Debug)]
pub struct Adaptive<const N: usize, M: StepMethod> {
    method: M,
    rtol: f64,
    h_next: f64,
    cache: JacobianCache<N>,
    jac_reuse: u32,
    jac_move: f64,
    max_steps: u64,
    allowance: WorkAllowance,
    stats: SolverStats,
}

/// The work one `integrate` call may spend, in RHS evaluations (Jacobians included),
/// growing with its progress: at time t of a call from t0 it may have spent
/// `base + per_second · (t − t0)`. A call that falls behind ends with
/// [`SolverError::TooManySteps`]: one that crawls (steps far below the time scales
/// of the model) ends after about `base` evaluations whatever its span, while a long
/// call that makes progress may spend in proportion to the time it covers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorkAllowance {
    /// Evaluations allowed before any progress.
    pub base: f64,
    /// Evaluations allowed per second of progress \[1/s\].
    pub per_second: f64,
}

impl WorkAllowance {
    /// No limit.
    pub const UNLIMITED: WorkAllowance = WorkAllowance {
        base: f64::INFINITY,
        per_second: 0.0,
    };
    /// The evaluations allowed after `progress` \[s\] of a call.
    pub fn at(&self, progress: f64) -> f64 {
        self.base + self.per_second * progress.max(0.0)
    }
}

impl<const N: usize, M: StepMethod> Default for Adaptive<N, M> {
    fn default() -> Self {
        Adaptive {
            method: M::default(),
            rtol: DEFAULT_RTOL,
            h_next: 0.0,
            cache: JacobianCache::default(),
            jac_reuse: M::JAC_REUSE,
            jac_move: JAC_MOVE_MAX,
            max_steps: MAX_STEPS,
            allowance: WorkAllowance::UNLIMITED,
            stats: SolverStats::default(),
        }
    }
}

impl<const N: usize, M: StepMethod> Adaptive<N, M> {
    /// A fresh integrator with relative tolerance `rtol`.
    pub fn with_rtol(rtol: f64) -> Self {
        let mut a = Self::default();
        a.set_rtol(rtol);
        a
    }
    /// The method's short name.
    pub fn name(&self) -> &'static str {
        M::NAME
    }
    /// Limit the step attempts per `integrate` call (default [`MAX_STEPS`]).
    pub fn set_max_steps(&mut self, n: u64) {
        self.max_steps = n.max(1);
    }
    /// Limit the RHS evaluations (Jacobians included) of the step loop of one
    /// `integrate` call to `n` whatever its progress: past it the call ends with
    /// [`SolverError::TooManySteps`] (default: no limit; a work budget that does not
    /// depend on the machine).
    pub fn set_max_rhs_evals(&mut self, n: u64) {
        self.set_work_allowance(WorkAllowance {
            base: n.max(1) as f64,
            per_second: 0.0,
        });
    }
    /// Limit the RHS evaluations of one `integrate` call by its progress (see
    /// [`WorkAllowance`]).
    pub fn set_work_allowance(&mut self, a: WorkAllowance) {
        self.allowance = WorkAllowance {
            base: a.base.max(1.0),
            per_second: a.per_second.max(0.0),
        };
    }
    /// The relative tolerance in use.
    pub fn rtol(&self) -> f64 {
        self.rtol
    }
    /// Accepted steps per Jacobian evaluation at most (1 = fresh every step; default
    /// [`StepMethod::JAC_REUSE`]); clamped to ≥ 1. Drops the cached derivatives.
    pub fn set_jac_reuse(&mut self, k: u32) {
        self.jac_reuse = k.max(1);
        self.cache.invalidate();
    }
    /// The Jacobian reuse limit in use.
    pub fn jac_reuse(&self) -> u32 {
        self.jac_reuse
    }
    /// Largest relative state change before cached derivatives are re-evaluated
    /// (default [`JAC_MOVE_MAX`]; NaN or ≤ 0 → refresh after any move, +∞ = off).
    /// Drops the cached derivatives.
    pub fn set_jac_move(&mut self, d: f64) {
        self.jac_move = if d.is_nan() { 0.0 } else { d.max(0.0) };
        self.cache.invalidate();
    }
    /// Before a step from `x`: drop cached derivatives from an earlier point if the
    /// state has moved by more than `jac_move` since (max over i of
    /// |x_i − x_jac,i| / max(|x_jac,i|, nominal_i)).
    fn refresh_if_moved(&mut self, x: &SVector<f64, N>, nominal: &SVector<f64, N>) {
        if self.cache.have_jac && self.cache.age > 0 {
            let mut m: f64 = 0.0;
            for i in 0..N {
                let d = (x[i] - self.cache.x_jac[i]).abs()
                    / self.cache.x_jac[i].abs().max(nominal[i].abs());
                m = m.max(d);
            }
            if m > self.jac_move {
                self.cache.invalidate();
            }
        }
    }
    /// A rejected or failed step: if the cached derivatives are from an earlier
    /// point, drop them so that the retry evaluates them at the current point.
    fn refresh_if_stale(&mut self) {
        if self.cache.age > 0 {
            self.cache.invalidate();
        }
    }

    /// [`Integrator::integrate`] with f(t0, x) given (`f0_known`) or evaluated here.
    fn integrate_impl<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t0: f64,
        t1: f64,
        x: &mut SVector<f64, N>,
        f0_known: Option<&SVector<f64, N>>,
    ) -> Result<(), SolverError> {
        let span = t1 - t0;
        if span.is_nan() || span <= 0.0 {
            // Nothing to do (the contract requires t1 > t0).
            return Ok(());
        }
        self.method.select(span, self.rtol);
        let k = self.method.error_order();
        let tol = Tolerance::new(self.rtol, &sys.nominal());
        let h_min = H_MIN_REL * t0.abs().max(t1.abs()).max(span).max(1.0);

        let t = t0;
        let f0 = match f0_known {
            Some(f) => *f,
            None => {
                let mut f = SVector::<f64, N>::zeros();
                sys.rhs(t, x, &mut f);
                self.stats.rhs_evals += 1;
                f
            }
        };
        if !f0.iter().all(|v| v.is_finite()) {
            return Err(SolverError::NonFinite { t });
        }
        let mut h = if self.h_next > 0.0 {
            self.h_next
        } else {
            initial_step(sys, t, x, &f0, &tol, k, span, &mut self.stats)
        };
        h = h.max(h_min);
        let r = self.run(sys, t0, t1, x, f0, h, h_min, &tol);
        if r.is_err() {
            // The next call (e.g. a retry after a discard) starts from fresh derivatives.
            self.cache.invalidate();
        }
        r
    }

    /// The step loop of [`Integrator::integrate`] from (t0, x) with f0 = f(t0, x) and
    /// first trial step `h`.
    #[allow(clippy::too_many_arguments)]
    fn run<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t0: f64,
        t1: f64,
        x: &mut SVector<f64, N>,
        mut f0: SVector<f64, N>,
        mut h: f64,
        h_min: f64,
        tol: &Tolerance<N>,
    ) -> Result<(), SolverError> {
        let k = self.method.error_order();
        let nominal = sys.nominal();
        let mut t = t0;
        let mut err_prev: Option<f64> = None;
        let mut after_reject = false;
        let mut attempts: u64 = 0;
        let rhs_start = self.stats.rhs_evals;
        loop {
            attempts += 1;
            let spent = (self.stats.rhs_evals - rhs_start) as f64;
            if attempts > self.max_steps || spent > self.allowance.at(t - t0) {
                return Err(SolverError::TooManySteps { t });
            }
            let remaining = t1 - t;
            let last = t + h * (1.0 + STRETCH) >= t1;
            let h_try = if last { remaining } else { h };

            self.refresh_if_moved(x, &nominal);
            let out =
                match self
                    .method
                    .step(sys, t, h_try, x, &f0, tol, &mut self.cache, &mut self.stats)
                {
                    Ok(out) => out,
                    Err(fail) => {
                        self.stats.rejected += 1;
                        self.refresh_if_stale();
                        if h_try <= h_min {
                            return Err(match fail {
                                StepFailure::Singular => SolverError::Singular { t },
                                StepFailure::NonFinite => SolverError::NonFinite { t },
                                StepFailure::NoConvergence => SolverError::StepTooSmall { t },
                            });
                        }
                        h = (h_try * FAIL_SHRINK).max(h_min);
                        after_reject = true;
                        continue;
                    }
                };
            let err = tol.norm(&out.err, x, &out.x_new);
            let finite = err.is_finite() && out.x_new.iter().all(|v| v.is_finite());
            if !finite || err > 1.0 {
                self.stats.rejected += 1;
                self.refresh_if_stale();
                if h_try <= h_min {
                    return Err(if finite {
                        SolverError::StepTooSmall { t }
                    } else {
                        SolverError::NonFinite { t }
                    });
                }
                let fac = if finite {
                    reject_factor(err, k)
                } else {
                    FAIL_SHRINK
                };
                h = (h_try * fac).max(h_min);
                after_reject = true;
                continue;
            }

            // Accepted.
            self.stats.steps += 1;
            self.cache.age = self.cache.age.saturating_add(1);
            if self.cache.age >= self.jac_reuse {
                self.cache.invalidate();
            }
            *x = out.x_new;
            let fac = accept_factor(err, err_prev, k, after_reject);
            let h_prop = h_try * fac;
            if last {
                t = t1;
                // Report the controller's proposal, not the shortened last step: if
                // the last step was shortened and its error does not ask for a
                // smaller step, keep the unshortened proposal.
                self.h_next = if h_try < h && fac >= 1.0 {
                    h.max(h_prop)
                } else {
                    h_prop
                };
                debug_assert!(t == t1);
                return Ok(());
            }
            t += h_try;
            h = h_prop.max(h_min);
            err_prev = Some(err);
            after_reject = false;
            match out.f_new {
                Some(f) => f0 = f,
                None => {
                    sys.rhs(t, x, &mut f0);
                    self.stats.rhs_evals += 1;
                }
            }
            if !f0.iter().all(|v| v.is_finite()) {
                return Err(SolverError::NonFinite { t });
            }
        }
    }
}

impl<const N: usize, M: StepMethod> Integrator<N> for Adaptive<N, M> {
    fn integrate<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t0: f64,
        t1: f64,
        x: &mut SVector<f64, N>,
    ) -> Result<(), SolverError> {
        self.integrate_impl(sys, t0, t1, x, None)
    }
    fn integrate_from<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t0: f64,
        t1: f64,
        x: &mut SVector<f64, N>,
        f0: &SVector<f64, N>,
    ) -> Result<(), SolverError> {
        self.integrate_impl(sys, t0, t1, x, Some(f0))
    }

    fn set_rtol(&mut self, rtol: f64) {
        self.rtol = if rtol.is_nan() {
            DEFAULT_RTOL
        } else {
            rtol.clamp(RTOL_MIN, RTOL_MAX)
        };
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
        self.h_next = if h.is_finite() && h > 0.0 { h } else { 0.0 };
    }
    fn warm_state(&self) -> WarmState<N> {
        self.cache.warm_state(self.h_next)
    }
    fn set_warm_state(&mut self, w: WarmState<N>) {
        self.set_h_next(w.h_next);
        self.cache = JacobianCache::from_warm_state(&w);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controller_factors_are_limited() {
        assert_eq!(accept_factor(0.0, None, 3.0, false), FAC_MAX);
        assert_eq!(accept_factor(0.0, None, 3.0, true), 1.0);
        assert!(accept_factor(1.0, Some(1.0), 3.0, false) < 1.0);
        assert_eq!(reject_factor(1e9, 3.0), FAC_MIN);
        assert!(reject_factor(1.01, 3.0) <= SAFETY);
    }

    #[test]
    fn rtol_is_clamped() {
        let mut a = Adaptive::<1, crate::solver::Ros34pw2Method>::default();
        assert_eq!(a.rtol(), DEFAULT_RTOL);
        a.set_rtol(0.0);
        assert_eq!(a.rtol(), RTOL_MIN);
        a.set_rtol(f64::NAN);
        assert_eq!(a.rtol(), DEFAULT_RTOL);
        a.set_rtol(1e-7);
        assert_eq!(a.rtol(), 1e-7);
    }

    #[test]
    fn norm_is_rms_of_weighted_errors() {
        let nominal = SVector::<f64, 2>::new(1.0, 10.0);
        let tol = Tolerance::new(1e-3, &nominal);
        let x = SVector::<f64, 2>::new(0.0, 0.0);
        // scale = atol = (1e-3, 1e-2); weighted errors (1, 1) → RMS 1.
        let e = SVector::<f64, 2>::new(1e-3, 1e-2);
        assert!((tol.norm(&e, &x, &x) - 1.0).abs() < 1e-12);
    }
}
