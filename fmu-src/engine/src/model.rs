//! The WastegateEngine FMU: binds the [`plant`](crate::plant) to the generic
//! [`fmi2`](fmi2) layer. Everything an importer sees is in the variable table
//! built here: inputs, outputs, parameters, with units and bounds.

use crate::plant::{Envelope, Inputs, Outputs, Parameters, Plant, State, N_STATES};
use crate::solver::WarmState;
use fmi2::{
    Capabilities, Causality, Initial, Kind, Log, Model, ModelInfo, Reader, Status, StepError,
    UnitDefinition, Variability, Variable, Writer,
};
use std::path::Path;

/// The names of the shipped parameter sets; `resources/<name>.json` each.
pub const PARAMETER_SETS: [&str; 2] = ["baseline", "big_turbo"];

/// Default relative tolerance of the integrator (the plant's default).
pub const DEFAULT_RTOL: f64 = crate::plant::DEFAULT_RTOL;

/// Valid range of the engine speed input [rpm]; beyond it the input is clamped.
pub const SPEED_RANGE: (f64, f64) = (500.0, 7000.0);

/// Start values of the inputs: WOT at 2500 rpm, u_wg 30 % (spec §6.1).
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
    /// An output, read from the plant's [`Outputs`].
    Output(OutputFn),
    /// A Real field of [`Parameters`], by its JSON key.
    Param(&'static str),
    /// A Boolean field of [`Parameters`], by its JSON key.
    Switch(&'static str),
    /// The parameter set's name.
    ParameterSet,
    /// The integrator's relative tolerance.
    Tolerance,
}

/// The common attributes of a Real variable: name, unit, display unit, min, max,
/// nominal, description.
type RealRow = (
    &'static str,
    &'static str,
    Option<&'static str>,
    f64,
    f64,
    f64,
    &'static str,
);

/// Reads one output.
type OutputFn = fn(&Outputs) -> f64;

const P_MAX: f64 = 2.0e6;
const T_MAX: f64 = 3000.0;

/// The inputs (spec §1), with their start values in [`START_INPUTS`].
const INPUTS: &[(RealRow, InputVar)] = &[
    (("u_wg", "%", None, 0.0, 100.0, 50.0, "Wastegate duty cycle u_wg; higher closes the wastegate (more boost); below u_min p_wg = p_ac. Clamped to [0, 100] %"), InputVar::UWg),
    (("throttle", "%", None, 0.0, 100.0, 50.0, "Throttle position, % of full opening. Clamped to [0, 100] %"), InputVar::Throttle),
    (("speed", "rpm", None, SPEED_RANGE.0, SPEED_RANGE.1, 3000.0, "Engine speed (prescribed). Validated 1500-6000 rpm (a warning outside); clamped to [500, 7000] rpm"), InputVar::Speed),
];

/// The outputs (spec §1).
const OUTPUTS: &[(RealRow, OutputFn)] = &[
    (
        (
            "p_ac",
            "Pa",
            Some("kPa"),
            0.0,
            P_MAX,
            1e5,
            "Boost pressure after the compressor p_ac = p_c (the controlled variable)",
        ),
        |o| o.p_ac,
    ),
    (
        (
            "x_wg",
            "%",
            None,
            0.0,
            100.0,
            10.0,
            "Wastegate position x_wg (0 = closed, 100 = fully open)",
        ),
        |o| o.x_wg,
    ),
    (
        (
            "p_wg",
            "Pa",
            Some("kPa"),
            0.0,
            P_MAX,
            1e5,
            "Wastegate actuator pressure p_wg (paper eq. 4)",
        ),
        |o| o.p_wg,
    ),
    (
        (
            "p_bc",
            "Pa",
            Some("kPa"),
            0.0,
            P_MAX,
            1e5,
            "Pressure before the compressor p_bc = p_af",
        ),
        |o| o.p_bc,
    ),
    (
        (
            "p_ic",
            "Pa",
            Some("kPa"),
            0.0,
            P_MAX,
            1e5,
            "Pressure after the intercooler, before the throttle p_ic",
        ),
        |o| o.p_ic,
    ),
    (
        (
            "p_im",
            "Pa",
            Some("kPa"),
            0.0,
            P_MAX,
            1e5,
            "Intake manifold pressure p_im",
        ),
        |o| o.p_im,
    ),
    (
        (
            "T_im",
            "K",
            Some("degC"),
            0.0,
            T_MAX,
            300.0,
            "Intake manifold temperature T_im",
        ),
        |o| o.t_im,
    ),
    (
        (
            "p_em",
            "Pa",
            Some("kPa"),
            0.0,
            P_MAX,
            1e5,
            "Exhaust manifold pressure p_em",
        ),
        |o| o.p_em,
    ),
    (
        (
            "T_em",
            "K",
            Some("degC"),
            0.0,
            T_MAX,
            1000.0,
            "Exhaust manifold temperature T_em",
        ),
        |o| o.t_em,
    ),
    (
        (
            "omega_tc",
            "rad/s",
            Some("rpm"),
            0.0,
            1e5,
            1e4,
            "Turbocharger shaft speed omega_tc",
        ),
        |o| o.omega_tc,
    ),
    (
        (
            "W_af",
            "kg/s",
            None,
            -10.0,
            10.0,
            0.1,
            "Air mass flow through the air filter W_af",
        ),
        |o| o.w_af,
    ),
    (
        (
            "W_c",
            "kg/s",
            None,
            -10.0,
            10.0,
            0.1,
            "Compressor mass flow W_c",
        ),
        |o| o.w_c,
    ),
    (
        (
            "W_wg",
            "kg/s",
            None,
            -10.0,
            10.0,
            0.01,
            "Wastegate mass flow W_wg",
        ),
        |o| o.w_wg,
    ),
    (
        ("Tq_e", "N.m", None, -1e4, 1e4, 200.0, "Engine torque Tq_e"),
        |o| o.tq_e,
    ),
];

/// The Real parameters users tune (spec §0: volumes, turbo, actuator), each a field
/// of [`Parameters`] named by its JSON key. The start value is the `baseline` set's;
/// choosing another `parameter_set` changes the value of every parameter not set
/// explicitly.
const PARAMS: &[(RealRow, &str)] = &[
    (
        (
            "p_amb",
            "Pa",
            Some("kPa"),
            5e4,
            1.2e5,
            1e5,
            "Ambient pressure p_amb",
        ),
        "p_amb",
    ),
    (
        (
            "T_amb",
            "K",
            Some("degC"),
            230.0,
            330.0,
            300.0,
            "Ambient temperature T_amb (also the intercooler coolant temperature)",
        ),
        "t_amb",
    ),
    (
        (
            "lambda",
            "1",
            None,
            0.7,
            1.5,
            1.0,
            "Air/fuel equivalence ratio lambda",
        ),
        "lambda",
    ),
    (
        (
            "dtheta",
            "deg",
            None,
            -40.0,
            10.0,
            10.0,
            "Spark advance from MBT (0 = MBT; negative = retard), eq. E18",
        ),
        "dtheta",
    ),
    (
        (
            "V_af",
            "m3",
            None,
            1e-4,
            0.1,
            1e-2,
            "Volume after the air filter V_af",
        ),
        "v_af",
    ),
    (
        (
            "V_c",
            "m3",
            None,
            1e-4,
            0.1,
            1e-2,
            "Volume after the compressor V_c",
        ),
        "v_c",
    ),
    (
        (
            "V_ic",
            "m3",
            None,
            1e-4,
            0.1,
            1e-2,
            "Volume after the intercooler V_ic",
        ),
        "v_ic",
    ),
    (
        (
            "V_im",
            "m3",
            None,
            1e-4,
            0.1,
            1e-3,
            "Intake manifold volume V_im",
        ),
        "v_im",
    ),
    (
        (
            "V_em",
            "m3",
            None,
            1e-4,
            0.1,
            1e-3,
            "Exhaust manifold volume V_em",
        ),
        "v_em",
    ),
    (
        (
            "V_es",
            "m3",
            None,
            1e-4,
            0.2,
            1e-2,
            "Exhaust system volume V_es",
        ),
        "v_es",
    ),
    (
        (
            "D_c",
            "m",
            None,
            0.01,
            0.2,
            0.04,
            "Compressor wheel diameter D_c",
        ),
        "d_c",
    ),
    (
        (
            "D_t",
            "m",
            None,
            0.01,
            0.2,
            0.04,
            "Turbine wheel diameter D_t",
        ),
        "d_t",
    ),
    (
        (
            "J_tc",
            "kg.m2",
            None,
            1e-7,
            1e-2,
            1e-4,
            "Turbocharger inertia J_tc",
        ),
        "j_tc",
    ),
    (
        (
            "xi_tc",
            "N.m.s/rad",
            None,
            0.0,
            1e-3,
            1e-6,
            "Turbo shaft friction coefficient xi_tc",
        ),
        "xi_tc",
    ),
    (
        (
            "omega_max",
            "rad/s",
            Some("rpm"),
            1e3,
            5e4,
            2e4,
            "Maximum turbo speed omega_max (the state saturates there)",
        ),
        "omega_max",
    ),
    (
        (
            "CdA_wg",
            "m2",
            None,
            0.0,
            0.01,
            1e-4,
            "Effective full-open wastegate area C_d,wg*A_wg,max (eq. E26)",
        ),
        "cd_a_wg",
    ),
    (
        (
            "u_min",
            "%",
            None,
            0.0,
            100.0,
            10.0,
            "Duty cycle below which p_wg = p_ac (paper eq. 4)",
        ),
        "u_min",
    ),
    (
        (
            "u_max",
            "%",
            None,
            0.0,
            100.0,
            100.0,
            "Duty cycle above which p_wg = p_bc (paper eq. 4)",
        ),
        "u_max",
    ),
    (
        (
            "kappa",
            "1",
            None,
            -1.0,
            1.0,
            1.0,
            "Shape of the p_wg parabola between u_min and u_max (0 = linear; eq. 4)",
        ),
        "kappa",
    ),
    (
        (
            "k_wg",
            "%/Pa",
            None,
            0.0,
            1.0,
            1e-3,
            "Actuator gain k of the static position (paper eq. 1)",
        ),
        "k_wg",
    ),
    (
        (
            "p0_ref",
            "Pa",
            Some("kPa"),
            5e4,
            5e5,
            1e5,
            "Actuator opening pressure p0 at low speed (paper eq. 1)",
        ),
        "p0_ref",
    ),
    (
        (
            "p0_slope",
            "Pa/rpm",
            None,
            -1e3,
            1e3,
            10.0,
            "Slope of p0(N) between n_p0_lo and n_p0_hi",
        ),
        "p0_slope",
    ),
    (
        (
            "A_wg",
            "%",
            None,
            0.0,
            50.0,
            5.0,
            "Oscillation amplitude A of the small-opening correction (paper eqs. 2-3)",
        ),
        "amp_a",
    ),
    (
        (
            "beta_wg",
            "1",
            None,
            1.0,
            20.0,
            3.0,
            "Zero factor beta of the position dynamics H(s) (paper eq. 6), beta > 1",
        ),
        "beta_wg",
    ),
    (
        (
            "T_wg",
            "s",
            None,
            1e-3,
            10.0,
            0.25,
            "Time constant T of the position dynamics H(s) (paper eq. 6)",
        ),
        "t_wg",
    ),
];

/// Boolean parameters: FMI name, JSON key, description.
const SWITCHES: &[(&str, &str, &str)] = &[
    ("small_opening_correction", "small_opening_correction", "Small-opening correction of the wastegate position (paper eqs. 2-3) on"),
    ("position_dynamics", "position_dynamics", "Wastegate position dynamics H(s) = (beta T s + 1)/(T s + 1)^2 (paper eq. 6) on; off = static position"),
];

/// A unit: name, exponents of (kg, m, s, A, K, mol, cd, rad), factor to the base
/// unit, display units.
const fn unit(
    name: &'static str,
    exponents: [i8; 8],
    factor: f64,
    display: &'static [(&'static str, f64, f64)],
) -> UnitDefinition {
    UnitDefinition {
        name,
        exponents,
        factor,
        offset: 0.0,
        display,
    }
}

/// The units of the table.
pub const UNITS: &[UnitDefinition] = &[
    unit(
        "Pa",
        [1, -1, -2, 0, 0, 0, 0, 0],
        1.0,
        &[("kPa", 1e-3, 0.0), ("bar", 1e-5, 0.0)],
    ),
    unit(
        "K",
        [0, 0, 0, 0, 1, 0, 0, 0],
        1.0,
        &[("degC", 1.0, -273.15)],
    ),
    unit(
        "rpm",
        [0, 0, -1, 0, 0, 0, 0, 1],
        std::f64::consts::PI / 30.0,
        &[],
    ),
    unit(
        "rad/s",
        [0, 0, -1, 0, 0, 0, 0, 1],
        1.0,
        &[("rpm", 30.0 / std::f64::consts::PI, 0.0)],
    ),
    unit("%", [0; 8], 0.01, &[]),
    unit("1", [0; 8], 1.0, &[]),
    unit("kg/s", [1, 0, -1, 0, 0, 0, 0, 0], 1.0, &[]),
    unit("N.m", [1, 2, -2, 0, 0, 0, 0, 0], 1.0, &[]),
    unit("kg.m2", [1, 2, 0, 0, 0, 0, 0, 0], 1.0, &[]),
    unit("N.m.s/rad", [1, 2, -1, 0, 0, 0, 0, -1], 1.0, &[]),
    unit("m", [0, 1, 0, 0, 0, 0, 0, 0], 1.0, &[("mm", 1e3, 0.0)]),
    unit("m2", [0, 2, 0, 0, 0, 0, 0, 0], 1.0, &[]),
    unit("m3", [0, 3, 0, 0, 0, 0, 0, 0], 1.0, &[("l", 1e3, 0.0)]),
    unit("s", [0, 0, 1, 0, 0, 0, 0, 0], 1.0, &[]),
    unit(
        "deg",
        [0, 0, 0, 0, 0, 0, 0, 1],
        std::f64::consts::PI / 180.0,
        &[],
    ),
    unit(
        "%/Pa",
        [-1, 1, 2, 0, 0, 0, 0, 0],
        0.01,
        &[("%/kPa", 1e3, 0.0)],
    ),
    unit(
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
    capabilities: Capabilities { variable_step: true },
};

/// A Real variable of the table (its value reference is assigned in [`build_table`]).
fn real(
    row: RealRow,
    causality: Causality,
    start: Option<f64>,
    binding: Binding,
) -> Variable<Binding> {
    let (name, unit, display_unit, min, max, nominal, description) = row;
    let (variability, initial) = causality.default_variability();
    Variable {
        vr: 0,
        name,
        causality,
        variability,
        initial,
        kind: Kind::Real {
            start,
            unit,
            display_unit,
            min,
            max,
            nominal,
        },
        description,
        binding,
    }
}

fn input_start(var: InputVar) -> f64 {
    WastegateEngine::input(&START_INPUTS, var)
}

fn build_table() -> Vec<Variable<Binding>> {
    let defaults = serde_json::to_value(Parameters::default()).unwrap_or_default();
    let default_field = |key: &str| defaults.get(key).cloned().unwrap_or_default();
    let mut rows = Vec::new();
    for &(row, var) in INPUTS {
        rows.push(real(
            row,
            Causality::Input,
            Some(input_start(var)),
            Binding::Input(var),
        ));
    }
    for &(row, get) in OUTPUTS {
        rows.push(real(row, Causality::Output, None, Binding::Output(get)));
    }
    rows.push(Variable {
        vr: 0,
        name: "parameter_set",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        kind: Kind::String { start: Some(PARAMETER_SETS[0]), allowed: &PARAMETER_SETS },
        description: "Parameter set: \"baseline\" (spec section 4) or \"big_turbo\" (bigger, slower turbo). Parameters not set explicitly take the set's values",
        binding: Binding::ParameterSet,
    });
    rows.push(real(
        ("tolerance", "1", None, 1e-12, 1e-2, 1e-5, "Relative tolerance of the internal stiff integrator; when fmi2SetupExperiment defines a tolerance, that one is used instead, whichever is set last"),
        Causality::Parameter,
        Some(DEFAULT_RTOL),
        Binding::Tolerance,
    ));
    for &(name, key, d) in SWITCHES {
        rows.push(Variable {
            vr: 0,
            name,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            kind: Kind::Boolean {
                start: default_field(key).as_bool(),
            },
            description: d,
            binding: Binding::Switch(key),
        });
    }
    for &(row, key) in PARAMS {
        rows.push(real(
            row,
            Causality::Parameter,
            default_field(key).as_f64(),
            Binding::Param(key),
        ));
    }
    for (i, r) in rows.iter_mut().enumerate() {
        r.vr = i as u32;
    }
    rows
}

/// The engine model behind the FMI layer.
#[derive(Clone, Debug)]
pub struct WastegateEngine {
    /// The shipped sets, as loaded at instantiation (baseline, big_turbo).
    sets: [Parameters; 2],
    /// Index of the chosen set in [`PARAMETER_SETS`].
    set: usize,
    /// Parameters the user set explicitly, applied over the chosen set.
    overrides: Vec<(&'static str, serde_json::Value)>,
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
}

/// The parameter sets as shipped, compiled in for importers that give no resources.
const EMBEDDED_SETS: [&str; 2] = [
    include_str!("../resources/baseline.json"),
    include_str!("../resources/big_turbo.json"),
];

/// Read parameter set `i` from the resources folder, or the compiled-in copy when
/// there is none.
fn read_set(dir: Option<&Path>, i: usize) -> Result<Parameters, String> {
    let name = PARAMETER_SETS[i];
    let (origin, text) = match dir {
        Some(dir) => {
            let path = dir.join(format!("{name}.json"));
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
            (path.display().to_string(), text)
        }
        None => (
            format!("built-in {name}.json"),
            EMBEDDED_SETS[i].to_string(),
        ),
    };
    let p = Parameters::from_json(&text).map_err(|e| format!("{origin}: {e}"))?;
    p.validate().map_err(|e| format!("{origin}: {e}"))?;
    Ok(p)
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

    fn rebuild_params(&mut self) -> Result<(), String> {
        let mut v = serde_json::to_value(&self.sets[self.set]).map_err(|e| e.to_string())?;
        for (k, x) in &self.overrides {
            v[*k] = x.clone();
        }
        self.params = serde_json::from_value(v).map_err(|e| e.to_string())?;
        Ok(())
    }

    fn set_override(&mut self, key: &'static str, value: serde_json::Value) -> Result<(), String> {
        self.overrides.retain(|(k, _)| *k != key);
        self.overrides.push((key, value));
        self.rebuild_params()
    }

    fn param_field(&self, key: &str) -> serde_json::Value {
        serde_json::to_value(&self.params)
            .ok()
            .and_then(|v| v.get(key).cloned())
            .unwrap_or(serde_json::Value::Null)
    }

    /// Log a warning for each envelope flag that has just become true.
    fn report_envelope(&mut self, now: Envelope, log: &mut dyn Log) {
        let checks = [
            (
                now.speed,
                self.envelope.speed,
                format!(
                    "engine speed {} rpm outside the validated 1500-6000 rpm",
                    self.inputs.speed
                ),
            ),
            (
                now.p_im,
                self.envelope.p_im,
                format!(
                    "intake manifold pressure {:.1} kPa outside the validated 25-200 kPa",
                    self.outputs.p_im / 1e3
                ),
            ),
            (
                now.omega_tc,
                self.envelope.omega_tc,
                format!(
                    "turbo speed at its limit ({:.0} rad/s)",
                    self.outputs.omega_tc
                ),
            ),
        ];
        for (on, was, msg) in checks {
            if on && !was {
                log.log(Status::Warning, &msg);
            }
        }
        self.envelope = now;
    }
}

impl Model for WastegateEngine {
    type Binding = Binding;

    /// 2: parameters, the tolerance parameter and the experiment's tolerance, inputs,
    /// plant state, the integrator's warm state (h_next and the reused Jacobian),
    /// envelope flags.
    const STATE_VERSION: u32 = 2;

    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn documentation() -> &'static str {
        include_str!("documentation.html")
    }

    /// The outputs are those of the plant state at the last communication point; a
    /// new input value acts only through the next `do_step`.
    fn output_dependencies(_b: Binding) -> Option<&'static [&'static str]> {
        Some(&[])
    }

    fn variables() -> Vec<Variable<Binding>> {
        build_table()
    }

    fn units() -> &'static [UnitDefinition] {
        UNITS
    }

    fn instantiate(resources: Option<&Path>, log: &mut dyn Log) -> Result<Self, String> {
        if resources.is_none() {
            log.log(
                Status::Ok,
                "no resources folder: using the built-in parameter sets",
            );
        }
        let sets = [read_set(resources, 0)?, read_set(resources, 1)?];
        Ok(WastegateEngine {
            params: sets[0].clone(),
            sets,
            set: 0,
            overrides: Vec::new(),
            tolerance: DEFAULT_RTOL,
            experiment_tolerance: None,
            inputs: START_INPUTS,
            plant: None,
            outputs: Outputs::default(),
            envelope: Envelope::default(),
        })
    }

    fn get_real(&self, b: Binding) -> f64 {
        match b {
            Binding::Input(var) => Self::input(&self.inputs, var),
            Binding::Output(get) => get(&self.outputs),
            Binding::Param(key) => self.param_field(key).as_f64().unwrap_or(f64::NAN),
            Binding::Tolerance => self.tolerance,
            Binding::Switch(_) | Binding::ParameterSet => f64::NAN,
        }
    }

    fn get_boolean(&self, b: Binding) -> bool {
        match b {
            Binding::Switch(key) => self.param_field(key).as_bool().unwrap_or(false),
            _ => false,
        }
    }

    fn get_string(&self, b: Binding) -> String {
        match b {
            Binding::ParameterSet => PARAMETER_SETS[self.set].to_string(),
            _ => String::new(),
        }
    }

    fn set_real(&mut self, b: Binding, v: f64, _log: &mut dyn Log) -> Result<(), String> {
        match b {
            Binding::Input(InputVar::UWg) => self.inputs.u_wg = v,
            Binding::Input(InputVar::Throttle) => self.inputs.throttle = v,
            Binding::Input(InputVar::Speed) => self.inputs.speed = v,
            Binding::Param(key) => self.set_override(key, serde_json::Value::from(v))?,
            Binding::Tolerance => self.tolerance = v,
            other => return Err(format!("{other:?} is not a settable Real")),
        }
        Ok(())
    }

    fn set_boolean(&mut self, b: Binding, v: bool, _log: &mut dyn Log) -> Result<(), String> {
        match b {
            Binding::Switch(key) => self.set_override(key, serde_json::Value::from(v)),
            other => Err(format!("{other:?} is not a Boolean")),
        }
    }

    fn set_string(&mut self, b: Binding, v: &str, _log: &mut dyn Log) -> Result<(), String> {
        match b {
            Binding::ParameterSet => {
                self.set = PARAMETER_SETS
                    .iter()
                    .position(|s| *s == v)
                    .ok_or_else(|| format!("unknown parameter set {v:?}"))?;
                self.rebuild_params()
            }
            other => Err(format!("{other:?} is not a String")),
        }
    }

    fn set_experiment_tolerance(
        &mut self,
        tolerance: f64,
        log: &mut dyn Log,
    ) -> Result<(), String> {
        let t = tolerance.clamp(1e-12, 1e-2);
        self.experiment_tolerance = Some(t);
        log.log(
            Status::Ok,
            &format!("integrator tolerance {t} from fmi2SetupExperiment (overrides the tolerance parameter)"),
        );
        Ok(())
    }

    fn initialize(&mut self, _start_time: f64, log: &mut dyn Log) -> Result<(), String> {
        self.params.validate()?;
        let mut plant = Plant::new(self.params.clone());
        plant.set_rtol(self.rtol());
        plant
            .initialize_steady(&self.inputs)
            .map_err(|e| e.to_string())?;
        self.outputs = plant.outputs(&self.inputs);
        let env = plant.envelope(&self.inputs);
        self.plant = Some(plant);
        self.envelope = Envelope::default();
        self.report_envelope(env, log);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &mut dyn Log) -> Result<(), StepError> {
        let Some(plant) = self.plant.as_mut() else {
            return Err(StepError::Error("the model is not initialized".into()));
        };
        let before = plant.clone();
        if let Err(e) = plant.advance(&self.inputs, h) {
            *plant = before;
            return Err(StepError::Discard {
                last_successful_time: t,
                message: format!("integration failed ({e}); the state is kept at t = {t} s"),
            });
        }
        let outputs = plant.outputs(&self.inputs);
        let env = plant.envelope(&self.inputs);
        if !OUTPUTS.iter().all(|(_, get)| get(&outputs).is_finite()) {
            *plant = before;
            return Err(StepError::Discard {
                last_successful_time: t,
                message: "non-finite outputs; the state is kept at the start of the step".into(),
            });
        }
        self.outputs = outputs;
        self.report_envelope(env, log);
        Ok(())
    }

    fn save(&self, w: &mut Writer) {
        w.u64(self.set as u64);
        w.str(&serde_json::to_string(&self.params).unwrap_or_default());
        w.u64(self.overrides.len() as u64);
        for (k, v) in &self.overrides {
            w.str(k);
            w.str(&v.to_string());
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
    }

    fn load(&mut self, r: &mut Reader) -> Result<(), String> {
        let mut m = self.clone();
        let set = r.u64()? as usize;
        if set >= PARAMETER_SETS.len() {
            return Err(format!("invalid parameter set index {set}"));
        }
        m.set = set;
        m.params = Parameters::from_json(&r.string()?)?;
        m.params.validate()?;
        let n = r.u64()?;
        let known: Vec<&'static str> = Self::variables()
            .iter()
            .filter_map(|v| match v.binding {
                Binding::Param(k) | Binding::Switch(k) => Some(k),
                _ => None,
            })
            .collect();
        m.overrides.clear();
        for _ in 0..n {
            let k = r.string()?;
            let key = *known
                .iter()
                .find(|x| **x == k)
                .ok_or(format!("unknown parameter {k:?}"))?;
            let v: serde_json::Value =
                serde_json::from_str(&r.string()?).map_err(|e| e.to_string())?;
            m.overrides.push((key, v));
        }
        m.tolerance = r.f64()?;
        let defined = r.bool()?;
        let experiment = r.f64()?;
        m.experiment_tolerance = defined.then_some(experiment);
        let legal = |t: f64| (1e-12..=1e-2).contains(&t);
        if !legal(m.tolerance) || (defined && !legal(experiment)) {
            return Err(format!("invalid tolerance {} / {experiment}", m.tolerance));
        }
        let mut u = [0.0; 3];
        r.f64s_into(&mut u)?;
        if !u.iter().all(|x| x.is_finite()) {
            return Err("non-finite inputs".into());
        }
        m.inputs = Inputs {
            u_wg: u[0],
            throttle: u[1],
            speed: u[2],
        };
        m.plant = None;
        if r.bool()? {
            let mut x = [0.0; N_STATES];
            r.f64s_into(&mut x)?;
            let mut wv = vec![0.0; WarmState::<N_STATES>::LEN];
            r.f64s_into(&mut wv)?;
            // Validates: finite, h_next ≥ 0, flags 0/1, integer age within bounds.
            let warm = WarmState::<N_STATES>::from_f64s(&wv)?;
            let t = r.f64()?;
            if !t.is_finite() {
                return Err(format!("invalid time {t}"));
            }
            let mut plant = Plant::new(m.params.clone());
            plant.set_rtol(m.rtol());
            plant
                .set_state(State::from_column_slice(&x))
                .map_err(|e| e.to_string())?;
            plant.set_warm_state(warm);
            plant.set_time(t);
            m.outputs = plant.outputs(&m.inputs);
            m.plant = Some(plant);
        } else {
            m.outputs = Outputs::default();
        }
        m.envelope = Envelope {
            speed: r.bool()?,
            p_im: r.bool()?,
            omega_tc: r.bool()?,
        };
        *self = m;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2::variables::validate_table;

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

    #[test]
    fn checked_in_model_description_is_current() {
        let checked_in = include_str!("../../../modelDescription/WastegateEngine.xml");
        assert!(
            checked_in == fmi2::model_description::<WastegateEngine>(),
            "modelDescription/WastegateEngine.xml is stale: run \
             `cargo run --release -p build-fmu -- --update-model-description`"
        );
    }

    #[test]
    fn resources_are_read_and_a_bad_key_is_named() {
        let dir = std::env::temp_dir().join(format!("wge-res-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for (name, text) in PARAMETER_SETS.iter().zip(EMBEDDED_SETS) {
            std::fs::write(dir.join(format!("{name}.json")), text).unwrap();
        }
        let m = WastegateEngine::instantiate(Some(&dir), &mut Quiet).unwrap();
        assert_eq!(m.sets[1].j_tc, 1.252e-4);
        let mut v: serde_json::Value = serde_json::from_str(EMBEDDED_SETS[1]).unwrap();
        v.as_object_mut().unwrap().remove("v_im");
        std::fs::write(dir.join("big_turbo.json"), v.to_string()).unwrap();
        let e = WastegateEngine::instantiate(Some(&dir), &mut Quiet).unwrap_err();
        assert!(e.contains("big_turbo.json") && e.contains("v_im"), "{e}");
        std::fs::write(dir.join("big_turbo.json"), "{ not json").unwrap();
        assert!(WastegateEngine::instantiate(Some(&dir), &mut Quiet).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn explicit_parameters_survive_a_change_of_parameter_set() {
        let mut m = WastegateEngine::instantiate(None, &mut Quiet).unwrap();
        m.set_real(binding("J_tc"), 5e-5, &mut Quiet).unwrap();
        m.set_string(binding("parameter_set"), "big_turbo", &mut Quiet)
            .unwrap();
        assert_eq!(m.get_real(binding("J_tc")), 5e-5);
        assert_eq!(m.get_real(binding("D_c")), m.sets[1].d_c);
        assert_ne!(m.sets[1].d_c, m.sets[0].d_c);
        assert_eq!(m.get_string(binding("parameter_set")), "big_turbo");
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

    #[test]
    fn every_parameter_key_is_a_field() {
        let v = serde_json::to_value(Parameters::default()).unwrap();
        for &((name, ..), key) in PARAMS {
            assert!(
                v.get(key).and_then(|x| x.as_f64()).is_some(),
                "{name}: {key} not a Real field"
            );
        }
        for &(name, key, _) in SWITCHES {
            assert!(
                v.get(key).and_then(|x| x.as_bool()).is_some(),
                "{name}: {key} not a Boolean field"
            );
        }
    }
}
