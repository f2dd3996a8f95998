//! The variable table of the engine FMU: inputs, outputs (with their direct
//! dependencies), parameters, continuous states and derivatives, the units and the
//! model facts.

use super::*;

/// The inputs (docs/model.md §3), with their start values in [`START_INPUTS`].
pub(super) const INPUTS: &[(RealRow, InputVar)] = &[
    (RealRow::new("u_wg", "%").range(0.0, 100.0).nominal(50.0).description("Wastegate duty cycle u_wg; higher closes the wastegate (more boost); below u_min p_wg = p_ac. Clamped to [0, 100] %"), InputVar::UWg),
    (RealRow::new("throttle", "%").range(0.0, 100.0).nominal(50.0).description("Throttle position, % of full opening. Clamped to [0, 100] %"), InputVar::Throttle),
    (RealRow::new("speed", "rpm").range(SPEED_RANGE.0, SPEED_RANGE.1).nominal(3000.0).description("Engine speed (prescribed). Valid 1500-6000 rpm (a notice outside); clamped to [500, 7000] rpm"), InputVar::Speed),
];

/// An output: its table row, how it is read from the plant's [`Outputs`], and the
/// knowns it depends on directly (FMI `<Outputs>` dependencies; Model Exchange: the
/// outputs follow the states and inputs at once; conservative for both settings of
/// `position_dynamics`).
pub(super) struct Output {
    pub(super) row: RealRow,
    pub(super) get: OutputFn,
    /// The states (by index) it depends on directly.
    pub(super) states: &'static [usize],
    /// The inputs it depends on directly.
    pub(super) inputs: &'static [InputVar],
}

/// The states the wastegate position depends on (the actuator lags and the pressures
/// across the actuator).
pub(super) const X_WG: &[usize] = &[P_AF, P_C, Z1, Z2];

/// The outputs (docs/model.md §3).
pub(super) const OUTPUTS: &[Output] = &[
    Output {
        row: RealRow::new("p_ac", "Pa")
            .display_unit("kPa")
            .range(0.0, P_MAX)
            .nominal(NOMINALS[P_C])
            .description(
                "Boost pressure after the compressor p_ac = p_c (the controlled variable)",
            ),
        get: |o| o.p_ac,
        states: &[P_C],
        inputs: &[],
    },
    Output {
        row: RealRow::new("x_wg", "%")
            .range(0.0, 100.0)
            .nominal(10.0)
            .description("Wastegate position x_wg (0 = closed, 100 = fully open)"),
        get: |o| o.x_wg,
        states: X_WG,
        inputs: &[InputVar::UWg, InputVar::Speed],
    },
    Output {
        row: RealRow::new("p_wg", "Pa")
            .display_unit("kPa")
            .range(0.0, P_MAX)
            .nominal(1e5)
            .description("Wastegate actuator pressure p_wg (paper eq. 4)"),
        get: |o| o.p_wg,
        states: &[P_AF, P_C],
        inputs: &[InputVar::UWg],
    },
    Output {
        row: RealRow::new("p_bc", "Pa")
            .display_unit("kPa")
            .range(0.0, P_MAX)
            .nominal(NOMINALS[P_AF])
            .description("Pressure before the compressor p_bc = p_af"),
        get: |o| o.p_bc,
        states: &[P_AF],
        inputs: &[],
    },
    Output {
        row: RealRow::new("p_ic", "Pa")
            .display_unit("kPa")
            .range(0.0, P_MAX)
            .nominal(NOMINALS[P_IC])
            .description("Pressure after the intercooler, before the throttle p_ic"),
        get: |o| o.p_ic,
        states: &[P_IC],
        inputs: &[],
    },
    Output {
        row: RealRow::new("p_im", "Pa")
            .display_unit("kPa")
            .range(0.0, P_MAX)
            .nominal(NOMINALS[P_IM])
            .description("Intake manifold pressure p_im"),
        get: |o| o.p_im,
        states: &[P_IM],
        inputs: &[],
    },
    Output {
        row: RealRow::new("T_im", "K")
            .display_unit("degC")
            .range(0.0, T_MAX)
            .nominal(NOMINALS[T_IM])
            .description("Intake manifold temperature T_im"),
        get: |o| o.t_im,
        states: &[T_IM],
        inputs: &[],
    },
    Output {
        row: RealRow::new("p_em", "Pa")
            .display_unit("kPa")
            .range(0.0, P_MAX)
            .nominal(NOMINALS[P_EM])
            .description("Exhaust manifold pressure p_em"),
        get: |o| o.p_em,
        states: &[P_EM],
        inputs: &[],
    },
    Output {
        row: RealRow::new("T_em", "K")
            .display_unit("degC")
            .range(0.0, T_MAX)
            .nominal(NOMINALS[T_EM])
            .description("Exhaust manifold temperature T_em"),
        get: |o| o.t_em,
        states: &[T_EM],
        inputs: &[],
    },
    Output {
        row: RealRow::new("omega_tc", "rad/s")
            .display_unit("rpm")
            .range(0.0, 1e5)
            .nominal(NOMINALS[OMEGA_TC])
            .description("Turbocharger shaft speed omega_tc"),
        get: |o| o.omega_tc,
        states: &[OMEGA_TC],
        inputs: &[],
    },
    Output {
        row: RealRow::new("W_af", "kg/s")
            .range(-10.0, 10.0)
            .nominal(0.1)
            .description("Air mass flow through the air filter W_af"),
        get: |o| o.w_af,
        states: &[P_AF, T_AF],
        inputs: &[],
    },
    Output {
        row: RealRow::new("W_c", "kg/s")
            .range(-10.0, 10.0)
            .nominal(0.1)
            .description("Compressor mass flow W_c"),
        get: |o| o.w_c,
        states: &[P_AF, T_AF, P_C, OMEGA_TC],
        inputs: &[],
    },
    Output {
        row: RealRow::new("W_wg", "kg/s")
            .range(-10.0, 10.0)
            .nominal(0.01)
            .description("Wastegate mass flow W_wg"),
        get: |o| o.w_wg,
        states: &[P_AF, P_C, Z1, Z2, P_EM, T_EM, P_ES, T_ES],
        inputs: &[InputVar::UWg, InputVar::Speed],
    },
    Output {
        row: RealRow::new("Tq_e", "N.m")
            .range(-1e4, 1e4)
            .nominal(200.0)
            .description("Engine torque Tq_e"),
        get: |o| o.tq_e,
        states: &[P_IM, T_IM, P_EM],
        inputs: &[InputVar::Speed],
    },
];

/// The units of the table.
pub const UNITS: &[UnitDefinition] = &[
    units::PASCAL,
    UnitDefinition::new(
        "K",
        [0, 0, 0, 0, 1, 0, 0, 0],
        1.0,
        &[("degC", 1.0, -273.15)],
    ),
    units::RPM,
    UnitDefinition::new(
        "rad/s",
        [0, 0, -1, 0, 0, 0, 0, 1],
        1.0,
        &[("rpm", 30.0 / std::f64::consts::PI, 0.0)],
    ),
    units::PERCENT,
    UnitDefinition::new(
        "Pa/s",
        [1, -1, -3, 0, 0, 0, 0, 0],
        1.0,
        &[("kPa/s", 1e-3, 0.0)],
    ),
    UnitDefinition::new("K/s", [0, 0, -1, 0, 1, 0, 0, 0], 1.0, &[]),
    UnitDefinition::new("rad/s2", [0, 0, -2, 0, 0, 0, 0, 1], 1.0, &[]),
    UnitDefinition::new("%/s", [0, 0, -1, 0, 0, 0, 0, 0], 0.01, &[]),
    units::ONE,
    UnitDefinition::new("kg/s", [1, 0, -1, 0, 0, 0, 0, 0], 1.0, &[]),
    UnitDefinition::new("N.m", [1, 2, -2, 0, 0, 0, 0, 0], 1.0, &[]),
    UnitDefinition::new("kg.m2", [1, 2, 0, 0, 0, 0, 0, 0], 1.0, &[]),
    UnitDefinition::new("N.m.s/rad", [1, 2, -1, 0, 0, 0, 0, -1], 1.0, &[]),
    UnitDefinition::new("m", [0, 1, 0, 0, 0, 0, 0, 0], 1.0, &[("mm", 1e3, 0.0)]),
    UnitDefinition::new("m2", [0, 2, 0, 0, 0, 0, 0, 0], 1.0, &[]),
    UnitDefinition::new("m3", [0, 3, 0, 0, 0, 0, 0, 0], 1.0, &[("l", 1e3, 0.0)]),
    UnitDefinition::new("s", [0, 0, 1, 0, 0, 0, 0, 0], 1.0, &[]),
    UnitDefinition::new(
        "deg",
        [0, 0, 0, 0, 0, 0, 0, 1],
        std::f64::consts::PI / 180.0,
        &[],
    ),
    units::PERCENT_PER_PASCAL,
    UnitDefinition::new(
        "Pa/rpm",
        [1, -1, -1, 0, 0, 0, 0, -1],
        30.0 / std::f64::consts::PI,
        &[("kPa/rpm", 1e-3, 0.0)],
    ),
];

/// Model-level facts.
pub(super) static INFO: ModelInfo = ModelInfo {
    model_name: "WastegateEngine",
    model_identifier: "WastegateEngine",
    description: "Turbocharged 2.0 L SI engine boost system: pneumatic wastegate actuator (Thomasson et al., IFAC 2009) in a 15-state mean value engine model",
    author: "WastegateEngine developers",
    version: env!("CARGO_PKG_VERSION"),
    copyright: "WastegateEngine developers",
    license: "MIT",
    generation_tool: concat!(env!("CARGO_PKG_NAME"), " ", env!("CARGO_PKG_VERSION")),
    default_experiment: (0.0, 10.0, DEFAULT_RTOL, 0.01),
    capabilities: Capabilities {
        variable_step: true,
        directional_derivative: true,
    },
};

pub(super) fn input_start(var: InputVar) -> f64 {
    WastegateEngine::input(&START_INPUTS, var)
}

/// The table with the start values of `defaults` (the FMU's parameter set).
pub(super) fn build_table(defaults: &Parameters) -> Vec<Variable<Binding>> {
    let mut rows = Vec::new();
    for &(row, var) in INPUTS {
        rows.push(Variable::real(
            row,
            Causality::Input,
            Some(input_start(var)),
            Binding::Input(var),
        ));
    }
    for (i, &Output { row, .. }) in OUTPUTS.iter().enumerate() {
        rows.push(Variable::real(
            row,
            Causality::Output,
            None,
            Binding::Output(i),
        ));
    }
    rows.push(Variable::real(
        RealRow::new("tolerance", "1").range(TOLERANCE_RANGE.0, TOLERANCE_RANGE.1).nominal(1e-5).description("Relative tolerance of the internal stiff integrator; when the importer defines a tolerance (fmi2SetupExperiment, fmi3EnterInitializationMode), that one is used instead, whichever is set last"),
        Causality::Parameter,
        Some(DEFAULT_RTOL),
        Binding::Tolerance,
    ));
    for (i, s) in SWITCHES.iter().enumerate() {
        rows.push(Variable {
            vr: 0,
            name: s.fmi_name,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            kind: Kind::Boolean {
                start: Some((s.get)(defaults)),
            },
            description: s.description,
            binding: Binding::Switch(i),
        });
    }
    for (i, s) in REALS.iter().enumerate() {
        let Some(f) = s.fmi else { continue };
        let row = RealRow {
            name: f.name,
            unit: s.unit,
            display_unit: f.display_unit,
            min: s.min,
            max: s.max,
            nominal: f.nominal,
            description: f.description,
        };
        rows.push(Variable::real(
            row,
            Causality::Parameter,
            Some((s.get)(defaults)),
            Binding::Param(i),
        ));
    }
    // The continuous states (Model Exchange): those that are not outputs as locals,
    // then the derivatives in state order, at the end so that the value references
    // above stay as they were.
    for &(row, i) in LOCAL_STATES {
        rows.push(Variable::real(
            row,
            Causality::Local,
            None,
            Binding::State(i),
        ));
    }
    for (i, &(name, unit, nominal, description)) in DERIVATIVES.iter().enumerate() {
        let row = RealRow {
            name,
            unit,
            display_unit: None,
            min: -DERIVATIVE_MAX,
            max: DERIVATIVE_MAX,
            nominal,
            description,
        };
        rows.push(Variable::real(
            row,
            Causality::Local,
            None,
            Binding::Derivative(i),
        ));
    }
    // The solver mode and its budget watch, after everything else (value references
    // above unchanged).
    rows.push(Variable {
        vr: 0,
        name: "fixed_cost_solver",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        kind: Kind::Boolean { start: Some(false) },
        description: "Fixed-cost integrator for real-time targets instead of the adaptive one: a DoStep of h runs ceil(h/fixed_step_size) ROS2 steps of equal work (5 RHS evaluations, 1 LU, 2 linear solves each; the Jacobian's p_ic and p_im columns refreshed every step, the others one group per step in turn), plus 1 evaluation for the outputs; no error control, no discard; a non-finite state is an error",
        binding: Binding::FixedCost,
    });
    rows.push(Variable::real(
        RealRow::new("fixed_step_size", "s")
            .range(FIXED_STEP_RANGE.0, FIXED_STEP_RANGE.1)
            .nominal(FIXED_STEP_DEFAULT)
            .description("Largest internal step of the fixed-cost integrator (fixed_cost_solver = true); a DoStep of h takes ceil(h/fixed_step_size) equal steps"),
        Causality::Parameter,
        Some(FIXED_STEP_DEFAULT),
        Binding::FixedStep,
    ));
    rows.push(Variable {
        vr: 0,
        name: "solver_evaluations",
        causality: Causality::Local,
        variability: Variability::Discrete,
        initial: Some(Initial::Calculated),
        kind: Kind::Integer {
            start: None,
            min: 0,
            max: i32::MAX,
        },
        description: "Right-hand-side evaluations of the last DoStep (an exact Jacobian counts as one, the outputs' evaluation included): the work an integrator watches against its deadline",
        binding: Binding::SolverEvaluations,
    });
    for (i, r) in rows.iter_mut().enumerate() {
        r.vr = i as u32;
    }
    rows
}

/// The continuous states that are not outputs, as local variables (index into the
/// state vector). The others are the outputs p_bc (= p_af), p_ac (= p_c), p_ic, p_im,
/// T_im, p_em, T_em and omega_tc.
pub(super) const LOCAL_STATES: &[(RealRow, usize)] = &[
    (
        RealRow::new("T_af", "K")
            .display_unit("degC")
            .range(0.0, T_MAX)
            .nominal(NOMINALS[T_AF])
            .description("Air filter volume temperature T_af (state)"),
        T_AF,
    ),
    (
        RealRow::new("T_c", "K")
            .display_unit("degC")
            .range(0.0, T_MAX)
            .nominal(NOMINALS[T_C])
            .description("Compressor outlet volume temperature T_c (state)"),
        T_C,
    ),
    (
        RealRow::new("T_ic", "K")
            .display_unit("degC")
            .range(0.0, T_MAX)
            .nominal(NOMINALS[T_IC])
            .description("Intercooler outlet volume temperature T_ic (state)"),
        T_IC,
    ),
    (
        RealRow::new("p_es", "Pa")
            .display_unit("kPa")
            .range(0.0, P_MAX)
            .nominal(NOMINALS[P_ES])
            .description("Exhaust system pressure p_es (state)"),
        P_ES,
    ),
    (
        RealRow::new("T_es", "K")
            .display_unit("degC")
            .range(0.0, T_MAX)
            .nominal(NOMINALS[T_ES])
            .description("Exhaust system temperature T_es (state)"),
        T_ES,
    ),
    (
        RealRow::new("z1_wg", "%")
            .range(-1e3, 1e3)
            .nominal(NOMINALS[Z1])
            .description("First lag of the actuator position dynamics z1 (state, eq. 6)"),
        Z1,
    ),
    (
        RealRow::new("z2_wg", "%")
            .range(-1e3, 1e3)
            .nominal(NOMINALS[Z2])
            .description("Second lag of the actuator position dynamics z2 (state, eq. 6)"),
        Z2,
    ),
];

/// The state index of a state variable (a local state or an output that is a state).
pub(super) fn state_index(b: Binding) -> Option<usize> {
    match b {
        Binding::State(i) => Some(i),
        Binding::Output(i) => STATE_NAMES.iter().position(|&n| n == OUTPUTS[i].row.name),
        _ => None,
    }
}

/// The variable of each state, in state-vector order.
pub(super) const STATE_NAMES: [&str; N_STATES] = [
    "p_bc", "T_af", "p_ac", "T_c", "p_ic", "T_ic", "p_im", "T_im", "p_em", "T_em", "p_es", "T_es",
    "omega_tc", "z1_wg", "z2_wg",
];

/// Bound of the derivative variables (no physical limit; declared for importers).
pub(super) const DERIVATIVE_MAX: f64 = 1e15;

/// The derivative variables in state order: name, unit, nominal, description.
pub(super) const DERIVATIVES: [(&str, &str, f64, &str); N_STATES] = [
    ("der(p_bc)", "Pa/s", 1e5, "Time derivative of p_bc = p_af"),
    ("der(T_af)", "K/s", 100.0, "Time derivative of T_af"),
    ("der(p_ac)", "Pa/s", 1e5, "Time derivative of p_ac = p_c"),
    ("der(T_c)", "K/s", 100.0, "Time derivative of T_c"),
    ("der(p_ic)", "Pa/s", 1e5, "Time derivative of p_ic"),
    ("der(T_ic)", "K/s", 100.0, "Time derivative of T_ic"),
    ("der(p_im)", "Pa/s", 1e5, "Time derivative of p_im"),
    ("der(T_im)", "K/s", 100.0, "Time derivative of T_im"),
    ("der(p_em)", "Pa/s", 1e5, "Time derivative of p_em"),
    ("der(T_em)", "K/s", 100.0, "Time derivative of T_em"),
    ("der(p_es)", "Pa/s", 1e5, "Time derivative of p_es"),
    ("der(T_es)", "K/s", 100.0, "Time derivative of T_es"),
    (
        "der(omega_tc)",
        "rad/s2",
        1e4,
        "Time derivative of omega_tc",
    ),
    ("der(z1_wg)", "%/s", 100.0, "Time derivative of z1_wg"),
    ("der(z2_wg)", "%/s", 100.0, "Time derivative of z2_wg"),
];

/// The states as the FMI layer declares them.
pub(super) static CONTINUOUS_STATES: [ContinuousState; N_STATES] = {
    let mut s = [ContinuousState {
        state: "",
        derivative: "",
    }; N_STATES];
    let mut i = 0;
    while i < N_STATES {
        s[i] = ContinuousState {
            state: STATE_NAMES[i],
            derivative: DERIVATIVES[i].0,
        };
        i += 1;
    }
    s
};

/// Model Exchange: 15 states, no event indicators. The actuator's u_min/u_max branches
/// switch on an input (which changes only at events); the position clamps and
/// max(0, ·) are continuous and only bend the right-hand side; the turbo-speed limit
/// makes dω_tc/dt jump to 0 at ω_max (E29), a jump of the right-hand side, not of the
/// state. Tests show that CVode reproduces the Co-Simulation result without event
/// indicators through all of them (`tests/python/test_model_exchange.py`).
pub(super) static MODEL_EXCHANGE: ModelExchangeInfo = ModelExchangeInfo {
    states: &CONTINUOUS_STATES,
    event_indicators: 0,
};
