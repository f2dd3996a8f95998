//! Wastegate flow (docs/model.md §5.11, E26–E27).

use super::parameters::{Parameters, FULL_PERCENT};
use super::restriction::{Flow, Orifice};
use super::scalar::Scalar;

/// (E26) A_wg = C_d,wg·A_wg,max·x_wg/100 [m²], x_wg [%].
pub fn area<S: Scalar>(par: &Parameters, x_wg: S) -> S {
    x_wg * par.cd_a_wg / FULL_PERCENT
}

/// (E27) W_wg = (E2)(A_wg, p_em, T_em → p_es; R_e, γ_e, Π_lin,wg) [kg/s], reversible;
/// `orifice` is the wastegate's (exhaust gas, Π_lin,wg).
pub fn wastegate_flow<S: Scalar>(
    par: &Parameters,
    orifice: &Orifice,
    x_wg: S,
    p_em: S,
    t_em: S,
    p_es: S,
    t_es: S,
) -> Flow<S> {
    orifice.flow(area(par, x_wg), (p_em, t_em), (p_es, t_es))
}
