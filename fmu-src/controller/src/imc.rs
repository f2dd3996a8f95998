//! The controller's tuning rule (the paper's eq. 8), shared by the tables' check
//! ([`crate::tables`]) and the per-sample algorithm ([`crate::controller`]).

/// Eq. 8: the ideal PID of IMC for K/(T²s² + 2ζTs + 1) and G_d = 1/(λs + 1):
/// K_p = 2Tζ/(λK), K_i = 1/(λK), K_d = T²/(λK). (K [kPa/%], T, λ [s].)
pub fn imc_gains(k: f64, zeta: f64, t: f64, lambda: f64) -> (f64, f64, f64) {
    let d = lambda * k;
    (2.0 * t * zeta / d, 1.0 / d, t * t / d)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1.0)
    }

    #[test]
    fn imc_gains_of_eq_8() {
        // K = 2 kPa/%, ζ = 0.8, T = 0.1 s, λ = 0.25 s: λK = 0.5.
        let (kp, ki, kd) = imc_gains(2.0, 0.8, 0.1, 0.25);
        assert!(close(kp, 2.0 * 0.1 * 0.8 / 0.5), "{kp}"); // 0.32 %/kPa
        assert!(close(kp, 0.32));
        assert!(close(ki, 2.0)); // 1/0.5 %/(kPa s)
        assert!(close(kd, 0.02)); // 0.01/0.5 % s/kPa
    }
}
