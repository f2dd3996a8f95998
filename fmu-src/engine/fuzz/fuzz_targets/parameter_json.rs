//! Parameter files. Mode byte 0: the rest is the file text. Mode 1: the rest is
//! patches (parameter index u8, value f64) applied to the baseline set. A set that
//! passes validation must give finite derivatives at the cold start state, and its
//! JSON must read back to the same set.
#![no_main]

use libfuzzer_sys::fuzz_target;
use wastegate_engine::plant::engine::cold_state;
use wastegate_engine::plant::parameters::REALS;
use wastegate_engine::plant::{derivatives, Inputs, Parameters};

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let par = if mode % 2 == 0 {
        let Ok(text) = std::str::from_utf8(rest) else {
            return;
        };
        match Parameters::from_json(text) {
            Ok(p) => p,
            Err(_) => return,
        }
    } else {
        let mut p = Parameters::default();
        for c in rest.chunks_exact(9) {
            let s = &REALS[usize::from(c[0]) % REALS.len()];
            let mut v = [0u8; 8];
            v.copy_from_slice(&c[1..]);
            (s.set)(&mut p, f64::from_le_bytes(v));
        }
        p
    };
    if par.validate().is_err() {
        return;
    }
    let text = serde_json::to_string(&par).expect("serializable");
    assert_eq!(Parameters::from_json(&text).as_ref(), Ok(&par));
    for (u_wg, throttle, speed) in [
        (0.0, 0.0, 500.0),
        (30.0, 100.0, 2500.0),
        (100.0, 100.0, 7000.0),
    ] {
        let u = Inputs {
            u_wg,
            throttle,
            speed,
        };
        let (f, _) = derivatives(&par, &u, &cold_state(&par, &u));
        assert!(f.iter().all(|v| v.is_finite()), "{par:?} {u:?}: {f:?}");
    }
});
