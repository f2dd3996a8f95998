//! Turbo shaft (docs/model.md §5.13, E29) with the speed clamp.

use super::parameters::Parameters;
use super::scalar::Scalar;

/// Guard in every division by ω_tc or U_c: ω̂ = max(ω_tc, 1 rad/s) (docs/model.md §5.4, §8.5).
pub const OMEGA_DIV_MIN: f64 = 1.0;

/// ω̂ = max(ω, [`OMEGA_DIV_MIN`]) [rad/s].
pub fn omega_div<S: Scalar>(omega: S) -> S {
    omega.max(OMEGA_DIV_MIN)
}

/// clamp(ω_tc, 0, ω_max) [rad/s], used everywhere the speed enters (E29).
pub fn clamp_speed<S: Scalar>(par: &Parameters, omega_tc: S) -> S {
    omega_tc.clamp(0.0, par.omega_max)
}

/// (E29) dω_tc/dt = (Tq_t − Tq_c − ξ_tc·ω)/J_tc [rad/s²] with ω = clamp(ω_tc), set
/// to 0 at a bound when it points outward. `omega_tc` is the raw state.
pub fn acceleration<S: Scalar>(par: &Parameters, omega_tc: S, tq_t: S, tq_c: S) -> S {
    let w = clamp_speed(par, omega_tc);
    let a = (tq_t - tq_c - w * par.xi_tc) / par.j_tc;
    if (omega_tc >= par.omega_max && a > 0.0) || (omega_tc <= 0.0 && a < 0.0) {
        S::cst(0.0)
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn clamp_at_bounds() {
        let p = Parameters::default();
        assert_eq!(acceleration(&p, p.omega_max, 1.0, 0.0), 0.0);
        assert_eq!(acceleration(&p, p.omega_max + 10.0, 1.0, 0.0), 0.0);
        assert!(acceleration(&p, p.omega_max, 0.0, 0.1) < 0.0);
        assert_eq!(acceleration(&p, 0.0, 0.0, 0.1), 0.0);
        assert_eq!(acceleration(&p, -5.0, 0.0, 0.1), 0.0);
        assert!(acceleration(&p, 0.0, 0.1, 0.0) > 0.0);
        let a = acceleration(&p, 10000.0, 0.02, 0.01);
        assert!((a - (0.01 - p.xi_tc * 1e4) / p.j_tc).abs() < 1e-9);
        assert_eq!(clamp_speed(&p, 1e9), p.omega_max);
        assert_eq!(omega_div(0.0), 1.0);
    }
}
