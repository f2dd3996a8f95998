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

pub use fmi2::readable;

/// One Boolean parameter (a model switch).
#[derive(Clone, Copy, Debug)]
pub struct SwitchSpec {
    /// JSON key and field name.
    pub key: &'static str,
    /// FMI variable name.
    pub fmi_name: &'static str,
    /// Description in the model description.
    pub description: &'static str,
    /// Read the field.
    pub get: fn(&Parameters) -> bool,
    /// Write the field.
    pub set: fn(&mut Parameters, bool),
}

/// Declares [`Parameters`], [`REALS`] and [`SWITCHES`] from one row per parameter.
macro_rules! parameters {
    (
        real { $(
            $(#[$ra:meta])*
            $rf:ident : $ru:literal, [$rmin:expr, $rmax:expr]
            $(, fmi($rn:literal, $rd:expr, $rnom:expr, $rdesc:literal))? ;
        )* }
        switch { $(
            $(#[$sa:meta])*
            $sf:ident, fmi($sn:literal, $sdesc:literal);
        )* }
    ) => {
        /// All plant parameters: a flat struct whose JSON keys are the field names.
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct Parameters {
            $( $(#[$ra])* pub $rf: f64, )*
            $( $(#[$sa])* pub $sf: bool, )*
        }

        /// Every Real parameter, in field order.
        pub const REALS: &[RealSpec] = &[ $(
            RealSpec {
                key: stringify!($rf),
                unit: $ru,
                min: $rmin,
                max: $rmax,
                fmi: parameters!(@fmi $($rn, $rd, $rnom, $rdesc)?),
                get: |p| p.$rf,
                set: |p, v| p.$rf = v,
            },
        )* ];

        /// Every Boolean parameter, in field order.
        pub const SWITCHES: &[SwitchSpec] = &[ $(
            SwitchSpec {
                key: stringify!($sf),
                fmi_name: $sn,
                description: $sdesc,
                get: |p| p.$sf,
                set: |p, v| p.$sf = v,
            },
        )* ];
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
        let area = |alpha: f64| super::throttle::area(self, alpha);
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

parameters! {
    real {
        // ---- ambient and gases --------------------------------------------------------
        /// Ambient pressure p_amb [Pa] [V].
        p_amb: "Pa", [5e4, 1.2e5],
            fmi("p_amb", Some("kPa"), 1e5, "Ambient pressure p_amb");
        /// Ambient temperature T_amb [K] [V].
        t_amb: "K", [230.0, 330.0],
            fmi("T_amb", Some("degC"), 300.0, "Ambient temperature T_amb (also the intercooler coolant temperature)");
        /// Gas constant of air R_a [J/(kg·K)] [V][G].
        r_a: "J/(kg.K)", [250.0, 320.0];
        /// Specific heat of air at constant pressure c_p,a [J/(kg·K)] [V][G].
        cp_a: "J/(kg.K)", [900.0, 1200.0];
        /// Ratio of specific heats of air γ_a [–] [V][G].
        gamma_a: "1", [1.2, 1.67];
        /// Gas constant of exhaust R_e [J/(kg·K)] [V][G].
        r_e: "J/(kg.K)", [250.0, 320.0];
        /// Specific heat of exhaust at constant pressure c_p,e [J/(kg·K)] [V][G].
        cp_e: "J/(kg.K)", [1000.0, 1500.0];
        /// Ratio of specific heats of exhaust γ_e [–] [V][G].
        gamma_e: "1", [1.2, 1.67];
        /// Fuel lower heating value q_HV [J/kg] [V][G].
        q_hv: "J/kg", [2e7, 6e7];
        /// Stoichiometric air/fuel ratio AFs [–] [E].
        afs: "1", [5.0, 20.0];
        /// Air/fuel equivalence ratio λ [–] (docs/model.md §3, default 1).
        lambda: "1", [0.7, 1.5],
            fmi("lambda", None, 1.0, "Air/fuel equivalence ratio lambda");

        // ---- control volumes (E4) -----------------------------------------------------
        /// Air filter volume V_af [m³] [V].
        v_af: "m3", [5e-4, 0.1],
            fmi("V_af", None, 1e-2, "Volume after the air filter V_af");
        /// Compressor-outlet volume V_c [m³] [V].
        v_c: "m3", [5e-4, 0.1],
            fmi("V_c", None, 1e-2, "Volume after the compressor V_c");
        /// Intercooler-outlet volume V_ic [m³] [V].
        v_ic: "m3", [5e-4, 0.1],
            fmi("V_ic", None, 1e-2, "Volume after the intercooler V_ic");
        /// Intake manifold volume V_im [m³] [V][G].
        v_im: "m3", [5e-4, 0.1],
            fmi("V_im", None, 1e-3, "Intake manifold volume V_im");
        /// Exhaust manifold volume V_em [m³] [V].
        v_em: "m3", [5e-4, 0.1],
            fmi("V_em", None, 1e-3, "Exhaust manifold volume V_em");
        /// Exhaust system volume V_es [m³] [V][G].
        v_es: "m3", [1e-3, 0.2],
            fmi("V_es", None, 1e-2, "Exhaust system volume V_es");

        // ---- incompressible restrictions (E3) -----------------------------------------
        /// Air filter flow resistance H_af [m⁻²·s⁻²·K⁻¹ as used in (E3)] [V].
        h_af: "1/(m2.s2.K)", [1e7, 2e9];
        /// Air filter linearisation pressure difference p_lin,af [Pa] [V].
        p_lin_af: "Pa", [100.0, 1e4];
        /// Intercooler flow resistance H_ic [as H_af] [V].
        h_ic: "1/(m2.s2.K)", [1e7, 2e9];
        /// Intercooler linearisation pressure difference p_lin,ic [Pa] [V].
        p_lin_ic: "Pa", [10.0, 1e4];
        /// Exhaust system flow resistance H_es [as H_af] [V].
        h_es: "1/(m2.s2.K)", [1e7, 2e9];
        /// Exhaust system linearisation pressure difference p_lin,es [Pa] [V].
        p_lin_es: "Pa", [10.0, 1e4];

        // ---- compressor (E6–E10) ------------------------------------------------------
        /// Compressor wheel diameter D_c [m] [V].
        d_c: "m", [0.02, 0.08],
            fmi("D_c", None, 0.04, "Compressor wheel diameter D_c");
        /// Compressor ellipse constant K1 [–] (E7) [V].
        k1_c: "1", [0.05, 2.0];
        /// Compressor ellipse constant K2 [–] (E7) [V].
        k2_c: "1", [1.0, 100.0];
        /// Choke-side flow W_fix [kg/s] (E8) [V] `fix_gain`.
        w_fix: "kg/s", [0.01, 2.0];
        /// Pressure ratio Π_c below which W_c = W_fix [–] (E8: 0.5) [V].
        pi_c_choke: "1", [0.1, 0.9];
        /// Maximum compressor efficiency η_c,max [–] (E9) [V].
        eta_c_max: "1", [0.5, 0.95];
        /// Corrected flow at the efficiency optimum W_opt [kg/s] (E9) [V].
        w_opt: "kg/s", [0.01, 1.0];
        /// Pressure ratio at the efficiency optimum Π_opt [–] (E9) [V].
        pi_opt: "1", [1.1, 5.0];
        /// Efficiency quadratic form Q11 [s²/kg²] (E9) [V].
        q11: "s2/kg2", [0.0, 1000.0];
        /// Efficiency quadratic form Q12 [s/kg] (E9) [V].
        q12: "s/kg", [-100.0, 100.0];
        /// Efficiency quadratic form Q22 [–] (E9) [V].
        q22: "1", [0.0, 100.0];
        /// Minimum compressor efficiency η_c,min [–] (E9) [V][G].
        eta_c_min: "1", [0.05, 0.5];
        /// Standard pressure for corrected flow p_std [Pa] (E9) [V].
        p_std: "Pa", [9e4, 1.1e5];
        /// Standard temperature for corrected flow T_std [K] (E9) [V].
        t_std: "K", [250.0, 320.0];

        // ---- intercooler (E12) --------------------------------------------------------
        /// Intercooler effectiveness ε_ic [–] [G].
        eps_ic: "1", [0.0, 1.0];
        /// Coolant temperature offset T_cool − T_amb [K] (T_cool = T_amb in the sources, so 0) [G].
        dt_cool: "K", [-50.0, 100.0];

        // ---- throttle (E13) -----------------------------------------------------------
        /// Throttle area polynomial a0 [m²] [V].
        a0: "m2", [0.0, 1e-4];
        /// Throttle area polynomial a1 [m²/rad] [V].
        a1: "m2/rad", [-1.5e-4, 1e-3];
        /// Throttle area polynomial a2 [m²/rad²] [V].
        a2: "m2/rad2", [2.5e-4, 1e-2];
        /// Throttle angle per % opening (θ = gain·α + offset) [deg/%] (E13: 0.86) [V].
        theta_gain: "deg/%", [0.5, 0.9];
        /// Throttle angle at α = 0 [deg] (E13: 4) [V].
        theta_offset: "deg", [0.0, 10.0];
        /// Throttle linearisation pressure ratio Π_lin,th [–] (E1) [V].
        pi_lin_th: "1", [0.9, 0.999];

        // ---- cylinders (E14–E16) ------------------------------------------------------
        /// Displacement V_D [m³] [V].
        v_d: "m3", [5e-4, 8e-3];
        /// Number of cylinders n_cyl [–] [V] (documentation; the MVEM uses V_D only).
        n_cyl: "1", [1.0, 16.0];
        /// Compression ratio r_c [–] [V].
        r_c: "1", [6.0, 16.0];
        /// Bore B [m] (E19) [V].
        bore: "m", [0.05, 0.15];
        /// Stroke S [m] (E19) [V].
        stroke: "m", [0.05, 0.15];
        /// C_ηvol coefficient c4 [kPa⁻⁴] (E15, p̃ in kPa) [V].
        c4: "1/kPa4", [-5e-9, 5e-9];
        /// C_ηvol coefficient c3 [kPa⁻³] (E15) [V].
        c3: "1/kPa3", [-3e-6, 3e-6];
        /// C_ηvol coefficient c2 [kPa⁻²] (E15) [V].
        c2: "1/kPa2", [-5e-4, 5e-4];
        /// C_ηvol coefficient c1 [kPa⁻¹] (E15) [V].
        c1: "1/kPa", [-0.03, 0.03];
        /// C_ηvol coefficient c0 [–] (E15) [V].
        c0: "1", [0.0, 2.0];
        /// Lower clamp of p̃ in C_ηvol [Pa] (E15: 25 kPa) [V].
        p_eta_vol_min: "Pa", [1e3, 5e4];
        /// Upper clamp of p̃ in C_ηvol [Pa] (E15: 200 kPa) [E].
        p_eta_vol_max: "Pa", [1e5, 1e6];

        // ---- torque (E17–E19) ---------------------------------------------------------
        /// Otto-cycle efficiency η_otto [–] [V].
        eta_otto: "1", [0.3, 0.75];
        /// Indicated-efficiency factor η_ig,ch [–] [V].
        eta_ig_ch: "1", [0.3, 1.0];
        /// Ignition efficiency coefficient c_ign2 [–] (E18) [V].
        c_ign2: "1", [0.0, 10.0];
        /// Ignition efficiency coefficient c_ign3 [–] (E18) [V].
        c_ign3: "1", [0.0, 10.0];
        /// Spark advance from MBT Δθ [deg] (E18; 0 = MBT) [V].
        dtheta: "deg", [-40.0, 10.0],
            fmi("dtheta", None, 10.0, "Spark advance from MBT (0 = MBT; negative = retard), eq. E18");
        /// Friction: boundary-lubrication factor Π_bl [–] (E19) [V].
        pi_bl: "1", [0.5, 5.0];
        /// Friction: auxiliary scaling ξ_aux [–] (E19) [V].
        xi_aux: "1", [0.0, 2.0];
        /// Friction: constant term of the bracket [bar] (E19: 0.464) [V].
        fmep_c0: "bar", [0.0, 2.0];
        /// Friction: piston-speed coefficient [bar/(m/s)^exp] (E19: 0.0072) [V].
        fmep_c1: "bar", [0.0, 0.05];
        /// Friction: piston-speed exponent [–] (E19: 1.8) [V].
        fmep_sp_exp: "1", [1.0, 3.0];
        /// Friction: BMEP coefficient [–] (E19: 0.0215) [V].
        fmep_c_bmep: "1", [0.0, 0.1];
        /// Friction: reference bore of the bore scaling sqrt(B_ref/B) [m] (E19: 0.075) [V].
        fmep_bore_ref: "m", [0.05, 0.15];
        /// BMEP model constant C_tq1 [Pa] (E19) [V].
        c_tq1: "Pa", [-1e6, 0.0];
        /// BMEP model slope C_tq2 [Pa/Pa] (E19) [V].
        c_tq2: "1", [1.0, 50.0];

        // ---- exhaust temperature (E20–E21) --------------------------------------------
        /// Engine-out temperature at zero flow T_0 [K] (E20) [V].
        t_0: "K", [500.0, 1500.0];
        /// Engine-out temperature slope K_t [K·s/kg] (E20) [V].
        k_t: "K.s/kg", [0.0, 3000.0];
        /// Exhaust pipe heat-transfer coefficient h_tot [W/(m²·K)] (E21) [V].
        h_tot: "W/(m2.K)", [0.0, 500.0];
        /// Exhaust pipe diameter d_em [m] (E21) [V].
        d_em: "m", [0.01, 0.1];
        /// Exhaust pipe length L_em [m] (E21) [V].
        l_em: "m", [0.01, 2.0];
        /// Number of exhaust pipes n_pipes [–] (E21) [V].
        n_pipes: "1", [1.0, 16.0];

        // ---- turbine (E22–E25) --------------------------------------------------------
        /// Turbine flow constant k1 [kg·K^0.5/(s·kPa)] (E22, p in kPa) [E] (docs/model.md §6.3.1).
        k1_t: "kg.K^0.5/(s.kPa)", [0.005, 0.1];
        /// Turbine flow exponent k2 [–] (E22) [V].
        k2_t: "1", [1.1, 4.0];
        /// Maximum turbine efficiency η_t,max [–] (E24) [V].
        eta_t_max: "1", [0.5, 0.95];
        /// Optimum blade speed ratio BSR_opt [–] (E24) [V].
        bsr_opt: "1", [0.2, 1.0];
        /// Minimum turbine efficiency η_t,min [–] (E24) [V].
        eta_t_min: "1", [0.05, 0.5];
        /// Turbine wheel diameter D_t [m] (E23) [V].
        d_t: "m", [0.02, 0.08],
            fmi("D_t", None, 0.04, "Turbine wheel diameter D_t");

        // ---- turbo shaft (E29) --------------------------------------------------------
        /// Turbo inertia J_tc [kg·m²] [G].
        j_tc: "kg.m2", [5e-6, 1e-3],
            fmi("J_tc", None, 1e-4, "Turbocharger inertia J_tc");
        /// Turbo friction coefficient ξ_tc [N·m·s/rad] [V].
        xi_tc: "N.m.s/rad", [0.0, 1e-3],
            fmi("xi_tc", None, 1e-6, "Turbo shaft friction coefficient xi_tc");
        /// Maximum turbo speed ω_max [rad/s] [V].
        omega_max: "rad/s", [1e3, 5e4],
            fmi("omega_max", Some("rpm"), 2e4, "Maximum turbo speed omega_max (the state saturates there)");

        // ---- wastegate flow (E26–E27) -------------------------------------------------
        /// Effective full-open wastegate area C_d,wg·A_wg,max [m²] [E].
        cd_a_wg: "m2", [0.0, 0.01],
            fmi("CdA_wg", None, 1e-4, "Effective full-open wastegate area C_d,wg*A_wg,max (eq. E26)");
        /// Wastegate linearisation pressure ratio Π_lin,wg [–] (E1) [V].
        pi_lin_wg: "1", [0.9, 0.999];

        // ---- wastegate actuator (P1–P6) -----------------------------------------------
        /// Lower duty-cycle limit of the p_wg law u_min [%] (P4) [S].
        u_min: "%", [0.0, 50.0],
            fmi("u_min", None, 10.0, "Duty cycle below which p_wg = p_ac (paper eq. 4)");
        /// Upper duty-cycle limit of the p_wg law u_max [%] (P4) [S].
        u_max: "%", [55.0, 100.0],
            fmi("u_max", None, 100.0, "Duty cycle above which p_wg = p_bc (paper eq. 4)");
        /// Shape parameter κ of the p_wg parabola [–] (P4) [E].
        kappa: "1", [-1.0, 1.0],
            fmi("kappa", None, 1.0, "Shape of the p_wg parabola between u_min and u_max (0 = linear; eq. 4)");
        /// Actuator gain k(N) [%/Pa] (P1; 1.5 %/kPa at every speed) [E].
        k_wg: "%/Pa", [0.0, 0.01],
            fmi("k_wg", None, 1e-3, "Actuator gain k of the static position (paper eq. 1)");
        /// Opening pressure p0 at speeds ≤ `n_p0_lo` [Pa abs] (P1; 134 kPa) [E].
        p0_ref: "Pa", [5e4, 5e5],
            fmi("p0_ref", Some("kPa"), 1e5, "Actuator opening pressure p0 at low speed (paper eq. 1)");
        /// Slope of p0(N) between `n_p0_lo` and `n_p0_hi` [Pa/rpm] (−17 kPa/2000 rpm) [E].
        p0_slope: "Pa/rpm", [-1e3, 1e3],
            fmi("p0_slope", None, 10.0, "Slope of p0(N) between n_p0_lo and n_p0_hi");
        /// Lower speed of the p0(N) ramp [rpm] (2500) [E].
        n_p0_lo: "rpm", [500.0, 3500.0];
        /// Upper speed of the p0(N) ramp [rpm] (4500) [E].
        n_p0_hi: "rpm", [3500.0, 7000.0];
        /// Oscillation amplitude A of the small-opening correction [%] (P2, P3) [E].
        amp_a: "%", [0.0, 50.0],
            fmi("A_wg", None, 5.0, "Oscillation amplitude A of the small-opening correction (paper eqs. 2-3)");
        /// Zero factor β of H(s) = (βTs+1)/(Ts+1)² [–] (P6), β > 1 [E].
        beta_wg: "1", [1.0, 20.0],
            fmi("beta_wg", None, 3.0, "Zero factor beta of the position dynamics H(s) (paper eq. 6); 1 = a first-order lag");
        /// Time constant T of H(s) [s] (P6) [E].
        t_wg: "s", [1e-3, 10.0],
            fmi("T_wg", None, 0.25, "Time constant T of the position dynamics H(s) (paper eq. 6)");

        // ---- validated envelope (docs/model.md §7) -----------------------------------------
        /// Lower engine speed of the validated envelope [rpm] (1500; docs/model.md §7).
        n_env_min: "rpm", [0.0, 3000.0];
        /// Upper engine speed of the validated envelope [rpm] (6000; docs/model.md §7).
        n_env_max: "rpm", [3000.0, 1e4];
        /// Lower intake manifold pressure of the validated envelope [Pa] (25 kPa; docs/model.md §7).
        p_im_env_min: "Pa", [0.0, 1e5];
        /// Upper intake manifold pressure of the validated envelope [Pa] (200 kPa; docs/model.md §7).
        p_im_env_max: "Pa", [1e5, 1e6];
    }
    switch {
        /// Small-opening correction (P2, P3) on [S] (docs/model.md §2); off means x_s = max(0, x̄) (the A = 0 case).
        small_opening_correction, fmi("small_opening_correction", "Small-opening correction of the wastegate position (paper eqs. 2-3) on");
        /// Position dynamics (P6) on [S] (docs/model.md §2); off means H = 1 (x_wg = clamp(x_s, 0, 100)).
        position_dynamics, fmi("position_dynamics", "Wastegate position dynamics H(s) = (beta T s + 1)/(T s + 1)^2 (paper eq. 6) on; off = static position");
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
