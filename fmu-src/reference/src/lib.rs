//! BoostReference: an FMI 2.0 Co-Simulation FMU that generates the set-points of a
//! boost control experiment over time: the boost reference `p_ref` [Pa] and the
//! engine speed `speed` [rpm]. It is the source of the closed loop
//! engine + controller in a system simulator (see `fmu-src/systems/`).
//!
//! - [`schedule`]: a signal of time: a step, a ramp, or a piecewise-constant table.
//! - [`model`]: the variable table binding two schedules to the generic [`fmi2`]
//!   layer; the FMU binary (`src/fmu.rs`) exports the 34 FMI functions for it.

pub mod model;
pub mod schedule;

fmi_layer::export_fmi2!(model::BoostReference);
