//! Flow restrictions (docs/model.md §5.1, E1–E3): one compressible and one incompressible
//! function serve every restriction of the plant (throttle, wastegate; air filter,
//! intercooler, exhaust system). Flows are signed: positive from port 1 to port 2.

use super::scalar::Scalar;

/// Critical pressure ratio Π_cr = (2/(γ+1))^(γ/(γ−1)) [–] (E1).
pub fn pi_critical(gamma: f64) -> f64 {
    (2.0 / (gamma + 1.0)).powf(gamma / (gamma - 1.0))
}

/// Ψ(Π, γ) = sqrt(2γ/(γ−1)·(Π^(2/γ) − Π^((γ+1)/γ))) at Π* = max(Π, Π_cr) [–] (E1).
pub fn psi(pi: f64, gamma: f64) -> f64 {
    let p = pi.max(pi_critical(gamma));
    let arg = 2.0 * gamma / (gamma - 1.0) * (p.powf(2.0 / gamma) - p.powf((gamma + 1.0) / gamma));
    arg.max(0.0).sqrt()
}

/// Linearised Ψ_li(Π) (E1): Ψ(Π*) for Π ≤ Π_lin, and
/// Ψ(max(Π_lin, Π_cr))·(1 − Π)/(1 − Π_lin) above, so that Ψ_li(1) = 0 with a
/// finite slope.
pub fn psi_lin(pi: f64, gamma: f64, pi_lin: f64) -> f64 {
    if pi <= pi_lin {
        psi(pi, gamma)
    } else {
        psi(pi_lin.max(pi_critical(gamma)), gamma) * (1.0 - pi) / (1.0 - pi_lin)
    }
}

/// Gas and linearisation constants of a compressible restriction (E1, E2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompressibleGas {
    /// Gas constant R [J/(kg·K)].
    pub r: f64,
    /// Ratio of specific heats γ [–].
    pub gamma: f64,
    /// Linearisation pressure ratio Π_lin [–].
    pub pi_lin: f64,
}

/// A compressible restriction's gas constants with what (E1) derives from them,
/// computed once: Ψ_li(Π) then costs one `pow` (below Π_lin) or none (above).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orifice {
    /// The gas and Π_lin.
    pub gas: CompressibleGas,
    /// 1/γ [–].
    pub inv_gamma: f64,
    /// 2γ/(γ − 1) [–].
    pub psi_factor: f64,
    /// Π_cr = (2/(γ+1))^(γ/(γ−1)) [–]: the floor Π* = max(Π, Π_cr) of (E1).
    pub pi_cr: f64,
    /// max(Π_lin, Π_cr) [–]: where the linear segment of Ψ_li starts.
    pub pi_star_min: f64,
    /// Slope of the linear segment, Ψ(max(Π_lin, Π_cr))/(1 − Π_lin) [–].
    pub lin_slope: f64,
}

impl Orifice {
    /// The constants of `gas`.
    pub fn new(gas: &CompressibleGas) -> Orifice {
        let pi_cr = pi_critical(gas.gamma);
        let pi_star_min = gas.pi_lin.max(pi_cr);
        Orifice {
            gas: *gas,
            inv_gamma: 1.0 / gas.gamma,
            psi_factor: 2.0 * gas.gamma / (gas.gamma - 1.0),
            pi_cr,
            pi_star_min,
            lin_slope: psi(pi_star_min, gas.gamma) / (1.0 - gas.pi_lin),
        }
    }

    /// Ψ(Π) of (E1) with one power: with q = Π*^(1/γ) = exp(ln Π*/γ),
    /// Π*^(2/γ) − Π*^((γ+1)/γ) = q²·(1 − Π*/q), so Ψ = q·sqrt(2γ/(γ−1)·(1 − Π*/q)).
    pub fn psi<S: Scalar>(&self, pi: S) -> S {
        let p = pi.max(self.pi_cr);
        let q = (p.ln() * self.inv_gamma).exp();
        q * ((S::cst(1.0) - p / q) * self.psi_factor).max(0.0).sqrt()
    }

    /// Ψ_li(Π) of (E1), as [`psi_lin`].
    pub fn psi_lin<S: Scalar>(&self, pi: S) -> S {
        if pi <= self.gas.pi_lin {
            self.psi(pi)
        } else {
            (S::cst(1.0) - pi) * self.lin_slope
        }
    }

    /// Compressible flow (E2), as [`compressible`].
    pub fn flow<S: Scalar>(&self, a_eff: S, (p1, t1): (S, S), (p2, t2): (S, S)) -> Flow<S> {
        let (pu, tu, pd, sign) = if p1 >= p2 {
            (p1, t1, p2, 1.0)
        } else {
            (p2, t2, p1, -1.0)
        };
        let w = a_eff * pu / (tu * self.gas.r).sqrt() * self.psi_lin(pd / pu);
        Flow {
            w: w * sign,
            t_up: tu,
        }
    }
}

/// A flow through a restriction and the temperature it carries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Flow<S = f64> {
    /// Mass flow [kg/s], positive from port 1 to port 2.
    pub w: S,
    /// Temperature of the actual upstream side [K].
    pub t_up: S,
}

/// Compressible flow (E2): W = A_eff·p_us/sqrt(R·T_us)·Ψ_li(p_ds/p_us) [kg/s].
///
/// Port 1 is (p1 [Pa], t1 [K]), port 2 is (p2, t2); `a_eff` [m²], `r` [J/(kg·K)].
/// For p2 > p1 the ports and the sign are swapped and the temperature is taken from
/// port 2 (reverse flow).
pub fn compressible(
    a_eff: f64,
    (p1, t1): (f64, f64),
    (p2, t2): (f64, f64),
    gas: &CompressibleGas,
) -> Flow {
    let CompressibleGas { r, gamma, pi_lin } = *gas;
    let (pu, tu, pd, sign) = if p1 >= p2 {
        (p1, t1, p2, 1.0)
    } else {
        (p2, t2, p1, -1.0)
    };
    let w = a_eff * pu / (r * tu).sqrt() * psi_lin(pd / pu, gamma, pi_lin);
    Flow {
        w: sign * w,
        t_up: tu,
    }
}

/// Incompressible restriction (E3), H used exactly as written (without R):
/// W = sign(Δp)·sqrt(p_u/(H·T_u))·sqrt(|Δp|) for |Δp| > p_lin, and
/// sqrt(p_u/(H·T_u))·Δp/sqrt(p_lin) otherwise [kg/s], Δp = p1 − p2 [Pa],
/// (p_u, T_u) the higher-pressure side.
pub fn incompressible<S: Scalar>(h: f64, p_lin: f64, p1: S, t1: S, p2: S, t2: S) -> Flow<S> {
    let dp = p1 - p2;
    let (pu, tu) = if dp >= 0.0 { (p1, t1) } else { (p2, t2) };
    let g = (pu / (tu * h)).sqrt();
    let w = if dp.abs() > p_lin {
        g * dp.signum() * dp.abs().sqrt()
    } else {
        g * dp / p_lin.sqrt()
    };
    Flow { w, t_up: tu }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn psi_known_values() {
        // Π_cr(1.4) = 0.528282; Ψ at and below Π_cr = sqrt(1.4)·(2/2.4)^(2.4/0.8)^... = 0.6847.
        assert!((pi_critical(1.4) - 0.528_281_8).abs() < 1e-6);
        let choked = (1.4_f64 * (2.0_f64 / 2.4).powf(2.4 / 0.4)).sqrt();
        assert!((psi(0.3, 1.4) - choked).abs() < 1e-12);
        assert!((psi(pi_critical(1.4), 1.4) - choked).abs() < 1e-12);
        assert_eq!(psi(1.0, 1.4), 0.0);
    }

    #[test]
    fn psi_lin_continuous_at_pi_lin_and_pi_cr() {
        for &(g, pl) in &[(1.4, 0.99), (1.3, 0.99), (1.4, 0.9)] {
            let e = 1e-9;
            let below = psi_lin(pl - e, g, pl);
            let above = psi_lin(pl + e, g, pl);
            assert!((below - above).abs() < 1e-6, "{below} {above}");
            let pc = pi_critical(g);
            assert!((psi_lin(pc - e, g, pl) - psi_lin(pc + e, g, pl)).abs() < 1e-6);
            assert_eq!(psi_lin(1.0, g, pl), 0.0);
            // linear segment: halfway between Π_lin and 1 is half the value
            let mid = psi_lin(0.5 * (1.0 + pl), g, pl);
            assert!((mid - 0.5 * psi(pl, g)).abs() < 1e-12);
        }
        // Π_lin below Π_cr: the linear branch starts from the choked value
        assert!((psi_lin(0.6, 1.4, 0.4) - psi(0.5283, 1.4) * 0.4 / 0.6).abs() < 1e-4);
    }

    const AIR: CompressibleGas = CompressibleGas {
        r: 287.2,
        gamma: 1.4,
        pi_lin: 0.99,
    };

    /// The one-`pow` form of [`Orifice`] equals (E1)–(E2) as written, over the
    /// whole range of Π (choked, Π_cr, below and above Π_lin, reverse flow).
    #[test]
    fn orifice_matches_the_formulas() {
        for gas in [
            AIR,
            CompressibleGas {
                r: 290.0,
                gamma: 1.3,
                pi_lin: 0.9,
            },
            CompressibleGas {
                r: 287.0,
                gamma: 1.4,
                pi_lin: 0.4,
            },
        ] {
            let o = Orifice::new(&gas);
            for k in 0..=1000 {
                let pi = 0.001 * k as f64;
                let (a, b) = (o.psi_lin(pi), psi_lin(pi, gas.gamma, gas.pi_lin));
                assert!((a - b).abs() <= 1e-14, "Π = {pi}: {a} vs {b}");
                let f = o.flow(1e-3, (150e3, 300.0), (150e3 * pi, 800.0));
                let g = compressible(1e-3, (150e3, 300.0), (150e3 * pi, 800.0), &gas);
                assert!(
                    (f.w - g.w).abs() <= 1e-12 * g.w.abs().max(1e-12),
                    "Π = {pi}"
                );
                let r = o.flow(1e-3, (150e3 * pi, 800.0), (150e3, 300.0));
                assert!(pi == 1.0 || (r.w == -f.w && r.t_up == 300.0));
            }
        }
    }

    #[test]
    fn reverse_flow_antisymmetric() {
        let f = compressible(1e-3, (150e3, 300.0), (120e3, 800.0), &AIR);
        let r = compressible(1e-3, (120e3, 800.0), (150e3, 300.0), &AIR);
        assert!(f.w > 0.0);
        assert_eq!(f.w, -r.w);
        assert_eq!(f.t_up, 300.0);
        assert_eq!(r.t_up, 300.0);
        let f = incompressible(3.4678e8, 800.0, 150e3, 350.0, 140e3, 310.0);
        let r = incompressible(3.4678e8, 800.0, 140e3, 310.0, 150e3, 350.0);
        assert_eq!(f.w, -r.w);
        assert_eq!(f.t_up, 350.0);
        assert_eq!(r.t_up, 350.0);
        // small |Δp|: linear and antisymmetric as well
        let f = incompressible(3.4678e8, 800.0, 150.1e3, 350.0, 150e3, 310.0);
        let r = incompressible(3.4678e8, 800.0, 150e3, 310.0, 150.1e3, 350.0);
        assert_eq!(f.w, -r.w);
    }

    #[test]
    fn incompressible_hand_value_and_continuity() {
        // docs/model.md §6.2: Δp_af ≈ 8.4 kPa at 0.135 kg/s.
        let f = incompressible(1.59598e8, 1600.0, 101.3e3, 293.0, 101.3e3 - 8.4e3, 293.0);
        assert!((f.w - 0.135).abs() < 0.001, "{}", f.w);
        let g = (101.3e3_f64 / (1.59598e8 * 293.0)).sqrt();
        assert!((f.w - g * 8400.0_f64.sqrt()).abs() < 1e-12);
        let a = incompressible(
            1.59598e8,
            1600.0,
            101.3e3,
            293.0,
            101.3e3 - 1600.0 + 1e-7,
            293.0,
        );
        let b = incompressible(
            1.59598e8,
            1600.0,
            101.3e3,
            293.0,
            101.3e3 - 1600.0 - 1e-7,
            293.0,
        );
        assert!((a.w - b.w).abs() < 1e-9);
    }
}
