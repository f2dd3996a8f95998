//! Throttle (docs/model.md §5.6, E13): compressible restriction between V_ic and V_im.
//! Its area map A_th(α) is [`throttle_area`](super::parameters::throttle_area), with the
//! parameters (whose check needs it).

use super::restriction::{Flow, Orifice};
use super::scalar::Scalar;

/// (E13) W_th = (E2)(A_th, p_ic, T_ic → p_im; R_a, γ_a, Π_lin,th) [kg/s] with the area
/// A_th = [`throttle_area`](super::parameters::throttle_area)(α) [m²] and the
/// throttle's [`Orifice`] (air, Π_lin,th).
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
