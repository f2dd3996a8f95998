//! Plant parameters (spec §4), SI units throughout.
//!
//! Exceptions, each stated at the field: actuator positions and duty cycles are in %
//! (as in the paper), the throttle angle map is in degrees and %, the turbine flow
//! constant `k1_t` is in kg·K^0.5/(s·kPa) and the C_ηvol polynomial takes p̃ in kPa
//! (both as fitted in [V]); these conversions happen inside the component functions.
//! Actuator pressures are in Pa (k in %/Pa, p0 in Pa): the spec's kPa values are
//! converted here.

use serde::{Deserialize, Serialize};

/// 100 %: full opening of the throttle and the wastegate, full duty cycle.
pub const FULL_PERCENT: f64 = 100.0;

/// Pa per kPa, for the equations fitted in kPa ((E15), (E22)).
pub const PA_PER_KPA: f64 = 1000.0;

/// The baseline parameter set as shipped (must equal [`Parameters::default`]).
pub const BASELINE_JSON: &str = include_str!("../../resources/baseline.json");
/// The bigger-turbo set (spec §4 note 2).
pub const BIG_TURBO_JSON: &str = include_str!("../../resources/big_turbo.json");

/// All plant parameters: a flat struct whose JSON keys are the field names.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Parameters {
    // ---- ambient and gases --------------------------------------------------------
    /// Ambient pressure p_amb [Pa] [V].
    pub p_amb: f64,
    /// Ambient temperature T_amb [K] [V].
    pub t_amb: f64,
    /// Gas constant of air R_a [J/(kg·K)] [V][G].
    pub r_a: f64,
    /// Specific heat of air at constant pressure c_p,a [J/(kg·K)] [V][G].
    pub cp_a: f64,
    /// Ratio of specific heats of air γ_a [–] [V][G].
    pub gamma_a: f64,
    /// Gas constant of exhaust R_e [J/(kg·K)] [V][G].
    pub r_e: f64,
    /// Specific heat of exhaust at constant pressure c_p,e [J/(kg·K)] [V][G].
    pub cp_e: f64,
    /// Ratio of specific heats of exhaust γ_e [–] [V][G].
    pub gamma_e: f64,
    /// Fuel lower heating value q_HV [J/kg] [V][G].
    pub q_hv: f64,
    /// Stoichiometric air/fuel ratio AFs [–] [E].
    pub afs: f64,
    /// Air/fuel equivalence ratio λ [–] (spec §1, default 1).
    pub lambda: f64,

    // ---- control volumes (E4) -----------------------------------------------------
    /// Air filter volume V_af [m³] [V].
    pub v_af: f64,
    /// Compressor-outlet volume V_c [m³] [V].
    pub v_c: f64,
    /// Intercooler-outlet volume V_ic [m³] [V].
    pub v_ic: f64,
    /// Intake manifold volume V_im [m³] [V][G].
    pub v_im: f64,
    /// Exhaust manifold volume V_em [m³] [V].
    pub v_em: f64,
    /// Exhaust system volume V_es [m³] [V][G].
    pub v_es: f64,

    // ---- incompressible restrictions (E3) -----------------------------------------
    /// Air filter flow resistance H_af [m⁻²·s⁻²·K⁻¹ as used in (E3)] [V].
    pub h_af: f64,
    /// Air filter linearisation pressure difference p_lin,af [Pa] [V].
    pub p_lin_af: f64,
    /// Intercooler flow resistance H_ic [as H_af] [V].
    pub h_ic: f64,
    /// Intercooler linearisation pressure difference p_lin,ic [Pa] [V].
    pub p_lin_ic: f64,
    /// Exhaust system flow resistance H_es [as H_af] [V].
    pub h_es: f64,
    /// Exhaust system linearisation pressure difference p_lin,es [Pa] [V].
    pub p_lin_es: f64,

    // ---- compressor (E6–E10) ------------------------------------------------------
    /// Compressor wheel diameter D_c [m] [V].
    pub d_c: f64,
    /// Compressor ellipse constant K1 [–] (E7) [V].
    pub k1_c: f64,
    /// Compressor ellipse constant K2 [–] (E7) [V].
    pub k2_c: f64,
    /// Choke-side flow W_fix [kg/s] (E8) [V] `fix_gain`.
    pub w_fix: f64,
    /// Pressure ratio Π_c below which W_c = W_fix [–] (E8: 0.5) [V].
    pub pi_c_choke: f64,
    /// Maximum compressor efficiency η_c,max [–] (E9) [V].
    pub eta_c_max: f64,
    /// Corrected flow at the efficiency optimum W_opt [kg/s] (E9) [V].
    pub w_opt: f64,
    /// Pressure ratio at the efficiency optimum Π_opt [–] (E9) [V].
    pub pi_opt: f64,
    /// Efficiency quadratic form Q11 [s²/kg²] (E9) [V].
    pub q11: f64,
    /// Efficiency quadratic form Q12 [s/kg] (E9) [V].
    pub q12: f64,
    /// Efficiency quadratic form Q22 [–] (E9) [V].
    pub q22: f64,
    /// Minimum compressor efficiency η_c,min [–] (E9) [V][G].
    pub eta_c_min: f64,
    /// Standard pressure for corrected flow p_std [Pa] (E9) [V].
    pub p_std: f64,
    /// Standard temperature for corrected flow T_std [K] (E9) [V].
    pub t_std: f64,

    // ---- intercooler (E12) --------------------------------------------------------
    /// Intercooler effectiveness ε_ic [–] [G].
    pub eps_ic: f64,
    /// Coolant temperature offset T_cool − T_amb [K] (spec: T_cool = T_amb, so 0) [G].
    pub dt_cool: f64,

    // ---- throttle (E13) -----------------------------------------------------------
    /// Throttle area polynomial a0 [m²] [V].
    pub a0: f64,
    /// Throttle area polynomial a1 [m²/rad] [V].
    pub a1: f64,
    /// Throttle area polynomial a2 [m²/rad²] [V].
    pub a2: f64,
    /// Throttle angle per % opening (θ = gain·α + offset) [deg/%] (E13: 0.86) [V].
    pub theta_gain: f64,
    /// Throttle angle at α = 0 [deg] (E13: 4) [V].
    pub theta_offset: f64,
    /// Throttle linearisation pressure ratio Π_lin,th [–] (E1) [V].
    pub pi_lin_th: f64,

    // ---- cylinders (E14–E16) ------------------------------------------------------
    /// Displacement V_D [m³] [V].
    pub v_d: f64,
    /// Number of cylinders n_cyl [–] [V] (documentation; the MVEM uses V_D only).
    pub n_cyl: f64,
    /// Compression ratio r_c [–] [V].
    pub r_c: f64,
    /// Bore B [m] (E19) [V].
    pub bore: f64,
    /// Stroke S [m] (E19) [V].
    pub stroke: f64,
    /// C_ηvol coefficient c4 [kPa⁻⁴] (E15, p̃ in kPa) [V].
    pub c4: f64,
    /// C_ηvol coefficient c3 [kPa⁻³] (E15) [V].
    pub c3: f64,
    /// C_ηvol coefficient c2 [kPa⁻²] (E15) [V].
    pub c2: f64,
    /// C_ηvol coefficient c1 [kPa⁻¹] (E15) [V].
    pub c1: f64,
    /// C_ηvol coefficient c0 [–] (E15) [V].
    pub c0: f64,
    /// Lower clamp of p̃ in C_ηvol [Pa] (E15: 25 kPa) [V].
    pub p_eta_vol_min: f64,
    /// Upper clamp of p̃ in C_ηvol [Pa] (E15: 200 kPa) [E].
    pub p_eta_vol_max: f64,

    // ---- torque (E17–E19) ---------------------------------------------------------
    /// Otto-cycle efficiency η_otto [–] [V].
    pub eta_otto: f64,
    /// Indicated-efficiency factor η_ig,ch [–] [V].
    pub eta_ig_ch: f64,
    /// Ignition efficiency coefficient c_ign2 [–] (E18) [V].
    pub c_ign2: f64,
    /// Ignition efficiency coefficient c_ign3 [–] (E18) [V].
    pub c_ign3: f64,
    /// Spark advance from MBT Δθ [deg] (E18; 0 = MBT) [V].
    pub dtheta: f64,
    /// Friction: boundary-lubrication factor Π_bl [–] (E19) [V].
    pub pi_bl: f64,
    /// Friction: auxiliary scaling ξ_aux [–] (E19) [V].
    pub xi_aux: f64,
    /// Friction: constant term of the bracket [bar] (E19: 0.464) [V].
    pub fmep_c0: f64,
    /// Friction: piston-speed coefficient [bar/(m/s)^exp] (E19: 0.0072) [V].
    pub fmep_c1: f64,
    /// Friction: piston-speed exponent [–] (E19: 1.8) [V].
    pub fmep_sp_exp: f64,
    /// Friction: BMEP coefficient [–] (E19: 0.0215) [V].
    pub fmep_c_bmep: f64,
    /// Friction: reference bore of the bore scaling sqrt(B_ref/B) [m] (E19: 0.075) [V].
    pub fmep_bore_ref: f64,
    /// BMEP model constant C_tq1 [Pa] (E19) [V].
    pub c_tq1: f64,
    /// BMEP model slope C_tq2 [Pa/Pa] (E19) [V].
    pub c_tq2: f64,

    // ---- exhaust temperature (E20–E21) --------------------------------------------
    /// Engine-out temperature at zero flow T_0 [K] (E20) [V].
    pub t_0: f64,
    /// Engine-out temperature slope K_t [K·s/kg] (E20) [V].
    pub k_t: f64,
    /// Exhaust pipe heat-transfer coefficient h_tot [W/(m²·K)] (E21) [V].
    pub h_tot: f64,
    /// Exhaust pipe diameter d_em [m] (E21) [V].
    pub d_em: f64,
    /// Exhaust pipe length L_em [m] (E21) [V].
    pub l_em: f64,
    /// Number of exhaust pipes n_pipes [–] (E21) [V].
    pub n_pipes: f64,

    // ---- turbine (E22–E25) --------------------------------------------------------
    /// Turbine flow constant k1 [kg·K^0.5/(s·kPa)] (E22, p in kPa) [E] note 1.
    pub k1_t: f64,
    /// Turbine flow exponent k2 [–] (E22) [V].
    pub k2_t: f64,
    /// Maximum turbine efficiency η_t,max [–] (E24) [V].
    pub eta_t_max: f64,
    /// Optimum blade speed ratio BSR_opt [–] (E24) [V].
    pub bsr_opt: f64,
    /// Minimum turbine efficiency η_t,min [–] (E24) [V].
    pub eta_t_min: f64,
    /// Turbine wheel diameter D_t [m] (E23) [V].
    pub d_t: f64,

    // ---- turbo shaft (E29) --------------------------------------------------------
    /// Turbo inertia J_tc [kg·m²] [G].
    pub j_tc: f64,
    /// Turbo friction coefficient ξ_tc [N·m·s/rad] [V].
    pub xi_tc: f64,
    /// Maximum turbo speed ω_max [rad/s] [V].
    pub omega_max: f64,

    // ---- wastegate flow (E26–E27) -------------------------------------------------
    /// Effective full-open wastegate area C_d,wg·A_wg,max [m²] [E].
    pub cd_a_wg: f64,
    /// Wastegate linearisation pressure ratio Π_lin,wg [–] (E1) [V].
    pub pi_lin_wg: f64,

    // ---- wastegate actuator (P1–P6) -----------------------------------------------
    /// Lower duty-cycle limit of the p_wg law u_min [%] (P4) [S].
    pub u_min: f64,
    /// Upper duty-cycle limit of the p_wg law u_max [%] (P4) [S].
    pub u_max: f64,
    /// Shape parameter κ of the p_wg parabola [–] (P4) [E].
    pub kappa: f64,
    /// Actuator gain k(N) [%/Pa] (P1; spec 1.5 %/kPa at every speed) [E].
    pub k_wg: f64,
    /// Opening pressure p0 at speeds ≤ `n_p0_lo` [Pa abs] (P1; spec 134 kPa) [E].
    pub p0_ref: f64,
    /// Slope of p0(N) between `n_p0_lo` and `n_p0_hi` [Pa/rpm] (spec −17 kPa/2000 rpm) [E].
    pub p0_slope: f64,
    /// Lower speed of the p0(N) ramp [rpm] (spec 2500) [E].
    pub n_p0_lo: f64,
    /// Upper speed of the p0(N) ramp [rpm] (spec 4500) [E].
    pub n_p0_hi: f64,
    /// Oscillation amplitude A of the small-opening correction [%] (P2, P3) [E].
    pub amp_a: f64,
    /// Zero factor β of H(s) = (βTs+1)/(Ts+1)² [–] (P6), β > 1 [E].
    pub beta_wg: f64,
    /// Time constant T of H(s) [s] (P6) [E].
    pub t_wg: f64,
    /// Small-opening correction (P2, P3) on [S][spec §0]; off means x_s = max(0, x̄) (the A = 0 case).
    pub small_opening_correction: bool,
    /// Position dynamics (P6) on [S][spec §0]; off means H = 1 (x_wg = clamp(x_s, 0, 100)).
    pub position_dynamics: bool,

    // ---- validated envelope (spec §0, §5) -----------------------------------------
    /// Lower engine speed of the validated envelope [rpm] (1500; spec §0, §5).
    pub n_env_min: f64,
    /// Upper engine speed of the validated envelope [rpm] (6000; spec §0, §5).
    pub n_env_max: f64,
    /// Lower intake manifold pressure of the validated envelope [Pa] (25 kPa; spec §0, §5).
    pub p_im_env_min: f64,
    /// Upper intake manifold pressure of the validated envelope [Pa] (200 kPa; spec §0, §5).
    pub p_im_env_max: f64,
}

impl Default for Parameters {
    /// The baseline set of spec §4.
    fn default() -> Self {
        Parameters {
            p_amb: 101.3e3,
            t_amb: 293.0,
            r_a: 287.2,
            cp_a: 1005.2,
            gamma_a: 1.4,
            r_e: 290.0,
            cp_e: 1256.67,
            gamma_e: 1.3,
            q_hv: 44e6,
            afs: 14.7,
            lambda: 1.0,
            v_af: 15.085e-3,
            v_c: 6.0e-3,
            v_ic: 4.7e-3,
            v_im: 1.8e-3,
            v_em: 1.59e-3,
            v_es: 20e-3,
            h_af: 1.59598e8,
            p_lin_af: 1600.0,
            h_ic: 3.4678e8,
            p_lin_ic: 800.0,
            h_es: 2.1027e8,
            p_lin_es: 100.0,
            d_c: 0.0394,
            k1_c: 0.31972,
            k2_c: 18.1518,
            w_fix: 0.2,
            pi_c_choke: 0.5,
            eta_c_max: 0.736335,
            w_opt: 0.13473,
            pi_opt: 2.09997,
            q11: 35.0283,
            q12: -3.31011,
            q22: 0.730446,
            eta_c_min: 0.3,
            p_std: 101300.0,
            t_std: 293.15,
            eps_ic: 0.8,
            dt_cool: 0.0,
            a0: 5.18849e-6,
            a1: -6.38593e-5,
            a2: 1.23068e-3,
            theta_gain: 0.86,
            theta_offset: 4.0,
            pi_lin_th: 0.99,
            v_d: 1.953e-3,
            n_cyl: 4.0,
            r_c: 10.8,
            bore: 0.0817,
            stroke: 0.0932,
            c4: 1.73380e-9,
            c3: -8.39040e-7,
            c2: 1.36250e-4,
            c1: -7.40090e-3,
            c0: 0.935810,
            p_eta_vol_min: 25e3,
            p_eta_vol_max: 200e3,
            eta_otto: 0.565188,
            eta_ig_ch: 0.676945,
            c_ign2: 3.217,
            c_ign3: 4.722,
            dtheta: 0.0,
            pi_bl: 1.85,
            xi_aux: 0.487111,
            fmep_c0: 0.464,
            fmep_c1: 0.0072,
            fmep_sp_exp: 1.8,
            fmep_c_bmep: 0.0215,
            fmep_bore_ref: 0.075,
            c_tq1: -2.76952e5,
            c_tq2: 12.5822,
            t_0: 1146.83,
            k_t: 843.36,
            h_tot: 36.46,
            d_em: 0.04,
            l_em: 0.17,
            n_pipes: 4.0,
            k1_t: 0.019,
            k2_t: 1.93171,
            eta_t_max: 0.637445,
            bsr_opt: 0.41274,
            eta_t_min: 0.3,
            d_t: 0.0383,
            j_tc: 3.0e-5,
            xi_tc: 9.7187e-7,
            omega_max: 22896.5,
            cd_a_wg: 3.5e-4,
            pi_lin_wg: 0.99,
            u_min: 12.5,
            u_max: 94.5,
            kappa: 0.5,
            k_wg: 1.5e-3,
            p0_ref: 134e3,
            p0_slope: -8.5,
            n_p0_lo: 2500.0,
            n_p0_hi: 4500.0,
            amp_a: 5.0,
            beta_wg: 3.0,
            t_wg: 0.25,
            small_opening_correction: true,
            position_dynamics: true,
            n_env_min: 1500.0,
            n_env_max: 6000.0,
            p_im_env_min: 25e3,
            p_im_env_max: 200e3,
        }
    }
}

impl Parameters {
    /// The bigger-turbo set of spec §4 note 2 (parsed from `big_turbo.json`).
    pub fn big_turbo() -> Parameters {
        Parameters::from_json(BIG_TURBO_JSON).expect("big_turbo.json is valid")
    }

    /// Parse a complete parameter set from JSON. Every key must be present exactly
    /// once with the right type; the error names the offending key (malformed JSON
    /// gives serde's message with line and column). Values are not range-checked
    /// here: call [`Parameters::validate`].
    pub fn from_json(text: &str) -> Result<Parameters, String> {
        use serde_json::Value;
        let value: Value =
            serde_json::from_str(text).map_err(|e| format!("malformed parameter JSON: {e}"))?;
        let Value::Object(map) = &value else {
            return Err("parameter JSON must be an object".to_string());
        };
        let reference = serde_json::to_value(Parameters::default())
            .map_err(|e| format!("internal: cannot serialise defaults: {e}"))?;
        let Value::Object(reference) = reference else {
            return Err("internal: defaults are not an object".to_string());
        };
        for key in map.keys() {
            if !reference.contains_key(key) {
                return Err(format!("unknown parameter key `{key}`"));
            }
        }
        for (key, expected) in &reference {
            let Some(given) = map.get(key) else {
                return Err(format!("missing parameter key `{key}`"));
            };
            let ok = match expected {
                Value::Bool(_) => given.is_boolean(),
                Value::Number(_) => given.is_number(),
                _ => false,
            };
            if !ok {
                let want = if expected.is_boolean() {
                    "a boolean"
                } else {
                    "a number"
                };
                return Err(format!("parameter `{key}` must be {want}, got {given}"));
            }
        }
        serde_json::from_value(value).map_err(|e| format!("invalid parameter JSON: {e}"))
    }

    /// Check physical consistency; the error names the offending key.
    pub fn validate(&self) -> Result<(), String> {
        let positive: [(&str, f64); 61] = [
            ("p_amb", self.p_amb),
            ("t_amb", self.t_amb),
            ("r_a", self.r_a),
            ("cp_a", self.cp_a),
            ("r_e", self.r_e),
            ("cp_e", self.cp_e),
            ("q_hv", self.q_hv),
            ("afs", self.afs),
            ("lambda", self.lambda),
            ("v_af", self.v_af),
            ("v_c", self.v_c),
            ("v_ic", self.v_ic),
            ("v_im", self.v_im),
            ("v_em", self.v_em),
            ("v_es", self.v_es),
            ("h_af", self.h_af),
            ("p_lin_af", self.p_lin_af),
            ("h_ic", self.h_ic),
            ("p_lin_ic", self.p_lin_ic),
            ("h_es", self.h_es),
            ("p_lin_es", self.p_lin_es),
            ("d_c", self.d_c),
            ("k1_c", self.k1_c),
            ("k2_c", self.k2_c),
            ("w_fix", self.w_fix),
            ("pi_c_choke", self.pi_c_choke),
            ("eta_c_max", self.eta_c_max),
            ("pi_opt", self.pi_opt),
            ("eta_c_min", self.eta_c_min),
            ("p_std", self.p_std),
            ("t_std", self.t_std),
            ("theta_gain", self.theta_gain),
            ("pi_lin_th", self.pi_lin_th),
            ("v_d", self.v_d),
            ("n_cyl", self.n_cyl),
            ("bore", self.bore),
            ("stroke", self.stroke),
            ("p_eta_vol_min", self.p_eta_vol_min),
            ("eta_otto", self.eta_otto),
            ("eta_ig_ch", self.eta_ig_ch),
            ("pi_bl", self.pi_bl),
            ("fmep_bore_ref", self.fmep_bore_ref),
            ("t_0", self.t_0),
            ("d_em", self.d_em),
            ("l_em", self.l_em),
            ("n_pipes", self.n_pipes),
            ("k1_t", self.k1_t),
            ("k2_t", self.k2_t),
            ("eta_t_max", self.eta_t_max),
            ("bsr_opt", self.bsr_opt),
            ("eta_t_min", self.eta_t_min),
            ("d_t", self.d_t),
            ("j_tc", self.j_tc),
            ("omega_max", self.omega_max),
            ("u_min", self.u_min),
            ("t_wg", self.t_wg),
            ("k_wg", self.k_wg),
            ("p0_ref", self.p0_ref),
            ("n_p0_lo", self.n_p0_lo),
            ("n_env_min", self.n_env_min),
            ("p_im_env_min", self.p_im_env_min),
        ];
        let non_negative: [(&str, f64); 8] = [
            ("eps_ic", self.eps_ic),
            ("xi_tc", self.xi_tc),
            ("cd_a_wg", self.cd_a_wg),
            ("amp_a", self.amp_a),
            ("h_tot", self.h_tot),
            ("xi_aux", self.xi_aux),
            ("q11", self.q11),
            ("q22", self.q22),
        ];
        for (key, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("parameter `{key}` must be finite and > 0, got {v}"));
            }
        }
        for (key, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "parameter `{key}` must be finite and >= 0, got {v}"
                ));
            }
        }
        let all_finite: [(&str, f64); 22] = [
            ("gamma_a", self.gamma_a),
            ("gamma_e", self.gamma_e),
            ("w_opt", self.w_opt),
            ("q12", self.q12),
            ("dt_cool", self.dt_cool),
            ("a0", self.a0),
            ("a1", self.a1),
            ("a2", self.a2),
            ("theta_offset", self.theta_offset),
            ("c4", self.c4),
            ("c3", self.c3),
            ("c2", self.c2),
            ("c1", self.c1),
            ("c0", self.c0),
            ("c_ign2", self.c_ign2),
            ("c_ign3", self.c_ign3),
            ("dtheta", self.dtheta),
            ("c_tq1", self.c_tq1),
            ("c_tq2", self.c_tq2),
            ("k_t", self.k_t),
            ("kappa", self.kappa),
            ("p0_slope", self.p0_slope),
        ];
        for (key, v) in all_finite {
            if !v.is_finite() {
                return Err(format!("parameter `{key}` must be finite, got {v}"));
            }
        }
        let checks: [(&str, bool, &str); 14] = [
            ("gamma_a", self.gamma_a > 1.0, "> 1"),
            ("gamma_e", self.gamma_e > 1.0, "> 1"),
            ("cp_a", self.cp_a > self.r_a, "> r_a"),
            ("cp_e", self.cp_e > self.r_e, "> r_e"),
            ("pi_c_choke", self.pi_c_choke < 1.0, "< 1"),
            ("pi_lin_th", self.pi_lin_th < 1.0, "< 1"),
            (
                "pi_lin_wg",
                self.pi_lin_wg > 0.0 && self.pi_lin_wg < 1.0,
                "in (0, 1)",
            ),
            ("eps_ic", self.eps_ic <= 1.0, "<= 1"),
            ("r_c", self.r_c.is_finite() && self.r_c > 1.0, "> 1"),
            (
                "eta_c_max",
                self.eta_c_max < 1.0 && self.eta_c_max >= self.eta_c_min,
                "in [eta_c_min, 1)",
            ),
            (
                "eta_t_max",
                self.eta_t_max <= 1.0 && self.eta_t_max >= self.eta_t_min,
                "in [eta_t_min, 1]",
            ),
            (
                "u_max",
                self.u_max.is_finite() && self.u_max > self.u_min,
                "> u_min",
            ),
            (
                "beta_wg",
                self.beta_wg.is_finite() && self.beta_wg > 1.0,
                "> 1",
            ),
            (
                "p_eta_vol_max",
                self.p_eta_vol_max.is_finite() && self.p_eta_vol_max > self.p_eta_vol_min,
                "> p_eta_vol_min",
            ),
        ];
        for (key, ok, what) in checks {
            if !ok {
                return Err(format!("parameter `{key}` must be {what}"));
            }
        }
        let ordered: [(&str, bool); 3] = [
            (
                "n_p0_hi",
                self.n_p0_hi.is_finite() && self.n_p0_hi >= self.n_p0_lo,
            ),
            (
                "n_env_max",
                self.n_env_max.is_finite() && self.n_env_max > self.n_env_min,
            ),
            (
                "p_im_env_max",
                self.p_im_env_max.is_finite() && self.p_im_env_max > self.p_im_env_min,
            ),
        ];
        for (key, ok) in ordered {
            if !ok {
                return Err(format!(
                    "parameter `{key}` must exceed its lower counterpart"
                ));
            }
        }
        Ok(())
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
}
