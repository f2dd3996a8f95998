//! Intercooler (docs/model.md §5.5, E11–E12).

use super::parameters::Parameters;
use super::restriction::{incompressible, Flow};
use super::scalar::Scalar;

/// (E11) W_ic = (E3)(p_c, T_c → p_ic; H_ic, p_lin,ic) [kg/s]. The temperature of the
/// flow (`t_up`) is that of its upstream volume; use [`outlet_temperature`] for the
/// cooled stream entering V_ic.
pub fn intercooler_flow<S: Scalar>(par: &Parameters, p_c: S, t_c: S, p_ic: S, t_ic: S) -> Flow<S> {
    incompressible(par.h_ic, par.p_lin_ic, p_c, t_c, p_ic, t_ic)
}

/// (E12) T_ic,out = T_c − ε_ic·(T_c − T_cool) [K], T_cool = T_amb + `dt_cool`.
pub fn outlet_temperature<S: Scalar>(par: &Parameters, t_c: S) -> S {
    let t_cool = par.t_amb + par.dt_cool;
    t_c - (t_c - t_cool) * par.eps_ic
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn effectiveness() {
        let p = Parameters::default();
        assert!((outlet_temperature(&p, 393.0) - (393.0 - 0.8 * 100.0)).abs() < 1e-12);
    }
}
