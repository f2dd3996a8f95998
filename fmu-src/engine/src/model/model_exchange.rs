//! Model Exchange: the engine's continuous states, their derivatives and nominals.

use super::*;

/// The fraction of its nominal below which a trial pressure or temperature is held.
pub const TRIAL_FLOOR: f64 = 1e-3;

impl ModelExchange for WastegateEngine {
    fn use_model_exchange(&mut self) {
        self.model_exchange = true;
    }

    fn set_time(&mut self, t: f64) {
        if let Some(p) = self.plant.as_mut() {
            p.set_time(t);
        }
    }

    fn continuous_states(&self, x: &mut [f64]) {
        match &self.plant {
            Some(p) => x.copy_from_slice(p.state().as_slice()),
            None => x.fill(f64::NAN),
        }
    }

    /// ω_tc is taken within [0, ω_max] (an integrator may step a little past the
    /// limit, where the acceleration is held at 0; Co-Simulation clamps it the same
    /// way after each step). A pressure or temperature below [`TRIAL_FLOOR`] of its
    /// nominal is taken at that floor: an integrator's trial point may overshoot
    /// (CVode's predictor during a throttle slam, T_ic −253 K), and the derivatives
    /// there, finite and pointing back, let its error control reject the step, where
    /// a refusal would end the run in importers that stop at any status but OK
    /// (fmusim). A completed integrator step below the floor is an error
    /// ([`ModelExchange::completed_integrator_step`]). Non-finite states are refused.
    fn set_continuous_states(&mut self, x: &[f64], _log: &mut dyn Log) -> Result<(), ModelError> {
        let Some(plant) = self.plant.as_mut() else {
            return Err(ModelError::NotInitialized);
        };
        let mut s = State::from_column_slice(x);
        let nominal = rhs::nominal();
        self.below_floor = None;
        for i in 0..OMEGA_TC {
            let floor = TRIAL_FLOOR * nominal[i];
            if s[i] < floor {
                self.below_floor.get_or_insert((i, s[i]));
                s[i] = floor;
            }
        }
        s[OMEGA_TC] = s[OMEGA_TC].clamp(0.0, plant.params().omega_max);
        plant.set_state(s)?;
        self.outputs = plant.outputs(&self.inputs);
        Ok(())
    }

    fn derivatives(&self, dx: &mut [f64]) {
        match &self.plant {
            Some(p) => {
                let d = rhs::derivatives(p.params(), &self.inputs, p.state()).0;
                dx.copy_from_slice(d.as_slice());
            }
            None => dx.fill(f64::NAN),
        }
    }

    /// Pressures 1e5 Pa, temperatures 300 K (intake) and 1000 K (exhaust), ω_tc
    /// 1e4 rad/s, the actuator lags 10 %: the solver's own scaling.
    fn nominals(&self, nominal: &mut [f64]) {
        nominal.copy_from_slice(rhs::nominal().as_slice());
    }

    /// The envelope and output-range notices of `do_step`, once per excursion; an
    /// accepted state with a pressure or temperature below the trial floor is an error.
    fn completed_integrator_step(&mut self, log: &mut dyn Log) -> Result<(), ModelError> {
        if let Some((i, v)) = self.below_floor {
            return Err(ModelError::Computation(format!(
                "the integrator accepted the state {} = {v}, not > 0 (a pressure or \
                 temperature): reduce its tolerance or step",
                STATE_NAMES[i]
            )));
        }
        if let Some(p) = &self.plant {
            let env = p.envelope(&self.inputs);
            self.report_envelope(env, log);
            self.report_outputs(log);
        }
        Ok(())
    }
}
