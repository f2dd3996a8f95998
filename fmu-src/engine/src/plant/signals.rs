//! The plant's signals: the inputs held over a communication step, the algebraic
//! outputs, and the state vector (its order: the table in `docs/model.md` §4.2 and
//! [`super::engine`]).

use nalgebra::SVector;

/// Number of states (the paper's "15 states").
pub const N_STATES: usize = 15;
/// The state vector (order: see the table in `docs/model.md` §4.2 and [`super::engine`]).
pub type State = SVector<f64, N_STATES>;

/// Inputs, held constant over a communication step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inputs {
    /// Wastegate duty cycle u_wg [%], 0–100.
    pub u_wg: f64,
    /// Throttle position α [%] of full opening, 0–100.
    pub throttle: f64,
    /// Engine speed N [rpm].
    pub speed: f64,
}

/// Algebraic outputs at the current state, SI units.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outputs<S = f64> {
    /// Boost pressure p_ac = p_c [Pa].
    pub p_ac: S,
    /// Wastegate position x_wg [%].
    pub x_wg: S,
    /// Actuator pressure p_wg [Pa].
    pub p_wg: S,
    /// Pressure before the compressor p_bc = p_af [Pa].
    pub p_bc: S,
    /// Intercooler outlet (before throttle) pressure p_ic [Pa].
    pub p_ic: S,
    /// Intake manifold pressure p_im [Pa].
    pub p_im: S,
    /// Intake manifold temperature T_im [K].
    pub t_im: S,
    /// Exhaust manifold pressure p_em [Pa].
    pub p_em: S,
    /// Exhaust manifold temperature T_em [K].
    pub t_em: S,
    /// Turbo speed ω_tc [rad/s] (clamped to [0, ω_max]).
    pub omega_tc: S,
    /// Air filter mass flow W_af [kg/s].
    pub w_af: S,
    /// Compressor mass flow W_c [kg/s].
    pub w_c: S,
    /// Wastegate mass flow W_wg [kg/s].
    pub w_wg: S,
    /// Engine torque Tq_e [N·m].
    pub tq_e: S,
    /// Air filter outlet temperature T_af [K].
    pub t_af: S,
    /// Compressor outlet volume temperature T_c [K].
    pub t_c: S,
    /// Intercooler outlet volume temperature T_ic [K].
    pub t_ic: S,
    /// Exhaust system pressure p_es [Pa].
    pub p_es: S,
    /// Exhaust system temperature T_es [K].
    pub t_es: S,
    /// Intercooler mass flow W_ic [kg/s].
    pub w_ic: S,
    /// Throttle mass flow W_th [kg/s].
    pub w_th: S,
    /// Cylinder air mass flow W_ac [kg/s].
    pub w_ac: S,
    /// Engine exhaust mass flow W_e [kg/s].
    pub w_e: S,
    /// Turbine mass flow W_t [kg/s].
    pub w_t: S,
    /// Exhaust system mass flow W_es [kg/s].
    pub w_es: S,
    /// Static actuator position after the small-opening correction x_s [%].
    pub x_s: S,
    /// Compressor efficiency η_c [–].
    pub eta_c: S,
    /// Turbine efficiency η_t [–].
    pub eta_t: S,
    /// Volumetric efficiency η_vol [–].
    pub eta_vol: S,
    /// Compressor outlet temperature T_c,out [K].
    pub t_c_out: S,
    /// Exhaust manifold inlet temperature T_em,in [K].
    pub t_em_in: S,
    /// Turbine outlet temperature T_t,out [K].
    pub t_t_out: S,
    /// Compressor torque Tq_c [N·m].
    pub tq_c: S,
    /// Turbine torque Tq_t [N·m].
    pub tq_t: S,
}

impl<S: Copy> Outputs<S> {
    /// Every output through `f` (e.g. the derivative parts of dual outputs).
    pub fn map<T>(&self, f: impl Fn(S) -> T) -> Outputs<T> {
        Outputs {
            p_ac: f(self.p_ac),
            x_wg: f(self.x_wg),
            p_wg: f(self.p_wg),
            p_bc: f(self.p_bc),
            p_ic: f(self.p_ic),
            p_im: f(self.p_im),
            t_im: f(self.t_im),
            p_em: f(self.p_em),
            t_em: f(self.t_em),
            omega_tc: f(self.omega_tc),
            w_af: f(self.w_af),
            w_c: f(self.w_c),
            w_wg: f(self.w_wg),
            tq_e: f(self.tq_e),
            t_af: f(self.t_af),
            t_c: f(self.t_c),
            t_ic: f(self.t_ic),
            p_es: f(self.p_es),
            t_es: f(self.t_es),
            w_ic: f(self.w_ic),
            w_th: f(self.w_th),
            w_ac: f(self.w_ac),
            w_e: f(self.w_e),
            w_t: f(self.w_t),
            w_es: f(self.w_es),
            x_s: f(self.x_s),
            eta_c: f(self.eta_c),
            eta_t: f(self.eta_t),
            eta_vol: f(self.eta_vol),
            t_c_out: f(self.t_c_out),
            t_em_in: f(self.t_em_in),
            t_t_out: f(self.t_t_out),
            tq_c: f(self.tq_c),
            tq_t: f(self.tq_t),
        }
    }
}
