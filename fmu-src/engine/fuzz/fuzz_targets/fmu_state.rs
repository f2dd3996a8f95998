//! fmi2DeSerializeFMUstate with hostile bytes. Mode byte 0: the rest is the whole
//! serialized state. Mode 1: the rest is a model payload, framed with the right GUID
//! and checksum (reaches the model's checks). Mode 2: patches (offset u16, byte)
//! applied to a real serialized state, checksum fixed (reaches states that are
//! almost valid). Whatever loads must then step within its budget and give finite
//! values or a status, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;
use fmi_layer::instance::{Instance, Logger, Sink};
use fmi_layer::snapshot::{fnv1a64, frame};
use fmi_layer::{Model, Status};
use wastegate_engine::model::WastegateEngine;

type M = WastegateEngine;

fn instance() -> Instance<M> {
    let logger = Logger::new(Sink::Capture(Vec::new()), "fuzz", false);
    Instance::<M>::new(logger, None, None, None).unwrap_or_else(|_| panic!("instantiate"))
}

/// A real serialized state after initialization and one step.
fn real_state() -> &'static [u8] {
    static STATE: OnceLock<Vec<u8>> = OnceLock::new();
    STATE.get_or_init(|| {
        let mut i = instance();
        i.setup_experiment(None, 0.0, None);
        i.enter_initialization_mode();
        i.exit_initialization_mode();
        i.do_step(0.0, 0.01);
        let s = i.snapshot().unwrap_or_else(|_| panic!("snapshot"));
        i.serialize(&s)
    })
}

/// The value references of every Real variable.
fn real_refs() -> &'static [u32] {
    static REFS: OnceLock<Vec<u32>> = OnceLock::new();
    REFS.get_or_init(|| {
        M::variables()
            .iter()
            .filter(|v| matches!(v.kind, fmi_layer::Kind::Real { .. }))
            .map(|v| v.vr)
            .collect()
    })
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let mut i = instance();
    let bytes = match mode % 3 {
        0 => rest.to_vec(),
        1 => frame(i.guid(), M::STATE_VERSION, rest),
        _ => {
            let mut b = real_state().to_vec();
            let body = b.len() - 8;
            for p in rest.chunks_exact(3) {
                let at = usize::from(u16::from_le_bytes([p[0], p[1]])) % body;
                b[at] ^= p[2];
            }
            let sum = fnv1a64(&b[..body]);
            b[body..].copy_from_slice(&sum.to_le_bytes());
            b
        }
    };
    let Ok(snap) = i.deserialize(&bytes) else {
        return;
    };
    if i.restore(&snap) > Status::Warning {
        return;
    }
    let reals = real_refs();
    let mut out = vec![0.0; reals.len()];
    if i.get(reals, &mut out) <= Status::Warning {
        assert!(out.iter().all(|v| v.is_finite()), "{out:?}");
    }
    let t = i.time();
    if i.do_step(t, 0.01) <= Status::Warning && i.get(reals, &mut out) <= Status::Warning {
        assert!(out.iter().all(|v| v.is_finite()), "{out:?}");
    }
});
