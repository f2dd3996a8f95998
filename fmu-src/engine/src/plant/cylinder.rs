//! Cylinder air, fuel and exhaust flow (docs/model.md §5.7, E14–E16).

use super::derived::Derived;
use super::parameters::{Parameters, PA_PER_KPA};
use super::scalar::Scalar;

/// Cylinder flows.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Cylinder<S = f64> {
    /// Volumetric efficiency η_vol [–] (E15).
    pub eta_vol: S,
    /// Air mass flow into the cylinders W_ac [kg/s] (E14).
    pub w_ac: S,
    /// Fuel mass flow W_f [kg/s] (E16).
    pub w_f: S,
    /// Exhaust mass flow W_e = W_ac + W_f [kg/s] (E16).
    pub w_e: S,
}

/// C_ηvol(p̃) = c4·p̃⁴ + … + c0 with p̃ = clamp(p_im, 25, 200 kPa) in kPa (E15).
pub fn c_eta_vol<S: Scalar>(par: &Parameters, p_im: S) -> S {
    let x = p_im.clamp(par.p_eta_vol_min, par.p_eta_vol_max) / PA_PER_KPA;
    (((x * par.c4 + par.c3) * x + par.c2) * x + par.c1) * x + par.c0
}

/// η_vol = C_ηvol(p̃)·(r_c − (p_em/p_im)^(1/γ_e))/(r_c − 1) (E15).
///
/// Deviation: limited to ≥ 0 (no reverse flow through the cylinders), which only
/// matters for p_em/p_im > r_c^γ_e ≈ 22, far outside the envelope.
pub fn volumetric_efficiency<S: Scalar>(par: &Parameters, d: &Derived, p_im: S, p_em: S) -> S {
    // (p_em/p_im)^(1/γ_e) as exp(ln(p_em/p_im)/γ_e)
    let residual = ((p_em / p_im).ln() * d.inv_gamma_e).exp();
    (c_eta_vol(par, p_im) * (S::cst(par.r_c) - residual) / (par.r_c - 1.0)).max(0.0)
}

/// (E14)–(E16) at p_im [Pa], T_im [K], p_em [Pa] and engine speed ω_e [rad/s].
pub fn cylinder<S: Scalar>(
    par: &Parameters,
    d: &Derived,
    p_im: S,
    t_im: S,
    p_em: S,
    omega_e: S,
) -> Cylinder<S> {
    let eta_vol = volumetric_efficiency(par, d, p_im, p_em);
    let w_ac = eta_vol * par.v_d * omega_e * p_im / (t_im * (4.0 * std::f64::consts::PI * par.r_a));
    let w_f = w_ac / (par.lambda * par.afs);
    Cylinder {
        eta_vol,
        w_ac,
        w_f,
        w_e: w_ac + w_f,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn c_eta_vol_values_and_clamp() {
        let p = Parameters::default();
        for (kpa, c) in [(50.0, 0.81), (100.0, 0.89), (180.0, 0.95), (200.0, 0.97)] {
            assert!((c_eta_vol(&p, kpa * 1e3) - c).abs() < 0.006, "{kpa}");
        }
        assert_eq!(c_eta_vol(&p, 250e3), c_eta_vol(&p, 200e3));
        assert_eq!(c_eta_vol(&p, 10e3), c_eta_vol(&p, 25e3));
        assert!(c_eta_vol(&p, 199e3) != c_eta_vol(&p, 200e3));
    }
    #[test]
    fn air_flow_hand_value() {
        let p = Parameters::default();
        let we = 2500.0 * std::f64::consts::PI / 30.0;
        let c = cylinder(&p, &Derived::new(&p), 100e3, 300.0, 100e3, we);
        let eta = c_eta_vol(&p, 100e3);
        let w = eta * 1.953e-3 * we * 100e3 / (4.0 * std::f64::consts::PI * 287.2 * 300.0);
        assert!((c.w_ac - w).abs() < 1e-12);
        assert!((c.w_e - w * (1.0 + 1.0 / 14.7)).abs() < 1e-12);
    }
}
