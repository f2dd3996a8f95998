//! Tests of the FMI layer on a toy model (a first-order lag), independent of the
//! engine: state machine, value checks, time checks, reset, FMUstates, logging.

use super::instance::{Instance, Logger, Sink};
use super::state_machine::ModelState;
use super::*;

/// dy/dt = (u − y)/tau, integrated exactly over each step.
#[derive(Clone, Debug, PartialEq)]
struct Lag {
    u: f64,
    y: f64,
    tau: f64,
    hold: bool,
    label: String,
    initialized: u32,
}

#[derive(Clone, Copy, Debug)]
enum B {
    U,
    Y,
    Tau,
    Hold,
    Label,
    DerY,
}

static INFO: ModelInfo = ModelInfo {
    model_name: "Lag",
    model_identifier: "Lag",
    description: "first-order lag",
    author: "",
    version: "1",
    copyright: "",
    license: "",
    generation_tool: "test",
    default_experiment: (0.0, 1.0, 1e-6, 0.1),
    capabilities: Capabilities {
        variable_step: true,
        directional_derivative: true,
    },
};

const UNITS: &[UnitDefinition] = &[UnitDefinition {
    name: "1",
    exponents: [0; 8],
    factor: 1.0,
    offset: 0.0,
    display: &[],
}];

fn real(
    vr: u32,
    name: &'static str,
    causality: Causality,
    start: Option<f64>,
    range: (f64, f64),
    binding: B,
) -> Variable<B> {
    let (variability, initial) = causality.default_variability();
    Variable {
        vr,
        name,
        causality,
        variability,
        initial,
        kind: Kind::Real {
            start,
            unit: "1",
            display_unit: None,
            min: range.0,
            max: range.1,
            nominal: 1.0,
        },
        description: name,
        binding,
    }
}

impl Model for Lag {
    type Binding = B;
    const STATE_VERSION: u32 = 1;

    fn info() -> &'static ModelInfo {
        &INFO
    }
    fn variables() -> Vec<Variable<B>> {
        vec![
            real(0, "u", Causality::Input, Some(0.0), (-10.0, 10.0), B::U),
            real(1, "y", Causality::Output, None, (-1e3, 1e3), B::Y),
            real(
                2,
                "tau",
                Causality::Parameter,
                Some(1.0),
                (1e-3, 1e3),
                B::Tau,
            ),
            Variable {
                vr: 3,
                name: "hold",
                causality: Causality::Parameter,
                variability: Variability::Fixed,
                initial: Some(Initial::Exact),
                kind: Kind::Boolean { start: Some(false) },
                description: "hold",
                binding: B::Hold,
            },
            Variable {
                vr: 4,
                name: "label",
                causality: Causality::Parameter,
                variability: Variability::Fixed,
                initial: Some(Initial::Exact),
                kind: Kind::String {
                    start: Some("a"),
                    allowed: &["a", "b"],
                },
                description: "label",
                binding: B::Label,
            },
            real(5, "der(y)", Causality::Local, None, (-1e6, 1e6), B::DerY),
        ]
    }
    fn model_exchange() -> Option<&'static ModelExchangeInfo> {
        static ME: ModelExchangeInfo = ModelExchangeInfo {
            states: &[ContinuousState {
                state: "y",
                derivative: "der(y)",
            }],
            event_indicators: 0,
        };
        Some(&ME)
    }
    fn dependencies(b: B) -> Option<Vec<&'static str>> {
        match b {
            B::DerY => Some(vec!["u", "y"]),
            _ => None,
        }
    }
    fn units() -> &'static [UnitDefinition] {
        UNITS
    }
    fn instantiate(_: Option<&std::path::Path>, _: &mut dyn Log) -> Result<Self, ModelError> {
        Ok(Lag {
            u: 0.0,
            y: 0.0,
            tau: 1.0,
            hold: false,
            label: "a".into(),
            initialized: 0,
        })
    }
    fn get_real(&self, b: B) -> f64 {
        match b {
            B::U => self.u,
            B::Y => self.y,
            B::Tau => self.tau,
            B::DerY => (self.u - self.y) / self.tau,
            _ => f64::NAN,
        }
    }
    fn get_boolean(&self, _: B) -> bool {
        self.hold
    }
    fn get_string(&self, _: B) -> String {
        self.label.clone()
    }
    fn set_real(&mut self, b: B, v: f64, _: &mut dyn Log) -> Result<(), ModelError> {
        match b {
            B::U => self.u = v,
            B::Tau => self.tau = v,
            _ => return Err(ModelError::not_a(b, "a settable Real")),
        }
        Ok(())
    }
    fn set_boolean(&mut self, _: B, v: bool, _: &mut dyn Log) -> Result<(), ModelError> {
        self.hold = v;
        Ok(())
    }
    fn set_string(&mut self, _: B, v: &str, _: &mut dyn Log) -> Result<(), ModelError> {
        self.label = v.to_string();
        Ok(())
    }
    fn initialize(&mut self, _: f64, _: &mut dyn Log) -> Result<(), ModelError> {
        self.y = self.u;
        self.initialized += 1;
        Ok(())
    }
    /// y' = (u − y)/τ: ∂y'/∂u = 1/τ, ∂y'/∂y = −1/τ; y is a state.
    fn directional_derivative(
        &self,
        unknowns: &[B],
        knowns: &[B],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        for (o, u) in out.iter_mut().zip(unknowns) {
            *o = 0.0;
            for (k, dv) in knowns.iter().zip(seed) {
                let d = match (u, k) {
                    (B::DerY, B::U) => 1.0 / self.tau,
                    (B::DerY, B::Y) => -1.0 / self.tau,
                    (B::Y, B::Y) => 1.0,
                    _ => 0.0,
                };
                *o += d * dv;
            }
        }
        Ok(())
    }
    fn do_step(&mut self, t: f64, h: f64, _: &mut dyn Log) -> Result<(), StepError> {
        // A step longer than 5 tau "fails" half-way, to exercise fmi2Discard.
        if h > 5.0 * self.tau {
            return Err(StepError::Discard {
                last_successful_time: t + h / 2.0,
                message: "step longer than 5 tau".into(),
            });
        }
        if !self.hold {
            self.y = self.u + (self.y - self.u) * (-h / self.tau).exp();
        }
        Ok(())
    }
    fn save(&self, w: &mut Writer) {
        w.f64s(&[self.u, self.y, self.tau]);
        w.bool(self.hold);
        w.str(&self.label);
        w.u32(self.initialized);
    }
    fn load(&mut self, r: &mut Reader) -> Result<(), ModelError> {
        let mut v = [0.0; 3];
        r.f64s_into(&mut v)?;
        let hold = r.bool()?;
        let label = r.string()?;
        let initialized = r.u32()?;
        *self = Lag {
            u: v[0],
            y: v[1],
            tau: v[2],
            hold,
            label,
            initialized,
        };
        Ok(())
    }
}

impl ModelExchange for Lag {
    fn continuous_states(&self, x: &mut [f64]) {
        x[0] = self.y;
    }
    fn set_continuous_states(&mut self, x: &[f64], _: &mut dyn Log) -> Result<(), ModelError> {
        if x[0] > 1e3 {
            return Err(ModelError::InvalidValue(format!("y = {} beyond 1e3", x[0])));
        }
        self.y = x[0];
        Ok(())
    }
    fn derivatives(&self, dx: &mut [f64]) {
        dx[0] = (self.u - self.y) / self.tau;
    }
    fn nominals(&self, nominal: &mut [f64]) {
        nominal[0] = 2.0;
    }
}

fn new_me() -> Instance<Lag> {
    let logger = Logger::new(Sink::Capture(Vec::new()), "lag", true);
    match Instance::<Lag>::new(logger, None, None, Some(Lag::use_model_exchange)) {
        Ok(i) => i,
        Err(_) => panic!("instantiate"),
    }
}

fn started_me(u: f64) -> Instance<Lag> {
    let mut i = new_me();
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.set(&[0], &[u]), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    i
}

#[test]
fn model_exchange_runs_through_its_modes() {
    let mut i = started_me(1.0);
    assert_eq!(i.state(), ModelState::EventMode);
    assert_eq!(i.do_step(0.0, 0.1), Status::Error, "no DoStep in ME");
    assert_eq!(
        last_message(&i),
        "fmi2DoStep: illegal call in state EventMode"
    );
    let mut i = started_me(1.0);
    let info = i.new_discrete_states().unwrap();
    assert!(!info.new_discrete_states_needed && info.next_event_time.is_none());
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    assert_eq!(i.set_time(0.5), Status::Ok);
    assert_eq!(i.time(), 0.5);
    assert_eq!(i.set_continuous_states(&[3.0]), Status::Ok);
    let mut dx = [0.0];
    assert_eq!(i.get_derivatives(&mut dx), Status::Ok);
    assert_eq!(dx[0], (1.0 - 3.0) / 1.0);
    let mut out = [0.0];
    assert_eq!(i.get(&[5], &mut out), Status::Ok);
    assert_eq!(out[0], dx[0], "der(y) reads the derivative");
    assert_eq!(y(&mut i), 3.0);
    assert_eq!(i.get_nominals(&mut out), Status::Ok);
    assert_eq!(out[0], 2.0);
    assert_eq!(i.get_event_indicators(&mut []), Status::Ok);
    assert_eq!(i.completed_integrator_step(), (Status::Ok, false, false));
    assert_eq!(
        i.set(&[0], &[2.0]),
        Status::Ok,
        "inputs in ContinuousTimeMode"
    );
    assert_eq!(i.enter_event_mode(), Status::Ok);
    assert_eq!(i.set_continuous_states(&[1.0]), Status::Error);
    assert_eq!(
        last_message(&i),
        "fmi2SetContinuousStates: illegal call in state EventMode"
    );
    let mut i = started_me(1.0);
    assert_eq!(i.terminate(), Status::Ok, "Terminate from EventMode");
    assert_eq!(
        i.get_derivatives(&mut dx),
        Status::Ok,
        "derivatives after Terminate"
    );
}

#[test]
fn model_exchange_refuses_bad_arrays_with_a_message() {
    let continuous = || {
        let mut i = started_me(1.0);
        i.new_discrete_states().unwrap();
        assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
        i
    };
    let mut i = continuous();
    assert_eq!(i.set_continuous_states(&[1.0, 2.0]), Status::Error);
    assert_eq!(
        last_message(&i),
        "fmi2SetContinuousStates: x has 2 elements; this model has 1"
    );
    assert_eq!(i.state(), ModelState::Error);
    let mut i = continuous();
    assert_eq!(i.set_continuous_states(&[f64::NAN]), Status::Error);
    assert_eq!(
        last_message(&i),
        "fmi2SetContinuousStates: x[0] (y) = NaN is not finite"
    );
    let mut i = continuous();
    assert_eq!(i.set_continuous_states(&[5e3]), Status::Error);
    assert!(last_message(&i).contains("beyond 1e3"));
    let mut i = continuous();
    assert_eq!(i.get_derivatives(&mut []), Status::Error);
    let mut i = continuous();
    assert_eq!(i.get_event_indicators(&mut [0.0]), Status::Error);
    let mut i = continuous();
    assert_eq!(i.get_continuous_states(&mut [0.0, 0.0]), Status::Error);
    let mut i = new_me();
    assert_eq!(
        i.get_nominals(&mut [0.0]),
        Status::Ok,
        "nominals in Instantiated"
    );
    assert_eq!(i.get_derivatives(&mut [0.0]), Status::Error);
    assert_eq!(
        last_message(&i),
        "fmi2GetDerivatives: illegal call in state Instantiated"
    );
    let mut i = continuous();
    assert_eq!(i.set_time(f64::INFINITY), Status::Error);
}

#[test]
fn directional_derivatives_are_checked_and_forwarded() {
    let mut i = started(1.0);
    let mut out = [0.0; 2];
    // unknowns der(y), y; knowns u, y with seed (2, 3)
    assert_eq!(
        i.get_directional_derivative(&[5, 1], &[0, 1], &[2.0, 3.0], &mut out),
        Status::Ok
    );
    assert_eq!(out, [2.0 - 3.0, 3.0]);
    let mut one = [0.0];
    assert_eq!(
        i.get_directional_derivative(&[0], &[0], &[1.0], &mut one),
        Status::Error
    );
    assert_eq!(
        last_message(&i),
        "fmi2GetDirectionalDerivative: u (vr 0) is not an output, state or derivative"
    );
    let mut i = started(1.0);
    assert_eq!(
        i.get_directional_derivative(&[1], &[2], &[1.0], &mut one),
        Status::Error
    );
    assert!(last_message(&i).contains("tau (vr 2) is not an input or state"));
    let mut i = started(1.0);
    assert_eq!(
        i.get_directional_derivative(&[1], &[0], &[f64::NAN], &mut one),
        Status::Error
    );
    let mut i = started(1.0);
    assert_eq!(
        i.get_directional_derivative(&[1], &[0, 1], &[1.0], &mut one),
        Status::Error,
        "lengths"
    );
    let mut i = new();
    assert_eq!(
        i.get_directional_derivative(&[1], &[0], &[1.0], &mut one),
        Status::Error
    );
    assert_eq!(
        last_message(&i),
        "fmi2GetDirectionalDerivative: illegal call in state Instantiated"
    );
    // in InitializationMode the model is initialized first
    let mut i = new();
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(
        i.get_directional_derivative(&[5], &[0], &[1.0], &mut one),
        Status::Ok
    );
    assert_eq!(one, [1.0]);
    assert!(model_description::<Lag>().contains(r#"providesDirectionalDerivative="true""#));
}

#[test]
fn an_fmu_state_of_the_other_interface_is_refused() {
    let mut cs = started(1.0);
    let snap = cs.snapshot().unwrap();
    let bytes = cs.serialize(&snap);
    let mut me = started_me(1.0);
    assert!(me.deserialize(&bytes).is_err());
    assert!(
        last_message(&me).contains("other interface"),
        "{}",
        last_message(&me)
    );
    let mut me = started_me(1.0);
    let own = me.snapshot().unwrap();
    assert_eq!(me.restore(&own), Status::Ok);
    let mut cs = started(1.0);
    assert_eq!(cs.restore(&own), Status::Error);
    let mut cs2 = started(1.0);
    let back = cs2.deserialize(&bytes).unwrap();
    assert_eq!(cs2.restore(&back), Status::Ok);
}

#[test]
fn model_description_declares_model_exchange_and_the_state() {
    let xml = model_description::<Lag>();
    assert!(
        xml.contains(r#"<ModelExchange modelIdentifier="Lag""#),
        "{xml}"
    );
    let me = xml.find("<ModelExchange").unwrap();
    assert!(me < xml.find("<CoSimulation").unwrap(), "schema order");
    assert!(xml.contains(r#"nominal="1.0" derivative="2"/>"#), "{xml}");
    assert!(
        xml.contains("<Derivatives>\n      <Unknown index=\"6\" dependencies=\"1 2\"/>"),
        "{xml}"
    );
    assert!(
        xml.contains(
            "<InitialUnknowns>\n      <Unknown index=\"2\"/>\n      <Unknown index=\"6\"/>"
        ),
        "{xml}"
    );
    assert!(xml.contains(r#"numberOfEventIndicators="0""#));
    let mut bad = Lag::variables();
    bad[5].causality = Causality::Parameter;
    let e = variables::validate_states(&bad, Lag::model_exchange().unwrap()).unwrap_err();
    assert!(e.contains("der(y)"), "{e}");
}

fn new() -> Instance<Lag> {
    let logger = Logger::new(Sink::Capture(Vec::new()), "lag", true);
    match Instance::<Lag>::new(logger, None, None, None) {
        Ok(i) => i,
        Err(_) => panic!("instantiate"),
    }
}

fn started(u: f64) -> Instance<Lag> {
    let mut i = new();
    assert_eq!(i.setup_experiment(None, 0.0, Some(10.0)), Status::Ok);
    assert_eq!(i.set(&[0], &[u]), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    i
}

fn last_message(i: &Instance<Lag>) -> String {
    i.logger
        .captured()
        .last()
        .map(|m| m.message.clone())
        .unwrap_or_default()
}

fn y(i: &mut Instance<Lag>) -> f64 {
    let mut out = [0.0];
    assert_eq!(i.get(&[1], &mut out), Status::Ok);
    out[0]
}

#[test]
fn table_of_the_toy_model_is_valid() {
    variables::validate_table(&Lag::variables(), Lag::units()).unwrap();
}

#[test]
fn illegal_call_is_logged_and_enters_error() {
    let mut i = new();
    assert_eq!(i.do_step(0.0, 0.1), Status::Error);
    assert_eq!(
        last_message(&i),
        "fmi2DoStep: illegal call in state Instantiated"
    );
    assert_eq!(i.state(), ModelState::Error);
    assert_eq!(i.enter_initialization_mode(), Status::Error);
    assert_eq!(
        last_message(&i),
        "fmi2EnterInitializationMode: illegal call in state Error"
    );
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.state(), ModelState::Instantiated);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
}

#[test]
fn fatal_accepts_nothing_but_free() {
    let mut i = started(1.0);
    i.fatal("test", "simulated");
    assert_eq!(i.reset(), Status::Error);
    assert_eq!(i.state(), ModelState::Fatal);
}

/// The notices logged since message `from`.
fn notices_since(i: &Instance<Lag>, from: usize) -> Vec<String> {
    i.logger.captured()[from..]
        .iter()
        .filter(|m| m.category == "logNotices")
        .inspect(|m| assert_eq!(m.status, Status::Ok, "a notice is logged with status OK"))
        .map(|m| m.message.clone())
        .collect()
}

#[test]
fn rounding_beyond_a_bound_is_silent_and_an_excursion_is_noticed_once() {
    let mut i = new();
    let above = 10.0f64.next_up();
    assert_eq!(i.set(&[0], &[above]), Status::Ok, "one ulp above max");
    assert_eq!(i.model().u, 10.0, "taken as the bound");
    assert!(notices_since(&i, 0).is_empty());
    let before = i.logger.captured().len();
    // A clamped input is a notice: the call returns OK (strict importers run on).
    assert_eq!(i.set(&[0], &[11.0]), Status::Ok);
    assert_eq!(i.set(&[0], &[12.0]), Status::Ok);
    assert_eq!(i.set(&[0], &[50.0]), Status::Ok);
    // The first of the three was noticed; the two after it were clamped quietly.
    let notices = notices_since(&i, before);
    assert_eq!(notices.len(), 1, "{notices:?}");
    assert!(notices[0].contains("= 11 "), "{notices:?}");
    assert_eq!(i.model().u, 10.0);
    // Back inside, then out again: a new excursion, a new notice.
    let before = i.logger.captured().len();
    assert_eq!(i.set(&[0], &[5.0]), Status::Ok);
    assert_eq!(i.set(&[0], &[20.0]), Status::Ok);
    let notices = notices_since(&i, before);
    assert_eq!(notices.len(), 1, "{notices:?}");
    assert!(notices[0].contains("clamped to 10"), "{notices:?}");
}

#[test]
fn non_finite_and_out_of_range_values() {
    let mut i = new();
    assert_eq!(i.set(&[0], &[f64::NAN]), Status::Error);
    assert!(last_message(&i).contains("not a finite number"));
    i.reset();
    assert_eq!(i.set(&[0], &[50.0]), Status::Ok);
    assert!(
        last_message(&i).contains("clamped to 10"),
        "{}",
        last_message(&i)
    );
    assert_eq!(i.model().u, 10.0);
    assert_eq!(i.set(&[2], &[0.0]), Status::Error, "parameter below min");
    i.reset();
    assert_eq!(i.set(&[1], &[1.0]), Status::Error, "output set");
    assert!(last_message(&i).contains("only inputs and parameters"));
    i.reset();
    assert_eq!(i.set(&[77], &[1.0]), Status::Error);
    assert!(last_message(&i).contains("unknown value reference 77"));
    i.reset();
    assert_eq!(i.set(&[3], &[1.0]), Status::Error, "Boolean via SetReal");
    assert!(last_message(&i).contains("not a Real"));
    i.reset();
    assert_eq!(i.set(&[4], &["c".to_string()]), Status::Error);
    i.reset();
    assert_eq!(i.set(&[0, 2], &[1.0]), Status::Error, "length mismatch");
}

#[test]
fn fixed_parameters_only_before_initialization() {
    let mut i = started(1.0);
    assert_eq!(i.set(&[0], &[2.0]), Status::Ok, "input after init");
    assert_eq!(i.set(&[2], &[2.0]), Status::Error);
    assert!(last_message(&i).contains("fixed parameter"));
}

#[test]
fn get_in_initialization_mode_initializes_lazily() {
    let mut i = new();
    i.set(&[0], &[3.0]);
    i.enter_initialization_mode();
    assert_eq!(y(&mut i), 3.0);
    assert_eq!(i.model().initialized, 1);
    i.set(&[0], &[4.0]);
    assert_eq!(y(&mut i), 4.0);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(
        i.model().initialized,
        2,
        "no re-initialization without a Set"
    );
}

#[test]
fn do_step_checks_time_step_and_stop_time() {
    let mut i = started(1.0);
    assert_eq!(i.do_step(0.0, 0.5), Status::Ok);
    assert_eq!(i.do_step(0.5 + 1e-12, 0.5), Status::Ok, "within rounding");
    assert_eq!(i.do_step(2.0, 0.5), Status::Error);
    assert!(last_message(&i).contains("currentCommunicationPoint"));
    let mut i = started(1.0);
    assert_eq!(i.do_step(0.0, 0.0), Status::Error);
    let mut i = started(1.0);
    assert_eq!(i.do_step(0.0, f64::NAN), Status::Error);
    let mut i = started(1.0);
    assert_eq!(i.do_step(0.0, 11.0), Status::Error);
    assert!(last_message(&i).contains("stop time"));
    let mut i = started(1.0);
    assert_eq!(i.do_step(0.0, 1e-6), Status::Ok);
    assert_eq!(i.do_step(1e-6, 4.0), Status::Ok);
    assert!((i.time() - (4.0 + 1e-6)).abs() < 1e-12);
}

#[test]
fn reset_restores_start_values_exactly() {
    let mut i = started(2.0);
    i.do_step(0.0, 0.3);
    let first = y(&mut i);
    i.reset();
    assert_eq!(i.model().u, 0.0);
    i.setup_experiment(None, 0.0, Some(10.0));
    i.set(&[0], &[2.0]);
    i.enter_initialization_mode();
    i.exit_initialization_mode();
    i.do_step(0.0, 0.3);
    assert_eq!(y(&mut i).to_bits(), first.to_bits());
}

#[test]
fn fmu_state_round_trips_and_refuses_corruption() {
    let mut a = started(1.0);
    a.set(&[0], &[5.0]);
    a.do_step(0.0, 0.2);
    let snap = a.snapshot().unwrap_or_else(|_| panic!("snapshot"));
    a.do_step(0.2, 0.2);
    let y1 = y(&mut a);
    assert_eq!(a.restore(&snap), Status::Ok);
    a.do_step(0.2, 0.2);
    assert_eq!(y(&mut a).to_bits(), y1.to_bits());

    let bytes = a.serialize(&snap);
    let mut b = new();
    let s2 = b
        .deserialize(&bytes)
        .unwrap_or_else(|_| panic!("deserialize"));
    assert_eq!(b.restore(&s2), Status::Ok);
    assert_eq!(b.state(), ModelState::StepComplete);
    b.do_step(0.2, 0.2);
    assert_eq!(y(&mut b).to_bits(), y1.to_bits());

    for cut in [0, 5, bytes.len() / 2, bytes.len() - 1] {
        let mut c = new();
        assert!(c.deserialize(&bytes[..cut]).is_err(), "prefix {cut}");
        assert_eq!(c.state(), ModelState::Error);
    }
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 2] ^= 1;
    let mut c = new();
    assert!(c.deserialize(&flipped).is_err());
    assert!(last_message(&c).contains("checksum"));
}

#[test]
fn debug_logging_categories() {
    // Other tools' categories (logAll) are skipped with a notice, the known ones
    // in the same call still switch, and the instance goes on.
    let mut i = new();
    assert_eq!(
        i.set_debug_logging(false, &["logAll".into(), "logNotices".into()]),
        Status::Ok
    );
    assert_eq!(i.state(), ModelState::Instantiated);
    let before = i.logger.captured().len();
    i.set(&[0], &[50.0]);
    assert_eq!(i.logger.captured().len(), before, "logNotices switched off");
    let mut i = new();
    assert_eq!(i.set_debug_logging(true, &["logBogus".into()]), Status::Ok);
    assert_eq!(notices_since(&i, 0).len(), 1);
    assert!(
        last_message(&i).contains("unknown log categories [\"logBogus\"] ignored"),
        "{}",
        last_message(&i)
    );
    let mut i = new();
    assert_eq!(i.set_debug_logging(false, &[]), Status::Ok);
    let before = i.logger.captured().len();
    i.set(&[0], &[50.0]);
    assert_eq!(i.logger.captured().len(), before, "notices off");
    i.set(&[0], &[f64::INFINITY]);
    assert_eq!(
        i.logger.captured().len(),
        before + 1,
        "errors always logged"
    );
    // Switching the warnings off leaves the notices on.
    let mut i = new();
    assert_eq!(
        i.set_debug_logging(false, &["logStatusWarning".into()]),
        Status::Ok
    );
    let before = i.logger.captured().len();
    i.set(&[0], &[50.0]);
    assert_eq!(notices_since(&i, before).len(), 1);
}

/// fmi2GetRealStatus(fmi2LastSuccessfulTime).
fn last_successful_time(i: &mut Instance<Lag>) -> (Status, f64) {
    let kind = types::status_kind::LAST_SUCCESSFUL_TIME;
    i.status_query("fmi2GetRealStatus", kind, BaseType::Real)
}

/// fmi2GetBooleanStatus(fmi2Terminated), the value as 0.0 / 1.0.
fn terminated(i: &mut Instance<Lag>) -> (Status, f64) {
    let kind = types::status_kind::TERMINATED;
    i.status_query("fmi2GetBooleanStatus", kind, BaseType::Boolean)
}

#[test]
fn status_queries() {
    let mut i = started(1.0);
    i.do_step(0.0, 0.25);
    assert_eq!(last_successful_time(&mut i), (Status::Ok, 0.25));
    assert_eq!(terminated(&mut i), (Status::Ok, 0.0));
    let (s, _) = i.status_query(
        "fmi2GetStatus",
        types::status_kind::DO_STEP_STATUS,
        BaseType::Integer,
    );
    assert_eq!(s, Status::Discard);
    assert_eq!(
        i.state(),
        ModelState::StepComplete,
        "Discard leaves the state"
    );
}

#[test]
fn discard_answers_last_successful_time_and_allows_only_what_the_standard_does() {
    let mut i = started(1.0);
    assert_eq!(i.do_step(0.0, 0.5), Status::Ok);
    assert_eq!(i.do_step(0.5, 6.0), Status::Discard);
    assert_eq!(i.state(), ModelState::StepFailed);
    assert!(last_message(&i).contains("step longer than 5 tau"));
    assert_eq!(last_successful_time(&mut i), (Status::Ok, 3.5));
    assert_eq!(terminated(&mut i), (Status::Ok, 0.0));
    y(&mut i);
    assert_eq!(
        i.do_step(1.5, 0.1),
        Status::Error,
        "no DoStep after a Discard"
    );
    let mut i = started(1.0);
    i.do_step(0.0, 2.0);
    assert_eq!(i.terminate(), Status::Ok);
    assert_eq!(i.state(), ModelState::Terminated);
}

#[test]
fn resource_uris_are_percent_decoded() {
    use super::ffi::file_uri_to_path;
    assert_eq!(
        file_uri_to_path("file:///tmp/a%20b/resources/").unwrap(),
        std::path::PathBuf::from("/tmp/a b/resources/")
    );
    assert_eq!(
        file_uri_to_path("file:/x/y").unwrap(),
        std::path::PathBuf::from("/x/y")
    );
    assert_eq!(
        file_uri_to_path("file://localhost/x").unwrap(),
        std::path::PathBuf::from("/x")
    );
    assert!(file_uri_to_path("http://x/y").is_none());
    // RFC 8089: the scheme is case-insensitive, query and fragment are not the path
    for uri in [
        "FILE:///tmp/r/",
        "File:///tmp/r/",
        "file:///tmp/r/?x=1",
        "file:///tmp/r/#frag",
        "file://LOCALHOST/tmp/r/?a#b",
    ] {
        assert_eq!(
            file_uri_to_path(uri).unwrap(),
            std::path::PathBuf::from("/tmp/r/"),
            "{uri}"
        );
    }
    assert!(file_uri_to_path("file://otherhost/tmp/r/").is_none());
    assert!(file_uri_to_path("fil").is_none());
    assert!(file_uri_to_path("file:///bad%zz").is_none());
}

#[test]
fn resource_uris_on_windows_follow_rfc_8089_appendix_e() {
    use super::ffi::file_uri_to_host_path;
    let win = |uri: &str| file_uri_to_host_path(uri, true);
    for uri in [
        "file:///C:/fmu%20dir/resources/",
        "file://localhost/C:/fmu%20dir/resources/",
        "file://LocalHost/C:/fmu%20dir/resources/?q#f",
        "file:/C:/fmu%20dir/resources/",
        "file:C:/fmu%20dir/resources/",
        "file:///C|/fmu%20dir/resources/",
    ] {
        assert_eq!(win(uri).as_deref(), Some(r"C:\fmu dir\resources\"), "{uri}");
    }
    assert_eq!(win("file:///z:").as_deref(), Some("z:"));
    // E.3.1 (the host is the file server) and E.3.2 (a UNC path inside the path)
    for uri in [
        "file://server/share/fmu%20dir/resources/",
        "file:////server/share/fmu%20dir/resources/",
        "file://///server/share/fmu%20dir/resources/",
    ] {
        assert_eq!(
            win(uri).as_deref(),
            Some(r"\\server\share\fmu dir\resources\"),
            "{uri}"
        );
    }
    // No drive letter: a path on the current drive; "C:x" is no drive.
    assert_eq!(win("file:///dir/r/").as_deref(), Some(r"\dir\r\"));
    assert_eq!(win("file:///Cx/r").as_deref(), Some(r"\Cx\r"));
    assert!(win("file:///C:/bad%zz").is_none());
    assert!(win("http://server/share/").is_none());
    // The same URIs on a POSIX host: another host is not local.
    assert_eq!(
        file_uri_to_host_path("file:///C:/r/", false).as_deref(),
        Some("/C:/r/")
    );
    assert!(file_uri_to_host_path("file://server/share/", false).is_none());
}

#[test]
fn fmi3_discard_leaves_the_instance_in_step_mode_at_the_last_successful_time() {
    // FMI 2: fmi2Discard, then StepFailed (only Terminate, Reset or a restore).
    let mut i = started(0.5);
    assert_eq!(i.do_step(0.0, 8.0), Status::Discard);
    assert_eq!(i.state(), ModelState::StepFailed);
    // FMI 3: fmi3Discard, the instance stays in step mode where the model is, at
    // lastSuccessfulTime, and the importer may go on from there with a shorter step.
    let mut i = new();
    i.use_fmi3();
    assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    assert_eq!(i.do_step(0.0, 100.0), Status::Discard);
    assert_eq!(last_message(&i), "fmi3DoStep: step longer than 5 tau");
    assert_eq!(i.state(), ModelState::StepComplete);
    assert_eq!((i.time(), i.last_successful_time()), (50.0, 50.0));
    assert_eq!(
        i.do_step(0.0, 0.1),
        Status::Error,
        "the instance is at 50 s"
    );
    let mut i = new();
    i.use_fmi3();
    i.setup_experiment(None, 0.0, None);
    i.enter_initialization_mode();
    i.exit_initialization_mode();
    let at_start = i.snapshot().unwrap();
    assert_eq!(i.do_step(0.0, 100.0), Status::Discard);
    assert_eq!(i.do_step(50.0, 0.1), Status::Ok);
    assert_eq!(i.time(), 50.1);
    // After a discard the importer may also go back to an FMUstate and go on.
    assert_eq!(i.do_step(50.1, 100.0), Status::Discard);
    assert_eq!(i.restore(&at_start), Status::Ok);
    assert_eq!((i.state(), i.time()), (ModelState::StepComplete, 0.0));
    assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
    assert_eq!(i.time(), 0.1);
}

#[test]
fn fmi3_instance_reads_start_values_and_time_before_initialization() {
    let mut i = new();
    i.use_fmi3();
    let mut out = [0.0];
    assert_eq!(i.get(&[FMI3_TIME_VALUE_REFERENCE], &mut out), Status::Ok);
    assert_eq!(i.get(&[0], &mut out), Status::Ok, "the input's start value");
    assert_eq!(
        i.get(&[1], &mut out),
        Status::Error,
        "an output has no start value"
    );
    assert!(
        last_message(&i).starts_with("fmi3GetFloat64: "),
        "{}",
        last_message(&i)
    );
    // FMI 2 refuses Get before initialization, and has no variable `time`.
    let mut i = new();
    assert_eq!(i.get(&[0], &mut out), Status::Error);
    let mut i = started(0.5);
    assert_eq!(i.get(&[FMI3_TIME_VALUE_REFERENCE], &mut out), Status::Error);
}

#[test]
fn messages_name_the_function_of_the_instance_standard() {
    // The same refusals of an FMI 2 and an FMI 3 instance: each message starts with
    // the name of the function the importer called, in its standard.
    for (fmi3, setup, get, deserialize) in [
        (
            false,
            "fmi2SetupExperiment: ",
            "fmi2GetReal: ",
            "fmi2DeSerializeFMUstate: ",
        ),
        (
            true,
            "fmi3EnterInitializationMode: ",
            "fmi3GetFloat64: ",
            "fmi3DeserializeFMUState: ",
        ),
    ] {
        let mut i = new();
        if fmi3 {
            i.use_fmi3();
        }
        assert_eq!(i.setup_experiment(None, f64::NAN, None), Status::Error);
        assert!(last_message(&i).starts_with(setup), "{}", last_message(&i));
        let mut i = started(0.5);
        if fmi3 {
            i.use_fmi3();
        }
        assert_eq!(i.get(&[999], &mut [0.0]), Status::Error);
        assert!(last_message(&i).starts_with(get), "{}", last_message(&i));
        let mut i = started(0.5);
        if fmi3 {
            i.use_fmi3();
        }
        assert!(i.deserialize(b"not an FMUstate").is_err());
        assert!(
            last_message(&i).starts_with(deserialize),
            "{}",
            last_message(&i)
        );
    }
}
