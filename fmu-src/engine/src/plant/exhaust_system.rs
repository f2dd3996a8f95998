//! Exhaust system / catalyst (docs/model.md §5.12, E28).

use super::parameters::Parameters;
use super::restriction::{incompressible, Flow};
use super::scalar::Scalar;

/// (E28) W_es = (E3)(p_es, T_es → p_amb; H_es, p_lin,es) [kg/s]; reverse flow draws
/// ambient air at T_amb.
pub fn exhaust_system_flow<S: Scalar>(par: &Parameters, p_es: S, t_es: S) -> Flow<S> {
    let (p_amb, t_amb) = (S::cst(par.p_amb), S::cst(par.t_amb));
    incompressible(par.h_es, par.p_lin_es, p_es, t_es, p_amb, t_amb)
}
