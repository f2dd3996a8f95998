//! The BoostReference FMU: two [`Signal`]s of time behind the generic [`fmi2`]
//! layer. Outputs `p_ref` [Pa] and `speed` [rpm]; each follows a step or ramp
//! (`<name>_start`, `_end`, `_time`, `_ramp`) unless its piecewise-constant table
//! (`<name>_table`) is set. The outputs at a communication point t are the
//! schedules' values at t (no delay, no interpolation between points).

use crate::schedule::{Ramp, Signal};
use fmi_layer::units;
use fmi_layer::{
    Capabilities, Causality, Initial, Kind, Log, Model, ModelError, ModelInfo, Reader, RealRow,
    StepError, UnitDefinition, Variability, Variable, Writer,
};
use std::path::Path;

/// The two generated signals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sig {
    PRef,
    Speed,
}

/// Which part of a signal a variable reaches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// The output itself.
    Output,
    Start,
    End,
    Time,
    Ramp,
    Table,
}

/// How a variable of the table reaches the model's data.
pub type Binding = (Sig, Part);

/// Bounds and defaults of one signal.
struct SignalSpec {
    sig: Sig,
    name: &'static str,
    unit: &'static str,
    display_unit: Option<&'static str>,
    /// [min, max] of the output, its start/end values and table values.
    range: (f64, f64),
    nominal: f64,
    default: Ramp,
    what: &'static str,
}

/// Longest schedule time [s] accepted.
const T_MAX: f64 = 1e7;

const SIGNALS: [SignalSpec; 2] = [
    SignalSpec {
        sig: Sig::PRef,
        name: "p_ref",
        unit: "Pa",
        display_unit: Some("kPa"),
        range: (0.0, 2e6),
        nominal: 1e5,
        // A constant 150 kPa: a system file sets the experiment (so that a test
        // sees whether its parameters were applied).
        default: Ramp {
            start: 150e3,
            end: 150e3,
            time: 0.0,
            duration: 0.0,
        },
        what: "Boost pressure reference p_ref (for the controller's p_ref input)",
    },
    SignalSpec {
        sig: Sig::Speed,
        name: "speed",
        unit: "rpm",
        display_unit: None,
        range: (0.0, 1e4),
        nominal: 3000.0,
        default: Ramp {
            start: 2500.0,
            end: 2500.0,
            time: 0.0,
            duration: 0.0,
        },
        what: "Engine speed (for the engine's and the controller's speed inputs)",
    },
];

fn spec(sig: Sig) -> &'static SignalSpec {
    match sig {
        Sig::PRef => &SIGNALS[0],
        Sig::Speed => &SIGNALS[1],
    }
}

/// The units of the table (as the engine declares them: SI with display units).
pub const UNITS: &[UnitDefinition] = &[
    units::PASCAL,
    units::RPM,
    UnitDefinition::new("s", [0, 0, 1, 0, 0, 0, 0, 0], 1.0, &[]),
];

/// Model-level facts.
static INFO: ModelInfo = ModelInfo {
    model_name: "BoostReference",
    model_identifier: "BoostReference",
    description: "Set-point generator of a boost control experiment: boost reference p_ref and engine speed over time (step, ramp or piecewise-constant table)",
    author: "WastegateEngine developers",
    version: env!("CARGO_PKG_VERSION"),
    copyright: "WastegateEngine developers",
    license: "MIT",
    generation_tool: concat!(env!("CARGO_PKG_NAME"), " ", env!("CARGO_PKG_VERSION")),
    default_experiment: (0.0, 7.0, 1e-6, 0.01),
    capabilities: Capabilities {
        variable_step: true,
        directional_derivative: false,
    },
};

/// `<signal>_<suffix>` as a `&'static str` (the table is built from constants).
fn name(sig: Sig, part: Part) -> &'static str {
    match (sig, part) {
        (Sig::PRef, Part::Output) => "p_ref",
        (Sig::PRef, Part::Start) => "p_ref_start",
        (Sig::PRef, Part::End) => "p_ref_end",
        (Sig::PRef, Part::Time) => "p_ref_time",
        (Sig::PRef, Part::Ramp) => "p_ref_ramp",
        (Sig::PRef, Part::Table) => "p_ref_table",
        (Sig::Speed, Part::Output) => "speed",
        (Sig::Speed, Part::Start) => "speed_start",
        (Sig::Speed, Part::End) => "speed_end",
        (Sig::Speed, Part::Time) => "speed_time",
        (Sig::Speed, Part::Ramp) => "speed_ramp",
        (Sig::Speed, Part::Table) => "speed_table",
    }
}

fn description(sig: Sig, part: Part) -> &'static str {
    match (sig, part) {
        (Sig::PRef, Part::Output) => SIGNALS[0].what,
        (Sig::Speed, Part::Output) => SIGNALS[1].what,
        (Sig::PRef, Part::Start) => "p_ref before p_ref_time",
        (Sig::PRef, Part::End) => "p_ref from p_ref_time + p_ref_ramp on",
        (Sig::PRef, Part::Time) => "When p_ref starts to change from p_ref_start to p_ref_end",
        (Sig::PRef, Part::Ramp) => "Duration of the linear ramp of p_ref (0 = a step at p_ref_time)",
        (Sig::PRef, Part::Table) => "Piecewise-constant p_ref schedule \"t0 v0; t1 v1; ...\" (time in s, value in Pa, times increasing; v0 also before t0). Non-empty: replaces p_ref_start/_end/_time/_ramp",
        (Sig::Speed, Part::Start) => "speed before speed_time",
        (Sig::Speed, Part::End) => "speed from speed_time + speed_ramp on",
        (Sig::Speed, Part::Time) => "When speed starts to change from speed_start to speed_end",
        (Sig::Speed, Part::Ramp) => "Duration of the linear ramp of speed (0 = a step at speed_time)",
        (Sig::Speed, Part::Table) => "Piecewise-constant speed schedule \"t0 v0; t1 v1; ...\" (time in s, value in rpm, times increasing; v0 also before t0). Non-empty: replaces speed_start/_end/_time/_ramp",
    }
}

fn build_table() -> Vec<Variable<Binding>> {
    let mut rows = Vec::new();
    for s in &SIGNALS {
        let row = RealRow {
            name: s.name,
            unit: s.unit,
            display_unit: s.display_unit,
            min: s.range.0,
            max: s.range.1,
            nominal: s.nominal,
            description: description(s.sig, Part::Output),
        };
        rows.push(Variable::real(
            row,
            Causality::Output,
            None,
            (s.sig, Part::Output),
        ));
    }
    for s in &SIGNALS {
        let p = Causality::Parameter;
        let (sig, r) = (s.sig, s.default);
        let value_row = |part, start| {
            let row = RealRow {
                name: name(sig, part),
                unit: s.unit,
                display_unit: s.display_unit,
                min: s.range.0,
                max: s.range.1,
                nominal: s.nominal,
                description: description(sig, part),
            };
            Variable::real(row, p, Some(start), (sig, part))
        };
        let time_row = |part, start| {
            let row = RealRow {
                name: name(sig, part),
                unit: "s",
                display_unit: None,
                min: 0.0,
                max: T_MAX,
                nominal: 1.0,
                description: description(sig, part),
            };
            Variable::real(row, p, Some(start), (sig, part))
        };
        rows.push(value_row(Part::Start, r.start));
        rows.push(value_row(Part::End, r.end));
        rows.push(time_row(Part::Time, r.time));
        rows.push(time_row(Part::Ramp, r.duration));
        rows.push(Variable {
            vr: 0,
            name: name(sig, Part::Table),
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            kind: Kind::String {
                start: Some(""),
                allowed: &[],
            },
            description: description(sig, Part::Table),
            binding: (sig, Part::Table),
        });
    }
    for (i, v) in rows.iter_mut().enumerate() {
        v.vr = i as u32;
    }
    rows
}

/// The generator: two signals and the time of the last communication point.
#[derive(Clone, Debug, PartialEq)]
pub struct BoostReference {
    p_ref: Signal,
    speed: Signal,
    /// Current time [s].
    time: f64,
}

impl BoostReference {
    fn signal(&self, sig: Sig) -> &Signal {
        match sig {
            Sig::PRef => &self.p_ref,
            Sig::Speed => &self.speed,
        }
    }

    fn signal_mut(&mut self, sig: Sig) -> &mut Signal {
        match sig {
            Sig::PRef => &mut self.p_ref,
            Sig::Speed => &mut self.speed,
        }
    }

    /// The value of `sig` at time `t` [s].
    pub fn value(&self, sig: Sig, t: f64) -> f64 {
        self.signal(sig).value(t)
    }
}

impl Model for BoostReference {
    type Binding = Binding;

    /// 1: time, then per signal the ramp (start, end, time, duration) and the table text.
    const STATE_VERSION: u32 = 1;

    /// The generator ships no resources.
    const USES_RESOURCES: bool = false;

    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn documentation() -> &'static str {
        include_str!("documentation.html")
    }

    /// The outputs are functions of time only (the generator has no inputs).
    fn dependencies(_b: Binding) -> Option<Vec<&'static str>> {
        Some(vec![])
    }

    fn variables() -> Vec<Variable<Binding>> {
        build_table()
    }

    fn units() -> &'static [UnitDefinition] {
        UNITS
    }

    fn instantiate(_resources: Option<&Path>, _log: &mut dyn Log) -> Result<Self, ModelError> {
        Ok(BoostReference {
            p_ref: Signal::new(SIGNALS[0].default),
            speed: Signal::new(SIGNALS[1].default),
            time: 0.0,
        })
    }

    fn get_real(&self, (sig, part): Binding) -> f64 {
        let s = self.signal(sig);
        match part {
            Part::Output => s.value(self.time),
            Part::Start => s.ramp.start,
            Part::End => s.ramp.end,
            Part::Time => s.ramp.time,
            Part::Ramp => s.ramp.duration,
            Part::Table => f64::NAN,
        }
    }

    fn get_string(&self, (sig, part): Binding) -> String {
        match part {
            Part::Table => self.signal(sig).table_text.clone(),
            _ => String::new(),
        }
    }

    fn set_real(
        &mut self,
        (sig, part): Binding,
        v: f64,
        _log: &mut dyn Log,
    ) -> Result<(), ModelError> {
        let r = &mut self.signal_mut(sig).ramp;
        match part {
            Part::Start => r.start = v,
            Part::End => r.end = v,
            Part::Time => r.time = v,
            Part::Ramp => r.duration = v,
            Part::Output | Part::Table => {
                return Err(ModelError::not_a(name(sig, part), "a settable Real"))
            }
        }
        Ok(())
    }

    fn set_boolean(&mut self, b: Binding, _v: bool, _log: &mut dyn Log) -> Result<(), ModelError> {
        Err(ModelError::not_a(name(b.0, b.1), "a Boolean"))
    }

    fn set_string(
        &mut self,
        (sig, part): Binding,
        v: &str,
        _log: &mut dyn Log,
    ) -> Result<(), ModelError> {
        if part != Part::Table {
            return Err(ModelError::not_a(name(sig, part), "a String"));
        }
        let range = spec(sig).range;
        self.signal_mut(sig)
            .set_table(v, range)
            .map_err(|e| ModelError::InvalidValue(format!("{}: {e}", name(sig, part))))
    }

    fn initialize(&mut self, start_time: f64, _log: &mut dyn Log) -> Result<(), ModelError> {
        self.time = start_time;
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _log: &mut dyn Log) -> Result<(), StepError> {
        self.time = t + h;
        Ok(())
    }

    fn save(&self, w: &mut Writer) {
        w.f64(self.time);
        for s in [&self.p_ref, &self.speed] {
            w.f64s(&[s.ramp.start, s.ramp.end, s.ramp.time, s.ramp.duration]);
            w.str(&s.table_text);
        }
    }

    fn load(&mut self, r: &mut Reader) -> Result<(), ModelError> {
        let mut m = self.clone();
        m.time = r.f64()?;
        if !m.time.is_finite() {
            return Err(ModelError::CorruptState(format!("invalid time {}", m.time)));
        }
        for spec in &SIGNALS {
            let mut v = [0.0; 4];
            r.f64s_into(&mut v)?;
            let (lo, hi) = spec.range;
            let in_range = |x: f64| (lo..=hi).contains(&x);
            let times_ok = |x: f64| (0.0..=T_MAX).contains(&x);
            if !(in_range(v[0]) && in_range(v[1]) && times_ok(v[2]) && times_ok(v[3])) {
                return Err(ModelError::CorruptState(format!(
                    "invalid {} schedule {v:?}",
                    spec.name
                )));
            }
            let s = m.signal_mut(spec.sig);
            s.ramp = Ramp {
                start: v[0],
                end: v[1],
                time: v[2],
                duration: v[3],
            };
            s.set_table(&r.string()?, spec.range)
                .map_err(|e| ModelError::CorruptState(format!("{}_table: {e}", spec.name)))?;
        }
        *self = m;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_layer::instance::{Instance, Logger, Sink};
    use fmi_layer::variables::validate_table;
    use fmi_layer::Status;

    struct Quiet;
    impl Log for Quiet {
        fn log(&mut self, _: Status, _: &str) {}
    }

    fn vr(n: &str) -> u32 {
        build_table().iter().find(|v| v.name == n).unwrap().vr
    }

    #[test]
    fn table_is_consistent() {
        validate_table(&BoostReference::variables(), UNITS).unwrap();
        assert_eq!(vr("p_ref"), 0);
        assert_eq!(vr("speed"), 1);
    }

    #[test]
    fn checked_in_model_description_is_current() {
        let checked_in = include_str!("../../../modelDescription/BoostReference.xml");
        assert!(
            checked_in == fmi_layer::model_description::<BoostReference>(),
            "modelDescription/BoostReference.xml is stale: run \
             `cargo run --release -p build-fmu -- --update-model-description`"
        );
    }

    fn instance() -> Instance<BoostReference> {
        let logger = Logger::new(Sink::Capture(Vec::new()), "ref", true);
        match Instance::<BoostReference>::new(logger, None, None, None) {
            Ok(i) => i,
            Err(_) => panic!("instantiate"),
        }
    }

    fn outputs(i: &mut Instance<BoostReference>) -> [f64; 2] {
        let mut out = [0.0; 2];
        assert_eq!(i.get(&[0, 1], &mut out), Status::Ok);
        out
    }

    #[test]
    fn default_is_150_kpa_at_2500_rpm_and_a_step_is_seen_at_its_communication_point() {
        let mut i = instance();
        assert_eq!(i.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(outputs(&mut i), [150e3, 2500.0]);
        let set = [vr("p_ref_end"), vr("p_ref_time")];
        assert_eq!(i.set(&set, &[180e3, 1.0]), Status::Ok);
        assert_eq!(outputs(&mut i), [150e3, 2500.0]);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        let mut t = 0.0;
        for k in 1..=200 {
            assert_eq!(i.do_step(t, 0.01), Status::Ok);
            t += 0.01;
            let [p, n] = outputs(&mut i);
            assert_eq!(n, 2500.0);
            assert_eq!(p, if k < 100 { 150e3 } else { 180e3 }, "k = {k}, t = {t}");
        }
    }

    #[test]
    fn parameters_and_a_table_set_the_schedule_and_a_bad_table_is_an_error() {
        let mut i = instance();
        assert_eq!(i.setup_experiment(None, 0.5, None), Status::Ok);
        let set = [
            vr("speed_start"),
            vr("speed_end"),
            vr("speed_time"),
            vr("speed_ramp"),
        ];
        assert_eq!(i.set(&set, &[3000.0, 4000.0, 1.0, 2.0]), Status::Ok);
        let bad = i.set(&[vr("p_ref_table")], &["0 1; 1".to_string()]);
        assert_eq!(bad, Status::Error);
        let mut i = instance();
        assert_eq!(i.setup_experiment(None, 0.5, None), Status::Ok);
        assert_eq!(i.set(&set, &[3000.0, 4000.0, 1.0, 2.0]), Status::Ok);
        let table = "0 160e3; 1.25 175e3".to_string();
        assert_eq!(
            i.set(&[vr("p_ref_table")], std::slice::from_ref(&table)),
            Status::Ok
        );
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
        assert_eq!(outputs(&mut i), [160e3, 3000.0], "at the start time 0.5 s");
        assert_eq!(i.do_step(0.5, 0.75), Status::Ok);
        assert_eq!(outputs(&mut i), [175e3, 3000.0 + 1000.0 * 0.125]);
        assert_eq!(i.do_step(1.25, 2.0), Status::Ok);
        assert_eq!(outputs(&mut i), [175e3, 4000.0]);
        let mut got = vec![String::new()];
        assert_eq!(i.get(&[vr("p_ref_table")], &mut got), Status::Ok);
        assert_eq!(got, vec![table]);
    }

    #[test]
    fn save_and_load_round_trip_and_a_bad_state_changes_nothing() {
        let mut m = BoostReference::instantiate(None, &mut Quiet).unwrap();
        m.set_string((Sig::Speed, Part::Table), "0 2000; 3 4500", &mut Quiet)
            .unwrap();
        m.set_real((Sig::PRef, Part::End), 180e3, &mut Quiet)
            .unwrap();
        m.set_real((Sig::PRef, Part::Time), 1.0, &mut Quiet)
            .unwrap();
        m.set_real((Sig::PRef, Part::Ramp), 0.5, &mut Quiet)
            .unwrap();
        m.do_step(0.0, 1.2, &mut Quiet).unwrap();
        let mut w = Writer::new();
        m.save(&mut w);
        let bytes = w.into_bytes();
        let mut fresh = BoostReference::instantiate(None, &mut Quiet).unwrap();
        fresh.load(&mut Reader::new(&bytes)).unwrap();
        assert_eq!(fresh, m);
        assert!((fresh.value(Sig::PRef, 1.2) - 162e3).abs() < 1e-6);
        // A value out of range in the state is refused and leaves the model as it was.
        let mut bad = m.clone();
        bad.p_ref.ramp.end = 5e6;
        let mut w = Writer::new();
        bad.save(&mut w);
        let bytes = w.into_bytes();
        let before = fresh.clone();
        let e = fresh.load(&mut Reader::new(&bytes)).unwrap_err();
        assert!(e.to_string().contains("p_ref schedule"), "{e}");
        assert_eq!(fresh, before);
    }
}
