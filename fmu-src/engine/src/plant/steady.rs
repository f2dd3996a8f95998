//! Steady state for given inputs.
//!
//! Method: pseudo-transient continuation (PTC; Kelley & Keyes 1998), i.e. a damped
//! Newton iteration on the 13 physical derivatives with the state scaled by
//! [`nominal`], solving (I/Δτ − J)·δ = f with a finite-difference Jacobian
//! (nalgebra LU). The actuator lags are explicit, z1 = z2 = x_s (their steady
//! state). Δτ grows by the switched-evolution-relaxation rule Δτ ← Δτ·‖f_old‖/‖f_new‖,
//! so the iteration starts as implicit-Euler pre-simulation in pseudo time (robust
//! from the cold state of docs/model.md §8.1) and ends as plain Newton (quadratic convergence).
//! Δτ grows at least by [`MIN_GROWTH`] after a successful step (plain SER stagnates
//! on slow modes), and a step that more than doubles the residual norm is rejected
//! with Δτ quartered (Newton would otherwise cycle across the Π_c = 1 kink of the
//! compressor at closed throttle).
//! Steps are limited so that pressures and temperatures stay above 20 % of their
//! value, and ω_tc is kept in [0, ω_max] (at the bound the clamped derivative is 0,
//! which is the steady condition of (E29)).

use super::actuator::static_chain;
use super::engine::{cold_state, derivatives, nominal, OMEGA_TC, P_AF, P_C, Z1, Z2};
use super::parameters::Parameters;
use super::signals::{Inputs, State, N_STATES};
use nalgebra::{SMatrix, SVector};

/// Number of states solved by Newton (all but z1, z2).
const NS: usize = 13;
/// Convergence: ‖scaled Newton step‖∞ below this [–].
const STEP_TOL: f64 = 1e-10;
/// Convergence: ‖scaled residual‖∞ below this [1/s].
const RES_TOL: f64 = 1e-7;
/// Maximum PTC iterations.
const MAX_ITER: usize = 400;
/// Most RHS evaluations one PTC iteration costs: a Jacobian (one per state solved)
/// and the trial step.
pub const RHS_PER_ITER: usize = NS + 1;
/// Initial pseudo time step [s].
const DTAU_0: f64 = 1e-3;
/// Largest pseudo time step [s].
const DTAU_MAX: f64 = 1e12;
/// Minimum growth factor of Δτ after a step that reduced the residual.
const MIN_GROWTH: f64 = 1.5;
/// A step that multiplies the residual norm by more than this is rejected.
const REJECT_FACTOR: f64 = 2.0;
/// Δτ factor after a rejected step.
const REJECT_SHRINK: f64 = 0.25;
/// Fraction of a pressure or temperature a step may remove.
const MAX_DROP: f64 = 0.8;

/// Result of a steady-state search.
#[derive(Clone, Copy, Debug)]
pub struct SteadyResult {
    /// The steady state (z1 = z2 = x_s).
    pub x: State,
    /// PTC iterations used.
    pub iterations: usize,
    /// RHS evaluations used.
    pub rhs_evals: usize,
}

/// Outcome of one PTC run: converged, or the iterate with the smallest residual.
#[derive(Clone, Copy, Debug)]
pub enum Ptc {
    /// Converged.
    Converged(SteadyResult),
    /// Not converged within the iteration limit; the best iterate (smallest
    /// residual norm) is a good start for a pre-simulation.
    Failed {
        /// Best iterate.
        best: State,
        /// RHS evaluations used.
        rhs_evals: usize,
    },
}

fn with_lags(par: &Parameters, u: &Inputs, mut x: State) -> State {
    x[OMEGA_TC] = x[OMEGA_TC].clamp(0.0, par.omega_max);
    let (_, xs) = static_chain(par, u.u_wg, x[P_C], x[P_AF], u.speed);
    x[Z1] = xs;
    x[Z2] = xs;
    x
}

fn residual(par: &Parameters, u: &Inputs, x: &State, nom: &State) -> SVector<f64, NS> {
    let f = derivatives(par, u, x).0;
    SVector::<f64, NS>::from_fn(|i, _| f[i] / nom[i])
}

/// Steady state by PTC from the initial guess `x0` (see the module doc).
/// Returns `None` if it does not converge.
pub fn ptc(par: &Parameters, u: &Inputs, x0: &State, max_iter: usize) -> Ptc {
    let nom = nominal();
    let mut x = with_lags(par, u, *x0);
    let mut f = residual(par, u, &x, &nom);
    let mut evals = 1;
    let mut norm = f.norm();
    let mut dtau = DTAU_0;
    let mut jac = SMatrix::<f64, NS, NS>::zeros();
    if f.amax() < RES_TOL {
        return Ptc::Converged(SteadyResult {
            x,
            iterations: 0,
            rhs_evals: evals,
        });
    }
    let mut best = (norm, x);
    let mut jac_valid = false;
    for it in 0..max_iter {
        // forward-difference Jacobian in scaled coordinates (kept after a rejection)
        for j in (0..NS).filter(|_| !jac_valid) {
            let mut xp = x;
            let d = f64::EPSILON.sqrt() * (x[j].abs() / nom[j]).max(1.0);
            xp[j] += d * nom[j];
            let xp = with_lags(par, u, xp);
            let dj = (xp[j] - x[j]) / nom[j];
            let fp = residual(par, u, &xp, &nom);
            evals += 1;
            let col = if dj != 0.0 {
                (fp - f) / dj
            } else {
                SVector::<f64, NS>::zeros()
            };
            jac.set_column(j, &col);
        }
        jac_valid = true;
        let a = SMatrix::<f64, NS, NS>::identity() / dtau - jac;
        let Some(delta) = a.lu().solve(&f) else {
            break;
        };
        // limit the step: keep pressures and temperatures positive
        let mut lim = 1.0_f64;
        for i in 0..OMEGA_TC {
            let dx = delta[i] * nom[i];
            if dx < -MAX_DROP * x[i] {
                lim = lim.min(-MAX_DROP * x[i] / dx);
            }
        }
        let mut xn = x;
        for i in 0..NS {
            xn[i] += lim * delta[i] * nom[i];
        }
        let xn = with_lags(par, u, xn);
        let fnew = residual(par, u, &xn, &nom);
        evals += 1;
        let nnew = fnew.norm();
        if !nnew.is_finite() || nnew > REJECT_FACTOR * norm {
            // reject (non-finite, or a jump across a kink such as Π_c = 1)
            dtau = (dtau * REJECT_SHRINK).max(1e-9);
            continue;
        }
        jac_valid = false;
        let step = (0..NS)
            .map(|i| ((xn[i] - x[i]) / nom[i]).abs())
            .fold(0.0, f64::max);
        x = xn;
        f = fnew;
        let ratio = norm / nnew.max(1e-300);
        // SER, with a minimum growth while the residual decreases (plain SER
        // stagnates on slow modes, e.g. T_es at closed throttle)
        let growth = if ratio >= 1.0 {
            ratio.max(MIN_GROWTH)
        } else {
            ratio
        };
        dtau = (dtau * growth).clamp(1e-6, DTAU_MAX);
        norm = nnew;
        if norm < best.0 {
            best = (norm, x);
        }
        if f.amax() < RES_TOL || (dtau >= 1.0 && step < STEP_TOL) {
            return Ptc::Converged(SteadyResult {
                x,
                iterations: it + 1,
                rhs_evals: evals,
            });
        }
    }
    Ptc::Failed {
        best: best.1,
        rhs_evals: evals,
    }
}

/// Steady state by PTC from the initial guess `x0`, `None` if it does not converge
/// within [`MAX_ITER`] iterations.
pub fn solve_from(par: &Parameters, u: &Inputs, x0: &State) -> Option<SteadyResult> {
    match ptc(par, u, x0, MAX_ITER) {
        Ptc::Converged(r) => Some(r),
        Ptc::Failed { .. } => None,
    }
}

/// Turbo speeds [rad/s] of the initial guesses tried in turn: the cold state of
/// docs/model.md §8.1, and a low-flow guess (closed throttle drives ω_tc to a few hundred rad/s).
const OMEGA_GUESSES: [f64; 2] = [super::engine::COLD_OMEGA_TC, 1000.0];
/// Iterations per initial guess.
const ITER_PER_GUESS: usize = 150;

/// Steady state by PTC from the cold state of docs/model.md §8.1 and then from a low-speed
/// guess. On failure returns the best iterate and the RHS evaluations spent (for a
/// pre-simulation). At most 2 × [`ITER_PER_GUESS`] × [`RHS_PER_ITER`] RHS
/// evaluations.
pub fn solve_multi(par: &Parameters, u: &Inputs) -> Ptc {
    let mut best: Option<(f64, State)> = None;
    let mut evals = 0;
    for &w in &OMEGA_GUESSES {
        let mut x0 = cold_state(par, u);
        x0[OMEGA_TC] = w;
        match ptc(par, u, &x0, ITER_PER_GUESS) {
            Ptc::Converged(mut r) => {
                r.rhs_evals += evals;
                return Ptc::Converged(r);
            }
            Ptc::Failed { best: b, rhs_evals } => {
                evals += rhs_evals + 1;
                let n = residual(par, u, &b, &nominal()).norm();
                if best.is_none_or(|(bn, _)| n < bn) {
                    best = Some((n, b));
                }
            }
        }
    }
    let best = best.map(|b| b.1).unwrap_or_else(|| cold_state(par, u));
    Ptc::Failed {
        best,
        rhs_evals: evals,
    }
}

/// True if `x` is steady for inputs `u` (scaled residual below the tolerance).
pub fn is_steady(par: &Parameters, u: &Inputs, x: &State) -> bool {
    residual(par, u, x, &nominal()).amax() < RES_TOL
}

/// Steady state from the cold initial state of docs/model.md §8.1 (see [`solve_multi`]).
pub fn solve(par: &Parameters, u: &Inputs) -> Option<SteadyResult> {
    match solve_multi(par, u) {
        Ptc::Converged(r) => Some(r),
        Ptc::Failed { .. } => None,
    }
}

/// The state names, in state order (see [`super::engine`]).
pub const STATE_NAMES: [&str; N_STATES] = [
    "p_af", "T_af", "p_c", "T_c", "p_ic", "T_ic", "p_im", "T_im", "p_em", "T_em", "p_es", "T_es",
    "omega_tc", "z1", "z2",
];

/// For each state, the parameters (JSON keys) and inputs that set its dynamics most
/// directly: what to check when it does not settle or makes the integrator crawl.
const STATE_HINTS: [&str; N_STATES] = [
    "v_af, h_af, p_lin_af, p_amb",
    "v_af, t_amb",
    "v_c, d_c, k1_c, k2_c, w_fix, pi_c_choke",
    "v_c, eta_c_max, eta_c_min, q11, q12, q22",
    "v_ic, h_ic, p_lin_ic",
    "v_ic, eps_ic, dt_cool",
    "v_im, a0, a1, a2, theta_gain, theta_offset, the throttle and speed inputs",
    "v_im, a0, a1, a2 (the throttle area), t_amb, the throttle input",
    "v_em, k1_t, k2_t, d_t, cd_a_wg, the speed input",
    "v_em, t_0, k_t, h_tot, d_em, l_em",
    "v_es, h_es, p_lin_es",
    "v_es",
    "j_tc, xi_tc, d_c, d_t, omega_max, the u_wg input",
    "t_wg, k_wg, p0_ref, u_min, u_max, the u_wg input",
    "t_wg, beta_wg",
];

/// The state that changes fastest relative to its nominal size at `x` (largest
/// |dx_i/dt|/nominal_i, non-finite counting as largest), with that rate [1/s].
pub fn fastest_state(par: &Parameters, u: &Inputs, x: &State) -> (usize, f64) {
    let f = derivatives(par, u, x).0;
    let nom = nominal();
    let mut best = (0, -1.0);
    for i in 0..N_STATES {
        let r = (f[i] / nom[i]).abs();
        let r = if r.is_finite() { r } else { f64::INFINITY };
        if r > best.1 {
            best = (i, r);
        }
    }
    best
}

/// A sentence naming the state that moves fastest at `x` and what to check for it
/// (for error messages of the initialization and of a step).
pub fn diagnose(par: &Parameters, u: &Inputs, x: &State) -> String {
    let (i, rate) = fastest_state(par, u, x);
    format!(
        "{} moves fastest (|d{}/dt|/nominal = {rate:.3e} 1/s at u_wg = {} %, throttle = {} %, \
         speed = {} rpm): check {}",
        STATE_NAMES[i], STATE_NAMES[i], u.u_wg, u.throttle, u.speed, STATE_HINTS[i]
    )
}
