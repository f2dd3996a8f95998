//! A generic FMI layer: FMI 2.0 and FMI 3.0 from one binary, Co-Simulation, and Model
//! Exchange in the same FMU for models that opt in.
//!
//! It knows nothing about engines. A model implements [`Model`] (its variable table,
//! value access, initialization, a step, and its state bytes); `export_fmi2!(Type)`
//! then generates the 34 C functions of FMI 2.0 Co-Simulation for it and
//! `export_fmi3!(Type)` the 75 of `fmi3Functions.h` (what is not provided refuses with
//! fmi3Error, or NULL from instantiation). A model that also implements
//! [`ModelExchange`] (states, derivatives, nominals, event indicators) and declares its
//! states in [`Model::model_exchange`] is exported with `export_fmi2!(Type,
//! model_exchange)` and `export_fmi3!(Type, model_exchange)`: the 10 FMI 2 Model
//! Exchange functions are added and both versions instantiate Model Exchange. Both
//! ABIs share one instance core ([`instance`]), one state machine and one FMUstate
//! format; an FMI 3 instance differs only where the standard does (Get in
//! Instantiated, `time`, a discarded step, the out-arguments). The layer does all the
//! checking: pointers, the state machine, value references, types, causality, lengths
//! (FMI 3's `nValues`), NaN/inf and min/max, the communication point, FMUstates,
//! logging, and panics (caught at every entry point and turned into a fatal status).
//!
//! - [`types`]: the C types.
//! - [`error`]: [`ModelError`], why a model refused a call.
//! - [`state_machine`]: which call is legal in which state.
//! - [`variables`]: the variable table and the modelDescription.xml generated from it.
//! - [`value`]: the Get/Set value types, the checks written once.
//! - [`snapshot`]: the serialized FMUstate format.
//! - [`instance`]: one instance's logic, in safe Rust.
//! - [`documentation`]: the FMU's `documentation/index.html` from the same table.
//! - [`ffi`]: the C ABIs (the only `unsafe` code of the crate), `export_fmi2!`, and
//!   [`ffi::fmi3`] with `export_fmi3!`.
//!
//! The modules import one way, in the groups of `mod` declarations below, lowest
//! first: from the C types and [`error`] up to [`ffi`]. Each names only modules of lower
//! groups (and the items of this file: [`Model`], [`Log`], ...); the workspace's
//! `tests/tests/module_layers.rs` fails on a reference upwards.

pub mod error;
pub mod types;

pub mod snapshot;

pub mod variables;

pub mod state_machine;
pub mod terminals;
pub mod value;

pub mod documentation;
pub mod fmi3_description;
pub mod instance;

pub mod ffi;

pub use error::ModelError;
pub use snapshot::{Reader, Writer};
pub use types::Status;
pub use variables::units;
pub use variables::{
    BaseType, Capabilities, Causality, ContinuousState, Initial, Kind, ModelExchangeInfo,
    ModelInfo, RealRow, UnitDefinition, Variability, Variable,
};

use std::path::Path;

/// Where a model sends messages. Warnings and errors decide the status the
/// FMI call returns (the worst status logged during a call is returned).
pub trait Log {
    /// Log `message` with `status` (OK = an informational event).
    fn log(&mut self, status: Status, message: &str);

    /// A notice: something the user should see but that needs no action, such as an
    /// input clamped to its declared range or the operating point outside the
    /// validated envelope. FMI 2.0.4 §2.1.3 and FMI 3.0 §2.2.3 reserve fmi2Warning /
    /// fmi3Warning for "things are not quite right" ("for production environments
    /// warnings should be treated like errors"), and a logger message "with status =
    /// fmi2OK is a pure information message": so a notice is logged with status OK
    /// (the FMU's logger: in the category `logNotices`) and leaves the call's status
    /// OK, and importers that stop at any status but OK run on.
    fn notice(&mut self, message: &str) {
        self.log(Status::Ok, message)
    }
}

/// Why a step did not complete.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// The step could only be computed up to `last_successful_time` [s]; the model
    /// state is there. Returned to the importer as fmi2Discard.
    Discard {
        last_successful_time: f64,
        message: String,
    },
    /// The model cannot continue (fmi2Error).
    Error(ModelError),
}

/// A model behind the FMI layer.
///
/// The layer guarantees that every `get_*`/`set_*` call has a binding of the matching
/// base type, that `set_*` is legal for the variable in the current state, and that
/// Real values are finite and inside [min, max] (inputs clamped with a notice,
/// parameters refused).
pub trait Model: Clone + Sized + 'static {
    /// The model's handle for one variable (an enum, usually).
    type Binding: Copy + std::fmt::Debug + 'static;

    /// Version of the payload that [`Model::save`] writes; bump it whenever its
    /// layout changes, so states of an older build are refused with a clear message.
    const STATE_VERSION: u32;

    /// Whether the model reads files from the FMU's `resources/` folder. When it does
    /// not (and so ships none), a resource location that is no folder is not worth
    /// the warning fmi2Instantiate gives otherwise.
    const USES_RESOURCES: bool = true;

    /// Model-level facts (identifier, name, default experiment, capabilities).
    fn info() -> &'static ModelInfo;
    /// The model's own part of `documentation/index.html`: an HTML fragment (what the
    /// model is, its valid range, how to use it). The layer adds the variable table.
    fn documentation() -> &'static str {
        ""
    }
    /// Build the variable table; `vr` = index. Called once per instance (and by the
    /// description generator). Deliberately not cached in a static: masters load and
    /// unload the library many times, and a static's heap memory is never freed.
    fn variables() -> Vec<Variable<Self::Binding>>;
    /// This instance's table: [`Model::variables`] with the start values of what the
    /// instance loaded at instantiation (e.g. the parameter set in its resources);
    /// the description `build-fmu` writes comes from it. It must have the same
    /// variables as [`Model::variables`], only other start values: the GUID, which
    /// identifies the interface of the binary, is that of [`Model::variables`].
    fn table(&self) -> Vec<Variable<Self::Binding>> {
        Self::variables()
    }
    /// What this instance loaded at instantiation that its FMU's GUID must name (e.g.
    /// the parameter set in its resources), or `None` (the default): then the GUID is
    /// the interface's alone ([`guid`]). With `Some`, the GUID's last 16 hex digits are
    /// the fingerprint ([`guid_of`]), the description `build-fmu` writes carries that
    /// GUID, and fmi2Instantiate refuses an instance whose fingerprint is not the one
    /// the importer's GUID names (so an FMU never runs with another FMU's data, e.g.
    /// when its resources are missing and the model would fall back to built-in ones).
    fn loaded(&self) -> Option<Loaded> {
        None
    }
    /// The units the table uses.
    fn units() -> &'static [UnitDefinition];
    /// The knowns (inputs, parameters and, for Model Exchange, continuous states) that
    /// output or state derivative `b` depends on directly, by variable name (FMI
    /// `<Outputs>` and `<Derivatives>` dependencies); `None` = on all of them. A
    /// Co-Simulation model whose outputs change only in `do_step` returns
    /// `Some(vec![])`: then an importer sees no algebraic loop through it.
    fn dependencies(_b: Self::Binding) -> Option<Vec<&'static str>> {
        None
    }
    /// The continuous states, for a model that also implements [`ModelExchange`] and is
    /// exported with `export_fmi2!(Type, model_exchange)`; `None` = Co-Simulation only.
    fn model_exchange() -> Option<&'static ModelExchangeInfo> {
        None
    }

    /// A new model at its start values. `resources` is the FMU's resources folder,
    /// when the importer gave one that exists.
    fn instantiate(resources: Option<&Path>, log: &mut dyn Log) -> Result<Self, ModelError>;

    /// Value of a Real variable.
    fn get_real(&self, b: Self::Binding) -> f64;
    /// Value of an Integer variable.
    fn get_integer(&self, _b: Self::Binding) -> i32 {
        0
    }
    /// Value of a Boolean variable.
    fn get_boolean(&self, _b: Self::Binding) -> bool {
        false
    }
    /// Value of a String variable.
    fn get_string(&self, _b: Self::Binding) -> String {
        String::new()
    }
    /// Set a Real variable (already checked finite and in range).
    fn set_real(&mut self, b: Self::Binding, v: f64, log: &mut dyn Log) -> Result<(), ModelError>;
    /// Set an Integer variable.
    fn set_integer(
        &mut self,
        b: Self::Binding,
        _v: i32,
        _log: &mut dyn Log,
    ) -> Result<(), ModelError> {
        Err(ModelError::not_a(b, "an Integer of this model"))
    }
    /// Set a Boolean variable.
    fn set_boolean(
        &mut self,
        b: Self::Binding,
        v: bool,
        log: &mut dyn Log,
    ) -> Result<(), ModelError>;
    /// Set a String variable (already checked against the allowed values).
    fn set_string(
        &mut self,
        b: Self::Binding,
        v: &str,
        log: &mut dyn Log,
    ) -> Result<(), ModelError>;

    /// The importer's tolerance from fmi2SetupExperiment (toleranceDefined = true).
    fn set_experiment_tolerance(
        &mut self,
        _tolerance: f64,
        _log: &mut dyn Log,
    ) -> Result<(), ModelError> {
        Ok(())
    }

    /// Compute the initial state from the parameters and inputs set so far (called at
    /// ExitInitializationMode, and before a Get in InitializationMode after a Set).
    fn initialize(&mut self, start_time: f64, log: &mut dyn Log) -> Result<(), ModelError>;

    /// Directional derivative at the current point (fmi2GetDirectionalDerivative):
    /// `out = ∂(unknowns)/∂(knowns) · seed`, exactly, for a model that declares
    /// [`Capabilities::directional_derivative`]. The layer has checked that the
    /// unknowns are outputs, continuous states or state derivatives, the knowns
    /// inputs or continuous states, the seed finite and the lengths matching.
    fn directional_derivative(
        &self,
        _unknowns: &[Self::Binding],
        _knowns: &[Self::Binding],
        _seed: &[f64],
        _out: &mut [f64],
    ) -> Result<(), ModelError> {
        Err(ModelError::Unsupported("providesDirectionalDerivative"))
    }

    /// Advance from `t` by `h` > 0 [s] with the inputs held.
    fn do_step(&mut self, t: f64, h: f64, log: &mut dyn Log) -> Result<(), StepError>;

    /// Write everything that determines the model's future (for FMUstate bytes).
    fn save(&self, w: &mut Writer);
    /// Restore what [`Model::save`] wrote; on error the model must be unchanged.
    fn load(&mut self, r: &mut Reader) -> Result<(), ModelError>;
}

/// The Model Exchange side of a model: its continuous states and their derivatives,
/// in the order of [`ModelExchangeInfo::states`], and its event indicators. The layer
/// checks lengths, states, NaN/inf and the state machine; the model only computes.
pub trait ModelExchange: Model {
    /// Called once on a new Model Exchange instance, before it is copied for
    /// `fmi2Reset` (e.g. to make the outputs follow the states and inputs at once).
    fn use_model_exchange(&mut self) {}
    /// The independent variable (fmi2SetTime) [s].
    fn set_time(&mut self, _t: f64) {}
    /// The current continuous states.
    fn continuous_states(&self, x: &mut [f64]);
    /// Impose continuous states (already checked finite and of the right length).
    fn set_continuous_states(&mut self, x: &[f64], log: &mut dyn Log) -> Result<(), ModelError>;
    /// The state derivatives at the current time, states and inputs.
    fn derivatives(&self, dx: &mut [f64]);
    /// Typical magnitudes of the states (positive).
    fn nominals(&self, nominal: &mut [f64]);
    /// The event indicators (as many as [`ModelExchangeInfo::event_indicators`]).
    fn event_indicators(&self, _z: &mut [f64]) {}
    /// After an accepted integrator step (e.g. to notice the envelope); an error if
    /// the accepted state is not one the model can go on from.
    fn completed_integrator_step(&mut self, _log: &mut dyn Log) -> Result<(), ModelError> {
        Ok(())
    }
}

fn dependencies_of<M: Model>(v: &Variable<M::Binding>) -> Option<Vec<&'static str>> {
    M::dependencies(v.binding)
}

/// A number for a message: plain between 1e-4 and 1e7 (and 0), else in exponent
/// form (Rust's `Display` writes 1e308 with 309 digits).
pub fn readable(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e7).contains(&v.abs()) {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

/// What an instance loaded at instantiation that its FMU's GUID names
/// ([`Model::loaded`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Loaded {
    /// A 64-bit fingerprint of it: the GUID's last 16 hex digits.
    pub fingerprint: u64,
    /// What it is and where it came from, for messages.
    pub origin: String,
}

/// The GUID of the FMU `model` was instantiated for: [`guid`] with the fingerprint of
/// what it loaded ([`Model::loaded`]) in its last 16 hex digits, when it names one.
pub fn guid_of<M: Model>(model: &M) -> String {
    match model.loaded() {
        Some(l) => variables::guid_with(&guid::<M>(), l.fingerprint),
        None => guid::<M>(),
    }
}

/// The GUID of model `M`'s interface: a hash of its description at [`Model::variables`],
/// without the model's name (variants of one binary under other names, with other
/// start values, share it).
pub fn guid<M: Model>() -> String {
    variables::guid(
        M::info(),
        &M::variables(),
        M::units(),
        M::model_exchange(),
        &dependencies_of::<M>,
    )
}

/// The modelDescription.xml of model `M` at its static table.
pub fn model_description<M: Model>() -> String {
    model_description_of::<M>(M::info(), &M::variables(), &guid::<M>())
}

/// The modelDescription.xml of `table` (an instance's [`Model::table`]) under `info`
/// (whose names may be a variant's), with `guid` (the instance's [`guid_of`]).
pub fn model_description_of<M: Model>(
    info: &ModelInfo,
    table: &[Variable<M::Binding>],
    guid: &str,
) -> String {
    let same_variables = table.len() == M::variables().len()
        && table
            .iter()
            .zip(M::variables())
            .all(|(a, b)| a.name == b.name);
    assert!(
        same_variables,
        "Model::table must have the variables of Model::variables"
    );
    variables::description_xml(
        info,
        table,
        M::units(),
        M::model_exchange(),
        &dependencies_of::<M>,
        guid,
    )
}

#[cfg(test)]
mod tests;

/// A logger that keeps the errors, for the describe binary.
struct Collect(Vec<String>);

impl Log for Collect {
    fn log(&mut self, status: Status, message: &str) {
        if status >= Status::Error {
            self.0.push(message.to_string());
        }
    }
}

/// Write what the packager needs besides the binary into `dir`:
/// `modelDescription.xml` and `documentation/index.html` of the model as instantiated
/// from `resources` (the staged `resources/` folder of the FMU, so that start values
/// are those the FMU will load), under `name` (a variant's model name and identifier)
/// or the model's own.
pub fn write_description<M: Model>(
    dir: &Path,
    resources: Option<&Path>,
    name: Option<&str>,
) -> Result<(), String> {
    let mut log = Collect(Vec::new());
    let model = M::instantiate(resources, &mut log)
        .map_err(|e| format!("cannot instantiate: {e} {:?}", log.0))?;
    let vars = model.table();
    variables::validate_table(&vars, M::units())
        .map_err(|e| format!("the variable table is inconsistent: {e}"))?;
    let me = M::model_exchange();
    if let Some(me) = me {
        variables::validate_states(&vars, me)?;
    }
    let is_state = |name: &str| me.is_some_and(|me| me.states.iter().any(|s| s.state == name));
    let is_derivative =
        |name: &str| me.is_some_and(|me| me.states.iter().any(|s| s.derivative == name));
    for v in &vars {
        if !(v.causality == Causality::Output || is_derivative(v.name)) {
            continue;
        }
        for name in M::dependencies(v.binding).unwrap_or_default() {
            let known = vars.iter().any(|k| {
                k.name == name
                    && (matches!(k.causality, Causality::Input | Causality::Parameter)
                        || is_state(k.name))
            });
            if !known {
                return Err(format!(
                    "{} depends on {name:?}, which is not an input, parameter or state",
                    v.name
                ));
            }
        }
    }
    let mut info = M::info().clone();
    if let Some(n) = name {
        let valid = n.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
            && n.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !valid {
            return Err(format!(
                "model name {n:?}: letters, digits and _ only, starting with a letter \
                 (it names the binary and the C identifiers' file)"
            ));
        }
        let leaked: &'static str = Box::leak(n.to_string().into_boxed_str());
        info.model_name = leaked;
        info.model_identifier = leaked;
    }
    let doc_dir = dir.join("documentation");
    std::fs::create_dir_all(&doc_dir).map_err(|e| format!("{}: {e}", doc_dir.display()))?;
    let md = dir.join("modelDescription.xml");
    std::fs::write(
        &md,
        model_description_of::<M>(&info, &vars, &guid_of(&model)),
    )
    .map_err(|e| format!("{}: {e}", md.display()))?;
    fmi3_description::write::<M>(&dir.join("fmi3"), &info, &vars, &guid_of(&model))?;
    let index = doc_dir.join("index.html");
    std::fs::write(&index, documentation::index_html::<M>(&info, &vars))
        .map_err(|e| format!("{}: {e}", index.display()))
}

/// `main` of an FMU crate's describe binary, which `build-fmu` runs:
/// `describe OUT_DIR [--resources DIR] [--name NAME]` (see [`write_description`]).
pub fn describe_main<M: Model>() -> std::process::ExitCode {
    let args: Vec<std::ffi::OsString> = std::env::args_os().skip(1).collect();
    let usage = || {
        eprintln!("usage: describe OUT_DIR [--resources DIR] [--name NAME]");
        std::process::ExitCode::from(2)
    };
    let Some(dir) = args.first() else {
        return usage();
    };
    let (mut resources, mut name) = (None, None);
    let mut rest = args[1..].iter();
    while let Some(a) = rest.next() {
        match (a.to_str(), rest.next()) {
            (Some("--resources"), Some(v)) => resources = Some(Path::new(v)),
            (Some("--name"), Some(v)) => name = v.to_str(),
            _ => return usage(),
        }
    }
    match write_description::<M>(Path::new(dir), resources, name) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("describe {}: {e}", M::info().model_identifier);
            std::process::ExitCode::FAILURE
        }
    }
}

/// The value reference of FMI 3.0's independent variable `time`. FMI 3 value references
/// are global across types and a model's table uses its indices 0, 1, 2, …, so `time`
/// takes one that no table reaches (FMI 2.0 has no such variable).
pub const FMI3_TIME_VALUE_REFERENCE: u32 = 1_000_000;
