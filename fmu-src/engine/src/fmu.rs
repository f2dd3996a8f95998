//! The FMU's binary: this cdylib re-exports the library's FMI functions (see the
//! `[[example]]` in Cargo.toml for why it is a target of its own).

pub use wastegate_engine::*;
