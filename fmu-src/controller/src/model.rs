//! The BoostController FMU: binds the discrete [`Controller`] to the generic
//! [`fmi2`] layer. Everything an importer sees is in the variable table built here.
//!
//! Sampling: sample j is at t_j = t_start + j·Ts. `fmi2DoStep(t, h)` takes every
//! sample with t ≤ t_j < t + h, in order, each with the inputs held over the step
//! (the values set before the call); the outputs after the step are those of its
//! last sample, and they are held until the next sample. A step shorter than Ts
//! that contains no sample changes nothing. The first sample starts bumplessly from
//! the output of the initialization (the feedforward of the start reference).

use crate::controller::{Controller, FeedforwardError, Sample, State};
pub use crate::tables::TS_RANGE;
use crate::tables::{Tables, MAX_REF_FILTER_STAGES, SPEED_RANGE_RPM};
use fmi_layer::units;
use fmi_layer::{
    Capabilities, Causality, Initial, Kind, Log, Model, ModelError, ModelInfo, Reader, RealRow,
    Status, StepError, UnitDefinition, Variability, Variable, Writer,
};
use std::path::{Path, PathBuf};

/// The shipped tables: the calibration of the shipped WastegateEngine (baseline set),
/// in the FMU's `resources/`.
pub const DEFAULT_TABLES: &str = "controller-baseline.json";

/// The shipped tables, compiled in for importers that give no resources folder.
const EMBEDDED_TABLES: &str = include_str!("../resources/controller-baseline.json");

/// Pa → kPa at the boundary (the Python runner's factor, so both see the same kPa).
const KPA_PER_PA: f64 = 1e-3;
/// kPa → Pa.
const PA_PER_KPA: f64 = 1e3;

const P_MAX: f64 = 2.0e6;

/// A sample time within this fraction of Ts before a step's end belongs to the next
/// step (so that rounding of the communication points never drops or doubles one).
const SAMPLE_EPS: f64 = 1e-6;

/// An input of the FMU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputVar {
    PRef,
    PAc,
    Speed,
}

/// How a variable of the table reaches the model's data.
#[derive(Clone, Copy, Debug)]
pub enum Binding {
    Input(InputVar),
    /// An output, read from the held [`Outputs`].
    Output(OutputFn),
    /// The tables file name.
    Tables,
    /// The sample time.
    SampleTime,
    /// A parameter of the start or of a robustness study.
    Parameter(ParameterVar),
}

/// A Real parameter besides `Ts`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParameterVar {
    /// The duty the first sample starts from bumplessly.
    StartDuty,
    /// The feedforward error of a robustness study ([`FeedforwardError`]).
    FfError,
    FfErrorFrom,
    FfErrorTo,
}

/// The parameters besides `Ts` (the start of `u_wg_start` is computed, [`default_start_duty`]).
const PARAMETERS: &[(RealRow, ParameterVar)] = &[
    (RealRow::new("u_wg_start", "%").range(0.0, 100.0).nominal(50.0).description("Command the first sample starts from bumplessly (the duty the engine sits at when the run starts); not set explicitly = the feedforward of the start reference, clamped to the tables' u_min-u_max"), ParameterVar::StartDuty),
    (RealRow::new("ff_error", "1").range(-0.9, 0.9).nominal(0.1).description("Robustness studies: the feedforward part made wrong by this fraction (0.1 = 10 % high) at references from ff_error_to on, right at ff_error_from, linear in between (everywhere if the two are equal); 0 = the exact map. The integrator's limits and the start output keep the exact map"), ParameterVar::FfError),
    (RealRow::new("ff_error_from", "Pa").display_unit("kPa").range(0.0, P_MAX).nominal(1e5).description("Reference at which the feedforward error is zero (see ff_error)"), ParameterVar::FfErrorFrom),
    (RealRow::new("ff_error_to", "Pa").display_unit("kPa").range(0.0, P_MAX).nominal(1e5).description("Reference from which the feedforward error is the full ff_error (see ff_error)"), ParameterVar::FfErrorTo),
];

/// Reads one output.
type OutputFn = fn(&Outputs) -> f64;

/// The inputs in SI units [Pa, Pa, rpm].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inputs {
    pub p_ref: f64,
    pub p_ac: f64,
    pub speed: f64,
}

/// Start values of the inputs: 150 kPa reference and boost at 2500 rpm.
pub const START_INPUTS: Inputs = Inputs {
    p_ref: 1.5e5,
    p_ac: 1.5e5,
    speed: 2500.0,
};

/// The inputs.
const INPUTS: &[(RealRow, InputVar)] = &[
    (RealRow::new("p_ref", "Pa").display_unit("kPa").range(0.0, P_MAX).nominal(1e5).description("Boost pressure reference; clamped inside the controller to the range u_wg can reach at the current speed (less the tables' margins)"), InputVar::PRef),
    (RealRow::new("p_ac", "Pa").display_unit("kPa").range(0.0, P_MAX).nominal(1e5).description("Measured boost pressure after the compressor (connect the engine's p_ac)"), InputVar::PAc),
    (RealRow::new("speed", "rpm").range(SPEED_RANGE_RPM.0, SPEED_RANGE_RPM.1).nominal(3000.0).description("Engine speed (schedules gains, feedforward and reachable range; held at the tables' end speeds outside them)"), InputVar::Speed),
];

/// The held outputs in SI units.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outputs {
    pub u_wg: f64,
    pub u_ff: f64,
    pub u_fb: f64,
    pub integrator: f64,
    /// Gains [%/Pa, %/(Pa s), % s/Pa].
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
    /// Filtered and clamped reference [Pa].
    pub p_ref_f: f64,
    pub p_ref_c: f64,
    /// How much the reference was clamped by, p_ref − p_ref_c [Pa].
    pub p_ref_excess: f64,
}

impl Outputs {
    const N: usize = 10;
    fn to_array(self) -> [f64; Self::N] {
        [
            self.u_wg,
            self.u_ff,
            self.u_fb,
            self.integrator,
            self.kp,
            self.ki,
            self.kd,
            self.p_ref_f,
            self.p_ref_c,
            self.p_ref_excess,
        ]
    }
    fn from_array(a: [f64; Self::N]) -> Outputs {
        Outputs {
            u_wg: a[0],
            u_ff: a[1],
            u_fb: a[2],
            integrator: a[3],
            kp: a[4],
            ki: a[5],
            kd: a[6],
            p_ref_f: a[7],
            p_ref_c: a[8],
            p_ref_excess: a[9],
        }
    }
    /// The outputs of one sample, converted to SI.
    fn of(s: &Sample) -> Outputs {
        Outputs {
            u_wg: s.u,
            u_ff: s.u_ff,
            u_fb: s.u_fb,
            integrator: s.integrator,
            kp: s.kp * KPA_PER_PA,
            ki: s.ki * KPA_PER_PA,
            kd: s.kd * KPA_PER_PA,
            p_ref_f: s.r_f * PA_PER_KPA,
            p_ref_c: s.r_c * PA_PER_KPA,
            p_ref_excess: s.clamp * PA_PER_KPA,
        }
    }
}

/// The outputs: the command and the diagnostics.
const OUTPUTS: &[(RealRow, OutputFn)] = &[
    (RealRow::new("u_wg", "%").range(0.0, 100.0).nominal(50.0).description("Wastegate duty cycle command u_wg = min(max(u_ff + u_fb, u_min), u_max), or the seat duty while the approach cap holds it there (the boost would pass the clamped reference within the tables' approach_horizon_s at its rate); connect to the engine's u_wg; held between samples"), |o| o.u_wg),
    (RealRow::new("u_ff", "%").range(-1e3, 1e3).nominal(50.0).description("Feedforward part: the steady-state duty of the filtered reference at the current speed"), |o| o.u_ff),
    (RealRow::new("u_fb", "%").range(-1e6, 1e6).nominal(10.0).description("Feedback part Kp e + I + D (e = filtered reference - p_ac), with the integrator value that entered this sample"), |o| o.u_fb),
    (RealRow::new("u_i", "%").range(-1e6, 1e6).nominal(10.0).description("Integrator state I after the last sample (frozen while the filtered reference moves or the output is beyond the authority; set back by what the approach cap takes off u_ff + u_fb)"), |o| o.integrator),
    (RealRow::new("Kp", "%/Pa").display_unit("%/kPa").range(-1.0, 1.0).nominal(1e-3).description("Active proportional gain (IMC, paper eq. 8, scheduled over speed)"), |o| o.kp),
    (RealRow::new("Ki", "%/(Pa.s)").display_unit("%/(kPa.s)").range(-1.0, 1.0).nominal(1e-3).description("Active integral gain (IMC, paper eq. 8, scheduled over speed)"), |o| o.ki),
    (RealRow::new("Kd", "%.s/Pa").display_unit("%.s/kPa").range(-1.0, 1.0).nominal(1e-4).description("Active derivative gain (IMC, paper eq. 8, scheduled over speed); acts on -p_ac through the omega_d low-pass"), |o| o.kd),
    (RealRow::new("p_ref_filtered", "Pa").display_unit("kPa").range(0.0, P_MAX).nominal(1e5).description("Filtered reference r_f that feedforward and PID track"), |o| o.p_ref_f),
    (RealRow::new("p_ref_clamped", "Pa").display_unit("kPa").range(0.0, P_MAX).nominal(1e5).description("Reference clamped to the reachable range r_c (the reference filter's input)"), |o| o.p_ref_c),
    (RealRow::new("p_ref_excess", "Pa").display_unit("kPa").range(-P_MAX, P_MAX).nominal(1e3).description("How much the reference is clamped by: p_ref - p_ref_clamped; 0 while u_wg can reach p_ref, > 0 above the steady boost of the shut wastegate less the tables' ref_margin_high_kpa, < 0 below the lowest steady boost plus ref_margin_low_kpa (a notice is logged once per excursion)"), |o| o.p_ref_excess),
];

/// The units of the table (Pa, rpm and % as the engine declares them).
pub const UNITS: &[UnitDefinition] = &[
    units::PASCAL,
    units::RPM,
    units::PERCENT,
    UnitDefinition::new("s", [0, 0, 1, 0, 0, 0, 0, 0], 1.0, &[("ms", 1e3, 0.0)]),
    units::ONE,
    units::PERCENT_PER_PASCAL,
    UnitDefinition::new(
        "%/(Pa.s)",
        [-1, 1, 1, 0, 0, 0, 0, 0],
        0.01,
        &[("%/(kPa.s)", 1e3, 0.0)],
    ),
    UnitDefinition::new(
        "%.s/Pa",
        [-1, 1, 3, 0, 0, 0, 0, 0],
        0.01,
        &[("%.s/kPa", 1e3, 0.0)],
    ),
];

/// Model-level facts.
static INFO: ModelInfo = ModelInfo {
    model_name: "BoostController",
    model_identifier: "BoostController",
    description: "Discrete boost pressure controller for WastegateEngine: feedforward map + speed-scheduled IMC PID (Thomasson et al., IFAC 2009, Sec. 3.2 and eq. 8) with a reference filter and integrator management",
    author: "WastegateEngine developers",
    version: env!("CARGO_PKG_VERSION"),
    copyright: "WastegateEngine developers",
    license: "MIT",
    generation_tool: concat!(env!("CARGO_PKG_NAME"), " ", env!("CARGO_PKG_VERSION")),
    default_experiment: (0.0, 10.0, 1e-5, 0.01),
    capabilities: Capabilities {
        variable_step: true,
        directional_derivative: false,
    },
};

fn input(u: &Inputs, var: InputVar) -> f64 {
    match var {
        InputVar::PRef => u.p_ref,
        InputVar::PAc => u.p_ac,
        InputVar::Speed => u.speed,
    }
}

/// The shipped tables' feedforward at the start inputs, clamped to the output
/// limits: the start value of `u_wg_start`.
fn default_start_duty() -> Option<f64> {
    let t = Tables::from_json(EMBEDDED_TABLES).ok()?;
    let ctl = Controller::new(&t, t.ts_s);
    let u = ctl.feedforward(START_INPUTS.p_ref * KPA_PER_PA, START_INPUTS.speed);
    Some(u.max(t.u_min_pct).min(t.u_max_pct))
}

fn parameter_start(var: ParameterVar) -> Option<f64> {
    match var {
        ParameterVar::StartDuty => default_start_duty(),
        _ => Some(0.0),
    }
}

/// The shipped tables' sample time: the start value of `Ts`.
fn default_ts() -> Option<f64> {
    Tables::from_json(EMBEDDED_TABLES).ok().map(|t| t.ts_s)
}

fn build_table() -> Vec<Variable<Binding>> {
    let mut rows = Vec::new();
    for &(row, var) in INPUTS {
        rows.push(Variable::real(
            row,
            Causality::Input,
            Some(input(&START_INPUTS, var)),
            Binding::Input(var),
        ));
    }
    for &(row, get) in OUTPUTS {
        // Discrete: the outputs change only at the samples.
        rows.push(Variable {
            variability: Variability::Discrete,
            ..Variable::real(row, Causality::Output, None, Binding::Output(get))
        });
    }
    rows.push(Variable {
        vr: 0,
        name: "tables",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        kind: Kind::String {
            start: Some(DEFAULT_TABLES),
            allowed: &[],
        },
        description: "Controller tables (JSON, schema boost-controller/4: feedforward map, K/zeta/T, lambda, integral factor and tau_ref per speed, filter constants): a file name in the FMU's resources/ or an absolute path. Written by `python -m validation calibrate`",
        binding: Binding::Tables,
    });
    rows.push(Variable::real(
        RealRow::new("Ts", "s")
            .display_unit("ms")
            .range(TS_RANGE.0, TS_RANGE.1)
            .nominal(0.01)
            .description("Sample time of the controller; not set explicitly = the tables' Ts_s"),
        Causality::Parameter,
        default_ts(),
        Binding::SampleTime,
    ));
    for &(row, var) in PARAMETERS {
        rows.push(Variable::real(
            row,
            Causality::Parameter,
            parameter_start(var),
            Binding::Parameter(var),
        ));
    }
    for (i, r) in rows.iter_mut().enumerate() {
        r.vr = i as u32;
    }
    rows
}

/// What the controller is doing, once initialized.
#[derive(Clone, Debug)]
struct Running {
    ctl: Controller,
    /// t_start [s]: sample j is at t_start + j·Ts.
    t_start: f64,
    /// End of the last step [s] (t_start before the first).
    t_end: f64,
    /// Index of the next sample: the first j with t_j ≥ t_end (within the
    /// rounding allowance).
    next: u64,
    /// The first sample (bumpless start) is done.
    started: bool,
}

/// The controller model behind the FMI layer.
#[derive(Clone, Debug)]
pub struct BoostController {
    /// The FMU's resources folder, when the importer gave one.
    resources: Option<PathBuf>,
    /// Value of the `tables` parameter.
    tables_name: String,
    /// The JSON text of the loaded tables (kept for the FMUstate).
    tables_text: String,
    tables: Tables,
    /// `Ts` when set explicitly.
    ts_set: Option<f64>,
    /// `u_wg_start` when set explicitly.
    start_duty_set: Option<f64>,
    /// The feedforward error of a robustness study, in kPa as the controller sees it.
    ff_error: FeedforwardError,
    inputs: Inputs,
    running: Option<Running>,
    outputs: Outputs,
    /// Noticed that p_ref is clamped (once per excursion).
    ref_noticed: bool,
    /// Noticed that the speed is beyond the tables (once per excursion).
    speed_noticed: bool,
}

/// Read a tables file: `name` in the resources folder (or the compiled-in copy of
/// the default when there is none) or an absolute path. Returns the text and the
/// parsed tables; errors name the file and the key.
fn read_tables(resources: Option<&Path>, name: &str) -> Result<(String, Tables), ModelError> {
    let path = Path::new(name);
    let (origin, text) = if path.is_absolute() {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ModelError::Resources(format!("cannot read {}: {e}", path.display())))?;
        (path.display().to_string(), text)
    } else {
        match resources {
            Some(dir) => {
                let p = dir.join(path);
                let text = std::fs::read_to_string(&p).map_err(|e| {
                    ModelError::Resources(format!("cannot read {}: {e}", p.display()))
                })?;
                (p.display().to_string(), text)
            }
            None if name == DEFAULT_TABLES => {
                (format!("built-in {name}"), EMBEDDED_TABLES.to_string())
            }
            None => {
                return Err(ModelError::Resources(format!(
                    "tables {name:?}: no resources folder; give an absolute path"
                )))
            }
        }
    };
    let t =
        Tables::from_json(&text).map_err(|e| ModelError::Resources(format!("{origin}: {e}")))?;
    Ok((text, t))
}

impl BoostController {
    /// The effective sample time [s].
    fn ts(&self) -> f64 {
        self.ts_set.unwrap_or(self.tables.ts_s)
    }

    /// The value of a parameter besides `Ts` (SI units).
    fn parameter(&self, var: ParameterVar) -> f64 {
        match var {
            ParameterVar::StartDuty => self
                .start_duty_set
                .or_else(default_start_duty)
                .unwrap_or(f64::NAN),
            ParameterVar::FfError => self.ff_error.relative,
            ParameterVar::FfErrorFrom => self.ff_error.from_kpa * PA_PER_KPA,
            ParameterVar::FfErrorTo => self.ff_error.to_kpa * PA_PER_KPA,
        }
    }

    /// The inputs in the controller's units (kPa, kPa, rpm).
    fn inputs_kpa(&self) -> (f64, f64, f64) {
        (
            self.inputs.p_ref * KPA_PER_PA,
            self.inputs.p_ac * KPA_PER_PA,
            self.inputs.speed,
        )
    }

    /// One sample with the held inputs; the first one starts bumplessly from the
    /// output held since initialization.
    fn sample(&mut self, log: &mut dyn Log) {
        let (p_ref, p_ac, speed) = self.inputs_kpa();
        let u_now = self.outputs.u_wg;
        let Some(run) = self.running.as_mut() else {
            return;
        };
        if !run.started {
            run.ctl.initialise(p_ref, p_ac, speed, u_now);
            run.started = true;
        }
        let s = run.ctl.update(p_ref, p_ac, speed);
        let (lo, hi) = run.ctl.boost_range(speed);
        // The speeds both tables cover (beyond them, values are held).
        let t = run.ctl.tables();
        let (a, b) = (&t.schedule.speeds_rpm, &t.feedforward.speeds_rpm);
        let s0 = a[0].max(b[0]);
        let s1 = a[a.len() - 1].min(b[b.len() - 1]);
        let speed_out = speed < s0 || speed > s1;
        self.outputs = Outputs::of(&s);
        let clamped = s.clamp != 0.0;
        if clamped && !self.ref_noticed {
            log.notice(&format!(
                "p_ref = {p_ref:.1} kPa is outside what u_wg can reach at {speed:.0} rpm \
                     (steady boost {lo:.1}-{hi:.1} kPa, less the margins): the controller \
                     tracks {:.1} kPa, clamped by {:+.1} kPa (output p_ref_excess)",
                s.r_c, s.clamp
            ));
        }
        self.ref_noticed = clamped;
        if speed_out && !self.speed_noticed {
            log.notice(&format!(
                "speed {speed:.0} rpm outside the tables' {s0:.0}-{s1:.0} rpm: gains and \
                 feedforward held at the end values"
            ));
        }
        self.speed_noticed = speed_out;
    }
}

impl Model for BoostController {
    type Binding = Binding;

    /// 3: tables (name, text), Ts, inputs, t_start, t_end, next sample, started, the
    /// controller state (filter stages, I, D, y_prev, u_lag, y_f), held outputs (with
    /// p_ref_excess), notice flags. (2 had no y_f and no p_ref_excess, 1 no u_lag.)
    const STATE_VERSION: u32 = 3;

    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn documentation() -> &'static str {
        include_str!("documentation.html")
    }

    /// The outputs change only at the samples inside `do_step`: a new input value
    /// acts through the next step (no direct feedthrough, no algebraic loop with the
    /// engine).
    fn dependencies(_b: Binding) -> Option<Vec<&'static str>> {
        Some(vec![])
    }

    fn variables() -> Vec<Variable<Binding>> {
        build_table()
    }

    fn units() -> &'static [UnitDefinition] {
        UNITS
    }

    fn instantiate(resources: Option<&Path>, log: &mut dyn Log) -> Result<Self, ModelError> {
        if resources.is_none() {
            log.log(
                Status::Ok,
                "no resources folder: using the built-in controller tables",
            );
        }
        let (tables_text, tables) = read_tables(resources, DEFAULT_TABLES)?;
        Ok(BoostController {
            resources: resources.map(Path::to_path_buf),
            tables_name: DEFAULT_TABLES.to_string(),
            tables_text,
            tables,
            ts_set: None,
            start_duty_set: None,
            ff_error: FeedforwardError::default(),
            inputs: START_INPUTS,
            running: None,
            outputs: Outputs::default(),
            ref_noticed: false,
            speed_noticed: false,
        })
    }

    fn get_real(&self, b: Binding) -> f64 {
        match b {
            Binding::Input(var) => input(&self.inputs, var),
            Binding::Output(get) => get(&self.outputs),
            Binding::SampleTime => self.ts(),
            Binding::Parameter(var) => self.parameter(var),
            Binding::Tables => f64::NAN,
        }
    }

    fn get_string(&self, b: Binding) -> String {
        match b {
            Binding::Tables => self.tables_name.clone(),
            _ => String::new(),
        }
    }

    fn set_real(&mut self, b: Binding, v: f64, _log: &mut dyn Log) -> Result<(), ModelError> {
        match b {
            Binding::Input(InputVar::PRef) => self.inputs.p_ref = v,
            Binding::Input(InputVar::PAc) => self.inputs.p_ac = v,
            Binding::Input(InputVar::Speed) => self.inputs.speed = v,
            Binding::SampleTime => self.ts_set = Some(v),
            Binding::Parameter(ParameterVar::StartDuty) => self.start_duty_set = Some(v),
            Binding::Parameter(ParameterVar::FfError) => self.ff_error.relative = v,
            Binding::Parameter(ParameterVar::FfErrorFrom) => {
                self.ff_error.from_kpa = v * KPA_PER_PA
            }
            Binding::Parameter(ParameterVar::FfErrorTo) => self.ff_error.to_kpa = v * KPA_PER_PA,
            other => return Err(ModelError::not_a(other, "a settable Real")),
        }
        Ok(())
    }

    fn set_boolean(&mut self, b: Binding, _v: bool, _log: &mut dyn Log) -> Result<(), ModelError> {
        Err(ModelError::not_a(b, "a Boolean"))
    }

    fn set_string(&mut self, b: Binding, v: &str, log: &mut dyn Log) -> Result<(), ModelError> {
        match b {
            Binding::Tables => {
                let (text, tables) = read_tables(self.resources.as_deref(), v)?;
                log.log(Status::Ok, &format!("controller tables from {v}"));
                self.tables_name = v.to_string();
                self.tables_text = text;
                self.tables = tables;
                Ok(())
            }
            other => Err(ModelError::not_a(other, "a String")),
        }
    }

    /// The controller starts: its output is the feedforward of the start reference
    /// (clamped to [u_min, u_max]); the first sample is taken by the first DoStep.
    fn initialize(&mut self, start_time: f64, _log: &mut dyn Log) -> Result<(), ModelError> {
        let ts = self.ts();
        if !(TS_RANGE.0..=TS_RANGE.1).contains(&ts) {
            return Err(ModelError::InvalidValue(format!(
                "sample time Ts = {ts} s (the tables' Ts_s) outside [{}, {}] s",
                TS_RANGE.0, TS_RANGE.1
            )));
        }
        let mut ctl = Controller::new(&self.tables, ts);
        ctl.ff_error = self.ff_error;
        let (p_ref, p_ac, speed) = self.inputs_kpa();
        let r_c = ctl.clamp_ref(p_ref, speed);
        let u_ff = ctl.ff(r_c, speed);
        let g = ctl.gains_at(speed);
        let t = &self.tables;
        self.outputs = Outputs::of(&Sample {
            u: self
                .start_duty_set
                .unwrap_or(u_ff)
                .max(t.u_min_pct)
                .min(t.u_max_pct),
            v: u_ff,
            u_ff,
            r_f: r_c,
            r_c,
            clamp: p_ref - r_c,
            y_f: p_ac,
            u_shut: ctl.shut_duty(p_ac, speed),
            kp: g.kp,
            ki: g.ki,
            kd: g.kd,
            ..Sample::default() // no feedback yet, no freeze, no cap
        });
        self.running = Some(Running {
            ctl,
            t_start: start_time,
            t_end: start_time,
            next: 0,
            started: false,
        });
        self.ref_noticed = false;
        self.speed_noticed = false;
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &mut dyn Log) -> Result<(), StepError> {
        let Some(run) = self.running.as_ref() else {
            return Err(StepError::Error(ModelError::NotInitialized));
        };
        let ts = run.ctl.ts();
        // A sample within 1e-6 Ts of the step's end belongs to the next step.
        let end = t + h - SAMPLE_EPS * ts;
        self.running.as_mut().expect("checked above").t_end = t + h;
        loop {
            let run = self.running.as_mut().expect("checked above");
            let t_j = run.t_start + run.next as f64 * ts;
            if t_j >= end {
                break;
            }
            run.next += 1;
            self.sample(log);
        }
        Ok(())
    }

    fn save(&self, w: &mut Writer) {
        w.str(&self.tables_name);
        w.str(&self.tables_text);
        w.bool(self.ts_set.is_some());
        w.f64(self.ts_set.unwrap_or(0.0));
        w.bool(self.start_duty_set.is_some());
        w.f64(self.start_duty_set.unwrap_or(0.0));
        let e = &self.ff_error;
        w.f64s(&[e.relative, e.from_kpa, e.to_kpa]);
        w.f64s(&[self.inputs.p_ref, self.inputs.p_ac, self.inputs.speed]);
        w.bool(self.running.is_some());
        if let Some(run) = &self.running {
            w.f64(run.t_start);
            w.f64(run.t_end);
            w.u64(run.next);
            w.bool(run.started);
            let st = &run.ctl.state;
            w.f64s(&st.x);
            w.f64(st.i);
            w.f64(st.d);
            w.bool(st.y_prev.is_some());
            w.f64(st.y_prev.unwrap_or(0.0));
            w.bool(st.u_lag.is_some());
            w.f64(st.u_lag.unwrap_or(0.0));
            w.bool(st.y_f.is_some());
            w.f64(st.y_f.unwrap_or(0.0));
        }
        w.f64s(&self.outputs.to_array());
        w.bool(self.ref_noticed);
        w.bool(self.speed_noticed);
    }

    fn load(&mut self, r: &mut Reader) -> Result<(), ModelError> {
        let mut m = self.clone();
        m.tables_name = r.string()?;
        m.tables_text = r.string()?;
        m.tables = Tables::from_json(&m.tables_text)
            .map_err(|e| ModelError::CorruptState(format!("tables: {e}")))?;
        let has_ts = r.bool()?;
        let ts = r.f64()?;
        m.ts_set = has_ts.then_some(ts);
        if has_ts && !(TS_RANGE.0..=TS_RANGE.1).contains(&ts) {
            return Err(ModelError::CorruptState(format!(
                "invalid sample time {ts}"
            )));
        }
        let has_start = r.bool()?;
        let start = r.f64()?;
        let mut e = [0.0; 3];
        r.f64s_into(&mut e)?;
        if !(start.is_finite() && e.iter().all(|x| x.is_finite())) {
            return Err(ModelError::CorruptState("non-finite parameters".into()));
        }
        m.start_duty_set = has_start.then_some(start);
        m.ff_error = FeedforwardError {
            relative: e[0],
            from_kpa: e[1],
            to_kpa: e[2],
        };
        let mut u = [0.0; 3];
        r.f64s_into(&mut u)?;
        if !u.iter().all(|x| x.is_finite()) {
            return Err(ModelError::CorruptState("non-finite inputs".into()));
        }
        m.inputs = Inputs {
            p_ref: u[0],
            p_ac: u[1],
            speed: u[2],
        };
        m.running = None;
        if r.bool()? {
            let t_start = r.f64()?;
            let t_end = r.f64()?;
            let next = r.u64()?;
            let started = r.bool()?;
            let n = r.u64()? as usize;
            if n > MAX_REF_FILTER_STAGES || (n != 0 && n != m.tables.ref_filter_stages) {
                return Err(ModelError::CorruptState(format!(
                    "invalid number of filter stages {n}"
                )));
            }
            let mut x = vec![0.0; n];
            for v in x.iter_mut() {
                *v = r.f64()?;
            }
            let i = r.f64()?;
            let d = r.f64()?;
            let has_y = r.bool()?;
            let y = r.f64()?;
            let has_lag = r.bool()?;
            let lag = r.f64()?;
            let has_yf = r.bool()?;
            let yf = r.f64()?;
            let finite = [t_start, t_end, i, d, y, lag, yf]
                .iter()
                .chain(&x)
                .all(|v| v.is_finite());
            if !finite {
                return Err(ModelError::CorruptState(
                    "non-finite controller state".into(),
                ));
            }
            let ts = m.ts();
            if !(TS_RANGE.0..=TS_RANGE.1).contains(&ts) {
                return Err(ModelError::CorruptState(format!(
                    "invalid sample time {ts}"
                )));
            }
            // The sample clock must be where a run would have left it.
            let t_next = t_start + next as f64 * ts;
            if !(t_next >= t_end - 2.0 * SAMPLE_EPS * ts && t_next < t_end + ts) {
                return Err(ModelError::CorruptState(format!(
                    "inconsistent sample clock: next sample at {t_next} s after a step to {t_end} s"
                )));
            }
            let mut ctl = Controller::new(&m.tables, ts);
            ctl.ff_error = m.ff_error;
            ctl.state = State {
                x,
                i,
                d,
                y_prev: has_y.then_some(y),
                u_lag: has_lag.then_some(lag),
                y_f: has_yf.then_some(yf),
            };
            m.running = Some(Running {
                ctl,
                t_start,
                t_end,
                next,
                started,
            });
        }
        let mut o = [0.0; Outputs::N];
        r.f64s_into(&mut o)?;
        if !o.iter().all(|v| v.is_finite()) {
            return Err(ModelError::CorruptState("non-finite outputs".into()));
        }
        m.outputs = Outputs::from_array(o);
        m.ref_noticed = r.bool()?;
        m.speed_noticed = r.bool()?;
        *self = m;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_layer::variables::validate_table;

    struct Quiet;
    impl Log for Quiet {
        fn log(&mut self, _: Status, _: &str) {}
    }

    /// Collects notices; refuses warnings (an excursion is a notice).
    #[derive(Default)]
    struct Collect(Vec<String>);
    impl Log for Collect {
        fn log(&mut self, s: Status, m: &str) {
            assert!(s < Status::Warning, "{s:?} {m}");
        }
        fn notice(&mut self, m: &str) {
            self.0.push(m.to_string());
        }
    }

    fn binding(name: &str) -> Binding {
        BoostController::variables()
            .iter()
            .find(|v| v.name == name)
            .unwrap()
            .binding
    }

    fn get(m: &BoostController, name: &str) -> f64 {
        m.get_real(binding(name))
    }

    fn set(m: &mut BoostController, name: &str, v: f64) {
        m.set_real(binding(name), v, &mut Quiet).unwrap();
    }

    /// A model initialized at 2500 rpm, reference 150 kPa, boost 150 kPa.
    fn started(ts: Option<f64>) -> BoostController {
        let mut m = BoostController::instantiate(None, &mut Quiet).unwrap();
        if let Some(ts) = ts {
            set(&mut m, "Ts", ts);
        }
        set(&mut m, "p_ref", 1.5e5);
        set(&mut m, "p_ac", 1.5e5);
        set(&mut m, "speed", 2500.0);
        m.initialize(0.0, &mut Quiet).unwrap();
        m
    }

    #[test]
    fn table_is_consistent() {
        validate_table(&BoostController::variables(), UNITS).unwrap();
        assert_eq!(default_ts(), Some(0.01));
    }

    #[test]
    fn checked_in_model_description_is_current() {
        let checked_in = include_str!("../../../modelDescription/BoostController.xml");
        assert!(
            checked_in == fmi_layer::model_description::<BoostController>(),
            "modelDescription/BoostController.xml is stale: run \
             `cargo run --release -p build-fmu -- --update-model-description`"
        );
    }

    #[test]
    fn initial_output_is_the_feedforward_and_the_first_sample_is_bumpless() {
        let mut m = started(None);
        let ctl = Controller::new(&m.tables, 0.01);
        let u0 = ctl.feedforward(1.5e5 * KPA_PER_PA, 2500.0);
        assert_eq!(get(&m, "u_wg"), u0);
        assert_eq!(get(&m, "u_ff"), u0);
        // The engine sits at another boost: the first sample still gives u0.
        set(&mut m, "p_ac", 1.45e5);
        m.do_step(0.0, 0.01, &mut Quiet).unwrap();
        assert!((get(&m, "u_wg") - u0).abs() < 1e-12, "{}", get(&m, "u_wg"));
        m.do_step(0.01, 0.01, &mut Quiet).unwrap();
        assert!(get(&m, "u_wg") > u0, "positive error raises the duty");
        assert_eq!(get(&m, "Kp"), ctl.gains_at(2500.0).kp * 1e-3);
    }

    /// Reference trajectory: the algorithm itself with the inputs of each sample.
    fn reference(ts: f64, inputs: &[(f64, f64)]) -> Vec<f64> {
        let t = Tables::from_json(EMBEDDED_TABLES).unwrap();
        let mut c = Controller::new(&t, ts);
        let u0 = c.feedforward(1.5e5 * KPA_PER_PA, 2500.0);
        c.initialise(inputs[0].0, inputs[0].1, 2500.0, u0);
        inputs
            .iter()
            .map(|&(r, y)| c.update(r, y, 2500.0).u)
            .collect()
    }

    #[test]
    fn communication_step_equal_to_ts_samples_once_per_step() {
        let mut m = started(None);
        let mut seen = Vec::new();
        let mut inputs = Vec::new();
        for k in 0..50 {
            let (r, y) = (if k < 5 { 150.0 } else { 170.0 }, 150.0 + 0.3 * k as f64);
            set(&mut m, "p_ref", r * 1e3);
            set(&mut m, "p_ac", y * 1e3);
            inputs.push((r * 1e3 * KPA_PER_PA, y * 1e3 * KPA_PER_PA));
            m.do_step(k as f64 * 0.01, 0.01, &mut Quiet).unwrap();
            seen.push(get(&m, "u_wg"));
        }
        assert_eq!(seen, reference(0.01, &inputs));
    }

    #[test]
    fn communication_step_smaller_than_ts_holds_the_output_between_samples() {
        // h = 2.5 ms, Ts = 10 ms: a sample at every 4th step (t = 0, 10, 20 ms ...),
        // with the inputs of that step; the output is held in between.
        let mut m = started(None);
        let mut inputs = Vec::new();
        let mut at_samples = Vec::new();
        let mut t = 0.0;
        for k in 0..80 {
            let y = 150.0 + 0.05 * k as f64;
            set(&mut m, "p_ref", 1.7e5);
            set(&mut m, "p_ac", y * 1e3);
            let before = get(&m, "u_wg");
            m.do_step(t, 0.0025, &mut Quiet).unwrap();
            t = (k + 1) as f64 * 0.0025;
            if k % 4 == 0 {
                inputs.push((170.0, y * 1e3 * KPA_PER_PA));
                at_samples.push(get(&m, "u_wg"));
            } else {
                assert_eq!(
                    get(&m, "u_wg"),
                    before,
                    "changed between samples at k = {k}"
                );
            }
        }
        assert_eq!(at_samples, reference(0.01, &inputs));
    }

    #[test]
    fn communication_step_larger_than_ts_takes_every_sample_inside_it() {
        // h = 30 ms, Ts = 10 ms: three samples per step, all with the step's inputs.
        let mut m = started(None);
        let mut inputs = Vec::new();
        let mut ends = Vec::new();
        for k in 0..20 {
            let y = 150.0 + 0.5 * k as f64;
            set(&mut m, "p_ref", 1.7e5);
            set(&mut m, "p_ac", y * 1e3);
            m.do_step(k as f64 * 0.03, 0.03, &mut Quiet).unwrap();
            for _ in 0..3 {
                inputs.push((170.0, y * 1e3 * KPA_PER_PA));
            }
            ends.push(get(&m, "u_wg"));
        }
        let r = reference(0.01, &inputs);
        let every_third: Vec<f64> = r.iter().skip(2).step_by(3).copied().collect();
        assert_eq!(ends, every_third);
        // Odd steps: h = 15 ms from t = 0 takes samples 0, 10 | 20 | 30, 40 | ...
        let mut m = started(None);
        let mut n = 0;
        for k in 0..10 {
            let before = m.running.as_ref().unwrap().next;
            m.do_step(k as f64 * 0.015, 0.015, &mut Quiet).unwrap();
            let taken = m.running.as_ref().unwrap().next - before;
            assert_eq!(taken, if k % 2 == 0 { 2 } else { 1 }, "k = {k}");
            n += taken;
        }
        assert_eq!(n, 15);
    }

    #[test]
    fn the_sample_time_parameter_changes_the_sampling() {
        let mut m = started(Some(0.02));
        assert_eq!(get(&m, "Ts"), 0.02);
        m.do_step(0.0, 0.1, &mut Quiet).unwrap();
        assert_eq!(m.running.as_ref().unwrap().next, 5);
        let m = started(None);
        assert_eq!(get(&m, "Ts"), 0.01);
    }

    #[test]
    fn unreachable_reference_is_noticed_once_and_saturates_without_windup() {
        let mut m = started(None);
        let mut log = Collect::default();
        m.do_step(0.0, 0.01, &mut log).unwrap();
        set(&mut m, "p_ref", 4e5);
        for k in 1..500 {
            m.do_step(k as f64 * 0.01, 0.01, &mut log).unwrap();
        }
        assert_eq!(log.0.len(), 1, "{:?}", log.0);
        assert!(log.0[0].contains("p_ref = 400.0 kPa"), "{}", log.0[0]);
        // The command is beyond the feedforward of the clamped reference (the duty that
        // holds the wastegate shut there): the valve is shut, the integrator frozen.
        assert!(
            get(&m, "u_wg") > get(&m, "u_ff") + 10.0,
            "{}",
            get(&m, "u_wg")
        );
        let i = get(&m, "u_i");
        for k in 500..1000 {
            m.do_step(k as f64 * 0.01, 0.01, &mut log).unwrap();
        }
        assert_eq!(get(&m, "u_i"), i, "the integrator winds up");
        assert!(get(&m, "p_ref_clamped") < 4e5);
    }

    /// The clamp diagnostic: p_ref_excess = p_ref − p_ref_clamped, 0 up to the reachable
    /// maximum less the tables' margin (0.5 kPa), and one notice per excursion.
    #[test]
    fn clamp_diagnostic_and_one_notice_per_excursion() {
        let mut m = started(None);
        let (lo, hi) = Controller::new(&m.tables, 0.01).boost_range(2500.0);
        let margin = m.tables.ref_margin_high_kpa;
        assert_eq!(margin, 0.5);
        let mut log = Collect::default();
        let mut k = 0;
        let mut run = |m: &mut BoostController, p_ref_kpa: f64, n: usize, log: &mut Collect| {
            set(m, "p_ref", p_ref_kpa * 1e3);
            for _ in 0..n {
                m.do_step(k as f64 * 0.01, 0.01, log).unwrap();
                k += 1;
            }
        };
        // Just inside: tracked as given, no notice.
        run(&mut m, hi - margin, 10, &mut log);
        assert_eq!(get(&m, "p_ref_excess"), 0.0);
        assert!(log.0.is_empty(), "{:?}", log.0);
        // 2 kPa beyond the reachable maximum: clamped by 2.5 kPa, noticed once.
        run(&mut m, hi + 2.0, 50, &mut log);
        let excess = get(&m, "p_ref_excess");
        assert!((excess - 2.5e3).abs() < 1e-6, "{excess}");
        assert!((get(&m, "p_ref_clamped") - (hi - margin) * 1e3).abs() < 1e-6);
        assert_eq!(log.0.len(), 1, "{:?}", log.0);
        assert!(log.0[0].contains("clamped by +2.5 kPa"), "{}", log.0[0]);
        // Back inside, then out again below the range: a second notice, negative excess.
        run(&mut m, 200.0, 10, &mut log);
        assert_eq!(get(&m, "p_ref_excess"), 0.0);
        run(&mut m, lo - 4.0, 10, &mut log);
        let below = get(&m, "p_ref_excess");
        let low_margin = m.tables.ref_margin_low_kpa;
        assert!((below + (4.0 + low_margin) * 1e3).abs() < 1e-6, "{below}");
        assert_eq!(log.0.len(), 2, "{:?}", log.0);
    }

    #[test]
    fn speed_beyond_the_tables_is_noticed_once_per_excursion() {
        let mut m = started(None);
        let mut log = Collect::default();
        for (k, n) in [1000.0, 1000.0, 3000.0, 6000.0, 6000.0].iter().enumerate() {
            set(&mut m, "speed", *n);
            m.do_step(k as f64 * 0.01, 0.01, &mut log).unwrap();
        }
        let speed: Vec<_> = log.0.iter().filter(|w| w.starts_with("speed")).collect();
        assert_eq!(speed.len(), 2, "{speed:?}");
        assert!(speed[0].contains("1000 rpm outside the tables' 2000-5500 rpm"));
        assert!(get(&m, "u_wg").is_finite());
    }

    #[test]
    fn tables_parameter_reads_a_file_and_names_a_bad_key() {
        let dir = std::env::temp_dir().join(format!("bc-res-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(DEFAULT_TABLES), EMBEDDED_TABLES).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(EMBEDDED_TABLES).unwrap();
        v["Ts_s"] = 0.02.into();
        std::fs::write(dir.join("slow.json"), v.to_string()).unwrap();
        v["schedule"]["K_kpa_per_pct"][0] = (-1.0).into();
        std::fs::write(dir.join("bad.json"), v.to_string()).unwrap();
        let mut m = BoostController::instantiate(Some(&dir), &mut Quiet).unwrap();
        m.set_string(binding("tables"), "slow.json", &mut Quiet)
            .unwrap();
        assert_eq!(get(&m, "Ts"), 0.02);
        assert_eq!(m.get_string(binding("tables")), "slow.json");
        let e = m
            .set_string(binding("tables"), "bad.json", &mut Quiet)
            .unwrap_err();
        assert!(
            e.to_string().contains("bad.json")
                && e.to_string().contains("schedule.K_kpa_per_pct[0]"),
            "{e}"
        );
        assert_eq!(m.get_string(binding("tables")), "slow.json");
        let abs = dir.join("slow.json").display().to_string();
        let mut n = BoostController::instantiate(None, &mut Quiet).unwrap();
        n.set_string(binding("tables"), &abs, &mut Quiet).unwrap();
        assert!(n
            .set_string(binding("tables"), "slow.json", &mut Quiet)
            .unwrap_err()
            .to_string()
            .contains("no resources"));
        assert!(n
            .set_string(binding("tables"), "missing.json", &mut Quiet)
            .is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn save_load_round_trips_mid_run_and_refuses_truncation() {
        let mut m = started(None);
        set(&mut m, "p_ref", 1.7e5);
        for k in 0..37 {
            set(&mut m, "p_ac", 1.5e5 + 300.0 * k as f64);
            m.do_step(k as f64 * 0.01, 0.01, &mut Quiet).unwrap();
        }
        let mut w = Writer::new();
        m.save(&mut w);
        let bytes = w.into_bytes();
        let mut n = BoostController::instantiate(None, &mut Quiet).unwrap();
        let mut r = Reader::new(&bytes);
        n.load(&mut r).unwrap();
        r.finish().unwrap();
        for k in 37..100 {
            for x in [&mut m, &mut n] {
                set(x, "p_ac", 1.6e5 + 100.0 * k as f64);
                x.do_step(k as f64 * 0.01, 0.01, &mut Quiet).unwrap();
            }
            for o in OUTPUTS {
                assert_eq!(get(&m, o.0.name).to_bits(), get(&n, o.0.name).to_bits());
            }
        }
        let before = format!("{n:?}");
        assert!(n.load(&mut Reader::new(&bytes[..bytes.len() - 3])).is_err());
        assert_eq!(before, format!("{n:?}"));
        // A sample clock far behind the time (which would make the next step take
        // a million samples) is refused.
        m.running.as_mut().unwrap().next = 3;
        let mut w = Writer::new();
        m.save(&mut w);
        let e = n.load(&mut Reader::new(&w.into_bytes())).unwrap_err();
        assert!(e.to_string().contains("sample clock"), "{e}");
    }

    /// The declared range of output `name`.
    fn declared(name: &str) -> (f64, f64) {
        let v = BoostController::variables();
        let v = v.iter().find(|v| v.name == name).unwrap();
        let Kind::Real { min, max, .. } = v.kind else {
            panic!("{name} is not a Real")
        };
        (min, max)
    }

    /// The bounds the table ranges and the state guard give (tables.rs, module
    /// documentation) lie inside the declared output ranges.
    #[test]
    fn declared_output_ranges_hold_the_bounds_the_table_ranges_give() {
        use crate::controller::FEEDBACK_STATE_LIMIT_PCT as LIMIT;
        use crate::tables::{Feedforward, GAIN_MAX};
        let field = |key: &str| Feedforward::FIELDS.iter().find(|f| f.key == key).unwrap();
        let duty = field("u_pct");
        let (p_lo, p_hi) = (field("p_low_kpa"), field("p_high_kpa"));
        let margin = Tables::FIELDS
            .iter()
            .find(|f| f.key == "ref_margin_high_kpa")
            .unwrap();
        let inside = |name: &str, lo: f64, hi: f64| {
            let (min, max) = declared(name);
            assert!(
                min <= lo && hi <= max,
                "{name}: [{lo}, {hi}] not in [{min}, {max}]"
            );
        };
        let e_max = P_MAX * KPA_PER_PA;
        inside("u_wg", 0.0, 100.0);
        inside("u_ff", duty.min, duty.max);
        inside("u_i", -LIMIT, LIMIT);
        inside(
            "u_fb",
            -(GAIN_MAX * e_max + 2.0 * LIMIT),
            GAIN_MAX * e_max + 2.0 * LIMIT,
        );
        for k in ["Kp", "Ki", "Kd"] {
            inside(k, -GAIN_MAX * KPA_PER_PA, GAIN_MAX * KPA_PER_PA);
        }
        let r_min = (p_lo.min.min(p_hi.min) - margin.max) * PA_PER_KPA;
        let r_max = p_hi.max * PA_PER_KPA;
        assert!(r_min >= 0.0);
        inside("p_ref_filtered", r_min, r_max);
        inside("p_ref_clamped", r_min, r_max);
    }

    /// xorshift64*: a small deterministic generator for the mutation test.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
        }
        /// Uniform in [0, 1).
        fn unit(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }
        fn below(&mut self, n: usize) -> usize {
            (self.next() % n as u64) as usize
        }
    }

    /// A hostile value for a field with range [min, max].
    fn hostile(rng: &mut Rng, min: f64, max: f64) -> serde_json::Value {
        let x = match rng.below(16) {
            0 => 1e308,
            1 => -1e308,
            2 => 5e-324,
            3 => -5e-324,
            4 => 0.0,
            5 => -1.0,
            6 => 1e-300,
            7 => -1e6,
            8 => f64::NAN, // JSON has no NaN: becomes null
            9 => min,
            10 => max,
            11 => min - 1e-9 * (1.0 + min.abs()),
            12 => max + 1e-9 * (1.0 + max.abs()),
            13 => min + (max - min) * rng.unit() * 1e-6,
            _ => min + (max - min) * rng.unit(),
        };
        if min.fract() == 0.0 && max.fract() == 0.0 && max - min < 100.0 && rng.below(2) == 0 {
            // An integer field (ref_filter_stages) gets a whole number too.
            return serde_json::Value::from(x.round().clamp(-1e6, 1e6) as i64);
        }
        serde_json::Value::from(x)
    }

    /// One random number of the shipped file set to a hostile value; returns its name.
    fn mutate(rng: &mut Rng, v: &mut serde_json::Value) -> String {
        use crate::tables::{Feedforward, Schedule};
        let top: Vec<_> = Tables::FIELDS
            .iter()
            .map(|f| ("", f.key, f.min, f.max))
            .collect();
        let sched = Schedule::FIELDS
            .iter()
            .map(|f| ("schedule", f.key, f.min, f.max));
        let ff = Feedforward::FIELDS
            .iter()
            .map(|f| ("feedforward", f.key, f.min, f.max));
        let all: Vec<_> = top.into_iter().chain(sched).chain(ff).collect();
        let (table, key, min, max) = all[rng.below(all.len())];
        let mut at = if table.is_empty() {
            &mut *v
        } else {
            &mut v[table]
        };
        at = &mut at[key];
        let mut name = format!("{table}.{key}");
        while at.is_array() {
            let i = rng.below(at.as_array().map_or(1, Vec::len).max(1));
            name += &format!("[{i}]");
            at = &mut at[i];
        }
        let x = hostile(rng, min, max);
        name += &format!(" = {x}");
        *at = x;
        name
    }

    /// Issue 22: every table a user can write is refused when read, or runs with
    /// finite outputs inside their declared ranges (here: the shipped file with one
    /// to three random numbers set to extreme, tiny, negative, non-finite or
    /// boundary values, run at random inputs over their whole ranges).
    #[test]
    fn mutated_tables_are_refused_or_run_with_finite_in_range_outputs() {
        let shipped: serde_json::Value = serde_json::from_str(EMBEDDED_TABLES).unwrap();
        let outputs: Vec<_> = OUTPUTS
            .iter()
            .map(|&(RealRow { name, .. }, _)| (name, binding(name), declared(name)))
            .collect();
        let inputs: Vec<_> = [
            ("p_ref", P_MAX),
            ("p_ac", P_MAX),
            ("speed", SPEED_RANGE_RPM.1),
        ]
        .map(|(name, hi)| (binding(name), hi))
        .to_vec();
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
        let (mut refused, mut ran) = (0, 0);
        for case in 0..1000 {
            let mut v = shipped.clone();
            let edits: Vec<String> = (0..1 + rng.below(3))
                .map(|_| mutate(&mut rng, &mut v))
                .collect();
            let text = v.to_string();
            let tables = match Tables::from_json(&text) {
                Ok(t) => t,
                Err(e) => {
                    assert!(!e.is_empty());
                    refused += 1;
                    continue;
                }
            };
            ran += 1;
            let mut m = BoostController::instantiate(None, &mut Quiet).unwrap();
            m.tables_text = text;
            m.tables = tables;
            let ts = [TS_RANGE.0, 0.01, TS_RANGE.1][rng.below(3)];
            set(&mut m, "Ts", ts);
            // Speeds: often one of the tables' own (where a mutated value acts fully).
            let t = &m.tables;
            let speeds = [&t.schedule.speeds_rpm[..], &t.feedforward.speeds_rpm[..]].concat();
            let input = |rng: &mut Rng, m: &mut BoostController| {
                for (k, &(b, hi)) in inputs.iter().enumerate() {
                    let x = match rng.below(5) {
                        0 => 0.0,
                        1 => hi,
                        2 if k == 2 => speeds[rng.below(speeds.len())],
                        _ => hi * rng.unit(),
                    };
                    m.set_real(b, x, &mut Quiet).unwrap();
                }
            };
            input(&mut rng, &mut m);
            m.initialize(0.0, &mut Quiet).unwrap();
            for k in 0..60 {
                if k % 3 == 0 {
                    input(&mut rng, &mut m);
                }
                m.do_step(k as f64 * ts, ts, &mut Quiet).unwrap();
                for &(name, b, (min, max)) in &outputs {
                    let y = m.get_real(b);
                    assert!(
                        y.is_finite() && min <= y && y <= max,
                        "case {case}, {edits:?}, step {k}: {name} = {y} outside [{min}, {max}]"
                    );
                }
            }
        }
        // Both branches are exercised.
        assert!(refused > 100 && ran > 100, "refused {refused}, ran {ran}");
    }
}
