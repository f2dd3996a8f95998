//! `documentation/index.html`, generated from the model's variable table.

use std::fmt::Write as _;
use wastegate_engine::fmi2::{Kind, Model};

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The HTML page: what the model is, every variable, the envelope, the solver, usage.
pub fn index_html<M: Model>() -> String {
    let info = M::info();
    let mut rows = String::new();
    for v in &M::variables() {
        let (ty, unit, start, range) = match &v.kind {
            Kind::Real {
                start,
                unit,
                display_unit,
                min,
                max,
                ..
            } => (
                "Real",
                match display_unit {
                    Some(d) => format!("{unit} (display {d})"),
                    None => unit.to_string(),
                },
                start.map(|s| format!("{s}")).unwrap_or_default(),
                format!("[{min}, {max}]"),
            ),
            Kind::Integer { start, min, max } => (
                "Integer",
                String::new(),
                start.map(|s| s.to_string()).unwrap_or_default(),
                format!("[{min}, {max}]"),
            ),
            Kind::Boolean { start } => (
                "Boolean",
                String::new(),
                start.map(|s| s.to_string()).unwrap_or_default(),
                String::new(),
            ),
            Kind::String { start, allowed } => (
                "String",
                String::new(),
                start.unwrap_or_default().to_string(),
                allowed.join(", "),
            ),
        };
        let _ = writeln!(
            rows,
            "<tr><td><code>{}</code></td><td>{}</td><td>{:?}</td><td>{ty}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            v.vr,
            esc(v.name),
            v.causality,
            esc(&unit),
            esc(&start),
            esc(&range),
            esc(v.description)
        );
    }
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{name}</title>
<style>body{{font-family:sans-serif;max-width:70em;margin:auto}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 6px;font-size:90%}}</style></head>
<body>
<h1>{name} — FMI 2.0 Co-Simulation FMU</h1>
<p>{description}</p>
<h2>The model</h2>
<p>A pneumatic wastegate actuator with a pressure-blender solenoid, after Thomasson, Eriksson,
Leufvén and Andersson, <i>Wastegate actuator modeling and model-based boost pressure control</i>
(IFAC ECOSM 2009): actuator pressure p_wg (eq. 4), static position with k(N) and p0(N) (eq. 1),
small-opening correction (eqs. 2–3), position dynamics H(s) = (βTs + 1)/(Ts + 1)² (eq. 6);
inside the Linköping mean value engine model of a 2.0 L turbocharged SI engine with six adiabatic
control volumes (air filter, compressor outlet, intercooler, intake manifold, exhaust manifold,
exhaust system), compressor, intercooler, throttle, cylinders, torque, exhaust temperature,
turbine, wastegate flow and turbo shaft: 15 states. All variables are in SI units (pressures in
Pa); display units (kPa, rpm, °C) are declared for tools that show them.</p>
<h2>Valid envelope</h2>
<ul>
<li>Validated: engine speed 1500–6000 rpm, intake manifold pressure 25–200 kPa, turbo speed below
its maximum. Outside it the FMU still integrates, stays finite and logs one warning per excursion.</li>
<li>Inputs are clamped to their declared [min, max] with a warning (u_wg and throttle 0–100 %,
speed 500–7000 rpm); NaN or infinite inputs are refused with fmi2Error. Parameters outside their
range are refused with fmi2Error.</li>
<li>With the wastegate closed at low speed the model over-predicts boost and torque (no surge,
knock or torque limit).</li>
</ul>
<h2>Initialization and solver</h2>
<p>At fmi2ExitInitializationMode the FMU computes the steady state for its start inputs and
parameters, so a run that starts at u_wg = 30 % is at that operating point at t = 0. Inside each
fmi2DoStep a stiff, error-controlled integrator advances the plant with the inputs held over the
step; any communication step h &gt; 0 is accepted (variable steps too). The relative tolerance is
the parameter <code>tolerance</code> (fmi2SetupExperiment's tolerance overrides it).
FMUstates can be got, set and serialized; fmi2Reset returns to the start values exactly.</p>
<h2>Using it from fmpy</h2>
<pre>
from fmpy import simulate_fmu
import numpy as np
u = np.array([(0.0, 30.0, 100.0, 2500.0), (5.0, 44.0, 100.0, 2500.0)],
             dtype=[('time', float), ('u_wg', float), ('throttle', float), ('speed', float)])
res = simulate_fmu('{id}.fmu', stop_time=10.0, output_interval=0.01, input=u,
                   start_values={{'u_wg': 30.0}}, output=['p_ac', 'x_wg', 'p_wg'])
print(res['p_ac'][-1] / 1e3, 'kPa')
</pre>
<p>For a controller in the loop use <code>fmpy.fmi2.FMU2Slave</code>: set <code>u_wg</code>,
call <code>doStep</code>, read <code>p_ac</code>.</p>
<h2>Variables</h2>
<table><tr><th>vr</th><th>name</th><th>causality</th><th>type</th><th>unit</th><th>start</th><th>range</th><th>description</th></tr>
{rows}</table>
<p>Version {version}. License {license}.</p>
</body></html>
"#,
        name = esc(info.model_name),
        id = info.model_identifier,
        description = esc(info.description),
        version = info.version,
        license = info.license,
    )
}
