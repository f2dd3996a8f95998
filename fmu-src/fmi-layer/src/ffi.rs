//! The FMI 2.0 C ABI: the only `unsafe` code of the crate.
//!
//! Each `fmi2_*` function here is generic over the [`Model`] and is called by the
//! `#[no_mangle]` functions that [`export_fmi2!`](crate::export_fmi2) generates. They
//! check every pointer and length, turn C data into Rust slices and strings, call the
//! safe [`Instance`] methods, and catch panics (a panic becomes fmi2Fatal with a log
//! line; it never unwinds into the host).

use super::instance::{EventInfo, Instance, Logger, Sink, Snapshot};
use super::state_machine::Call;
use super::types::*;
use super::value::Value;
use super::variables::BaseType;
use super::{Model, ModelExchange};
use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int};
use std::panic::{catch_unwind, AssertUnwindSafe};

#[path = "ffi3.rs"]
pub mod fmi3;

/// Marks a live instance allocated by this library ("WGFMI2OK").
const COOKIE: u64 = 0x5747_464d_4932_4f4b;

/// What `fmi2Component` points to.
struct Handle<M: Model> {
    cookie: u64,
    inst: Instance<M>,
}

impl Logger {
    /// Deliver a message through the importer's C logger, always with the format "%s".
    pub(super) fn emit_c(&self, status: Status, category: &str, message: &str) {
        let category = CString::new(category).unwrap_or_default();
        let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
        if let Sink::C3 { callback, env } = self.sink {
            // SAFETY: `callback` is the non-NULL logMessage the importer passed to
            // fmi3Instantiate* (checked there) and `env` its instanceEnvironment; both
            // strings are NUL-terminated and live until the call returns.
            unsafe { callback(env, status as c_int, category.as_ptr(), message.as_ptr()) };
        }
        if let Sink::C { callback, env } = self.sink {
            // SAFETY: `callback` is the non-NULL logger the importer passed to
            // fmi2Instantiate (checked there) and `env` its componentEnvironment; all
            // four strings are NUL-terminated and live until the call returns; the
            // format "%s" consumes exactly the one variadic argument passed.
            unsafe {
                callback(
                    env,
                    self.instance_name.as_ptr(),
                    status as c_int,
                    category.as_ptr(),
                    c"%s".as_ptr(),
                    message.as_ptr(),
                );
            }
        }
    }
}

/// The text of a caught panic.
fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// The instance behind `c`, if `c` is non-NULL and carries the cookie.
///
/// # Safety
/// `c` must be NULL or a pointer returned by `fmi2_instantiate::<M>` and not freed.
unsafe fn handle<'a, M: Model>(c: Fmi2Component) -> Option<&'a mut Handle<M>> {
    if c.is_null() {
        return None;
    }
    // SAFETY: by the contract above `c` points to a live `Handle<M>`; the cookie check
    // catches some misuse (a foreign pointer) at best effort.
    let h = unsafe { &mut *(c as *mut Handle<M>) };
    (h.cookie == COOKIE).then_some(h)
}

/// What a caught panic's message names: a [`Call`] (by the instance's standard) or a
/// function that names itself.
pub(crate) trait Function {
    /// The function's name for an FMI 3.0 (`fmi3`) or FMI 2.0 instance.
    fn name(&self, fmi3: bool) -> &str;
}

impl Function for Call {
    fn name(&self, fmi3: bool) -> &str {
        Call::name(*self, fmi3)
    }
}

impl Function for &str {
    fn name(&self, _fmi3: bool) -> &str {
        self
    }
}

/// Run `body` on the instance behind `c`, catching panics (→ fmi2Fatal).
///
/// # Safety
/// As for [`handle`].
unsafe fn with<M: Model>(
    c: Fmi2Component,
    function: impl Function,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> Status {
    // SAFETY: forwarded contract.
    let Some(h) = (unsafe { handle::<M>(c) }) else {
        return Status::Error;
    };
    match catch_unwind(AssertUnwindSafe(|| body(&mut h.inst))) {
        Ok(s) => s,
        Err(p) => {
            let msg = format!("internal error (panic): {}", panic_text(p.as_ref()));
            // A panic while logging the panic must not escape either.
            let _ = catch_unwind(AssertUnwindSafe(|| {
                let name = function.name(h.inst.is_fmi3());
                h.inst.fatal(name, &msg)
            }));
            Status::Fatal
        }
    }
}

/// A slice from a C array; `n == 0` accepts NULL. `None` for NULL with `n > 0` or an
/// impossible length.
///
/// # Safety
/// If non-NULL, `p` must point to `n` valid `T`.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    if p.is_null() || n > (isize::MAX as usize) / std::mem::size_of::<T>().max(1) {
        return None;
    }
    // SAFETY: non-NULL, length checked against isize::MAX; validity by contract.
    Some(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A mutable slice from a C array, as [`slice`].
///
/// # Safety
/// If non-NULL, `p` must point to `n` writable `T`.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        return Some(&mut []);
    }
    if p.is_null() || n > (isize::MAX as usize) / std::mem::size_of::<T>().max(1) {
        return None;
    }
    // SAFETY: as in `slice`, plus exclusive access by contract.
    Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// A C string as UTF-8; `Err` names the problem.
///
/// # Safety
/// If non-NULL, `p` must point to a NUL-terminated string.
unsafe fn string(p: *const c_char, what: &str) -> Result<String, String> {
    if p.is_null() {
        return Err(format!("{what} is NULL"));
    }
    // SAFETY: non-NULL and NUL-terminated by contract.
    let s = unsafe { CStr::from_ptr(p) };
    s.to_str()
        .map(str::to_string)
        .map_err(|_| format!("{what} is not valid UTF-8"))
}

/// Percent-decode a `file:` URI into a path of this host (RFC 8089): the scheme and
/// the host `localhost` are case-insensitive, a `?query` or `#fragment` is ignored.
/// See [`file_uri_to_host_path`] for what is local on Windows and elsewhere.
pub fn file_uri_to_path(uri: &str) -> Option<std::path::PathBuf> {
    file_uri_to_host_path(uri, cfg!(windows)).map(std::path::PathBuf::from)
}

/// [`file_uri_to_path`] for a Windows host (`windows`) or a POSIX one, as text.
///
/// POSIX: only an empty host or `localhost` is local; the path is the URI's path.
/// Windows (RFC 8089, Appendix E): a drive letter after the authority
/// (`file:///C:/d/`, `file://localhost/C:/d/`, `file:/C:/d/`, `file:C:/d/`, also
/// with `|` for `:`) gives `C:\d\`; another host (`file://server/share/d/`, E.3.1)
/// or a UNC path inside the path (`file:////server/share/d/`, E.3.2) gives the UNC
/// path `\\server\share\d\`.
pub fn file_uri_to_host_path(uri: &str, windows: bool) -> Option<String> {
    let scheme = uri.get(..5)?;
    if !scheme.eq_ignore_ascii_case("file:") {
        return None;
    }
    let rest = uri[5..].split(['?', '#']).next().unwrap_or("");
    let (host, path) = match rest.strip_prefix("//") {
        // file://host/path
        Some(auth) => auth.split_at(auth.find('/').unwrap_or(auth.len())),
        None => ("", rest),
    };
    let local = host.is_empty() || host.eq_ignore_ascii_case("localhost");
    let path = percent_decode(path)?;
    if !windows {
        return local.then_some(path);
    }
    let backslashes = |s: &str| s.replace('/', "\\");
    if !local {
        return Some(format!(r"\\{host}{}", backslashes(&path)));
    }
    if path.starts_with("//") {
        return Some(format!(r"\\{}", backslashes(path.trim_start_matches('/'))));
    }
    let p = path.strip_prefix('/').unwrap_or(&path);
    let b = p.as_bytes();
    let drive = b.len() >= 2
        && b[0].is_ascii_alphabetic()
        && (b[1] == b':' || b[1] == b'|')
        && (b.len() == 2 || b[2] == b'/');
    if drive {
        Some(format!("{}:{}", &p[..1], backslashes(&p[2..])))
    } else {
        Some(backslashes(&path))
    }
}

/// `%XX` escapes decoded; `None` for a bad escape or text that is not UTF-8.
fn percent_decode(s: &str) -> Option<String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// `fmi2GetTypesPlatform`.
pub fn fmi2_get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
pub fn fmi2_get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate` of a Co-Simulation-only FMU: NULL (after logging where a logger
/// exists) on NULL callbacks or logger, NULL/empty instance name, wrong GUID or an
/// fmuType other than CoSimulation, or when the model refuses its resources.
///
/// # Safety
/// String arguments NULL or NUL-terminated; `functions` NULL or valid.
pub unsafe fn fmi2_instantiate<M: Model>(
    instance_name: Fmi2String,
    fmu_type: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const CallbackFunctions,
    visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    // SAFETY: forwarded contract.
    unsafe {
        instantiate::<M>(
            instance_name,
            fmu_type,
            guid,
            resource_location,
            functions,
            visible,
            logging_on,
            None,
        )
    }
}

/// `fmi2Instantiate` of an FMU with Model Exchange and Co-Simulation: as
/// [`fmi2_instantiate`], and fmi2ModelExchange is accepted too.
///
/// # Safety
/// As for [`fmi2_instantiate`].
pub unsafe fn fmi2_instantiate_me<M: ModelExchange>(
    instance_name: Fmi2String,
    fmu_type: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const CallbackFunctions,
    visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let prepare: Option<fn(&mut M)> =
        M::model_exchange().map(|_| M::use_model_exchange as fn(&mut M));
    // SAFETY: forwarded contract.
    unsafe {
        instantiate::<M>(
            instance_name,
            fmu_type,
            guid,
            resource_location,
            functions,
            visible,
            logging_on,
            prepare,
        )
    }
}

/// The common part of the two instantiate functions; `me` = the model's Model
/// Exchange preparation, when the FMU provides Model Exchange.
///
/// # Safety
/// As for [`fmi2_instantiate`].
#[allow(clippy::too_many_arguments)]
unsafe fn instantiate<M: Model>(
    instance_name: Fmi2String,
    fmu_type: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
    me: Option<fn(&mut M)>,
) -> Fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-NULL and valid by contract; copied out.
        let cb = unsafe { *functions };
        let Some(callback) = cb.logger else {
            return std::ptr::null_mut();
        };
        let sink = Sink::C {
            callback,
            env: cb.component_environment,
        };
        // SAFETY: string contract of this function.
        let Some(mut logger) =
            (unsafe { instance_logger(sink, instance_name, logging_on != 0, false) })
        else {
            return std::ptr::null_mut();
        };
        let fail = |logger: &mut Logger, msg: String| {
            let f = Call::Instantiate.name(logger.fmi3);
            logger.log(Status::Error, &format!("{f}: {msg}"));
            std::ptr::null_mut()
        };
        let prepare = if fmu_type == Fmi2Type::CoSimulation as c_int {
            None
        } else if fmu_type == Fmi2Type::ModelExchange as c_int && me.is_some() {
            me
        } else {
            let provided = if me.is_some() {
                "ModelExchange (0) and CoSimulation (1)"
            } else {
                "CoSimulation (1) only"
            };
            return fail(
                &mut logger,
                format!("fmuType {fmu_type} not provided: this FMU provides {provided}"),
            );
        };
        let location = if resource_location.is_null() {
            None
        } else {
            // SAFETY: string contract of this function.
            match unsafe { string(resource_location, "fmuResourceLocation") } {
                Ok(s) => Some(s),
                Err(e) => return fail(&mut logger, e),
            }
        };
        let dir = location.as_deref().and_then(file_uri_to_path);
        // SAFETY: string contract of this function.
        unsafe {
            create::<M>(
                logger,
                guid,
                "fmuGUID",
                location,
                dir,
                "fmuResourceLocation",
                prepare,
            )
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// The logger of a new instance (`fmi3`: an FMI 3.0 one), after checking its name:
/// `None` (after logging) for a NULL, non-UTF-8 or empty instance name.
///
/// # Safety
/// `instance_name` NULL or NUL-terminated.
unsafe fn instance_logger(
    sink: Sink,
    instance_name: Fmi2String,
    logging_on: bool,
    fmi3: bool,
) -> Option<Logger> {
    // SAFETY: contract of this function.
    let name = unsafe { string(instance_name, "instanceName") };
    let mut logger = Logger::new(sink, name.as_deref().unwrap_or_default(), logging_on);
    logger.fmi3 = fmi3;
    let problem = match name {
        Ok(n) if !n.is_empty() => return Some(logger),
        Ok(_) => "instanceName is empty".to_string(),
        Err(e) => e,
    };
    let f = Call::Instantiate.name(logger.fmi3);
    logger.log(Status::Error, &format!("{f}: {problem}"));
    None
}

/// The common part of every Instantiate (FMI 2 and 3) once the logger exists: the GUID
/// (FMI 3: instantiation token) `guid`, the resources folder `dir` (used if it is a
/// folder), the model; `prepare` = the model's Model Exchange preparation for a Model
/// Exchange instance. NULL after logging on any failure.
///
/// # Safety
/// `guid` NULL or NUL-terminated.
unsafe fn create<M: Model>(
    mut logger: Logger,
    guid: Fmi2String,
    guid_name: &str,
    location: Option<String>,
    dir: Option<std::path::PathBuf>,
    location_name: &str,
    prepare: Option<fn(&mut M)>,
) -> Fmi2Component {
    let fail = |logger: &mut Logger, msg: String| {
        let f = Call::Instantiate.name(logger.fmi3);
        logger.log(Status::Error, &format!("{f}: {msg}"));
        std::ptr::null_mut()
    };
    let expected = super::guid::<M>();
    // SAFETY: string contract of this function.
    let given = match unsafe { string(guid, guid_name) } {
        Ok(g) if crate::variables::same_interface(&g, &expected) => g,
        Ok(g) => {
            return fail(
                &mut logger,
                format!("{guid_name} {g} does not match this FMU's {expected}"),
            )
        }
        Err(e) => return fail(&mut logger, e),
    };
    let dir = dir.filter(|p| p.is_dir());
    if let (true, Some(loc), None) = (M::USES_RESOURCES, &location, &dir) {
        logger.log(
            Status::Warning,
            &format!(
                "{}: resource location {loc:?} is not a readable folder; using built-in defaults",
                Call::Instantiate.name(logger.fmi3)
            ),
        );
    }
    let why = match (&location, &dir) {
        (None, _) => format!(" ({location_name} is NULL: no resources were read)"),
        (Some(loc), None) => {
            format!(" ({location_name} {loc:?} is not a readable folder: no resources were read)")
        }
        (Some(_), Some(_)) => String::new(),
    };
    let fmi3 = logger.fmi3;
    match Instance::<M>::new(logger, location, dir.as_deref(), prepare) {
        Ok(mut inst) if inst.guid() != given => {
            // The interface matches (checked above), what the model loaded does not.
            let msg = match inst.loaded() {
                Some(l) => format!(
                    "{}: {guid_name} {given} names other data than this instance \
                     loaded, {}{why}, whose {guid_name} is {}; refusing to run with another \
                     FMU's data",
                    inst.name(Call::Instantiate),
                    l.origin,
                    inst.guid()
                ),
                None => format!(
                    "{}: {guid_name} {given} does not match this FMU's {}",
                    inst.name(Call::Instantiate),
                    inst.guid()
                ),
            };
            inst.logger.log(Status::Error, &msg);
            std::ptr::null_mut()
        }
        Ok(mut inst) => {
            if fmi3 {
                inst.use_fmi3();
            }
            let h = Box::new(Handle {
                cookie: COOKIE,
                inst,
            });
            Box::into_raw(h) as Fmi2Component
        }
        Err(_) => std::ptr::null_mut(),
    }
}

/// `fmi2FreeInstance`: frees the instance and every FMUstate it still owns.
///
/// # Safety
/// `c` NULL or a live instance of this library.
pub unsafe fn fmi2_free_instance<M: Model>(c: Fmi2Component) {
    // SAFETY: contract of this function.
    let Some(h) = (unsafe { handle::<M>(c) }) else {
        return;
    };
    if h.inst.begin(Call::FreeInstance).is_err() {
        return;
    }
    h.cookie = 0;
    let _ = catch_unwind(AssertUnwindSafe(|| {
        for addr in h.inst.live_states.drain() {
            // SAFETY: every address in `live_states` came from Box::into_raw of a
            // Snapshot<M> in fmi2_get_fmu_state/fmi2_de_serialize_fmu_state and was
            // removed from the set when freed, so it is dropped exactly once.
            drop(unsafe { Box::from_raw(addr as *mut Snapshot<M>) });
        }
        // SAFETY: `c` came from Box::into_raw in fmi2_instantiate; the cookie was
        // cleared above so a second free is refused at best effort.
        drop(unsafe { Box::from_raw(c as *mut Handle<M>) });
    }));
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// `categories` NULL or `n` valid C strings.
pub unsafe fn fmi2_set_debug_logging<M: Model>(
    c: Fmi2Component,
    on: Fmi2Boolean,
    n: usize,
    categories: *const Fmi2String,
) -> Status {
    const CALL: Call = Call::SetDebugLogging;
    // SAFETY: contracts of this function.
    unsafe {
        with::<M>(c, CALL, |inst| {
            let Some(ptrs) = slice(categories, n) else {
                return inst.fail_in(CALL, "categories is NULL");
            };
            let mut names = Vec::with_capacity(n);
            for p in ptrs {
                match string(*p, "category") {
                    Ok(s) => names.push(s),
                    Err(e) => return inst.fail_in(CALL, &e),
                }
            }
            inst.set_debug_logging(on != 0, &names)
        })
    }
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// `c` NULL or a live instance.
pub unsafe fn fmi2_setup_experiment<M: Model>(
    c: Fmi2Component,
    tolerance_defined: Fmi2Boolean,
    tolerance: f64,
    start: f64,
    stop_defined: Fmi2Boolean,
    stop: f64,
) -> Status {
    // SAFETY: contract of this function.
    unsafe {
        with::<M>(c, Call::SetupExperiment, |inst| {
            inst.setup_experiment(
                (tolerance_defined != 0).then_some(tolerance),
                start,
                (stop_defined != 0).then_some(stop),
            )
        })
    }
}

/// Generates the FFI wrappers of calls that take only the instance.
macro_rules! simple_calls {
    ($($fname:ident => $call:ident, $method:ident;)*) => {$(
        #[doc = concat!("The C wrapper of [`Instance::", stringify!($method), "`].")]
        ///
        /// # Safety
        /// `c` NULL or a live instance.
        pub unsafe fn $fname<M: Model>(c: Fmi2Component) -> Status {
            // SAFETY: contract of this function.
            unsafe { with::<M>(c, Call::$call, |inst| inst.$method()) }
        }
    )*};
}

simple_calls! {
    fmi2_enter_initialization_mode => EnterInitializationMode, enter_initialization_mode;
    fmi2_exit_initialization_mode => ExitInitializationMode, exit_initialization_mode;
    fmi2_terminate => Terminate, terminate;
    fmi2_reset => Reset, reset;
}

/// `body` on the value references and the values of a Get or Set (`values`: the
/// importer's array, sliced by the caller), or `call`'s error when either is NULL.
///
/// # Safety
/// As for [`with`]; `vr` NULL or an array of `nvr` elements.
unsafe fn with_values<M: Model, A>(
    c: Fmi2Component,
    call: Call,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    values: Option<A>,
    body: impl FnOnce(&mut Instance<M>, &[Fmi2ValueReference], A) -> Status,
) -> Status {
    // SAFETY: contracts of this function.
    unsafe {
        with::<M>(c, call, |inst| match (slice(vr, nvr), values) {
            (Some(v), Some(x)) => body(inst, v, x),
            _ => inst.fail_in(call, "valueReferences or values is NULL"),
        })
    }
}

/// A Get whose C values are the Rust ones (Real/Float64, Integer/Int32): straight into
/// the importer's array. `n_values` is FMI 3's `nValues` (FMI 2: `nvr`).
///
/// # Safety
/// `vr` NULL or an array of `nvr` elements, `value` NULL or one of `n_values`.
pub unsafe fn get_values<M: Model, T: Value + Copy>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    n_values: usize,
) -> Status {
    // SAFETY: contracts of this function.
    unsafe {
        let call = Call::GetVariable(T::BASE);
        let out = slice_mut(value, n_values);
        with_values::<M, _>(c, call, vr, nvr, out, |inst, v, out| inst.get(v, out))
    }
}

/// A Get whose C values are converted from the Rust ones (Boolean: `c_int` in FMI 2,
/// C `bool` in FMI 3); nothing is written unless the Get succeeds.
///
/// # Safety
/// As for [`get_values`].
pub unsafe fn get_converted<M: Model, T: Value, C>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut C,
    n_values: usize,
    to_c: fn(&T) -> C,
) -> Status {
    // SAFETY: contracts of this function.
    unsafe {
        let call = Call::GetVariable(T::BASE);
        let out = slice_mut(value, n_values);
        with_values::<M, _>(c, call, vr, nvr, out, |inst, v, out| {
            with_scratch(n_values, |values: &mut [T]| {
                let s = inst.get(v, values);
                if s <= Status::Warning {
                    for (o, x) in out.iter_mut().zip(values.iter()) {
                        *o = to_c(x);
                    }
                }
                s
            })
        })
    }
}

/// Values a converted Get or Set holds on the stack: a call with at most this many
/// (every call of a real-time master) allocates nothing; a larger one uses the heap.
const SCRATCH_VALUES: usize = 64;

/// `f` on `n` default values: on the stack up to [`SCRATCH_VALUES`], else on the heap.
fn with_scratch<T: Default, R>(n: usize, f: impl FnOnce(&mut [T]) -> R) -> R {
    if n <= SCRATCH_VALUES {
        let mut a: [T; SCRATCH_VALUES] = std::array::from_fn(|_| T::default());
        f(&mut a[..n])
    } else {
        let mut v: Vec<T> = (0..n).map(|_| T::default()).collect();
        f(&mut v)
    }
}

/// Get String: the pointers stay valid until the next Get String of the instance.
///
/// # Safety
/// As for [`get_values`].
pub unsafe fn get_strings<M: Model>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2String,
    n_values: usize,
) -> Status {
    const CALL: Call = Call::GetVariable(BaseType::String);
    // SAFETY: contracts of this function.
    unsafe {
        let out = slice_mut(value, n_values);
        with_values::<M, _>(c, CALL, vr, nvr, out, |inst, v, out| {
            let mut values = vec![String::new(); n_values];
            let s = inst.get(v, &mut values);
            if s <= Status::Warning {
                inst.string_buffers = values
                    .into_iter()
                    .map(|s| CString::new(s.replace('\0', " ")).unwrap_or_default())
                    .collect();
                for (o, s) in out.iter_mut().zip(&inst.string_buffers) {
                    *o = s.as_ptr();
                }
            }
            s
        })
    }
}

/// A Set whose C values are the Rust ones (Real/Float64, Integer/Int32).
///
/// # Safety
/// `vr` NULL or an array of `nvr` elements, `value` NULL or one of `n_values`.
pub unsafe fn set_values<M: Model, T: Value + Copy>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const T,
    n_values: usize,
) -> Status {
    // SAFETY: contracts of this function.
    unsafe {
        let call = Call::SetVariable(T::BASE);
        let x = slice(value, n_values);
        with_values::<M, _>(c, call, vr, nvr, x, |inst, v, x| inst.set(v, x))
    }
}

/// A Set whose C values are converted to the Rust ones (Boolean, String); a value that
/// does not convert (a NULL or non-UTF-8 string) fails the call before anything is set.
///
/// # Safety
/// As for [`set_values`]; `from_c`'s contract holds for every element.
pub unsafe fn set_converted<M: Model, T: Value, C>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const C,
    n_values: usize,
    from_c: unsafe fn(&C) -> Result<T, String>,
) -> Status {
    // SAFETY: contracts of this function.
    unsafe {
        let call = Call::SetVariable(T::BASE);
        let x = slice(value, n_values);
        with_values::<M, _>(c, call, vr, nvr, x, |inst, v, x| {
            with_scratch(x.len(), |values: &mut [T]| {
                for (t, p) in values.iter_mut().zip(x) {
                    match from_c(p) {
                        Ok(converted) => *t = converted,
                        Err(e) => return inst.fail_in(call, &e),
                    }
                }
                inst.set(v, values)
            })
        })
    }
}

/// An FMI 2 Boolean (`c_int`, 0 = false).
pub fn bool_of_fmi2(b: &Fmi2Boolean) -> Result<bool, String> {
    Ok(*b != 0)
}

/// A string value of Set String.
///
/// # Safety
/// `p` NULL or a NUL-terminated string.
pub unsafe fn string_of_c(p: &Fmi2String) -> Result<String, String> {
    // SAFETY: contract of this function.
    unsafe { string(*p, "value") }
}

/// The snapshot behind `s` if this instance issued it and has not freed it.
///
/// # Safety
/// Only dereferences `s` when it is in the instance's set of live states.
unsafe fn snapshot_ref<'a, M: Model>(
    inst: &Instance<M>,
    s: Fmi2FmuState,
) -> Option<&'a mut Snapshot<M>> {
    if s.is_null() || !inst.live_states.contains(&(s as usize)) {
        return None;
    }
    // SAFETY: the address is one this instance created with Box::into_raw and has
    // not freed (it is in `live_states`).
    Some(unsafe { &mut *(s as *mut Snapshot<M>) })
}

/// Store a snapshot: in place if `*slot` is a live state of this instance, else as a
/// new allocation recorded in `live_states`.
///
/// # Safety
/// `slot` non-NULL and writable.
unsafe fn store_snapshot<M: Model>(
    inst: &mut Instance<M>,
    slot: *mut Fmi2FmuState,
    snap: Snapshot<M>,
) {
    // SAFETY: `slot` valid by contract.
    let current = unsafe { *slot };
    // SAFETY: checked membership inside snapshot_ref.
    if let Some(existing) = unsafe { snapshot_ref(inst, current) } {
        *existing = snap;
    } else {
        let p = Box::into_raw(Box::new(snap));
        inst.live_states.insert(p as usize);
        // SAFETY: `slot` valid by contract.
        unsafe { *slot = p as Fmi2FmuState };
    }
}

/// `fmi2GetFMUstate`.
///
/// # Safety
/// `state` NULL or writable.
pub unsafe fn fmi2_get_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Status {
    const CALL: Call = Call::GetFmuState;
    // SAFETY: contracts of this function.
    unsafe {
        with::<M>(c, CALL, |inst| {
            if state.is_null() {
                return inst.fail_in(CALL, "FMUstate pointer is NULL");
            }
            match inst.snapshot() {
                Ok(snap) => {
                    store_snapshot(inst, state, snap);
                    inst.status()
                }
                Err(s) => s,
            }
        })
    }
}

/// `fmi2SetFMUstate`: only states this instance issued are accepted.
///
/// # Safety
/// `c` NULL or a live instance.
pub unsafe fn fmi2_set_fmu_state<M: Model>(c: Fmi2Component, state: Fmi2FmuState) -> Status {
    const CALL: Call = Call::SetFmuState;
    // SAFETY: contracts of this function.
    unsafe {
        with::<M>(c, CALL, |inst| match snapshot_ref(inst, state) {
            Some(snap) => {
                let snap = snap.clone();
                inst.restore(&snap)
            }
            None => inst.fail_in(CALL, "not an FMUstate of this instance (unknown or freed)"),
        })
    }
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// `state` NULL or readable and writable.
pub unsafe fn fmi2_free_fmu_state<M: Model>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Status {
    const CALL: Call = Call::FreeFmuState;
    // SAFETY: contracts of this function.
    unsafe {
        with::<M>(c, CALL, |inst| {
            if let Err(s) = inst.begin(CALL) {
                return s;
            }
            if state.is_null() {
                return inst.fail_in(CALL, "FMUstate pointer is NULL");
            }
            let s = *state;
            if s.is_null() {
                return inst.status();
            }
            if !inst.live_states.remove(&(s as usize)) {
                return inst.fail_in(
                    CALL,
                    "not an FMUstate of this instance (unknown or already freed)",
                );
            }
            drop(Box::from_raw(s as *mut Snapshot<M>));
            *state = std::ptr::null_mut();
            inst.status()
        })
    }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `size` NULL or writable.
pub unsafe fn fmi2_serialized_fmu_state_size<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Status {
    const CALL: Call = Call::SerializedFmuStateSize;
    // SAFETY: contracts of this function.
    unsafe {
        with::<M>(c, CALL, |inst| {
            if let Err(s) = inst.begin(CALL) {
                return s;
            }
            let Some(snap) = snapshot_ref(inst, state) else {
                return inst.fail_in(CALL, "not an FMUstate of this instance");
            };
            if size.is_null() {
                return inst.fail_in(CALL, "size is NULL");
            }
            *size = inst.serialize(snap).len();
            inst.status()
        })
    }
}

/// `fmi2SerializeFMUstate`: `size` must be the size reported before.
///
/// # Safety
/// `bytes` NULL or `size` writable bytes.
pub unsafe fn fmi2_serialize_fmu_state<M: Model>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut Fmi2Byte,
    size: usize,
) -> Status {
    const CALL: Call = Call::SerializeFmuState;
    // SAFETY: contracts of this function.
    unsafe {
        with::<M>(c, CALL, |inst| {
            if let Err(s) = inst.begin(CALL) {
                return s;
            }
            let Some(snap) = snapshot_ref(inst, state) else {
                return inst.fail_in(CALL, "not an FMUstate of this instance");
            };
            let data = inst.serialize(snap);
            if data.len() != size {
                return inst.fail_in(
                    CALL,
                    &format!("buffer size {size}, state needs {}", data.len()),
                );
            }
            let Some(out) = slice_mut(bytes as *mut u8, size) else {
                return inst.fail_in(CALL, "serializedState is NULL");
            };
            out.copy_from_slice(&data);
            inst.status()
        })
    }
}

/// `fmi2DeSerializeFMUstate`: corrupt, truncated or foreign bytes give fmi2Error.
///
/// # Safety
/// `bytes` NULL or `size` readable bytes; `state` NULL or readable and writable.
pub unsafe fn fmi2_de_serialize_fmu_state<M: Model>(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Status {
    const CALL: Call = Call::DeSerializeFmuState;
    // SAFETY: contracts of this function.
    unsafe {
        with::<M>(c, CALL, |inst| {
            let Some(data) = slice(bytes as *const u8, size) else {
                return inst.fail_in(CALL, "serializedState is NULL");
            };
            if state.is_null() {
                return inst.fail_in(CALL, "FMUstate pointer is NULL");
            }
            match inst.deserialize(data) {
                Ok(snap) => {
                    store_snapshot(inst, state, snap);
                    inst.status()
                }
                Err(s) => s,
            }
        })
    }
}

/// `fmi2GetDirectionalDerivative`: `dvUnknown = ∂(unknowns)/∂(knowns) · dvKnown`.
///
/// # Safety
/// `unknowns` and `out` NULL or arrays of `n_unknown`, `knowns` and `seed` of
/// `n_known` elements.
pub unsafe fn fmi2_get_directional_derivative<M: Model>(
    c: Fmi2Component,
    unknowns: *const Fmi2ValueReference,
    n_unknown: usize,
    knowns: *const Fmi2ValueReference,
    n_known: usize,
    seed: *const f64,
    out: *mut f64,
) -> Status {
    const CALL: Call = Call::GetDirectionalDerivative;
    // SAFETY: contracts of this function.
    unsafe {
        with::<M>(c, CALL, |inst| {
            match (
                slice(unknowns, n_unknown),
                slice(knowns, n_known),
                slice(seed, n_known),
                slice_mut(out, n_unknown),
            ) {
                (Some(u), Some(k), Some(dv), Some(o)) => {
                    inst.get_directional_derivative(u, k, dv, o)
                }
                _ => inst.fail_in(CALL, "an array argument is NULL"),
            }
        })
    }
}

/// `fmi2SetRealInputDerivatives`: not provided (canInterpolateInputs="false").
///
/// # Safety
/// `c` NULL or a live instance.
pub unsafe fn fmi2_set_real_input_derivatives<M: Model>(c: Fmi2Component) -> Status {
    const CALL: Call = Call::SetRealInputDerivatives;
    // SAFETY: contract of this function.
    unsafe {
        with::<M>(c, CALL, |inst| {
            inst.unsupported(CALL, inst.name(CALL), "canInterpolateInputs is false")
        })
    }
}

/// `fmi2GetRealOutputDerivatives`: not provided (maxOutputDerivativeOrder="0").
///
/// # Safety
/// `c` NULL or a live instance.
pub unsafe fn fmi2_get_real_output_derivatives<M: Model>(c: Fmi2Component) -> Status {
    const CALL: Call = Call::GetRealOutputDerivatives;
    // SAFETY: contract of this function.
    unsafe {
        with::<M>(c, CALL, |inst| {
            inst.unsupported(CALL, inst.name(CALL), "maxOutputDerivativeOrder is 0")
        })
    }
}

/// `fmi2DoStep`.
///
/// # Safety
/// `c` NULL or a live instance.
pub unsafe fn fmi2_do_step<M: Model>(
    c: Fmi2Component,
    t: f64,
    h: f64,
    _no_prior: Fmi2Boolean,
) -> Status {
    // SAFETY: contract of this function.
    unsafe { with::<M>(c, Call::DoStep, |inst| inst.do_step(t, h)) }
}

/// `fmi2CancelStep`: steps are never asynchronous, so there is nothing to cancel.
///
/// # Safety
/// `c` NULL or a live instance.
pub unsafe fn fmi2_cancel_step<M: Model>(c: Fmi2Component) -> Status {
    const CALL: Call = Call::CancelStep;
    // SAFETY: contract of this function.
    unsafe {
        with::<M>(c, CALL, |inst| {
            inst.unsupported(CALL, inst.name(CALL), "no asynchronous steps")
        })
    }
}

/// The `fmi2Get*Status` functions: write the value for available kinds.
///
/// # Safety
/// `value` NULL or writable.
pub unsafe fn fmi2_get_status_value<M: Model, T>(
    c: Fmi2Component,
    function: &'static str,
    kind: c_int,
    want: BaseType,
    value: *mut T,
    convert: impl FnOnce(f64) -> T,
) -> Status {
    // SAFETY: contracts of this function.
    unsafe {
        with::<M>(c, function, |inst| {
            if value.is_null() {
                return inst.fail(function, "value is NULL");
            }
            let (s, v) = inst.status_query(function, kind, want);
            if s == Status::Ok {
                *value = convert(v);
            }
            s
        })
    }
}

/// `fmi2SetTime`.
///
/// # Safety
/// `c` NULL or a live instance.
pub unsafe fn fmi2_set_time<M: ModelExchange>(c: Fmi2Component, t: f64) -> Status {
    // SAFETY: contract of this function.
    unsafe { with::<M>(c, Call::SetTime, |inst| inst.set_time(t)) }
}

/// `fmi2SetContinuousStates`.
///
/// # Safety
/// `x` NULL or an array of `nx` elements.
pub unsafe fn fmi2_set_continuous_states<M: ModelExchange>(
    c: Fmi2Component,
    x: *const f64,
    nx: usize,
) -> Status {
    const CALL: Call = Call::SetContinuousStates;
    // SAFETY: contracts of this function.
    unsafe {
        with::<M>(c, CALL, |inst| match slice(x, nx) {
            Some(x) => inst.set_continuous_states(x),
            None => inst.fail_in(CALL, "x is NULL"),
        })
    }
}

/// The ME functions that fill an array of `n` reals.
macro_rules! array_calls {
    ($($fname:ident => $call:ident, $method:ident, $what:literal;)*) => {$(
        #[doc = concat!("The C wrapper of [`Instance::", stringify!($method), "`].")]
        ///
        /// # Safety
        #[doc = concat!("`", $what, "` NULL or an array of `n` writable elements.")]
        pub unsafe fn $fname<M: ModelExchange>(c: Fmi2Component, v: *mut f64, n: usize) -> Status {
            // SAFETY: contracts of this function.
            unsafe {
                with::<M>(c, Call::$call, |inst| match slice_mut(v, n) {
                    Some(out) => inst.$method(out),
                    None => inst.fail_in(Call::$call, concat!($what, " is NULL")),
                })
            }
        }
    )*};
}

array_calls! {
    fmi2_get_continuous_states => GetContinuousStates, get_continuous_states, "x";
    fmi2_get_derivatives => GetDerivatives, get_derivatives, "derivatives";
    fmi2_get_event_indicators => GetEventIndicators, get_event_indicators, "eventIndicators";
    fmi2_get_nominals_of_continuous_states => GetNominalsOfContinuousStates, get_nominals, "x_nominal";
}

/// `fmi2EnterEventMode`.
///
/// # Safety
/// `c` NULL or a live instance.
pub unsafe fn fmi2_enter_event_mode<M: ModelExchange>(c: Fmi2Component) -> Status {
    // SAFETY: contract of this function.
    unsafe { with::<M>(c, Call::EnterEventMode, |inst| inst.enter_event_mode()) }
}

/// `fmi2EnterContinuousTimeMode`.
///
/// # Safety
/// `c` NULL or a live instance.
pub unsafe fn fmi2_enter_continuous_time_mode<M: ModelExchange>(c: Fmi2Component) -> Status {
    // SAFETY: contract of this function.
    unsafe {
        with::<M>(c, Call::EnterContinuousTimeMode, |inst| {
            inst.enter_continuous_time_mode()
        })
    }
}

/// `fmi2EventInfo`.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct Fmi2EventInfo {
    pub new_discrete_states_needed: Fmi2Boolean,
    pub terminate_simulation: Fmi2Boolean,
    pub nominals_of_continuous_states_changed: Fmi2Boolean,
    pub values_of_continuous_states_changed: Fmi2Boolean,
    pub next_event_time_defined: Fmi2Boolean,
    pub next_event_time: f64,
}

impl From<EventInfo> for Fmi2EventInfo {
    fn from(e: EventInfo) -> Fmi2EventInfo {
        Fmi2EventInfo {
            new_discrete_states_needed: e.new_discrete_states_needed.into(),
            terminate_simulation: e.terminate_simulation.into(),
            nominals_of_continuous_states_changed: e.nominals_of_continuous_states_changed.into(),
            values_of_continuous_states_changed: e.values_of_continuous_states_changed.into(),
            next_event_time_defined: e.next_event_time.is_some().into(),
            next_event_time: e.next_event_time.unwrap_or(0.0),
        }
    }
}

/// `fmi2NewDiscreteStates`.
///
/// # Safety
/// `info` NULL or writable.
pub unsafe fn fmi2_new_discrete_states<M: ModelExchange>(
    c: Fmi2Component,
    info: *mut Fmi2EventInfo,
) -> Status {
    const CALL: Call = Call::NewDiscreteStates;
    // SAFETY: contracts of this function.
    unsafe {
        with::<M>(c, CALL, |inst| {
            if info.is_null() {
                return inst.fail_in(CALL, "fmi2EventInfo is NULL");
            }
            match inst.new_discrete_states() {
                Ok(e) => {
                    *info = e.into();
                    inst.status()
                }
                Err(s) => s,
            }
        })
    }
}

/// `fmi2CompletedIntegratorStep` / `fmi3CompletedIntegratorStep`: the out-arguments
/// are `B` (FMI 2: `c_int`, FMI 3: C `bool`).
///
/// # Safety
/// `enter_event_mode` and `terminate` NULL or writable.
pub unsafe fn completed_integrator_step<M: ModelExchange, B: From<bool>>(
    c: Fmi2Component,
    enter_event_mode: *mut B,
    terminate: *mut B,
) -> Status {
    const CALL: Call = Call::CompletedIntegratorStep;
    // SAFETY: contracts of this function.
    unsafe {
        with::<M>(c, CALL, |inst| {
            if enter_event_mode.is_null() || terminate.is_null() {
                return inst.fail_in(CALL, "enterEventMode or terminateSimulation is NULL");
            }
            let (s, e, t) = inst.completed_integrator_step();
            *enter_event_mode = e.into();
            *terminate = t.into();
            s
        })
    }
}

/// Generate the exported FMI 2.0 functions for a model type: the 34 of Co-Simulation
/// (`export_fmi2!(MyModel);`), or those plus the 10 of Model Exchange for a model
/// that implements [`ModelExchange`] (`export_fmi2!(MyModel, model_exchange);`).
/// Each function is one row of a table ([`export_table!`](crate::export_table)).
///
/// Use once per cdylib, beside [`export_fmi3!`](crate::export_fmi3).
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        $crate::export_fmi2!(@cs $model, fmi2_instantiate);
    };
    ($model:ty, model_exchange) => {
        $crate::export_fmi2!(@cs $model, fmi2_instantiate_me);
        #[doc(hidden)]
        pub mod fmi2_me_exports {
            use super::*;
            use $crate::ffi as f;
            use $crate::types::*;
            type M = $model;
            $crate::export_table! {
                fmi2SetTime(c: Fmi2Component, t: Fmi2Real) -> Status = f::fmi2_set_time::<M>(c, t);
                fmi2SetContinuousStates(c: Fmi2Component, x: *const Fmi2Real, nx: usize) -> Status = f::fmi2_set_continuous_states::<M>(c, x, nx);
                fmi2EnterEventMode(c: Fmi2Component) -> Status = f::fmi2_enter_event_mode::<M>(c);
                fmi2NewDiscreteStates(c: Fmi2Component, info: *mut f::Fmi2EventInfo) -> Status = f::fmi2_new_discrete_states::<M>(c, info);
                fmi2EnterContinuousTimeMode(c: Fmi2Component) -> Status = f::fmi2_enter_continuous_time_mode::<M>(c);
                fmi2CompletedIntegratorStep(c: Fmi2Component, no_prior: Fmi2Boolean, enter_event_mode: *mut Fmi2Boolean, terminate: *mut Fmi2Boolean) -> Status =
                    f::completed_integrator_step::<M, Fmi2Boolean>(c, enter_event_mode, terminate);
                fmi2GetDerivatives(c: Fmi2Component, v: *mut Fmi2Real, n: usize) -> Status = f::fmi2_get_derivatives::<M>(c, v, n);
                fmi2GetEventIndicators(c: Fmi2Component, v: *mut Fmi2Real, n: usize) -> Status = f::fmi2_get_event_indicators::<M>(c, v, n);
                fmi2GetContinuousStates(c: Fmi2Component, v: *mut Fmi2Real, n: usize) -> Status = f::fmi2_get_continuous_states::<M>(c, v, n);
                fmi2GetNominalsOfContinuousStates(c: Fmi2Component, v: *mut Fmi2Real, n: usize) -> Status = f::fmi2_get_nominals_of_continuous_states::<M>(c, v, n);
            }
        }
    };
    (@cs $model:ty, $instantiate:ident) => {
        #[doc(hidden)]
        pub mod fmi2_exports {
            use super::*;
            use std::os::raw::{c_char, c_int};
            use $crate::ffi as f;
            use $crate::types::*;
            use $crate::variables::BaseType;
            type M = $model;

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
                f::fmi2_get_types_platform()
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const c_char {
                f::fmi2_get_version()
            }
            $crate::export_table! {
                fmi2SetDebugLogging(c: Fmi2Component, on: Fmi2Boolean, n: usize, cats: *const Fmi2String) -> Status = f::fmi2_set_debug_logging::<M>(c, on, n, cats);
                fmi2Instantiate(name: Fmi2String, ty: c_int, guid: Fmi2String, res: Fmi2String, cb: *const CallbackFunctions, visible: Fmi2Boolean, log: Fmi2Boolean) -> Fmi2Component =
                    f::$instantiate::<M>(name, ty, guid, res, cb, visible, log);
                fmi2FreeInstance(c: Fmi2Component) -> () = f::fmi2_free_instance::<M>(c);
                fmi2SetupExperiment(c: Fmi2Component, tol_def: Fmi2Boolean, tol: f64, t0: f64, stop_def: Fmi2Boolean, stop: f64) -> Status =
                    f::fmi2_setup_experiment::<M>(c, tol_def, tol, t0, stop_def, stop);
                fmi2EnterInitializationMode(c: Fmi2Component) -> Status = f::fmi2_enter_initialization_mode::<M>(c);
                fmi2ExitInitializationMode(c: Fmi2Component) -> Status = f::fmi2_exit_initialization_mode::<M>(c);
                fmi2Terminate(c: Fmi2Component) -> Status = f::fmi2_terminate::<M>(c);
                fmi2Reset(c: Fmi2Component) -> Status = f::fmi2_reset::<M>(c);
                fmi2GetReal(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut Fmi2Real) -> Status = f::get_values::<M, Fmi2Real>(c, vr, n, v, n);
                fmi2GetInteger(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut Fmi2Integer) -> Status = f::get_values::<M, Fmi2Integer>(c, vr, n, v, n);
                fmi2GetBoolean(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut Fmi2Boolean) -> Status =
                    f::get_converted::<M, bool, Fmi2Boolean>(c, vr, n, v, n, |b| (*b).into());
                fmi2GetString(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *mut Fmi2String) -> Status = f::get_strings::<M>(c, vr, n, v, n);
                fmi2SetReal(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const Fmi2Real) -> Status = f::set_values::<M, Fmi2Real>(c, vr, n, v, n);
                fmi2SetInteger(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const Fmi2Integer) -> Status = f::set_values::<M, Fmi2Integer>(c, vr, n, v, n);
                fmi2SetBoolean(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const Fmi2Boolean) -> Status =
                    f::set_converted::<M, bool, Fmi2Boolean>(c, vr, n, v, n, f::bool_of_fmi2);
                fmi2SetString(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, v: *const Fmi2String) -> Status =
                    f::set_converted::<M, String, Fmi2String>(c, vr, n, v, n, f::string_of_c);
                fmi2GetFMUstate(c: Fmi2Component, s: *mut Fmi2FmuState) -> Status = f::fmi2_get_fmu_state::<M>(c, s);
                fmi2SetFMUstate(c: Fmi2Component, s: Fmi2FmuState) -> Status = f::fmi2_set_fmu_state::<M>(c, s);
                fmi2FreeFMUstate(c: Fmi2Component, s: *mut Fmi2FmuState) -> Status = f::fmi2_free_fmu_state::<M>(c, s);
                fmi2SerializedFMUstateSize(c: Fmi2Component, s: Fmi2FmuState, size: *mut usize) -> Status = f::fmi2_serialized_fmu_state_size::<M>(c, s, size);
                fmi2SerializeFMUstate(c: Fmi2Component, s: Fmi2FmuState, b: *mut Fmi2Byte, size: usize) -> Status = f::fmi2_serialize_fmu_state::<M>(c, s, b, size);
                fmi2DeSerializeFMUstate(c: Fmi2Component, b: *const Fmi2Byte, size: usize, s: *mut Fmi2FmuState) -> Status = f::fmi2_de_serialize_fmu_state::<M>(c, b, size, s);
                fmi2GetDirectionalDerivative(c: Fmi2Component, u: *const Fmi2ValueReference, nu: usize, z: *const Fmi2ValueReference, nz: usize, dz: *const Fmi2Real, du: *mut Fmi2Real) -> Status =
                    f::fmi2_get_directional_derivative::<M>(c, u, nu, z, nz, dz, du);
                fmi2SetRealInputDerivatives(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, o: *const Fmi2Integer, v: *const Fmi2Real) -> Status =
                    f::fmi2_set_real_input_derivatives::<M>(c);
                fmi2GetRealOutputDerivatives(c: Fmi2Component, vr: *const Fmi2ValueReference, n: usize, o: *const Fmi2Integer, v: *mut Fmi2Real) -> Status =
                    f::fmi2_get_real_output_derivatives::<M>(c);
                fmi2DoStep(c: Fmi2Component, t: f64, h: f64, no_prior: Fmi2Boolean) -> Status = f::fmi2_do_step::<M>(c, t, h, no_prior);
                fmi2CancelStep(c: Fmi2Component) -> Status = f::fmi2_cancel_step::<M>(c);
                fmi2GetStatus(c: Fmi2Component, kind: c_int, v: *mut Status) -> Status =
                    f::fmi2_get_status_value::<M, Status>(c, "fmi2GetStatus", kind, BaseType::Integer, v, |_| Status::Ok);
                fmi2GetRealStatus(c: Fmi2Component, kind: c_int, v: *mut Fmi2Real) -> Status =
                    f::fmi2_get_status_value::<M, Fmi2Real>(c, "fmi2GetRealStatus", kind, BaseType::Real, v, |x| x);
                fmi2GetIntegerStatus(c: Fmi2Component, kind: c_int, v: *mut Fmi2Integer) -> Status =
                    f::fmi2_get_status_value::<M, Fmi2Integer>(c, "fmi2GetIntegerStatus", kind, BaseType::Integer, v, |_| 0);
                fmi2GetBooleanStatus(c: Fmi2Component, kind: c_int, v: *mut Fmi2Boolean) -> Status =
                    f::fmi2_get_status_value::<M, Fmi2Boolean>(c, "fmi2GetBooleanStatus", kind, BaseType::Boolean, v, |x| (x != 0.0) as Fmi2Boolean);
                fmi2GetStringStatus(c: Fmi2Component, kind: c_int, v: *mut Fmi2String) -> Status =
                    f::fmi2_get_status_value::<M, Fmi2String>(c, "fmi2GetStringStatus", kind, BaseType::String, v, |_| std::ptr::null());
            }
        }
    };
}
