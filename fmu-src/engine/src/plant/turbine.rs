//! Turbine (docs/model.md §5.10, E22–E25): Eriksson (2007) flow model, BSR-parabola efficiency.

use super::derived::Derived;
use super::parameters::{Parameters, PA_PER_KPA};
use super::scalar::Scalar;
use super::turbo_shaft::omega_div;

/// ε_t of (E22): sqrt(max(ε_t, 1 − Π_t^k2)) [–] (docs/model.md §8.5).
pub const EPS_T: f64 = 1e-6;
/// Lower bound of Δh_is in the BSR (E23) [J/kg] (docs/model.md §8.5).
pub const DH_IS_MIN: f64 = 1e-3;

/// Turbine operating point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Turbine<S = f64> {
    /// Pressure ratio Π_t = min(p_es/p_em, 1) [–] (E22).
    pub pi_t: S,
    /// Mass flow W_t [kg/s] (E22).
    pub w_t: S,
    /// Isentropic enthalpy drop Δh_is [J/kg] (E23).
    pub dh_is: S,
    /// Blade speed ratio [–] (E23).
    pub bsr: S,
    /// Efficiency η_t [–] (E24).
    pub eta_t: S,
    /// Outlet temperature T_t,out [K] (E25).
    pub t_out: S,
    /// Torque Tq_t [N·m] (E25).
    pub tq_t: S,
}

/// (E22)–(E25) at inlet (p_em [Pa], T_em [K]), outlet p_es [Pa], clamped ω_tc [rad/s].
/// The two powers of Π_t share one logarithm: Π_t^a = exp(a·ln Π_t).
pub fn turbine<S: Scalar>(
    par: &Parameters,
    d: &Derived,
    p_em: S,
    t_em: S,
    p_es: S,
    omega_tc: S,
) -> Turbine<S> {
    let pi_t = (p_es / p_em).min(1.0);
    let ln_pi_t = pi_t.ln();
    let w_t = (p_em / PA_PER_KPA)
        * par.k1_t
        * (S::cst(1.0) - (ln_pi_t * par.k2_t).exp()).max(EPS_T).sqrt()
        / t_em.sqrt();
    let expansion = S::cst(1.0) - (ln_pi_t * d.turbine_exponent).exp();
    let dh_is = t_em * par.cp_e * expansion;
    let bsr = (omega_tc * par.d_t / 2.0) / (dh_is.max(DH_IS_MIN) * 2.0).sqrt();
    let eta_t = efficiency(par, bsr);
    let t_out = t_em * (S::cst(1.0) - eta_t * expansion);
    let tq_t = w_t * eta_t * dh_is / omega_div(omega_tc);
    Turbine {
        pi_t,
        w_t,
        dh_is,
        bsr,
        eta_t,
        t_out,
        tq_t,
    }
}

/// (E24) η_t = η_t,max·(1 − ((BSR − BSR_opt)/BSR_opt)²), clamped to [η_t,min, η_t,max].
pub fn efficiency<S: Scalar>(par: &Parameters, bsr: S) -> S {
    let d = (bsr - par.bsr_opt) / par.bsr_opt;
    ((S::cst(1.0) - d * d) * par.eta_t_max).clamp(par.eta_t_min, par.eta_t_max)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn efficiency_clamps_and_peak() {
        let p = Parameters::default();
        assert_eq!(efficiency(&p, p.bsr_opt), p.eta_t_max);
        assert_eq!(efficiency(&p, 0.0), p.eta_t_min);
        assert_eq!(efficiency(&p, 5.0), p.eta_t_min);
        for i in 0..200 {
            let e = efficiency(&p, 0.01 * i as f64);
            assert!(e >= p.eta_t_min && e <= p.eta_t_max);
        }
    }
    #[test]
    fn flow_hand_value_and_guards() {
        let p = Parameters::default();
        let d = Derived::new(&p);
        let t = turbine(&p, &d, 180e3, 1100.0, 108e3, 14000.0);
        let pi: f64 = 0.6;
        let w = 0.019 * 180.0 * (1.0 - pi.powf(1.93171)).sqrt() / 1100.0_f64.sqrt();
        assert!((t.w_t - w).abs() < 1e-12);
        let e = 1.0 - pi.powf((p.gamma_e - 1.0) / p.gamma_e);
        assert!((t.dh_is - p.cp_e * 1100.0 * e).abs() < 1e-9);
        assert!(t.t_out < 1100.0 && t.tq_t > 0.0);
        // no reverse flow, finite at Π_t ≥ 1 and zero speed
        let t = turbine(&p, &d, 100e3, 900.0, 120e3, 0.0);
        assert_eq!(t.pi_t, 1.0);
        assert!(t.w_t > 0.0 && t.w_t < 1e-3 && t.tq_t == 0.0 && t.bsr == 0.0);
        assert!((t.t_out - 900.0).abs() < 1e-9);
    }
}
