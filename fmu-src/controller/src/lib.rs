//! BoostController: an FMI 2.0 and FMI 3.0 Co-Simulation FMU of the discrete boost pressure
//! controller that pairs with WastegateEngine (feedforward map + speed-scheduled
//! IMC PID of Thomasson et al., IFAC 2009, Sec. 3.2, with a reference filter and
//! integrator management).
//!
//! - [`imc`]: the tuning rule (eq. 8), the gains of a schedule point.
//! - [`tables`]: the JSON tables file (schema `boost-controller/4`), read and checked.
//! - [`controller`]: the per-sample algorithm, pure Rust, in kPa.
//! - [`model`]: binds the controller to the generic [`fmi_layer`] layer (variable table,
//!   sampling over communication steps); the FMU binary (`src/fmu.rs`) exports the 34 FMI 2.0
//!   and the 75 FMI 3.0 functions for it.
//!
//! The modules import one way, in this order (a module names only those above it in
//! the list; the groups of `mod` declarations below are the layers, lowest first, and
//! `tests/tests/module_layers.rs` of the workspace fails on a reference upwards).

pub mod imc;

pub mod tables;

pub mod controller;

pub mod model;

fmi_layer::export_fmi2!(model::BoostController);
fmi_layer::export_fmi3!(model::BoostController);
