//! `documentation/index.html`: the model's own fragment ([`Model::documentation`])
//! and the variable table.

use crate::{Kind, Model, ModelInfo, Variable};
use std::fmt::Write as _;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The HTML page: the model's fragment, then every variable.
pub fn index_html<M: Model>(info: &ModelInfo, table: &[Variable<M::Binding>]) -> String {
    let mut rows = String::new();
    for v in table {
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
<h1>{name} — FMI 2.0 {interfaces} FMU</h1>
<p>{description}</p>
{model_doc}
<h2>Variables</h2>
<table><tr><th>vr</th><th>name</th><th>causality</th><th>type</th><th>unit</th><th>start</th><th>range</th><th>description</th></tr>
{rows}</table>
<p>Version {version}. License {license}.</p>
</body></html>
"#,
        name = esc(info.model_name),
        interfaces = if M::model_exchange().is_some() {
            "Co-Simulation and Model Exchange"
        } else {
            "Co-Simulation"
        },
        model_doc = M::documentation(),
        description = esc(info.description),
        version = info.version,
        license = info.license,
    )
}
