//! The parameter table of `docs/model.md` §6.2, generated from the declaration of every
//! parameter ([`REALS`], [`SWITCHES`] in `parameters.rs`) and the two shipped sets.
//!
//! The table sits in `docs/model.md` between [`BEGIN`] and [`END`];
//! `cargo run -p wastegate-engine --bin update-parameter-table` rewrites that region, and
//! the test `docs_parameter_table_is_current` fails while it is stale (as the checked-in
//! model descriptions are kept current with `build-fmu --update-model-description`).

use super::parameters::{ParamDoc, Parameters, REALS, SWITCHES};

/// The line that opens the generated region of docs/model.md.
pub const BEGIN: &str =
    "<!-- parameter table: generated from fmu-src/engine/src/plant/parameters.rs by \
`cargo run -p wastegate-engine --bin update-parameter-table`; do not edit by hand -->";
/// The line that closes it.
pub const END: &str = "<!-- end of the generated parameter table -->";
/// The command that rewrites the region (named in the staleness message).
pub const UPDATE_COMMAND: &str = "cargo run -p wastegate-engine --bin update-parameter-table";

/// A unit as the docs write it: `1` as `–`, `.` between factors as `·`, integer
/// exponents as superscripts (`m2` → `m²`, `1/kPa4` → `1/kPa⁴`).
pub fn display_unit(unit: &str) -> String {
    if unit == "1" {
        return "–".to_string();
    }
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let chars: Vec<char> = unit.chars().collect();
    let mut out = String::new();
    for (i, &c) in chars.iter().enumerate() {
        let prev = if i > 0 { chars[i - 1] } else { ' ' };
        let next = chars.get(i + 1).copied().unwrap_or(' ');
        // an exponent: a digit run right after a letter (not after `^`, not a decimal)
        let after_letter = {
            let mut j = i;
            while j > 0 && chars[j - 1].is_ascii_digit() {
                j -= 1;
            }
            j > 0 && chars[j - 1].is_ascii_alphabetic()
        };
        match c {
            '.' if !(prev.is_ascii_digit() && next.is_ascii_digit()) => out.push('·'),
            d if d.is_ascii_digit() && after_letter => {
                out.push(SUP[d.to_digit(10).unwrap_or(0) as usize])
            }
            _ => out.push(c),
        }
    }
    out
}

/// A number as the table writes it, with a typographic minus: plain from 0.01 up to
/// 10⁶ (and integers up to 10⁷), else in exponent form (`1.8e-3`, `4.4e7`).
pub fn display_number(v: f64) -> String {
    let a = v.abs();
    let plain = v == 0.0 || (0.01..1e6).contains(&a) || (a < 1e7 && v.fract() == 0.0);
    let text = if plain {
        v.to_string()
    } else {
        format!("{v:e}")
    };
    text.replace('-', "−")
}

/// A value cell: bold where the source opens with a bold tag other than the paper's
/// `[S]` (a value this model chose, discussed in §6.3).
fn value_cell(text: String, doc: &ParamDoc) -> String {
    if doc.source.starts_with("**") && !doc.source.starts_with("**[S]") {
        format!("**{text}**")
    } else {
        text
    }
}

/// The generated region: a short legend and one table per section, in declaration order.
pub fn markdown() -> String {
    let (base, big) = (Parameters::default(), Parameters::big_turbo());
    let mut sections: Vec<&str> = Vec::new();
    for s in REALS
        .iter()
        .map(|s| s.doc.section)
        .chain(SWITCHES.iter().map(|s| s.doc.section))
    {
        if !sections.contains(&s) {
            sections.push(s);
        }
    }
    let mut out = format!(
        "{BEGIN}\n\nKey = JSON key and `Parameters` field; FMI = the FMI parameter name where one \
         exists. Range = the allowed [min, max] (`Parameters::validate`). big_turbo is blank \
         where it equals the baseline; a bold value is this model's own choice (§6.3).\n"
    );
    for section in sections {
        out.push_str(&format!(
            "\n**{section}**\n\n| key | FMI | symbol, meaning | unit | range | baseline | big_turbo | source |\n\
             |---|---|---|---|---|---|---|---|\n"
        ));
        for s in REALS.iter().filter(|s| s.doc.section == section) {
            let (b, t) = ((s.get)(&base), (s.get)(&big));
            let fmi = s.fmi.map(|f| format!("`{}`", f.name)).unwrap_or_default();
            let big_cell = if t == b {
                String::new()
            } else {
                display_number(t)
            };
            out.push_str(&format!(
                "| `{}` | {fmi} | {} | {} | [{}, {}] | {} | {big_cell} | {} |\n",
                s.key,
                s.doc.meaning,
                display_unit(s.unit),
                display_number(s.min),
                display_number(s.max),
                value_cell(display_number(b), &s.doc),
                s.doc.source
            ));
        }
        for s in SWITCHES.iter().filter(|s| s.doc.section == section) {
            let (b, t) = ((s.get)(&base), (s.get)(&big));
            let big_cell = if t == b { String::new() } else { t.to_string() };
            out.push_str(&format!(
                "| `{}` | `{}` | {} | Boolean | true, false | {} | {big_cell} | {} |\n",
                s.key,
                s.fmi_name,
                s.doc.meaning,
                value_cell(b.to_string(), &s.doc),
                s.doc.source
            ));
        }
    }
    out.push('\n');
    out.push_str(END);
    out.replace("|  |", "| |").replace("|  |", "| |")
}

/// `text` (docs/model.md) with its generated region replaced by [`markdown`]; an error
/// if the markers are missing or out of order.
pub fn updated(text: &str) -> Result<String, String> {
    let begin = text
        .find(BEGIN)
        .ok_or_else(|| format!("the opening marker is missing: {BEGIN}"))?;
    let end = text[begin..]
        .find(END)
        .map(|i| begin + i + END.len())
        .ok_or_else(|| format!("the closing marker is missing after the opening one: {END}"))?;
    Ok(format!("{}{}{}", &text[..begin], markdown(), &text[end..]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn docs_parameter_table_is_current() {
        let docs = include_str!("../../../../docs/model.md");
        assert!(
            updated(docs).as_deref() == Ok(docs),
            "the parameter table of docs/model.md is stale: run `{UPDATE_COMMAND}`"
        );
    }

    #[test]
    fn units_are_written_as_in_the_docs() {
        assert_eq!(display_unit("1"), "–");
        assert_eq!(display_unit("m3"), "m³");
        assert_eq!(display_unit("J/(kg.K)"), "J/(kg·K)");
        assert_eq!(display_unit("1/kPa4"), "1/kPa⁴");
        assert_eq!(display_unit("kg.K^0.5/(s.kPa)"), "kg·K^0.5/(s·kPa)");
        assert_eq!(display_unit("bar/(m/s)^1.8"), "bar/(m/s)^1.8");
        assert_eq!(display_number(-8.5), "−8.5");
        assert_eq!(display_number(3.5e-4), "3.5e−4");
        assert_eq!(display_number(0.0018), "1.8e−3");
        assert_eq!(display_number(4.4e7), "4.4e7");
        assert_eq!(display_number(101300.0), "101300");
        assert_eq!(display_number(0.0394), "0.0394");
    }

    #[test]
    fn every_parameter_has_one_row_with_its_values() {
        let table = markdown();
        for s in REALS {
            let rows: Vec<&str> = table
                .lines()
                .filter(|l| l.starts_with(&format!("| `{}` |", s.key)))
                .collect();
            assert_eq!(rows.len(), 1, "{}", s.key);
            let b = display_number((s.get)(&Parameters::default()));
            assert!(rows[0].contains(&format!("| {b} |")) || rows[0].contains(&format!("**{b}**")));
            assert!(
                !s.doc.meaning.is_empty() && !s.doc.source.is_empty(),
                "{}",
                s.key
            );
            assert!(
                !s.doc.meaning.contains('|') && !s.doc.source.contains('|'),
                "{}",
                s.key
            );
        }
        for s in SWITCHES {
            assert_eq!(
                table.matches(&format!("| `{}` |", s.key)).count(),
                1,
                "{}",
                s.key
            );
        }
        // big_turbo's three changes (§6.1) and nothing else
        let big: Vec<&str> = table
            .lines()
            .filter(|l| {
                l.starts_with("| `") && l.split('|').nth(7).is_some_and(|c| !c.trim().is_empty())
            })
            .collect();
        assert_eq!(big.len(), 3, "{big:?}");
    }

    #[test]
    fn missing_markers_are_named() {
        assert!(updated("no table").unwrap_err().contains("opening marker"));
        assert!(updated(&format!("{BEGIN}\n"))
            .unwrap_err()
            .contains("closing marker"));
        let t = format!("before\n{BEGIN}\nstale row\n{END}\nafter\n");
        let u = updated(&t).unwrap();
        assert!(u.starts_with("before\n") && u.ends_with("\nafter\n") && !u.contains("stale row"));
        assert_eq!(updated(&u).unwrap(), u);
    }
}
