//! Exhaust temperature (docs/model.md §5.9, E20–E21).

use super::derived::Derived;
use super::parameters::Parameters;
use super::scalar::Scalar;

/// Guard W_e > 0 in (E21) [kg/s] (docs/model.md §8.5).
pub const W_E_MIN: f64 = 1e-6;

/// (E20) engine-out temperature T_e = T_0 + K_t·W_e [K], W_e [kg/s].
pub fn engine_out_temperature<S: Scalar>(par: &Parameters, w_e: S) -> S {
    w_e * par.k_t + par.t_0
}

/// (E21) T_em,in = T_amb + (T_e − T_amb)·exp(−h_tot·π·d_em·L_em·n_pipes/(W_e·c_p,e)) [K]
/// (the conductance h_tot·π·d_em·L_em·n_pipes is [`Derived::ua_em`]).
pub fn manifold_inlet_temperature<S: Scalar>(par: &Parameters, d: &Derived, w_e: S) -> S {
    let w = w_e.max(W_E_MIN);
    let t_e = engine_out_temperature(par, w);
    (t_e - par.t_amb) * (S::cst(-d.ua_em) / (w * par.cp_e)).exp() + par.t_amb
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn hand_value_and_limits() {
        let p = Parameters::default();
        let d = Derived::new(&p);
        let w = 0.08;
        let te = 1146.83 + 843.36 * w;
        let ua = 36.46 * std::f64::consts::PI * 0.04 * 0.17 * 4.0;
        let expect = 293.0 + (te - 293.0) * (-ua / (w * 1256.67)).exp();
        assert!((manifold_inlet_temperature(&p, &d, w) - expect).abs() < 1e-9);
        assert!(manifold_inlet_temperature(&p, &d, 0.0).is_finite());
        assert!(manifold_inlet_temperature(&p, &d, 0.0) >= p.t_amb);
    }
}
