//! Compressor (docs/model.md §5.4, E6–E10): ellipse Ψ–Φ flow characteristic with the VEP4
//! choke-side blend, quadratic efficiency in transformed coordinates.

use super::derived::Derived;
use super::parameters::Parameters;
use super::scalar::Scalar;
use super::turbo_shaft::omega_div;

/// Compressor operating point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Compressor<S = f64> {
    /// Pressure ratio Π_c = p_c/p_af [–] (E6, raw).
    pub pi_c: S,
    /// Mass flow W_c [kg/s] (E8).
    pub w_c: S,
    /// Efficiency η_c [–] (E9).
    pub eta_c: S,
    /// Outlet temperature T_c,out [K] (E10).
    pub t_out: S,
    /// Torque Tq_c [N·m] (E10).
    pub tq_c: S,
}

/// The isentropic temperature rise Π̂^((γ−1)/γ) − 1 [–], Π̂ = max(Π_c, 1), shared by
/// (E7) and (E10): the compressor's one power, as exp(((γ−1)/γ)·ln Π̂).
pub fn isentropic_rise<S: Scalar>(d: &Derived, pi_c: S) -> S {
    if pi_c > 1.0 {
        (pi_c.ln() * d.compressor_exponent).exp() - 1.0
    } else {
        S::cst(0.0)
    }
}

/// Head parameter Ψ_c = 2·c_p,a·T_af·(Π̂^((γ−1)/γ) − 1)/Û_c² [–] (E7), Π̂ = max(Π, 1),
/// Û_c = ω̂·D_c/2; `rise` = Π̂^((γ−1)/γ) − 1 from [`isentropic_rise`].
pub fn head_parameter<S: Scalar>(par: &Parameters, rise: S, t_af: S, omega_tc: S) -> S {
    let u_hat = omega_div(omega_tc) * par.d_c / 2.0;
    t_af * (2.0 * par.cp_a) * rise / (u_hat * u_hat)
}

/// Flow parameter Φ_c = sqrt(max(0, (1 − K1·Ψ_c²)/K2)) [–] (E7).
pub fn flow_parameter<S: Scalar>(par: &Parameters, psi_c: S) -> S {
    ((S::cst(1.0) - psi_c * par.k1_c * psi_c) / par.k2_c)
        .max(0.0)
        .sqrt()
}

/// Mass flow W_c [kg/s] (E8). `omega_tc` is the clamped shaft speed [rad/s].
pub fn mass_flow<S: Scalar>(
    par: &Parameters,
    d: &Derived,
    p_af: S,
    t_af: S,
    p_c: S,
    omega_tc: S,
) -> S {
    let pi_c = p_c / p_af;
    flow_at(par, p_af, t_af, pi_c, isentropic_rise(d, pi_c), omega_tc)
}

/// (E8) at Π_c = `pi_c` with its [`isentropic_rise`] `rise`.
fn flow_at<S: Scalar>(par: &Parameters, p_af: S, t_af: S, pi_c: S, rise: S, omega_tc: S) -> S {
    let u_c = omega_tc * par.d_c / 2.0;
    let scale = p_af * u_c * std::f64::consts::PI * par.d_c * par.d_c / (t_af * (2.0 * par.r_a));
    if pi_c >= 1.0 {
        scale * flow_parameter(par, head_parameter(par, rise, t_af, omega_tc))
    } else {
        // VEP4 blend: weight of W_c|Π=1 is (Π − Π_ch)/(1 − Π_ch) = 2Π − 1 for Π_ch = 0.5,
        // clamped at 0 so that W_c = W_fix below Π_ch.
        let w1 = scale / par.k2_c.sqrt();
        let f = ((pi_c - par.pi_c_choke) / (1.0 - par.pi_c_choke)).clamp(0.0, 1.0);
        w1 * f + (S::cst(1.0) - f) * par.w_fix
    }
}

/// Efficiency η_c (E9) at mass flow `w_c` [kg/s], clamped to [η_c,min, η_c,max].
///
/// Deviation: the sources' upper bound is "< 1" (docs/model.md §9 D12); for a positive semi-definite Q (the
/// baseline) η_c ≤ η_c,max < 1 anyway, and η_c,max is the natural bound otherwise.
pub fn efficiency<S: Scalar>(par: &Parameters, p_af: S, t_af: S, pi_c: S, w_c: S) -> S {
    let w_corr = w_c * (t_af / par.t_std).sqrt() / (p_af / par.p_std);
    let x1 = w_corr - par.w_opt;
    let x2 = (pi_c.max(1.0) - 1.0).sqrt() + 1.0 - par.pi_opt;
    let q = x1 * par.q11 * x1 + x1 * (2.0 * par.q12) * x2 + x2 * par.q22 * x2;
    (S::cst(par.eta_c_max) - q).clamp(par.eta_c_min, par.eta_c_max)
}

/// The full compressor (E6–E10) at inlet (p_af [Pa], T_af [K]), outlet pressure p_c
/// [Pa] and clamped shaft speed ω_tc [rad/s].
pub fn compressor<S: Scalar>(
    par: &Parameters,
    d: &Derived,
    p_af: S,
    t_af: S,
    p_c: S,
    omega_tc: S,
) -> Compressor<S> {
    let pi_c = p_c / p_af;
    let rise = isentropic_rise(d, pi_c);
    let w_c = flow_at(par, p_af, t_af, pi_c, rise, omega_tc);
    let eta_c = efficiency(par, p_af, t_af, pi_c, w_c);
    let t_out = t_af * (rise / eta_c + 1.0);
    let tq_c = w_c * par.cp_a * (t_out - t_af) / omega_div(omega_tc);
    Compressor {
        pi_c,
        w_c,
        eta_c,
        t_out,
        tq_c,
    }
}

/// Maximum pressure ratio at speed Π_c,max = (1 + U_c²/(2·c_p,a·T_af·sqrt(K1)))^(γ/(γ−1)) (E8).
pub fn max_pressure_ratio(par: &Parameters, t_af: f64, omega_tc: f64) -> f64 {
    let u_c = omega_tc * par.d_c / 2.0;
    (1.0 + u_c * u_c / (2.0 * par.cp_a * t_af * par.k1_c.sqrt()))
        .powf(par.gamma_a / (par.gamma_a - 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipse_limits() {
        let p = Parameters::default();
        let d = Derived::new(&p);
        assert!((1.0 / p.k1_c.sqrt() - 1.769).abs() < 1e-3);
        assert!((1.0 / p.k2_c.sqrt() - 0.2347).abs() < 1e-4);
        let w = 15000.0;
        let pmax = max_pressure_ratio(&p, 293.0, w);
        // zero flow at and above Π_c,max, positive just below
        assert_eq!(mass_flow(&p, &d, 1e5, 293.0, 1e5 * pmax * 1.0001, w), 0.0);
        assert_eq!(mass_flow(&p, &d, 1e5, 293.0, 1e5 * pmax * 1.5, w), 0.0);
        assert!(mass_flow(&p, &d, 1e5, 293.0, 1e5 * pmax * 0.99, w) > 0.0);
        // the shared rise is the paper's Π^((γ−1)/γ) − 1
        let pi: f64 = 1.7;
        let r = pi.powf((p.gamma_a - 1.0) / p.gamma_a) - 1.0;
        assert!((isentropic_rise(&d, pi) - r).abs() < 1e-15);
        assert_eq!(isentropic_rise(&d, 0.8), 0.0);
    }

    #[test]
    fn choke_blend_continuous_and_clamped() {
        let p = Parameters::default();
        let d = Derived::new(&p);
        let mass_flow = |a, b, c, w| mass_flow(&p, &d, a, b, c, w);
        let w = 12000.0;
        let a = mass_flow(1e5, 293.0, 1e5 * (1.0 + 1e-12), w);
        let b = mass_flow(1e5, 293.0, 1e5 * (1.0 - 1e-12), w);
        assert!((a - b).abs() < 1e-9);
        let u = w * p.d_c / 2.0;
        let w1 = 1e5 * u * std::f64::consts::PI * p.d_c * p.d_c / (2.0 * p.r_a * 293.0)
            * (1.0 / p.k2_c).sqrt();
        assert!((a - w1).abs() < 1e-12);
        assert!((mass_flow(1e5, 293.0, 0.5e5, w) - p.w_fix).abs() < 1e-12);
        assert!((mass_flow(1e5, 293.0, 0.2e5, w) - p.w_fix).abs() < 1e-12);
        let m = mass_flow(1e5, 293.0, 0.75e5, w);
        assert!((m - (0.5 * w1 + 0.5 * p.w_fix)).abs() < 1e-12);
    }

    #[test]
    fn efficiency_within_clamps_and_peak() {
        let p = Parameters::default();
        // at the optimum: W_corr = W_opt and sqrt(Π−1)+1 = Π_opt
        let pi = (p.pi_opt - 1.0).powi(2) + 1.0;
        let e = efficiency(&p, p.p_std, p.t_std, pi, p.w_opt);
        assert!((e - p.eta_c_max).abs() < 1e-12);
        for i in 0..50 {
            for j in 0..50 {
                let e = efficiency(&p, 1e5, 300.0, 0.5 + 0.06 * i as f64, 0.006 * j as f64);
                assert!(e >= p.eta_c_min && e <= p.eta_c_max);
            }
        }
        assert_eq!(efficiency(&p, 1e5, 300.0, 3.0, 2.0), p.eta_c_min);
    }

    #[test]
    fn torque_is_power_over_speed() {
        let p = Parameters::default();
        let d = Derived::new(&p);
        let c = compressor(&p, &d, 95e3, 293.0, 170e3, 13000.0);
        assert!(c.w_c > 0.0 && c.t_out > 293.0);
        let power = c.w_c * p.cp_a * (c.t_out - 293.0);
        assert!((c.tq_c * 13000.0 - power).abs() < 1e-9 * power);
        // zero speed: no division by zero
        let c0 = compressor(&p, &d, 95e3, 293.0, 170e3, 0.0);
        assert!(c0.tq_c.is_finite() && c0.w_c == 0.0);
    }
}
