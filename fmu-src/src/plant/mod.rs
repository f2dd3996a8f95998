//! The plant: Thomasson et al. (IFAC 2009) wastegate actuator inside the LiU mean
//! value engine model (MVEM) of a 2.0 L turbocharged SI engine. Pure Rust, SI units.
//!
//! CONTRACT with `model` (the FMI binding); keep these signatures:
//! - `Parameters`: flat serde struct (snake_case keys, SI units), `Default` = the
//!   `baseline` set, `Parameters::from_json(&str) -> Result<Parameters, String>`
//!   (the error names the offending key), `validate(&self) -> Result<(), String>`.
//! - `Inputs`, `Outputs`, `Envelope` as below.
//! - `Plant::new`, `set_rtol`, `initialize_steady`, `advance`, `outputs`, `envelope`,
//!   `state`/`set_state`, `h_next`/`set_h_next`, `stats`.
//!
//! STUB: replaced by the real plant.

use crate::solver::SolverStats;
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// Number of states (the paper's "15 states").
pub const N_STATES: usize = 15;
/// The state vector (order: see the table in `model-spec.md` §2).
pub type State = SVector<f64, N_STATES>;

/// Plant parameters (stub).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Parameters {
    /// Ambient pressure p_amb [Pa].
    pub p_amb: f64,
    /// Ambient temperature T_amb [K].
    pub t_amb: f64,
    /// Turbo inertia J_tc [kg·m²].
    pub j_tc: f64,
    /// Small-opening correction (P2, P3) on.
    pub small_opening_correction: bool,
    /// Position dynamics (P6) on.
    pub position_dynamics: bool,
}

impl Default for Parameters {
    fn default() -> Self {
        Parameters {
            p_amb: 101.3e3,
            t_amb: 293.0,
            j_tc: 3.0e-5,
            small_opening_correction: true,
            position_dynamics: true,
        }
    }
}

impl Parameters {
    /// Parse a complete parameter set from JSON; the error names the offending key.
    pub fn from_json(text: &str) -> Result<Parameters, String> {
        serde_json::from_str(text).map_err(|e| e.to_string())
    }
    /// Check physical consistency (positive volumes etc.); the error names the key.
    pub fn validate(&self) -> Result<(), String> {
        Ok(())
    }
}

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
pub struct Outputs {
    /// Boost pressure p_ac = p_c [Pa].
    pub p_ac: f64,
    /// Wastegate position x_wg [%].
    pub x_wg: f64,
    /// Actuator pressure p_wg [Pa].
    pub p_wg: f64,
    /// Pressure before the compressor p_bc = p_af [Pa].
    pub p_bc: f64,
    /// Intercooler outlet (before throttle) pressure p_ic [Pa].
    pub p_ic: f64,
    /// Intake manifold pressure p_im [Pa].
    pub p_im: f64,
    /// Intake manifold temperature T_im [K].
    pub t_im: f64,
    /// Exhaust manifold pressure p_em [Pa].
    pub p_em: f64,
    /// Exhaust manifold temperature T_em [K].
    pub t_em: f64,
    /// Turbo speed ω_tc [rad/s].
    pub omega_tc: f64,
    /// Air filter mass flow W_af [kg/s].
    pub w_af: f64,
    /// Compressor mass flow W_c [kg/s].
    pub w_c: f64,
    /// Wastegate mass flow W_wg [kg/s].
    pub w_wg: f64,
    /// Engine torque Tq_e [N·m].
    pub tq_e: f64,
}

/// Where the current operating point lies outside the validated envelope
/// (each flag true = outside).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Envelope {
    /// Engine speed outside 1500–6000 rpm.
    pub speed: bool,
    /// Intake manifold pressure outside 25–200 kPa.
    pub p_im: bool,
    /// Turbo speed at ω_max.
    pub omega_tc: bool,
}

/// Plant failure (integration failed, or an invalid state was imposed).
#[derive(Clone, Debug, PartialEq)]
pub struct PlantError(pub String);

impl std::fmt::Display for PlantError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// The plant: parameters, state, and the integrator's warm-start data.
#[derive(Clone, Debug)]
pub struct Plant {
    params: Parameters,
    x: State,
    h_next: f64,
}

impl Plant {
    /// A plant at the cold initial state of spec §5.
    pub fn new(params: Parameters) -> Plant {
        Plant {
            params,
            x: State::from_element(1.0e5),
            h_next: 0.0,
        }
    }
    /// The parameters in use.
    pub fn params(&self) -> &Parameters {
        &self.params
    }
    /// Solver relative tolerance.
    pub fn set_rtol(&mut self, _rtol: f64) {}
    /// Put the plant at the steady state for inputs `u`.
    pub fn initialize_steady(&mut self, _u: &Inputs) -> Result<(), PlantError> {
        Ok(())
    }
    /// Integrate over `h` [s] with `u` held.
    pub fn advance(&mut self, _u: &Inputs, _h: f64) -> Result<(), PlantError> {
        Ok(())
    }
    /// Outputs at the current state for inputs `u`.
    pub fn outputs(&self, _u: &Inputs) -> Outputs {
        Outputs {
            p_ac: self.x[2],
            ..Default::default()
        }
    }
    /// Envelope flags at the current state for inputs `u`.
    pub fn envelope(&self, _u: &Inputs) -> Envelope {
        Envelope::default()
    }
    /// The state vector.
    pub fn state(&self) -> &State {
        &self.x
    }
    /// Impose a state (e.g. restored from an FMUstate); rejects non-finite or
    /// unphysical values.
    pub fn set_state(&mut self, x: State) -> Result<(), PlantError> {
        self.x = x;
        Ok(())
    }
    /// Integrator warm-start step [s].
    pub fn h_next(&self) -> f64 {
        self.h_next
    }
    /// Set the integrator warm-start step [s].
    pub fn set_h_next(&mut self, h: f64) {
        self.h_next = h;
    }
    /// Integrator work counters.
    pub fn stats(&self) -> SolverStats {
        SolverStats::default()
    }
}
