//! Air filter (docs/model.md §5.3, E5): incompressible restriction from ambient to V_af.

use super::parameters::Parameters;
use super::restriction::{incompressible, Flow};
use super::scalar::Scalar;

/// (E5) W_af = (E3)(p_amb, T_amb → p_af; H_af, p_lin,af) [kg/s]; `p_af` [Pa], `t_af` [K].
pub fn air_filter_flow<S: Scalar>(par: &Parameters, p_af: S, t_af: S) -> Flow<S> {
    let (p_amb, t_amb) = (S::cst(par.p_amb), S::cst(par.t_amb));
    incompressible(par.h_af, par.p_lin_af, p_amb, t_amb, p_af, t_af)
}
