//! Adiabatic control volume (docs/model.md §5.2, E4): one function serves all six volumes.

use super::scalar::Scalar;

/// Thermodynamic properties of a gas (c_v and γ·R derived once in [`Gas::new`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gas {
    /// Gas constant R [J/(kg·K)].
    pub r: f64,
    /// Specific heat at constant pressure c_p [J/(kg·K)].
    pub cp: f64,
    cv: f64,
    gamma_r: f64,
}

impl Gas {
    /// The gas with gas constant `r` and c_p `cp` [J/(kg·K)].
    pub const fn new(r: f64, cp: f64) -> Gas {
        let cv = cp - r;
        Gas {
            r,
            cp,
            cv,
            gamma_r: cp / cv * r,
        }
    }
    /// c_v = c_p − R [J/(kg·K)].
    pub fn cv(&self) -> f64 {
        self.cv
    }
    /// γ = c_p/c_v [–].
    pub fn gamma(&self) -> f64 {
        self.cp / self.cv
    }
}

/// One port of a control volume: signed mass flow `w` [kg/s], positive INTO the
/// volume, and the temperature `t_in` [K] the stream has when it enters. When the
/// flow leaves (w < 0), it leaves at the volume temperature and `t_in` is ignored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Port<S = f64> {
    /// Mass flow into the volume [kg/s] (negative = out).
    pub w: S,
    /// Temperature of the entering stream [K].
    pub t_in: S,
}

/// Derivatives of a control volume.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolumeRates<S = f64> {
    /// dp/dt [Pa/s].
    pub dp: S,
    /// dT/dt [K/s].
    pub dt: S,
    /// dm/dt [kg/s] (for checks; m = p·V/(R·T)).
    pub dm: S,
}

/// (E4) for a volume `v` [m³] at pressure `p` [Pa] and temperature `t` [K]:
/// - dm/dt = Σ W_k
/// - dT/dt = Σ W_k·(c_p·T_k − c_v·T)/(m·c_v)
/// - dp/dt = γ·R/V·Σ W_k·T_k
///
/// with T_k the entering temperature for inflows and T for outflows (so an outflow
/// contributes −W_out·R·T to m·c_v·dT/dt, as in docs/model.md §5.2).
pub fn control_volume<S: Scalar>(
    gas: &Gas,
    v: f64,
    p: S,
    t: S,
    ports: &[Port<S>],
) -> VolumeRates<S> {
    let cv = gas.cv;
    let mut dm = S::cst(0.0);
    let mut wt = S::cst(0.0);
    let mut energy = S::cst(0.0);
    for port in ports {
        let tk = if port.w > 0.0 { port.t_in } else { t };
        dm += port.w;
        wt += port.w * tk;
        energy += port.w * (tk * gas.cp - t * cv);
    }
    // m·c_v = p·V·c_v/(R·T)
    VolumeRates {
        dp: wt * (gas.gamma_r / v),
        dt: energy * (t * gas.r) / (p * v * cv),
        dm,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    const AIR: Gas = Gas::new(287.2, 1005.2);

    #[test]
    fn zero_when_in_equals_out_at_equal_temperature() {
        let r = control_volume(
            &AIR,
            2e-3,
            150e3,
            320.0,
            &[
                Port {
                    w: 0.1,
                    t_in: 320.0,
                },
                Port {
                    w: -0.1,
                    t_in: 999.0,
                },
            ],
        );
        assert!(r.dp.abs() < 1e-9 && r.dt.abs() < 1e-9 && r.dm.abs() < 1e-15);
    }

    #[test]
    fn mass_consistent_with_p_and_t() {
        // m = pV/(RT): dm/dt = V/(R·T)·dp/dt − p·V/(R·T²)·dT/dt
        let (v, p, t) = (4.7e-3, 140e3, 330.0);
        let ports = [
            Port {
                w: 0.12,
                t_in: 360.0,
            },
            Port {
                w: -0.07,
                t_in: 0.0,
            },
            Port {
                w: 0.01,
                t_in: 290.0,
            },
        ];
        let r = control_volume(&AIR, v, p, t, &ports);
        let dm = v / (AIR.r * t) * r.dp - p * v / (AIR.r * t * t) * r.dt;
        assert!((dm - r.dm).abs() < 1e-12, "{dm} {}", r.dm);
        assert!((r.dm - 0.06).abs() < 1e-15);
        // energy: d(m·c_v·T)/dt = Σ W_k c_p T_k
        let du = AIR.cv() * v / AIR.r * r.dp; // m·c_v·T = c_v·p·V/R
        let h = 0.12 * AIR.cp * 360.0 - 0.07 * AIR.cp * t + 0.01 * AIR.cp * 290.0;
        assert!((du - h).abs() < 1e-9 * h.abs());
    }

    #[test]
    fn hot_inflow_heats() {
        let r = control_volume(
            &AIR,
            1e-3,
            1e5,
            300.0,
            &[
                Port {
                    w: 0.1,
                    t_in: 400.0,
                },
                Port { w: -0.1, t_in: 0.0 },
            ],
        );
        assert!(r.dt > 0.0 && r.dp > 0.0 && r.dm == 0.0);
    }
}
