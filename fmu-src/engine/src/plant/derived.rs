//! Constants derived from a parameter set, computed once per [`Parameters`] (when a
//! [`super::Plant`] is built) instead of in every right-hand-side evaluation, and the
//! terms that depend only on the inputs held over a communication step
//! ([`InputTerms`], computed once per [`super::Plant::advance`]).
//!
//! Each field is a pure function of the parameters (or inputs) named in its doc
//! comment; the component files use them where the paper's formula would recompute
//! them. Nothing here changes the model: every value equals the expression of its
//! equation up to rounding (checked in the tests below and in the component tests).

use super::actuator;
use super::control_volume::Gas;
use super::parameters::{throttle_area, Parameters, FULL_PERCENT};
use super::restriction::{CompressibleGas, Orifice};
use super::scalar::Scalar;
use super::signals::Inputs;
use super::torque;

/// Per-parameter-set constants of the right-hand side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Derived {
    /// (γ_a − 1)/γ_a [–]: exponent of the isentropic temperature ratio in the
    /// compressor (E7, E10).
    pub compressor_exponent: f64,
    /// (γ_e − 1)/γ_e [–]: exponent of the turbine expansion (E23).
    pub turbine_exponent: f64,
    /// 1/γ_e [–]: exponent of the residual-gas term of η_vol (E15).
    pub inv_gamma_e: f64,
    /// h_tot·π·d_em·L_em·n_pipes [W/K]: heat transfer conductance of the exhaust
    /// runners (E21).
    pub ua_em: f64,
    /// η_ign (E18) [–]: depends only on Δθ.
    pub eta_ign: f64,
    /// Air in the intake volumes (E4): R_a, c_p,a.
    pub air: Gas,
    /// Exhaust gas in the exhaust volumes (E4): R_e, c_p,e.
    pub exhaust: Gas,
    /// The throttle as a compressible restriction: air, Π_lin,th (E1, E2, E13).
    pub throttle: Orifice,
    /// The wastegate as a compressible restriction: exhaust, Π_lin,wg (E1, E2, E27).
    pub wastegate: Orifice,
}

impl Derived {
    /// The constants of `par`.
    pub fn new(par: &Parameters) -> Derived {
        Derived {
            compressor_exponent: (par.gamma_a - 1.0) / par.gamma_a,
            turbine_exponent: (par.gamma_e - 1.0) / par.gamma_e,
            inv_gamma_e: 1.0 / par.gamma_e,
            ua_em: par.h_tot * std::f64::consts::PI * par.d_em * par.l_em * par.n_pipes,
            eta_ign: torque::ignition_efficiency(par),
            air: Gas::new(par.r_a, par.cp_a),
            exhaust: Gas::new(par.r_e, par.cp_e),
            throttle: Orifice::new(&CompressibleGas {
                r: par.r_a,
                gamma: par.gamma_a,
                pi_lin: par.pi_lin_th,
            }),
            wastegate: Orifice::new(&CompressibleGas {
                r: par.r_e,
                gamma: par.gamma_e,
                pi_lin: par.pi_lin_wg,
            }),
        }
    }
}

/// rpm → rad/s: ω_e = N·π/30.
pub fn omega_e<S: Scalar>(speed_rpm: S) -> S {
    speed_rpm * std::f64::consts::PI / 30.0
}

/// Terms that depend only on the inputs (held over a communication step) and the
/// parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputTerms<S = f64> {
    /// Throttle position α limited to [0, 100] % [%].
    pub alpha: S,
    /// Throttle effective area A_th(α) [m²] (E13).
    pub a_th: S,
    /// Engine speed ω_e = N·π/30 with N ≥ 0 [rad/s].
    pub omega_e: S,
    /// The speed part of the FMEP bracket (E19), (C_0 + C_1·S_p^e)·Π_bl [Pa].
    pub fmep_speed: S,
    /// Weight of p_bc in the actuator pressure p_wg (P4) at u_wg [–].
    pub wg_blend: S,
    /// Wastegate opening pressure p0(N) [Pa] (P1).
    pub p0: S,
}

impl InputTerms {
    /// The terms for inputs `u` (throttle limited to [0, 100] %, speed to ≥ 0).
    pub fn new(par: &Parameters, u: &Inputs) -> InputTerms {
        InputTerms::at(par, u.u_wg, u.throttle, u.speed)
    }
}

impl<S: Scalar> InputTerms<S> {
    /// The terms for the inputs u_wg [%], throttle [%] and speed [rpm] as numbers of
    /// type `S` (with [`super::scalar::Dual`]: their derivatives along a direction).
    pub fn at(par: &Parameters, u_wg: S, throttle: S, speed: S) -> InputTerms<S> {
        let alpha = throttle.clamp(0.0, FULL_PERCENT);
        let w = omega_e(speed.max(0.0));
        InputTerms {
            alpha,
            a_th: throttle_area(par, alpha),
            omega_e: w,
            fmep_speed: torque::fmep_speed_term(par, w),
            wg_blend: actuator::pressure_blend(par, u_wg),
            p0: actuator::opening_pressure(par, speed),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::restriction::{pi_critical, psi_lin};

    /// The constants equal the expressions they replace, for both shipped sets.
    #[test]
    fn constants_match_their_definitions() {
        for json in [
            crate::plant::parameters::BASELINE_JSON,
            crate::plant::parameters::BIG_TURBO_JSON,
        ] {
            let p = Parameters::from_json(json).unwrap();
            let d = Derived::new(&p);
            assert_eq!(d.compressor_exponent, (p.gamma_a - 1.0) / p.gamma_a);
            assert_eq!(d.eta_ign, torque::ignition_efficiency(&p));
            assert!((d.turbine_exponent - (1.0 - 1.0 / p.gamma_e)).abs() < 1e-15);
            assert!((d.inv_gamma_e * p.gamma_e - 1.0).abs() < 1e-15);
            // Π* floor of the throttle: max(Π_lin, Π_cr); the knee value Ψ(Π*).
            let pc = pi_critical(p.gamma_a);
            assert!((d.throttle.pi_star_min - pc.max(p.pi_lin_th)).abs() < 1e-15);
            let k = d.throttle.psi_lin(p.pi_lin_th + 1e-3);
            let r = psi_lin(p.pi_lin_th + 1e-3, p.gamma_a, p.pi_lin_th);
            assert!((k - r).abs() < 1e-14 * r.abs().max(1e-300), "{k} vs {r}");
        }
    }

    #[test]
    fn input_terms_hand_values() {
        let p = Parameters::default();
        let t = InputTerms::new(
            &p,
            &Inputs {
                u_wg: 0.0,
                throttle: 130.0,
                speed: -5.0,
            },
        );
        assert_eq!(t.alpha, 100.0);
        assert_eq!(t.omega_e, 0.0);
        assert!((omega_e(3000.0) - 100.0 * std::f64::consts::PI).abs() < 1e-12);
        assert_eq!(t.wg_blend, 0.0);
        assert_eq!(t.a_th, throttle_area(&p, 100.0));
        // at 3000 rpm the FMEP bracket's speed part: (C0 + C1·S_p^1.8)·Π_bl·1e5
        let w = 3000.0 * std::f64::consts::PI / 30.0;
        let sp: f64 = p.stroke * w / std::f64::consts::PI;
        let t = InputTerms::new(
            &p,
            &Inputs {
                u_wg: 100.0,
                throttle: 50.0,
                speed: 3000.0,
            },
        );
        let expect = (p.fmep_c0 + p.fmep_c1 * sp.powf(p.fmep_sp_exp)) * p.pi_bl * 1e5;
        assert!((t.fmep_speed - expect).abs() < 1e-9 * expect);
        assert_eq!(t.wg_blend, 1.0);
        assert_eq!(t.p0, actuator::opening_pressure(&p, 3000.0));
    }
}
