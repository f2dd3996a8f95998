//! The WastegateEngine FMU: binds the [`plant`](crate::plant) to the generic
//! [`fmi_layer`](fmi_layer) layer. Everything an importer sees is in the variable table
//! built here: inputs, outputs, parameters, with units and bounds.
//!
//! - `table.rs`: the variable table (inputs, outputs, parameters, states,
//!   derivatives), the units and the model facts.
//! - `dependencies.rs`: what each output and state derivative depends on directly.
//! - `state.rs`: the FMUstate payload (save and load).
//! - `model_exchange.rs`: the continuous states and derivatives of Model Exchange.

mod dependencies;
mod model_exchange;
mod state;
mod table;
#[cfg(test)]
mod tests;

use table::*;

use crate::plant::engine::{
    self as rhs, NOMINALS, OMEGA_TC, P_AF, P_C, P_EM, P_ES, P_IC, P_IM, T_AF, T_C, T_EM, T_ES,
    T_IC, T_IM, Z1, Z2,
};
use crate::plant::parameters::{BASELINE_JSON, REALS, SWITCHES};
use crate::plant::{Envelope, Inputs, Outputs, Parameters, Plant, PlantError, State, N_STATES};
use crate::solver::WarmState;
use fmi_layer::units;
use fmi_layer::{
    Capabilities, Causality, ContinuousState, Initial, Kind, Log, Model, ModelError, ModelExchange,
    ModelExchangeInfo, ModelInfo, Reader, RealRow, Status, StepError, UnitDefinition, Variability,
    Variable, Writer,
};
use std::path::Path;

/// The names of the shipped parameter sets; `resources/<name>.json` each.
/// The file in the FMU's `resources/` that holds its parameter set: one FMU is one
/// set (its XML start values are that set's), so an importer that writes every
/// start value back gets exactly that set. `build-fmu` ships one FMU per set.
pub const PARAMETER_FILE: &str = "parameters.json";

/// Default relative tolerance of the integrator (the plant's default).
pub const DEFAULT_RTOL: f64 = crate::plant::DEFAULT_RTOL;

/// Range of the integrator's relative tolerance [–].
pub const TOLERANCE_RANGE: (f64, f64) = (1e-12, 1e-2);

/// Range of `fixed_step_size` \[s\]: the fixed-cost integrator's internal step limit.
pub const FIXED_STEP_RANGE: (f64, f64) = (1e-5, 0.1);

/// Default of `fixed_step_size` \[s\].
pub const FIXED_STEP_DEFAULT: f64 = crate::solver::fixed::FIXED_STEP_DEFAULT;

/// Valid range of the engine speed input [rpm]; beyond it the input is clamped.
pub const SPEED_RANGE: (f64, f64) = (500.0, 7000.0);

/// Start values of the inputs: WOT at 2500 rpm, u_wg 30 % (docs/validation.md §2.1).
pub const START_INPUTS: Inputs = Inputs {
    u_wg: 30.0,
    throttle: 100.0,
    speed: 2500.0,
};

/// An input of the FMU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputVar {
    UWg,
    Throttle,
    Speed,
}

/// How a variable of the table reaches the model's data.
#[derive(Clone, Copy, Debug)]
pub enum Binding {
    /// One of the three inputs.
    Input(InputVar),
    /// An output, read from the plant's [`Outputs`] (index into [`OUTPUTS`]).
    Output(usize),
    /// A continuous state that is not an output (index into the state vector).
    State(usize),
    /// The derivative of state i (Model Exchange's `der(...)`).
    Derivative(usize),
    /// A Real field of [`Parameters`], by its index in [`REALS`].
    Param(usize),
    /// A Boolean field of [`Parameters`], by its index in [`SWITCHES`].
    Switch(usize),
    /// The parameter set's name.
    /// The integrator's relative tolerance.
    Tolerance,
    /// `fixed_cost_solver`: the fixed-cost integrator instead of the adaptive one.
    FixedCost,
    /// `fixed_step_size`: the fixed-cost integrator's internal step limit.
    FixedStep,
    /// `solver_evaluations`: the RHS evaluations of the last DoStep.
    SolverEvaluations,
}

/// Reads one output.
type OutputFn = fn(&Outputs) -> f64;

const P_MAX: f64 = 2.0e6;
const T_MAX: f64 = 3000.0;

/// The engine model behind the FMI layer.
#[derive(Clone, Debug)]
pub struct WastegateEngine {
    /// This FMU's parameter set, as loaded at instantiation ([`PARAMETER_FILE`]).
    base: Parameters,
    /// Where `base` came from and the fingerprint of its file, which the FMU's GUID
    /// names ([`Model::loaded`]).
    loaded: fmi_layer::Loaded,
    /// Parameters the user set explicitly, applied over the base set.
    overrides: Vec<Override>,
    /// The effective parameters.
    params: Parameters,
    /// The `tolerance` parameter.
    tolerance: f64,
    /// fmi2SetupExperiment's tolerance, when the importer defined one: it wins over
    /// the parameter, whichever was set last (see [`WastegateEngine::rtol`]).
    experiment_tolerance: Option<f64>,
    /// The `fixed_cost_solver` parameter.
    fixed_cost: bool,
    /// The `fixed_step_size` parameter [s].
    fixed_step: f64,
    /// RHS evaluations of the last DoStep (`solver_evaluations`): the integrator's
    /// (an exact Jacobian counts as one) plus the one for the outputs.
    evaluations: i32,
    inputs: Inputs,
    /// Present after initialization.
    plant: Option<Plant>,
    outputs: Outputs,
    /// The envelope flags of the last step, to notice once per excursion.
    envelope: Envelope,
    /// Bit i set: output i of [`OUTPUTS`] was outside its declared range after the
    /// last step (to notice once per excursion).
    outside: u32,
    /// A Model Exchange instance: the outputs follow every change of the states and
    /// inputs at once (Co-Simulation: they change in `do_step` only).
    model_exchange: bool,
    /// Model Exchange: the first state component the importer last set below its
    /// trial floor, and its value (the state holds the floor; see
    /// `set_continuous_states`).
    below_floor: Option<(usize, f64)>,
}

/// The name of the first non-finite output, if any.
fn non_finite_output(o: &Outputs) -> Option<&'static str> {
    OUTPUTS
        .iter()
        .find(|out| !(out.get)(o).is_finite())
        .map(|out| out.row.name)
}

/// A parameter the user set explicitly (index into [`REALS`] or [`SWITCHES`]).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Override {
    Real(usize, f64),
    Switch(usize, bool),
}

impl Override {
    fn apply(self, p: &mut Parameters) {
        match self {
            Override::Real(i, v) => (REALS[i].set)(p, v),
            Override::Switch(i, v) => (SWITCHES[i].set)(p, v),
        }
    }
    fn same_field(self, other: Override) -> bool {
        matches!((self, other), (Override::Real(a, _), Override::Real(b, _)) | (Override::Switch(a, _), Override::Switch(b, _)) if a == b)
    }
}

/// A hash of every value of a parameter set, to tell sets apart in FMUstates.
fn fingerprint(p: &Parameters) -> u64 {
    let mut bytes = Vec::with_capacity(8 * REALS.len() + SWITCHES.len());
    for s in REALS {
        bytes.extend_from_slice(&(s.get)(p).to_bits().to_le_bytes());
    }
    for s in SWITCHES {
        bytes.push(u8::from((s.get)(p)));
    }
    fmi_layer::snapshot::fnv1a64(&bytes)
}

/// The fingerprint of a parameter file that the FMU's GUID carries in its last 16 hex
/// digits (FNV-1a 64 of the file's bytes, so `validation.synth` can compute it too).
pub fn file_fingerprint(text: &str) -> u64 {
    fmi_layer::snapshot::fnv1a64(text.as_bytes())
}

/// Read this FMU's parameter set from its resources folder, or, when the importer
/// gave none, the compiled-in baseline set; with where it came from and its file's
/// fingerprint. The FMI layer then refuses the instance unless the importer's GUID
/// names that fingerprint: an FMU of another set (the bigger turbo, a user's
/// `build-fmu --params`) never runs as the baseline when its resources are missing.
fn read_parameters(dir: Option<&Path>) -> Result<(Parameters, fmi_layer::Loaded), ModelError> {
    let (origin, text) = match dir {
        Some(dir) => {
            let path = dir.join(PARAMETER_FILE);
            let text = std::fs::read_to_string(&path).map_err(|e| {
                ModelError::Resources(format!("cannot read {}: {e}", path.display()))
            })?;
            (path.display().to_string(), text)
        }
        None => (
            format!("the built-in baseline parameter set (no resources/{PARAMETER_FILE})"),
            BASELINE_JSON.to_string(),
        ),
    };
    let invalid = |e: String| ModelError::Resources(format!("{origin}: {e}"));
    let p = Parameters::from_json(&text).map_err(|e| invalid(e.to_string()))?;
    p.validate().map_err(invalid)?;
    let fingerprint = file_fingerprint(&text);
    let origin = format!("{origin}, file fingerprint {fingerprint:016x}");
    Ok((
        p,
        fmi_layer::Loaded {
            fingerprint,
            origin,
        },
    ))
}

/// The plant's failures as the layer reports them.
impl From<PlantError> for ModelError {
    fn from(e: PlantError) -> ModelError {
        match e {
            PlantError::NoSteadyState(m) => ModelError::Initialization(m),
            PlantError::InvalidState(m) => ModelError::InvalidValue(m),
            e @ (PlantError::InvalidStepSize(_) | PlantError::Integration(_)) => {
                ModelError::Computation(e.to_string())
            }
        }
    }
}

impl WastegateEngine {
    /// A plant at the effective parameters with the solver settings of the parameters
    /// (`tolerance` or the experiment's, `fixed_cost_solver`, `fixed_step_size`).
    fn new_plant(&self) -> Plant {
        let mut plant = Plant::new(self.params.clone());
        plant.set_rtol(self.rtol());
        plant.set_fixed_cost(self.fixed_cost.then_some(self.fixed_step));
        plant
    }

    /// `solver_evaluations` of a DoStep that started at `before` RHS evaluations of the
    /// plant's integrator: its evaluations since, plus the one for the outputs.
    fn evaluations_since(plant: &Plant, before: u64) -> i32 {
        let n = plant.stats().rhs_evals.saturating_sub(before) + 1;
        i32::try_from(n).unwrap_or(i32::MAX)
    }

    /// The integrator's relative tolerance: fmi2SetupExperiment's when the importer
    /// defined one, else the `tolerance` parameter.
    fn rtol(&self) -> f64 {
        self.experiment_tolerance.unwrap_or(self.tolerance)
    }

    /// The value of one input.
    fn input(u: &Inputs, var: InputVar) -> f64 {
        match var {
            InputVar::UWg => u.u_wg,
            InputVar::Throttle => u.throttle,
            InputVar::Speed => u.speed,
        }
    }

    /// Set input `b` of `u` (other bindings: nothing).
    fn set_input(u: &mut Inputs, b: Binding, v: f64) {
        match b {
            Binding::Input(InputVar::UWg) => u.u_wg = v,
            Binding::Input(InputVar::Throttle) => u.throttle = v,
            Binding::Input(InputVar::Speed) => u.speed = v,
            _ => {}
        }
    }

    /// The effective parameters: the base set with the explicit values over it.
    fn rebuild_params(&mut self) {
        let mut p = self.base.clone();
        for o in &self.overrides {
            o.apply(&mut p);
        }
        self.params = p;
    }

    fn set_override(&mut self, o: Override) {
        self.overrides.retain(|x| !x.same_field(o));
        self.overrides.push(o);
        o.apply(&mut self.params);
    }

    /// Log a notice for each output that has just left its declared range (once per
    /// excursion; the value is still returned as computed).
    fn report_outputs(&mut self, log: &mut dyn Log) {
        let mut now = 0u32;
        for (i, Output { row, get, .. }) in OUTPUTS.iter().enumerate() {
            let RealRow {
                name,
                unit,
                min,
                max,
                ..
            } = *row;
            let v = get(&self.outputs);
            if v < min || v > max {
                now |= 1 << i;
                if self.outside & (1 << i) == 0 {
                    log.notice(&format!(
                        "output {name} = {v} {unit} left its declared range [{min}, {max}]"
                    ));
                }
            }
        }
        self.outside = now;
    }

    /// Log a notice for each envelope flag that has just become true. The message
    /// is formatted only then (no allocation in a step that stays inside or outside),
    /// with the limits of the parameters in use.
    fn report_envelope(&mut self, now: Envelope, log: &mut dyn Log) {
        let was = self.envelope;
        let p = &self.params;
        if now.speed && !was.speed {
            log.notice(&format!(
                "engine speed {} rpm outside the valid envelope {}-{} rpm",
                self.inputs.speed, p.n_env_min, p.n_env_max
            ));
        }
        if now.p_im && !was.p_im {
            log.notice(&format!(
                "intake manifold pressure {:.1} kPa outside the valid envelope {}-{} kPa",
                self.outputs.p_im / 1e3,
                p.p_im_env_min / 1e3,
                p.p_im_env_max / 1e3
            ));
        }
        if now.omega_tc && !was.omega_tc {
            log.notice(&format!(
                "turbo speed at its limit ({:.0} rad/s)",
                self.outputs.omega_tc
            ));
        }
        self.envelope = now;
    }
}

impl Model for WastegateEngine {
    type Binding = Binding;

    /// 5: a fingerprint of the FMU's own parameter set, the explicit parameters
    /// (index and value, no JSON), the tolerance parameter and the experiment's tolerance,
    /// the solver mode (`fixed_cost_solver`, `fixed_step_size`) and `solver_evaluations`,
    /// inputs, plant state, the integrator's warm state (h_next and the reused Jacobian,
    /// or the fixed-cost integrator's Jacobian and column-group cursor), envelope flags
    /// and the outputs outside their range.
    const STATE_VERSION: u32 = 5;

    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn documentation() -> &'static str {
        include_str!("../documentation.html")
    }

    /// Co-Simulation: the outputs are those of the plant state at the last
    /// communication point, a new input value acts only through the next `do_step`.
    /// Model Exchange: the outputs follow the states and inputs at once. The
    /// declaration covers both (`dependencies::of`): each output's states and
    /// inputs in its `OUTPUTS` row; the derivatives: the solver's sparsity pattern
    /// and `dependencies::derivative_inputs`.
    fn dependencies(b: Binding) -> Option<Vec<&'static str>> {
        dependencies::of(b)
    }

    fn model_exchange() -> Option<&'static ModelExchangeInfo> {
        Some(&MODEL_EXCHANGE)
    }

    /// The table at the compiled-in baseline set.
    fn variables() -> Vec<Variable<Binding>> {
        build_table(&Parameters::default())
    }

    /// The table at this FMU's parameter set.
    fn table(&self) -> Vec<Variable<Binding>> {
        build_table(&self.base)
    }

    fn units() -> &'static [UnitDefinition] {
        UNITS
    }

    /// The parameter file: the GUID names its fingerprint.
    fn loaded(&self) -> Option<fmi_layer::Loaded> {
        Some(self.loaded.clone())
    }

    fn instantiate(resources: Option<&Path>, log: &mut dyn Log) -> Result<Self, ModelError> {
        if resources.is_none() {
            log.log(
                Status::Ok,
                "no resources folder: using the built-in baseline parameter set",
            );
        }
        let (base, loaded) = read_parameters(resources)?;
        Ok(WastegateEngine {
            params: base.clone(),
            base,
            loaded,
            overrides: Vec::new(),
            tolerance: DEFAULT_RTOL,
            experiment_tolerance: None,
            fixed_cost: false,
            fixed_step: FIXED_STEP_DEFAULT,
            evaluations: 0,
            inputs: START_INPUTS,
            plant: None,
            outputs: Outputs::default(),
            envelope: Envelope::default(),
            outside: 0,
            model_exchange: false,
            below_floor: None,
        })
    }

    fn get_real(&self, b: Binding) -> f64 {
        match b {
            Binding::Input(var) => Self::input(&self.inputs, var),
            Binding::Output(i) => (OUTPUTS[i].get)(&self.outputs),
            Binding::State(i) => self.plant.as_ref().map_or(f64::NAN, |p| p.state()[i]),
            Binding::Derivative(i) => self.plant.as_ref().map_or(f64::NAN, |p| {
                rhs::derivatives(p.params(), &self.inputs, p.state()).0[i]
            }),
            Binding::Param(i) => (REALS[i].get)(&self.params),
            Binding::Tolerance => self.tolerance,
            Binding::FixedStep => self.fixed_step,
            Binding::Switch(_) | Binding::FixedCost | Binding::SolverEvaluations => f64::NAN,
        }
    }

    fn get_integer(&self, b: Binding) -> i32 {
        match b {
            Binding::SolverEvaluations => self.evaluations,
            _ => 0,
        }
    }

    fn get_boolean(&self, b: Binding) -> bool {
        match b {
            Binding::Switch(i) => (SWITCHES[i].get)(&self.params),
            Binding::FixedCost => self.fixed_cost,
            _ => false,
        }
    }

    fn set_real(&mut self, b: Binding, v: f64, _log: &mut dyn Log) -> Result<(), ModelError> {
        if let (true, Binding::Input(_), Some(plant)) = (self.model_exchange, b, &self.plant) {
            let mut u = self.inputs;
            Self::set_input(&mut u, b, v);
            self.outputs = plant.outputs(&u);
        }
        match b {
            Binding::Input(InputVar::UWg) => self.inputs.u_wg = v,
            Binding::Input(InputVar::Throttle) => self.inputs.throttle = v,
            Binding::Input(InputVar::Speed) => self.inputs.speed = v,
            Binding::Param(i) => {
                REALS[i].check(v).map_err(ModelError::InvalidValue)?;
                self.set_override(Override::Real(i, v))
            }
            Binding::Tolerance => self.tolerance = v,
            Binding::FixedStep => self.fixed_step = v,
            other => return Err(ModelError::not_a(other, "a settable Real")),
        }
        Ok(())
    }

    fn set_boolean(&mut self, b: Binding, v: bool, _log: &mut dyn Log) -> Result<(), ModelError> {
        match b {
            Binding::Switch(i) => {
                self.set_override(Override::Switch(i, v));
                Ok(())
            }
            Binding::FixedCost => {
                self.fixed_cost = v;
                Ok(())
            }
            other => Err(ModelError::not_a(other, "a Boolean")),
        }
    }

    fn set_string(&mut self, b: Binding, _v: &str, _log: &mut dyn Log) -> Result<(), ModelError> {
        Err(ModelError::not_a(b, "a String"))
    }

    fn set_experiment_tolerance(
        &mut self,
        tolerance: f64,
        log: &mut dyn Log,
    ) -> Result<(), ModelError> {
        let t = tolerance.clamp(TOLERANCE_RANGE.0, TOLERANCE_RANGE.1);
        self.experiment_tolerance = Some(t);
        log.log(
            Status::Ok,
            &format!(
                "integrator tolerance {t}: the importer's experiment tolerance \
                 (overrides the tolerance parameter)"
            ),
        );
        Ok(())
    }

    /// Exact: forward-mode automatic differentiation of the RHS and the outputs
    /// ([`rhs::directional_derivative`]) at the current states and inputs, in Model
    /// Exchange and Co-Simulation alike. A state is its own variable (∂x_i/∂x_j = δ_ij);
    /// the outputs' dependence on the inputs is that of the RHS's algebraic part.
    fn directional_derivative(
        &self,
        unknowns: &[Binding],
        knowns: &[Binding],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        let Some(plant) = &self.plant else {
            return Err(ModelError::NotInitialized);
        };
        let mut v = State::zeros();
        let mut w = Inputs {
            u_wg: 0.0,
            throttle: 0.0,
            speed: 0.0,
        };
        for (&k, &s) in knowns.iter().zip(seed) {
            match (k, state_index(k)) {
                (Binding::Input(var), _) => {
                    let sum = Self::input(&w, var) + s;
                    Self::set_input(&mut w, k, sum);
                }
                (_, Some(j)) => v[j] += s,
                _ => return Err(ModelError::not_a(k, "an input or a state")),
            }
        }
        let (df, dy) = rhs::directional_derivative(
            plant.params(),
            plant.derived(),
            &self.inputs,
            plant.state(),
            &v,
            &w,
        );
        for (o, &u) in out.iter_mut().zip(unknowns) {
            *o = match u {
                Binding::Derivative(i) => df[i],
                Binding::Output(i) => (OUTPUTS[i].get)(&dy),
                Binding::State(i) => v[i],
                _ => return Err(ModelError::not_a(u, "an output, a state or a derivative")),
            };
            if !o.is_finite() {
                return Err(ModelError::Computation(format!(
                    "the derivative of {u:?} is not finite here (a square-root kink)"
                )));
            }
        }
        Ok(())
    }

    fn initialize(&mut self, _start_time: f64, log: &mut dyn Log) -> Result<(), ModelError> {
        self.params.validate().map_err(ModelError::InvalidValue)?;
        let mut plant = self.new_plant();
        plant.initialize_steady(&self.inputs)?;
        self.evaluations = 0;
        self.outputs = plant.outputs(&self.inputs);
        let env = plant.envelope(&self.inputs);
        self.plant = Some(plant);
        self.envelope = Envelope::default();
        self.report_envelope(env, log);
        self.outside = 0;
        self.report_outputs(log);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &mut dyn Log) -> Result<(), StepError> {
        let Some(plant) = self.plant.as_mut() else {
            return Err(StepError::Error(ModelError::NotInitialized));
        };
        let evaluations = plant.stats().rhs_evals;
        // The adaptive mode rolls a failed step back and discards it; the fixed-cost mode
        // has no discard (a failure there is a non-finite state: an error), so it keeps
        // no rollback copy.
        let before = (!plant.is_fixed_cost()).then(|| plant.checkpoint());
        let fail = |plant: &mut Plant, message: String| match &before {
            Some(c) => {
                plant.restore(c);
                StepError::Discard {
                    last_successful_time: t,
                    message: format!("{message}; the state is kept at t = {t} s"),
                }
            }
            None => StepError::Error(ModelError::Computation(format!(
                "{message} (the fixed-cost solver, in the step from t = {t} s)"
            ))),
        };
        let r = plant.advance(&self.inputs, h);
        self.evaluations = Self::evaluations_since(plant, evaluations);
        if let Err(e) = r {
            return Err(fail(plant, e.to_string()));
        }
        let outputs = plant.outputs(&self.inputs);
        let env = plant.envelope(&self.inputs);
        if let Some(name) = non_finite_output(&outputs) {
            return Err(fail(plant, format!("non-finite output {name}")));
        }
        self.outputs = outputs;
        self.report_envelope(env, log);
        self.report_outputs(log);
        Ok(())
    }

    fn save(&self, w: &mut Writer) {
        self.save_state(w)
    }

    /// Restore from [`WastegateEngine::save_state`]'s bytes ([`WastegateEngine::load_state`]).
    fn load(&mut self, r: &mut Reader) -> Result<(), ModelError> {
        self.load_state(r)
    }
}
