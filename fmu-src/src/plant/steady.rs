//! Steady state for given inputs.
//!
//! Method: pseudo-transient continuation (PTC; Kelley & Keyes 1998), i.e. a damped
//! Newton iteration on the 13 physical derivatives with the state scaled by
//! [`nominal`], solving (I/Δτ − J)·δ = f with a finite-difference Jacobian
//! (nalgebra LU). The actuator lags are explicit, z1 = z2 = x_s (their steady
//! state). Δτ grows by the switched-evolution-relaxation rule Δτ ← Δτ·‖f_old‖/‖f_new‖,
//! so the iteration starts as implicit-Euler pre-simulation in pseudo time (robust
//! from the cold state of spec §5) and ends as plain Newton (quadratic convergence).
//! Steps are limited so that pressures and temperatures stay above 20 % of their
//! value, and ω_tc is kept in [0, ω_max] (at the bound the clamped derivative is 0,
//! which is the steady condition of (E29)).

use super::actuator::static_chain;
use super::engine::{cold_state, derivatives, nominal, OMEGA_TC, P_AF, P_C, Z1, Z2};
use super::parameters::Parameters;
use super::{Inputs, State};
use nalgebra::{SMatrix, SVector};

/// Number of states solved by Newton (all but z1, z2).
const NS: usize = 13;
/// Convergence: ‖scaled Newton step‖∞ below this [–].
const STEP_TOL: f64 = 1e-10;
/// Convergence: ‖scaled residual‖∞ below this [1/s].
const RES_TOL: f64 = 1e-7;
/// Maximum PTC iterations.
const MAX_ITER: usize = 400;
/// Initial pseudo time step [s].
const DTAU_0: f64 = 1e-3;
/// Largest pseudo time step [s].
const DTAU_MAX: f64 = 1e12;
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
pub fn solve_from(par: &Parameters, u: &Inputs, x0: &State) -> Option<SteadyResult> {
    let nom = nominal();
    let mut x = with_lags(par, u, *x0);
    let mut f = residual(par, u, &x, &nom);
    let mut evals = 1;
    let mut norm = f.norm();
    let mut dtau = DTAU_0;
    let mut jac = SMatrix::<f64, NS, NS>::zeros();
    for it in 0..MAX_ITER {
        // forward-difference Jacobian in scaled coordinates
        for j in 0..NS {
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
        let a = SMatrix::<f64, NS, NS>::identity() / dtau - jac;
        let delta = a.lu().solve(&f)?;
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
        if !nnew.is_finite() {
            dtau = (dtau * 0.1).max(1e-9);
            continue;
        }
        let step = (0..NS)
            .map(|i| ((xn[i] - x[i]) / nom[i]).abs())
            .fold(0.0, f64::max);
        x = xn;
        f = fnew;
        dtau = (dtau * (norm / nnew.max(1e-300))).clamp(1e-6, DTAU_MAX);
        norm = nnew;
        if dtau >= 1.0 && (step < STEP_TOL || f.amax() < RES_TOL) {
            return Some(SteadyResult {
                x,
                iterations: it + 1,
                rhs_evals: evals,
            });
        }
    }
    None
}

/// Steady state from the cold initial state of spec §5.
pub fn solve(par: &Parameters, u: &Inputs) -> Option<SteadyResult> {
    solve_from(par, u, &cold_state(par, u))
}
