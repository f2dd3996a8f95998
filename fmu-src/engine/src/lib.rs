//! WastegateEngine: an FMI 2.0 and FMI 3.0 FMU (Co-Simulation and Model Exchange) of a turbocharged SI engine's
//! boost system (Thomasson et al., IFAC 2009, inside a LiU mean value engine model).
//!
//! - [`plant`]: the physics, pure Rust, one file per component.
//! - [`solver`]: generic stiff ODE integrators (no physics, no FMI).
//! - [`model`]: binds the plant to the generic [`fmi_layer`] (variable table, start
//!   values, the continuous states for Model Exchange); the FMU binary (`src/fmu.rs`) exports
//!   the 34 Co-Simulation and the 10 Model Exchange functions of FMI 2.0 and the 75 of
//!   FMI 3.0 for it (one binary serves both versions).
//!
//! The modules import one way: [`solver`] knows no plant, [`plant`] no FMI, [`model`]
//! both (the groups of `mod` declarations below, lowest first; inside each, its own
//! `mod` groups are its layers; the workspace's `tests/tests/module_layers.rs` fails on
//! a reference upwards).

pub mod solver;

pub mod plant;

pub mod model;

fmi_layer::export_fmi2!(model::WastegateEngine, model_exchange);
fmi_layer::export_fmi3!(model::WastegateEngine, model_exchange);
