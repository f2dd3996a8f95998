//! The engine's part of the FMUstate: what it writes and how it checks what it
//! reads back.

use super::*;

impl WastegateEngine {
    /// Write everything that determines the model's future (the FMUstate payload).
    pub(super) fn save_state(&self, w: &mut Writer) {
        w.u64(fingerprint(&self.base));
        w.u64(self.overrides.len() as u64);
        for o in &self.overrides {
            match *o {
                Override::Real(i, v) => {
                    w.u8(0);
                    w.u64(i as u64);
                    w.f64(v);
                }
                Override::Switch(i, v) => {
                    w.u8(1);
                    w.u64(i as u64);
                    w.bool(v);
                }
            }
        }
        w.f64(self.tolerance);
        w.bool(self.experiment_tolerance.is_some());
        w.f64(self.experiment_tolerance.unwrap_or(0.0));
        w.bool(self.fixed_cost);
        w.f64(self.fixed_step);
        w.u32(self.evaluations.max(0) as u32);
        w.f64s(&[self.inputs.u_wg, self.inputs.throttle, self.inputs.speed]);
        w.bool(self.plant.is_some());
        if let Some(p) = &self.plant {
            w.f64s(p.state().as_slice());
            w.f64s(&p.warm_state().to_f64s());
            w.f64(p.time());
        }
        w.bool(self.envelope.speed);
        w.bool(self.envelope.p_im);
        w.bool(self.envelope.omega_tc);
        w.u32(self.outside);
    }

    /// Restore from [`WastegateEngine::save_state`]'s bytes. Everything is checked as
    /// `fmi2SetReal` and initialization would: each explicit
    /// parameter against its range, the resulting set ([`Parameters::validate`]),
    /// the tolerance and each input against its declared range, the plant state.
    pub(super) fn load_state(&mut self, r: &mut Reader) -> Result<(), ModelError> {
        let mut m = self.clone();
        if r.u64()? != fingerprint(&self.base) {
            return Err(ModelError::CorruptState(
                "FMUstate of an FMU with another parameter set (its resources differ)".into(),
            ));
        }
        let n = r.u64()?;
        if n > (REALS.len() + SWITCHES.len()) as u64 {
            return Err(ModelError::CorruptState(format!(
                "{n} explicit parameters: more than there are"
            )));
        }
        m.overrides.clear();
        for _ in 0..n {
            let kind = r.u8()?;
            let i = r.u64()? as usize;
            let o = match kind {
                0 if i < REALS.len() => {
                    let v = r.f64()?;
                    REALS[i].check(v).map_err(ModelError::CorruptState)?;
                    Override::Real(i, v)
                }
                1 if i < SWITCHES.len() => Override::Switch(i, r.bool()?),
                _ => {
                    return Err(ModelError::CorruptState(format!(
                        "invalid explicit parameter ({kind}, {i})"
                    )))
                }
            };
            m.set_override(o);
        }
        m.rebuild_params();
        m.params.validate().map_err(ModelError::CorruptState)?;
        m.tolerance = r.f64()?;
        let defined = r.bool()?;
        let experiment = r.f64()?;
        m.experiment_tolerance = defined.then_some(experiment);
        let legal = |t: f64| (TOLERANCE_RANGE.0..=TOLERANCE_RANGE.1).contains(&t);
        if !legal(m.tolerance) || (defined && !legal(experiment)) {
            return Err(ModelError::CorruptState(format!(
                "invalid tolerance {} / {experiment}",
                m.tolerance
            )));
        }
        m.fixed_cost = r.bool()?;
        m.fixed_step = r.f64()?;
        if !(FIXED_STEP_RANGE.0..=FIXED_STEP_RANGE.1).contains(&m.fixed_step) {
            return Err(ModelError::CorruptState(format!(
                "invalid fixed_step_size {}",
                m.fixed_step
            )));
        }
        m.evaluations = i32::try_from(r.u32()?)
            .map_err(|_| ModelError::CorruptState("invalid solver_evaluations".into()))?;
        let mut u = [0.0; 3];
        r.f64s_into(&mut u)?;
        for ((row, var), v) in INPUTS.iter().zip(u) {
            let RealRow {
                name,
                unit,
                min,
                max,
                ..
            } = *row;
            if !(min..=max).contains(&v) {
                return Err(ModelError::CorruptState(format!(
                    "input {name} = {v} {unit} outside [{min}, {max}]"
                )));
            }
            match var {
                InputVar::UWg => m.inputs.u_wg = v,
                InputVar::Throttle => m.inputs.throttle = v,
                InputVar::Speed => m.inputs.speed = v,
            }
        }
        m.plant = None;
        if r.bool()? {
            let mut x = [0.0; N_STATES];
            r.f64s_into(&mut x)?;
            let mut wv = vec![0.0; WarmState::<N_STATES>::LEN];
            r.f64s_into(&mut wv)?;
            // Validates: finite, h_next ≥ 0, flags 0/1, integer age within bounds.
            let warm = WarmState::<N_STATES>::from_f64s(&wv).map_err(ModelError::CorruptState)?;
            let t = r.f64()?;
            if !t.is_finite() {
                return Err(ModelError::CorruptState(format!("invalid time {t}")));
            }
            let mut plant = m.new_plant();
            plant
                .set_state(State::from_column_slice(&x))
                .map_err(|e| ModelError::CorruptState(e.to_string()))?;
            plant.set_warm_state(warm);
            plant.set_time(t);
            m.outputs = plant.outputs(&m.inputs);
            if let Some(name) = non_finite_output(&m.outputs) {
                return Err(ModelError::CorruptState(format!(
                    "the state gives a non-finite {name}"
                )));
            }
            m.plant = Some(plant);
        } else {
            m.outputs = Outputs::default();
        }
        m.envelope = Envelope {
            speed: r.bool()?,
            p_im: r.bool()?,
            omega_tc: r.bool()?,
        };
        m.outside = r.u32()?;
        // A saved state is one the plant accepted (> 0): no trial point below the floor.
        m.below_floor = None;
        *self = m;
        Ok(())
    }
}
