//! Pneumatic wastegate actuator (seed paper eqs. 1–6; docs/model.md §5.14, P1–P6).
//!
//! Order (docs/model.md §2, binding): p_wg (P4) → static x̄ (P1) → small-opening correction
//! (P2, P3) → position dynamics H(s) (P6) → clamp to [0, 100] %. Pressures are in Pa
//! (the kPa values of docs/model.md §6.2 converted in [`Parameters`]), positions in %.

use super::parameters::Parameters;
use super::scalar::Scalar;

/// Actuator position limits [%].
pub const X_MIN: f64 = 0.0;
/// Fully open wastegate [%].
pub const X_MAX: f64 = super::parameters::FULL_PERCENT;

/// (P4) actuator pressure p_wg [Pa] for duty cycle u_wg [%], with p_ac, p_bc [Pa]:
/// p_ac below u_min, p_bc above u_max, and in between
/// p_wg = p_ac + (p_bc − p_ac)·((1 + κ)·s − κ·s²), s = (u − u_min)/(u_max − u_min),
/// which is a·u² + b·u + c with both continuity constraints built in.
pub fn actuator_pressure<S: Scalar>(par: &Parameters, u_wg: S, p_ac: S, p_bc: S) -> S {
    blend(pressure_blend(par, u_wg), p_ac, p_bc)
}

/// The weight of p_bc in (P4) at duty cycle u_wg [%]: 0 below u_min, 1 above u_max,
/// (1 + κ)·s − κ·s² in between [–] (a function of the input alone).
pub fn pressure_blend<S: Scalar>(par: &Parameters, u_wg: S) -> S {
    if u_wg < par.u_min {
        S::cst(0.0)
    } else if u_wg > par.u_max {
        S::cst(1.0)
    } else {
        let s = (u_wg - par.u_min) / (par.u_max - par.u_min);
        s * (1.0 + par.kappa) - s * par.kappa * s
    }
}

/// (P4) p_wg = p_ac + (p_bc − p_ac)·b for the weight b of [`pressure_blend`] [Pa]
/// (exactly p_ac at b = 0 and p_bc at b = 1).
pub fn blend<S: Scalar>(b: S, p_ac: S, p_bc: S) -> S {
    if b == 1.0 {
        p_bc
    } else {
        p_ac + (p_bc - p_ac) * b
    }
}

/// p0(N) = p0_ref + slope·(N_c − N_lo), N_c = clamp(N, N_lo, N_hi) [Pa] (P1, docs/model.md §6.3.3:
/// 134 kPa − 17 kPa·(N_c − 2500)/2000).
pub fn opening_pressure<S: Scalar>(par: &Parameters, speed_rpm: S) -> S {
    let n_c = speed_rpm.clamp(par.n_p0_lo, par.n_p0_hi);
    (n_c - par.n_p0_lo) * par.p0_slope + par.p0_ref
}

/// (P1) static position x̄ = k(N)·(p_wg − p0(N)) [%] (k constant in speed, docs/model.md §6.3.3).
pub fn static_position<S: Scalar>(par: &Parameters, p_wg: S, speed_rpm: S) -> S {
    (p_wg - opening_pressure(par, speed_rpm)) * par.k_wg
}

/// (P2, P3) small-opening correction for an oscillation of amplitude A [%] that
/// saturates at 0: m = clamp(x̄, −A, A), φ = arccos(−m/A),
/// Δx = (A·sin φ + m·φ)/π − m, x_s = max(0, x̄ + Δx). A = 0 gives max(0, x̄).
pub fn small_opening<S: Scalar>(x_bar: S, amp: f64) -> S {
    if amp <= 0.0 {
        return x_bar.max(0.0);
    }
    let m = x_bar.clamp(-amp, amp);
    let y = (-m / amp).clamp(-1.0, 1.0);
    let phi = y.acos();
    // sin(arccos y) = sqrt(1 − y²) on [−1, 1]
    let sin_phi = (S::cst(1.0) - y * y).max(0.0).sqrt();
    let dx = (sin_phi * amp + m * phi) / std::f64::consts::PI - m;
    (x_bar + dx).max(0.0)
}

/// The static chain P4 → P1 → (P2, P3): the input x_s [%] of the position dynamics.
/// With the correction switched off, x_s = max(0, x̄) (the A = 0 case).
pub fn static_chain<S: Scalar>(
    par: &Parameters,
    u_wg: S,
    p_ac: S,
    p_bc: S,
    speed_rpm: S,
) -> (S, S) {
    static_chain_at(
        par,
        pressure_blend(par, u_wg),
        opening_pressure(par, speed_rpm),
        p_ac,
        p_bc,
    )
}

/// [`static_chain`] with the input-only terms given: the (P4) weight `b`
/// ([`pressure_blend`]) and the opening pressure `p0` [Pa] ([`opening_pressure`]).
pub fn static_chain_at<S: Scalar>(par: &Parameters, b: S, p0: S, p_ac: S, p_bc: S) -> (S, S) {
    let p_wg = blend(b, p_ac, p_bc);
    let x_bar = (p_wg - p0) * par.k_wg;
    let amp = if par.small_opening_correction {
        par.amp_a
    } else {
        0.0
    };
    (p_wg, small_opening(x_bar, amp))
}

/// (P6) H(s) = (β·T·s + 1)/(T·s + 1)²: T·dz1/dt = x_s − z1, T·dz2/dt = z1 − z2.
/// Returns (dz1/dt, dz2/dt) [%/s]. The lags always run (also with the dynamics
/// switched off, where they are merely not used for the output).
pub fn lag_rates<S: Scalar>(par: &Parameters, x_s: S, z1: S, z2: S) -> (S, S) {
    ((x_s - z1) / par.t_wg, (z1 - z2) / par.t_wg)
}

/// (P6) output x_wg = clamp(β·z1 + (1 − β)·z2, 0, 100) [%]; with the position
/// dynamics off (H = 1) x_wg = clamp(x_s, 0, 100).
pub fn position<S: Scalar>(par: &Parameters, x_s: S, z1: S, z2: S) -> S {
    let x = if par.position_dynamics {
        z1 * par.beta_wg + z2 * (1.0 - par.beta_wg)
    } else {
        x_s
    };
    x.clamp(X_MIN, X_MAX)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn p4_continuity_and_ends() {
        let p = Parameters::default();
        let (pac, pbc) = (180e3, 96e3);
        let e = 1e-9;
        assert_eq!(actuator_pressure(&p, 0.0, pac, pbc), pac);
        assert_eq!(actuator_pressure(&p, p.u_min - e, pac, pbc), pac);
        assert!((actuator_pressure(&p, p.u_min, pac, pbc) - pac).abs() < 1e-6);
        assert!((actuator_pressure(&p, p.u_max, pac, pbc) - pbc).abs() < 1e-6);
        assert_eq!(actuator_pressure(&p, p.u_max + e, pac, pbc), pbc);
        assert_eq!(actuator_pressure(&p, 100.0, pac, pbc), pbc);
        // a, b, c form of (P4), docs/model.md §5.14
        let (du, d, k, um) = (p.u_max - p.u_min, pbc - pac, p.kappa, p.u_min);
        let a = -k * d / (du * du);
        let b = (1.0 + k) * d / du + 2.0 * k * d * um / (du * du);
        let c = pac - (1.0 + k) * d * um / du - k * d * um * um / (du * du);
        for u in [20.0, 44.0, 60.0, 90.0] {
            assert!((actuator_pressure(&p, u, pac, pbc) - (a * u * u + b * u + c)).abs() < 1e-6);
        }
    }

    #[test]
    fn p1_opening_pressure_law() {
        let p = Parameters::default();
        assert_eq!(opening_pressure(&p, 1000.0), 134e3);
        assert_eq!(opening_pressure(&p, 2500.0), 134e3);
        assert!((opening_pressure(&p, 4500.0) - 117e3).abs() < 1e-9);
        assert!((opening_pressure(&p, 6500.0) - 117e3).abs() < 1e-9);
        assert!((static_position(&p, 146.8e3, 2500.0) - 1.5 * 12.8).abs() < 1e-9);
    }

    #[test]
    fn p2_small_opening_values() {
        let a = 5.0;
        assert_eq!(small_opening(-a, a), 0.0);
        assert_eq!(small_opening(-10.0, a), 0.0);
        assert!((small_opening(0.0, a) - a / PI).abs() < 1e-12);
        assert!((small_opening(a, a) - a).abs() < 1e-12);
        assert!((small_opening(12.0, a) - 12.0).abs() < 1e-12);
        assert_eq!(small_opening(-1.0, 0.0), 0.0);
        assert_eq!(small_opening(3.0, 0.0), 3.0);
        // monotone and ≥ max(0, x̄)
        let mut last = 0.0;
        for i in 0..=200 {
            let x = -6.0 + 0.06 * i as f64;
            let xs = small_opening(x, a);
            assert!(xs >= last - 1e-12 && xs >= x.max(0.0) - 1e-12);
            last = xs;
        }
    }

    /// The sqrt form of sin φ equals the paper's sin(arccos(−m/A)) of (P3).
    #[test]
    fn p3_sqrt_form_equals_sin_acos() {
        let a = 5.0;
        for i in 0..=400 {
            let x = -6.0 + 0.03 * i as f64;
            let m: f64 = x.clamp(-a, a);
            let phi = (-m / a).acos();
            let paper = (x + (a * phi.sin() + m * phi) / PI - m).max(0.0);
            assert!((small_opening(x, a) - paper).abs() < 1e-13, "{x}");
        }
    }

    /// Unit step of H(s) from the realisation, RK4 with a small step.
    fn step_peak(beta: f64, t: f64) -> (f64, f64) {
        let p = Parameters {
            beta_wg: beta,
            t_wg: t,
            ..Parameters::default()
        };
        let (mut z1, mut z2, dt) = (0.0_f64, 0.0_f64, 1e-4 * t);
        let mut peak = (0.0, 0.0);
        let y = |z1: f64, z2: f64| beta * z1 + (1.0 - beta) * z2;
        for i in 0..(20.0 * t / dt) as usize {
            let f = |a: f64, b: f64| lag_rates(&p, 1.0, a, b);
            let k1 = f(z1, z2);
            let k2 = f(z1 + 0.5 * dt * k1.0, z2 + 0.5 * dt * k1.1);
            let k3 = f(z1 + 0.5 * dt * k2.0, z2 + 0.5 * dt * k2.1);
            let k4 = f(z1 + dt * k3.0, z2 + dt * k3.1);
            z1 += dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            z2 += dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            if y(z1, z2) > peak.0 {
                peak = (y(z1, z2), (i + 1) as f64 * dt);
            }
        }
        assert!((y(z1, z2) - 1.0).abs() < 1e-6);
        peak
    }

    #[test]
    fn p6_step_overshoot_and_peak_time() {
        for &(beta, t) in &[(3.0, 0.25), (2.5, 0.2), (5.0, 0.1)] {
            let (peak, tp) = step_peak(beta, t);
            let os = (beta - 1.0) * (-beta / (beta - 1.0)).exp();
            assert!((peak - 1.0 - os).abs() < 1e-6, "{beta}: {peak}");
            assert!((tp - t * beta / (beta - 1.0)).abs() < 2e-3 * t, "{tp}");
        }
        assert!(((3.0 - 1.0) * (-1.5_f64).exp() - 0.446).abs() < 1e-3);
    }

    #[test]
    fn p6_output_clamp_and_switch() {
        let mut p = Parameters::default();
        assert_eq!(position(&p, 0.0, -3.0, 0.0), 0.0);
        assert_eq!(position(&p, 0.0, 60.0, 0.0), 100.0);
        assert!((position(&p, 0.0, 10.0, 5.0) - 20.0).abs() < 1e-12);
        p.position_dynamics = false;
        assert_eq!(position(&p, 42.0, 10.0, 5.0), 42.0);
        assert_eq!(position(&p, 142.0, 10.0, 5.0), 100.0);
        p.small_opening_correction = false;
        assert_eq!(static_chain(&p, 100.0, 150e3, 96e3, 2500.0).1, 0.0);
        p.small_opening_correction = true;
        assert!(static_chain(&p, 100.0, 150e3, 96e3, 2500.0).1 == 0.0);
        let (_, xs) = static_chain(&p, 0.0, 134e3, 96e3, 2500.0);
        assert!((xs - 5.0 / PI).abs() < 1e-9);
    }
}
