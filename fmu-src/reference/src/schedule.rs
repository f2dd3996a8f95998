//! A set-point signal of time: a step or ramp between two values, or a
//! piecewise-constant table.
//!
//! Event times are matched with a tolerance ([`EVENT_RTOL`]): a master that
//! accumulates its communication points in floating point (10 × 0.1 s =
//! 0.9999999999999999 s) still sees a step at 1 s at the communication point
//! it means as 1 s.

/// Relative tolerance of an event time (scaled by max(1 s, |t_event|)): time t has
/// reached the event at t_e when t ≥ t_e − EVENT_RTOL·max(1 s, |t_e|).
pub const EVENT_RTOL: f64 = 1e-9;

/// Whether time `t` [s] has reached the event at `event` [s].
pub fn reached(t: f64, event: f64) -> bool {
    t >= event - EVENT_RTOL * event.abs().max(1.0)
}

/// `start` until `time`, then a linear ramp to `end` over `duration` [s]
/// (`duration` = 0: a step at `time`), then `end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ramp {
    pub start: f64,
    pub end: f64,
    /// When the change begins [s].
    pub time: f64,
    /// Duration of the ramp [s], ≥ 0.
    pub duration: f64,
}

impl Ramp {
    /// The value at time `t` [s].
    pub fn value(&self, t: f64) -> f64 {
        if reached(t, self.time + self.duration) {
            self.end
        } else if self.duration <= 0.0 || !reached(t, self.time) {
            self.start
        } else {
            let s = ((t - self.time) / self.duration).clamp(0.0, 1.0);
            self.start + (self.end - self.start) * s
        }
    }
}

/// Piecewise-constant table: value v_i from t_i on (t_0 < t_1 < …), v_0 before t_0.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    points: Vec<(f64, f64)>,
}

impl Table {
    /// Parse `"t0 v0; t1 v1; …"` (time [s] and value separated by white space,
    /// entries by `;`). Times must be finite and strictly increasing, values finite
    /// and inside `[min, max]`. Empty text (or only white space) is no table.
    pub fn parse(text: &str, (min, max): (f64, f64)) -> Result<Option<Table>, String> {
        if text.trim().is_empty() {
            return Ok(None);
        }
        let mut points: Vec<(f64, f64)> = Vec::new();
        for (i, entry) in text.split(';').enumerate() {
            let ctx = |m: &str| format!("entry {} {:?}: {m}", i + 1, entry.trim());
            let fields: Vec<&str> = entry.split_whitespace().collect();
            let [t, v] = fields[..] else {
                return Err(ctx("expected \"<time s> <value>\""));
            };
            let num = |s: &str| -> Result<f64, String> {
                match s.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x),
                    _ => Err(ctx(&format!("{s:?} is not a finite number"))),
                }
            };
            let (t, v) = (num(t)?, num(v)?);
            if let Some(&(t_prev, _)) = points.last() {
                if t <= t_prev {
                    return Err(ctx(&format!(
                        "time {t} s is not after the previous entry's {t_prev} s"
                    )));
                }
            }
            if !(min..=max).contains(&v) {
                return Err(ctx(&format!("value {v} outside [{min}, {max}]")));
            }
            points.push((t, v));
        }
        Ok(Some(Table { points }))
    }

    /// The value at time `t` [s].
    pub fn value(&self, t: f64) -> f64 {
        self.points
            .iter()
            .rev()
            .find(|(ti, _)| reached(t, *ti))
            .or(self.points.first())
            .map_or(f64::NAN, |p| p.1)
    }

    /// The (time, value) points.
    pub fn points(&self) -> &[(f64, f64)] {
        &self.points
    }
}

/// One output of the generator: the ramp, replaced by the table when there is one.
#[derive(Clone, Debug, PartialEq)]
pub struct Signal {
    pub ramp: Ramp,
    /// The table's text as the user set it ("" = none).
    pub table_text: String,
    pub table: Option<Table>,
}

impl Signal {
    /// A signal following `ramp`, without a table.
    pub fn new(ramp: Ramp) -> Signal {
        Signal {
            ramp,
            table_text: String::new(),
            table: None,
        }
    }

    /// Set the table from its text (see [`Table::parse`]); on error the signal is
    /// unchanged.
    pub fn set_table(&mut self, text: &str, range: (f64, f64)) -> Result<(), String> {
        self.table = Table::parse(text, range)?;
        self.table_text = text.to_string();
        Ok(())
    }

    /// The value at time `t` [s].
    pub fn value(&self, t: f64) -> f64 {
        match &self.table {
            Some(table) => table.value(t),
            None => self.ramp.value(t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STEP: Ramp = Ramp {
        start: 150e3,
        end: 180e3,
        time: 1.0,
        duration: 0.0,
    };

    #[test]
    fn a_step_is_reached_at_an_accumulated_communication_point() {
        let t: f64 = (0..10).map(|_| 0.1).sum();
        assert!(t < 1.0, "the sum is {t:e}, below 1 s");
        assert_eq!(STEP.value(t), 180e3);
        assert_eq!(STEP.value(0.99), 150e3);
        assert_eq!(STEP.value(0.0), 150e3);
        assert_eq!(STEP.value(1e6), 180e3);
        // 1e-6 s before the step is before it.
        assert_eq!(STEP.value(1.0 - 1e-6), 150e3);
    }

    #[test]
    fn a_ramp_is_linear_between_its_ends() {
        let r = Ramp {
            duration: 2.0,
            ..STEP
        };
        assert_eq!(r.value(0.5), 150e3);
        assert_eq!(r.value(1.0), 150e3);
        assert!((r.value(2.0) - 165e3).abs() < 1e-6);
        assert!((r.value(2.5) - 172.5e3).abs() < 1e-6);
        assert_eq!(r.value(3.0), 180e3);
        assert_eq!(r.value(4.0), 180e3);
    }

    #[test]
    fn a_table_holds_each_value_from_its_time_on() {
        let t = Table::parse(" 2 150e3; 3 180000 ;5 170e3", (0.0, 2e6))
            .unwrap()
            .unwrap();
        assert_eq!(t.points(), &[(2.0, 150e3), (3.0, 180e3), (5.0, 170e3)]);
        assert_eq!(
            t.value(0.0),
            150e3,
            "before the first time: the first value"
        );
        assert_eq!(t.value(2.5), 150e3);
        assert_eq!(t.value(3.0 - 1e-12), 180e3);
        assert_eq!(t.value(4.99), 180e3);
        assert_eq!(t.value(7.0), 170e3);
        assert_eq!(Table::parse("  ", (0.0, 1.0)).unwrap(), None);
    }

    #[test]
    fn a_bad_table_is_refused_with_the_entry_named() {
        let range = (0.0, 2e6);
        for (text, want) in [
            ("0 150e3; 1", "entry 2 \"1\": expected"),
            ("0 150e3; 1 2 3", "entry 2"),
            ("0 150e3;", "entry 2 \"\": expected"),
            ("0 abc", "\"abc\" is not a finite number"),
            ("NaN 1", "\"NaN\" is not a finite number"),
            ("0 inf", "not a finite number"),
            ("1 1; 1 2", "time 1 s is not after the previous entry's 1 s"),
            ("2 1; 1 2", "not after"),
            ("0 -5", "value -5 outside [0, 2000000]"),
        ] {
            let e = Table::parse(text, range).unwrap_err();
            assert!(e.contains(want), "{text:?}: {e}");
        }
    }

    #[test]
    fn a_table_replaces_the_ramp_and_a_bad_one_changes_nothing() {
        let mut s = Signal::new(STEP);
        s.set_table("0 100e3; 4 120e3", (0.0, 2e6)).unwrap();
        assert_eq!(s.value(1.5), 100e3);
        assert_eq!(s.value(4.0), 120e3);
        assert!(s.set_table("0 1; x", (0.0, 2e6)).is_err());
        assert_eq!(s.table_text, "0 100e3; 4 120e3");
        assert_eq!(s.value(4.0), 120e3);
        s.set_table("", (0.0, 2e6)).unwrap();
        assert_eq!(s.value(1.5), 180e3, "back to the step");
    }
}
