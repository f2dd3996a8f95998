//! A representative stiff synthetic air-path model with 15 states (same layout as
//! the plant, docs/model.md §4), used when the real plant is unavailable and to compare the
//! candidate integrators on a system of the same size and stiffness.
//!
//! Six adiabatic-ish volumes (pressure, temperature), turbo speed, two actuator lags.
//! Flows are monotone orifice-like functions of the pressure difference; the throttle
//! (2 L + 2 L volumes, large conductance) gives an eigenvalue near −1e4 1/s.
//! Not a physical model: magnitudes only.

use nalgebra::SVector;
use wastegate_engine::solver::OdeSystem;

/// Gas constant [J/(kg·K)].
const R: f64 = 287.0;
/// Specific heat at constant pressure [J/(kg·K)].
const CP: f64 = 1100.0;
/// Ambient pressure [Pa] and temperature [K].
const P_AMB: f64 = 101.3e3;
const T_AMB: f64 = 293.0;
/// Volumes [m³]: air filter, compressor, intercooler, intake, exhaust manifold,
/// exhaust system.
const V: [f64; 6] = [5e-3, 3e-3, 2e-3, 2e-3, 1e-3, 1e-2];
/// Conductances [kg/(s·Pa)]: air filter, compressor, intercooler, throttle
/// (at 100 %), turbine, wastegate (at 100 %), exhaust system.
const K_AF: f64 = 3.3e-5;
const K_C: f64 = 1.0e-5;
const K_IC: f64 = 2.0e-5;
const K_TH: f64 = 1.0e-4;
const K_T: f64 = 1.4e-6;
const K_WG: f64 = 2.0e-6;
const K_ES: f64 = 1.1e-5;
/// Compressor pressure rise coefficient Δp = A_C·ω² [Pa/(rad/s)²].
const A_C: f64 = 2.67e-4;
/// Engine pumping coefficient W_e = K_E·p_im/T_im·(N/2500 rpm) [kg·K/(s·Pa)].
const K_E: f64 = 2.2e-4;
/// Turbo inertia [kg·m²], efficiencies, friction [W/(rad/s)³].
const J_TC: f64 = 3e-5;
const ETA_C: f64 = 0.7;
const ETA_T: f64 = 0.7;
const K_FR: f64 = 1e-9;
/// Actuator lag time constants [s].
const TAU_Z1: f64 = 0.05;
const TAU_Z2: f64 = 0.02;
/// Pressure scale of the orifice nonlinearity [Pa].
const P_LIN: f64 = 2e4;

/// Monotone orifice-like flow K·Δp/sqrt(1 + |Δp|/P_LIN) [kg/s].
fn flow(k: f64, pu: f64, pd: f64) -> f64 {
    let dp = pu - pd;
    k * dp / (1.0 + dp.abs() / P_LIN).sqrt()
}

/// Inputs of the synthetic model (same meaning as the plant's).
#[derive(Clone, Copy, Debug)]
pub struct SynthInputs {
    /// Wastegate duty [%].
    pub u_wg: f64,
    /// Throttle [%].
    pub throttle: f64,
    /// Engine speed [rpm].
    pub speed: f64,
}

/// The synthetic model with inputs held.
#[derive(Clone, Copy, Debug)]
pub struct Synthetic {
    pub u: SynthInputs,
}

impl Synthetic {
    /// Boost pressure p_ac = p_c [Pa].
    pub fn p_ac(x: &SVector<f64, 15>) -> f64 {
        x[2]
    }
    /// A cold start state.
    pub fn cold() -> SVector<f64, 15> {
        let mut x = SVector::<f64, 15>::zeros();
        for i in 0..6 {
            x[2 * i] = P_AMB;
            x[2 * i + 1] = if i >= 4 { 900.0 } else { T_AMB };
        }
        x[12] = 12_000.0;
        x
    }
}

impl OdeSystem<15> for Synthetic {
    fn rhs(&self, _t: f64, x: &SVector<f64, 15>, d: &mut SVector<f64, 15>) {
        let p = |i: usize| x[2 * i];
        let tt = |i: usize| x[2 * i + 1];
        let omega = x[12].max(1.0);
        let x_wg = x[14].clamp(0.0, 100.0);
        let dp_c = A_C * omega * omega;

        let w_af = flow(K_AF, P_AMB, p(0));
        let w_c = flow(K_C, p(0) + dp_c, p(1));
        let w_ic = flow(K_IC, p(1), p(2));
        let w_th = flow(K_TH * self.u.throttle / 100.0, p(2), p(3));
        let w_e = K_E * p(3) / tt(3) * self.u.speed / 2500.0;
        let w_t = flow(K_T, p(4), p(5));
        let w_wg = flow(K_WG * x_wg / 100.0, p(4), p(5));
        let w_es = flow(K_ES, p(5), P_AMB);

        // Inflow temperatures [K].
        let t_c_in = tt(0) * (1.0 + dp_c / p(0).max(1e3) * 0.286 / ETA_C);
        let t_ic_in = T_AMB + 20.0 + 0.1 * (tt(1) - T_AMB);
        let t_em_in = 800.0 + 2000.0 * w_e.max(0.0);
        let ratio = (p(5) / p(4)).clamp(1e-3, 1.0);
        let t_es_in = tt(4) * (1.0 - ETA_T * (1.0 - ratio.powf(0.25)));

        let w_in = [w_af, w_c, w_ic, w_th, w_e, w_t + w_wg];
        let w_out = [w_c, w_ic, w_th, w_e, w_t + w_wg, w_es];
        let t_in = [T_AMB, t_c_in, t_ic_in, tt(2), t_em_in, t_es_in];
        for i in 0..6 {
            let rt_v = R * tt(i) / V[i];
            d[2 * i] = rt_v * (w_in[i] - w_out[i]);
            // Mixing: relaxation of T towards the inflow temperature.
            d[2 * i + 1] = rt_v / p(i) * w_in[i].abs() * (t_in[i] - tt(i));
        }
        let p_t = ETA_T * w_t * CP * tt(4) * (1.0 - ratio.powf(0.25));
        let p_c = w_c * R * tt(0) / p(0) * dp_c / ETA_C;
        d[12] = (p_t - p_c - K_FR * omega.powi(3)) / (J_TC * omega);
        let x_bar = (self.u.u_wg * (1.0 + 0.3 * (p(1) - P_AMB) / P_AMB)).clamp(0.0, 100.0);
        d[13] = (x_bar - x[13]) / TAU_Z1;
        d[14] = (x[13] - x[14]) / TAU_Z2;
    }

    fn nominal(&self) -> SVector<f64, 15> {
        let mut n = SVector::<f64, 15>::zeros();
        for i in 0..6 {
            n[2 * i] = 1e5;
            n[2 * i + 1] = 300.0;
        }
        n[12] = 1e4;
        n[13] = 100.0;
        n[14] = 100.0;
        n
    }

    fn time_derivative(
        &self,
        _t: f64,
        _x: &SVector<f64, 15>,
        _f0: &SVector<f64, 15>,
        dfdt: &mut SVector<f64, 15>,
    ) -> usize {
        dfdt.fill(0.0);
        0
    }
}
