//! The FMI 3.0 modelDescription.xml, generated from the same variable table as the
//! FMI 2.0 one ([`crate::variables`]), so the two versions of an FMU cannot drift.
//!
//! What FMI 3.0 changes in the description, and how the table maps onto it:
//! - `instantiationToken` is the FMI 2.0 GUID, the parameter-set fingerprint included
//!   ([`crate::guid_of`]): one token identifies the interface and the data in both
//!   versions.
//! - Typed elements (`<Float64>`, `<Int32>`, `<Boolean>`, `<String>` with a `<Start>`
//!   child) instead of `<ScalarVariable>`; value references are the table's (its
//!   indices), the same as in FMI 2.0.
//! - The independent variable `time`, first, with
//!   [`crate::FMI3_TIME_VALUE_REFERENCE`] (value references are global across types in
//!   FMI 3.0, so it needs one that no table row has) and unit `s`.
//! - `<ModelStructure>` lists value references, not indices: `<Output>` in table
//!   order, `<ContinuousStateDerivative>` in state-vector order, `<InitialUnknown>`
//!   (outputs, calculated parameters, states and derivatives that are calculated) in
//!   table order; dependencies as value references of the knowns.
//! - The capability flags, all set explicitly ([`interface_flags`], [`cs_flags`],
//!   [`me_flags`]). No event mode, no intermediate update, no early return, no
//!   clocks: what the layer does not implement is declared false.
//!
//! Units, display units and nominals are declared as `<Float64Type>`s of
//! `<TypeDefinitions>`, one per distinct (unit, display unit, nominal) of the table, named
//! after the unit (`Pa`, `Pa_2`, … when a unit comes with several display units or
//! nominals), and each `<Float64>` names its type (`declaredType`) and carries its own
//! min, max and start. That is the form the Reference-FMUs use, and the one importers with
//! partial FMI 3.0 readers parse (the `fmi` crate's fmi-schema 0.8 knows `unit`,
//! `displayUnit` and `nominal` on a type only).

use crate::variables::{
    bool_str, causality_str, esc, initial_str, num, start_attribute, validate_states,
    variability_str, write_default_experiment, write_log_categories, write_unit_definitions,
    Capabilities, Causality, Dependencies, Initial, Kind, ModelExchangeInfo, ModelInfo,
    UnitDefinition, Variable,
};
use crate::{Model, FMI3_TIME_VALUE_REFERENCE};
use std::fmt::Write as _;
use std::path::Path;

/// The unit of `time` [s], declared in the description when the model's own units
/// lack it.
const SECOND: UnitDefinition = UnitDefinition::new("s", [0, 0, 1, 0, 0, 0, 0, 0], 1.0, &[]);

/// The flags of FMI 3.0's `fmi3InterfaceType`, common to Model Exchange and
/// Co-Simulation: FMUstate get/set/serialize (the layer's), directional and adjoint
/// derivatives (the model's; both come from the same exact derivatives, so a model
/// that provides one provides the other).
fn interface_flags(c: Capabilities) -> [(&'static str, bool); 7] {
    [
        ("needsExecutionTool", false),
        ("canBeInstantiatedOnlyOncePerProcess", false),
        ("canGetAndSetFMUState", true),
        ("canSerializeFMUState", true),
        ("providesDirectionalDerivatives", c.directional_derivative),
        ("providesAdjointDerivatives", c.directional_derivative),
        ("providesPerElementDependencies", false),
    ]
}

/// The Model Exchange flags beyond [`interface_flags`]: fmi3CompletedIntegratorStep
/// is wanted (the model checks its envelope there, as in FMI 2.0).
fn me_flags() -> [(&'static str, bool); 2] {
    [
        ("needsCompletedIntegratorStep", true),
        ("providesEvaluateDiscreteStates", false),
    ]
}

/// The Co-Simulation flags beyond [`interface_flags`]: the variable step is the
/// model's; event mode, intermediate update and early return are not implemented.
fn cs_flags(c: Capabilities) -> [(&'static str, bool); 6] {
    [
        ("canHandleVariableCommunicationStepSize", c.variable_step),
        ("providesIntermediateUpdate", false),
        ("mightReturnEarlyFromDoStep", false),
        ("canReturnEarlyAfterIntermediateUpdate", false),
        ("hasEventMode", false),
        ("providesEvaluateDiscreteStates", false),
    ]
}

/// The FMI 3.0 modelDescription.xml of model `M`'s `table` (an instance's
/// [`Model::table`]) under `info` (whose names may be a variant's), with `token` (the
/// instance's [`crate::guid_of`], which is also its FMI 2.0 GUID).
pub fn model_description<M: Model>(
    info: &ModelInfo,
    table: &[Variable<M::Binding>],
    token: &str,
) -> Result<String, String> {
    description_xml(
        info,
        table,
        M::units(),
        M::model_exchange(),
        &|v: &Variable<M::Binding>| M::dependencies(v.binding),
        token,
    )
}

/// Write the FMI 3.0 files of an FMU into `dir`: `modelDescription.xml` and, when a
/// terminal of [`crate::terminals`] fits the table, `terminalsAndIcons/terminalsAndIcons.xml`.
pub fn write<M: Model>(
    dir: &Path,
    info: &ModelInfo,
    table: &[Variable<M::Binding>],
    token: &str,
) -> Result<(), String> {
    let io = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let md = dir.join("modelDescription.xml");
    std::fs::write(&md, model_description::<M>(info, table, token)?).map_err(|e| io(&md, e))?;
    if let Some(xml) = crate::terminals::terminals_and_icons_xml(table) {
        let t = dir.join("terminalsAndIcons");
        std::fs::create_dir_all(&t).map_err(|e| io(&t, e))?;
        let f = t.join("terminalsAndIcons.xml");
        std::fs::write(&f, xml).map_err(|e| io(&f, e))?;
    }
    Ok(())
}

/// A `<Float64Type>`: what the table's Real rows share.
struct Float64Type {
    name: String,
    unit: &'static str,
    display_unit: Option<&'static str>,
    nominal: Option<f64>,
}

impl Float64Type {
    fn key(&self) -> (&'static str, Option<&'static str>, Option<f64>) {
        (self.unit, self.display_unit, self.nominal)
    }
}

/// The Float64 types of a table: time's (`s`, no nominal) first, then one per distinct
/// (unit, display unit, nominal) of its Real rows in table order, named after the unit
/// (the second and later of a unit get `_2`, `_3`, …).
fn float64_types<B>(vars: &[Variable<B>]) -> Vec<Float64Type> {
    let rows = vars.iter().filter_map(|v| match v.kind {
        Kind::Real {
            unit,
            display_unit,
            nominal,
            ..
        } => Some((unit, display_unit, Some(nominal))),
        _ => None,
    });
    let mut types: Vec<Float64Type> = Vec::new();
    for key in std::iter::once((SECOND.name, None, None)).chain(rows) {
        if types.iter().any(|t| t.key() == key) {
            continue;
        }
        let (unit, display_unit, nominal) = key;
        let same_unit = types.iter().filter(|t| t.unit == unit).count();
        let name = match same_unit {
            0 => unit.to_string(),
            n => format!("{unit}_{}", n + 1),
        };
        types.push(Float64Type {
            name,
            unit,
            display_unit,
            nominal,
        });
    }
    types
}

/// The FMI 3.0 modelDescription.xml of a table. `Err` for what FMI 3.0 cannot say the
/// way the table does: event indicators (FMI 3.0 lists them as variables, which the
/// table has none of) and a table row on [`FMI3_TIME_VALUE_REFERENCE`].
pub fn description_xml<B>(
    info: &ModelInfo,
    vars: &[Variable<B>],
    units: &[UnitDefinition],
    me: Option<&ModelExchangeInfo>,
    deps: Dependencies<B>,
    token: &str,
) -> Result<String, String> {
    if let Some(m) = me {
        validate_states(vars, m)?;
        if m.event_indicators > 0 {
            return Err(format!(
                "{} event indicators: the FMI 3.0 description lists event indicators as \
                 variables, which the table does not declare",
                m.event_indicators
            ));
        }
    }
    if vars.iter().any(|v| v.vr == FMI3_TIME_VALUE_REFERENCE) {
        return Err(format!(
            "a variable has value reference {FMI3_TIME_VALUE_REFERENCE}, which is time's"
        ));
    }
    let vr_of = |name: &str| vars.iter().find(|v| v.name == name).map(|v| v.vr);
    // (state, derivative) value references in state-vector order.
    let states: Vec<(u32, u32)> = me
        .map(|m| {
            m.states
                .iter()
                .filter_map(|s| Some((vr_of(s.state)?, vr_of(s.derivative)?)))
                .collect()
        })
        .unwrap_or_default();
    let types = float64_types(vars);
    let mut all_units: Vec<UnitDefinition> = units.to_vec();
    if !units.iter().any(|u| u.name == SECOND.name) {
        all_units.push(SECOND);
    }

    let mut x = String::new();
    let w = &mut x;
    let _ = writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        w,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{}" instantiationToken="{}" description="{}" author="{}" version="{}" copyright="{}" license="{}" generationTool="{}" variableNamingConvention="flat">"#,
        esc(info.model_name),
        esc(token),
        esc(info.description),
        esc(info.author),
        esc(info.version),
        esc(info.copyright),
        esc(info.license),
        esc(info.generation_tool),
    );
    let flags = |w: &mut String, f: &[(&str, bool)]| {
        for (k, v) in f {
            let _ = write!(w, r#" {k}="{}""#, bool_str(*v));
        }
    };
    let id = esc(info.model_identifier);
    if me.is_some() {
        let _ = write!(w, r#"  <ModelExchange modelIdentifier="{id}""#);
        flags(w, &interface_flags(info.capabilities));
        flags(w, &me_flags());
        let _ = writeln!(w, "/>");
    }
    let _ = write!(w, r#"  <CoSimulation modelIdentifier="{id}""#);
    flags(w, &interface_flags(info.capabilities));
    flags(w, &cs_flags(info.capabilities));
    let _ = writeln!(w, r#" maxOutputDerivativeOrder="0"/>"#);
    write_unit_definitions(w, &all_units);
    let _ = writeln!(w, "  <TypeDefinitions>");
    for t in &types {
        let _ = write!(
            w,
            r#"    <Float64Type name="{}" unit="{}""#,
            esc(&t.name),
            esc(t.unit)
        );
        if let Some(d) = t.display_unit {
            let _ = write!(w, r#" displayUnit="{}""#, esc(d));
        }
        if let Some(n) = t.nominal {
            let _ = write!(w, r#" nominal="{}""#, num(n));
        }
        let _ = writeln!(w, "/>");
    }
    let _ = writeln!(w, "  </TypeDefinitions>");
    write_log_categories(w);
    write_default_experiment(w, info);

    let _ = writeln!(w, "  <ModelVariables>");
    let _ = writeln!(
        w,
        r#"    <Float64 name="time" valueReference="{FMI3_TIME_VALUE_REFERENCE}" description="Simulation time" causality="independent" variability="continuous" declaredType="{}"/>"#,
        esc(&types[0].name)
    );
    for v in vars {
        let element = match v.kind {
            Kind::Real { .. } => "Float64",
            Kind::Integer { .. } => "Int32",
            Kind::Boolean { .. } => "Boolean",
            Kind::String { .. } => "String",
        };
        let _ = write!(
            w,
            r#"    <{element} name="{}" valueReference="{}" description="{}" causality="{}" variability="{}""#,
            esc(v.name),
            v.vr,
            esc(v.description),
            causality_str(v.causality),
            variability_str(v.variability)
        );
        if let Some(i) = v.initial {
            let _ = write!(w, r#" initial="{}""#, initial_str(i));
        }
        match v.kind {
            Kind::Real {
                unit,
                display_unit,
                min,
                max,
                nominal,
                ..
            } => {
                let key = (unit, display_unit, Some(nominal));
                let declared = types
                    .iter()
                    .find(|t| t.key() == key)
                    .map_or("", |t| &t.name);
                let _ = write!(
                    w,
                    r#" declaredType="{}" min="{}" max="{}""#,
                    esc(declared),
                    num(min),
                    num(max)
                );
                w.push_str(&start_attribute(&v.kind));
                if let Some((state, _)) = states.iter().find(|(_, d)| *d == v.vr) {
                    let _ = write!(w, r#" derivative="{state}""#);
                }
                let _ = writeln!(w, "/>");
            }
            Kind::Integer { min, max, .. } => {
                let _ = write!(w, r#" min="{min}" max="{max}""#);
                w.push_str(&start_attribute(&v.kind));
                let _ = writeln!(w, "/>");
            }
            Kind::Boolean { .. } => {
                w.push_str(&start_attribute(&v.kind));
                let _ = writeln!(w, "/>");
            }
            Kind::String { start, .. } => match start {
                Some(s) => {
                    let _ = writeln!(w, ">\n      <Start value=\"{}\"/>\n    </String>", esc(s));
                }
                None => {
                    let _ = writeln!(w, "/>");
                }
            },
        }
    }
    let _ = writeln!(w, "  </ModelVariables>");

    let _ = writeln!(w, "  <ModelStructure>");
    let unknown = |w: &mut String, element: &str, v: &Variable<B>, with_deps: bool| {
        let _ = write!(w, r#"    <{element} valueReference="{}""#, v.vr);
        if let Some(names) = with_deps.then(|| deps(v)).flatten() {
            let mut known: Vec<u32> = names.iter().filter_map(|n| vr_of(n)).collect();
            known.sort_unstable();
            known.dedup();
            let known: Vec<String> = known.iter().map(u32::to_string).collect();
            let _ = write!(w, r#" dependencies="{}""#, known.join(" "));
        }
        let _ = writeln!(w, "/>");
    };
    for v in vars.iter().filter(|v| v.causality == Causality::Output) {
        unknown(w, "Output", v, true);
    }
    for &(_, d) in &states {
        if let Some(v) = vars.iter().find(|v| v.vr == d) {
            unknown(w, "ContinuousStateDerivative", v, true);
        }
    }
    // InitialUnknown: the calculated outputs, calculated parameters, states and
    // derivatives, once each, in table order, with the dependencies omitted (= on
    // every known), which is true of a model that computes its initial values from
    // all inputs and parameters.
    let is_state = |vr: u32| states.iter().any(|&(s, d)| s == vr || d == vr);
    let calculated =
        |v: &Variable<B>| matches!(v.initial, Some(Initial::Calculated | Initial::Approx));
    for v in vars {
        let initial_unknown = match v.causality {
            Causality::Output => calculated(v),
            Causality::CalculatedParameter => true,
            _ => is_state(v.vr) && calculated(v),
        };
        if initial_unknown {
            unknown(w, "InitialUnknown", v, false);
        }
    }
    let _ = writeln!(w, "  </ModelStructure>");
    let _ = writeln!(w, "</fmiModelDescription>");
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::{ContinuousState, RealRow, Variability};

    use crate::variables::tests::UNITS;

    /// The layer's test model, with directional (and so adjoint) derivatives.
    fn info() -> ModelInfo {
        let mut info = crate::variables::tests::info();
        info.capabilities.directional_derivative = true;
        info
    }

    fn real(vr: u32, name: &'static str, causality: Causality, start: Option<f64>) -> Variable<()> {
        let mut v = Variable::real(
            RealRow::new(name, "Pa")
                .display_unit("kPa")
                .range(0.0, 1e6)
                .nominal(1e5)
                .description("a pressure"),
            causality,
            start,
            (),
        );
        v.vr = vr;
        v
    }

    /// u (input), p (output and state), der(p) (local), mode (String parameter).
    fn table() -> Vec<Variable<()>> {
        let mut t = vec![
            real(0, "u", Causality::Input, Some(1e5)),
            real(1, "p", Causality::Output, None),
            real(2, "der(p)", Causality::Local, None),
        ];
        t.push(Variable {
            vr: 3,
            name: "mode",
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            kind: Kind::String {
                start: Some("a&b"),
                allowed: &[],
            },
            description: "a string",
            binding: (),
        });
        t
    }

    const ME: ModelExchangeInfo = ModelExchangeInfo {
        states: &[ContinuousState {
            state: "p",
            derivative: "der(p)",
        }],
        event_indicators: 0,
    };

    fn xml(me: Option<&ModelExchangeInfo>) -> String {
        let deps = |v: &Variable<()>| match v.name {
            "p" => Some(vec!["p"]),
            _ => Some(vec!["u", "p"]),
        };
        description_xml(&info(), &table(), &UNITS, me, &deps, "{tok}").unwrap()
    }

    #[test]
    fn variables_are_typed_elements_after_time() {
        let x = xml(Some(&ME));
        let time = x
            .find(r#"<Float64 name="time" valueReference="1000000""#)
            .unwrap();
        assert!(time < x.find(r#"<Float64 name="u""#).unwrap(), "{x}");
        assert!(
            x.contains(r#"causality="independent" variability="continuous" declaredType="s"/>"#)
        );
        // Types: time's, then one per (unit, display unit, nominal) of the table.
        assert!(x.contains(
            "<TypeDefinitions>\n    <Float64Type name=\"s\" unit=\"s\"/>\n    <Float64Type name=\"Pa\" unit=\"Pa\" displayUnit=\"kPa\" nominal=\"100000.0\"/>\n  </TypeDefinitions>"
        ), "{x}");
        // "s" is defined although the model's units lack it.
        assert!(
            x.contains(r#"<Unit name="s"><BaseUnit s="1"/></Unit>"#),
            "{x}"
        );
        assert!(x.contains(
            r#"<Float64 name="u" valueReference="0" description="a pressure" causality="input" variability="continuous" declaredType="Pa" min="0.0" max="1000000.0" start="100000.0"/>"#
        ), "{x}");
        // der(p) names its state by value reference.
        assert!(x.contains(r#"max="1000000.0" derivative="1"/>"#), "{x}");
        assert!(x.contains("<String name=\"mode\""));
        assert!(
            x.contains("<Start value=\"a&amp;b\"/>\n    </String>"),
            "{x}"
        );
        assert!(x.contains(r#"instantiationToken="{tok}""#) && !x.contains("guid="));
        assert!(x.contains("test &lt;model&gt;"));
    }

    #[test]
    fn model_structure_is_by_value_reference() {
        let x = xml(Some(&ME));
        let structure = &x[x.find("<ModelStructure>").unwrap()..];
        assert_eq!(
            structure,
            "<ModelStructure>\n\
             \x20   <Output valueReference=\"1\" dependencies=\"1\"/>\n\
             \x20   <ContinuousStateDerivative valueReference=\"2\" dependencies=\"0 1\"/>\n\
             \x20   <InitialUnknown valueReference=\"1\"/>\n\
             \x20   <InitialUnknown valueReference=\"2\"/>\n\
             \x20 </ModelStructure>\n</fmiModelDescription>\n"
        );
        // Co-Simulation only: the derivative is an ordinary local.
        let cs = xml(None);
        assert!(!cs.contains("ContinuousStateDerivative") && !cs.contains("derivative="));
        assert!(
            !cs.contains("<ModelExchange")
                && !cs.contains(r#"<InitialUnknown valueReference="2"/>"#)
        );
    }

    #[test]
    fn every_capability_flag_is_explicit() {
        let x = xml(Some(&ME));
        let me = &x[x.find("<ModelExchange").unwrap()..x.find("<CoSimulation").unwrap()];
        let cs = &x[x.find("<CoSimulation").unwrap()..x.find("<UnitDefinitions").unwrap()];
        for flag in [
            r#"canGetAndSetFMUState="true""#,
            r#"canSerializeFMUState="true""#,
            r#"providesDirectionalDerivatives="true""#,
            r#"providesAdjointDerivatives="true""#,
        ] {
            assert!(me.contains(flag) && cs.contains(flag), "{flag}");
        }
        assert!(me.contains(r#"needsCompletedIntegratorStep="true""#));
        for flag in [
            r#"canHandleVariableCommunicationStepSize="true""#,
            r#"hasEventMode="false""#,
            r#"mightReturnEarlyFromDoStep="false""#,
            r#"providesIntermediateUpdate="false""#,
            r#"canReturnEarlyAfterIntermediateUpdate="false""#,
        ] {
            assert!(cs.contains(flag), "{flag}");
        }
    }

    #[test]
    fn one_type_per_unit_display_unit_and_nominal() {
        let mut t = table();
        if let Kind::Real { nominal, .. } = &mut t[1].kind {
            *nominal = 2e5;
        }
        let types = float64_types(&t);
        let names: Vec<&str> = types.iter().map(|t| t.name.as_str()).collect();
        // u and der(p) share Pa at 1e5; p has 2e5.
        assert_eq!(names, ["s", "Pa", "Pa_2"]);
        assert_eq!(types[2].key(), ("Pa", Some("kPa"), Some(2e5)));
        let x = description_xml(&info(), &t, &UNITS, None, &|_| None, "t").unwrap();
        assert!(x.contains(r#"<Float64 name="p" valueReference="1" description="a pressure" causality="output" variability="continuous" initial="calculated" declaredType="Pa_2""#), "{x}");
        assert!(x.contains(r#"<Float64 name="der(p)" valueReference="2" description="a pressure" causality="local" variability="continuous" initial="calculated" declaredType="Pa""#), "{x}");
    }

    #[test]
    fn what_fmi3_cannot_say_is_refused() {
        let none = |_: &Variable<()>| None;
        let me = ModelExchangeInfo {
            event_indicators: 1,
            ..ME
        };
        let e = description_xml(&info(), &table(), &UNITS, Some(&me), &none, "t").unwrap_err();
        assert!(e.contains("event indicators"), "{e}");
        let mut t = table();
        t[0].vr = FMI3_TIME_VALUE_REFERENCE;
        let e = description_xml(&info(), &t, &UNITS, None, &none, "t").unwrap_err();
        assert!(e.contains("time"), "{e}");
    }
}
