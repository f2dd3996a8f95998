//! Throttle (docs/model.md §5.6, E13): compressible restriction between V_ic and V_im.

use super::parameters::Parameters;
use super::restriction::{Flow, Orifice};
use super::scalar::Scalar;

/// Throttle plate angle θ = (gain·α + offset)·π/180 [rad], α [%] (E13: 0.86 and 4 deg).
pub fn angle<S: Scalar>(par: &Parameters, alpha: S) -> S {
    // as f64::to_radians
    (alpha * par.theta_gain + par.theta_offset) * (std::f64::consts::PI / 180.0)
}

/// Effective area A_th = a0 + a1·θ + a2·θ² [m²] (E13).
pub fn area<S: Scalar>(par: &Parameters, alpha: S) -> S {
    let th = angle(par, alpha);
    th * par.a1 + par.a0 + th * par.a2 * th
}

/// (E13) W_th = (E2)(A_th, p_ic, T_ic → p_im; R_a, γ_a, Π_lin,th) [kg/s] with the
/// area A_th = [`area`](α) [m²] and the throttle's [`Orifice`] (air, Π_lin,th).
/// Isenthalpic: the stream enters V_im at T_ic (or V_ic at T_im when reversed).
pub fn throttle_flow<S: Scalar>(
    orifice: &Orifice,
    a_th: S,
    p_ic: S,
    t_ic: S,
    p_im: S,
    t_im: S,
) -> Flow<S> {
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
