//! Exhaust system / catalyst (docs/model.md §5.12, E28).

use super::parameters::Parameters;
use super::restriction::{incompressible, Flow};

/// (E28) W_es = (E3)(p_es, T_es → p_amb; H_es, p_lin,es) [kg/s]; reverse flow draws
/// ambient air at T_amb.
pub fn exhaust_system_flow(par: &Parameters, p_es: f64, t_es: f64) -> Flow {
    incompressible(par.h_es, par.p_lin_es, p_es, t_es, par.p_amb, par.t_amb)
}
