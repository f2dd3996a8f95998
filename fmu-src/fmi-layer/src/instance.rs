//! One FMU instance: the state machine, argument and value checks, time keeping,
//! logging and FMUstates, in safe Rust. The C ABI in [`super::ffi`] only converts
//! pointers to slices and calls these methods.

use super::snapshot::{self, Reader, Writer};
use super::state_machine::{Call, ModelState};
use super::types::{status_kind, Fmi3LogMessageFn, LoggerFn, Status};
use super::value::Value;
use super::variables::{BaseType, Causality, LOG_CATEGORIES};
use super::{Log, Model, ModelError, ModelExchange, StepError, Variable};
use std::os::raw::c_void;

/// Relative tolerance for matching `currentCommunicationPoint` with the instance time
/// (scaled by max(1 s, |t|)); covers masters that accumulate time in floating point.
pub const TIME_MATCH_RTOL: f64 = 1e-9;

/// Where log messages go.
pub enum Sink {
    /// The importer's FMI 2 C logger and its component environment.
    C {
        callback: LoggerFn,
        env: *mut c_void,
    },
    /// The importer's FMI 3 log message callback and its instance environment.
    C3 {
        callback: Fmi3LogMessageFn,
        env: *mut c_void,
    },
    /// Kept in memory (tests).
    Capture(Vec<Captured>),
}

/// A message kept by [`Sink::Capture`].
#[derive(Clone, Debug, PartialEq)]
pub struct Captured {
    pub status: Status,
    /// Its category, one of [`LOG_CATEGORIES`].
    pub category: &'static str,
    pub message: String,
}

/// The instance's logger: category switches plus the sink. Errors and fatal errors
/// are always delivered; the other categories follow `fmi2SetDebugLogging`.
pub struct Logger {
    pub(super) sink: Sink,
    pub(super) instance_name: std::ffi::CString,
    enabled: [bool; LOG_CATEGORIES.len()],
    /// The worst status logged during the current call.
    worst: Status,
    /// An FMI 3.0 instance's logger: the instance's messages name the FMI 3 functions
    /// ([`Call::name`]).
    pub(super) fmi3: bool,
}

impl Logger {
    /// A logger; `logging_on` switches informational events on.
    pub fn new(sink: Sink, instance_name: &str, logging_on: bool) -> Logger {
        let name = std::ffi::CString::new(instance_name.replace('\0', "?")).unwrap_or_default();
        Logger {
            sink,
            instance_name: name,
            enabled: [logging_on, true, true, true, true, true],
            worst: Status::Ok,
            fmi3: false,
        }
    }

    /// The index in [`LOG_CATEGORIES`] of a message with `status`.
    fn category_index(status: Status) -> usize {
        match status {
            Status::Ok | Status::Pending => 0,
            Status::Warning => 2,
            Status::Discard => 3,
            Status::Error => 4,
            Status::Fatal => 5,
        }
    }

    /// The index in [`LOG_CATEGORIES`] of notices.
    const NOTICES: usize = 1;

    /// Log a message (the category follows from the status).
    pub fn log(&mut self, status: Status, message: &str) {
        self.worst = self.worst.worst(status);
        let i = Self::category_index(status);
        if self.enabled[i] || status >= Status::Error {
            let category = LOG_CATEGORIES[i].0;
            self.emit(status, category, message);
        }
    }

    /// Messages kept by a capturing logger (tests).
    pub fn captured(&self) -> &[Captured] {
        match &self.sink {
            Sink::Capture(v) => v,
            Sink::C { .. } | Sink::C3 { .. } => &[],
        }
    }

    fn emit_captured(&mut self, status: Status, category: &'static str, message: &str) -> bool {
        if let Sink::Capture(v) = &mut self.sink {
            v.push(Captured {
                status,
                category,
                message: message.to_string(),
            });
            true
        } else {
            false
        }
    }

    /// Deliver one message to the sink.
    fn emit(&mut self, status: Status, category: &'static str, message: &str) {
        if !self.emit_captured(status, category, message) {
            self.emit_c(status, category, message);
        }
    }

    /// Switch categories (`fmi2SetDebugLogging`). Unknown names (other tools'
    /// categories such as `logAll`) are skipped and returned, for a warning.
    fn set_categories(&mut self, on: bool, categories: &[String]) -> Vec<String> {
        if categories.is_empty() {
            self.enabled = [on; LOG_CATEGORIES.len()];
            return Vec::new();
        }
        let mut unknown = Vec::new();
        for c in categories {
            match LOG_CATEGORIES.iter().position(|(n, _)| n == c) {
                Some(i) => self.enabled[i] = on,
                None => unknown.push(c.clone()),
            }
        }
        unknown
    }
}

impl Log for Logger {
    fn log(&mut self, status: Status, message: &str) {
        Logger::log(self, status, message)
    }

    /// Status OK in the category `logNotices` (on unless the importer switches it
    /// off): the call's status stays OK.
    fn notice(&mut self, message: &str) {
        if self.enabled[Self::NOTICES] {
            let category = LOG_CATEGORIES[Self::NOTICES].0;
            self.emit(Status::Ok, category, message);
        }
    }
}

/// Everything of the layer that an FMUstate must carry besides the model.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Clock {
    state: ModelState,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    last_successful_time: f64,
    terminated: bool,
    init_dirty: bool,
}

impl Clock {
    fn new() -> Clock {
        Clock {
            state: ModelState::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            terminated: false,
            init_dirty: true,
        }
    }
    fn save(&self, w: &mut Writer) {
        w.u8(self.state.code());
        w.f64(self.time);
        w.f64(self.start_time);
        w.bool(self.stop_time.is_some());
        w.f64(self.stop_time.unwrap_or(0.0));
        w.f64(self.last_successful_time);
        w.bool(self.terminated);
        w.bool(self.init_dirty);
    }
    fn load(r: &mut Reader) -> Result<Clock, ModelError> {
        let code = r.u8()?;
        let state = ModelState::from_code(code).ok_or(ModelError::CorruptState(format!(
            "invalid state code {code}"
        )))?;
        if matches!(state, ModelState::Error | ModelState::Fatal) {
            return Err(ModelError::CorruptState(format!(
                "a state saved in {} cannot be restored",
                state.name()
            )));
        }
        let time = r.f64()?;
        let start_time = r.f64()?;
        let has_stop = r.bool()?;
        let stop = r.f64()?;
        let c = Clock {
            state,
            time,
            start_time,
            stop_time: has_stop.then_some(stop),
            last_successful_time: r.f64()?,
            terminated: r.bool()?,
            init_dirty: r.bool()?,
        };
        if ![c.time, c.start_time, stop, c.last_successful_time]
            .iter()
            .all(|x| x.is_finite())
        {
            return Err(ModelError::CorruptState(
                "non-finite time in FMUstate".into(),
            ));
        }
        Ok(c)
    }
}

/// A deep copy of an instance's state (`fmi2FMUstate`).
#[derive(Clone)]
pub struct Snapshot<M: Model> {
    clock: Clock,
    model: M,
}

/// One FMU instance.
pub struct Instance<M: Model> {
    pub(super) logger: Logger,
    /// Copy of the resource location the importer passed.
    pub resource_location: Option<String>,
    clock: Clock,
    model: M,
    /// The model as instantiated: `fmi2Reset` returns to it exactly.
    pristine: M,
    /// The model's variable table (vr = index).
    vars: Vec<Variable<M::Binding>>,
    guid: String,
    /// Buffers behind the pointers handed out by `fmi2GetString`.
    pub(super) string_buffers: Vec<std::ffi::CString>,
    /// Addresses of the FMUstates this instance handed out and not yet freed.
    pub(super) live_states: std::collections::HashSet<usize>,
    /// Per value reference: an input is outside its range and was clamped (its one
    /// warning per excursion has been logged).
    excursion: Vec<bool>,
    /// A Model Exchange instance (else Co-Simulation).
    model_exchange: bool,
}

impl<M: Model> Instance<M> {
    /// The GUID of this instance's description (its table as instantiated, with
    /// the fingerprint of what it loaded: [`super::guid_of`]).
    pub fn guid(&self) -> &str {
        &self.guid
    }

    /// What the model loaded at instantiation ([`Model::loaded`]).
    pub fn loaded(&self) -> Option<super::Loaded> {
        self.model.loaded()
    }

    /// Create an instance; the error (already logged) makes Instantiate return NULL.
    ///
    /// `model_exchange`: for a Model Exchange instance, the model's preparation
    /// ([`ModelExchange::use_model_exchange`]); `None` = Co-Simulation.
    pub fn new(
        mut logger: Logger,
        resource_location: Option<String>,
        resources: Option<&std::path::Path>,
        model_exchange: Option<fn(&mut M)>,
    ) -> Result<Instance<M>, Logger> {
        match M::instantiate(resources, &mut logger) {
            Ok(mut model) => {
                if let Some(prepare) = model_exchange {
                    prepare(&mut model);
                }
                logger.worst = Status::Ok;
                let vars = model.table();
                let guid = super::guid_of(&model);
                Ok(Instance {
                    logger,
                    resource_location,
                    clock: Clock::new(),
                    pristine: model.clone(),
                    model,
                    guid,
                    string_buffers: Vec::new(),
                    live_states: Default::default(),
                    excursion: vec![false; vars.len()],
                    vars,
                    model_exchange: model_exchange.is_some(),
                })
            }
            Err(e) => {
                let f = Call::Instantiate.name(logger.fmi3);
                logger.log(Status::Error, &format!("{f}: {e}"));
                Err(logger)
            }
        }
    }

    /// Make this an FMI 3.0 instance (right after [`Instance::new`]): Get is allowed in
    /// Instantiated (the start values), `time` can be read, a discarded step leaves
    /// the instance in step mode at the last successful time, messages name the FMI 3
    /// functions.
    pub fn use_fmi3(&mut self) {
        self.logger.fmi3 = true;
    }

    /// Whether this is an FMI 3.0 instance.
    pub fn is_fmi3(&self) -> bool {
        self.logger.fmi3
    }

    /// The name of `call` in this instance's standard (FMI 2.0 or 3.0).
    pub fn name(&self, call: Call) -> &'static str {
        call.name(self.logger.fmi3)
    }

    /// Whether this is a Model Exchange instance.
    pub fn is_model_exchange(&self) -> bool {
        self.model_exchange
    }

    /// The last successful time of the last step [s].
    pub fn last_successful_time(&self) -> f64 {
        self.clock.last_successful_time
    }

    /// The current state of the state machine.
    pub fn state(&self) -> ModelState {
        self.clock.state
    }

    /// The instance time [s].
    pub fn time(&self) -> f64 {
        self.clock.time
    }

    /// The model (read-only).
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The messages of a capturing logger ([`Sink::Capture`]; tests).
    pub fn captured(&self) -> &[Captured] {
        self.logger.captured()
    }

    /// Log a message.
    pub fn log(&mut self, status: Status, message: &str) {
        self.logger.log(status, message);
    }

    /// Log an error, enter the Error state, return fmi2Error.
    pub fn fail(&mut self, function: &str, message: &str) -> Status {
        self.logger
            .log(Status::Error, &format!("{function}: {message}"));
        if self.clock.state != ModelState::Fatal {
            self.clock.state = ModelState::Error;
        }
        Status::Error
    }

    /// [`Instance::fail`] with the message of `call`'s function.
    pub fn fail_in(&mut self, call: Call, message: &str) -> Status {
        self.fail(self.name(call), message)
    }

    /// Log a fatal error (e.g. a caught panic) and enter the Fatal state.
    pub fn fatal(&mut self, function: &str, message: &str) -> Status {
        self.logger
            .log(Status::Fatal, &format!("{function}: {message}"));
        self.clock.state = ModelState::Fatal;
        Status::Fatal
    }

    /// Start of every call: check the state; on an illegal call log
    /// `fmi2X: illegal call in state Y` and fail. Ok: the function's name, for its
    /// messages.
    pub fn begin(&mut self, call: Call) -> Result<&'static str, Status> {
        let function = self.name(call);
        self.begin_named(call, function).map(|()| function)
    }

    /// [`Instance::begin`] for a function that names itself (those the layer only
    /// refuses, and the `fmi2Get*Status` family).
    pub fn begin_named(&mut self, call: Call, function: &str) -> Result<(), Status> {
        self.logger.worst = Status::Ok;
        if call.is_allowed_in(self.clock.state)
            || (self.logger.fmi3 && call.is_allowed_in_fmi3(self.clock.state))
        {
            Ok(())
        } else if self.clock.state == ModelState::Fatal {
            self.logger.log(
                Status::Error,
                &format!("{function}: illegal call in state Fatal"),
            );
            Err(Status::Error)
        } else {
            let msg = format!("illegal call in state {}", self.clock.state.name());
            Err(self.fail(function, &msg))
        }
    }

    /// End of a successful call: the worst status logged during it.
    fn done(&self) -> Status {
        self.logger.worst.min(Status::Warning)
    }

    /// `fmi2SetDebugLogging`.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Status {
        let f = match self.begin(Call::SetDebugLogging) {
            Ok(f) => f,
            Err(s) => return s,
        };
        let unknown = self.logger.set_categories(on, categories);
        if !unknown.is_empty() {
            let known: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
            self.logger.notice(&format!(
                "{f}: unknown log categories {unknown:?} ignored (known: {known:?})"
            ));
        }
        self.done()
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        let f = match self.begin(Call::SetupExperiment) {
            Ok(f) => f,
            Err(s) => return s,
        };
        if !start.is_finite() {
            return self.fail(f, &format!("startTime {start} is not finite"));
        }
        if let Some(t) = stop {
            if !(t.is_finite() && t >= start) {
                return self.fail(
                    f,
                    &format!("stopTime {t} must be finite and >= startTime {start}"),
                );
            }
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return self.fail(f, &format!("tolerance {tol} must be finite and > 0"));
            }
        }
        if let Err(e) = self.model_setup(tolerance) {
            return self.fail(f, &e.to_string());
        }
        self.clock.start_time = start;
        self.clock.time = start;
        self.clock.last_successful_time = start;
        self.clock.stop_time = stop;
        self.done()
    }

    fn model_setup(&mut self, tolerance: Option<f64>) -> Result<(), ModelError> {
        match tolerance {
            Some(tol) => self.model.set_experiment_tolerance(tol, &mut self.logger),
            None => Ok(()),
        }
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.begin(Call::EnterInitializationMode) {
            return s;
        }
        self.clock.state = ModelState::InitializationMode;
        self.done()
    }

    /// Run the model's initialization if a Set happened since the last one.
    fn ensure_initialized(&mut self, function: &str) -> Result<(), Status> {
        if self.clock.init_dirty {
            if let Err(e) = self
                .model
                .initialize(self.clock.start_time, &mut self.logger)
            {
                return Err(self.fail(function, &format!("initialization failed: {e}")));
            }
            self.clock.init_dirty = false;
        }
        Ok(())
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Status {
        let f = match self.begin(Call::ExitInitializationMode) {
            Ok(f) => f,
            Err(s) => return s,
        };
        if let Err(s) = self.ensure_initialized(f) {
            return s;
        }
        self.clock.state = if self.model_exchange {
            ModelState::EventMode
        } else {
            ModelState::StepComplete
        };
        self.log(
            Status::Ok,
            &format!("{f}: initialized at t = {} s", self.clock.time),
        );
        self.done()
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.begin(Call::Terminate) {
            return s;
        }
        self.clock.state = ModelState::Terminated;
        self.done()
    }

    /// `fmi2Reset`: back to Instantiated with the start values, exactly.
    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.begin(Call::Reset) {
            return s;
        }
        self.model = self.pristine.clone();
        self.clock = Clock::new();
        self.excursion.fill(false);
        self.done()
    }

    /// Look up a value reference of the expected base type.
    fn variable(
        &mut self,
        function: &str,
        vr: u32,
        ty: BaseType,
    ) -> Result<Variable<M::Binding>, Status> {
        match self.vars.get(vr as usize).copied() {
            Some(v) if v.base_type() == ty => Ok(v),
            Some(v) => Err(self.fail(
                function,
                &format!(
                    "value reference {vr} is {} {}, not a {}",
                    v.base_type().name(),
                    v.name,
                    ty.name()
                ),
            )),
            None => Err(self.fail(function, &format!("unknown value reference {vr}"))),
        }
    }

    /// Common part of every Get/Set: the state, and as many values as value references.
    fn begin_values(
        &mut self,
        call: Call,
        function: &str,
        n_vr: usize,
        n_values: usize,
    ) -> Result<(), Status> {
        self.begin_named(call, function)?;
        if n_vr != n_values {
            let msg = format!(
                "{n_vr} value references but {n_values} values (every variable is a scalar)"
            );
            return Err(self.fail(function, &msg));
        }
        Ok(())
    }

    /// `fmi2Get{Real,Integer,Boolean,String}` / `fmi3Get{Float64,Int32,Boolean,String}`:
    /// the values of `vrs` into `out`. In InitializationMode the model is initialized
    /// first if a Set happened since; in Instantiated (FMI 3 only) the start values are
    /// returned; an FMI 3 instance also reads `time` ([`super::FMI3_TIME_VALUE_REFERENCE`]).
    pub fn get<T: Value>(&mut self, vrs: &[u32], out: &mut [T]) -> Status {
        let f = self.name(Call::GetVariable(T::BASE));
        if let Err(s) = self.begin_values(Call::GetVariable(T::BASE), f, vrs.len(), out.len()) {
            return s;
        }
        let before_init = self.clock.state == ModelState::Instantiated;
        if self.clock.state == ModelState::InitializationMode {
            if let Err(s) = self.ensure_initialized(f) {
                return s;
            }
        }
        for (&vr, o) in vrs.iter().zip(out.iter_mut()) {
            if self.logger.fmi3 && vr == super::FMI3_TIME_VALUE_REFERENCE {
                if let Some(t) = T::from_time(self.clock.time) {
                    *o = t;
                    continue;
                }
            }
            let v = match self.variable(f, vr, T::BASE) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if before_init && !v.has_start() {
                let msg = format!(
                    "{} (vr {vr}) has no start value: it is known after initialization",
                    v.name
                );
                return self.fail(f, &msg);
            }
            *o = T::get(&self.model, v.binding);
            if !o.is_valid() {
                let msg = format!("vr {vr} evaluated to {o}; the model state is invalid");
                return self.fail(f, &msg);
            }
        }
        self.done()
    }

    /// The status to return after a successful Get/Set.
    pub fn status(&self) -> Status {
        self.done()
    }

    /// `fmi2Set{Real,Integer,Boolean,String}` / `fmi3Set{Float64,Int32,Boolean,String}`:
    /// the state, type, causality and variability of every value reference are checked
    /// before anything is set; each value is checked by [`Value::admit`] (NaN/inf
    /// refused, out-of-range inputs clamped with one warning per excursion, out-of-range
    /// parameters refused, strings outside the allowed list refused).
    pub fn set<T: Value>(&mut self, vrs: &[u32], values: &[T]) -> Status {
        let f = self.name(Call::SetVariable(T::BASE));
        if let Err(s) = self.begin_values(Call::SetVariable(T::BASE), f, vrs.len(), values.len()) {
            return s;
        }
        let before_exit = matches!(
            self.clock.state,
            ModelState::Instantiated | ModelState::InitializationMode
        );
        for &vr in vrs {
            if self.logger.fmi3 && vr == super::FMI3_TIME_VALUE_REFERENCE {
                return self.fail(
                    f,
                    &format!("time (vr {vr}) is the independent variable: it cannot be set"),
                );
            }
            let v = match self.variable(f, vr, T::BASE) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if !v.settable(before_exit) {
                let why = match v.causality {
                    Causality::Parameter => "a fixed parameter cannot be set after initialization",
                    _ => "only inputs and parameters can be set",
                };
                return self.fail(f, &format!("{} (vr {vr}): {why}", v.name));
            }
        }
        if before_exit {
            self.clock.init_dirty = true;
        }
        for (&vr, x) in vrs.iter().zip(values) {
            let v = self.vars[vr as usize];
            let admitted = match T::admit(x, &v) {
                Ok(a) => a,
                Err(e) => return self.fail(f, &e),
            };
            match admitted.outside {
                Some(outside) if v.causality == Causality::Input => {
                    if !self.excursion[vr as usize] {
                        self.excursion[vr as usize] = true;
                        let msg = format!(
                            "{f}: {outside}; clamped to {} (further values outside the range \
                             are clamped without a notice until one is inside it again)",
                            admitted.value
                        );
                        self.logger.notice(&msg);
                    }
                }
                Some(outside) => return self.fail(f, &outside),
                None => self.excursion[vr as usize] = false,
            }
            if let Err(e) = T::set(
                &mut self.model,
                v.binding,
                &admitted.value,
                &mut self.logger,
            ) {
                return self.fail(f, &format!("{}: {e}", v.name));
            }
        }
        self.done()
    }

    /// `fmi2DoStep`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        let f = match self.begin(Call::DoStep) {
            Ok(f) => f,
            Err(s) => return s,
        };
        let now = self.clock.time;
        let eps = TIME_MATCH_RTOL * now.abs().max(1.0);
        if !t.is_finite() || (t - now).abs() > eps {
            return self.fail(
                f,
                &format!("currentCommunicationPoint = {t} s, but the instance is at t = {now} s"),
            );
        }
        if !(h.is_finite() && h > 0.0) {
            return self.fail(
                f,
                &format!("communicationStepSize = {h} s must be finite and > 0"),
            );
        }
        if let Some(stop) = self.clock.stop_time {
            if t + h > stop + eps {
                return self.fail(
                    f,
                    &format!("step to {} s passes the stop time {stop} s", t + h),
                );
            }
        }
        match self.model.do_step(t, h, &mut self.logger) {
            Ok(()) => {
                self.clock.time = t + h;
                self.clock.last_successful_time = self.clock.time;
                self.done()
            }
            Err(StepError::Discard {
                last_successful_time,
                message,
            }) => {
                self.clock.time = last_successful_time;
                self.clock.last_successful_time = last_successful_time;
                // FMI 3.0: a discarded step leaves the FMU where it was (at the last
                // successful time) and the importer may retry; FMI 2.0: StepFailed.
                if !self.logger.fmi3 {
                    self.clock.state = ModelState::StepFailed;
                }
                self.log(Status::Discard, &format!("{f}: {message}"));
                Status::Discard
            }
            Err(StepError::Error(e)) => self.fail(f, &e.to_string()),
        }
    }

    /// The `fmi2Get*Status` family: (status, value). Unavailable kinds give fmi2Discard
    /// with a log line, as the standard prescribes.
    pub fn status_query(&mut self, function: &str, kind: i32, want: BaseType) -> (Status, f64) {
        if let Err(s) = self.begin_named(Call::GetStatus, function) {
            return (s, 0.0);
        }
        match (kind, want) {
            (status_kind::LAST_SUCCESSFUL_TIME, BaseType::Real) => {
                (Status::Ok, self.clock.last_successful_time)
            }
            (status_kind::TERMINATED, BaseType::Boolean) => {
                (Status::Ok, f64::from(u8::from(self.clock.terminated)))
            }
            _ => {
                let msg = format!(
                    "{function}: status kind {kind} is not available (no asynchronous steps)"
                );
                self.log(Status::Discard, &msg);
                (Status::Discard, 0.0)
            }
        }
    }

    /// `fmi2GetFMUstate`: a deep copy.
    pub fn snapshot(&mut self) -> Result<Snapshot<M>, Status> {
        self.begin(Call::GetFmuState)?;
        Ok(Snapshot {
            clock: self.clock,
            model: self.model.clone(),
        })
    }

    /// `fmi2SetFMUstate`.
    pub fn restore(&mut self, s: &Snapshot<M>) -> Status {
        let f = match self.begin(Call::SetFmuState) {
            Ok(f) => f,
            Err(st) => return st,
        };
        if !s.clock.state.belongs_to(self.model_exchange) {
            return self.fail(f, &self.wrong_interface(s.clock.state));
        }
        self.clock = s.clock;
        self.model = s.model.clone();
        self.done()
    }

    /// `fmi2SerializeFMUstate` bytes of a snapshot.
    pub fn serialize(&self, s: &Snapshot<M>) -> Vec<u8> {
        let mut w = Writer::new();
        s.clock.save(&mut w);
        s.model.save(&mut w);
        snapshot::frame(&self.guid, M::STATE_VERSION, &w.into_bytes())
    }

    /// `fmi2DeSerializeFMUstate`: check the bytes and build a snapshot.
    pub fn deserialize(&mut self, bytes: &[u8]) -> Result<Snapshot<M>, Status> {
        let f = self.begin(Call::DeSerializeFmuState)?;
        let parsed = snapshot::unframe(&self.guid, M::STATE_VERSION, bytes).and_then(|payload| {
            let mut r = Reader::new(payload);
            let clock = Clock::load(&mut r)?;
            if !clock.state.belongs_to(self.model_exchange) {
                return Err(ModelError::CorruptState(self.wrong_interface(clock.state)));
            }
            let mut model = self.pristine.clone();
            model.load(&mut r)?;
            r.finish()?;
            Ok(Snapshot { clock, model })
        });
        parsed.map_err(|e| self.fail(f, &e.to_string()))
    }

    fn wrong_interface(&self, state: ModelState) -> String {
        let this = if self.model_exchange {
            "Model Exchange"
        } else {
            "Co-Simulation"
        };
        format!(
            "the FMUstate was saved in state {} of the other interface; this is a {this} instance",
            state.name()
        )
    }

    /// `fmi2GetDirectionalDerivative`: `out = ∂(unknowns)/∂(knowns) · seed`.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        let f = match self.begin(Call::GetDirectionalDerivative) {
            Ok(f) => f,
            Err(s) => return s,
        };
        if !M::info().capabilities.directional_derivative {
            return self.fail(f, "not supported: providesDirectionalDerivative is false");
        }
        if seed.len() != knowns.len() || out.len() != unknowns.len() {
            return self.fail(f, "value references and values differ in length");
        }
        let me = M::model_exchange();
        let is = |name: &str, derivative: bool| {
            me.is_some_and(|m| {
                m.states.iter().any(|s| {
                    if derivative {
                        s.derivative == name
                    } else {
                        s.state == name
                    }
                })
            })
        };
        let mut u = Vec::with_capacity(unknowns.len());
        for &vr in unknowns {
            let v = match self.variable(f, vr, BaseType::Real) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if !(v.causality == Causality::Output || is(v.name, false) || is(v.name, true)) {
                let msg = format!("{} (vr {vr}) is not an output, state or derivative", v.name);
                return self.fail(f, &msg);
            }
            u.push(v.binding);
        }
        let mut k = Vec::with_capacity(knowns.len());
        for (&vr, &dv) in knowns.iter().zip(seed) {
            let v = match self.variable(f, vr, BaseType::Real) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if !(v.causality == Causality::Input || is(v.name, false)) {
                let msg = format!("{} (vr {vr}) is not an input or state", v.name);
                return self.fail(f, &msg);
            }
            if !dv.is_finite() {
                return self.fail(f, &format!("seed of {} is {dv}", v.name));
            }
            k.push(v.binding);
        }
        if self.clock.state == ModelState::InitializationMode {
            if let Err(s) = self.ensure_initialized(f) {
                return s;
            }
        }
        if let Err(e) = self.model.directional_derivative(&u, &k, seed, out) {
            return self.fail(f, &e.to_string());
        }
        if let Some(i) = out.iter().position(|x| !x.is_finite()) {
            let msg = format!(
                "the derivative of vr {} evaluated to {}",
                unknowns[i], out[i]
            );
            return self.fail(f, &msg);
        }
        self.done()
    }

    /// `fmi3GetAdjointDerivative`: `out = (∂(unknowns)/∂(knowns))ᵀ · seed`, one
    /// column of the Jacobian per known from [`Model::directional_derivative`] (the
    /// same exact derivatives as `fmi3GetDirectionalDerivative`).
    pub fn get_adjoint_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        let refused = if seed.len() != unknowns.len() || out.len() != knowns.len() {
            Some("nSeed must be nUnknowns and nSensitivity nKnowns".to_string())
        } else {
            let bad = seed.iter().position(|x| !x.is_finite());
            bad.map(|i| format!("seed[{i}] is {}", seed[i]))
        };
        if let Some(why) = refused {
            return match self.begin(Call::GetAdjointDerivative) {
                Ok(f) => self.fail(f, &why),
                Err(s) => s,
            };
        }
        let mut column = vec![0.0; unknowns.len()];
        let mut status = Status::Ok;
        for (o, &k) in out.iter_mut().zip(knowns) {
            let s = self.get_directional_derivative(unknowns, &[k], &[1.0], &mut column);
            if s > Status::Warning {
                return s;
            }
            status = status.worst(s);
            *o = column.iter().zip(seed).map(|(j, v)| j * v).sum();
        }
        status
    }

    /// Get or Set of a value type the model has no variables of (FMI 3's Float32,
    /// Int8 … UInt64, Binary): nothing to do for no value references, else fmi3Error.
    pub fn no_variables_of_type(
        &mut self,
        call: Call,
        function: &str,
        n_vr: usize,
        n_values: usize,
    ) -> Status {
        if let Err(s) = self.begin_values(call, function, n_vr, n_values) {
            return s;
        }
        if n_vr == 0 {
            return self.done();
        }
        let ty = function
            .trim_start_matches("fmi3Get")
            .trim_start_matches("fmi3Set");
        self.fail(function, &format!("this FMU has no {ty} variables"))
    }

    /// Refuse a function the FMU does not provide.
    pub fn unsupported(&mut self, call: Call, function: &str, why: &str) -> Status {
        if let Err(s) = self.begin_named(call, function) {
            return s;
        }
        self.fail(function, &format!("not supported: {why}"))
    }
}

/// What fmi2NewDiscreteStates reports (`fmi2EventInfo`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventInfo {
    pub new_discrete_states_needed: bool,
    pub terminate_simulation: bool,
    pub nominals_of_continuous_states_changed: bool,
    pub values_of_continuous_states_changed: bool,
    pub next_event_time: Option<f64>,
}

/// The Model Exchange functions.
impl<M: ModelExchange> Instance<M> {
    /// Number of continuous states.
    pub fn n_states(&self) -> usize {
        M::model_exchange().map_or(0, |m| m.states.len())
    }

    /// Number of event indicators.
    pub fn n_event_indicators(&self) -> usize {
        M::model_exchange().map_or(0, |m| m.event_indicators)
    }

    /// Common start of the array calls: the state and the array's length.
    fn begin_array(
        &mut self,
        call: Call,
        what: &str,
        n: usize,
        expected: usize,
    ) -> Result<&'static str, Status> {
        let function = self.begin(call)?;
        if n != expected {
            let msg = format!("{what} has {n} elements; this model has {expected}");
            return Err(self.fail(function, &msg));
        }
        Ok(function)
    }

    /// A computed array must be finite.
    fn check_finite(&mut self, function: &str, what: &str, v: &[f64]) -> Status {
        match v.iter().position(|x| !x.is_finite()) {
            Some(i) => {
                let name = self.state_name(i);
                let msg = format!(
                    "{what}[{i}] ({name}) evaluated to {}; the model state is invalid",
                    v[i]
                );
                self.fail(function, &msg)
            }
            None => self.done(),
        }
    }

    fn state_name(&self, i: usize) -> &'static str {
        M::model_exchange()
            .and_then(|m| m.states.get(i))
            .map_or("?", |s| s.state)
    }

    /// `fmi2SetTime`.
    pub fn set_time(&mut self, t: f64) -> Status {
        let f = match self.begin(Call::SetTime) {
            Ok(f) => f,
            Err(s) => return s,
        };
        if !t.is_finite() {
            return self.fail(f, &format!("time {t} is not finite"));
        }
        self.clock.time = t;
        self.clock.last_successful_time = t;
        self.model.set_time(t);
        self.done()
    }

    /// `fmi2SetContinuousStates`: NaN/inf refused (nothing is set).
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        let n = self.n_states();
        let f = match self.begin_array(Call::SetContinuousStates, "x", x.len(), n) {
            Ok(f) => f,
            Err(s) => return s,
        };
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            let msg = format!("x[{i}] ({}) = {} is not finite", self.state_name(i), x[i]);
            return self.fail(f, &msg);
        }
        match self.model.set_continuous_states(x, &mut self.logger) {
            Ok(()) => self.done(),
            Err(e) => self.fail(f, &e.to_string()),
        }
    }

    /// `fmi2GetContinuousStates`.
    pub fn get_continuous_states(&mut self, out: &mut [f64]) -> Status {
        let n = self.n_states();
        let f = match self.begin_array(Call::GetContinuousStates, "x", out.len(), n) {
            Ok(f) => f,
            Err(s) => return s,
        };
        self.model.continuous_states(out);
        self.check_finite(f, "x", out)
    }

    /// `fmi2GetDerivatives`.
    pub fn get_derivatives(&mut self, out: &mut [f64]) -> Status {
        let n = self.n_states();
        let f = match self.begin_array(Call::GetDerivatives, "derivatives", out.len(), n) {
            Ok(f) => f,
            Err(s) => return s,
        };
        self.model.derivatives(out);
        self.check_finite(f, "derivatives", out)
    }

    /// `fmi2GetNominalsOfContinuousStates`.
    pub fn get_nominals(&mut self, out: &mut [f64]) -> Status {
        let n = self.n_states();
        let call = Call::GetNominalsOfContinuousStates;
        let f = match self.begin_array(call, "x_nominal", out.len(), n) {
            Ok(f) => f,
            Err(s) => return s,
        };
        self.model.nominals(out);
        if let Some(i) = out.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
            let msg = format!("nominal of {} is {}", self.state_name(i), out[i]);
            return self.fail(f, &msg);
        }
        self.done()
    }

    /// `fmi2GetEventIndicators`.
    pub fn get_event_indicators(&mut self, out: &mut [f64]) -> Status {
        let n = self.n_event_indicators();
        let call = Call::GetEventIndicators;
        let f = match self.begin_array(call, "eventIndicators", out.len(), n) {
            Ok(f) => f,
            Err(s) => return s,
        };
        self.model.event_indicators(out);
        if let Some(i) = out.iter().position(|v| !v.is_finite()) {
            return self.fail(f, &format!("event indicator {i} evaluated to {}", out[i]));
        }
        self.done()
    }

    /// `fmi2EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> Status {
        if let Err(s) = self.begin(Call::EnterEventMode) {
            return s;
        }
        self.clock.state = ModelState::EventMode;
        self.done()
    }

    /// `fmi2NewDiscreteStates`: the model has no discrete states and no time events,
    /// so one call ends the event iteration.
    pub fn new_discrete_states(&mut self) -> Result<EventInfo, Status> {
        self.begin(Call::NewDiscreteStates)?;
        Ok(EventInfo::default())
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Status {
        if let Err(s) = self.begin(Call::EnterContinuousTimeMode) {
            return s;
        }
        self.clock.state = ModelState::ContinuousTimeMode;
        self.done()
    }

    /// `fmi2CompletedIntegratorStep`: (status, enterEventMode, terminateSimulation).
    pub fn completed_integrator_step(&mut self) -> (Status, bool, bool) {
        let f = match self.begin(Call::CompletedIntegratorStep) {
            Ok(f) => f,
            Err(s) => return (s, false, false),
        };
        if let Err(e) = self.model.completed_integrator_step(&mut self.logger) {
            return (self.fail(f, &e.to_string()), false, false);
        }
        (self.done(), false, false)
    }
}
