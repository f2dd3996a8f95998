//! The controller's tables: one JSON file (schema `boost-controller/4`, its layout in
//! the rows at the end of this file and in docs/controller.md), written by
//! `python -m validation calibrate`.
//!
//! Pressures in the file are in kPa, duty cycles in %, speeds in rpm, times in s
//! (the unit is in every key's name). Every field is declared once, in the
//! [`table!`] rows at the end of this file: its key, unit and allowed range. Adding
//! a field is adding one row there (and the key to the JSON files).
//!
//! Reading ([`Tables::from_json`]): the `schema` key must be [`SCHEMA`]; `source`
//! (free-form provenance) is skipped; everything else is deserialized by serde with
//! unknown keys refused. A key that is missing or of the wrong type is named with
//! its path (`schedule.zeta[1]`). Then [`Tables::validate`]: every number inside its
//! field's range (the error names the field, the value and the range), and the rules
//! across fields: lengths, strictly increasing speeds, u_min < u_max,
//! p_low ≤ p_high, and the eq. 8 gains at every schedule speed within ±[`GAIN_MAX`].
//!
//! Why the ranges are enough: with every field inside its range and the FMU's
//! inputs inside theirs (p_ref, p_ac in 0–2000 kPa, speed 0–10⁴ rpm), every output
//! of the controller is finite and inside its declared range: r_c =
//! min(max(p_ref, lo + margin_low), hi − margin_high) lies in [0, 1000] kPa
//! (pressures in 50–1000 kPa, margins ≤ 50 kPa) and r_f is a weighted mean of past
//! r_c; u_ff and the seat duty lie in [0, 100] %; the gains within ±[`GAIN_MAX`];
//! the integrator and derivative states are held within
//! ±[`crate::controller::FEEDBACK_STATE_LIMIT_PCT`], so |u_fb| is at most GAIN_MAX
//! times 2000 kPa plus twice that limit (the model's tests check the declared output
//! ranges against these bounds).

use crate::imc::imc_gains;
use fmi_layer::readable;
use serde::Deserialize;
use serde_json::Value;

/// The layout this reader understands (`"schema"` of the file).
pub const SCHEMA: &str = "boost-controller/4";

/// Most reference-filter stages accepted (the state carries one value per stage).
pub const MAX_REF_FILTER_STAGES: usize = 16;

/// Allowed sample times [s]: the tables' `Ts_s` and the FMU's `Ts` parameter.
pub const TS_RANGE: (f64, f64) = (1e-4, 1.0);

/// Engine speeds [rpm]: the schedule's and the feedforward's speeds, and the FMU's
/// speed input.
pub const SPEED_RANGE_RPM: (f64, f64) = (0.0, 1e4);

/// Largest eq. 8 gain at a schedule speed: K_p [%/kPa], K_i [%/(kPa s)] and K_d
/// [% s/kPa] each at most this. 100 %/kPa moves the duty over its whole range for
/// 1 kPa of error (the shipped gains are below 8).
pub const GAIN_MAX: f64 = 100.0;

/// A field's numbers as the tables hold them: a number, a list, or rows.
pub trait Field {
    /// Every number of the field with its index ("" for a number, "[i]", "[i][k]").
    fn values(&self) -> Vec<(String, f64)>;
    /// Why the JSON value `v` cannot be this field (called `name`), if it cannot.
    fn json_error(v: &Value, name: &str) -> Option<String>;
}

fn number_error(v: &Value, name: &str) -> Option<String> {
    (!v.is_number()).then(|| format!("{name} = {v}: must be a number"))
}

fn list_error(v: &Value, name: &str, item: fn(&Value, &str) -> Option<String>) -> Option<String> {
    match v.as_array() {
        None => Some(format!("{name}: must be an array")),
        Some(xs) => xs
            .iter()
            .enumerate()
            .find_map(|(i, x)| item(x, &format!("{name}[{i}]"))),
    }
}

impl Field for f64 {
    fn values(&self) -> Vec<(String, f64)> {
        vec![(String::new(), *self)]
    }
    fn json_error(v: &Value, name: &str) -> Option<String> {
        number_error(v, name)
    }
}

impl Field for usize {
    fn values(&self) -> Vec<(String, f64)> {
        vec![(String::new(), *self as f64)]
    }
    fn json_error(v: &Value, name: &str) -> Option<String> {
        v.as_u64()
            .is_none()
            .then(|| format!("{name} = {v}: must be a whole number"))
    }
}

impl Field for Vec<f64> {
    fn values(&self) -> Vec<(String, f64)> {
        self.iter()
            .enumerate()
            .map(|(i, &x)| (format!("[{i}]"), x))
            .collect()
    }
    fn json_error(v: &Value, name: &str) -> Option<String> {
        list_error(v, name, number_error)
    }
}

impl Field for Vec<Vec<f64>> {
    fn values(&self) -> Vec<(String, f64)> {
        self.iter()
            .enumerate()
            .flat_map(|(i, row)| {
                row.iter()
                    .enumerate()
                    .map(move |(k, &x)| (format!("[{i}][{k}]"), x))
            })
            .collect()
    }
    fn json_error(v: &Value, name: &str) -> Option<String> {
        list_error(v, name, |row, n| list_error(row, n, number_error))
    }
}

/// One field of a table: its JSON key, unit and allowed range (every number of the
/// field inside it, inclusive), and how to reach its numbers.
pub struct FieldSpec<T> {
    /// JSON key.
    pub key: &'static str,
    /// Unit ("1" for none).
    pub unit: &'static str,
    /// Smallest allowed value.
    pub min: f64,
    /// Largest allowed value.
    pub max: f64,
    /// The field's numbers with their indices.
    pub values: fn(&T) -> Vec<(String, f64)>,
    /// Why a JSON value cannot be the field.
    pub json_error: fn(&Value, &str) -> Option<String>,
}

impl<T> FieldSpec<T> {
    /// `Ok` if every number of the field in `t` is inside the range; else the error
    /// names the field (after `prefix`), the value and the range.
    pub fn check(&self, t: &T, prefix: &str) -> Result<(), String> {
        for (index, x) in (self.values)(t) {
            if !(x >= self.min && x <= self.max) {
                let unit = match self.unit {
                    "1" => String::new(),
                    u => format!(" {u}"),
                };
                return Err(format!(
                    "{prefix}{}{index} = {}{unit} outside its allowed range [{}, {}]",
                    self.key,
                    readable(x),
                    readable(self.min),
                    readable(self.max)
                ));
            }
        }
        Ok(())
    }
}

/// Declares a table struct (serde, unknown keys refused) and its [`FieldSpec`]s from
/// one row per field: `field [as "JSON key"]: type, "unit", [min, max];`, then the
/// nested tables (`nested { key: Type; }`, checked with the key as the prefix).
macro_rules! table {
    (
        $(#[$sa:meta])*
        $name:ident {
            $(
                $(#[$fa:meta])*
                $field:ident $(as $key:literal)? : $ty:ty, $unit:literal, [$min:expr, $max:expr];
            )*
        }
        $( nested { $( $(#[$na:meta])* $nf:ident : $nty:ident; )* } )?
    ) => {
        $(#[$sa])*
        #[derive(Clone, Debug, PartialEq, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            $( $(#[$fa])* $(#[serde(rename = $key)])? pub $field: $ty, )*
            $($( $(#[$na])* pub $nf: $nty, )*)?
        }

        impl $name {
            /// Every field with a range, in file order.
            pub const FIELDS: &'static [FieldSpec<$name>] = &[ $(
                FieldSpec {
                    key: table!(@key $field $($key)?),
                    unit: $unit,
                    min: $min as f64,
                    max: $max as f64,
                    values: |t| Field::values(&t.$field),
                    json_error: <$ty as Field>::json_error,
                },
            )* ];

            /// Every number of this table and its nested ones inside its range.
            fn check_ranges(&self, prefix: &str) -> Result<(), String> {
                for f in Self::FIELDS {
                    f.check(self, prefix)?;
                }
                $($( self.$nf.check_ranges(&format!("{prefix}{}.", stringify!($nf)))?; )*)?
                Ok(())
            }

            /// The first key of `v` that is missing or of the wrong type, named.
            fn json_error(v: &Value, prefix: &str) -> Option<String> {
                for f in Self::FIELDS {
                    let name = format!("{prefix}{}", f.key);
                    let Some(x) = v.get(f.key) else {
                        return Some(format!("key {name} missing"));
                    };
                    if let Some(e) = (f.json_error)(x, &name) {
                        return Some(e);
                    }
                }
                $($(
                    let name = format!("{prefix}{}", stringify!($nf));
                    match v.get(stringify!($nf)) {
                        None => return Some(format!("key {name} missing")),
                        Some(x) if !x.is_object() => {
                            return Some(format!("{name} = {x}: must be an object"))
                        }
                        Some(x) => {
                            if let Some(e) = $nty::json_error(x, &format!("{name}.")) {
                                return Some(e);
                            }
                        }
                    }
                )*)?
                None
            }
        }
    };
    (@key $field:ident) => { stringify!($field) };
    (@key $field:ident $key:literal) => { $key };
}

fn increasing(xs: &[f64], name: &str) -> Result<(), String> {
    if xs.is_empty() {
        return Err(format!("{name}: at least one speed required"));
    }
    match xs.windows(2).position(|w| w[1] <= w[0]) {
        Some(i) => Err(format!(
            "{name}[{}] = {}: must be strictly increasing (after {})",
            i + 1,
            xs[i + 1],
            xs[i]
        )),
        None => Ok(()),
    }
}

/// Rows of a feedforward-shaped table: one per speed, all `len` long (≥ 2).
fn row_shape(rows: &[Vec<f64>], m: usize, len: usize, key: &str) -> Result<(), String> {
    if rows.len() != m {
        return Err(format!(
            "feedforward.{key}: {} rows for {m} feedforward.speeds_rpm",
            rows.len()
        ));
    }
    if len < 2 {
        return Err(format!(
            "feedforward.{key}[0]: a row needs at least 2 duty cycles"
        ));
    }
    if let Some(i) = rows.iter().position(|r| r.len() != len) {
        return Err(format!(
            "feedforward.{key}[{i}]: {} duty cycles, feedforward.u_pct[0] has {len}",
            rows[i].len()
        ));
    }
    Ok(())
}

fn same_length(xs: &[f64], n: usize, name: &str, of: &str) -> Result<(), String> {
    if xs.len() != n {
        return Err(format!("{name}: {} values for {n} {of}", xs.len()));
    }
    Ok(())
}

impl Tables {
    /// Parse and validate the JSON text of a tables file.
    pub fn from_json(text: &str) -> Result<Tables, String> {
        let v: Value = serde_json::from_str(text).map_err(|e| format!("not valid JSON: {e}"))?;
        Tables::from_value(v)
    }

    /// Read and validate a parsed tables file (see the module documentation).
    pub fn from_value(mut v: Value) -> Result<Tables, String> {
        let Some(map) = v.as_object_mut() else {
            return Err("the file must hold a JSON object".into());
        };
        match map.remove("schema") {
            Some(Value::String(s)) if s == SCHEMA => {}
            other => {
                return Err(format!(
                    "key schema = {}: expected \"{SCHEMA}\"",
                    other.map_or("missing".to_string(), |s| s.to_string())
                ))
            }
        }
        map.remove("source");
        let t = match Tables::deserialize(&v) {
            Ok(t) => t,
            Err(e) => return Err(Tables::json_error(&v, "").unwrap_or_else(|| e.to_string())),
        };
        t.validate()?;
        Ok(t)
    }

    /// Every number inside its field's range, and the rules across fields (lengths,
    /// order, u_min < u_max, p_low ≤ p_high, the gains), naming the offending key.
    pub fn validate(&self) -> Result<(), String> {
        self.check_ranges("")?;
        if self.u_min_pct >= self.u_max_pct {
            return Err(format!(
                "u_min_pct = {} must be below u_max_pct = {}",
                self.u_min_pct, self.u_max_pct
            ));
        }
        let s = &self.schedule;
        increasing(&s.speeds_rpm, "schedule.speeds_rpm")?;
        let n = s.speeds_rpm.len();
        for (xs, key) in [
            (&s.k_kpa_per_pct, "K_kpa_per_pct"),
            (&s.zeta, "zeta"),
            (&s.t_s, "T_s"),
            (&s.lambda_s, "lambda_s"),
            (&s.integral_factor, "integral_factor"),
            (&s.tau_ref_s, "tau_ref_s"),
        ] {
            same_length(xs, n, &format!("schedule.{key}"), "schedule.speeds_rpm")?;
        }
        for j in 0..n {
            let (k, zeta, t, lambda) = (s.k_kpa_per_pct[j], s.zeta[j], s.t_s[j], s.lambda_s[j]);
            let (kp, ki, kd) = imc_gains(k, zeta, t, lambda);
            let ki = s.integral_factor[j] * ki;
            if let Some((name, g)) = [("Kp", kp), ("Ki", ki), ("Kd", kd)]
                .into_iter()
                .find(|&(_, g)| g.is_nan() || g.abs() > GAIN_MAX)
            {
                return Err(format!(
                    "schedule at {} rpm (index {j}): K_kpa_per_pct = {}, zeta = {}, T_s = {}, \
                     lambda_s = {}, integral_factor = {} give the eq. 8 gain {name} = {}, outside \
                     [-{GAIN_MAX}, {GAIN_MAX}] (a larger lambda_s or K_kpa_per_pct lowers it)",
                    s.speeds_rpm[j],
                    readable(k),
                    readable(zeta),
                    readable(t),
                    readable(lambda),
                    readable(s.integral_factor[j]),
                    readable(g)
                ));
            }
        }
        let f = &self.feedforward;
        increasing(&f.speeds_rpm, "feedforward.speeds_rpm")?;
        let m = f.speeds_rpm.len();
        for (xs, key) in [(&f.p_low_kpa, "p_low_kpa"), (&f.p_high_kpa, "p_high_kpa")] {
            same_length(
                xs,
                m,
                &format!("feedforward.{key}"),
                "feedforward.speeds_rpm",
            )?;
        }
        if let Some(i) = (0..m).find(|&i| f.p_low_kpa[i] > f.p_high_kpa[i]) {
            return Err(format!(
                "feedforward.p_low_kpa[{i}] = {} above feedforward.p_high_kpa[{i}] = {}: \
                 the boost at the end of the u_wg authority is the higher one",
                f.p_low_kpa[i], f.p_high_kpa[i]
            ));
        }
        let len = f.u_pct.first().map_or(0, Vec::len);
        row_shape(&f.u_pct, m, len, "u_pct")?;
        row_shape(&f.u_shut_pct, m, len, "u_shut_pct")?;
        Ok(())
    }
}

table! {
    /// Everything the controller reads from the file.
    Tables {
        /// Design sample time Ts [s] (the default of the FMU's `Ts`).
        ts_s as "Ts_s": f64, "s", [TS_RANGE.0, TS_RANGE.1];
        /// Derivative low-pass corner ω_d [rad/s].
        omega_d_rad_s: f64, "rad/s", [0.1, 1e4];
        /// Lower output limit of u_wg [%].
        u_min_pct: f64, "%", [0, 100];
        /// Upper output limit of u_wg [%] (above `u_min_pct`).
        u_max_pct: f64, "%", [0, 100];
        /// The reference is clamped to [lo + low, hi − high] [kPa].
        ref_margin_low_kpa: f64, "kPa", [0, 50];
        /// See `ref_margin_low_kpa` [kPa].
        ref_margin_high_kpa: f64, "kPa", [0, 50];
        /// Number of cascaded first-order reference-filter stages.
        ref_filter_stages: usize, "1", [1, MAX_REF_FILTER_STAGES];
        /// The integrator is frozen while |r_c − r_f| exceeds it [kPa].
        freeze_band_kpa: f64, "kPa", [0, 1000];
        /// The integrator's input error is clipped to ± this [kPa].
        integrator_clip_kpa: f64, "kPa", [0, 1000];
        /// Time constant of the lagged command u_lag [s] (the actuator's eq. 6 T).
        actuator_lag_s: f64, "s", [0, 100];
        /// Time constant τ_m of the measurement filter on p_ac [s] (0 = none).
        meas_filter_tau_s: f64, "s", [0, 10];
        /// Approach horizon h_a [s]: the command is capped at the seat duty while the
        /// boost would pass the target within h_a at its current rate (0 = never).
        approach_horizon_s: f64, "s", [0, 10];
    }
    nested {
        /// The gain schedule.
        schedule: Schedule;
        /// The feedforward map.
        feedforward: Feedforward;
    }
}

table! {
    /// The gain schedule: the eq. 7 model and the tuning per speed.
    Schedule {
        /// Strictly increasing speeds N_j [rpm].
        speeds_rpm: Vec<f64>, "rpm", [SPEED_RANGE_RPM.0, SPEED_RANGE_RPM.1];
        /// Static gain K_j of eq. 7 [kPa/%].
        k_kpa_per_pct as "K_kpa_per_pct": Vec<f64>, "kPa/%", [1e-3, 1e3];
        /// Damping ζ_j of eq. 7 [-].
        zeta: Vec<f64>, "1", [0.01, 100];
        /// Time constant T_j of eq. 7 [s].
        t_s as "T_s": Vec<f64>, "s", [1e-3, 100];
        /// IMC closed-loop time constant λ_j [s].
        lambda_s: Vec<f64>, "s", [1e-3, 100];
        /// Factor g_j on eq. 8's integral gain, K_i = g_j/(λ_j K_j) (1 = eq. 8).
        integral_factor: Vec<f64>, "1", [0.1, 10];
        /// Time constant of each reference-filter stage [s].
        tau_ref_s: Vec<f64>, "s", [0, 100];
    }
}

table! {
    /// The feedforward map in normalised pressure.
    Feedforward {
        /// Strictly increasing speeds [rpm].
        speeds_rpm: Vec<f64>, "rpm", [SPEED_RANGE_RPM.0, SPEED_RANGE_RPM.1];
        /// Steady boost at the start of the u_wg authority per speed [kPa].
        p_low_kpa: Vec<f64>, "kPa", [50, 1000];
        /// Steady boost at the end of the u_wg authority per speed [kPa].
        p_high_kpa: Vec<f64>, "kPa", [50, 1000];
        /// One row of M duty cycles [%] per speed, at s_k = k/(M-1) of [p_low, p_high].
        u_pct: Vec<Vec<f64>>, "%", [0, 100];
        /// The seat duty [%] at the same points: the duty that just holds the wastegate
        /// on its seat when the boost is p_low + s_k (p_high − p_low).
        u_shut_pct: Vec<Vec<f64>>, "%", [0, 100];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHIPPED: &str = include_str!("../resources/controller-baseline.json");

    fn edited(f: impl FnOnce(&mut Value)) -> Result<Tables, String> {
        let mut v: Value = serde_json::from_str(SHIPPED).unwrap();
        f(&mut v);
        Tables::from_value(v)
    }

    #[test]
    fn shipped_tables_are_valid() {
        let t = Tables::from_json(SHIPPED).unwrap();
        assert!(t.ts_s > 0.0 && t.ref_filter_stages >= 1);
        assert_eq!(t.feedforward.u_pct.len(), t.feedforward.speeds_rpm.len());
    }

    /// An edit of the shipped file and the key its error must name.
    type Case = (Box<dyn FnOnce(&mut Value)>, &'static str);

    #[test]
    fn errors_name_the_key() {
        let cases: Vec<Case> = vec![
            (
                Box::new(|v| v["schema"] = "boost-controller/0".into()),
                "schema",
            ),
            (
                Box::new(|v| {
                    v.as_object_mut().unwrap().remove("freeze_band_kpa");
                }),
                "freeze_band_kpa missing",
            ),
            (Box::new(|v| v["Ts_s"] = (-0.01).into()), "Ts_s = -0.01 s"),
            (
                Box::new(|v| v["ref_filter_stages"] = 0.into()),
                "ref_filter_stages = 0 outside its allowed range [1, 16]",
            ),
            (
                Box::new(|v| v["ref_filter_stages"] = 2.5.into()),
                "ref_filter_stages = 2.5: must be a whole number",
            ),
            (Box::new(|v| v["u_min_pct"] = 100.0.into()), "u_min_pct"),
            (
                Box::new(|v| v["schedule"]["lambda_s"][3] = (-1.0).into()),
                "schedule.lambda_s[3]",
            ),
            (
                Box::new(|v| v["schedule"]["zeta"][1] = "x".into()),
                "schedule.zeta[1] = \"x\": must be a number",
            ),
            (
                Box::new(|v| {
                    v["schedule"]["T_s"].as_array_mut().unwrap().pop();
                }),
                "schedule.T_s",
            ),
            (
                Box::new(|v| v["schedule"]["speeds_rpm"][2] = 0.0.into()),
                "schedule.speeds_rpm[2]",
            ),
            (
                Box::new(|v| {
                    v["feedforward"]["u_pct"][4].as_array_mut().unwrap().pop();
                }),
                "feedforward.u_pct[4]",
            ),
            (
                Box::new(|v| v["feedforward"]["u_pct"][2][1] = Value::Null),
                "feedforward.u_pct[2][1]",
            ),
            (
                Box::new(|v| {
                    v["feedforward"]
                        .as_object_mut()
                        .unwrap()
                        .remove("p_high_kpa");
                }),
                "feedforward.p_high_kpa missing",
            ),
            (
                Box::new(|v| v["feedforward"] = 3.into()),
                "feedforward = 3: must be an object",
            ),
            (
                Box::new(|v| {
                    v["feedforward"]["u_shut_pct"].as_array_mut().unwrap().pop();
                }),
                "feedforward.u_shut_pct: 24 rows",
            ),
            (
                Box::new(|v| {
                    v["feedforward"]["u_shut_pct"][7]
                        .as_array_mut()
                        .unwrap()
                        .push(1.0.into());
                }),
                "feedforward.u_shut_pct[7]",
            ),
            (
                Box::new(|v| v["feedforward"]["u_shut_pct"][0][0] = f64::NAN.into()),
                "feedforward.u_shut_pct[0][0]",
            ),
            (
                Box::new(|v| {
                    v.as_object_mut().unwrap().remove("actuator_lag_s");
                }),
                "actuator_lag_s missing",
            ),
            (
                Box::new(|v| v["feedforward"]["p_low_kpa"][3] = 400.0.into()),
                "feedforward.p_low_kpa[3] = 400 above feedforward.p_high_kpa[3]",
            ),
            (
                Box::new(|v| v["schedule"]["lambda_s"][0] = 0.002.into()),
                "schedule at 2000 rpm (index 0)",
            ),
        ];
        for (edit, key) in cases {
            let e = edited(edit).unwrap_err();
            assert!(e.contains(key), "{key}: {e}");
        }
        assert!(Tables::from_json("{ nope").unwrap_err().contains("JSON"));
        assert!(Tables::from_json("[1]").unwrap_err().contains("object"));
        // JSON has no inf or NaN: a number out of f64's range is malformed JSON.
        let inf = SHIPPED.replacen("\"Ts_s\": 0.01", "\"Ts_s\": 1e999", 1);
        assert_ne!(inf, SHIPPED);
        assert!(Tables::from_json(&inf).unwrap_err().contains("JSON"));
    }

    #[test]
    fn unknown_keys_are_refused_at_every_level() {
        for edit in [
            (|v: &mut Value| v["Ts"] = 0.01.into()) as fn(&mut Value),
            |v| v["schedule"]["K"] = Value::Array(vec![]),
            |v| v["feedforward"]["comment"] = "x".into(),
        ] {
            let e = edited(edit).unwrap_err();
            assert!(e.contains("unknown field"), "{e}");
        }
        // `source` is free-form provenance, and may be left out.
        assert!(edited(|v| v["source"] = 3.into()).is_ok());
        assert!(edited(|v| {
            v.as_object_mut().unwrap().remove("source");
        })
        .is_ok());
    }

    /// The rows of issue 22's table: each value is refused at read, and the error
    /// names the field, the value and the range.
    #[test]
    fn the_hostile_values_of_issue_22_are_refused_with_field_value_and_range() {
        let cases: &[(&[&str], f64, &str)] = &[
            (
                &["ref_margin_high_kpa"],
                1e308,
                "ref_margin_high_kpa = 1e308 kPa outside its allowed range [0, 50]",
            ),
            (
                &["schedule", "zeta", "0"],
                1e308,
                "schedule.zeta[0] = 1e308 outside its allowed range [0.01, 100]",
            ),
            (
                &["schedule", "T_s", "0"],
                1e308,
                "schedule.T_s[0] = 1e308 s outside its allowed range [0.001, 100]",
            ),
            (
                &["feedforward", "p_high_kpa", "0"],
                -1e308,
                "feedforward.p_high_kpa[0] = -1e308 kPa outside its allowed range [50, 1000]",
            ),
            (
                &["omega_d_rad_s"],
                5e-324,
                "omega_d_rad_s = 5e-324 rad/s outside its allowed range [0.1, 10000]",
            ),
            (
                &["schedule", "K_kpa_per_pct", "0"],
                5e-324,
                "schedule.K_kpa_per_pct[0] = 5e-324 kPa/% outside its allowed range [0.001, 1000]",
            ),
            (
                &["schedule", "lambda_s", "0"],
                5e-324,
                "schedule.lambda_s[0] = 5e-324 s outside its allowed range [0.001, 100]",
            ),
            (
                &["u_max_pct"],
                1e308,
                "u_max_pct = 1e308 % outside its allowed range [0, 100]",
            ),
            (
                &["u_min_pct"],
                -1e308,
                "u_min_pct = -1e308 % outside its allowed range [0, 100]",
            ),
            (
                &["feedforward", "p_high_kpa", "0"],
                5e-324,
                "feedforward.p_high_kpa[0] = 5e-324 kPa outside its allowed range [50, 1000]",
            ),
            (
                &["freeze_band_kpa"],
                1e308,
                "freeze_band_kpa = 1e308 kPa outside its allowed range [0, 1000]",
            ),
            (
                &["omega_d_rad_s"],
                1e308,
                "omega_d_rad_s = 1e308 rad/s outside its allowed range [0.1, 10000]",
            ),
        ];
        for &(path, x, message) in cases {
            let e = edited(|v| {
                let mut at = v;
                for key in path {
                    at = match key.parse::<usize>() {
                        Ok(i) => &mut at[i],
                        Err(_) => &mut at[*key],
                    };
                }
                *at = x.into();
            })
            .unwrap_err();
            assert_eq!(e, message);
        }
    }

    #[test]
    fn every_field_has_a_range_inside_which_the_shipped_values_lie() {
        let t = Tables::from_json(SHIPPED).unwrap();
        let all = Tables::FIELDS.len() + Schedule::FIELDS.len() + Feedforward::FIELDS.len();
        // Every key of the shipped file (less schema and source) has a row.
        let v: Value = serde_json::from_str(SHIPPED).unwrap();
        let keys = |x: &Value| x.as_object().unwrap().len();
        assert_eq!(
            keys(&v) - 4 + keys(&v["schedule"]) + keys(&v["feedforward"]),
            all
        );
        for f in Tables::FIELDS {
            assert!(f.min < f.max && f.check(&t, "").is_ok(), "{}", f.key);
        }
        for f in Schedule::FIELDS {
            assert!(
                f.min < f.max && f.check(&t.schedule, "").is_ok(),
                "{}",
                f.key
            );
        }
        for f in Feedforward::FIELDS {
            assert!(
                f.min < f.max && f.check(&t.feedforward, "").is_ok(),
                "{}",
                f.key
            );
        }
    }
}
