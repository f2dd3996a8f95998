//! The variable table, and the modelDescription.xml generated from it.
//!
//! A model describes itself once, as a slice of [`Variable`]s plus [`ModelInfo`] and
//! [`UnitDefinition`]s. The C ABI checks every call against this table (value
//! reference, type, causality, variability, min/max), and `model_description_xml`
//! writes the modelDescription.xml from the same table, so the two cannot drift.
//! The GUID is a hash of the generated description (with the GUID left out).

use super::snapshot::fnv1a64;
use std::fmt::Write as _;

/// FMI causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

/// FMI variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// FMI `initial` attribute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl Causality {
    /// The usual variability and `initial` for this causality: inputs continuous
    /// without `initial`, outputs continuous and calculated, parameters fixed and exact.
    pub fn default_variability(self) -> (Variability, Option<Initial>) {
        match self {
            Causality::Input => (Variability::Continuous, None),
            Causality::Output => (Variability::Continuous, Some(Initial::Calculated)),
            Causality::CalculatedParameter => (Variability::Fixed, Some(Initial::Calculated)),
            Causality::Parameter => (Variability::Fixed, Some(Initial::Exact)),
            Causality::Local => (Variability::Continuous, Some(Initial::Calculated)),
        }
    }
}

/// Type-specific attributes of a variable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// A Real, with its unit and bounds.
    Real {
        start: Option<f64>,
        unit: &'static str,
        display_unit: Option<&'static str>,
        min: f64,
        max: f64,
        nominal: f64,
    },
    /// An Integer with bounds.
    Integer {
        start: Option<i32>,
        min: i32,
        max: i32,
    },
    /// A Boolean.
    Boolean { start: Option<bool> },
    /// A String, with the values it accepts (empty = any).
    String {
        start: Option<&'static str>,
        allowed: &'static [&'static str],
    },
}

/// The four FMI 2 base types.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
    String,
}

impl BaseType {
    /// Name in messages and XML.
    pub fn name(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
            BaseType::String => "String",
        }
    }
}

/// One row of the variable table. `B` is the model's binding (how the model finds
/// the value); the FMI layer never looks inside it. Plain data (`Copy`), so that
/// the layer can hand out rows without borrowing the table.
#[derive(Clone, Copy, Debug)]
pub struct Variable<B> {
    /// Value reference; must equal the row's index in the table.
    pub vr: u32,
    /// Name (part of the interface).
    pub name: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    /// `None` = attribute omitted (as required for inputs).
    pub initial: Option<Initial>,
    pub kind: Kind,
    /// Meaning, with unit.
    pub description: &'static str,
    /// The model's handle for the value.
    pub binding: B,
}

/// The attributes of a Real variable that a model's table row gives, by name:
/// `RealRow::new("p_ac", "Pa").display_unit("kPa").range(0.0, 2e6).nominal(1e5)
/// .description("Boost pressure")`. Without `range` a Real is unbounded; without
/// `nominal` its nominal is 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RealRow {
    pub name: &'static str,
    pub unit: &'static str,
    pub display_unit: Option<&'static str>,
    pub min: f64,
    pub max: f64,
    pub nominal: f64,
    pub description: &'static str,
}

impl RealRow {
    /// A row for variable `name` in `unit`.
    pub const fn new(name: &'static str, unit: &'static str) -> RealRow {
        RealRow {
            name,
            unit,
            display_unit: None,
            min: f64::NEG_INFINITY,
            max: f64::INFINITY,
            nominal: 1.0,
            description: "",
        }
    }
    /// The unit users read it in (one of `unit`'s display units).
    pub const fn display_unit(self, display_unit: &'static str) -> RealRow {
        RealRow {
            display_unit: Some(display_unit),
            ..self
        }
    }
    /// The valid range [min, max].
    pub const fn range(self, min: f64, max: f64) -> RealRow {
        RealRow { min, max, ..self }
    }
    /// The typical magnitude.
    pub const fn nominal(self, nominal: f64) -> RealRow {
        RealRow { nominal, ..self }
    }
    /// What it is.
    pub const fn description(self, description: &'static str) -> RealRow {
        RealRow {
            description,
            ..self
        }
    }
}

impl<B> Variable<B> {
    /// A Real variable with the causality's default variability and initial; the
    /// value reference is assigned when the table is numbered (vr = index).
    pub fn real(row: RealRow, causality: Causality, start: Option<f64>, binding: B) -> Self {
        let RealRow {
            name,
            unit,
            display_unit,
            min,
            max,
            nominal,
            description,
        } = row;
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

    /// Base type of the variable.
    pub fn base_type(&self) -> BaseType {
        match self.kind {
            Kind::Real { .. } => BaseType::Real,
            Kind::Integer { .. } => BaseType::Integer,
            Kind::Boolean { .. } => BaseType::Boolean,
            Kind::String { .. } => BaseType::String,
        }
    }
    /// Whether this variable has a start value.
    pub fn has_start(&self) -> bool {
        match &self.kind {
            Kind::Real { start, .. } => start.is_some(),
            Kind::Integer { start, .. } => start.is_some(),
            Kind::Boolean { start } => start.is_some(),
            Kind::String { start, .. } => start.is_some(),
        }
    }
    /// Whether a Set of this variable is legal in the given phase
    /// (`before_exit_init` = Instantiated or InitializationMode).
    pub fn settable(&self, before_exit_init: bool) -> bool {
        match (self.causality, self.variability) {
            (Causality::Input, _) => true,
            (Causality::Parameter, Variability::Tunable) => true,
            (Causality::Parameter, Variability::Fixed) => before_exit_init,
            _ => false,
        }
    }
}

/// A unit of `<UnitDefinitions>`: SI base-unit exponents, factor and offset
/// (value in base units = factor · value + offset), and display units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitDefinition {
    pub name: &'static str,
    /// Exponents of kg, m, s, A, K, mol, cd, rad.
    pub exponents: [i8; 8],
    pub factor: f64,
    pub offset: f64,
    /// Display units: (name, factor, offset) with display = factor · value + offset.
    pub display: &'static [(&'static str, f64, f64)],
}

impl UnitDefinition {
    /// A unit without offset: name, exponents of (kg, m, s, A, K, mol, cd, rad),
    /// factor to the base unit, display units (name, factor, offset).
    pub const fn new(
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
}

/// Units that several FMUs declare (a connection needs the same unit on both sides,
/// and a unit shared by two tables is one definition), declared once here.
pub mod units {
    use super::UnitDefinition;

    /// Pressure [Pa], displayed in kPa or bar.
    pub const PASCAL: UnitDefinition = UnitDefinition::new(
        "Pa",
        [1, -1, -2, 0, 0, 0, 0, 0],
        1.0,
        &[("kPa", 1e-3, 0.0), ("bar", 1e-5, 0.0)],
    );
    /// Rotational speed [rpm] = π/30 rad/s.
    pub const RPM: UnitDefinition = UnitDefinition::new(
        "rpm",
        [0, 0, -1, 0, 0, 0, 0, 1],
        std::f64::consts::PI / 30.0,
        &[],
    );
    /// Percent [%] = 0.01.
    pub const PERCENT: UnitDefinition = UnitDefinition::new("%", [0; 8], 0.01, &[]);
    /// Dimensionless ["1"].
    pub const ONE: UnitDefinition = UnitDefinition::new("1", [0; 8], 1.0, &[]);
    /// A duty-cycle gain per pressure [%/Pa], displayed in %/kPa.
    pub const PERCENT_PER_PASCAL: UnitDefinition = UnitDefinition::new(
        "%/Pa",
        [-1, 1, 2, 0, 0, 0, 0, 0],
        0.01,
        &[("%/kPa", 1e3, 0.0)],
    );
}

/// The model-level facts of the description.
#[derive(Clone, Debug)]
pub struct ModelInfo {
    pub model_name: &'static str,
    pub model_identifier: &'static str,
    pub description: &'static str,
    pub author: &'static str,
    pub version: &'static str,
    pub copyright: &'static str,
    pub license: &'static str,
    pub generation_tool: &'static str,
    /// DefaultExperiment: start, stop, tolerance, step size [s].
    pub default_experiment: (f64, f64, f64, f64),
    /// What the model can do beyond what the layer always provides.
    pub capabilities: Capabilities,
}

/// The model-dependent capability flags. The others are fixed by what this layer
/// implements (FMUstate get/set/serialize: yes; asynchronous steps, interpolated
/// inputs, output derivatives, memory callbacks, FMI 3 event mode in Co-Simulation,
/// intermediate update, early return, clocks: no). Directional (and in FMI 3 adjoint)
/// derivatives are the model's choice ([`Capabilities::directional_derivative`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capabilities {
    /// `canHandleVariableCommunicationStepSize`.
    pub variable_step: bool,
    /// `providesDirectionalDerivative` (CS and ME): the model implements
    /// [`crate::Model::directional_derivative`] exactly (not by finite differences).
    pub directional_derivative: bool,
}

/// One continuous state of a Model Exchange model: the variable that holds it (a
/// continuous output or local) and the variable of its derivative (a continuous local,
/// written with `derivative="<index of the state>"`), by name.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContinuousState {
    pub state: &'static str,
    pub derivative: &'static str,
}

/// What makes a model Model Exchange: its continuous states in state-vector order (the
/// order of `<Derivatives>`) and its number of event indicators.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelExchangeInfo {
    pub states: &'static [ContinuousState],
    pub event_indicators: usize,
}

/// Check the states of a Model Exchange model against its table: every state and
/// derivative is a continuous Real output or local, each used once, and the
/// derivatives appear in the table in state-vector order (FMI lists `<Derivatives>`
/// by ascending index, and that order is the state vector's).
pub fn validate_states<B>(vars: &[Variable<B>], me: &ModelExchangeInfo) -> Result<(), String> {
    let find = |name: &str| vars.iter().position(|v| v.name == name);
    let mut last = None;
    let mut seen = std::collections::HashSet::new();
    for s in me.states {
        for (role, name) in [("state", s.state), ("derivative", s.derivative)] {
            let Some(i) = find(name) else {
                return Err(format!("{role} {name:?} is not a variable"));
            };
            let v = &vars[i];
            let ok = matches!(v.causality, Causality::Output | Causality::Local)
                && v.variability == Variability::Continuous
                && v.base_type() == BaseType::Real;
            if !ok {
                return Err(format!(
                    "{role} {name} must be a continuous Real output or local"
                ));
            }
            if !seen.insert(name) {
                return Err(format!("{name} is used twice among the states"));
            }
        }
        let d = find(s.derivative).unwrap_or(0);
        if last.is_some_and(|l| d < l) {
            return Err(format!(
                "derivative {} comes before the previous state's in the table",
                s.derivative
            ));
        }
        last = Some(d);
    }
    Ok(())
}

/// Log categories of the FMI layer: (name, description). The category of a message
/// follows from its status, and notices ([`crate::Log::notice`]) have their own
/// (see `Logger`).
pub const LOG_CATEGORIES: [(&str, &str); 6] = [
    (
        "logEvents",
        "Informational messages: mode changes, initialization",
    ),
    (
        "logNotices",
        "Notices that need no action, logged with status OK while the call returns OK: \
         an input clamped to its declared range, the operating point outside the \
         validated envelope, an output outside its declared range",
    ),
    ("logStatusWarning", "Warnings: the model's own warnings"),
    ("logStatusDiscard", "Discarded steps"),
    (
        "logStatusError",
        "Errors: illegal calls, invalid arguments (always logged)",
    ),
    ("logStatusFatal", "Fatal errors (always logged)"),
];

const BASE_UNIT_NAMES: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

/// Check a table for internal consistency: value references equal indices, unique
/// names, legal causality/variability/initial combinations, start where required and
/// inside min/max, every unit defined.
pub fn validate_table<B>(vars: &[Variable<B>], units: &[UnitDefinition]) -> Result<(), String> {
    let mut names = std::collections::HashSet::new();
    for (i, v) in vars.iter().enumerate() {
        let ctx = |m: &str| format!("variable {} (vr {}): {m}", v.name, v.vr);
        if v.vr as usize != i {
            return Err(ctx(&format!("value reference must equal its index {i}")));
        }
        if !names.insert(v.name) {
            return Err(ctx("duplicate name"));
        }
        if v.description.is_empty() {
            return Err(ctx("no description"));
        }
        use Causality as C;
        use Variability as V;
        match (v.causality, v.variability, v.initial) {
            (C::Parameter, V::Fixed | V::Tunable, Some(Initial::Exact)) => {}
            (C::Input, V::Continuous | V::Discrete, None) => {}
            (C::Output, V::Continuous | V::Discrete, Some(Initial::Calculated)) => {}
            (C::CalculatedParameter, V::Fixed | V::Tunable, Some(Initial::Calculated)) => {}
            (C::Local, _, _) => {}
            other => return Err(ctx(&format!("illegal combination {other:?}"))),
        }
        let needs_start = matches!(v.causality, C::Parameter | C::Input);
        let calculated = v.initial == Some(Initial::Calculated);
        if needs_start && !v.has_start() {
            return Err(ctx("start value required"));
        }
        if calculated && v.has_start() {
            return Err(ctx("a calculated variable must not have a start value"));
        }
        match &v.kind {
            Kind::Real {
                start,
                unit,
                display_unit,
                min,
                max,
                nominal,
            } => {
                if min.is_nan()
                    || max.is_nan()
                    || min > max
                    || !nominal.is_finite()
                    || *nominal <= 0.0
                {
                    return Err(ctx("min/max/nominal inconsistent"));
                }
                if let Some(s) = start {
                    if !s.is_finite() || s < min || s > max {
                        return Err(ctx(&format!("start {s} outside [{min}, {max}]")));
                    }
                }
                let Some(u) = units.iter().find(|u| u.name == *unit) else {
                    return Err(ctx(&format!("unit {unit} not defined")));
                };
                if let Some(d) = display_unit {
                    if !u.display.iter().any(|(n, _, _)| n == d) {
                        return Err(ctx(&format!("display unit {d} not defined for {unit}")));
                    }
                }
            }
            Kind::Integer { start, min, max } => {
                if min > max || start.is_some_and(|s| s < *min || s > *max) {
                    return Err(ctx("integer start/min/max inconsistent"));
                }
            }
            Kind::Boolean { .. } => {}
            Kind::String { start, allowed } => {
                if let Some(s) = start {
                    if !allowed.is_empty() && !allowed.contains(s) {
                        return Err(ctx(&format!("start {s:?} not among {allowed:?}")));
                    }
                }
            }
        }
    }
    Ok(())
}

/// XML-escape text for attribute values.
pub(crate) fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            '\n' => o.push_str("&#10;"),
            c => o.push(c),
        }
    }
    o
}

/// A real number as the XML carries it (shortest round-trip form).
pub(crate) fn num(x: f64) -> String {
    format!("{x:?}")
}

/// ` start="…"` of a Real, Integer or Boolean variable that has a start value, else
/// "" (FMI 2 and FMI 3 write it alike; a String's start differs between them).
pub(crate) fn start_attribute(kind: &Kind) -> String {
    match kind {
        Kind::Real { start: Some(s), .. } => format!(r#" start="{}""#, num(*s)),
        Kind::Integer { start: Some(s), .. } => format!(r#" start="{s}""#),
        Kind::Boolean { start: Some(s) } => format!(r#" start="{}""#, bool_str(*s)),
        _ => String::new(),
    }
}

pub(crate) fn bool_str(b: bool) -> &'static str {
    if b {
        "true"
    } else {
        "false"
    }
}

/// The ModelExchange capability flags, all set explicitly.
fn me_capabilities(c: Capabilities) -> [(&'static str, bool); 7] {
    [
        ("needsExecutionTool", false),
        ("completedIntegratorStepNotNeeded", false),
        ("canBeInstantiatedOnlyOncePerProcess", false),
        ("canNotUseMemoryManagementFunctions", true),
        ("canGetAndSetFMUstate", true),
        ("canSerializeFMUstate", true),
        ("providesDirectionalDerivative", c.directional_derivative),
    ]
}

/// The CoSimulation capability flags, all set explicitly: the model's and the
/// layer's fixed ones.
fn capabilities(c: Capabilities) -> [(&'static str, bool); 9] {
    [
        ("needsExecutionTool", false),
        ("canHandleVariableCommunicationStepSize", c.variable_step),
        ("canInterpolateInputs", false),
        ("canRunAsynchronuously", false),
        ("canBeInstantiatedOnlyOncePerProcess", false),
        ("canNotUseMemoryManagementFunctions", true),
        ("canGetAndSetFMUstate", true),
        ("canSerializeFMUstate", true),
        ("providesDirectionalDerivative", c.directional_derivative),
    ]
}

/// The direct dependencies of an output or a state derivative on the knowns, by
/// variable name (FMI `<Outputs>`, `<Derivatives>`); `None` = on all of them (the
/// attribute is omitted).
pub type Dependencies<'a, B> = &'a dyn Fn(&Variable<B>) -> Option<Vec<&'static str>>;

/// A `<Unknown>` element: 1-based index and the dependencies' indices.
fn unknown<B>(w: &mut String, vars: &[Variable<B>], i: usize, deps: Option<Vec<&'static str>>) {
    let _ = write!(w, r#"      <Unknown index="{i}""#);
    if let Some(names) = deps {
        let mut idx: Vec<usize> = names
            .iter()
            .filter_map(|n| vars.iter().position(|v| v.name == *n))
            .map(|k| k + 1)
            .collect();
        idx.sort_unstable();
        idx.dedup();
        let idx: Vec<String> = idx.iter().map(|k| k.to_string()).collect();
        let _ = write!(w, r#" dependencies="{}""#, idx.join(" "));
    }
    let _ = writeln!(w, "/>");
}

/// `<UnitDefinitions>` (the same in FMI 2.0 and 3.0).
pub(crate) fn write_unit_definitions(w: &mut String, units: &[UnitDefinition]) {
    let _ = writeln!(w, "  <UnitDefinitions>");
    for u in units {
        let _ = write!(w, r#"    <Unit name="{}"><BaseUnit"#, esc(u.name));
        for (e, n) in u.exponents.iter().zip(BASE_UNIT_NAMES) {
            if *e != 0 {
                let _ = write!(w, r#" {n}="{e}""#);
            }
        }
        if u.factor != 1.0 {
            let _ = write!(w, r#" factor="{}""#, num(u.factor));
        }
        if u.offset != 0.0 {
            let _ = write!(w, r#" offset="{}""#, num(u.offset));
        }
        let _ = write!(w, "/>");
        for (n, f, o) in u.display {
            let _ = write!(w, r#"<DisplayUnit name="{}" factor="{}""#, esc(n), num(*f));
            if *o != 0.0 {
                let _ = write!(w, r#" offset="{}""#, num(*o));
            }
            let _ = write!(w, "/>");
        }
        let _ = writeln!(w, "</Unit>");
    }
    let _ = writeln!(w, "  </UnitDefinitions>");
}

/// `<LogCategories>` (the same in FMI 2.0 and 3.0).
pub(crate) fn write_log_categories(w: &mut String) {
    let _ = writeln!(w, "  <LogCategories>");
    for (n, d) in LOG_CATEGORIES {
        let _ = writeln!(w, r#"    <Category name="{n}" description="{}"/>"#, esc(d));
    }
    let _ = writeln!(w, "  </LogCategories>");
}

/// `<DefaultExperiment>` (the same in FMI 2.0 and 3.0).
pub(crate) fn write_default_experiment(w: &mut String, info: &ModelInfo) {
    let (t0, t1, tol, h) = info.default_experiment;
    let _ = writeln!(
        w,
        r#"  <DefaultExperiment startTime="{}" stopTime="{}" tolerance="{}" stepSize="{}"/>"#,
        num(t0),
        num(t1),
        num(tol),
        num(h)
    );
}

fn body<B>(
    info: &ModelInfo,
    vars: &[Variable<B>],
    units: &[UnitDefinition],
    me: Option<&ModelExchangeInfo>,
    deps: Dependencies<B>,
    guid: &str,
) -> String {
    let index_of = |name: &str| vars.iter().position(|v| v.name == name).map(|i| i + 1);
    // derivative variable index (1-based) -> its state's index
    let derivative_of = |name: &str| -> Option<usize> {
        me?.states
            .iter()
            .find(|s| s.derivative == name)
            .and_then(|s| index_of(s.state))
    };
    let mut x = String::new();
    let w = &mut x;
    let _ = writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        w,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{}" description="{}" author="{}" version="{}" copyright="{}" license="{}" generationTool="{}" variableNamingConvention="flat" numberOfEventIndicators="{}">"#,
        esc(info.model_name),
        esc(guid),
        esc(info.description),
        esc(info.author),
        esc(info.version),
        esc(info.copyright),
        esc(info.license),
        esc(info.generation_tool),
        me.map_or(0, |m| m.event_indicators)
    );
    if me.is_some() {
        let _ = write!(
            w,
            r#"  <ModelExchange modelIdentifier="{}""#,
            esc(info.model_identifier)
        );
        for (k, v) in me_capabilities(info.capabilities) {
            let _ = write!(w, r#" {k}="{}""#, bool_str(v));
        }
        let _ = writeln!(w, "/>");
    }
    let _ = write!(
        w,
        r#"  <CoSimulation modelIdentifier="{}""#,
        esc(info.model_identifier)
    );
    for (k, v) in capabilities(info.capabilities) {
        let _ = write!(w, r#" {k}="{}""#, bool_str(v));
    }
    let _ = writeln!(w, r#" maxOutputDerivativeOrder="0"/>"#);

    write_unit_definitions(w, units);
    write_log_categories(w);
    write_default_experiment(w, info);

    let _ = writeln!(w, "  <ModelVariables>");
    for (i, v) in vars.iter().enumerate() {
        let _ = write!(
            w,
            r#"    <!-- {} -->{}    <ScalarVariable name="{}" valueReference="{}" description="{}" causality="{}" variability="{}""#,
            i + 1,
            "\n",
            esc(v.name),
            v.vr,
            esc(v.description),
            causality_str(v.causality),
            variability_str(v.variability)
        );
        if let Some(ini) = v.initial {
            let _ = write!(w, r#" initial="{}""#, initial_str(ini));
        }
        let _ = write!(w, ">\n      ");
        match &v.kind {
            Kind::Real {
                unit,
                display_unit,
                min,
                max,
                nominal,
                ..
            } => {
                let _ = write!(w, r#"<Real unit="{}""#, esc(unit));
                if let Some(d) = display_unit {
                    let _ = write!(w, r#" displayUnit="{}""#, esc(d));
                }
                let _ = write!(
                    w,
                    r#" min="{}" max="{}" nominal="{}""#,
                    num(*min),
                    num(*max),
                    num(*nominal)
                );
                w.push_str(&start_attribute(&v.kind));
                if let Some(k) = derivative_of(v.name) {
                    let _ = write!(w, r#" derivative="{k}""#);
                }
                let _ = write!(w, "/>");
            }
            Kind::Integer { min, max, .. } => {
                let _ = write!(w, r#"<Integer min="{min}" max="{max}""#);
                w.push_str(&start_attribute(&v.kind));
                let _ = write!(w, "/>");
            }
            Kind::Boolean { .. } => {
                let _ = write!(w, "<Boolean");
                w.push_str(&start_attribute(&v.kind));
                let _ = write!(w, "/>");
            }
            Kind::String { start, .. } => {
                let _ = write!(w, "<String");
                if let Some(s) = start {
                    let _ = write!(w, r#" start="{}""#, esc(s));
                }
                let _ = write!(w, "/>");
            }
        }
        let _ = writeln!(w, "\n    </ScalarVariable>");
    }
    let _ = writeln!(w, "  </ModelVariables>");

    let outputs: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    let derivatives: Vec<usize> = me
        .map(|m| {
            m.states
                .iter()
                .filter_map(|s| index_of(s.derivative))
                .collect()
        })
        .unwrap_or_default();
    let states: Vec<usize> = me
        .map(|m| m.states.iter().filter_map(|s| index_of(s.state)).collect())
        .unwrap_or_default();
    let _ = writeln!(w, "  <ModelStructure>");
    if !outputs.is_empty() {
        let _ = writeln!(w, "    <Outputs>");
        for &i in &outputs {
            unknown(w, vars, i, deps(&vars[i - 1]));
        }
        let _ = writeln!(w, "    </Outputs>");
    }
    if !derivatives.is_empty() {
        let _ = writeln!(w, "    <Derivatives>");
        for &i in &derivatives {
            unknown(w, vars, i, deps(&vars[i - 1]));
        }
        let _ = writeln!(w, "    </Derivatives>");
    }
    // InitialUnknowns: every output and every state and derivative (all calculated at
    // initialization), ascending, with the attribute omitted (= may depend on every
    // known), which is true of a model that computes its initial values from all
    // inputs and parameters.
    let mut initial: Vec<usize> = outputs
        .iter()
        .chain(&states)
        .chain(&derivatives)
        .copied()
        .collect();
    initial.sort_unstable();
    initial.dedup();
    if !initial.is_empty() {
        let _ = writeln!(w, "    <InitialUnknowns>");
        for i in &initial {
            let _ = writeln!(w, r#"      <Unknown index="{i}"/>"#);
        }
        let _ = writeln!(w, "    </InitialUnknowns>");
    }
    let _ = writeln!(w, "  </ModelStructure>");
    let _ = writeln!(w, "</fmiModelDescription>");
    x
}

pub(crate) fn causality_str(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

pub(crate) fn variability_str(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

pub(crate) fn initial_str(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Approx => "approx",
        Initial::Calculated => "calculated",
    }
}

/// The GUID: two FNV-1a 64 hashes of the description without GUID, as a UUID.
pub fn guid<B>(
    info: &ModelInfo,
    vars: &[Variable<B>],
    units: &[UnitDefinition],
    me: Option<&ModelExchangeInfo>,
    deps: Dependencies<B>,
) -> String {
    // The names are left out: variants of one binary under other names (same
    // table) share the GUID, which the binary computes without knowing its name.
    let anonymous = ModelInfo {
        model_name: "",
        model_identifier: "",
        ..info.clone()
    };
    let text = body(&anonymous, vars, units, me, deps, "");
    let a = fnv1a64(text.as_bytes());
    let b = fnv1a64(format!("{}{text}", a).as_bytes());
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

/// Characters of a GUID before its last 16 hex digits: `{xxxxxxxx-xxxx-xxxx-`.
const GUID_INTERFACE_LEN: usize = 20;

/// `interface` (a [`guid`]) with its last 16 hex digits replaced by `fingerprint`:
/// the GUID of an FMU of that interface whose instance loads what `fingerprint`
/// names (e.g. its parameter set).
pub fn guid_with(interface: &str, fingerprint: u64) -> String {
    let head = interface.get(..GUID_INTERFACE_LEN).unwrap_or(interface);
    format!(
        "{head}{:04x}-{:012x}}}",
        fingerprint >> 48,
        fingerprint & 0xffff_ffff_ffff
    )
}

/// Whether two GUIDs share their interface part (all but the last 16 hex digits).
pub fn same_interface(a: &str, b: &str) -> bool {
    a.len() == b.len()
        && a.len() > GUID_INTERFACE_LEN
        && a.as_bytes()[..GUID_INTERFACE_LEN] == b.as_bytes()[..GUID_INTERFACE_LEN]
}

/// The complete modelDescription.xml.
pub fn model_description_xml<B>(
    info: &ModelInfo,
    vars: &[Variable<B>],
    units: &[UnitDefinition],
    me: Option<&ModelExchangeInfo>,
    deps: Dependencies<B>,
) -> String {
    body(
        info,
        vars,
        units,
        me,
        deps,
        &guid(info, vars, units, me, deps),
    )
}

/// The modelDescription.xml of a table under a GUID computed elsewhere (a variant's
/// start values under the GUID of the model's own table).
pub fn description_xml<B>(
    info: &ModelInfo,
    vars: &[Variable<B>],
    units: &[UnitDefinition],
    me: Option<&ModelExchangeInfo>,
    deps: Dependencies<B>,
    guid: &str,
) -> String {
    body(info, vars, units, me, deps, guid)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A pressure unit with kPa (also the FMI 3.0 description's tests').
    pub(crate) const UNITS: [UnitDefinition; 1] = [UnitDefinition {
        name: "Pa",
        exponents: [1, -1, -2, 0, 0, 0, 0, 0],
        factor: 1.0,
        offset: 0.0,
        display: &[("kPa", 0.001, 0.0)],
    }];

    /// A model's info (also the FMI 3.0 description's tests').
    pub(crate) fn info() -> ModelInfo {
        ModelInfo {
            model_name: "T",
            model_identifier: "T",
            description: "test <model>",
            author: "",
            version: "1",
            copyright: "",
            license: "",
            generation_tool: "t",
            default_experiment: (0.0, 1.0, 1e-6, 0.01),
            capabilities: Capabilities {
                variable_step: true,
                directional_derivative: false,
            },
        }
    }

    fn table() -> Vec<Variable<()>> {
        vec![
            Variable {
                vr: 0,
                name: "p_in",
                causality: Causality::Input,
                variability: Variability::Continuous,
                initial: None,
                kind: Kind::Real {
                    start: Some(1e5),
                    unit: "Pa",
                    display_unit: Some("kPa"),
                    min: 0.0,
                    max: 1e6,
                    nominal: 1e5,
                },
                description: "inlet",
                binding: (),
            },
            Variable {
                vr: 1,
                name: "p_out",
                causality: Causality::Output,
                variability: Variability::Continuous,
                initial: Some(Initial::Calculated),
                kind: Kind::Real {
                    start: None,
                    unit: "Pa",
                    display_unit: None,
                    min: 0.0,
                    max: 1e6,
                    nominal: 1e5,
                },
                description: "outlet",
                binding: (),
            },
        ]
    }

    #[test]
    fn valid_table_passes_and_xml_lists_outputs() {
        let t = table();
        validate_table(&t, &UNITS).unwrap();
        let xml = model_description_xml(&info(), &t, &UNITS, None, &|_| None);
        assert!(xml.contains(r#"<Unknown index="2"/>"#));
        assert!(!xml.contains(r#"<Unknown index="1"/>"#));
        assert!(xml.contains("test &lt;model&gt;"));
        assert!(xml.contains(r#"<BaseUnit kg="1" m="-1" s="-2"/>"#));
    }

    #[test]
    fn guid_changes_with_the_interface() {
        let t = table();
        let g1 = guid(&info(), &t, &UNITS, None, &|_| None);
        let mut t2 = table();
        t2[1].name = "p_out2";
        assert_ne!(g1, guid(&info(), &t2, &UNITS, None, &|_| None));
        assert_eq!(g1, guid(&info(), &table(), &UNITS, None, &|_| None));
        assert_eq!(g1.len(), 38);
        // A fingerprint replaces the last 16 hex digits only.
        let g = guid_with(&g1, 0x0123_4567_89ab_cdef);
        assert_eq!(g.len(), 38);
        assert_eq!(&g[..20], &g1[..20]);
        assert_eq!(&g[20..], "0123-456789abcdef}");
        assert!(same_interface(&g, &g1) && same_interface(&g1, &g));
        assert!(!same_interface(
            &g,
            &guid(&info(), &t2, &UNITS, None, &|_| None)
        ));
        assert!(!same_interface(&g, "{short}") && !same_interface("é", "é"));
    }

    #[test]
    fn invalid_tables_are_refused() {
        let mut t = table();
        t[1].vr = 5;
        assert!(validate_table(&t, &UNITS).unwrap_err().contains("index"));
        let mut t = table();
        t[0].initial = Some(Initial::Exact);
        assert!(validate_table(&t, &UNITS).unwrap_err().contains("illegal"));
        let mut t = table();
        if let Kind::Real { start, .. } = &mut t[1].kind {
            *start = Some(1.0);
        }
        assert!(validate_table(&t, &UNITS)
            .unwrap_err()
            .contains("calculated"));
        let mut t = table();
        if let Kind::Real { unit, .. } = &mut t[0].kind {
            *unit = "bar";
        }
        assert!(validate_table(&t, &UNITS)
            .unwrap_err()
            .contains("not defined"));
        let mut t = table();
        if let Kind::Real { start, .. } = &mut t[0].kind {
            *start = Some(2e6);
        }
        assert!(validate_table(&t, &UNITS).unwrap_err().contains("outside"));
    }

    #[test]
    fn settable_follows_causality_and_phase() {
        let t = table();
        assert!(t[0].settable(true) && t[0].settable(false));
        assert!(!t[1].settable(true));
    }
}
