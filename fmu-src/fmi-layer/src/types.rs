//! The C types of the FMI 2.0 standard (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`)
//! and those FMI 3.0 adds (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`),
//! written by hand as `#[repr(C)]` so that the cdylib exports nothing but FMI symbols.

use std::os::raw::{c_char, c_int, c_uint, c_void};

/// `fmi2Component`: the opaque instance pointer handed to the importer.
pub type Fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the importer's pointer, passed back to the logger.
pub type Fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: an opaque snapshot pointer.
pub type Fmi2FmuState = *mut c_void;
/// `fmi2ValueReference`.
pub type Fmi2ValueReference = c_uint;
/// `fmi2Real`.
pub type Fmi2Real = f64;
/// `fmi2Integer`.
pub type Fmi2Integer = c_int;
/// `fmi2Boolean` (0 = false, anything else = true).
pub type Fmi2Boolean = c_int;
/// `fmi2String`.
pub type Fmi2String = *const c_char;
/// `fmi2Byte`.
pub type Fmi2Byte = c_char;

/// `fmi2Status`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

impl Status {
    /// The more severe of two statuses.
    pub fn worst(self, other: Status) -> Status {
        self.max(other)
    }
    /// The name used in log messages.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "fmi2OK",
            Status::Warning => "fmi2Warning",
            Status::Discard => "fmi2Discard",
            Status::Error => "fmi2Error",
            Status::Fatal => "fmi2Fatal",
            Status::Pending => "fmi2Pending",
        }
    }
}

/// `fmi2Type`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fmi2Type {
    ModelExchange = 0,
    CoSimulation = 1,
}

/// `fmi2StatusKind` values (kept as a plain integer at the ABI, since an importer may
/// pass any value).
pub mod status_kind {
    pub const DO_STEP_STATUS: i32 = 0;
    pub const PENDING_STATUS: i32 = 1;
    pub const LAST_SUCCESSFUL_TIME: i32 = 2;
    pub const TERMINATED: i32 = 3;
}

/// `fmi2CallbackLogger`: variadic; this crate always calls it with the format "%s".
pub type LoggerFn =
    unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, c_int, Fmi2String, Fmi2String, ...);
/// `fmi2CallbackAllocateMemory`.
pub type AllocateFn = unsafe extern "C" fn(usize, usize) -> *mut c_void;
/// `fmi2CallbackFreeMemory`.
pub type FreeFn = unsafe extern "C" fn(*mut c_void);
/// `fmi2StepFinished`.
pub type StepFinishedFn = unsafe extern "C" fn(Fmi2ComponentEnvironment, c_int);

/// `fmi2CallbackFunctions`.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct CallbackFunctions {
    pub logger: Option<LoggerFn>,
    pub allocate_memory: Option<AllocateFn>,
    pub free_memory: Option<FreeFn>,
    pub step_finished: Option<StepFinishedFn>,
    pub component_environment: Fmi2ComponentEnvironment,
}

/// `fmi3LogMessageCallback`: no varargs, the message is plain text.
pub type Fmi3LogMessageFn =
    unsafe extern "C" fn(Fmi2ComponentEnvironment, c_int, Fmi2String, Fmi2String);
/// `fmi3Boolean` as an argument: C `bool`, read as a byte (any non-zero is true), so
/// that a value other than 0 or 1 from the importer is not undefined behaviour.
pub type Fmi3Boolean = u8;
/// `fmi3Boolean` written by the FMU (always 0 or 1).
pub type Fmi3BooleanOut = bool;
