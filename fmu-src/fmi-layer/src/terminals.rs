//! `terminalsAndIcons/terminalsAndIcons.xml` (FMI 3.0): terminals, groups of variables
//! that a tool connects in one step.
//!
//! A terminal is declared once, in [`TERMINALS`], by its members' variable names; an
//! FMU carries every terminal whose members are all inputs or outputs of its table.
//! Two FMUs that carry the same terminal (one with a member as input, the other as
//! output) are wired by connecting the terminals: the members match by name
//! (`matchingRule="plug"`, the member name is the variable name).

use crate::variables::{esc, Causality, Variable};
use std::fmt::Write as _;

/// A terminal: its name, what it is, and its members' variable names (which are also
/// its member names).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Terminal {
    pub name: &'static str,
    pub description: &'static str,
    pub members: &'static [&'static str],
}

/// The boost-control loop between a plant and its controller: the wastegate duty
/// command (controller → plant), the boost pressure (plant → controller) and the
/// engine speed both use (set by whoever drives the operating point).
pub const BOOST_CONTROL: Terminal = Terminal {
    name: "boostControl",
    description: "Boost-control loop: wastegate duty u_wg (controller to engine), boost \
                  pressure p_ac (engine to controller), engine speed (an input of both)",
    members: &["u_wg", "p_ac", "speed"],
};

/// Every terminal an FMU of this project may carry.
pub const TERMINALS: [Terminal; 1] = [BOOST_CONTROL];

/// The terminals of [`TERMINALS`] whose members are all inputs or outputs of `vars`.
pub fn terminals_of<B>(vars: &[Variable<B>]) -> Vec<Terminal> {
    let is_port = |name: &str| {
        vars.iter()
            .any(|v| v.name == name && matches!(v.causality, Causality::Input | Causality::Output))
    };
    TERMINALS
        .iter()
        .filter(|t| t.members.iter().all(|m| is_port(m)))
        .copied()
        .collect()
}

/// The `terminalsAndIcons.xml` of an FMU whose table is `vars`, or `None` when no
/// terminal fits it.
pub fn terminals_and_icons_xml<B>(vars: &[Variable<B>]) -> Option<String> {
    let terminals = terminals_of(vars);
    if terminals.is_empty() {
        return None;
    }
    let mut x = String::new();
    let w = &mut x;
    let _ = writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(w, r#"<fmiTerminalsAndIcons fmiVersion="3.0">"#);
    let _ = writeln!(w, "  <Terminals>");
    for t in terminals {
        let _ = writeln!(
            w,
            r#"    <Terminal name="{}" matchingRule="plug" description="{}">"#,
            esc(t.name),
            esc(t.description)
        );
        for m in t.members {
            let _ = writeln!(
                w,
                r#"      <TerminalMemberVariable variableName="{0}" memberName="{0}" variableKind="signal"/>"#,
                esc(m)
            );
        }
        let _ = writeln!(w, "    </Terminal>");
    }
    let _ = writeln!(w, "  </Terminals>");
    let _ = writeln!(w, "</fmiTerminalsAndIcons>");
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn port(name: &'static str, causality: Causality) -> Variable<()> {
        let row = crate::RealRow::new(name, "Pa")
            .range(0.0, 1.0)
            .description("x");
        Variable::real(row, causality, None, ())
    }

    #[test]
    fn a_terminal_is_carried_only_with_all_its_members_as_ports() {
        use Causality::*;
        let engine = [
            port("u_wg", Input),
            port("speed", Input),
            port("p_ac", Output),
        ];
        let xml = terminals_and_icons_xml(&engine).unwrap();
        assert!(xml.contains(r#"<Terminal name="boostControl" matchingRule="plug""#));
        for m in BOOST_CONTROL.members {
            let member = format!(r#"variableName="{m}" memberName="{m}" variableKind="signal""#);
            assert!(xml.contains(&member), "{xml}");
        }
        // A member missing, or one that is a parameter: no terminal.
        assert!(terminals_and_icons_xml(&engine[..2]).is_none());
        let parameter = [
            port("u_wg", Input),
            port("speed", Parameter),
            port("p_ac", Output),
        ];
        assert!(terminals_of(&parameter).is_empty());
    }
}
