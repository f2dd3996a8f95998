//! Throttle (docs/model.md §5.6, E13): compressible restriction between V_ic and V_im.

use super::parameters::Parameters;
use super::restriction::{Flow, Orifice};

/// Throttle plate angle θ = (gain·α + offset)·π/180 [rad], α [%] (E13: 0.86 and 4 deg).
pub fn angle(par: &Parameters, alpha: f64) -> f64 {
    (par.theta_gain * alpha + par.theta_offset).to_radians()
}

/// Effective area A_th = a0 + a1·θ + a2·θ² [m²] (E13).
pub fn area(par: &Parameters, alpha: f64) -> f64 {
    let th = angle(par, alpha);
    par.a0 + par.a1 * th + par.a2 * th * th
}

/// (E13) W_th = (E2)(A_th, p_ic, T_ic → p_im; R_a, γ_a, Π_lin,th) [kg/s] with the
/// area A_th = [`area`](α) [m²] and the throttle's [`Orifice`] (air, Π_lin,th).
/// Isenthalpic: the stream enters V_im at T_ic (or V_ic at T_im when reversed).
pub fn throttle_flow(
    orifice: &Orifice,
    a_th: f64,
    p_ic: f64,
    t_ic: f64,
    p_im: f64,
    t_im: f64,
) -> Flow {
    orifice.flow(a_th, (p_ic, t_ic), (p_im, t_im))
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn area_end_points() {
        let p = Parameters::default();
        assert!((area(&p, 100.0) - 2.94e-3).abs() < 0.005e-3);
        assert!((area(&p, 0.0) - 6.7e-6).abs() < 0.05e-6);
    }
}
