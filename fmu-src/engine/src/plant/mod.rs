//! The plant: Thomasson et al. (IFAC 2009) wastegate actuator inside the LiU mean
//! value engine model (MVEM) of a 2.0 L turbocharged SI engine. Pure Rust, SI units.
//! Equations and tags refer to `docs/model.md` (E1–E29, P1–P6).
//!
//! Components, one file each: [`restriction`] (E1–E3), [`control_volume`] (E4),
//! [`air_filter`] (E5), [`compressor`] (E6–E10), [`intercooler`] (E11–E12),
//! [`throttle`] (E13), [`cylinder`] (E14–E16), [`torque`] (E17–E19),
//! [`exhaust_temperature`] (E20–E21), [`turbine`] (E22–E25), [`wastegate`]
//! (E26–E27), [`exhaust_system`] (E28), [`turbo_shaft`] (E29), [`actuator`]
//! (P1–P6); [`engine`] assembles the 15-state RHS, [`steady`] finds steady states.
//!
//! The modules import one way, in the layers numbered at their `mod` declarations
//! below, lowest first: numbers and [`signals`] (the inputs, outputs and state vector),
//! [`parameters`], the shared helpers, the components that read only parameters and
//! inputs, [`derived`] (constants per parameter set and per step, some from those
//! components), the components that read them, [`engine`], and on top [`steady`] and
//! [`parameter_table`]; this file's [`Plant`] integrates them all. A module names only
//! modules of lower layers (the workspace's `tests/tests/module_layers.rs` fails
//! otherwise).

//!
//! Readings and deviations (each also documented at its place; all in docs/model.md §9):
//! - Compressor and turbine constants are named `k1_c`, `k2_c` (K1, K2 of E7) and
//!   `k1_t`, `k2_t` (k1, k2 of E22); `k1_t` keeps its kPa-based unit and the C_ηvol
//!   coefficients `c0`..`c4` take p̃ in kPa, as fitted.
//! - η_c is clamped to [η_c,min, η_c,max] instead of [η_c,min, 1): identical for a
//!   positive semi-definite Q (the baseline).
//! - η_vol is limited to ≥ 0 (no reverse flow through the cylinders; only matters
//!   for p_em/p_im > 22).
//! - T_cool = T_amb + `dt_cool` (the sources: T_cool = T_amb, so `dt_cool` = 0; docs/model.md §9 D14), so that
//!   changing T_amb moves the coolant with it.
//! - Small-opening correction off: x_s = max(0, x̄) (the A = 0 case). Position
//!   dynamics off: x_wg = clamp(x_s, 0, 100) (H = 1); the lags still run.
//! - Numerical guards (named consts): ω̂ = max(ω, 1 rad/s), ε_t = 1e-6,
//!   Δh_is ≥ 1e-3 J/kg, W_e ≥ 1e-6 kg/s in (E21), and the RHS reads pressures as
//!   ≥ 100 Pa and temperatures as ≥ 10 K so that integrator trial states never give
//!   NaN. The throttle input is limited to [0, 100] %, the speed to ≥ 0, and the
//!   torque divides by max(ω_e, 1 rad/s).

// Units are written in brackets ([Pa], [s]) throughout; they are not doc links.
#![allow(rustdoc::broken_intra_doc_links)]

// The layers, lowest first (see the module documentation).
// 1. Numbers and signals:
pub mod scalar;
pub mod signals;
// 2. The parameter set (with the throttle's area map, which its check needs):
pub mod parameters;
// 3. Shared helpers: the volumes, flow through restrictions, the turbo shaft (E29):
pub mod control_volume;
pub mod restriction;
pub mod turbo_shaft;
// 4. The components that read parameters and inputs only:
pub mod actuator;
pub mod air_filter;
pub mod exhaust_system;
pub mod intercooler;
pub mod throttle;
pub mod torque;
pub mod wastegate;
// 5. The per-parameter-set and per-step constants, some from the components above:
pub mod derived;
// 6. The components that read them:
pub mod compressor;
pub mod cylinder;
pub mod exhaust_temperature;
pub mod turbine;
// 7. The 15-state right-hand side:
pub mod engine;
// 8. Steady states of it, and the parameter table of docs/model.md:
pub mod parameter_table;
pub mod steady;

pub use derived::{Derived, InputTerms};
pub use engine::{derivatives, nominal, Dynamics};
pub use parameters::Parameters;
pub use signals::{Inputs, Outputs, State, N_STATES};

use crate::solver::{Integrator, SolverError, SolverStats, WarmState, WorkAllowance};

/// The integrator used by [`Plant::advance`] (the crate's stiff default).
type PlantIntegrator = crate::solver::DefaultIntegrator<N_STATES>;
/// The integrator of the fixed-cost mode ([`Plant::set_fixed_cost`]): ROS2 steps.
type FixedIntegrator = crate::solver::FixedStep<N_STATES, crate::solver::Ros2Method>;

/// Fixed-cost mode: RHS evaluations per internal step (see [`Plant::set_fixed_cost`]).
pub const FIXED_COST_RHS_PER_STEP: u64 = 5;

/// Fixed-cost mode: the columns of ∂f/∂x whose column groups are re-evaluated at every
/// internal step (besides one group in turn): p_ic and p_im, the pressures across the
/// throttle, whose entries change most with an input (the throttle flow). Chosen by the
/// throttle slam at 7000 rpm (throttle 100 → 0 % with the wastegate open, 1 ms
/// steps): one group per step in turn leaves p_ac up to 5.8 kPa off the adaptive
/// solver right after the slam (the stale matrix still couples p_ic and p_im as at
/// WOT); these two groups every step bring it to 0.06 kPa, the whole matrix every step
/// (9 more evaluations) to 0.006 kPa.
pub const FIXED_COST_EVERY_STEP_COLUMNS: [usize; 2] = [engine::P_IC, engine::P_IM];

/// Inputs at which [`Plant::new`] evaluates x_s for the cold state (WG duty 0 %,
/// WOT, 2500 rpm; only z1 = z2 = x_s depend on them).
const COLD_INPUTS: Inputs = Inputs {
    u_wg: 0.0,
    throttle: 100.0,
    speed: 2500.0,
};

/// Default relative tolerance of the plant's integrator: the solver's default, chosen
/// by the benchmark (`fmu-src/engine/benches/transient.rs`).
pub const DEFAULT_RTOL: f64 = crate::solver::DEFAULT_RTOL;
/// Longest pre-simulation of the fallback in [`Plant::initialize_steady`] [s].
const PRESIM_TIME: f64 = 600.0;
/// Pre-simulation chunk between steady-state checks [s].
const PRESIM_CHUNK: f64 = 10.0;
/// PTC iterations tried after each pre-simulation chunk.
const PRESIM_PTC_ITER: usize = 10;
/// Work budget of [`Plant::initialize_steady`] in RHS evaluations (PTC and
/// pre-simulation together, Jacobian columns included). A count, not a clock, so the
/// outcome does not depend on the machine or its load: one evaluation takes about
/// 0.7 µs in a release build on the reference machine (2 shared cores), the whole
/// initialization that spends this budget about 0.4 s including LU factorizations.
/// A converging PTC needs 150–1600 evaluations (0.2–3 ms), so the budget only ends
/// searches that would not finish.
pub const INIT_RHS_BUDGET: u64 = 300_000;
/// Work allowance of one [`Plant::advance`] in RHS evaluations (Jacobians
/// included), by progress ([`WorkAllowance`]): having integrated τ of the step's h
/// seconds, it may have spent `STEP_BUDGET_BASE + STEP_BUDGET_PER_SECOND · τ`, both
/// multiplied by (1e-5/rtol)^(1/3) for tolerances tighter than the default (the
/// step count of a third-order method grows like rtol^(-1/3)). A step that falls
/// behind is discarded; the integrator reduces its internal step as the error
/// control asks until then. So a step that crawls (internal steps far below the
/// model's time scales: a negative throttle area, forced extremes) ends after
/// about 500 evaluations whatever h, and a long step that makes progress may spend
/// in proportion to h: at the default tolerance 700 for 10 ms (the standard
/// transient with throttle steps spends 5.3 on average and at most 210; release
/// build: 7 µs on average, about 0.7 ms at the allowance), 20 500 for 1 s. The rate
/// is 2.4 times the worst found: the throttle slam at 7000 rpm (wastegate open,
/// throttle 100 → 0 %) needs about 8 400 evaluations per second in one long step.
pub const STEP_BUDGET_BASE: f64 = 500.0;
/// See [`STEP_BUDGET_BASE`] [1/s].
pub const STEP_BUDGET_PER_SECOND: f64 = 20_000.0;

/// The work allowance of one [`Plant::advance`] at relative tolerance `rtol` (see
/// [`STEP_BUDGET_BASE`]).
pub fn step_allowance(rtol: f64) -> WorkAllowance {
    let tighter = (DEFAULT_RTOL / rtol).max(1.0).cbrt().min(1e6);
    WorkAllowance {
        base: STEP_BUDGET_BASE * tighter,
        per_second: STEP_BUDGET_PER_SECOND * tighter,
    }
}

/// The most RHS evaluations one [`Plant::advance`] over `h` [s] at relative
/// tolerance `rtol` may spend: its allowance at full progress.
pub fn step_budget(h: f64, rtol: f64) -> u64 {
    step_allowance(rtol).at(h).min(1e15) as u64
}

/// Where the current operating point lies outside the validated envelope
/// (each flag true = outside).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Envelope {
    /// Engine speed outside 1500–6000 rpm.
    pub speed: bool,
    /// Intake manifold pressure outside [p_im_env_min, p_im_env_max] (25–230 kPa).
    pub p_im: bool,
    /// Turbo speed at ω_max.
    pub omega_tc: bool,
}

/// Why the plant could not do what was asked.
#[derive(Clone, Debug, PartialEq)]
pub enum PlantError {
    /// Neither the steady-state solve nor the pre-simulation found a steady state
    /// (the message has the inputs, the work spent and a diagnosis).
    NoSteadyState(String),
    /// A step size that is negative or not finite.
    InvalidStepSize(f64),
    /// The integrator failed or fell behind its work allowance during a step (the
    /// state is at the last accepted point).
    Integration(String),
    /// An imposed state that is not finite or not physical.
    InvalidState(String),
}

impl std::fmt::Display for PlantError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlantError::InvalidStepSize(h) => write!(f, "invalid step size h = {h}"),
            PlantError::NoSteadyState(m)
            | PlantError::Integration(m)
            | PlantError::InvalidState(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for PlantError {}

/// The plant: parameters, state, time and the integrator.
#[derive(Clone, Debug)]
pub struct Plant {
    params: Parameters,
    /// Constants derived from `params`.
    derived: Derived,
    x: State,
    t: f64,
    integrator: PlantIntegrator,
    /// The fixed-cost mode's integrator, when it is on ([`Plant::set_fixed_cost`]):
    /// [`Plant::advance`] then uses it instead of `integrator`.
    fixed: Option<FixedIntegrator>,
    /// The RHS at the current state for the inputs of the last [`Plant::advance`]
    /// (evaluated at its end for the outputs): the next `advance` with the same inputs
    /// starts from it instead of evaluating f(x) again.
    at_x: Option<Evaluation>,
}

/// dx/dt and the outputs at the plant's current state for inputs `u`.
#[derive(Clone, Copy, Debug)]
struct Evaluation {
    u: Inputs,
    f: State,
    out: Outputs,
}

/// What [`Plant::restore`] needs to undo an [`Plant::advance`]: the state, the clock
/// and the integrator's warm state (not the parameters, which do not change).
#[derive(Clone, Copy, Debug)]
pub struct Checkpoint {
    x: State,
    t: f64,
    warm: WarmState<N_STATES>,
    at_x: Option<Evaluation>,
}

impl Plant {
    /// A plant at the cold initial state of docs/model.md §8.1 (actuator lags at x_s for u_wg = 0,
    /// throttle 100 %, 2500 rpm; call [`Plant::initialize_steady`] for a real start).
    pub fn new(params: Parameters) -> Plant {
        let x = engine::cold_state(&params, &COLD_INPUTS);
        let mut integrator = PlantIntegrator::default();
        integrator.set_rtol(DEFAULT_RTOL);
        Plant {
            derived: Derived::new(&params),
            params,
            x,
            t: 0.0,
            integrator,
            fixed: None,
            at_x: None,
        }
    }
    /// Fixed-cost mode with internal steps of at most `h_max` [s] (`Some`), or the
    /// default error-controlled integrator (`None`). In fixed-cost mode an
    /// [`Plant::advance`] over h runs [`crate::solver::fixed::internal_steps`](h, h_max)
    /// ROS2 steps ([`crate::solver::fixed`]), each with [`FIXED_COST_RHS_PER_STEP`] RHS
    /// evaluations (f(x), the Jacobian's column groups of
    /// [`FIXED_COST_EVERY_STEP_COLUMNS`] and one more in turn, the second stage), one
    /// LU and two linear solves, plus one evaluation for the outputs: no error
    /// control, no work allowance, no retries; a non-finite state is an error. Drops
    /// the warm state.
    pub fn set_fixed_cost(&mut self, h_max: Option<f64>) {
        self.fixed = h_max.map(|h| {
            let mut f = FixedIntegrator::new(h, *engine::column_groups());
            f.set_every_step_columns(&FIXED_COST_EVERY_STEP_COLUMNS);
            f
        });
        self.at_x = None;
    }
    /// Whether [`Plant::advance`] runs the fixed-cost mode.
    pub fn is_fixed_cost(&self) -> bool {
        self.fixed.is_some()
    }
    /// Fixed-cost mode: evaluate the whole Jacobian at the current state for inputs
    /// `u`, so that the first step costs what every other does (nothing otherwise).
    fn prime_fixed(&mut self, u: &Inputs) {
        if let Some(f) = &mut self.fixed {
            f.prime(
                &Dynamics::new(&self.params, &self.derived, *u),
                0.0,
                &self.x,
            );
        }
    }
    /// Save what an [`Plant::advance`] changes (for [`Plant::restore`]).
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            x: self.x,
            t: self.t,
            warm: self.integrator.warm_state(),
            at_x: self.at_x,
        }
    }
    /// Return to a [`Plant::checkpoint`] of this plant: the continuation is the one
    /// the checkpointed plant would have had (the cached LU factors, a pure function
    /// of the warm state, are recomputed).
    pub fn restore(&mut self, c: &Checkpoint) {
        self.x = c.x;
        self.t = c.t;
        self.integrator.set_warm_state(c.warm);
        self.at_x = c.at_x;
    }
    /// The parameters in use.
    pub fn params(&self) -> &Parameters {
        &self.params
    }
    /// The constants derived from [`Plant::params`].
    pub fn derived(&self) -> &Derived {
        &self.derived
    }
    /// Simulated time since construction [s] (advanced by [`Plant::advance`]).
    pub fn time(&self) -> f64 {
        self.t
    }
    /// Set the plant clock [s] (e.g. when restoring a saved state). Only
    /// [`Plant::time`] reads it: [`Plant::advance`] integrates over [0, h], so the
    /// trajectory does not depend on the clock.
    pub fn set_time(&mut self, t: f64) {
        self.t = t;
    }
    /// Solver relative tolerance.
    pub fn set_rtol(&mut self, rtol: f64) {
        self.integrator.set_rtol(rtol);
    }
    /// Put the plant at the steady state for inputs `u`, within [`INIT_RHS_BUDGET`]
    /// RHS evaluations.
    ///
    /// Method ([`steady`]): pseudo-transient continuation (damped, scaled Newton with
    /// a growing pseudo time step, steps that double the residual rejected) from the
    /// cold state, then from a low-turbo-speed guess, with z1 = z2 = x_s explicit.
    /// Over the grid 800–6500 rpm × throttle 0–100 % × u_wg 0–100 % it takes 11–112
    /// iterations of at most 14 RHS evaluations (most at closed throttle, where the
    /// steady state lies within a few Pa of the Π_c = 1 kink of (E8)–(E10)). Fallback if PTC fails: pre-simulation with the
    /// integrator from the best PTC iterate in 10 s chunks, each followed by a short
    /// PTC, up to 600 s or until the budget is spent; then the error (naming the
    /// inputs, the state that is furthest from steady and the parameters to check) is
    /// returned and the state is left at the end of the pre-simulation.
    ///
    /// Leaves the integrator's warm state cold (no step proposal, no Jacobian).
    ///
    /// In fixed-cost mode it then evaluates the Jacobian at the steady state.
    pub fn initialize_steady(&mut self, u: &Inputs) -> Result<(), PlantError> {
        self.initialize_steady_within(u, INIT_RHS_BUDGET)?;
        self.prime_fixed(u);
        Ok(())
    }
    /// [`Plant::initialize_steady`] with a budget of `budget` RHS evaluations.
    pub fn initialize_steady_within(&mut self, u: &Inputs, budget: u64) -> Result<(), PlantError> {
        self.integrator.set_warm_state(WarmState::default());
        if let Some(f) = &mut self.fixed {
            f.set_warm_state(WarmState::default());
        }
        self.at_x = None;
        let (start, spent) = match steady::solve_multi(&self.params, u) {
            steady::Ptc::Converged(r) => {
                self.x = r.x;
                return Ok(());
            }
            steady::Ptc::Failed { best, rhs_evals } => (best, rhs_evals),
        };
        self.presimulate(u, start, budget, spent as u64)
    }
    /// The fallback of [`Plant::initialize_steady`]: simulate from `start` with `u`
    /// held in 10 s chunks, each followed by a short PTC, until steady (at most
    /// 600 s and `budget` RHS evaluations). On failure the state is left at the last
    /// point of the pre-simulation.
    pub fn settle_by_simulation(
        &mut self,
        u: &Inputs,
        start: State,
        budget: u64,
    ) -> Result<(), PlantError> {
        self.presimulate(u, start, budget, 0)
    }
    /// [`Plant::settle_by_simulation`] with `spent` of the `budget` already used.
    fn presimulate(
        &mut self,
        u: &Inputs,
        start: State,
        budget: u64,
        mut spent: u64,
    ) -> Result<(), PlantError> {
        self.at_x = None;
        let mut x = start;
        let mut integ = PlantIntegrator::default();
        integ.set_rtol(DEFAULT_RTOL);
        let sys = Dynamics::new(&self.params, &self.derived, *u);
        let mut t = 0.0;
        let fail = |x: &State, t: f64, spent: u64, why: &str| {
            PlantError::NoSteadyState(format!(
                "no steady state found for u_wg = {} %, throttle = {} %, speed = {} rpm: \
                 {why} after {t} s of pre-simulation ({spent} of {budget} RHS evaluations); \
                 {}",
                u.u_wg,
                u.throttle,
                u.speed,
                steady::diagnose(&self.params, u, x)
            ))
        };
        while t < PRESIM_TIME {
            let left = budget.saturating_sub(spent);
            if left == 0 {
                self.x = x;
                return Err(fail(&x, t, spent, "the work budget is spent"));
            }
            integ.reset_stats();
            integ.set_max_rhs_evals(left);
            let r = integ.integrate(&sys, t, t + PRESIM_CHUNK, &mut x);
            spent += integ.stats().rhs_evals;
            if let Err(e) = r {
                self.x = x; // the last accepted point
                let why = match e {
                    SolverError::TooManySteps { t: reached } => {
                        t = reached;
                        "the work budget is spent".to_string()
                    }
                    e => format!("the pre-simulation failed ({e})"),
                };
                return Err(fail(&x, t, spent, &why));
            }
            t += PRESIM_CHUNK;
            x[engine::OMEGA_TC] = x[engine::OMEGA_TC].clamp(0.0, self.params.omega_max);
            let ptc = steady::ptc(&self.params, u, &x, PRESIM_PTC_ITER);
            match ptc {
                steady::Ptc::Converged(r) => {
                    self.x = r.x;
                    return Ok(());
                }
                steady::Ptc::Failed { rhs_evals, .. } => spent += rhs_evals as u64,
            }
        }
        self.x = x;
        Err(fail(&x, t, spent, "still not steady"))
    }
    /// Integrate over `h` [s] with `u` held. On failure the state (and [`Plant::time`])
    /// is left at the last accepted point and the error carries the solver's message.
    /// After each call ω_tc is clamped to [0, ω_max] (E29).
    pub fn advance(&mut self, u: &Inputs, h: f64) -> Result<(), PlantError> {
        if !(h.is_finite() && h >= 0.0) {
            return Err(PlantError::InvalidStepSize(h));
        }
        if h == 0.0 {
            return Ok(());
        }
        if self.fixed.is_some() {
            return self.advance_fixed_cost(u, h);
        }
        let sys = Dynamics::new(&self.params, &self.derived, *u);
        let allowance = step_allowance(self.integrator.rtol());
        self.integrator.set_work_allowance(allowance);
        let before = self.integrator.stats().rhs_evals;
        let mut x = self.x;
        // The system is autonomous: integrate over [0, h] so that the trajectory depends
        // only on (x, warm state, rtol, h), not on the plant clock (which an FMUstate
        // restore does not carry). f(x) is known if the inputs are those of the last
        // call (bit-identical to evaluating it again).
        let r = match self.at_x.take() {
            Some(e) if e.u == *u => self.integrator.integrate_from(&sys, 0.0, h, &mut x, &e.f),
            _ => self.integrator.integrate(&sys, 0.0, h, &mut x),
        };
        Self::land(
            &sys,
            h,
            x,
            r.is_ok(),
            &mut self.x,
            &mut self.t,
            &mut self.at_x,
        );
        match r {
            Ok(()) => Ok(()),
            Err(e) => {
                // the state is at the last accepted point: move the clock there
                let (SolverError::StepTooSmall { t }
                | SolverError::TooManySteps { t }
                | SolverError::NonFinite { t }
                | SolverError::Singular { t }) = e;
                self.t += t;
                let what = match e {
                    SolverError::TooManySteps { t } => format!(
                        "the step fell behind its work allowance of {} + {}/s of progress \
                         RHS evaluations: {} evaluations for {t} s of {h} s",
                        allowance.base,
                        allowance.per_second,
                        self.integrator.stats().rhs_evals - before
                    ),
                    e => format!("integration failed: {e}"),
                };
                Err(PlantError::Integration(format!(
                    "{what}; {}",
                    steady::diagnose(&self.params, u, &self.x)
                )))
            }
        }
    }
    /// [`Plant::advance`] in fixed-cost mode: f(x) is evaluated afresh whatever the
    /// inputs of the last call, so that every call over the same h costs the same.
    fn advance_fixed_cost(&mut self, u: &Inputs, h: f64) -> Result<(), PlantError> {
        let Some(fixed) = self.fixed.as_mut() else {
            return Ok(());
        };
        let sys = Dynamics::new(&self.params, &self.derived, *u);
        self.at_x = None;
        let mut x = self.x;
        let r = fixed.integrate(&sys, 0.0, h, &mut x);
        let h_max = fixed.h_max();
        Self::land(
            &sys,
            h,
            x,
            r.is_ok(),
            &mut self.x,
            &mut self.t,
            &mut self.at_x,
        );
        r.map_err(|e| {
            PlantError::Integration(format!(
                "fixed-cost solver ({} internal steps of at most {h_max} s): {e}; {}",
                crate::solver::fixed::internal_steps(h, h_max),
                steady::diagnose(&self.params, u, &self.x)
            ))
        })
    }
    /// The end of an [`Plant::advance`] over `h` that integrated the state to `x`:
    /// ω_tc clamped to [0, ω_max] (E29) and kept in `state`; when it `succeeded`, the
    /// `clock` advanced by h and the RHS and outputs evaluated at the new state into
    /// `at_x` (the outputs, and the next call's f(x) if its inputs are the same). The
    /// plant's fields are passed one by one: `sys` borrows its parameters.
    fn land(
        sys: &Dynamics,
        h: f64,
        mut x: State,
        succeeded: bool,
        state: &mut State,
        clock: &mut f64,
        at_x: &mut Option<Evaluation>,
    ) {
        x[engine::OMEGA_TC] = x[engine::OMEGA_TC].clamp(0.0, sys.par.omega_max);
        *state = x;
        if succeeded {
            *clock += h;
            let (f, out) = sys.evaluate(state);
            *at_x = Some(Evaluation { u: sys.u, f, out });
        }
    }
    /// Outputs at the current state for inputs `u` (those evaluated at the end of the
    /// last [`Plant::advance`] if `u` are its inputs).
    pub fn outputs(&self, u: &Inputs) -> Outputs {
        match &self.at_x {
            Some(e) if e.u == *u => e.out,
            _ => {
                Dynamics::new(&self.params, &self.derived, *u)
                    .evaluate(&self.x)
                    .1
            }
        }
    }
    /// Envelope flags at the current state for inputs `u`.
    pub fn envelope(&self, u: &Inputs) -> Envelope {
        let p = &self.params;
        let p_im = self.x[engine::P_IM];
        Envelope {
            speed: u.speed < p.n_env_min || u.speed > p.n_env_max,
            p_im: p_im < p.p_im_env_min || p_im > p.p_im_env_max,
            omega_tc: self.x[engine::OMEGA_TC] >= p.omega_max,
        }
    }
    /// The state vector.
    pub fn state(&self) -> &State {
        &self.x
    }
    /// Impose a state (e.g. restored from an FMUstate); rejects non-finite or
    /// unphysical values (non-positive pressures or temperatures, negative ω_tc).
    pub fn set_state(&mut self, x: State) -> Result<(), PlantError> {
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(PlantError::InvalidState(format!(
                "state component {i} is not finite"
            )));
        }
        if let Some(i) = (0..engine::OMEGA_TC).find(|&i| x[i] <= 0.0) {
            return Err(PlantError::InvalidState(format!(
                "state component {i} (pressure or temperature) must be > 0, got {}",
                x[i]
            )));
        }
        if x[engine::OMEGA_TC] < 0.0 || x[engine::OMEGA_TC] > self.params.omega_max {
            return Err(PlantError::InvalidState(format!(
                "omega_tc = {} outside [0, omega_max]",
                x[engine::OMEGA_TC]
            )));
        }
        self.x = x;
        self.at_x = None;
        Ok(())
    }
    /// The integrator's warm state (h_next and the reused Jacobian with its age):
    /// with [`Plant::state`] all that [`Plant::advance`] depends on besides the
    /// inputs, the parameters and rtol.
    pub fn warm_state(&self) -> WarmState<N_STATES> {
        match &self.fixed {
            Some(f) => f.warm_state(),
            None => self.integrator.warm_state(),
        }
    }
    /// Restore the integrator's warm state (e.g. from an FMUstate).
    pub fn set_warm_state(&mut self, w: WarmState<N_STATES>) {
        match &mut self.fixed {
            Some(f) => f.set_warm_state(w),
            None => self.integrator.set_warm_state(w),
        }
    }
    /// Integrator work counters (of the fixed-cost integrator in that mode).
    pub fn stats(&self) -> SolverStats {
        match &self.fixed {
            Some(f) => f.stats(),
            None => self.integrator.stats(),
        }
    }
}
