//! Why a model refused a call: the typed error of every fallible [`crate::Model`]
//! method. The layer turns it into fmi2Error/fmi3Error with its text as the log line.

use std::fmt;

/// What went wrong inside a model.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelError {
    /// The FMU's resources could not be read or hold invalid data.
    Resources(String),
    /// The binding is not a variable of the kind the call needs (e.g. a Set of an
    /// output, a Boolean call on a Real).
    NotA {
        /// The binding, as the model's `Debug` writes it.
        binding: String,
        /// What the call needed ("a settable Real", "a Boolean", …).
        expected: &'static str,
    },
    /// A value the model refuses (outside its range, inconsistent with others).
    InvalidValue(String),
    /// The call needs an initialized model.
    NotInitialized,
    /// The initial state could not be computed.
    Initialization(String),
    /// Serialized state bytes that are truncated, corrupt or of another build.
    CorruptState(String),
    /// A function the model does not provide: the capability flag that says so is false.
    Unsupported(&'static str),
    /// A computation failed (an integrator, a solver).
    Computation(String),
}

impl ModelError {
    /// [`ModelError::NotA`] for `binding`.
    pub fn not_a(binding: impl fmt::Debug, expected: &'static str) -> ModelError {
        ModelError::NotA {
            binding: format!("{binding:?}"),
            expected,
        }
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::Resources(m) => f.write_str(m),
            ModelError::NotA { binding, expected } => write!(f, "{binding} is not {expected}"),
            ModelError::InvalidValue(m) => f.write_str(m),
            ModelError::NotInitialized => f.write_str("the model is not initialized"),
            ModelError::Initialization(m) => f.write_str(m),
            ModelError::CorruptState(m) => f.write_str(m),
            ModelError::Unsupported(flag) => write!(f, "{flag} is false"),
            ModelError::Computation(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for ModelError {}
