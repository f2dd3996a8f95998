//! A do-nothing FMI 2.0 Co-Simulation binary: the floor of an importer's cost per
//! call, for `fmpy_ratio.py`. Every function returns fmi2OK; fmi2GetReal writes
//! zeros; fmi2Instantiate returns a dummy non-null component. Built by the script
//! with `rustc --crate-type cdylib -O`; not part of the shipped FMU.

use std::ffi::{c_char, c_void};

/// Non-null component handle.
static COMPONENT: u8 = 0;

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2Instantiate() -> *const c_void {
    std::ptr::addr_of!(COMPONENT).cast()
}

#[no_mangle]
pub extern "C" fn fmi2FreeInstance() {}

/// fmi2GetReal(c, vr, nvr, value): zeros.
///
/// # Safety
/// `value` must point to `nvr` writable doubles (the FMI contract).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    _c: *const c_void,
    _vr: *const u32,
    nvr: usize,
    value: *mut f64,
) -> i32 {
    for i in 0..nvr {
        // SAFETY: the caller's contract.
        unsafe { *value.add(i) = 0.0 };
    }
    0
}

macro_rules! ok {
    ($($name:ident),*) => {$(
        #[no_mangle]
        pub extern "C" fn $name() -> i32 { 0 }
    )*};
}

ok!(
    fmi2CancelStep, fmi2DeSerializeFMUstate, fmi2DoStep, fmi2EnterInitializationMode,
    fmi2ExitInitializationMode, fmi2FreeFMUstate, fmi2GetBoolean, fmi2GetBooleanStatus,
    fmi2GetDirectionalDerivative, fmi2GetFMUstate, fmi2GetInteger, fmi2GetIntegerStatus,
    fmi2GetRealOutputDerivatives, fmi2GetRealStatus, fmi2GetStatus, fmi2GetString,
    fmi2GetStringStatus, fmi2Reset, fmi2SerializeFMUstate, fmi2SerializedFMUstateSize,
    fmi2SetBoolean, fmi2SetDebugLogging, fmi2SetFMUstate, fmi2SetInteger, fmi2SetReal,
    fmi2SetRealInputDerivatives, fmi2SetString, fmi2SetupExperiment, fmi2Terminate
);
