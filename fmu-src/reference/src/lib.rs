//! BoostReference: an FMI 2.0 and FMI 3.0 Co-Simulation FMU that generates the set-points of a
//! boost control experiment over time: the boost reference `p_ref` [Pa] and the
//! engine speed `speed` [rpm]. It is the source of the closed loop
//! engine + controller in a system simulator (see `fmu-src/systems/`).
//!
//! - [`schedule`]: a signal of time: a step, a ramp, or a piecewise-constant table.
//! - [`model`]: the variable table binding two schedules to the generic [`fmi_layer`]
//!   layer; the FMU binary (`src/fmu.rs`) exports the 34 FMI 2.0 and the 75 FMI 3.0 functions for it.
//!
//! The modules import one way: [`model`] uses [`schedule`], never the reverse (the
//! workspace's `tests/tests/module_layers.rs` checks the layers of the `mod` groups).

pub mod schedule;

pub mod model;

fmi_layer::export_fmi2!(model::BoostReference);
fmi_layer::export_fmi3!(model::BoostReference);
