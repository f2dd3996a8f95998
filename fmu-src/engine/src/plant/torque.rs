//! Engine torque (docs/model.md §5.8, E17–E19).

use super::parameters::Parameters;
use super::scalar::Scalar;

/// Scale of Δθ in the (E18) fit [deg].
const DTHETA_SCALE: f64 = 100.0;
/// Pa per bar: the bracket of (E19) is in bar.
const PA_PER_BAR: f64 = 1e5;

/// (E18) η_ign = 1 − c_ign2·(Δθ/100)² − c_ign3·(Δθ/100)³ [–], Δθ [deg].
pub fn ignition_efficiency(par: &Parameters) -> f64 {
    let d = par.dtheta / DTHETA_SCALE;
    1.0 - par.c_ign2 * d * d - par.c_ign3 * d * d * d
}

/// The speed part of the (E19) bracket, (C_0 + C_1·S_p^e)·Π_bl [Pa] with
/// S_p = S·ω_e/π, at ω_e [rad/s] (constant while the speed input is held).
pub fn fmep_speed_term<S: Scalar>(par: &Parameters, omega_e: S) -> S {
    let s_p = omega_e * par.stroke / std::f64::consts::PI;
    (s_p.powf(par.fmep_sp_exp) * par.fmep_c1 + par.fmep_c0) * par.pi_bl * PA_PER_BAR
}

/// (E19) FMEP [Pa] at p_im [Pa] with the speed term of [`fmep_speed_term`];
/// BMEP = C_tq1 + C_tq2·p_im.
pub fn fmep_at<S: Scalar>(par: &Parameters, speed_term: S, p_im: S) -> S {
    let bmep = p_im * par.c_tq2 + par.c_tq1;
    let bracket = speed_term + bmep * par.fmep_c_bmep;
    bracket * par.xi_aux * (par.fmep_bore_ref / par.bore).sqrt()
}

/// (E19) FMEP [Pa] at p_im [Pa] and ω_e [rad/s].
pub fn fmep<S: Scalar>(par: &Parameters, p_im: S, omega_e: S) -> S {
    fmep_at(par, fmep_speed_term(par, omega_e), p_im)
}

/// (E17) Tq_e = Tq_ig − V_D·(p_em − p_im)/(4π) − V_D·FMEP/(4π) [N·m], with
/// Tq_ig = η_ign·η_otto·η_ig,ch·min(1, λ)·W_f·q_HV/ω_e, with `fmep` from [`fmep`].
/// `omega_e` must be > 0.
pub fn engine_torque<S: Scalar>(
    par: &Parameters,
    fmep: S,
    w_f: S,
    p_im: S,
    p_em: S,
    omega_e: S,
) -> S {
    let efficiency = ignition_efficiency(par) * par.eta_otto * par.eta_ig_ch * par.lambda.min(1.0);
    let tq_ig = w_f * efficiency * par.q_hv / omega_e;
    let four_pi = 4.0 * std::f64::consts::PI;
    tq_ig - (p_em - p_im) * par.v_d / four_pi - fmep * par.v_d / four_pi
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn ignition_efficiency_values() {
        let mut p = Parameters::default();
        assert_eq!(ignition_efficiency(&p), 1.0);
        p.dtheta = -10.0;
        assert!((ignition_efficiency(&p) - (1.0 - 0.03217 + 0.004722)).abs() < 1e-12);
    }
    #[test]
    fn torque_hand_value() {
        let p = Parameters::default();
        let we = 3000.0 * std::f64::consts::PI / 30.0;
        let sp = 0.0932 * we / std::f64::consts::PI;
        let fm = 0.487111
            * ((0.464 + 0.0072 * sp.powf(1.8)) * 1.85e5 + 0.0215 * (-2.76952e5 + 12.5822 * 1e5))
            * (0.075_f64 / 0.0817).sqrt();
        assert!((fmep(&p, 1e5, we) - fm).abs() < 1e-6);
        let tq = 0.565188 * 0.676945 * 0.005 * 44e6 / we
            - 1.953e-3 * (1.2e5 - 1e5) / (4.0 * std::f64::consts::PI)
            - 1.953e-3 * fm / (4.0 * std::f64::consts::PI);
        let fm = fmep(&p, 1e5, we);
        assert!((engine_torque(&p, fm, 0.005, 1e5, 1.2e5, we) - tq).abs() < 1e-9);
    }
}
