//! What each output and state derivative depends on directly (FMI `<Outputs>`,
//! `<Derivatives>` / `ModelStructure` dependencies).

use super::*;

/// The inputs each state derivative depends on directly (by state index), beyond
/// the states of the solver's sparsity pattern. Conservative for both settings of
/// `position_dynamics` (off: x_wg = x_s follows u_wg and the speed at once).
pub(super) fn derivative_inputs(i: usize) -> &'static [InputVar] {
    use InputVar::{Speed, Throttle, UWg};
    match i {
        P_IC | T_IC => &[Throttle],
        P_IM | T_IM => &[Throttle, Speed],
        P_EM | T_EM | P_ES | T_ES | Z1 => &[UWg, Speed],
        _ => &[],
    }
}

/// The table name of input `v`.
pub(super) fn input_name(v: &InputVar) -> &'static str {
    INPUTS
        .iter()
        .find(|(_, var)| var == v)
        .map_or("?", |(row, _)| row.name)
}

/// The knowns output or state derivative `b` depends on directly, by name
/// ([`Model::dependencies`]); `None` for the other variables.
pub(super) fn of(b: Binding) -> Option<Vec<&'static str>> {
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
