//! WastegateEngine: an FMI 2.0 Co-Simulation FMU of a turbocharged SI engine's
//! boost system (Thomasson et al., IFAC 2009, inside a LiU mean value engine model).
//!
//! - [`plant`]: the physics, pure Rust, one file per component.
//! - [`solver`]: generic stiff ODE integrators (no physics, no FMI).
//! - [`fmi2`]: a generic FMI 2.0 Co-Simulation layer (no physics).
//! - [`model`]: binds the plant to the FMI layer (variable table, start values).

pub mod fmi2;
pub mod model;
pub mod plant;
pub mod solver;
