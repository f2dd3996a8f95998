//! The controller's tables: one JSON file (schema `boost-controller/3`), shared with
//! the Python controller of `validation/` (`validation/controller.py` documents the
//! layout and writes it with `python -m validation calibrate`).
//!
//! Pressures in the file are in kPa, duty cycles in %, speeds in rpm, times in s
//! (the unit is in every key's name). Reading checks every key and names the first
//! one that is missing, of the wrong type, non-finite or inconsistent.

use serde_json::Value;

/// The layout this reader understands (`"schema"` of the file).
pub const SCHEMA: &str = "boost-controller/3";

/// Most reference-filter stages accepted (the state carries one value per stage).
pub const MAX_REF_FILTER_STAGES: usize = 16;

/// The gain schedule: the eq. 7 model and the tuning per speed.
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    /// Strictly increasing speeds N_j [rpm].
    pub speeds_rpm: Vec<f64>,
    /// Static gain K_j of eq. 7 [kPa/%] (> 0).
    pub k_kpa_per_pct: Vec<f64>,
    /// Damping ζ_j of eq. 7 [-] (> 0).
    pub zeta: Vec<f64>,
    /// Time constant T_j of eq. 7 [s] (> 0).
    pub t_s: Vec<f64>,
    /// IMC closed-loop time constant λ_j [s] (> 0).
    pub lambda_s: Vec<f64>,
    /// Factor g_j on eq. 8's integral gain, K_i = g_j/(λ_j K_j) [-] (> 0; 1 = eq. 8).
    pub integral_factor: Vec<f64>,
    /// Time constant of each reference-filter stage [s] (≥ 0).
    pub tau_ref_s: Vec<f64>,
}

/// The feedforward map in normalised pressure.
#[derive(Clone, Debug, PartialEq)]
pub struct Feedforward {
    /// Strictly increasing speeds [rpm].
    pub speeds_rpm: Vec<f64>,
    /// Steady boost at the start of the u_wg authority per speed [kPa].
    pub p_low_kpa: Vec<f64>,
    /// Steady boost at the end of the u_wg authority per speed [kPa].
    pub p_high_kpa: Vec<f64>,
    /// One row of M duty cycles [%] per speed, at s_k = k/(M-1) of [p_low, p_high].
    pub u_pct: Vec<Vec<f64>>,
    /// The seat duty [%] at the same points: the duty that just holds the wastegate
    /// on its seat when the boost is p_low + s_k (p_high − p_low).
    pub u_shut_pct: Vec<Vec<f64>>,
}

/// Everything the controller reads from the file.
#[derive(Clone, Debug, PartialEq)]
pub struct Tables {
    /// Design sample time Ts [s].
    pub ts_s: f64,
    /// Derivative low-pass corner ω_d [rad/s].
    pub omega_d_rad_s: f64,
    /// Output limits of u_wg [%].
    pub u_min_pct: f64,
    pub u_max_pct: f64,
    /// The reference is clamped to [lo + low, hi - high] [kPa].
    pub ref_margin_low_kpa: f64,
    pub ref_margin_high_kpa: f64,
    /// Number of cascaded first-order reference-filter stages (≥ 1).
    pub ref_filter_stages: usize,
    /// The integrator is frozen while |r_c - r_f| exceeds it [kPa].
    pub freeze_band_kpa: f64,
    /// The integrator's input error is clipped to ± this [kPa].
    pub integrator_clip_kpa: f64,
    /// Time constant of the lagged command u_lag [s] (the actuator's eq. 6 T; ≥ 0).
    pub actuator_lag_s: f64,
    /// Time constant τ_m of the measurement filter on p_ac [s] (≥ 0, 0 = none).
    pub meas_filter_tau_s: f64,
    pub schedule: Schedule,
    pub feedforward: Feedforward,
}

fn get<'a>(v: &'a Value, path: &str, key: &str) -> Result<&'a Value, String> {
    v.get(key).ok_or_else(|| format!("key {path}{key} missing"))
}

fn number(v: &Value, path: &str) -> Result<f64, String> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        _ => Err(format!("{path} = {v}: must be a finite number")),
    }
}

fn num_key(v: &Value, path: &str, key: &str) -> Result<f64, String> {
    number(get(v, path, key)?, &format!("{path}{key}"))
}

fn array<'a>(v: &'a Value, name: &str) -> Result<&'a Vec<Value>, String> {
    v.as_array()
        .ok_or_else(|| format!("{name}: must be an array"))
}

fn numbers(v: &Value, path: &str, key: &str) -> Result<Vec<f64>, String> {
    let name = format!("{path}{key}");
    array(get(v, path, key)?, &name)?
        .iter()
        .enumerate()
        .map(|(i, x)| number(x, &format!("{name}[{i}]")))
        .collect()
}

/// Check every value of `xs` (called `name`) with `ok`, naming the first failure.
fn each(xs: &[f64], name: &str, what: &str, ok: impl Fn(f64) -> bool) -> Result<(), String> {
    match xs.iter().position(|&x| !ok(x)) {
        Some(i) => Err(format!("{name}[{i}] = {}: must be {what}", xs[i])),
        None => Ok(()),
    }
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

/// The rows of `f[key]`: arrays of finite numbers (lengths checked by `validate`).
fn rows(f: &Value, key: &str) -> Result<Vec<Vec<f64>>, String> {
    let top = format!("feedforward.{key}");
    array(get(f, "feedforward.", key)?, &top)?
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let name = format!("{top}[{i}]");
            array(row, &name)?
                .iter()
                .enumerate()
                .map(|(k, x)| number(x, &format!("{name}[{k}]")))
                .collect::<Result<Vec<f64>, String>>()
        })
        .collect()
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
        Tables::from_value(&v)
    }

    /// Read and validate a parsed tables file.
    pub fn from_value(v: &Value) -> Result<Tables, String> {
        if !v.is_object() {
            return Err("the file must hold a JSON object".into());
        }
        match v.get("schema").and_then(Value::as_str) {
            Some(SCHEMA) => {}
            other => {
                return Err(format!(
                    "key schema = {}: expected \"{SCHEMA}\"",
                    other.map_or("missing or not a string".to_string(), |s| format!("{s:?}"))
                ))
            }
        }
        let stages_v = get(v, "", "ref_filter_stages")?;
        let stages = stages_v
            .as_u64()
            .filter(|n| (1..=MAX_REF_FILTER_STAGES as u64).contains(n))
            .ok_or_else(|| {
                format!(
                    "ref_filter_stages = {stages_v}: must be an integer in 1..={MAX_REF_FILTER_STAGES}"
                )
            })? as usize;
        let s = get(v, "", "schedule")?;
        let sp = "schedule.";
        let schedule = Schedule {
            speeds_rpm: numbers(s, sp, "speeds_rpm")?,
            k_kpa_per_pct: numbers(s, sp, "K_kpa_per_pct")?,
            zeta: numbers(s, sp, "zeta")?,
            t_s: numbers(s, sp, "T_s")?,
            lambda_s: numbers(s, sp, "lambda_s")?,
            integral_factor: numbers(s, sp, "integral_factor")?,
            tau_ref_s: numbers(s, sp, "tau_ref_s")?,
        };
        let f = get(v, "", "feedforward")?;
        let fp = "feedforward.";
        let feedforward = Feedforward {
            u_pct: rows(f, "u_pct")?,
            u_shut_pct: rows(f, "u_shut_pct")?,
            speeds_rpm: numbers(f, fp, "speeds_rpm")?,
            p_low_kpa: numbers(f, fp, "p_low_kpa")?,
            p_high_kpa: numbers(f, fp, "p_high_kpa")?,
        };
        let t = Tables {
            ts_s: num_key(v, "", "Ts_s")?,
            omega_d_rad_s: num_key(v, "", "omega_d_rad_s")?,
            u_min_pct: num_key(v, "", "u_min_pct")?,
            u_max_pct: num_key(v, "", "u_max_pct")?,
            ref_margin_low_kpa: num_key(v, "", "ref_margin_low_kpa")?,
            ref_margin_high_kpa: num_key(v, "", "ref_margin_high_kpa")?,
            ref_filter_stages: stages,
            freeze_band_kpa: num_key(v, "", "freeze_band_kpa")?,
            integrator_clip_kpa: num_key(v, "", "integrator_clip_kpa")?,
            actuator_lag_s: num_key(v, "", "actuator_lag_s")?,
            meas_filter_tau_s: num_key(v, "", "meas_filter_tau_s")?,
            schedule,
            feedforward,
        };
        t.validate()?;
        Ok(t)
    }

    /// The consistency rules (lengths, order, signs), naming the offending key.
    pub fn validate(&self) -> Result<(), String> {
        let pos = |x: f64| x > 0.0;
        let nonneg = |x: f64| x >= 0.0;
        each(&[self.ts_s], "Ts_s", "> 0", pos)?;
        each(&[self.omega_d_rad_s], "omega_d_rad_s", "> 0", pos)?;
        if self.u_min_pct >= self.u_max_pct {
            return Err(format!(
                "u_min_pct = {} must be below u_max_pct = {}",
                self.u_min_pct, self.u_max_pct
            ));
        }
        each(
            &[self.ref_margin_low_kpa],
            "ref_margin_low_kpa",
            ">= 0",
            nonneg,
        )?;
        each(
            &[self.ref_margin_high_kpa],
            "ref_margin_high_kpa",
            ">= 0",
            nonneg,
        )?;
        each(&[self.freeze_band_kpa], "freeze_band_kpa", ">= 0", nonneg)?;
        each(
            &[self.integrator_clip_kpa],
            "integrator_clip_kpa",
            ">= 0",
            nonneg,
        )?;
        each(&[self.actuator_lag_s], "actuator_lag_s", ">= 0", nonneg)?;
        each(
            &[self.meas_filter_tau_s],
            "meas_filter_tau_s",
            ">= 0",
            nonneg,
        )?;
        let s = &self.schedule;
        increasing(&s.speeds_rpm, "schedule.speeds_rpm")?;
        let n = s.speeds_rpm.len();
        for (xs, key, what, ok) in [
            (
                &s.k_kpa_per_pct,
                "K_kpa_per_pct",
                "> 0",
                &pos as &dyn Fn(f64) -> bool,
            ),
            (&s.zeta, "zeta", "> 0", &pos),
            (&s.t_s, "T_s", "> 0", &pos),
            (&s.lambda_s, "lambda_s", "> 0", &pos),
            (&s.integral_factor, "integral_factor", "> 0", &pos),
            (&s.tau_ref_s, "tau_ref_s", ">= 0", &nonneg),
        ] {
            let name = format!("schedule.{key}");
            same_length(xs, n, &name, "schedule.speeds_rpm")?;
            each(xs, &name, what, ok)?;
        }
        let f = &self.feedforward;
        increasing(&f.speeds_rpm, "feedforward.speeds_rpm")?;
        let m = f.speeds_rpm.len();
        same_length(
            &f.p_low_kpa,
            m,
            "feedforward.p_low_kpa",
            "feedforward.speeds_rpm",
        )?;
        same_length(
            &f.p_high_kpa,
            m,
            "feedforward.p_high_kpa",
            "feedforward.speeds_rpm",
        )?;
        let len = f.u_pct.first().map_or(0, Vec::len);
        row_shape(&f.u_pct, m, len, "u_pct")?;
        row_shape(&f.u_shut_pct, m, len, "u_shut_pct")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHIPPED: &str = include_str!("../resources/controller-baseline.json");

    fn edited(f: impl FnOnce(&mut Value)) -> Result<Tables, String> {
        let mut v: Value = serde_json::from_str(SHIPPED).unwrap();
        f(&mut v);
        Tables::from_value(&v)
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
            (Box::new(|v| v["Ts_s"] = (-0.01).into()), "Ts_s"),
            (
                Box::new(|v| v["ref_filter_stages"] = 0.into()),
                "ref_filter_stages",
            ),
            (
                Box::new(|v| v["ref_filter_stages"] = 2.5.into()),
                "ref_filter_stages",
            ),
            (Box::new(|v| v["u_min_pct"] = 100.0.into()), "u_min_pct"),
            (
                Box::new(|v| v["schedule"]["lambda_s"][3] = (-1.0).into()),
                "schedule.lambda_s[3]",
            ),
            (
                Box::new(|v| v["schedule"]["zeta"][1] = "x".into()),
                "schedule.zeta[1]",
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
                "feedforward.u_pct missing",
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
                Box::new(|v| v["actuator_lag_s"] = (-0.1).into()),
                "actuator_lag_s",
            ),
            (
                Box::new(|v| {
                    v.as_object_mut().unwrap().remove("actuator_lag_s");
                }),
                "actuator_lag_s missing",
            ),
        ];
        for (edit, key) in cases {
            let e = edited(edit).unwrap_err();
            assert!(e.contains(key), "{key}: {e}");
        }
        assert!(Tables::from_json("{ nope").unwrap_err().contains("JSON"));
        assert!(Tables::from_json("[1]").unwrap_err().contains("object"));
    }
}
