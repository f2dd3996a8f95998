//! Declared ranges are the truth: the plant initializes at every parameter's
//! minimum and maximum (the others at the baseline, the inputs at the FMU's start
//! values), and steps from there with finite outputs.

use wastegate_engine::model::START_INPUTS;
use wastegate_engine::plant::parameters::{REALS, SWITCHES};
use wastegate_engine::plant::{Parameters, Plant};

/// Initialize at `par`, take a 0.1 s step after a u_wg change; `Err` says why not.
fn works(par: &Parameters) -> Result<(), String> {
    par.validate()?;
    let mut plant = Plant::new(par.clone());
    plant
        .initialize_steady(&START_INPUTS)
        .map_err(|e| e.to_string())?;
    let mut u = START_INPUTS;
    u.u_wg = 60.0;
    plant.advance(&u, 0.1).map_err(|e| e.to_string())?;
    let o = plant.outputs(&u);
    if ![o.p_ac, o.x_wg, o.p_im, o.t_em, o.omega_tc, o.tq_e]
        .iter()
        .all(|v| v.is_finite())
    {
        return Err(format!("non-finite outputs {o:?}"));
    }
    Ok(())
}

#[test]
fn every_parameter_works_at_its_min_and_max() {
    let mut failures = Vec::new();
    for s in REALS {
        for v in [s.min, s.max] {
            let mut par = Parameters::default();
            (s.set)(&mut par, v);
            if let Err(e) = works(&par) {
                failures.push(format!("{} = {v}: {e}", s.key));
            }
        }
    }
    for s in SWITCHES {
        for v in [false, true] {
            let mut par = Parameters::default();
            (s.set)(&mut par, v);
            if let Err(e) = works(&par) {
                failures.push(format!("{} = {v}: {e}", s.key));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
