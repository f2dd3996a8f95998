//! The FMI 2.0 state machines of Co-Simulation (FMI 2.0.4 §4.2.4) and Model
//! Exchange (§3.2.3), as the Reference-FMUs enforce them: each call is allowed in a
//! set of states. The two machines share Instantiated, InitializationMode,
//! Terminated, Error and Fatal; StepComplete/StepFailed occur only in a
//! Co-Simulation instance and EventMode/ContinuousTimeMode only in a Model Exchange
//! instance, so one mask per call serves both.
//!
//! One deliberate narrowing of the standard: in `Error` only Reset, FreeInstance,
//! SetDebugLogging and the FMUstate restore/free/deserialize calls are accepted
//! (the standard also allows Get*), so that nothing is read from a failed instance.

/// The states an instance can be in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelState {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// Ready for fmi2DoStep.
    StepComplete,
    /// The last fmi2DoStep returned fmi2Discard.
    StepFailed,
    /// After fmi2Terminate.
    Terminated,
    /// A call returned fmi2Error.
    Error,
    /// A call returned fmi2Fatal.
    Fatal,
    /// Model Exchange: after ExitInitializationMode or EnterEventMode.
    EventMode,
    /// Model Exchange: between EnterContinuousTimeMode and EnterEventMode.
    ContinuousTimeMode,
}

impl ModelState {
    /// The state's bit in a mask.
    pub const fn bit(self) -> u16 {
        1 << (self as u8)
    }
    /// The state's name in log messages.
    pub fn name(self) -> &'static str {
        match self {
            ModelState::Instantiated => "Instantiated",
            ModelState::InitializationMode => "InitializationMode",
            ModelState::StepComplete => "StepComplete",
            ModelState::StepFailed => "StepFailed",
            ModelState::Terminated => "Terminated",
            ModelState::Error => "Error",
            ModelState::Fatal => "Fatal",
            ModelState::EventMode => "EventMode",
            ModelState::ContinuousTimeMode => "ContinuousTimeMode",
        }
    }
    /// Stable code used in serialized FMUstates.
    pub fn code(self) -> u8 {
        self as u8
    }
    /// Every state, in code order.
    pub const ALL: [ModelState; 9] = [
        ModelState::Instantiated,
        ModelState::InitializationMode,
        ModelState::StepComplete,
        ModelState::StepFailed,
        ModelState::Terminated,
        ModelState::Error,
        ModelState::Fatal,
        ModelState::EventMode,
        ModelState::ContinuousTimeMode,
    ];
    /// Whether an instance of the given interface can be in this state.
    pub fn belongs_to(self, model_exchange: bool) -> bool {
        match self {
            ModelState::StepComplete | ModelState::StepFailed => !model_exchange,
            ModelState::EventMode | ModelState::ContinuousTimeMode => model_exchange,
            _ => true,
        }
    }
    /// Inverse of [`ModelState::code`].
    pub fn from_code(code: u8) -> Option<ModelState> {
        Self::ALL.into_iter().find(|s| s.code() == code)
    }
}

use crate::variables::BaseType;
use ModelState as S;

const INSTANTIATED: u16 = S::Instantiated.bit();
const INIT: u16 = S::InitializationMode.bit();
const STEP_COMPLETE: u16 = S::StepComplete.bit();
const STEP_FAILED: u16 = S::StepFailed.bit();
const TERMINATED: u16 = S::Terminated.bit();
const ERROR: u16 = S::Error.bit();
const FATAL: u16 = S::Fatal.bit();
const EVENT: u16 = S::EventMode.bit();
const CONTINUOUS: u16 = S::ContinuousTimeMode.bit();
const ALIVE: u16 =
    INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | TERMINATED | EVENT | CONTINUOUS;
/// After initialization, before termination (either interface).
const RUNNING: u16 = STEP_COMPLETE | STEP_FAILED | EVENT | CONTINUOUS;

/// Every FMI function the layer implements (CS and ME): its state check and its
/// names ([`Call::name`]), which the layer's messages start with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    /// Instantiate: no instance exists yet, so it has no state check.
    Instantiate,
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    /// Get of the variables of one base type.
    GetVariable(BaseType),
    /// Set of the variables of one base type.
    SetVariable(BaseType),
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeSerializeFmuState,
    GetDirectionalDerivative,
    /// FMI 3.0 only.
    GetAdjointDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    SetTime,
    SetContinuousStates,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
}

impl Call {
    /// The function's names (FMI 2.0, FMI 3.0); a function of one standard only has
    /// that standard's name in both. Instantiate names the family; the FMI 2
    /// `fmi2Get*Status` functions are named by their export rows.
    pub const fn names(self) -> (&'static str, &'static str) {
        match self {
            Call::Instantiate => ("fmi2Instantiate", "fmi3Instantiate"),
            Call::SetDebugLogging => ("fmi2SetDebugLogging", "fmi3SetDebugLogging"),
            Call::FreeInstance => ("fmi2FreeInstance", "fmi3FreeInstance"),
            Call::SetupExperiment => ("fmi2SetupExperiment", "fmi3EnterInitializationMode"),
            Call::EnterInitializationMode => {
                ("fmi2EnterInitializationMode", "fmi3EnterInitializationMode")
            }
            Call::ExitInitializationMode => {
                ("fmi2ExitInitializationMode", "fmi3ExitInitializationMode")
            }
            Call::Terminate => ("fmi2Terminate", "fmi3Terminate"),
            Call::Reset => ("fmi2Reset", "fmi3Reset"),
            Call::GetVariable(BaseType::Real) => ("fmi2GetReal", "fmi3GetFloat64"),
            Call::GetVariable(BaseType::Integer) => ("fmi2GetInteger", "fmi3GetInt32"),
            Call::GetVariable(BaseType::Boolean) => ("fmi2GetBoolean", "fmi3GetBoolean"),
            Call::GetVariable(BaseType::String) => ("fmi2GetString", "fmi3GetString"),
            Call::SetVariable(BaseType::Real) => ("fmi2SetReal", "fmi3SetFloat64"),
            Call::SetVariable(BaseType::Integer) => ("fmi2SetInteger", "fmi3SetInt32"),
            Call::SetVariable(BaseType::Boolean) => ("fmi2SetBoolean", "fmi3SetBoolean"),
            Call::SetVariable(BaseType::String) => ("fmi2SetString", "fmi3SetString"),
            Call::GetFmuState => ("fmi2GetFMUstate", "fmi3GetFMUState"),
            Call::SetFmuState => ("fmi2SetFMUstate", "fmi3SetFMUState"),
            Call::FreeFmuState => ("fmi2FreeFMUstate", "fmi3FreeFMUState"),
            Call::SerializedFmuStateSize => {
                ("fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize")
            }
            Call::SerializeFmuState => ("fmi2SerializeFMUstate", "fmi3SerializeFMUState"),
            Call::DeSerializeFmuState => ("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"),
            Call::GetDirectionalDerivative => (
                "fmi2GetDirectionalDerivative",
                "fmi3GetDirectionalDerivative",
            ),
            Call::GetAdjointDerivative => ("fmi3GetAdjointDerivative", "fmi3GetAdjointDerivative"),
            Call::SetRealInputDerivatives => {
                ("fmi2SetRealInputDerivatives", "fmi2SetRealInputDerivatives")
            }
            Call::GetRealOutputDerivatives => (
                "fmi2GetRealOutputDerivatives",
                "fmi2GetRealOutputDerivatives",
            ),
            Call::DoStep => ("fmi2DoStep", "fmi3DoStep"),
            Call::CancelStep => ("fmi2CancelStep", "fmi2CancelStep"),
            Call::GetStatus => ("fmi2GetStatus", "fmi2GetStatus"),
            Call::SetTime => ("fmi2SetTime", "fmi3SetTime"),
            Call::SetContinuousStates => ("fmi2SetContinuousStates", "fmi3SetContinuousStates"),
            Call::EnterEventMode => ("fmi2EnterEventMode", "fmi3EnterEventMode"),
            Call::NewDiscreteStates => ("fmi2NewDiscreteStates", "fmi3UpdateDiscreteStates"),
            Call::EnterContinuousTimeMode => {
                ("fmi2EnterContinuousTimeMode", "fmi3EnterContinuousTimeMode")
            }
            Call::CompletedIntegratorStep => {
                ("fmi2CompletedIntegratorStep", "fmi3CompletedIntegratorStep")
            }
            Call::GetDerivatives => ("fmi2GetDerivatives", "fmi3GetContinuousStateDerivatives"),
            Call::GetEventIndicators => ("fmi2GetEventIndicators", "fmi3GetEventIndicators"),
            Call::GetContinuousStates => ("fmi2GetContinuousStates", "fmi3GetContinuousStates"),
            Call::GetNominalsOfContinuousStates => (
                "fmi2GetNominalsOfContinuousStates",
                "fmi3GetNominalsOfContinuousStates",
            ),
        }
    }

    /// The function's name in FMI 3.0 (`fmi3`) or FMI 2.0.
    pub const fn name(self, fmi3: bool) -> &'static str {
        let (fmi2_name, fmi3_name) = self.names();
        if fmi3 {
            fmi3_name
        } else {
            fmi2_name
        }
    }

    /// The states in which the call is allowed.
    pub const fn allowed(self) -> u16 {
        match self {
            Call::Instantiate => 0,
            Call::SetDebugLogging => ALIVE | ERROR,
            Call::FreeInstance => ALIVE | ERROR | FATAL,
            Call::SetupExperiment | Call::EnterInitializationMode => INSTANTIATED,
            Call::ExitInitializationMode => INIT,
            Call::Terminate => RUNNING,
            Call::Reset => ALIVE | ERROR,
            Call::GetVariable(_) => INIT | RUNNING | TERMINATED,
            Call::SetVariable(_) => INSTANTIATED | INIT | STEP_COMPLETE | EVENT | CONTINUOUS,
            Call::GetFmuState | Call::SerializedFmuStateSize | Call::SerializeFmuState => ALIVE,
            Call::SetFmuState | Call::FreeFmuState | Call::DeSerializeFmuState => ALIVE | ERROR,
            Call::GetDirectionalDerivative | Call::GetAdjointDerivative => {
                INIT | RUNNING | TERMINATED
            }
            Call::SetRealInputDerivatives => INSTANTIATED | INIT | STEP_COMPLETE,
            Call::GetRealOutputDerivatives => STEP_COMPLETE | STEP_FAILED | TERMINATED,
            Call::DoStep => STEP_COMPLETE,
            // No asynchronous stepping: a step is never in progress.
            Call::CancelStep => 0,
            Call::GetStatus => STEP_COMPLETE | STEP_FAILED | TERMINATED,
            Call::SetTime => EVENT | CONTINUOUS,
            Call::SetContinuousStates => CONTINUOUS,
            Call::EnterEventMode => EVENT | CONTINUOUS,
            Call::NewDiscreteStates | Call::EnterContinuousTimeMode => EVENT,
            Call::CompletedIntegratorStep => CONTINUOUS,
            Call::GetDerivatives | Call::GetEventIndicators | Call::GetContinuousStates => {
                EVENT | CONTINUOUS | TERMINATED
            }
            Call::GetNominalsOfContinuousStates => INSTANTIATED | EVENT | CONTINUOUS | TERMINATED,
        }
    }

    /// The states in which an FMI 3.0 instance may also make the call: Get in
    /// Instantiated (the start values; FMI 3.0 §2.3.2).
    pub const fn allowed_fmi3(self) -> u16 {
        match self {
            Call::GetVariable(_) => INSTANTIATED,
            _ => 0,
        }
    }

    /// Whether an FMI 3.0 instance may also make the call in `state`.
    pub fn is_allowed_in_fmi3(self, state: ModelState) -> bool {
        self.allowed_fmi3() & state.bit() != 0
    }

    /// Whether the call is allowed in `state`.
    pub fn is_allowed_in(self, state: ModelState) -> bool {
        self.allowed() & state.bit() != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: [ModelState; 9] = ModelState::ALL;

    #[test]
    fn fatal_allows_only_free_instance() {
        for call in [
            Call::SetDebugLogging,
            Call::SetupExperiment,
            Call::Reset,
            Call::GetVariable(BaseType::Real),
            Call::SetVariable(BaseType::Real),
            Call::SetFmuState,
            Call::DoStep,
            Call::Terminate,
        ] {
            assert!(!call.is_allowed_in(S::Fatal), "{call:?} allowed in Fatal");
        }
        assert!(Call::FreeInstance.is_allowed_in(S::Fatal));
    }

    #[test]
    fn error_allows_reset_free_and_restore_only() {
        let allowed: Vec<Call> = [
            Call::SetDebugLogging,
            Call::FreeInstance,
            Call::SetupExperiment,
            Call::EnterInitializationMode,
            Call::ExitInitializationMode,
            Call::Terminate,
            Call::Reset,
            Call::GetVariable(BaseType::Real),
            Call::SetVariable(BaseType::Real),
            Call::GetFmuState,
            Call::SetFmuState,
            Call::FreeFmuState,
            Call::SerializedFmuStateSize,
            Call::SerializeFmuState,
            Call::DeSerializeFmuState,
            Call::DoStep,
            Call::GetStatus,
        ]
        .into_iter()
        .filter(|c| c.is_allowed_in(S::Error))
        .collect();
        assert_eq!(
            allowed,
            vec![
                Call::SetDebugLogging,
                Call::FreeInstance,
                Call::Reset,
                Call::SetFmuState,
                Call::FreeFmuState,
                Call::DeSerializeFmuState
            ]
        );
    }

    #[test]
    fn do_step_only_in_step_complete() {
        let ok: Vec<_> = ALL
            .into_iter()
            .filter(|s| Call::DoStep.is_allowed_in(*s))
            .collect();
        assert_eq!(ok, vec![S::StepComplete]);
    }

    #[test]
    fn initialization_sequence() {
        assert!(Call::SetupExperiment.is_allowed_in(S::Instantiated));
        assert!(!Call::SetupExperiment.is_allowed_in(S::InitializationMode));
        assert!(Call::EnterInitializationMode.is_allowed_in(S::Instantiated));
        assert!(!Call::EnterInitializationMode.is_allowed_in(S::StepComplete));
        assert!(Call::ExitInitializationMode.is_allowed_in(S::InitializationMode));
        assert!(!Call::ExitInitializationMode.is_allowed_in(S::Instantiated));
        assert!(!Call::GetVariable(BaseType::Real).is_allowed_in(S::Instantiated));
        assert!(Call::SetVariable(BaseType::Real).is_allowed_in(S::Instantiated));
        assert!(!Call::SetVariable(BaseType::Real).is_allowed_in(S::Terminated));
        assert!(Call::Terminate.is_allowed_in(S::StepFailed));
        assert!(!Call::Terminate.is_allowed_in(S::Instantiated));
    }

    #[test]
    fn model_exchange_sequence() {
        let ok = |c: Call| -> Vec<ModelState> {
            ALL.into_iter().filter(|s| c.is_allowed_in(*s)).collect()
        };
        assert_eq!(ok(Call::SetContinuousStates), vec![S::ContinuousTimeMode]);
        assert_eq!(
            ok(Call::CompletedIntegratorStep),
            vec![S::ContinuousTimeMode]
        );
        assert_eq!(ok(Call::NewDiscreteStates), vec![S::EventMode]);
        assert_eq!(ok(Call::EnterContinuousTimeMode), vec![S::EventMode]);
        assert_eq!(
            ok(Call::EnterEventMode),
            vec![S::EventMode, S::ContinuousTimeMode]
        );
        assert_eq!(ok(Call::SetTime), vec![S::EventMode, S::ContinuousTimeMode]);
        assert_eq!(
            ok(Call::GetDerivatives),
            vec![S::Terminated, S::EventMode, S::ContinuousTimeMode]
        );
        assert!(Call::GetNominalsOfContinuousStates.is_allowed_in(S::Instantiated));
        assert!(!Call::GetDerivatives.is_allowed_in(S::InitializationMode));
        assert!(Call::Terminate.is_allowed_in(S::EventMode));
        assert!(Call::Terminate.is_allowed_in(S::ContinuousTimeMode));
        assert!(Call::SetVariable(BaseType::Real).is_allowed_in(S::ContinuousTimeMode));
        // no Co-Simulation call in a Model Exchange state, and vice versa
        for s in [S::EventMode, S::ContinuousTimeMode] {
            assert!(!Call::DoStep.is_allowed_in(s) && !Call::GetStatus.is_allowed_in(s));
        }
        for s in [S::StepComplete, S::StepFailed] {
            assert!(ok(Call::GetDerivatives).iter().all(|x| *x != s));
            assert!(!Call::EnterEventMode.is_allowed_in(s));
        }
        assert!(S::EventMode.belongs_to(true) && !S::EventMode.belongs_to(false));
        assert!(S::StepComplete.belongs_to(false) && !S::StepComplete.belongs_to(true));
        assert!(S::Terminated.belongs_to(true) && S::Terminated.belongs_to(false));
    }

    #[test]
    fn state_codes_round_trip() {
        for s in ALL {
            assert_eq!(ModelState::from_code(s.code()), Some(s));
        }
        assert_eq!(ModelState::from_code(200), None);
    }
}
