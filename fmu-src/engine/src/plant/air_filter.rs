//! Air filter (docs/model.md §5.3, E5): incompressible restriction from ambient to V_af.

use super::parameters::Parameters;
use super::restriction::{incompressible, Flow};

/// (E5) W_af = (E3)(p_amb, T_amb → p_af; H_af, p_lin,af) [kg/s]; `p_af` [Pa], `t_af` [K].
pub fn air_filter_flow(par: &Parameters, p_af: f64, t_af: f64) -> Flow {
    incompressible(par.h_af, par.p_lin_af, par.p_amb, par.t_amb, p_af, t_af)
}
