//! Plant parameters, SI units throughout, each declared once in the table at the end
//! of this file: its field (with the documentation), unit, allowed range and, for the
//! parameters an FMU importer can set, its FMI name, display unit, nominal value and
//! description. Values live in the parameter files (`resources/baseline.json`, the
//! [`Default`], and `resources/big_turbo.json`).
//!
//! Exceptions to SI, each stated at the field: actuator positions and duty cycles are
//! in % (as in the paper), the throttle angle map is in degrees and %, the turbine flow
//! constant `k1_t` is in kg·K^0.5/(s·kPa) and the C_ηvol polynomial takes p̃ in kPa
//! (both as fitted in [V]); these conversions happen inside the component functions.
//! Actuator pressures are in Pa (k in %/Pa, p0 in Pa).
//!
//! Ranges: every value inside its range gives a working model (the tests initialize
//! the plant at each parameter's minimum and maximum with the others at the baseline).
//! Pairs that must be ordered (u_min < u_max, η_min ≤ η_max, the p0 ramp, the
//! envelope, the C_ηvol clamp) have disjoint ranges, so the ranges alone keep them
//! ordered; the one check across parameters is that the throttle area (E13) is not
//! negative anywhere in 0–100 % ([`Parameters::validate`]).

use super::scalar::Scalar;
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

/// 100 %: full opening of the throttle and the wastegate, full duty cycle.
pub const FULL_PERCENT: f64 = 100.0;

/// Pa per kPa, for the equations fitted in kPa ((E15), (E22)).
pub const PA_PER_KPA: f64 = 1000.0;

/// The baseline parameter set as shipped: the [`Default`].
pub const BASELINE_JSON: &str = include_str!("../../resources/baseline.json");
/// The bigger-turbo set (baseline with a bigger compressor wheel D_c, turbine flow
/// constant k1_t and inertia J_tc).
pub const BIG_TURBO_JSON: &str = include_str!("../../resources/big_turbo.json");

/// How an FMU importer sees a Real parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FmiReal {
    /// Variable name in the model description.
    pub name: &'static str,
    /// Display unit (declared in the model's unit table), if any.
    pub display_unit: Option<&'static str>,
    /// Nominal value (order of magnitude).
    pub nominal: f64,
    /// Description in the model description.
    pub description: &'static str,
}

/// What the parameter table of docs/model.md says of a parameter besides its key,
/// unit, range and values (see [`super::parameter_table`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamDoc {
    /// The section (one table) it is listed in.
    pub section: &'static str,
    /// Symbol and meaning.
    pub meaning: &'static str,
    /// Where its value comes from: the source tags of docs/model.md §1.1, with notes.
    pub source: &'static str,
}

/// One Real parameter: JSON key (= field name), unit, allowed range, FMI view, and
/// the accessors of its field.
#[derive(Clone, Copy, Debug)]
pub struct RealSpec {
    /// JSON key and field name.
    pub key: &'static str,
    /// Unit (FMI unit name for the parameters an importer sees).
    pub unit: &'static str,
    /// Smallest allowed value (inclusive).
    pub min: f64,
    /// Largest allowed value (inclusive).
    pub max: f64,
    /// The FMI variable, if an importer can set it.
    pub fmi: Option<FmiReal>,
    /// Its row of the parameter table in docs/model.md.
    pub doc: ParamDoc,
    /// Read the field.
    pub get: fn(&Parameters) -> f64,
    /// Write the field.
    pub set: fn(&mut Parameters, f64),
}

impl RealSpec {
    /// `Ok` if `v` is finite and within [min, max]; else the message names the key,
    /// the value and the range.
    pub fn check(&self, v: f64) -> Result<(), String> {
        if v >= self.min && v <= self.max {
            Ok(())
        } else {
            Err(format!(
                "parameter `{}` = {} {} outside its allowed range [{}, {}]",
                self.key,
                readable(v),
                self.unit,
                readable(self.min),
                readable(self.max)
            ))
        }
    }
}

pub use fmi_layer::readable;

/// One Boolean parameter (a model switch).
#[derive(Clone, Copy, Debug)]
pub struct SwitchSpec {
    /// JSON key and field name.
    pub key: &'static str,
    /// FMI variable name.
    pub fmi_name: &'static str,
    /// Description in the model description.
    pub description: &'static str,
    /// Its row of the parameter table in docs/model.md.
    pub doc: ParamDoc,
    /// Read the field.
    pub get: fn(&Parameters) -> bool,
    /// Write the field.
    pub set: fn(&mut Parameters, bool),
}

/// Declares [`Parameters`], [`REALS`] and [`SWITCHES`] from one row per parameter,
/// grouped in sections (the sections of the table in docs/model.md §6.2). A row:
/// `field: "unit", [min, max], "symbol, meaning", "source"` and, for the parameters an
/// importer can set, `fmi(name, display unit, nominal, description)`; the field's
/// documentation is made of the meaning, unit and source.
macro_rules! parameters {
    (
        real { $( $rsec:literal { $(
            $rf:ident : $ru:literal, [$rmin:expr, $rmax:expr], $rmean:literal, $rsrc:literal
            $(, fmi($rn:literal, $rd:expr, $rnom:expr, $rdesc:literal))? ;
        )* } )* }
        switch { $( $ssec:literal { $(
            $sf:ident, $smean:literal, $ssrc:literal, fmi($sn:literal, $sdesc:literal);
        )* } )* }
    ) => {
        /// All plant parameters: a flat struct whose JSON keys are the field names.
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct Parameters {
            $( $(
                #[doc = concat!($rmean, " [", $ru, "]; source: ", $rsrc, ".")]
                pub $rf: f64,
            )* )*
            $( $(
                #[doc = concat!($smean, "; source: ", $ssrc, ".")]
                pub $sf: bool,
            )* )*
        }

        /// Every Real parameter, in field order.
        pub const REALS: &[RealSpec] = &[ $( $(
            RealSpec {
                key: stringify!($rf),
                unit: $ru,
                min: $rmin,
                max: $rmax,
                fmi: parameters!(@fmi $($rn, $rd, $rnom, $rdesc)?),
                doc: ParamDoc { section: $rsec, meaning: $rmean, source: $rsrc },
                get: |p| p.$rf,
                set: |p, v| p.$rf = v,
            },
        )* )* ];

        /// Every Boolean parameter, in field order.
        pub const SWITCHES: &[SwitchSpec] = &[ $( $(
            SwitchSpec {
                key: stringify!($sf),
                fmi_name: $sn,
                description: $sdesc,
                doc: ParamDoc { section: $ssec, meaning: $smean, source: $ssrc },
                get: |p| p.$sf,
                set: |p, v| p.$sf = v,
            },
        )* )* ];
    };
    (@fmi) => { None };
    (@fmi $n:literal, $d:expr, $nom:expr, $desc:literal) => {
        Some(FmiReal { name: $n, display_unit: $d, nominal: $nom, description: $desc })
    };
}

impl Default for Parameters {
    /// The baseline set (`resources/baseline.json`).
    fn default() -> Self {
        static BASELINE: OnceLock<Parameters> = OnceLock::new();
        BASELINE
            .get_or_init(|| Parameters::from_json(BASELINE_JSON).expect("baseline.json is valid"))
            .clone()
    }
}

impl Parameters {
    /// The bigger-turbo set (parsed from `big_turbo.json`).
    pub fn big_turbo() -> Parameters {
        Parameters::from_json(BIG_TURBO_JSON).expect("big_turbo.json is valid")
    }

    /// The Real parameter `key`, if there is one.
    pub fn real_spec(key: &str) -> Option<&'static RealSpec> {
        REALS.iter().find(|s| s.key == key)
    }

    /// Parse a complete parameter set from JSON. Every key must be present with the
    /// right type; the error names the offending key (malformed JSON gives serde's
    /// message with line and column). Values are not range-checked here: call
    /// [`Parameters::validate`].
    pub fn from_json(text: &str) -> Result<Parameters, String> {
        use serde_json::Value;
        let value: Value =
            serde_json::from_str(text).map_err(|e| format!("malformed parameter JSON: {e}"))?;
        let Value::Object(map) = &value else {
            return Err("parameter JSON must be an object".to_string());
        };
        let is_real = |k: &str| REALS.iter().any(|s| s.key == k);
        let is_switch = |k: &str| SWITCHES.iter().any(|s| s.key == k);
        if let Some(key) = map.keys().find(|k| !is_real(k) && !is_switch(k)) {
            return Err(format!("unknown parameter key `{key}`"));
        }
        let keys = REALS.iter().map(|s| (s.key, true));
        for (key, real) in keys.chain(SWITCHES.iter().map(|s| (s.key, false))) {
            let Some(given) = map.get(key) else {
                return Err(format!("missing parameter key `{key}`"));
            };
            if real && !given.is_number() {
                return Err(format!("parameter `{key}` must be a number, got {given}"));
            }
            if !real && !given.is_boolean() {
                return Err(format!("parameter `{key}` must be a boolean, got {given}"));
            }
        }
        serde_json::from_value(value).map_err(|e| format!("invalid parameter JSON: {e}"))
    }

    /// Check every Real parameter against its range (the error names the key, the
    /// value and the range) and that the throttle area (E13) is nowhere negative
    /// between 0 and 100 % and positive at 100 %.
    pub fn validate(&self) -> Result<(), String> {
        for s in REALS {
            s.check((s.get)(self))?;
        }
        // A(θ) is a parabola in θ and θ is affine in α: its minimum over [0, 100] %
        // is at an end or at the vertex.
        let area = |alpha: f64| throttle_area(self, alpha);
        let mut alphas = vec![0.0, FULL_PERCENT];
        if self.a2 > 0.0 {
            let theta_vertex = (-self.a1 / (2.0 * self.a2)).to_degrees();
            let alpha_vertex = (theta_vertex - self.theta_offset) / self.theta_gain;
            if alpha_vertex > 0.0 && alpha_vertex < FULL_PERCENT {
                alphas.push(alpha_vertex);
            }
        }
        for alpha in alphas {
            let a = area(alpha);
            if a < 0.0 || (alpha == FULL_PERCENT && a <= 0.0) {
                return Err(format!(
                    "the throttle area a0 + a1*theta + a2*theta^2 is {a:e} m2 at {alpha:.1} % \
                     opening; it must be >= 0 over 0-100 % and > 0 at 100 % \
                     (check a0, a1, a2, theta_gain, theta_offset)"
                ));
            }
        }
        Ok(())
    }
}

/// The throttle's plate angle θ = (gain·α + offset)·π/180 [rad], α [%] (E13: 0.86 and
/// 4 deg). The throttle's area map lives here, below [`super::throttle`], because
/// [`Parameters::validate`] checks it.
pub fn throttle_angle<S: Scalar>(par: &Parameters, alpha: S) -> S {
    // as f64::to_radians
    (alpha * par.theta_gain + par.theta_offset) * (std::f64::consts::PI / 180.0)
}

/// The throttle's effective area A_th = a0 + a1·θ + a2·θ² [m²] (E13).
pub fn throttle_area<S: Scalar>(par: &Parameters, alpha: S) -> S {
    let th = throttle_angle(par, alpha);
    th * par.a1 + par.a0 + th * par.a2 * th
}

parameters! {
    real {
        "Ambient and gases" {
            p_amb: "Pa", [5e4, 1.2e5],
                "ambient pressure p_amb",
                "[V]",
                fmi("p_amb", Some("kPa"), 1e5, "Ambient pressure p_amb");
            t_amb: "K", [230.0, 330.0],
                "ambient temperature T_amb (also sets T_cool)",
                "[V]",
                fmi("T_amb", Some("degC"), 300.0, "Ambient temperature T_amb (also the intercooler coolant temperature)");
            r_a: "J/(kg.K)", [250.0, 320.0],
                "gas constant of air R_a",
                "[V][G]";
            cp_a: "J/(kg.K)", [900.0, 1200.0],
                "c_p,a of air",
                "[V][G]";
            gamma_a: "1", [1.2, 1.67],
                "γ_a of air",
                "[V][G]";
            r_e: "J/(kg.K)", [250.0, 320.0],
                "gas constant of exhaust R_e",
                "[V][G]";
            cp_e: "J/(kg.K)", [1000.0, 1500.0],
                "c_p,e of exhaust",
                "[V][G]";
            gamma_e: "1", [1.2, 1.67],
                "γ_e of exhaust",
                "[V][G]";
            q_hv: "J/kg", [2e7, 6e7],
                "fuel lower heating value q_HV",
                "[V][G]";
            afs: "1", [5.0, 20.0],
                "stoichiometric air/fuel ratio AFs",
                "[E] standard gasoline; [V] 14.0, [G] 15.1, [T] 15.0 (D15)";
            lambda: "1", [0.7, 1.5],
                "air/fuel equivalence ratio λ",
                "interface default",
                fmi("lambda", None, 1.0, "Air/fuel equivalence ratio lambda");
        }

        "Control volumes (E4)" {
            v_af: "m3", [5e-4, 0.1],
                "V_af, after the air filter",
                "[V] ([G] 10e-3)",
                fmi("V_af", None, 1e-2, "Volume after the air filter V_af");
            v_c: "m3", [5e-4, 0.1],
                "V_c, compressor outlet",
                "[V] ([G] 5e-3)",
                fmi("V_c", None, 1e-2, "Volume after the compressor V_c");
            v_ic: "m3", [5e-4, 0.1],
                "V_ic, intercooler outlet",
                "[V] ([G] 5e-3; [T] 10e-3 for c + ic)",
                fmi("V_ic", None, 1e-2, "Volume after the intercooler V_ic");
            v_im: "m3", [5e-4, 0.1],
                "V_im, intake manifold",
                "[V][G] ([T] 2e-3)",
                fmi("V_im", None, 1e-3, "Intake manifold volume V_im");
            v_em: "m3", [5e-4, 0.1],
                "V_em, exhaust manifold",
                "[V] ([G] 2.5e-3, [T] 2e-3)",
                fmi("V_em", None, 1e-3, "Exhaust manifold volume V_em");
            v_es: "m3", [1e-3, 0.2],
                "V_es, exhaust system",
                "[V][G] ([T] 10e-3)",
                fmi("V_es", None, 1e-2, "Exhaust system volume V_es");
        }

        "Incompressible restrictions (E3, E5, E11, E28)" {
            h_af: "1/(m2.s2.K)", [1e7, 2e9],
                "air filter resistance H_af (as used in E3, without R)",
                "[V] ([G] 2e8); Δp_af ≈ 8.4 kPa at 0.135 kg/s";
            p_lin_af: "Pa", [100.0, 1e4],
                "air filter linearisation Δp, p_lin,af",
                "[V] ([G] 2000)";
            h_ic: "1/(m2.s2.K)", [1e7, 2e9],
                "intercooler resistance H_ic (as H_af)",
                "[V] ([G] 4e8)";
            p_lin_ic: "Pa", [10.0, 1e4],
                "p_lin,ic",
                "[V] ([G] 500)";
            h_es: "1/(m2.s2.K)", [1e7, 2e9],
                "exhaust system resistance H_es (as H_af)",
                "[V] ([G] 3e8)";
            p_lin_es: "Pa", [10.0, 1e4],
                "p_lin,es",
                "[V] ([G] 300)";
        }

        "Compressor (E6–E10)" {
            d_c: "m", [0.02, 0.08],
                "wheel diameter D_c",
                "[V]; big_turbo [E] base × 1.15",
                fmi("D_c", None, 0.04, "Compressor wheel diameter D_c");
            k1_c: "1", [0.05, 2.0],
                "ellipse constant K1 (Ψ_max = 1/sqrt(K1) = 1.769)",
                "[V]";
            k2_c: "1", [1.0, 100.0],
                "ellipse constant K2 (Φ_max = 1/sqrt(K2) = 0.2347)",
                "[V]";
            w_fix: "kg/s", [0.01, 2.0],
                "choke-side flow W_fix",
                "[V] `fix_gain`";
            pi_c_choke: "1", [0.1, 0.9],
                "Π_c below which W_c = W_fix (E8)",
                "[V]";
            eta_c_max: "1", [0.5, 0.95],
                "maximum efficiency η_c,max",
                "[V]";
            w_opt: "kg/s", [0.01, 1.0],
                "corrected flow at the optimum W_opt",
                "[V]";
            pi_opt: "1", [1.1, 5.0],
                "pressure ratio at the optimum Π_opt",
                "[V]";
            q11: "s2/kg2", [0.0, 1000.0],
                "efficiency form Q11",
                "[V]";
            q12: "s/kg", [-100.0, 100.0],
                "efficiency form Q12",
                "[V]";
            q22: "1", [0.0, 100.0],
                "efficiency form Q22",
                "[V]";
            eta_c_min: "1", [0.05, 0.5],
                "minimum efficiency η_c,min",
                "[V][G]";
            p_std: "Pa", [9e4, 1.1e5],
                "standard pressure of the corrected flow",
                "[V]";
            t_std: "K", [250.0, 320.0],
                "standard temperature of the corrected flow",
                "[V]";
        }

        "Intercooler (E12)" {
            eps_ic: "1", [0.0, 1.0],
                "effectiveness ε_ic",
                "[G]";
            dt_cool: "K", [-50.0, 100.0],
                "coolant offset T_cool − T_amb",
                "[G] (T_cool = T_amb)";
        }

        "Throttle (E13)" {
            a0: "m2", [0.0, 1e-4],
                "area polynomial a0",
                "[V]";
            a1: "m2/rad", [-1.5e-4, 1e-3],
                "area polynomial a1",
                "[V]";
            a2: "m2/rad2", [2.5e-4, 1e-2],
                "area polynomial a2",
                "[V]";
            theta_gain: "deg/%", [0.5, 0.9],
                "plate angle per % opening (θ = gain·α + offset)",
                "[V]";
            theta_offset: "deg", [0.0, 10.0],
                "plate angle at α = 0",
                "[V]";
            pi_lin_th: "1", [0.9, 0.999],
                "linearisation ratio Π_lin,th (E1)",
                "[V] ([G] 0.9, [M] 0.97)";
        }

        "Cylinders (E14–E16, E19)" {
            v_d: "m3", [5e-4, 8e-3],
                "displacement V_D",
                "[V] (2.0 L class)";
            n_cyl: "1", [1.0, 16.0],
                "number of cylinders (documentation; the MVEM uses V_D only)",
                "[V]";
            r_c: "1", [6.0, 16.0],
                "compression ratio r_c",
                "[V]";
            bore: "m", [0.05, 0.15],
                "bore B",
                "[V]";
            stroke: "m", [0.05, 0.15],
                "stroke S",
                "[V]";
            c4: "1/kPa4", [-5e-9, 5e-9],
                "C_ηvol coefficient (p̃ in kPa)",
                "[V]";
            c3: "1/kPa3", [-3e-6, 3e-6],
                "C_ηvol coefficient",
                "[V]";
            c2: "1/kPa2", [-5e-4, 5e-4],
                "C_ηvol coefficient",
                "[V]";
            c1: "1/kPa", [-0.03, 0.03],
                "C_ηvol coefficient",
                "[V]";
            c0: "1", [0.0, 2.0],
                "C_ηvol coefficient (C = 0.81/0.89/0.95/0.97 at 50/100/180/200 kPa)",
                "[V]";
            p_eta_vol_min: "Pa", [1e3, 5e4],
                "lower clamp of p̃",
                "[V]";
            p_eta_vol_max: "Pa", [1e5, 1e6],
                "upper clamp of p̃",
                "[E] (D7)";
        }

        "Torque (E17–E19)" {
            eta_otto: "1", [0.3, 0.75],
                "Otto efficiency η_otto = 1 − r_c^−0.35",
                "[V]";
            eta_ig_ch: "1", [0.3, 1.0],
                "indicated-efficiency factor η_ig,ch",
                "[V]";
            c_ign2: "1", [0.0, 10.0],
                "ignition efficiency coefficient",
                "[V]";
            c_ign3: "1", [0.0, 10.0],
                "ignition efficiency coefficient",
                "[V]";
            dtheta: "deg", [-40.0, 10.0],
                "spark advance from MBT Δθ (E18; 0 = MBT, negative = retard)",
                "MBT (D9)",
                fmi("dtheta", None, 10.0, "Spark advance from MBT (0 = MBT; negative = retard), eq. E18");
            pi_bl: "1", [0.5, 5.0],
                "boundary-lubrication factor Π_bl",
                "[V] ([T] 1.85)";
            xi_aux: "1", [0.0, 2.0],
                "auxiliary friction scaling ξ_aux",
                "[V]";
            fmep_c0: "bar", [0.0, 2.0],
                "constant of the FMEP bracket",
                "[V]";
            fmep_c1: "bar/(m/s)^1.8", [0.0, 0.05],
                "piston-speed coefficient of the FMEP bracket",
                "[V]";
            fmep_sp_exp: "1", [1.0, 3.0],
                "piston-speed exponent of the FMEP bracket",
                "[V]";
            fmep_c_bmep: "1", [0.0, 0.1],
                "BMEP coefficient of the FMEP bracket",
                "[V]";
            fmep_bore_ref: "m", [0.05, 0.15],
                "reference bore of sqrt(B_ref/B)",
                "[V]";
            c_tq1: "Pa", [-1e6, 0.0],
                "BMEP model constant C_tq1",
                "[V]";
            c_tq2: "Pa/Pa", [1.0, 50.0],
                "BMEP model slope C_tq2",
                "[V]";
        }

        "Exhaust temperature (E20–E21)" {
            t_0: "K", [500.0, 1500.0],
                "engine-out temperature at zero flow T_0",
                "[V] ([G] 1100)";
            k_t: "K.s/kg", [0.0, 3000.0],
                "engine-out temperature slope K_t",
                "[V] ([G] 3000)";
            h_tot: "W/(m2.K)", [0.0, 500.0],
                "pipe heat-transfer coefficient h_tot",
                "[V]";
            d_em: "m", [0.01, 0.1],
                "pipe diameter d_em",
                "[V]";
            l_em: "m", [0.01, 2.0],
                "pipe length L_em",
                "[V]";
            n_pipes: "1", [1.0, 16.0],
                "number of pipes",
                "[V]";
        }

        "Turbine (E22–E25)" {
            k1_t: "kg.K^0.5/(s.kPa)", [0.005, 0.1],
                "flow constant k1 (p in kPa)",
                "**[E]** §6.3.1 ([V] 0.0292, [G] 0.017); big_turbo [E]";
            k2_t: "1", [1.1, 4.0],
                "flow exponent k2",
                "[V] ([G] 1.4)";
            eta_t_max: "1", [0.5, 0.95],
                "maximum efficiency η_t,max",
                "[V]";
            bsr_opt: "1", [0.2, 1.0],
                "optimum blade speed ratio BSR_opt",
                "[V]";
            eta_t_min: "1", [0.05, 0.5],
                "minimum efficiency η_t,min",
                "[V]";
            d_t: "m", [0.02, 0.08],
                "wheel diameter D_t",
                "[V]",
                fmi("D_t", None, 0.04, "Turbine wheel diameter D_t");
        }

        "Turbo shaft (E29)" {
            j_tc: "kg.m2", [5e-6, 1e-3],
                "inertia J_tc",
                "**[G]**; [T] 2.55e-5 (Westin 2002, TD04HL-15T); [V] 1.252e-4, used by big_turbo (§6.3.2)",
                fmi("J_tc", None, 1e-4, "Turbocharger inertia J_tc");
            xi_tc: "N.m.s/rad", [0.0, 1e-3],
                "friction coefficient ξ_tc",
                "[V] ([G] 1e-6, [T] 1e-6)",
                fmi("xi_tc", None, 1e-6, "Turbo shaft friction coefficient xi_tc");
            omega_max: "rad/s", [1e3, 5e4],
                "maximum speed ω_max",
                "[V]",
                fmi("omega_max", Some("rpm"), 2e4, "Maximum turbo speed omega_max (the state saturates there)");
        }

        "Wastegate flow (E26–E27)" {
            cd_a_wg: "m2", [0.0, 0.01],
                "effective full-open area C_d,wg·A_wg,max",
                "**[E]**: between [G] (0.9 × 3.5e-4) and [V] (1.0 × 4.9087e-4, a 25 mm port); [T] 0.9 × 9.62e-4",
                fmi("CdA_wg", None, 1e-4, "Effective full-open wastegate area C_d,wg*A_wg,max (eq. E26)");
            pi_lin_wg: "1", [0.9, 0.999],
                "linearisation ratio Π_lin,wg (E1)",
                "[V]";
        }

        "Wastegate actuator (P1–P6)" {
            u_min: "%", [0.0, 50.0],
                "duty cycle below which p_wg = p_ac (P4)",
                "**[S]** (Fig. 6)",
                fmi("u_min", None, 10.0, "Duty cycle below which p_wg = p_ac (paper eq. 4)");
            u_max: "%", [55.0, 100.0],
                "duty cycle above which p_wg = p_bc (P4)",
                "**[S]** (Fig. 6)",
                fmi("u_max", None, 100.0, "Duty cycle above which p_wg = p_bc (paper eq. 4)");
            kappa: "1", [-1.0, 1.0],
                "shape κ of the p_wg parabola (0 = linear)",
                "**[E]** §6.3.3",
                fmi("kappa", None, 1.0, "Shape of the p_wg parabola between u_min and u_max (0 = linear; eq. 4)");
            k_wg: "%/Pa", [0.0, 0.01],
                "actuator gain k (P1), constant in speed; 1.5 %/kPa",
                "**[E]** §6.3.3",
                fmi("k_wg", None, 1e-3, "Actuator gain k of the static position (paper eq. 1)");
            p0_ref: "Pa", [5e4, 5e5],
                "opening pressure p0 at N ≤ N_lo (P1), absolute",
                "**[E]** §6.3.3",
                fmi("p0_ref", Some("kPa"), 1e5, "Actuator opening pressure p0 at low speed (paper eq. 1)");
            p0_slope: "Pa/rpm", [-1e3, 1e3],
                "slope of p0(N) between N_lo and N_hi; −17 kPa/2000 rpm",
                "**[E]** §6.3.3",
                fmi("p0_slope", None, 10.0, "Slope of p0(N) between n_p0_lo and n_p0_hi");
            n_p0_lo: "rpm", [500.0, 3500.0],
                "lower speed N_lo of the p0 ramp",
                "[E]";
            n_p0_hi: "rpm", [3500.0, 7000.0],
                "upper speed N_hi of the p0 ramp",
                "[E]";
            amp_a: "%", [0.0, 50.0],
                "oscillation amplitude A (P2, P3)",
                "**[E]** §6.3.3",
                fmi("A_wg", None, 5.0, "Oscillation amplitude A of the small-opening correction (paper eqs. 2-3)");
            beta_wg: "1", [1.0, 20.0],
                "zero factor β of H(s) = (βTs + 1)/(Ts + 1)² (P6); the paper has β > 1, β = 1 gives a first-order lag",
                "**[E]** §6.3.3",
                fmi("beta_wg", None, 3.0, "Zero factor beta of the position dynamics H(s) (paper eq. 6); 1 = a first-order lag");
            t_wg: "s", [1e-3, 10.0],
                "time constant T of H(s) (P6)",
                "**[E]** §6.3.3",
                fmi("T_wg", None, 0.25, "Time constant T of the position dynamics H(s) (paper eq. 6)");
        }

        "Valid envelope (§7)" {
            n_env_min: "rpm", [0.0, 3000.0],
                "lower engine speed: the paper's experiments run at 2000–5500 rpm, and below 1500 rpm the wastegate has no authority at WOT",
                "[I] (§7)";
            n_env_max: "rpm", [3000.0, 1e4],
                "upper engine speed: the paper's range (2000–5500 rpm) with a margin; the rated speed of a 2.0 L turbo engine",
                "[I] (§7)";
            p_im_env_min: "Pa", [0.0, 1e5],
                "lower intake manifold pressure: the lower end of the C_ηvol fit (p_eta_vol_min)",
                "[V] (§7)";
            p_im_env_max: "Pa", [1e5, 1e6],
                "upper intake manifold pressure: the highest steady p_im of the shipped engines at WOT and u_wg ≤ 60 % (228.5 kPa, 3000 rpm), above the C_ηvol fit's 200 kPa (held there)",
                "[E] (§7)";
        }
    }
    switch {
        "Wastegate actuator (P1–P6)" {
            small_opening_correction, "small-opening correction (P2, P3) on; off means x_s = max(0, x̄) (the A = 0 case)", "[S] (§2)",
                fmi("small_opening_correction", "Small-opening correction of the wastegate position (paper eqs. 2-3) on");
            position_dynamics, "position dynamics (P6) on; off means H = 1 (x_wg = clamp(x_s, 0, 100))", "[S] (§2)",
                fmi("position_dynamics", "Wastegate position dynamics H(s) = (beta T s + 1)/(T s + 1)^2 (paper eq. 6) on; off = static position");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_equals_baseline_json() {
        let p = Parameters::from_json(BASELINE_JSON).unwrap();
        assert_eq!(p, Parameters::default());
        p.validate().unwrap();
    }

    #[test]
    fn big_turbo_is_baseline_with_note_2_changes() {
        let b = Parameters::big_turbo();
        b.validate().unwrap();
        let expected = Parameters {
            j_tc: 1.252e-4,
            d_c: 0.0453,
            k1_t: 0.024,
            ..Parameters::default()
        };
        assert_eq!(b, expected);
    }

    fn baseline_value() -> serde_json::Map<String, serde_json::Value> {
        match serde_json::from_str(BASELINE_JSON).unwrap() {
            serde_json::Value::Object(m) => m,
            _ => panic!(),
        }
    }

    #[test]
    fn malformed_json_is_rejected() {
        let e = Parameters::from_json("{ \"p_amb\": 1.0, ").unwrap_err();
        assert!(e.contains("malformed"), "{e}");
        assert!(Parameters::from_json("[1, 2]").is_err());
    }

    #[test]
    fn missing_key_is_named() {
        let mut m = baseline_value();
        m.remove("v_im");
        let e = Parameters::from_json(&serde_json::Value::Object(m).to_string()).unwrap_err();
        assert!(e.contains("`v_im`") && e.contains("missing"), "{e}");
    }

    #[test]
    fn unknown_key_is_named() {
        let mut m = baseline_value();
        m.insert("v_turbo".into(), 1.0.into());
        let e = Parameters::from_json(&serde_json::Value::Object(m).to_string()).unwrap_err();
        assert!(e.contains("`v_turbo`") && e.contains("unknown"), "{e}");
    }

    #[test]
    fn wrong_type_is_named() {
        let mut m = baseline_value();
        m.insert("j_tc".into(), "heavy".into());
        let e = Parameters::from_json(&serde_json::Value::Object(m).to_string()).unwrap_err();
        assert!(e.contains("`j_tc`"), "{e}");
        let mut m = baseline_value();
        m.insert("position_dynamics".into(), 1.0.into());
        let e = Parameters::from_json(&serde_json::Value::Object(m).to_string()).unwrap_err();
        assert!(e.contains("`position_dynamics`"), "{e}");
    }

    #[test]
    fn validate_names_non_physical_key() {
        let p = Parameters {
            v_em: -1e-3,
            ..Parameters::default()
        };
        assert!(p.validate().unwrap_err().contains("`v_em`"));
        let p = Parameters {
            beta_wg: 0.5,
            ..Parameters::default()
        };
        assert!(p.validate().unwrap_err().contains("`beta_wg`"));
        let p = Parameters {
            u_max: 10.0,
            ..Parameters::default()
        };
        assert!(p.validate().unwrap_err().contains("`u_max`"));
        let p = Parameters {
            gamma_e: f64::NAN,
            ..Parameters::default()
        };
        assert!(p.validate().unwrap_err().contains("`gamma_e`"));
    }

    #[test]
    fn range_error_names_key_value_and_range() {
        assert_eq!(readable(1e308), "1e308");
        assert_eq!(readable(5e-324), "5e-324");
        assert_eq!(readable(0.5), "0.5");
        assert_eq!(readable(-1.0), "-1");
        for (key, v) in [("v_im", 1e308), ("p_amb", 5e-324), ("a1", -1.0)] {
            let mut p = Parameters::default();
            let s = Parameters::real_spec(key).unwrap();
            (s.set)(&mut p, v);
            let e = p.validate().unwrap_err();
            let range = format!("[{}, {}]", readable(s.min), readable(s.max));
            assert!(
                e.contains(&format!("`{key}`")) && e.contains(&readable(v)) && e.contains(&range),
                "{e}"
            );
        }
        // the bounds themselves are allowed
        let s = Parameters::real_spec("v_im").unwrap();
        assert!(s.check(s.min).is_ok() && s.check(s.max).is_ok());
        assert!(s.check(f64::INFINITY).is_err() && s.check(f64::NAN).is_err());
    }

    #[test]
    fn every_baseline_value_is_inside_its_range() {
        let (b, t) = (Parameters::default(), Parameters::big_turbo());
        for s in REALS {
            assert!(s.min < s.max, "{}: empty range", s.key);
            s.check((s.get)(&b)).unwrap();
            s.check((s.get)(&t)).unwrap();
        }
    }

    #[test]
    fn accessors_read_and_write_their_own_field() {
        let mut p = Parameters::default();
        for (i, s) in REALS.iter().enumerate() {
            (s.set)(&mut p, i as f64 + 0.5);
        }
        let v = serde_json::to_value(&p).unwrap();
        for (i, s) in REALS.iter().enumerate() {
            assert_eq!(v[s.key].as_f64(), Some(i as f64 + 0.5), "{}", s.key);
            assert_eq!((s.get)(&p), i as f64 + 0.5);
        }
        for s in SWITCHES {
            let before = (s.get)(&p);
            (s.set)(&mut p, !before);
            assert_eq!(
                serde_json::to_value(&p).unwrap()[s.key].as_bool(),
                Some(!before)
            );
        }
    }

    #[test]
    fn throttle_area_end_points() {
        let p = Parameters::default();
        assert!((throttle_area(&p, 100.0) - 2.94e-3).abs() < 0.005e-3);
        assert!((throttle_area(&p, 0.0) - 6.7e-6).abs() < 0.05e-6);
    }

    #[test]
    fn negative_throttle_area_is_refused() {
        // each inside its range, but together A(0 %) < 0
        let p = Parameters {
            a0: 0.0,
            a1: -1.5e-4,
            ..Parameters::default()
        };
        let e = p.validate().unwrap_err();
        assert!(e.contains("throttle area") && e.contains("a1"), "{e}");
        // a vertex inside the opening: a1 large negative with a2 large, a0 small
        let p = Parameters {
            a0: 1e-6,
            a1: -1.5e-4,
            a2: 2.5e-4,
            theta_offset: 0.0,
            ..Parameters::default()
        };
        // vertex at θ = 0.3 rad (17.2 deg, α = 20 %): A = 1e-6 - 2.25e-5 < 0
        assert!(p.validate().unwrap_err().contains("throttle area"));
    }
}
