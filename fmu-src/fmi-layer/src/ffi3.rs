//! The FMI 3.0 C ABI over the same instance core, state machine and FMUstate format
//! as FMI 2.0 ([`super`]): the functions of `fmi3Functions.h` whose arguments differ
//! from FMI 2's, generic over the [`Model`], and the refusals of what the layer does
//! not provide (clocks, scheduled execution, event mode in Co-Simulation,
//! intermediate update, configuration mode). [`export_fmi3!`](crate::export_fmi3)
//! exports them, with the FMI 2 functions whose signature FMI 3 kept.

use super::*;
use crate::state_machine::Call;
use crate::types::{Fmi3Boolean, Fmi3BooleanOut, Fmi3LogMessageFn};
use std::os::raw::c_void;

/// `fmi3GetVersion`.
pub fn fmi3_get_version() -> *const c_char {
    c"3.0".as_ptr()
}

/// The common part of the three instantiate functions: the logger, the instance
/// name, the resource path (an absolute path, used if it is a folder; fmpy passes
/// `<dir>/resources/` also when there is none), then [`create`] as for FMI 2.
/// `refusal`: why this kind of instance is not provided (NULL after logging it).
///
/// # Safety
/// String arguments NULL or NUL-terminated; `log_message` NULL or a valid callback.
#[allow(clippy::too_many_arguments)]
unsafe fn instantiate3<M: Model>(
    function: &str,
    instance_name: Fmi2String,
    token: Fmi2String,
    resource_path: Fmi2String,
    logging_on: Fmi3Boolean,
    env: *mut c_void,
    log_message: Option<Fmi3LogMessageFn>,
    prepare: Option<fn(&mut M)>,
    refusal: Option<String>,
) -> Fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let Some(callback) = log_message else {
            return std::ptr::null_mut();
        };
        let sink = Sink::C3 { callback, env };
        // SAFETY: string contract of this function.
        let Some(mut logger) =
            (unsafe { instance_logger(sink, instance_name, logging_on != 0, true) })
        else {
            return std::ptr::null_mut();
        };
        let fail = |logger: &mut Logger, msg: String| {
            logger.log(Status::Error, &format!("{function}: {msg}"));
            std::ptr::null_mut()
        };
        if let Some(why) = refusal {
            return fail(&mut logger, why);
        }
        let location = if resource_path.is_null() {
            None
        } else {
            // SAFETY: string contract of this function.
            match unsafe { string(resource_path, "resourcePath") } {
                Ok(s) => Some(s),
                Err(e) => return fail(&mut logger, e),
            }
        };
        let dir = location.as_deref().map(std::path::PathBuf::from);
        // SAFETY: string contract of this function.
        unsafe {
            create::<M>(
                logger,
                token,
                "instantiationToken",
                location,
                dir,
                "resourcePath",
                prepare,
            )
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi3InstantiateCoSimulation`: NULL (after logging) for a NULL logMessage, an
/// empty instance name, a wrong instantiation token, `eventModeUsed` (this FMU has no
/// event mode in Co-Simulation) or required intermediate variables (it provides no
/// intermediate update). `earlyReturnAllowed` is accepted: DoStep never returns early.
/// The intermediate update callback is never called.
///
/// # Safety
/// String arguments NULL or NUL-terminated; `log_message` NULL or valid.
#[allow(clippy::too_many_arguments)]
pub unsafe fn fmi3_instantiate_co_simulation<M: Model>(
    instance_name: Fmi2String,
    token: Fmi2String,
    resource_path: Fmi2String,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    event_mode_used: Fmi3Boolean,
    _early_return_allowed: Fmi3Boolean,
    _required_intermediate: *const Fmi2ValueReference,
    n_required_intermediate: usize,
    env: *mut c_void,
    log_message: Option<Fmi3LogMessageFn>,
    _intermediate_update: *const c_void,
) -> Fmi2Component {
    let refusal = if event_mode_used != 0 {
        Some("eventModeUsed is true, but this FMU has no event mode in Co-Simulation (hasEventMode=\"false\")".to_string())
    } else if n_required_intermediate > 0 {
        Some(format!(
            "{n_required_intermediate} required intermediate variables, but this FMU provides no intermediate update (providesIntermediateUpdate=\"false\")"
        ))
    } else {
        None
    };
    // SAFETY: forwarded contract.
    unsafe {
        instantiate3::<M>(
            "fmi3InstantiateCoSimulation",
            instance_name,
            token,
            resource_path,
            logging_on,
            env,
            log_message,
            None,
            refusal,
        )
    }
}

/// `fmi3InstantiateModelExchange`; `prepare` = the model's Model Exchange
/// preparation, `None` for a Co-Simulation-only FMU (then NULL after logging).
///
/// # Safety
/// As for [`fmi3_instantiate_co_simulation`].
#[allow(clippy::too_many_arguments)]
pub unsafe fn fmi3_instantiate_model_exchange<M: Model>(
    instance_name: Fmi2String,
    token: Fmi2String,
    resource_path: Fmi2String,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    env: *mut c_void,
    log_message: Option<Fmi3LogMessageFn>,
    prepare: Option<fn(&mut M)>,
) -> Fmi2Component {
    let refusal = prepare
        .is_none()
        .then(|| "this FMU provides Co-Simulation only".to_string());
    // SAFETY: forwarded contract.
    unsafe {
        instantiate3::<M>(
            "fmi3InstantiateModelExchange",
            instance_name,
            token,
            resource_path,
            logging_on,
            env,
            log_message,
            prepare,
            refusal,
        )
    }
}

/// `fmi3InstantiateScheduledExecution`: not provided; NULL after logging.
///
/// # Safety
/// As for [`fmi3_instantiate_co_simulation`].
pub unsafe fn fmi3_instantiate_scheduled_execution<M: Model>(
    instance_name: Fmi2String,
    token: Fmi2String,
    resource_path: Fmi2String,
    logging_on: Fmi3Boolean,
    env: *mut c_void,
    log_message: Option<Fmi3LogMessageFn>,
) -> Fmi2Component {
    // SAFETY: forwarded contract.
    unsafe {
        instantiate3::<M>(
            "fmi3InstantiateScheduledExecution",
            instance_name,
            token,
            resource_path,
            logging_on,
            env,
            log_message,
            None,
            Some("this FMU provides no Scheduled Execution".into()),
        )
    }
}

/// `fmi3SetDebugLogging`.
///
/// # Safety
/// As for [`fmi2_set_debug_logging`].
pub unsafe fn fmi3_set_debug_logging<M: Model>(
    c: Fmi2Component,
    on: Fmi3Boolean,
    n: usize,
    categories: *const Fmi2String,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe { fmi2_set_debug_logging::<M>(c, Fmi2Boolean::from(on != 0), n, categories) }
}

/// `fmi3EnterInitializationMode`: FMI 2's SetupExperiment (tolerance, start and stop
/// time) and EnterInitializationMode in one call.
///
/// # Safety
/// `c` NULL or a live instance.
pub unsafe fn fmi3_enter_initialization_mode<M: Model>(
    c: Fmi2Component,
    tolerance_defined: Fmi3Boolean,
    tolerance: f64,
    start: f64,
    stop_defined: Fmi3Boolean,
    stop: f64,
) -> Status {
    // SAFETY: contract of this function.
    unsafe {
        with::<M>(c, Call::EnterInitializationMode, |inst| {
            let s = inst.setup_experiment(
                (tolerance_defined != 0).then_some(tolerance),
                start,
                (stop_defined != 0).then_some(stop),
            );
            if s > Status::Warning {
                return s;
            }
            s.worst(inst.enter_initialization_mode())
        })
    }
}

/// `fmi3Get{Boolean}` into C `bool`s.
///
/// # Safety
/// As for [`get_values`].
pub unsafe fn fmi3_get_boolean<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi3BooleanOut,
    n_values: usize,
) -> Status {
    // SAFETY: forwarded contract.
    unsafe { get_converted::<M, bool, Fmi3BooleanOut>(c, vr, nvr, value, n_values, |b| *b) }
}

/// An FMI 3 Boolean (C `bool`, read as a byte: non-zero = true).
pub fn bool_of_fmi3(b: &Fmi3Boolean) -> Result<bool, String> {
    Ok(*b != 0)
}

/// Get/Set of a value type that no model of this layer has (Float32, Int8 … UInt64,
/// Binary): fmi3OK for no value references, else fmi3Error naming the type.
///
/// # Safety
/// `c` NULL or a live instance.
pub unsafe fn fmi3_no_such_type<M: Model>(
    c: Fmi2Component,
    function: &'static str,
    nvr: usize,
    n_values: usize,
) -> Status {
    // The state rules of a Get or Set (of any base type).
    let call = if function.starts_with("fmi3Get") {
        Call::GetVariable(BaseType::Real)
    } else {
        Call::SetVariable(BaseType::Real)
    };
    // SAFETY: contract of this function.
    unsafe {
        with::<M>(c, function, |inst| {
            inst.no_variables_of_type(call, function, nvr, n_values)
        })
    }
}

/// A function this FMU does not provide: fmi3Error with `why` in the log (in a state
/// where the function could be called at all; else the illegal-call error).
///
/// # Safety
/// `c` NULL or a live instance.
pub unsafe fn fmi3_refuse<M: Model>(c: Fmi2Component, function: &'static str, why: &str) -> Status {
    // SAFETY: contract of this function.
    unsafe {
        with::<M>(c, function, |inst| {
            inst.unsupported(Call::SetDebugLogging, function, why)
        })
    }
}

/// `fmi3DoStep`: FMI 2's DoStep with the out-arguments. Never an event, never an
/// early return; `terminateSimulation` is never requested. On fmi3Discard the
/// instance stays in step mode at `lastSuccessfulTime` (the start of the step for
/// this layer's models, which keep their state there) and the importer may retry
/// with a shorter step.
///
/// # Safety
/// The out-pointers NULL or writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn fmi3_do_step<M: Model>(
    c: Fmi2Component,
    t: f64,
    h: f64,
    _no_prior: Fmi3Boolean,
    event_handling_needed: *mut Fmi3BooleanOut,
    terminate_simulation: *mut Fmi3BooleanOut,
    early_return: *mut Fmi3BooleanOut,
    last_successful_time: *mut f64,
) -> Status {
    const CALL: Call = Call::DoStep;
    // SAFETY: contracts of this function.
    unsafe {
        with::<M>(c, CALL, |inst| {
            if event_handling_needed.is_null()
                || terminate_simulation.is_null()
                || early_return.is_null()
                || last_successful_time.is_null()
            {
                return inst.fail_in(CALL, "an out-argument pointer is NULL");
            }
            let s = inst.do_step(t, h);
            *event_handling_needed = false;
            *terminate_simulation = false;
            *early_return = false;
            *last_successful_time = inst.last_successful_time();
            s
        })
    }
}

/// An [`Instance`] method that computes derivatives: directional
/// (`fmi3GetDirectionalDerivative`) or adjoint (`fmi3GetAdjointDerivative`).
pub type Derivatives<M> = fn(&mut Instance<M>, &[u32], &[u32], &[f64], &mut [f64]) -> Status;

/// `fmi3GetDirectionalDerivative` (`compute` = [`Instance::get_directional_derivative`])
/// and `fmi3GetAdjointDerivative` ([`Instance::get_adjoint_derivative`]): the arrays
/// with their lengths, which `compute` checks (directional: `nSeed` = `nKnowns`,
/// `nSensitivity` = `nUnknowns`; adjoint: the other way round).
///
/// # Safety
/// Arrays NULL or of their stated lengths.
#[allow(clippy::too_many_arguments)]
pub unsafe fn fmi3_derivatives<M: Model>(
    c: Fmi2Component,
    function: &'static str,
    compute: Derivatives<M>,
    unknowns: *const Fmi2ValueReference,
    n_unknowns: usize,
    knowns: *const Fmi2ValueReference,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> Status {
    // SAFETY: contracts of this function.
    unsafe {
        with::<M>(c, function, |inst| {
            match (
                slice(unknowns, n_unknowns),
                slice(knowns, n_knowns),
                slice(seed, n_seed),
                slice_mut(sensitivity, n_sensitivity),
            ) {
                (Some(u), Some(k), Some(s), Some(o)) => compute(inst, u, k, s, o),
                _ => inst.fail(function, "an array argument is NULL"),
            }
        })
    }
}

/// `fmi3UpdateDiscreteStates`: FMI 2's NewDiscreteStates with one out-argument each.
///
/// # Safety
/// The out-pointers NULL or writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn fmi3_update_discrete_states<M: ModelExchange>(
    c: Fmi2Component,
    discrete_states_need_update: *mut Fmi3BooleanOut,
    terminate_simulation: *mut Fmi3BooleanOut,
    nominals_changed: *mut Fmi3BooleanOut,
    values_changed: *mut Fmi3BooleanOut,
    next_event_time_defined: *mut Fmi3BooleanOut,
    next_event_time: *mut f64,
) -> Status {
    const CALL: Call = Call::NewDiscreteStates;
    // SAFETY: contracts of this function.
    unsafe {
        with::<M>(c, CALL, |inst| {
            let outs = [
                discrete_states_need_update,
                terminate_simulation,
                nominals_changed,
                values_changed,
                next_event_time_defined,
            ];
            if outs.iter().any(|p| p.is_null()) || next_event_time.is_null() {
                return inst.fail_in(CALL, "an out-argument pointer is NULL");
            }
            match inst.new_discrete_states() {
                Ok(e) => {
                    *discrete_states_need_update = e.new_discrete_states_needed;
                    *terminate_simulation = e.terminate_simulation;
                    *nominals_changed = e.nominals_of_continuous_states_changed;
                    *values_changed = e.values_of_continuous_states_changed;
                    *next_event_time_defined = e.next_event_time.is_some();
                    *next_event_time = e.next_event_time.unwrap_or(0.0);
                    inst.status()
                }
                Err(s) => s,
            }
        })
    }
}

/// `fmi3GetNumberOfContinuousStates` / `fmi3GetNumberOfEventIndicators`.
///
/// # Safety
/// `n` NULL or writable.
pub unsafe fn fmi3_get_number_of<M: ModelExchange>(
    c: Fmi2Component,
    function: &'static str,
    n: *mut usize,
    count: fn(&Instance<M>) -> usize,
) -> Status {
    // SAFETY: contracts of this function.
    unsafe {
        with::<M>(c, function, |inst| {
            if n.is_null() {
                return inst.fail(function, "the out-argument is NULL");
            }
            *n = count(inst);
            Status::Ok
        })
    }
}

/// Emits each C function of a table once: `name(arguments) -> return type = body;`,
/// the body in terms of the arguments and the model type `M` in scope.
#[doc(hidden)]
#[macro_export]
macro_rules! export_table {
    ($($name:ident($($arg:ident: $ty:ty),* $(,)?) -> $ret:ty = $body:expr;)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name($($arg: $ty),*) -> $ret {
            // SAFETY: the FMI standard's contract on the importer (valid pointers of
            // the stated lengths, instances from an Instantiate of this library) is
            // the contract of the `ffi` function the body calls, which checks what can
            // be checked (NULL, lengths, cookie, FMUstate ownership).
            #[allow(unused_unsafe)]
            unsafe { $body }
        }
    )*};
}

/// Generate the exported FMI 3.0 functions (every function of `fmi3Functions.h`) for
/// a model type: `export_fmi3!(MyModel);` for Co-Simulation (the Model Exchange
/// functions refuse), `export_fmi3!(MyModel, model_exchange);` for a model that also
/// implements [`ModelExchange`](crate::ModelExchange). Use once per cdylib, beside
/// [`export_fmi2!`](crate::export_fmi2): one binary serves both versions.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        $crate::export_fmi3!(@common $model);
        #[doc(hidden)]
        pub mod fmi3_me_exports {
            use super::*;
            use std::os::raw::c_void;
            use $crate::ffi::fmi3 as f3;
            use $crate::types::*;
            type M = $model;
            const CS_ONLY: &str = "this FMU provides Co-Simulation only";
            $crate::export_table! {
                fmi3InstantiateModelExchange(name: Fmi2String, token: Fmi2String, res: Fmi2String, visible: Fmi3Boolean, log: Fmi3Boolean, env: *mut c_void, cb: Option<Fmi3LogMessageFn>) -> Fmi2Component =
                    f3::fmi3_instantiate_model_exchange::<M>(name, token, res, visible, log, env, cb, None);
                fmi3EnterEventMode(c: Fmi2Component) -> Status = f3::fmi3_refuse::<M>(c, "fmi3EnterEventMode", "hasEventMode is false");
                fmi3UpdateDiscreteStates(c: Fmi2Component, a: *mut bool, b: *mut bool, d: *mut bool, e: *mut bool, g: *mut bool, t: *mut f64) -> Status =
                    f3::fmi3_refuse::<M>(c, "fmi3UpdateDiscreteStates", "hasEventMode is false");
                fmi3EnterContinuousTimeMode(c: Fmi2Component) -> Status = f3::fmi3_refuse::<M>(c, "fmi3EnterContinuousTimeMode", CS_ONLY);
                fmi3CompletedIntegratorStep(c: Fmi2Component, p: Fmi3Boolean, e: *mut bool, t: *mut bool) -> Status =
                    f3::fmi3_refuse::<M>(c, "fmi3CompletedIntegratorStep", CS_ONLY);
                fmi3SetTime(c: Fmi2Component, t: f64) -> Status = f3::fmi3_refuse::<M>(c, "fmi3SetTime", CS_ONLY);
                fmi3SetContinuousStates(c: Fmi2Component, x: *const f64, n: usize) -> Status = f3::fmi3_refuse::<M>(c, "fmi3SetContinuousStates", CS_ONLY);
                fmi3GetContinuousStateDerivatives(c: Fmi2Component, x: *mut f64, n: usize) -> Status = f3::fmi3_refuse::<M>(c, "fmi3GetContinuousStateDerivatives", CS_ONLY);
                fmi3GetEventIndicators(c: Fmi2Component, x: *mut f64, n: usize) -> Status = f3::fmi3_refuse::<M>(c, "fmi3GetEventIndicators", CS_ONLY);
                fmi3GetContinuousStates(c: Fmi2Component, x: *mut f64, n: usize) -> Status = f3::fmi3_refuse::<M>(c, "fmi3GetContinuousStates", CS_ONLY);
                fmi3GetNominalsOfContinuousStates(c: Fmi2Component, x: *mut f64, n: usize) -> Status = f3::fmi3_refuse::<M>(c, "fmi3GetNominalsOfContinuousStates", CS_ONLY);
                fmi3GetNumberOfEventIndicators(c: Fmi2Component, n: *mut usize) -> Status = f3::fmi3_refuse::<M>(c, "fmi3GetNumberOfEventIndicators", CS_ONLY);
                fmi3GetNumberOfContinuousStates(c: Fmi2Component, n: *mut usize) -> Status = f3::fmi3_refuse::<M>(c, "fmi3GetNumberOfContinuousStates", CS_ONLY);
            }
        }
    };
    ($model:ty, model_exchange) => {
        $crate::export_fmi3!(@common $model);
        #[doc(hidden)]
        pub mod fmi3_me_exports {
            use super::*;
            use std::os::raw::c_void;
            use $crate::ffi as f;
            use $crate::ffi::fmi3 as f3;
            use $crate::types::*;
            use $crate::ModelExchange;
            type M = $model;
            $crate::export_table! {
                fmi3InstantiateModelExchange(name: Fmi2String, token: Fmi2String, res: Fmi2String, visible: Fmi3Boolean, log: Fmi3Boolean, env: *mut c_void, cb: Option<Fmi3LogMessageFn>) -> Fmi2Component =
                    f3::fmi3_instantiate_model_exchange::<M>(name, token, res, visible, log, env, cb,
                        <M as $crate::Model>::model_exchange().map(|_| <M as ModelExchange>::use_model_exchange as fn(&mut M)));
                fmi3EnterEventMode(c: Fmi2Component) -> Status = f::fmi2_enter_event_mode::<M>(c);
                fmi3UpdateDiscreteStates(c: Fmi2Component, a: *mut bool, b: *mut bool, d: *mut bool, e: *mut bool, g: *mut bool, t: *mut f64) -> Status =
                    f3::fmi3_update_discrete_states::<M>(c, a, b, d, e, g, t);
                fmi3EnterContinuousTimeMode(c: Fmi2Component) -> Status = f::fmi2_enter_continuous_time_mode::<M>(c);
                fmi3CompletedIntegratorStep(c: Fmi2Component, p: Fmi3Boolean, e: *mut bool, t: *mut bool) -> Status =
                    f::completed_integrator_step::<M, bool>(c, e, t);
                fmi3SetTime(c: Fmi2Component, t: f64) -> Status = f::fmi2_set_time::<M>(c, t);
                fmi3SetContinuousStates(c: Fmi2Component, x: *const f64, n: usize) -> Status = f::fmi2_set_continuous_states::<M>(c, x, n);
                fmi3GetContinuousStateDerivatives(c: Fmi2Component, x: *mut f64, n: usize) -> Status = f::fmi2_get_derivatives::<M>(c, x, n);
                fmi3GetEventIndicators(c: Fmi2Component, x: *mut f64, n: usize) -> Status = f::fmi2_get_event_indicators::<M>(c, x, n);
                fmi3GetContinuousStates(c: Fmi2Component, x: *mut f64, n: usize) -> Status = f::fmi2_get_continuous_states::<M>(c, x, n);
                fmi3GetNominalsOfContinuousStates(c: Fmi2Component, x: *mut f64, n: usize) -> Status = f::fmi2_get_nominals_of_continuous_states::<M>(c, x, n);
                fmi3GetNumberOfEventIndicators(c: Fmi2Component, n: *mut usize) -> Status =
                    f3::fmi3_get_number_of::<M>(c, "fmi3GetNumberOfEventIndicators", n, |i| i.n_event_indicators());
                fmi3GetNumberOfContinuousStates(c: Fmi2Component, n: *mut usize) -> Status =
                    f3::fmi3_get_number_of::<M>(c, "fmi3GetNumberOfContinuousStates", n, |i| i.n_states());
            }
        }
    };
    (@common $model:ty) => {
        #[doc(hidden)]
        pub mod fmi3_exports {
            use super::*;
            use std::os::raw::{c_char, c_int, c_void};
            use $crate::ffi as f;
            use $crate::ffi::fmi3 as f3;
            use $crate::types::*;
            type M = $model;
            const NO_CLOCKS: &str = "this FMU has no clocks";
            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> *const c_char {
                f3::fmi3_get_version()
            }
            $crate::export_table! {
                fmi3SetDebugLogging(c: Fmi2Component, on: Fmi3Boolean, n: usize, cats: *const Fmi2String) -> Status =
                    f3::fmi3_set_debug_logging::<M>(c, on, n, cats);
                fmi3InstantiateCoSimulation(name: Fmi2String, token: Fmi2String, res: Fmi2String, visible: Fmi3Boolean, log: Fmi3Boolean,
                    event_mode: Fmi3Boolean, early: Fmi3Boolean, required: *const Fmi2ValueReference, n_required: usize,
                    env: *mut c_void, cb: Option<Fmi3LogMessageFn>, update: *const c_void) -> Fmi2Component =
                    f3::fmi3_instantiate_co_simulation::<M>(name, token, res, visible, log, event_mode, early, required, n_required, env, cb, update);
                fmi3InstantiateScheduledExecution(name: Fmi2String, token: Fmi2String, res: Fmi2String, visible: Fmi3Boolean, log: Fmi3Boolean,
                    env: *mut c_void, cb: Option<Fmi3LogMessageFn>, clock_update: *const c_void, lock: *const c_void, unlock: *const c_void) -> Fmi2Component =
                    f3::fmi3_instantiate_scheduled_execution::<M>(name, token, res, log, env, cb);
                fmi3FreeInstance(c: Fmi2Component) -> () = f::fmi2_free_instance::<M>(c);
                fmi3EnterInitializationMode(c: Fmi2Component, tol_def: Fmi3Boolean, tol: f64, t0: f64, stop_def: Fmi3Boolean, stop: f64) -> Status =
                    f3::fmi3_enter_initialization_mode::<M>(c, tol_def, tol, t0, stop_def, stop);
                fmi3ExitInitializationMode(c: Fmi2Component) -> Status = f::fmi2_exit_initialization_mode::<M>(c);
                fmi3Terminate(c: Fmi2Component) -> Status = f::fmi2_terminate::<M>(c);
                fmi3Reset(c: Fmi2Component) -> Status = f::fmi2_reset::<M>(c);
                fmi3GetFloat64(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut f64, nv: usize) -> Status = f::get_values::<M, f64>(c, vr, n, v, nv);
                fmi3GetInt32(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut i32, nv: usize) -> Status = f::get_values::<M, i32>(c, vr, n, v, nv);
                fmi3GetBoolean(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut bool, nv: usize) -> Status = f3::fmi3_get_boolean::<M>(c, vr, n, v, nv);
                fmi3GetString(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut Fmi2String, nv: usize) -> Status = f::get_strings::<M>(c, vr, n, v, nv);
                fmi3SetFloat64(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const f64, nv: usize) -> Status = f::set_values::<M, f64>(c, vr, n, v, nv);
                fmi3SetInt32(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const i32, nv: usize) -> Status = f::set_values::<M, i32>(c, vr, n, v, nv);
                fmi3SetBoolean(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const Fmi3Boolean, nv: usize) -> Status =
                    f::set_converted::<M, bool, Fmi3Boolean>(c, vr, n, v, nv, f3::bool_of_fmi3);
                fmi3SetString(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const Fmi2String, nv: usize) -> Status =
                    f::set_converted::<M, String, Fmi2String>(c, vr, n, v, nv, f::string_of_c);
                fmi3GetFloat32(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut f32, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3GetFloat32", n, nv);
                fmi3GetInt8(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut i8, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3GetInt8", n, nv);
                fmi3GetUInt8(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut u8, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3GetUInt8", n, nv);
                fmi3GetInt16(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut i16, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3GetInt16", n, nv);
                fmi3GetUInt16(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut u16, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3GetUInt16", n, nv);
                fmi3GetUInt32(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut u32, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3GetUInt32", n, nv);
                fmi3GetInt64(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut i64, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3GetInt64", n, nv);
                fmi3GetUInt64(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut u64, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3GetUInt64", n, nv);
                fmi3GetBinary(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, sizes: *mut usize, v: *mut *const u8, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3GetBinary", n, nv);
                fmi3SetFloat32(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const f32, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3SetFloat32", n, nv);
                fmi3SetInt8(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const i8, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3SetInt8", n, nv);
                fmi3SetUInt8(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const u8, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3SetUInt8", n, nv);
                fmi3SetInt16(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const i16, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3SetInt16", n, nv);
                fmi3SetUInt16(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const u16, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3SetUInt16", n, nv);
                fmi3SetUInt32(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const u32, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3SetUInt32", n, nv);
                fmi3SetInt64(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const i64, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3SetInt64", n, nv);
                fmi3SetUInt64(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const u64, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3SetUInt64", n, nv);
                fmi3SetBinary(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, sizes: *const usize, v: *const *const u8, nv: usize) -> Status = f3::fmi3_no_such_type::<M>(c, "fmi3SetBinary", n, nv);
                fmi3GetClock(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut bool) -> Status = f3::fmi3_refuse::<M>(c, "fmi3GetClock", NO_CLOCKS);
                fmi3SetClock(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const Fmi3Boolean) -> Status = f3::fmi3_refuse::<M>(c, "fmi3SetClock", NO_CLOCKS);
                fmi3GetNumberOfVariableDependencies(c: Fmi2Component, vr: Fmi2ValueReference, n: *mut usize) -> Status =
                    f3::fmi3_refuse::<M>(c, "fmi3GetNumberOfVariableDependencies", "the dependencies are those of modelDescription.xml's ModelStructure");
                fmi3GetVariableDependencies(c: Fmi2Component, vr: Fmi2ValueReference, a: *mut usize, b: *mut Fmi2ValueReference, d: *mut usize, e: *mut c_int, n: usize) -> Status =
                    f3::fmi3_refuse::<M>(c, "fmi3GetVariableDependencies", "the dependencies are those of modelDescription.xml's ModelStructure");
                fmi3GetFMUState(c: Fmi2Component, s: *mut Fmi2FmuState) -> Status = f::fmi2_get_fmu_state::<M>(c, s);
                fmi3SetFMUState(c: Fmi2Component, s: Fmi2FmuState) -> Status = f::fmi2_set_fmu_state::<M>(c, s);
                fmi3FreeFMUState(c: Fmi2Component, s: *mut Fmi2FmuState) -> Status = f::fmi2_free_fmu_state::<M>(c, s);
                fmi3SerializedFMUStateSize(c: Fmi2Component, s: Fmi2FmuState, size: *mut usize) -> Status = f::fmi2_serialized_fmu_state_size::<M>(c, s, size);
                fmi3SerializeFMUState(c: Fmi2Component, s: Fmi2FmuState, b: *mut Fmi2Byte, size: usize) -> Status = f::fmi2_serialize_fmu_state::<M>(c, s, b, size);
                fmi3DeserializeFMUState(c: Fmi2Component, b: *const Fmi2Byte, size: usize, s: *mut Fmi2FmuState) -> Status = f::fmi2_de_serialize_fmu_state::<M>(c, b, size, s);
                fmi3GetDirectionalDerivative(c: Fmi2Component, u: *const Fmi2ValueReference, nu: usize, k: *const Fmi2ValueReference, nk: usize,
                    seed: *const f64, ns: usize, out: *mut f64, no: usize) -> Status = f3::fmi3_derivatives::<M>(c, "fmi3GetDirectionalDerivative",
                    $crate::instance::Instance::get_directional_derivative, u, nu, k, nk, seed, ns, out, no);
                fmi3GetAdjointDerivative(c: Fmi2Component, u: *const Fmi2ValueReference, nu: usize, k: *const Fmi2ValueReference, nk: usize,
                    seed: *const f64, ns: usize, out: *mut f64, no: usize) -> Status = f3::fmi3_derivatives::<M>(c, "fmi3GetAdjointDerivative",
                    $crate::instance::Instance::get_adjoint_derivative, u, nu, k, nk, seed, ns, out, no);
                fmi3EnterConfigurationMode(c: Fmi2Component) -> Status = f3::fmi3_refuse::<M>(c, "fmi3EnterConfigurationMode", "this FMU has no structural parameters");
                fmi3ExitConfigurationMode(c: Fmi2Component) -> Status = f3::fmi3_refuse::<M>(c, "fmi3ExitConfigurationMode", "this FMU has no structural parameters");
                fmi3GetIntervalDecimal(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, i: *mut f64, q: *mut c_int) -> Status = f3::fmi3_refuse::<M>(c, "fmi3GetIntervalDecimal", NO_CLOCKS);
                fmi3GetIntervalFraction(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, i: *mut u64, r: *mut u64, q: *mut c_int) -> Status = f3::fmi3_refuse::<M>(c, "fmi3GetIntervalFraction", NO_CLOCKS);
                fmi3GetShiftDecimal(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, s: *mut f64) -> Status = f3::fmi3_refuse::<M>(c, "fmi3GetShiftDecimal", NO_CLOCKS);
                fmi3GetShiftFraction(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, i: *mut u64, r: *mut u64) -> Status = f3::fmi3_refuse::<M>(c, "fmi3GetShiftFraction", NO_CLOCKS);
                fmi3SetIntervalDecimal(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, i: *const f64) -> Status = f3::fmi3_refuse::<M>(c, "fmi3SetIntervalDecimal", NO_CLOCKS);
                fmi3SetIntervalFraction(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, i: *const u64, r: *const u64) -> Status = f3::fmi3_refuse::<M>(c, "fmi3SetIntervalFraction", NO_CLOCKS);
                fmi3SetShiftDecimal(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, s: *const f64) -> Status = f3::fmi3_refuse::<M>(c, "fmi3SetShiftDecimal", NO_CLOCKS);
                fmi3SetShiftFraction(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, i: *const u64, r: *const u64) -> Status = f3::fmi3_refuse::<M>(c, "fmi3SetShiftFraction", NO_CLOCKS);
                fmi3EvaluateDiscreteStates(c: Fmi2Component) -> Status = f3::fmi3_refuse::<M>(c, "fmi3EvaluateDiscreteStates", NO_CLOCKS);
                fmi3EnterStepMode(c: Fmi2Component) -> Status = f3::fmi3_refuse::<M>(c, "fmi3EnterStepMode", "hasEventMode is false: a Co-Simulation instance is in step mode after initialization");
                fmi3GetOutputDerivatives(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, o: *const i32, v: *mut f64, nv: usize) -> Status =
                    f3::fmi3_refuse::<M>(c, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder is 0");
                fmi3DoStep(c: Fmi2Component, t: f64, h: f64, no_prior: Fmi3Boolean, event: *mut bool, terminate: *mut bool, early: *mut bool, last: *mut f64) -> Status =
                    f3::fmi3_do_step::<M>(c, t, h, no_prior, event, terminate, early, last);
                fmi3ActivateModelPartition(c: Fmi2Component, clock: Fmi2ValueReference, t: f64) -> Status =
                    f3::fmi3_refuse::<M>(c, "fmi3ActivateModelPartition", "this FMU provides no Scheduled Execution");
            }
        }
    };
}
