//! The WastegateEngine FMU: binds the [`plant`](crate::plant) to the generic
//! [`fmi_layer`](fmi_layer) layer. Everything an importer sees is in the variable table
//! built here: inputs, outputs, parameters, with units and bounds.

use crate::plant::engine::{
    self as rhs, OMEGA_TC, P_AF, P_C, P_EM, P_ES, P_IC, P_IM, T_AF, T_C, T_EM, T_ES, T_IC, T_IM,
    Z1, Z2,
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
}

/// Reads one output.
type OutputFn = fn(&Outputs) -> f64;

const P_MAX: f64 = 2.0e6;
const T_MAX: f64 = 3000.0;

/// The inputs (docs/model.md §3), with their start values in [`START_INPUTS`].
const INPUTS: &[(RealRow, InputVar)] = &[
    (RealRow::new("u_wg", "%").range(0.0, 100.0).nominal(50.0).description("Wastegate duty cycle u_wg; higher closes the wastegate (more boost); below u_min p_wg = p_ac. Clamped to [0, 100] %"), InputVar::UWg),
    (RealRow::new("throttle", "%").range(0.0, 100.0).nominal(50.0).description("Throttle position, % of full opening. Clamped to [0, 100] %"), InputVar::Throttle),
    (RealRow::new("speed", "rpm").range(SPEED_RANGE.0, SPEED_RANGE.1).nominal(3000.0).description("Engine speed (prescribed). Validated 1500-6000 rpm (a warning outside); clamped to [500, 7000] rpm"), InputVar::Speed),
];

/// An output: its table row, how it is read from the plant's [`Outputs`], and the
/// knowns it depends on directly (FMI `<Outputs>` dependencies; Model Exchange: the
/// outputs follow the states and inputs at once; conservative for both settings of
/// `position_dynamics`).
struct Output {
    row: RealRow,
    get: OutputFn,
    /// The states (by index) it depends on directly.
    states: &'static [usize],
    /// The inputs it depends on directly.
    inputs: &'static [InputVar],
}

/// The states the wastegate position depends on (the actuator lags and the pressures
/// across the actuator).
const X_WG: &[usize] = &[P_AF, P_C, Z1, Z2];

/// The outputs (docs/model.md §3).
const OUTPUTS: &[Output] = &[
    Output {
        row: RealRow::new("p_ac", "Pa")
            .display_unit("kPa")
            .range(0.0, P_MAX)
            .nominal(1e5)
            .description(
                "Boost pressure after the compressor p_ac = p_c (the controlled variable)",
            ),
        get: |o| o.p_ac,
        states: &[P_C],
        inputs: &[],
    },
    Output {
        row: RealRow::new("x_wg", "%")
            .range(0.0, 100.0)
            .nominal(10.0)
            .description("Wastegate position x_wg (0 = closed, 100 = fully open)"),
        get: |o| o.x_wg,
        states: X_WG,
        inputs: &[InputVar::UWg, InputVar::Speed],
    },
    Output {
        row: RealRow::new("p_wg", "Pa")
            .display_unit("kPa")
            .range(0.0, P_MAX)
            .nominal(1e5)
            .description("Wastegate actuator pressure p_wg (paper eq. 4)"),
        get: |o| o.p_wg,
        states: &[P_AF, P_C],
        inputs: &[InputVar::UWg],
    },
    Output {
        row: RealRow::new("p_bc", "Pa")
            .display_unit("kPa")
            .range(0.0, P_MAX)
            .nominal(1e5)
            .description("Pressure before the compressor p_bc = p_af"),
        get: |o| o.p_bc,
        states: &[P_AF],
        inputs: &[],
    },
    Output {
        row: RealRow::new("p_ic", "Pa")
            .display_unit("kPa")
            .range(0.0, P_MAX)
            .nominal(1e5)
            .description("Pressure after the intercooler, before the throttle p_ic"),
        get: |o| o.p_ic,
        states: &[P_IC],
        inputs: &[],
    },
    Output {
        row: RealRow::new("p_im", "Pa")
            .display_unit("kPa")
            .range(0.0, P_MAX)
            .nominal(1e5)
            .description("Intake manifold pressure p_im"),
        get: |o| o.p_im,
        states: &[P_IM],
        inputs: &[],
    },
    Output {
        row: RealRow::new("T_im", "K")
            .display_unit("degC")
            .range(0.0, T_MAX)
            .nominal(300.0)
            .description("Intake manifold temperature T_im"),
        get: |o| o.t_im,
        states: &[T_IM],
        inputs: &[],
    },
    Output {
        row: RealRow::new("p_em", "Pa")
            .display_unit("kPa")
            .range(0.0, P_MAX)
            .nominal(1e5)
            .description("Exhaust manifold pressure p_em"),
        get: |o| o.p_em,
        states: &[P_EM],
        inputs: &[],
    },
    Output {
        row: RealRow::new("T_em", "K")
            .display_unit("degC")
            .range(0.0, T_MAX)
            .nominal(1000.0)
            .description("Exhaust manifold temperature T_em"),
        get: |o| o.t_em,
        states: &[T_EM],
        inputs: &[],
    },
    Output {
        row: RealRow::new("omega_tc", "rad/s")
            .display_unit("rpm")
            .range(0.0, 1e5)
            .nominal(1e4)
            .description("Turbocharger shaft speed omega_tc"),
        get: |o| o.omega_tc,
        states: &[OMEGA_TC],
        inputs: &[],
    },
    Output {
        row: RealRow::new("W_af", "kg/s")
            .range(-10.0, 10.0)
            .nominal(0.1)
            .description("Air mass flow through the air filter W_af"),
        get: |o| o.w_af,
        states: &[P_AF, T_AF],
        inputs: &[],
    },
    Output {
        row: RealRow::new("W_c", "kg/s")
            .range(-10.0, 10.0)
            .nominal(0.1)
            .description("Compressor mass flow W_c"),
        get: |o| o.w_c,
        states: &[P_AF, T_AF, P_C, OMEGA_TC],
        inputs: &[],
    },
    Output {
        row: RealRow::new("W_wg", "kg/s")
            .range(-10.0, 10.0)
            .nominal(0.01)
            .description("Wastegate mass flow W_wg"),
        get: |o| o.w_wg,
        states: &[P_AF, P_C, Z1, Z2, P_EM, T_EM, P_ES, T_ES],
        inputs: &[InputVar::UWg, InputVar::Speed],
    },
    Output {
        row: RealRow::new("Tq_e", "N.m")
            .range(-1e4, 1e4)
            .nominal(200.0)
            .description("Engine torque Tq_e"),
        get: |o| o.tq_e,
        states: &[P_IM, T_IM, P_EM],
        inputs: &[InputVar::Speed],
    },
];

/// The units of the table.
pub const UNITS: &[UnitDefinition] = &[
    units::PASCAL,
    UnitDefinition::new(
        "K",
        [0, 0, 0, 0, 1, 0, 0, 0],
        1.0,
        &[("degC", 1.0, -273.15)],
    ),
    units::RPM,
    UnitDefinition::new(
        "rad/s",
        [0, 0, -1, 0, 0, 0, 0, 1],
        1.0,
        &[("rpm", 30.0 / std::f64::consts::PI, 0.0)],
    ),
    units::PERCENT,
    UnitDefinition::new(
        "Pa/s",
        [1, -1, -3, 0, 0, 0, 0, 0],
        1.0,
        &[("kPa/s", 1e-3, 0.0)],
    ),
    UnitDefinition::new("K/s", [0, 0, -1, 0, 1, 0, 0, 0], 1.0, &[]),
    UnitDefinition::new("rad/s2", [0, 0, -2, 0, 0, 0, 0, 1], 1.0, &[]),
    UnitDefinition::new("%/s", [0, 0, -1, 0, 0, 0, 0, 0], 0.01, &[]),
    UnitDefinition::new("1", [0; 8], 1.0, &[]),
    UnitDefinition::new("kg/s", [1, 0, -1, 0, 0, 0, 0, 0], 1.0, &[]),
    UnitDefinition::new("N.m", [1, 2, -2, 0, 0, 0, 0, 0], 1.0, &[]),
    UnitDefinition::new("kg.m2", [1, 2, 0, 0, 0, 0, 0, 0], 1.0, &[]),
    UnitDefinition::new("N.m.s/rad", [1, 2, -1, 0, 0, 0, 0, -1], 1.0, &[]),
    UnitDefinition::new("m", [0, 1, 0, 0, 0, 0, 0, 0], 1.0, &[("mm", 1e3, 0.0)]),
    UnitDefinition::new("m2", [0, 2, 0, 0, 0, 0, 0, 0], 1.0, &[]),
    UnitDefinition::new("m3", [0, 3, 0, 0, 0, 0, 0, 0], 1.0, &[("l", 1e3, 0.0)]),
    UnitDefinition::new("s", [0, 0, 1, 0, 0, 0, 0, 0], 1.0, &[]),
    UnitDefinition::new(
        "deg",
        [0, 0, 0, 0, 0, 0, 0, 1],
        std::f64::consts::PI / 180.0,
        &[],
    ),
    UnitDefinition::new(
        "%/Pa",
        [-1, 1, 2, 0, 0, 0, 0, 0],
        0.01,
        &[("%/kPa", 1e3, 0.0)],
    ),
    UnitDefinition::new(
        "Pa/rpm",
        [1, -1, -1, 0, 0, 0, 0, -1],
        30.0 / std::f64::consts::PI,
        &[("kPa/rpm", 1e-3, 0.0)],
    ),
];

/// Model-level facts.
static INFO: ModelInfo = ModelInfo {
    model_name: "WastegateEngine",
    model_identifier: "WastegateEngine",
    description: "Turbocharged 2.0 L SI engine boost system: pneumatic wastegate actuator (Thomasson et al., IFAC 2009) in a 15-state mean value engine model",
    author: "WastegateEngine developers",
    version: env!("CARGO_PKG_VERSION"),
    copyright: "WastegateEngine developers",
    license: "MIT",
    generation_tool: concat!(env!("CARGO_PKG_NAME"), " ", env!("CARGO_PKG_VERSION")),
    default_experiment: (0.0, 10.0, DEFAULT_RTOL, 0.01),
    capabilities: Capabilities {
        variable_step: true,
        directional_derivative: true,
    },
};

fn input_start(var: InputVar) -> f64 {
    WastegateEngine::input(&START_INPUTS, var)
}

/// The table with the start values of `defaults` (the FMU's parameter set).
fn build_table(defaults: &Parameters) -> Vec<Variable<Binding>> {
    let mut rows = Vec::new();
    for &(row, var) in INPUTS {
        rows.push(Variable::real(
            row,
            Causality::Input,
            Some(input_start(var)),
            Binding::Input(var),
        ));
    }
    for (i, &Output { row, .. }) in OUTPUTS.iter().enumerate() {
        rows.push(Variable::real(
            row,
            Causality::Output,
            None,
            Binding::Output(i),
        ));
    }
    rows.push(Variable::real(
        RealRow::new("tolerance", "1").range(TOLERANCE_RANGE.0, TOLERANCE_RANGE.1).nominal(1e-5).description("Relative tolerance of the internal stiff integrator; when fmi2SetupExperiment defines a tolerance, that one is used instead, whichever is set last"),
        Causality::Parameter,
        Some(DEFAULT_RTOL),
        Binding::Tolerance,
    ));
    for (i, s) in SWITCHES.iter().enumerate() {
        rows.push(Variable {
            vr: 0,
            name: s.fmi_name,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            kind: Kind::Boolean {
                start: Some((s.get)(defaults)),
            },
            description: s.description,
            binding: Binding::Switch(i),
        });
    }
    for (i, s) in REALS.iter().enumerate() {
        let Some(f) = s.fmi else { continue };
        let row = RealRow {
            name: f.name,
            unit: s.unit,
            display_unit: f.display_unit,
            min: s.min,
            max: s.max,
            nominal: f.nominal,
            description: f.description,
        };
        rows.push(Variable::real(
            row,
            Causality::Parameter,
            Some((s.get)(defaults)),
            Binding::Param(i),
        ));
    }
    // The continuous states (Model Exchange): those that are not outputs as locals,
    // then the derivatives in state order, at the end so that the value references
    // above stay as they were.
    for &(row, i) in LOCAL_STATES {
        rows.push(Variable::real(
            row,
            Causality::Local,
            None,
            Binding::State(i),
        ));
    }
    for (i, &(name, unit, nominal, description)) in DERIVATIVES.iter().enumerate() {
        let row = RealRow {
            name,
            unit,
            display_unit: None,
            min: -DERIVATIVE_MAX,
            max: DERIVATIVE_MAX,
            nominal,
            description,
        };
        rows.push(Variable::real(
            row,
            Causality::Local,
            None,
            Binding::Derivative(i),
        ));
    }
    for (i, r) in rows.iter_mut().enumerate() {
        r.vr = i as u32;
    }
    rows
}

/// The continuous states that are not outputs, as local variables (index into the
/// state vector). The others are the outputs p_bc (= p_af), p_ac (= p_c), p_ic, p_im,
/// T_im, p_em, T_em and omega_tc.
const LOCAL_STATES: &[(RealRow, usize)] = &[
    (
        RealRow::new("T_af", "K")
            .display_unit("degC")
            .range(0.0, T_MAX)
            .nominal(300.0)
            .description("Air filter volume temperature T_af (state)"),
        T_AF,
    ),
    (
        RealRow::new("T_c", "K")
            .display_unit("degC")
            .range(0.0, T_MAX)
            .nominal(300.0)
            .description("Compressor outlet volume temperature T_c (state)"),
        T_C,
    ),
    (
        RealRow::new("T_ic", "K")
            .display_unit("degC")
            .range(0.0, T_MAX)
            .nominal(300.0)
            .description("Intercooler outlet volume temperature T_ic (state)"),
        T_IC,
    ),
    (
        RealRow::new("p_es", "Pa")
            .display_unit("kPa")
            .range(0.0, P_MAX)
            .nominal(1e5)
            .description("Exhaust system pressure p_es (state)"),
        P_ES,
    ),
    (
        RealRow::new("T_es", "K")
            .display_unit("degC")
            .range(0.0, T_MAX)
            .nominal(1000.0)
            .description("Exhaust system temperature T_es (state)"),
        T_ES,
    ),
    (
        RealRow::new("z1_wg", "%")
            .range(-1e3, 1e3)
            .nominal(10.0)
            .description("First lag of the actuator position dynamics z1 (state, eq. 6)"),
        Z1,
    ),
    (
        RealRow::new("z2_wg", "%")
            .range(-1e3, 1e3)
            .nominal(10.0)
            .description("Second lag of the actuator position dynamics z2 (state, eq. 6)"),
        Z2,
    ),
];

/// The state index of a state variable (a local state or an output that is a state).
fn state_index(b: Binding) -> Option<usize> {
    match b {
        Binding::State(i) => Some(i),
        Binding::Output(i) => STATE_NAMES.iter().position(|&n| n == OUTPUTS[i].row.name),
        _ => None,
    }
}

/// The variable of each state, in state-vector order.
const STATE_NAMES: [&str; N_STATES] = [
    "p_bc", "T_af", "p_ac", "T_c", "p_ic", "T_ic", "p_im", "T_im", "p_em", "T_em", "p_es", "T_es",
    "omega_tc", "z1_wg", "z2_wg",
];

/// Bound of the derivative variables (no physical limit; declared for importers).
const DERIVATIVE_MAX: f64 = 1e15;

/// The derivative variables in state order: name, unit, nominal, description.
const DERIVATIVES: [(&str, &str, f64, &str); N_STATES] = [
    ("der(p_bc)", "Pa/s", 1e5, "Time derivative of p_bc = p_af"),
    ("der(T_af)", "K/s", 100.0, "Time derivative of T_af"),
    ("der(p_ac)", "Pa/s", 1e5, "Time derivative of p_ac = p_c"),
    ("der(T_c)", "K/s", 100.0, "Time derivative of T_c"),
    ("der(p_ic)", "Pa/s", 1e5, "Time derivative of p_ic"),
    ("der(T_ic)", "K/s", 100.0, "Time derivative of T_ic"),
    ("der(p_im)", "Pa/s", 1e5, "Time derivative of p_im"),
    ("der(T_im)", "K/s", 100.0, "Time derivative of T_im"),
    ("der(p_em)", "Pa/s", 1e5, "Time derivative of p_em"),
    ("der(T_em)", "K/s", 100.0, "Time derivative of T_em"),
    ("der(p_es)", "Pa/s", 1e5, "Time derivative of p_es"),
    ("der(T_es)", "K/s", 100.0, "Time derivative of T_es"),
    (
        "der(omega_tc)",
        "rad/s2",
        1e4,
        "Time derivative of omega_tc",
    ),
    ("der(z1_wg)", "%/s", 100.0, "Time derivative of z1_wg"),
    ("der(z2_wg)", "%/s", 100.0, "Time derivative of z2_wg"),
];

/// The states as the FMI layer declares them.
static CONTINUOUS_STATES: [ContinuousState; N_STATES] = {
    let mut s = [ContinuousState {
        state: "",
        derivative: "",
    }; N_STATES];
    let mut i = 0;
    while i < N_STATES {
        s[i] = ContinuousState {
            state: STATE_NAMES[i],
            derivative: DERIVATIVES[i].0,
        };
        i += 1;
    }
    s
};

/// Model Exchange: 15 states, no event indicators. The actuator's u_min/u_max branches
/// switch on an input (which changes only at events); the position clamps and
/// max(0, ·) are continuous and only bend the right-hand side; the turbo-speed limit
/// makes dω_tc/dt jump to 0 at ω_max (E29), a jump of the right-hand side, not of the
/// state. Tests show that CVode reproduces the Co-Simulation result without event
/// indicators through all of them (`tests/python/test_model_exchange.py`).
static MODEL_EXCHANGE: ModelExchangeInfo = ModelExchangeInfo {
    states: &CONTINUOUS_STATES,
    event_indicators: 0,
};

/// The inputs each state derivative depends on directly (by state index), beyond
/// the states of the solver's sparsity pattern. Conservative for both settings of
/// `position_dynamics` (off: x_wg = x_s follows u_wg and the speed at once).
fn derivative_inputs(i: usize) -> &'static [InputVar] {
    use InputVar::{Speed, Throttle, UWg};
    match i {
        P_IC | T_IC => &[Throttle],
        P_IM | T_IM => &[Throttle, Speed],
        P_EM | T_EM | P_ES | T_ES | Z1 => &[UWg, Speed],
        _ => &[],
    }
}

/// The table name of input `v`.
fn input_name(v: &InputVar) -> &'static str {
    INPUTS
        .iter()
        .find(|(_, var)| var == v)
        .map_or("?", |(row, _)| row.name)
}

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
    inputs: Inputs,
    /// Present after initialization.
    plant: Option<Plant>,
    outputs: Outputs,
    /// The envelope flags of the last step, to warn once per excursion.
    envelope: Envelope,
    /// Bit i set: output i of [`OUTPUTS`] was outside its declared range after the
    /// last step (to warn once per excursion).
    outside: u32,
    /// A Model Exchange instance: the outputs follow every change of the states and
    /// inputs at once (Co-Simulation: they change in `do_step` only).
    model_exchange: bool,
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

    /// Log a warning for each output that has just left its declared range (once per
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
                    log.log(
                        Status::Warning,
                        &format!(
                            "output {name} = {v} {unit} left its declared range [{min}, {max}]"
                        ),
                    );
                }
            }
        }
        self.outside = now;
    }

    /// Log a warning for each envelope flag that has just become true. The message
    /// is formatted only then (no allocation in a step that stays inside or outside),
    /// with the limits of the parameters in use.
    fn report_envelope(&mut self, now: Envelope, log: &mut dyn Log) {
        let was = self.envelope;
        let p = &self.params;
        if now.speed && !was.speed {
            log.log(
                Status::Warning,
                &format!(
                    "engine speed {} rpm outside the validated {}-{} rpm",
                    self.inputs.speed, p.n_env_min, p.n_env_max
                ),
            );
        }
        if now.p_im && !was.p_im {
            log.log(
                Status::Warning,
                &format!(
                    "intake manifold pressure {:.1} kPa outside the validated {}-{} kPa",
                    self.outputs.p_im / 1e3,
                    p.p_im_env_min / 1e3,
                    p.p_im_env_max / 1e3
                ),
            );
        }
        if now.omega_tc && !was.omega_tc {
            log.log(
                Status::Warning,
                &format!(
                    "turbo speed at its limit ({:.0} rad/s)",
                    self.outputs.omega_tc
                ),
            );
        }
        self.envelope = now;
    }
}

impl Model for WastegateEngine {
    type Binding = Binding;

    /// 4: a fingerprint of the FMU's own parameter set, the explicit parameters
    /// (index and value, no JSON), the tolerance parameter and the experiment's tolerance, inputs, plant state, the
    /// integrator's warm state (h_next and the reused Jacobian), envelope flags and
    /// the outputs outside their range.
    const STATE_VERSION: u32 = 4;

    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn documentation() -> &'static str {
        include_str!("documentation.html")
    }

    /// Co-Simulation: the outputs are those of the plant state at the last
    /// communication point, a new input value acts only through the next `do_step`.
    /// Model Exchange: the outputs follow the states and inputs at once. The
    /// declaration covers both: the states and inputs of [`output_knowns`]; the
    /// derivatives: the solver's sparsity pattern and [`derivative_inputs`].
    fn dependencies(b: Binding) -> Option<Vec<&'static str>> {
        match b {
            Binding::Output(i) => {
                let o = &OUTPUTS[i];
                Some(
                    o.states
                        .iter()
                        .map(|&j| STATE_NAMES[j])
                        .chain(o.inputs.iter().map(input_name))
                        .collect(),
                )
            }
            Binding::Derivative(i) => {
                let pattern = rhs::sparsity();
                let states = (0..N_STATES)
                    .filter(|&j| pattern[i][j])
                    .map(|j| STATE_NAMES[j]);
                Some(
                    states
                        .chain(derivative_inputs(i).iter().map(input_name))
                        .collect(),
                )
            }
            _ => None,
        }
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
            inputs: START_INPUTS,
            plant: None,
            outputs: Outputs::default(),
            envelope: Envelope::default(),
            outside: 0,
            model_exchange: false,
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
            Binding::Switch(_) => f64::NAN,
        }
    }

    fn get_boolean(&self, b: Binding) -> bool {
        match b {
            Binding::Switch(i) => (SWITCHES[i].get)(&self.params),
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
            &format!("integrator tolerance {t} from fmi2SetupExperiment (overrides the tolerance parameter)"),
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
        let mut plant = Plant::new(self.params.clone());
        plant.set_rtol(self.rtol());
        plant.initialize_steady(&self.inputs)?;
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
        let before = plant.checkpoint();
        if let Err(e) = plant.advance(&self.inputs, h) {
            plant.restore(&before);
            return Err(StepError::Discard {
                last_successful_time: t,
                message: format!("{e}; the state is kept at t = {t} s"),
            });
        }
        let outputs = plant.outputs(&self.inputs);
        let env = plant.envelope(&self.inputs);
        if let Some(name) = non_finite_output(&outputs) {
            plant.restore(&before);
            return Err(StepError::Discard {
                last_successful_time: t,
                message: format!(
                    "non-finite output {name}; the state is kept at the start of the step"
                ),
            });
        }
        self.outputs = outputs;
        self.report_envelope(env, log);
        self.report_outputs(log);
        Ok(())
    }

    fn save(&self, w: &mut Writer) {
        w.u64(fingerprint(&self.base));
        w.u64(self.overrides.len() as u64);
        for o in &self.overrides {
            match *o {
                Override::Real(i, v) => {
                    w.u8(0);
                    w.u64(i as u64);
                    w.f64(v);
                }
                Override::Switch(i, v) => {
                    w.u8(1);
                    w.u64(i as u64);
                    w.bool(v);
                }
            }
        }
        w.f64(self.tolerance);
        w.bool(self.experiment_tolerance.is_some());
        w.f64(self.experiment_tolerance.unwrap_or(0.0));
        w.f64s(&[self.inputs.u_wg, self.inputs.throttle, self.inputs.speed]);
        w.bool(self.plant.is_some());
        if let Some(p) = &self.plant {
            w.f64s(p.state().as_slice());
            w.f64s(&p.warm_state().to_f64s());
            w.f64(p.time());
        }
        w.bool(self.envelope.speed);
        w.bool(self.envelope.p_im);
        w.bool(self.envelope.omega_tc);
        w.u32(self.outside);
    }

    /// Restore from [`WastegateEngine::save`]'s bytes. Everything is checked as
    /// `fmi2SetReal` and initialization would: each explicit
    /// parameter against its range, the resulting set ([`Parameters::validate`]),
    /// the tolerance and each input against its declared range, the plant state.
    fn load(&mut self, r: &mut Reader) -> Result<(), ModelError> {
        let mut m = self.clone();
        if r.u64()? != fingerprint(&self.base) {
            return Err(ModelError::CorruptState(
                "FMUstate of an FMU with another parameter set (its resources differ)".into(),
            ));
        }
        let n = r.u64()?;
        if n > (REALS.len() + SWITCHES.len()) as u64 {
            return Err(ModelError::CorruptState(format!(
                "{n} explicit parameters: more than there are"
            )));
        }
        m.overrides.clear();
        for _ in 0..n {
            let kind = r.u8()?;
            let i = r.u64()? as usize;
            let o = match kind {
                0 if i < REALS.len() => {
                    let v = r.f64()?;
                    REALS[i].check(v).map_err(ModelError::CorruptState)?;
                    Override::Real(i, v)
                }
                1 if i < SWITCHES.len() => Override::Switch(i, r.bool()?),
                _ => {
                    return Err(ModelError::CorruptState(format!(
                        "invalid explicit parameter ({kind}, {i})"
                    )))
                }
            };
            m.set_override(o);
        }
        m.rebuild_params();
        m.params.validate().map_err(ModelError::CorruptState)?;
        m.tolerance = r.f64()?;
        let defined = r.bool()?;
        let experiment = r.f64()?;
        m.experiment_tolerance = defined.then_some(experiment);
        let legal = |t: f64| (TOLERANCE_RANGE.0..=TOLERANCE_RANGE.1).contains(&t);
        if !legal(m.tolerance) || (defined && !legal(experiment)) {
            return Err(ModelError::CorruptState(format!(
                "invalid tolerance {} / {experiment}",
                m.tolerance
            )));
        }
        let mut u = [0.0; 3];
        r.f64s_into(&mut u)?;
        for ((row, var), v) in INPUTS.iter().zip(u) {
            let RealRow {
                name,
                unit,
                min,
                max,
                ..
            } = *row;
            if !(min..=max).contains(&v) {
                return Err(ModelError::CorruptState(format!(
                    "input {name} = {v} {unit} outside [{min}, {max}]"
                )));
            }
            match var {
                InputVar::UWg => m.inputs.u_wg = v,
                InputVar::Throttle => m.inputs.throttle = v,
                InputVar::Speed => m.inputs.speed = v,
            }
        }
        m.plant = None;
        if r.bool()? {
            let mut x = [0.0; N_STATES];
            r.f64s_into(&mut x)?;
            let mut wv = vec![0.0; WarmState::<N_STATES>::LEN];
            r.f64s_into(&mut wv)?;
            // Validates: finite, h_next ≥ 0, flags 0/1, integer age within bounds.
            let warm = WarmState::<N_STATES>::from_f64s(&wv).map_err(ModelError::CorruptState)?;
            let t = r.f64()?;
            if !t.is_finite() {
                return Err(ModelError::CorruptState(format!("invalid time {t}")));
            }
            let mut plant = Plant::new(m.params.clone());
            plant.set_rtol(m.rtol());
            plant
                .set_state(State::from_column_slice(&x))
                .map_err(|e| ModelError::CorruptState(e.to_string()))?;
            plant.set_warm_state(warm);
            plant.set_time(t);
            m.outputs = plant.outputs(&m.inputs);
            if let Some(name) = non_finite_output(&m.outputs) {
                return Err(ModelError::CorruptState(format!(
                    "the state gives a non-finite {name}"
                )));
            }
            m.plant = Some(plant);
        } else {
            m.outputs = Outputs::default();
        }
        m.envelope = Envelope {
            speed: r.bool()?,
            p_im: r.bool()?,
            omega_tc: r.bool()?,
        };
        m.outside = r.u32()?;
        *self = m;
        Ok(())
    }
}

impl ModelExchange for WastegateEngine {
    fn use_model_exchange(&mut self) {
        self.model_exchange = true;
    }

    fn set_time(&mut self, t: f64) {
        if let Some(p) = self.plant.as_mut() {
            p.set_time(t);
        }
    }

    fn continuous_states(&self, x: &mut [f64]) {
        match &self.plant {
            Some(p) => x.copy_from_slice(p.state().as_slice()),
            None => x.fill(f64::NAN),
        }
    }

    /// ω_tc is taken within [0, ω_max] (an integrator may step a little past the
    /// limit, where the acceleration is held at 0; Co-Simulation clamps it the same
    /// way after each step); other unphysical states are refused.
    fn set_continuous_states(&mut self, x: &[f64], _log: &mut dyn Log) -> Result<(), ModelError> {
        let Some(plant) = self.plant.as_mut() else {
            return Err(ModelError::NotInitialized);
        };
        let mut s = State::from_column_slice(x);
        s[OMEGA_TC] = s[OMEGA_TC].clamp(0.0, plant.params().omega_max);
        plant.set_state(s)?;
        self.outputs = plant.outputs(&self.inputs);
        Ok(())
    }

    fn derivatives(&self, dx: &mut [f64]) {
        match &self.plant {
            Some(p) => {
                let d = rhs::derivatives(p.params(), &self.inputs, p.state()).0;
                dx.copy_from_slice(d.as_slice());
            }
            None => dx.fill(f64::NAN),
        }
    }

    /// Pressures 1e5 Pa, temperatures 300 K (intake) and 1000 K (exhaust), ω_tc
    /// 1e4 rad/s, the actuator lags 10 %: the solver's own scaling.
    fn nominals(&self, nominal: &mut [f64]) {
        nominal.copy_from_slice(rhs::nominal().as_slice());
    }

    /// The envelope and output-range warnings of `do_step`, once per excursion.
    fn completed_integrator_step(&mut self, log: &mut dyn Log) {
        if let Some(p) = &self.plant {
            let env = p.envelope(&self.inputs);
            self.report_envelope(env, log);
            self.report_outputs(log);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::parameters::BIG_TURBO_JSON;
    use fmi_layer::variables::validate_table;

    #[test]
    fn table_is_consistent() {
        validate_table(&WastegateEngine::variables(), UNITS).unwrap();
    }

    struct Quiet;
    impl Log for Quiet {
        fn log(&mut self, _: Status, _: &str) {}
    }

    fn binding(name: &str) -> Binding {
        WastegateEngine::variables()
            .iter()
            .find(|v| v.name == name)
            .unwrap()
            .binding
    }

    /// Exact directional derivatives (dual numbers) of the derivatives and of every
    /// output w.r.t. every state and input, against central differences (Richardson-
    /// extrapolated, step 1e-4 of the known's nominal) at 50 seeded operating points:
    /// random inputs, the steady state with every pressure, temperature and ω_tc moved
    /// by up to ±3 % and the lags by up to ±5 %. An entry is smooth where the exact
    /// derivative changes by less than 1e-3 (relative) across the difference stencil
    /// x ± h (a kink or branch switch of max/min/clamp/flow direction inside the
    /// stencil changes it by O(1)); those entries must agree within 1e-6, relative to
    /// max(|exact|, 1e-4 · the row's largest entry scaled by the nominals).
    #[test]
    fn directional_derivatives_match_central_differences() {
        let par = Parameters::default();
        let d = crate::plant::Derived::new(&par);
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = move |lo: f64, hi: f64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            lo + (hi - lo) * (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let nominal = rhs::nominal();
        const N_KNOWNS: usize = N_STATES + 3;
        let input_nominal = [10.0, 10.0, 1000.0];
        let known_nominal = |j: usize| {
            if j < N_STATES {
                nominal[j]
            } else {
                input_nominal[j - N_STATES]
            }
        };
        let direction = |j: usize| {
            let mut v = State::zeros();
            let mut w = [0.0; 3];
            if j < N_STATES {
                v[j] = 1.0;
            } else {
                w[j - N_STATES] = 1.0;
            }
            (v, w)
        };
        let unknowns = |f: &State, o: &Outputs| -> Vec<f64> {
            f.iter()
                .copied()
                .chain(OUTPUTS.iter().map(|out| (out.get)(o)))
                .collect()
        };
        let (mut points, mut smooth, mut kinks, mut worst) = (0, 0, 0, 0.0_f64);
        while points < 50 {
            let u = Inputs {
                u_wg: uniform(0.0, 100.0),
                throttle: uniform(10.0, 100.0),
                speed: uniform(1500.0, 6000.0),
            };
            let Some(s) = crate::plant::steady::solve(&par, &u) else {
                continue;
            };
            let mut x = s.x;
            for j in 0..=OMEGA_TC {
                x[j] *= 1.0 + uniform(-0.03, 0.03);
            }
            x[Z1] += uniform(-5.0, 5.0);
            x[Z2] += uniform(-5.0, 5.0);
            points += 1;
            // columns of the exact Jacobian at x and at the stencil's ends, and the
            // extrapolated central difference
            let mut exact = vec![];
            let mut ends = vec![];
            let mut fd = vec![];
            for j in 0..N_KNOWNS {
                let (v, w) = direction(j);
                let h = 1e-4 * known_nominal(j);
                let at = |s: f64| {
                    let ui = Inputs {
                        u_wg: u.u_wg + s * w[0],
                        throttle: u.throttle + s * w[1],
                        speed: u.speed + s * w[2],
                    };
                    (x + v * s, ui)
                };
                let dual = |s: f64| {
                    let (xs, us) = at(s);
                    let wi = Inputs {
                        u_wg: w[0],
                        throttle: w[1],
                        speed: w[2],
                    };
                    let (f, o) = rhs::directional_derivative(&par, &d, &us, &xs, &v, &wi);
                    unknowns(&f, &o)
                };
                let value = |s: f64| {
                    let (xs, us) = at(s);
                    let (f, o) = rhs::derivatives(&par, &us, &xs);
                    unknowns(&f, &o)
                };
                let central = |k: f64| -> Vec<f64> {
                    let (a, b) = (value(k * h), value(-k * h));
                    a.iter()
                        .zip(&b)
                        .map(|(a, b)| (a - b) / (2.0 * k * h))
                        .collect()
                };
                let (c1, c2) = (central(1.0), central(0.5));
                fd.push(
                    c1.iter()
                        .zip(&c2)
                        .map(|(c1, c2)| (4.0 * c2 - c1) / 3.0)
                        .collect::<Vec<_>>(),
                );
                exact.push(dual(0.0));
                ends.push((dual(-h), dual(h)));
            }
            for i in 0..exact[0].len() {
                let row = (0..N_KNOWNS)
                    .map(|j| exact[j][i].abs() * known_nominal(j))
                    .fold(0.0, f64::max);
                for j in 0..N_KNOWNS {
                    let a = exact[j][i];
                    let scale = a.abs().max(1e-4 * row / known_nominal(j));
                    let (lo, hi) = (ends[j].0[i], ends[j].1[i]);
                    if (lo - a).abs() > 1e-3 * scale || (hi - a).abs() > 1e-3 * scale {
                        kinks += 1;
                        continue;
                    }
                    smooth += 1;
                    let e = if scale > 0.0 {
                        (a - fd[j][i]).abs() / scale
                    } else {
                        fd[j][i].abs()
                    };
                    assert!(
                        a.is_finite() && e <= 1e-6,
                        "entry ({i}, {j}): {a} vs {}",
                        fd[j][i]
                    );
                    worst = worst.max(e);
                }
            }
        }
        eprintln!("{smooth} smooth entries, worst relative error {worst:.2e}; {kinks} at kinks");
        // most of the Jacobian is smooth: the test cannot pass by skipping
        assert!(kinks * 20 < smooth, "{kinks} kinks, {smooth} smooth");
    }

    /// The declared dependencies of the derivatives and outputs are conservative: a
    /// perturbation of a state or input that is not declared changes nothing, at
    /// operating points across the envelope, with and without position dynamics.
    #[test]
    fn declared_dependencies_are_conservative() {
        let vars = WastegateEngine::variables();
        let declared = |b: Binding| WastegateEngine::dependencies(b).unwrap();
        let input_names = ["u_wg", "throttle", "speed"];
        for dynamics in [true, false] {
            for (u_wg, throttle, speed) in [
                (30.0, 100.0, 2500.0),
                (80.0, 40.0, 4500.0),
                (5.0, 100.0, 6000.0),
            ] {
                let par = Parameters {
                    position_dynamics: dynamics,
                    ..Parameters::default()
                };
                let u = Inputs {
                    u_wg,
                    throttle,
                    speed,
                };
                let mut x = crate::plant::steady::solve(&par, &u).unwrap().x;
                // off the steady state, lags apart, so that every path is active
                x[Z1] += 3.0;
                x[Z2] -= 2.0;
                x[P_ES] *= 1.02;
                let (f0, o0) = rhs::derivatives(&par, &u, &x);
                let check = |what: &str, f: State, o: Outputs| {
                    for (i, d) in DERIVATIVES.iter().enumerate() {
                        if f[i] != f0[i] {
                            assert!(
                                declared(Binding::Derivative(i)).contains(&what),
                                "{} depends on {what}",
                                d.0
                            );
                        }
                    }
                    for (i, Output { row, get, .. }) in OUTPUTS.iter().enumerate() {
                        if get(&o) != get(&o0) {
                            assert!(
                                declared(Binding::Output(i)).contains(&what),
                                "{} depends on {what}",
                                row.name
                            );
                        }
                    }
                };
                for j in 0..N_STATES {
                    let mut y = x;
                    y[j] += 1e-4 * rhs::nominal()[j];
                    let (f, o) = rhs::derivatives(&par, &u, &y);
                    check(STATE_NAMES[j], f, o);
                }
                for name in input_names {
                    let mut v = u;
                    match name {
                        "u_wg" => v.u_wg += 0.5,
                        "throttle" => v.throttle -= 0.5,
                        _ => v.speed += 5.0,
                    }
                    let (f, o) = rhs::derivatives(&par, &v, &x);
                    check(name, f, o);
                }
            }
        }
        // and the names are variables of the table
        for v in &vars {
            for n in WastegateEngine::dependencies(v.binding).unwrap_or_default() {
                assert!(vars.iter().any(|k| k.name == n), "{n}");
            }
        }
    }

    #[test]
    fn model_exchange_states_match_the_table_and_the_solver() {
        let vars = WastegateEngine::variables();
        fmi_layer::variables::validate_states(&vars, &MODEL_EXCHANGE).unwrap();
        let nominal = rhs::nominal();
        let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
        m.use_model_exchange();
        m.initialize(0.0, &mut Quiet).unwrap();
        let mut x = [0.0; N_STATES];
        m.continuous_states(&mut x);
        let mut n = [0.0; N_STATES];
        m.nominals(&mut n);
        for (i, name) in STATE_NAMES.iter().enumerate() {
            let v = vars.iter().find(|v| v.name == *name).unwrap();
            let Kind::Real {
                nominal: declared, ..
            } = v.kind
            else {
                panic!()
            };
            assert_eq!(declared, nominal[i], "{name}");
            assert_eq!(n[i], nominal[i]);
            assert_eq!(m.get_real(v.binding), x[i], "{name} reads the state");
        }
        // the derivative variables read the derivatives
        let mut dx = [0.0; N_STATES];
        x[P_C] *= 1.05;
        m.set_continuous_states(&x, &mut Quiet).unwrap();
        m.derivatives(&mut dx);
        let d = vars.iter().find(|v| v.name == "der(p_ac)").unwrap();
        assert_eq!(m.get_real(d.binding), dx[P_C]);
        assert!(dx[P_C] < 0.0, "a raised boost pressure falls back");
        assert_eq!(
            m.get_real(binding("p_ac")),
            x[P_C],
            "outputs follow the states"
        );
        // ω_tc past the limit is taken at the limit; a negative pressure is refused
        x[OMEGA_TC] = 1e9;
        m.set_continuous_states(&x, &mut Quiet).unwrap();
        let mut y = [0.0; N_STATES];
        m.continuous_states(&mut y);
        assert_eq!(y[OMEGA_TC], m.params.omega_max);
        x[OMEGA_TC] = 1e4;
        x[P_IM] = -5.0;
        assert!(m.set_continuous_states(&x, &mut Quiet).is_err());
    }

    #[test]
    fn checked_in_model_description_is_current() {
        let checked_in = include_str!("../../../modelDescription/WastegateEngine.xml");
        // The baseline FMU's: the built-in set, whose fingerprint its GUID carries.
        let m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
        let table = m.table();
        let xml = fmi_layer::model_description_of::<WastegateEngine>(
            WastegateEngine::info(),
            &table,
            &fmi_layer::guid_of(&m),
        );
        assert!(
            checked_in == xml,
            "modelDescription/WastegateEngine.xml is stale: run \
             `cargo run --release -p build-fmu -- --update-model-description`"
        );
    }

    #[test]
    fn resources_are_read_and_a_bad_key_is_named() {
        let dir = std::env::temp_dir().join(format!("wge-res-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(PARAMETER_FILE), BIG_TURBO_JSON).unwrap();
        let m = WastegateEngine::instantiate(Some(&dir), &mut Quiet).unwrap();
        assert_eq!(m.base.j_tc, 1.252e-4, "big_turbo's J_tc");
        let mut v: serde_json::Value = serde_json::from_str(BIG_TURBO_JSON).unwrap();
        v.as_object_mut().unwrap().remove("v_im");
        std::fs::write(dir.join(PARAMETER_FILE), v.to_string()).unwrap();
        let e = WastegateEngine::instantiate(Some(&dir), &mut Quiet).unwrap_err();
        assert!(
            e.to_string().contains(PARAMETER_FILE) && e.to_string().contains("v_im"),
            "{e}"
        );
        std::fs::write(dir.join(PARAMETER_FILE), "{ not json").unwrap();
        assert!(WastegateEngine::instantiate(Some(&dir), &mut Quiet).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// What an importer that writes every start value of the description back
    /// before initialization gets: exactly the FMU's own set, never a hybrid.
    #[test]
    fn writing_every_start_value_back_gives_exactly_the_fmus_set() {
        let dir = std::env::temp_dir().join(format!("wge-big-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(PARAMETER_FILE), BIG_TURBO_JSON).unwrap();
        let mut m = WastegateEngine::instantiate(Some(&dir), &mut Quiet).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        let big = Parameters::from_json(BIG_TURBO_JSON).unwrap();
        assert_ne!(big.d_c, Parameters::default().d_c);
        for v in m.table() {
            match (v.causality, v.kind) {
                (Causality::Parameter, Kind::Real { start: Some(x), .. }) => {
                    m.set_real(v.binding, x, &mut Quiet).unwrap()
                }
                (Causality::Parameter, Kind::Boolean { start: Some(x) }) => {
                    m.set_boolean(v.binding, x, &mut Quiet).unwrap()
                }
                _ => {}
            }
        }
        assert_eq!(m.params, big);
        assert_eq!(m.get_real(binding("D_c")), big.d_c);
        assert_eq!(m.get_real(binding("J_tc")), big.j_tc);
        // The two descriptions differ in their start values and in the last 16 hex
        // digits of their GUIDs (the fingerprint of the parameter file: issue 22),
        // and an FMUstate of one set is refused by the other.
        let base = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
        let xml = |m: &WastegateEngine| {
            fmi_layer::model_description_of::<WastegateEngine>(
                WastegateEngine::info(),
                &m.table(),
                &fmi_layer::guid_of(m),
            )
        };
        assert_ne!(xml(&m), xml(&base));
        let (g_big, g_base) = (fmi_layer::guid_of(&m), fmi_layer::guid_of(&base));
        assert!(xml(&m).contains(&g_big) && xml(&base).contains(&g_base));
        assert_ne!(g_big, g_base);
        let interface = fmi_layer::guid::<WastegateEngine>();
        assert_eq!(g_big[..20], interface[..20]);
        assert!(g_big.ends_with(&format!(
            "{:04x}-{:012x}}}",
            file_fingerprint(BIG_TURBO_JSON) >> 48,
            file_fingerprint(BIG_TURBO_JSON) & 0xffff_ffff_ffff
        )));
        // The built-in set is the baseline file's: the baseline FMU's GUID.
        assert_eq!(
            base.loaded().unwrap().fingerprint,
            file_fingerprint(BASELINE_JSON)
        );
        assert!(base.loaded().unwrap().origin.contains("built-in baseline"));
        assert!(m.loaded().unwrap().origin.contains(PARAMETER_FILE));
        let mut w = Writer::new();
        m.save(&mut w);
        let bytes = w.into_bytes();
        let mut other = base.clone();
        let e = other.load(&mut Reader::new(&bytes)).unwrap_err();
        assert!(e.to_string().contains("another parameter set"), "{e}");
        let mut same = m.clone();
        same.load(&mut Reader::new(&bytes)).unwrap();
    }

    #[test]
    fn explicit_parameters_are_applied_over_the_base_set() {
        let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
        m.set_real(binding("J_tc"), 5e-5, &mut Quiet).unwrap();
        assert_eq!(m.get_real(binding("J_tc")), 5e-5);
        assert_eq!(m.get_real(binding("D_c")), m.base.d_c);
        m.set_boolean(binding("position_dynamics"), false, &mut Quiet)
            .unwrap();
        assert!(!m.get_boolean(binding("position_dynamics")));
        assert!(m.get_boolean(binding("small_opening_correction")));
    }

    #[test]
    fn the_experiment_tolerance_wins_whichever_is_set_last() {
        for parameter_last in [false, true] {
            let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
            if parameter_last {
                m.set_experiment_tolerance(1e-7, &mut Quiet).unwrap();
                m.set_real(binding("tolerance"), 1e-3, &mut Quiet).unwrap();
            } else {
                m.set_real(binding("tolerance"), 1e-3, &mut Quiet).unwrap();
                m.set_experiment_tolerance(1e-7, &mut Quiet).unwrap();
            }
            assert_eq!(m.rtol(), 1e-7, "parameter set last: {parameter_last}");
            assert_eq!(
                m.get_real(binding("tolerance")),
                1e-3,
                "the parameter reads back"
            );
            // and it survives an FMUstate
            let mut w = Writer::new();
            m.save(&mut w);
            let bytes = w.into_bytes();
            let mut n = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
            n.load(&mut Reader::new(&bytes)).unwrap();
            assert_eq!(n.rtol(), 1e-7);
        }
        let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
        m.set_real(binding("tolerance"), 1e-3, &mut Quiet).unwrap();
        assert_eq!(
            m.rtol(),
            1e-3,
            "without an experiment tolerance the parameter rules"
        );
    }

    #[test]
    fn initialization_is_at_steady_state_and_save_load_round_trips() {
        let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
        m.initialize(0.0, &mut Quiet).unwrap();
        let p0 = m.get_real(binding("p_ac"));
        assert!((p0 / 1e3 - 162.7).abs() < 0.02 * 162.7, "p_ac = {p0}");
        m.do_step(0.0, 0.1, &mut Quiet).unwrap();
        assert!((m.get_real(binding("p_ac")) - p0).abs() < 1.0);
        // The saved state must carry a reused Jacobian for this test to mean much.
        assert!(m.plant.as_ref().unwrap().warm_state().jac_valid);
        let mut w = Writer::new();
        m.save(&mut w);
        let bytes = w.into_bytes();
        let mut n = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
        let mut r = Reader::new(&bytes);
        n.load(&mut r).unwrap();
        r.finish().unwrap();
        m.set_real(binding("u_wg"), 50.0, &mut Quiet).unwrap();
        n.set_real(binding("u_wg"), 50.0, &mut Quiet).unwrap();
        m.do_step(0.1, 0.5, &mut Quiet).unwrap();
        n.do_step(0.1, 0.5, &mut Quiet).unwrap();
        assert_eq!(
            m.get_real(binding("p_ac")).to_bits(),
            n.get_real(binding("p_ac")).to_bits()
        );
        // A truncated payload leaves the model untouched.
        let before = format!("{n:?}");
        assert!(n.load(&mut Reader::new(&bytes[..bytes.len() - 3])).is_err());
        assert_eq!(before, format!("{n:?}"));
    }

    /// Envelope warnings: one per excursion (none while it lasts), with the limits
    /// of the parameters in use in the text.
    #[test]
    fn envelope_warning_once_with_the_limits_in_use() {
        struct Capture(Vec<String>);
        impl Log for Capture {
            fn log(&mut self, s: Status, m: &str) {
                if s == Status::Warning {
                    self.0.push(m.to_string());
                }
            }
        }
        let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
        m.params.n_env_max = 3000.0;
        m.set_real(binding("speed"), 3500.0, &mut Quiet).unwrap();
        let mut log = Capture(Vec::new());
        m.initialize(0.0, &mut log).unwrap();
        for k in 0..5 {
            m.do_step(0.01 * k as f64, 0.01, &mut log).unwrap();
        }
        assert_eq!(log.0.len(), 1, "{:?}", log.0);
        assert!(
            log.0[0].contains("3500 rpm outside the validated 1500-3000 rpm"),
            "{:?}",
            log.0
        );
        m.set_real(binding("speed"), 2800.0, &mut Quiet).unwrap();
        m.do_step(0.05, 0.01, &mut log).unwrap();
        m.set_real(binding("speed"), 3100.0, &mut Quiet).unwrap();
        m.do_step(0.06, 0.01, &mut log).unwrap();
        assert_eq!(log.0.len(), 2, "{:?}", log.0);
    }

    #[test]
    fn fmi_parameters_have_the_ranges_of_the_parameter_table() {
        let vars = WastegateEngine::variables();
        let mut n = 0;
        for v in &vars {
            if let (Binding::Param(i), Kind::Real { min, max, unit, .. }) = (v.binding, v.kind) {
                let s = &REALS[i];
                assert_eq!((min, max, unit), (s.min, s.max, s.unit), "{}", v.name);
                assert_eq!(Some(v.name), s.fmi.map(|f| f.name));
                n += 1;
            }
        }
        assert_eq!(n, REALS.iter().filter(|s| s.fmi.is_some()).count());
        // a value outside the range is refused by the model too (not only by fmi2SetReal)
        let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
        let e = m.set_real(binding("k_wg"), 0.5, &mut Quiet).unwrap_err();
        assert!(
            e.to_string().contains("`k_wg`") && e.to_string().contains("0.5"),
            "{e}"
        );
    }

    #[test]
    fn a_forged_state_outside_the_ranges_is_refused() {
        let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
        m.initialize(0.0, &mut Quiet).unwrap();
        let save = |m: &WastegateEngine| {
            let mut w = Writer::new();
            m.save(&mut w);
            w.into_bytes()
        };
        let good = save(&m);
        let mut n = m.clone();
        n.load(&mut Reader::new(&good)).unwrap();
        // an input outside its range
        let mut forged = m.clone();
        forged.inputs.u_wg = -1.7e308;
        let e = n.load(&mut Reader::new(&save(&forged))).unwrap_err();
        assert!(e.to_string().contains("u_wg"), "{e}");
        let mut forged = m.clone();
        forged.inputs.speed = 0.0;
        assert!(n.load(&mut Reader::new(&save(&forged))).is_err());
        // an explicit parameter outside its range
        let mut forged = m.clone();
        let i = REALS.iter().position(|s| s.key == "v_im").unwrap();
        forged.overrides.push(Override::Real(i, 1e308));
        let e = n.load(&mut Reader::new(&save(&forged))).unwrap_err();
        assert!(
            e.to_string().contains("`v_im`") && e.to_string().contains("1e308"),
            "{e}"
        );
        // an index past the table
        let mut forged = m.clone();
        forged.overrides.push(Override::Real(REALS.len(), 1.0));
        assert!(n.load(&mut Reader::new(&save(&forged))).is_err());
    }

    #[test]
    fn an_output_outside_its_range_is_reported_once_per_excursion() {
        struct Count(usize);
        impl Log for Count {
            fn log(&mut self, s: Status, m: &str) {
                if s == Status::Warning && m.contains("declared range") {
                    self.0 += 1;
                }
            }
        }
        let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
        m.initialize(0.0, &mut Quiet).unwrap();
        let mut log = Count(0);
        m.outputs.tq_e = 2e4;
        m.report_outputs(&mut log);
        m.report_outputs(&mut log);
        assert_eq!(log.0, 1);
        m.outputs.tq_e = 100.0;
        m.report_outputs(&mut log);
        m.outputs.tq_e = -2e4;
        m.report_outputs(&mut log);
        assert_eq!(log.0, 2);
    }
}
