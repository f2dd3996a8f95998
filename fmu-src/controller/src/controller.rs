//! The boost controller, one sample at a time: a two-degree-of-freedom feedforward +
//! IMC-tuned, speed-scheduled PID (the paper's Sec. 3.2 structure, eq. 8 gains).
//!
//! It is the only implementation of the algorithm (`validation` drives the FMU). All
//! pressures here are in kPa, duty cycles in %, speed in rpm, times in s; the FMU
//! ([`crate::model`]) converts at its boundary (Pa → kPa by `· 1e-3`, as the Python
//! runner does).
//!
//! Per sample (inputs p_ref, y = p_ac [kPa], N [rpm]; sample time Ts):
//! 1. gains at N: eq. 8 at every schedule speed, the integral gain times the
//!    schedule's factor g (g = 1 is eq. 8), then linear interpolation
//!    ([`Controller::gains_at`]);
//! 2. reachable range [lo, hi] at N and the clamped reference
//!    r_c = min(max(p_ref, lo + margin_low), hi − margin_high), which clamped by
//!    p_ref − r_c;
//! 3. reference filter: n cascaded first-order stages, a = Ts/(τ_ref + Ts),
//!    r_f = last stage;
//! 4. feedforward u_ff = FF(r_f, N) (normalised-pressure map, [`Controller::ff`]);
//! 5. measurement filter y_f += c (y − y_f), c = Ts/(τ_m + Ts) (y_f = y on the
//!    first sample); from here on y is y_f; e = r_f − y;
//! 6. derivative on −y through the ω_d low-pass (backward Euler):
//!    D = (T_f D − K_d (y − y_prev)) / (T_f + Ts), T_f = 1/ω_d;
//! 7. v = u_ff + K_p e + I + D, u = min(max(v, u_min), u_max);
//!    **approach cap**: with the boost's rate y' = −D/K_d (the derivative term's
//!    filtered rate; only if K_d > 0), while the boost below the target rises so
//!    fast that it would pass it within the approach horizon h_a
//!    (y < r_c, y' > 0, y + h_a y' ≥ r_c) and u is above SHUT(y, N), the duty that
//!    holds the wastegate on its seat at the measured boost, u = max(SHUT(y, N),
//!    u_min), and the integrator tracks the cap (back-calculation: I += u − v,
//!    v = u): the valve is made ready to open in time, whatever the feedforward
//!    says, and the integrator keeps what the cap revealed of a feedforward error,
//!    so leaving the cap is bumpless;
//! 8. integrator, after u: frozen while |r_c − r_f| > freeze_band and
//!    e·(r_c − r_f) ≥ 0 (the planned transient: the boost lags behind the filtered
//!    reference; a boost ahead of it is a feedforward error and integrates), and while the loop is effectively saturated with e pushing further
//!    out (conditional integration): max(v, u_lag) above min(SHUT(y, N), u_max), the
//!    duty that holds the wastegate on its seat at the measured boost, or v below
//!    max(FF(lo), u_min); u_lag is u through a first-order lag of the actuator's
//!    time constant, u_lag += Ts/(T_lag + Ts)·(u − u_lag); otherwise
//!    I += K_i Ts · x, x = clip(e, ±integrator_clip), plus, where the boost stalls
//!    beyond the clip, the weight w = [`STALL_WEIGHT`] of what it does not close
//!    within the horizon h·T (h = [`STALL_HORIZON`], T the eq. 7 time constant at N):
//!    with the rate y' of step 7 (only if K_d > 0) the error left after the
//!    horizon is e_pred = e − h·T·y' = e + h·T·D/K_d, and if
//!    the reference filter has settled (|r_c − r_f| ≤ freeze_band),
//!    e·e_pred > 0 and clip < |e_pred| ≤ |e| (the boost approaches too slowly, or
//!    not at all), x += w·(e_pred − clip·sign(e_pred)). The clip bounds the
//!    integration of the planned lag (a boost still on its way); a boost that
//!    stalls short of the reference shows a feedforward error. Within the clip the
//!    integrator is linear.
//!
//! The integrator I and the derivative state D are held within
//! ±[`FEEDBACK_STATE_LIMIT_PCT`] (a guard for hostile tables and inputs: the shipped
//! tables stay below 100 %), so every output is finite for any tables that pass
//! [`Tables::validate`].

use crate::imc::imc_gains;
use crate::tables::Tables;

/// Bound of the integrator I and the derivative state D [%]: a thousand times the
/// duty cycle's range, far beyond what can move u_wg, small enough that
/// K_p e + I + D stays finite and inside the declared range of `u_fb`.
pub const FEEDBACK_STATE_LIMIT_PCT: f64 = 1e5;

/// The horizon h of the stalled-boost rule, in units of the eq. 7 time constant T
/// (step 8).
pub const STALL_HORIZON: f64 = 2.5;

/// The weight w of the error a stalled boost does not close within the horizon (step 8).
pub const STALL_WEIGHT: f64 = 1.5;

/// x within ±[`FEEDBACK_STATE_LIMIT_PCT`].
fn held(x: f64) -> f64 {
    x.clamp(-FEEDBACK_STATE_LIMIT_PCT, FEEDBACK_STATE_LIMIT_PCT)
}

/// Piecewise-linear interpolation of (xs, vs) at x, x clamped to the table's ends.
pub fn lerp(xs: &[f64], vs: &[f64], x: f64) -> f64 {
    let n = xs.len();
    if n == 1 || x <= xs[0] {
        return vs[0];
    }
    if x >= xs[n - 1] {
        return vs[n - 1];
    }
    let i = segment(xs, x);
    let w = (x - xs[i]) / (xs[i + 1] - xs[i]);
    vs[i] + w * (vs[i + 1] - vs[i])
}

/// The last i ≤ len − 2 with xs[i] ≤ x (x inside the table), by bisection.
fn segment(xs: &[f64], x: f64) -> usize {
    let (mut lo, mut hi) = (0usize, xs.len() - 2);
    while lo < hi {
        let mid = (lo + hi).div_ceil(2);
        if xs[mid] <= x {
            lo = mid;
        } else {
            hi = mid - 1;
        }
    }
    lo
}

/// Segment and weight (i, w) of x in xs, x clamped, as [`lerp`] uses them.
fn seg_weight(xs: &[f64], x: f64) -> (usize, f64) {
    let n = xs.len();
    if n == 1 {
        return (0, 0.0);
    }
    let x = x.max(xs[0]).min(xs[n - 1]);
    let i = segment(xs, x);
    (i, (x - xs[i]) / (xs[i + 1] - xs[i]))
}

/// The active PID gains and reference-filter time constant at one speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    /// K_p [%/kPa].
    pub kp: f64,
    /// K_i [%/(kPa s)].
    pub ki: f64,
    /// K_d [% s/kPa].
    pub kd: f64,
    /// τ_ref [s].
    pub tau_ref: f64,
    /// The eq. 7 time constant T [s].
    pub t: f64,
}

/// What one sample computed (kPa, %, and the gains used).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// The command u_wg [%] (saturated).
    pub u: f64,
    /// The unsaturated sum v [%].
    pub v: f64,
    /// Feedforward part u_ff [%].
    pub u_ff: f64,
    /// Feedback part K_p e + I + D [%], with the I that entered v.
    pub u_fb: f64,
    /// Integrator after this sample [%].
    pub integrator: f64,
    /// Filtered reference r_f [kPa].
    pub r_f: f64,
    /// Clamped reference r_c [kPa].
    pub r_c: f64,
    /// How much the reference was clamped by, p_ref − r_c [kPa] (0 inside the
    /// range, > 0 above what u_wg can reach, < 0 below).
    pub clamp: f64,
    /// The filtered measurement y_f the PID acted on [kPa].
    pub y_f: f64,
    /// The integrator was frozen because the filtered reference still moves and the
    /// boost lags behind it.
    pub moving: bool,
    /// The integrator was frozen at an effective limit (conditional integration).
    pub saturated: bool,
    /// The approach cap set u to the seat duty (step 7).
    pub approaching: bool,
    /// The seat duty SHUT(y, N) at this sample's boost [%].
    pub u_shut: f64,
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
}

/// The controller's memory between samples.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct State {
    /// Reference-filter stages [kPa]; empty until the first sample after a reset.
    pub x: Vec<f64>,
    /// Integrator [%].
    pub i: f64,
    /// Filtered derivative term [%].
    pub d: f64,
    /// Last measurement [kPa]; `None` until the first sample after a reset.
    pub y_prev: Option<f64>,
    /// The command through the actuator lag [%]; `None` until the first sample
    /// after a reset.
    pub u_lag: Option<f64>,
    /// The measurement filter's state y_f [kPa]; `None` until the first sample
    /// after a reset.
    pub y_f: Option<f64>,
}

/// A feedforward that is wrong by `relative` (0.1 = the map reads 10 % high) at
/// references from `to_kpa` on, right at `from_kpa`, linear in between (the
/// robustness studies' "map wrong at the target, right at the start"); with
/// `from_kpa == to_kpa` wrong by `relative` everywhere. It scales u_ff only: the
/// integrator's limits (SHUT, FF(lo)) and the start output use the exact map.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FeedforwardError {
    pub relative: f64,
    pub from_kpa: f64,
    pub to_kpa: f64,
}

impl FeedforwardError {
    /// The duty `u` [%] of the exact map at reference `r` [kPa], made wrong.
    fn apply(&self, u: f64, r: f64) -> f64 {
        if self.relative == 0.0 {
            return u;
        }
        let (a, b) = (self.from_kpa, self.to_kpa);
        let e = if b != a {
            self.relative * ((r - a) / (b - a)).clamp(0.0, 1.0)
        } else {
            self.relative
        };
        u * (1.0 + e)
    }
}

/// The algorithm on one set of tables and a sample time.
#[derive(Clone, Debug)]
pub struct Controller {
    tables: Tables,
    ts: f64,
    tf: f64,
    kp: Vec<f64>,
    ki: Vec<f64>,
    kd: Vec<f64>,
    /// Normalised pressures s_k = k/(M − 1) of the feedforward rows.
    sk: Vec<f64>,
    /// The feedforward error of a robustness study (none by default).
    pub ff_error: FeedforwardError,
    pub state: State,
}

impl Controller {
    /// A controller at sample time `ts` [s] (the tables' own `Ts_s` is only the
    /// default the FMU offers); the state is reset.
    pub fn new(tables: &Tables, ts: f64) -> Controller {
        let s = &tables.schedule;
        let mut kp = Vec::with_capacity(s.speeds_rpm.len());
        let mut ki = Vec::with_capacity(s.speeds_rpm.len());
        let mut kd = Vec::with_capacity(s.speeds_rpm.len());
        for j in 0..s.speeds_rpm.len() {
            let (p, i, d) = imc_gains(s.k_kpa_per_pct[j], s.zeta[j], s.t_s[j], s.lambda_s[j]);
            kp.push(p);
            ki.push(s.integral_factor[j] * i);
            kd.push(d);
        }
        let m = tables.feedforward.u_pct[0].len();
        Controller {
            tables: tables.clone(),
            ts,
            tf: 1.0 / tables.omega_d_rad_s,
            kp,
            ki,
            kd,
            sk: (0..m).map(|k| k as f64 / (m - 1) as f64).collect(),
            ff_error: FeedforwardError::default(),
            state: State::default(),
        }
    }

    /// The tables in use.
    pub fn tables(&self) -> &Tables {
        &self.tables
    }

    /// The sample time Ts [s].
    pub fn ts(&self) -> f64 {
        self.ts
    }

    /// Step 1: gains and τ_ref at `speed` [rpm] (linear in speed, end values held).
    pub fn gains_at(&self, speed: f64) -> Gains {
        let s = &self.tables.schedule.speeds_rpm;
        Gains {
            kp: lerp(s, &self.kp, speed),
            ki: lerp(s, &self.ki, speed),
            kd: lerp(s, &self.kd, speed),
            tau_ref: lerp(s, &self.tables.schedule.tau_ref_s, speed),
            t: lerp(s, &self.tables.schedule.t_s, speed),
        }
    }

    /// Step 2: (lo, hi) [kPa], the steady boost range u_wg can set at `speed`.
    pub fn boost_range(&self, speed: f64) -> (f64, f64) {
        let f = &self.tables.feedforward;
        (
            lerp(&f.speeds_rpm, &f.p_low_kpa, speed),
            lerp(&f.speeds_rpm, &f.p_high_kpa, speed),
        )
    }

    /// Step 2: r_c [kPa], the reference clamped to the reachable range less the margins.
    pub fn clamp_ref(&self, p_ref: f64, speed: f64) -> f64 {
        let (lo, hi) = self.boost_range(speed);
        let t = &self.tables;
        p_ref
            .max(lo + t.ref_margin_low_kpa)
            .min(hi - t.ref_margin_high_kpa)
    }

    /// FF(p, N) [%]: duty cycle holding boost `p` [kPa] at `speed` [rpm] in steady
    /// state. Interpolated in normalised pressure s = (p − lo)/(hi − lo) ∈ [0, 1]
    /// along the two neighbouring rows, then linearly in speed.
    pub fn ff(&self, p: f64, speed: f64) -> f64 {
        self.map(&self.tables.feedforward.u_pct, p, speed)
    }

    /// SHUT(p, N) [%]: the duty that just holds the wastegate on its seat at boost
    /// `p` [kPa], interpolated like [`Controller::ff`].
    pub fn shut_duty(&self, p: f64, speed: f64) -> f64 {
        self.map(&self.tables.feedforward.u_shut_pct, p, speed)
    }

    /// Rows shaped like the feedforward's at boost `p` [kPa] and `speed` [rpm]:
    /// normalised pressure along the two neighbouring rows, then linear in speed.
    fn map(&self, rows: &[Vec<f64>], p: f64, speed: f64) -> f64 {
        let f = &self.tables.feedforward;
        let (i, w) = seg_weight(&f.speeds_rpm, speed);
        let (lo, hi) = self.boost_range(speed);
        let s = if hi <= lo {
            0.0
        } else {
            ((p - lo) / (hi - lo)).clamp(0.0, 1.0)
        };
        let a = lerp(&self.sk, &rows[i], s);
        if w == 0.0 {
            return a;
        }
        let b = lerp(&self.sk, &rows[i + 1], s);
        a + w * (b - a)
    }

    /// The feedforward of the clamped reference [%]: the steady-state duty for `p_ref`.
    pub fn feedforward(&self, p_ref: f64, speed: f64) -> f64 {
        self.ff(self.clamp_ref(p_ref, speed), speed)
    }

    /// The feedforward part u_ff at the reference `r` [kPa]: FF(r, N) with the
    /// [`FeedforwardError`] of a robustness study applied.
    fn u_ff(&self, r: f64, speed: f64) -> f64 {
        self.ff_error.apply(self.ff(r, speed), r)
    }

    /// u_bot = FF(lo, N) [%]: below it the steady boost cannot fall further.
    pub fn bottom_duty(&self, speed: f64) -> f64 {
        self.ff(self.boost_range(speed).0, speed)
    }

    /// Clear the state: the next [`Controller::update`] starts the filter at r_c
    /// and y_prev at y.
    pub fn reset(&mut self) {
        self.state = State::default();
    }

    /// Bumpless start at (p_ref, p_ac [kPa], speed [rpm]): the filter stages at r_c,
    /// y_f = y_prev = p_ac, D = 0, u_lag = `u_now` and I such that the next update's
    /// output is `u_now` [%].
    pub fn initialise(&mut self, p_ref: f64, p_ac: f64, speed: f64, u_now: f64) {
        self.reset();
        let rc = self.clamp_ref(p_ref, speed);
        self.state.x = vec![rc; self.tables.ref_filter_stages];
        self.state.y_prev = Some(p_ac);
        self.state.y_f = Some(p_ac);
        self.state.u_lag = Some(u_now);
        let kp = self.gains_at(speed).kp;
        self.state.i = held(u_now - self.u_ff(rc, speed) - kp * (rc - p_ac));
    }

    /// One sample (steps 1–8 of the module documentation).
    pub fn update(&mut self, p_ref: f64, p_ac: f64, speed: f64) -> Sample {
        let t = &self.tables;
        let g = self.gains_at(speed);
        let rc = self.clamp_ref(p_ref, speed);
        if self.state.x.is_empty() {
            self.state.x = vec![rc; t.ref_filter_stages];
        } else {
            let a = self.ts / (g.tau_ref + self.ts);
            let x = &mut self.state.x;
            x[0] += a * (rc - x[0]);
            for k in 1..x.len() {
                x[k] += a * (x[k - 1] - x[k]);
            }
        }
        let rf = self.state.x[self.state.x.len() - 1];
        let uff = self.u_ff(rf, speed);
        let y = match self.state.y_f {
            None => p_ac,
            Some(yf) => yf + self.ts / (t.meas_filter_tau_s + self.ts) * (p_ac - yf),
        };
        self.state.y_f = Some(y);
        let e = rf - y;
        let y_prev = *self.state.y_prev.get_or_insert(y);
        let u_shut = self.shut_duty(y, speed);
        let st = &mut self.state;
        st.d = held((self.tf * st.d - g.kd * (y - y_prev)) / (self.tf + self.ts));
        st.y_prev = Some(y);
        let i_used = st.i;
        let mut v = uff + g.kp * e + st.i + st.d;
        let (u_min, u_max) = (t.u_min_pct, t.u_max_pct);
        let mut u = v.max(u_min).min(u_max);
        // the boost's rate y' [kPa/s], from the derivative term (steps 7 and 8)
        let rate = if g.kd > 0.0 { -st.d / g.kd } else { 0.0 };
        let cap = u_shut.max(u_min);
        let approaching = y < rc && rate > 0.0 && y + t.approach_horizon_s * rate >= rc && u > cap;
        if approaching {
            st.i = held(st.i + cap - v);
            v = cap;
            u = cap;
        }
        let moving = (rc - rf).abs() > t.freeze_band_kpa && e * (rc - rf) >= 0.0;
        let u_lag = match st.u_lag {
            None => u,
            Some(l) => l + self.ts / (t.actuator_lag_s + self.ts) * (u - l),
        };
        st.u_lag = Some(u_lag);
        let pushes_out = (v.max(u_lag) > u_shut.min(u_max) && e > 0.0)
            || (v < self.bottom_duty(speed).max(u_min) && e < 0.0);
        let st = &mut self.state;
        if !moving && !pushes_out {
            let clip = self.tables.integrator_clip_kpa;
            let mut x = e.max(-clip).min(clip);
            if g.kd > 0.0 && (rc - rf).abs() <= t.freeze_band_kpa {
                // settled reference, T > 0: the error the boost shows after the horizon
                let e_pred = e - STALL_HORIZON * g.t * rate;
                if e * e_pred > 0.0 && clip < e_pred.abs() && e_pred.abs() <= e.abs() {
                    x += STALL_WEIGHT * (e_pred - clip.copysign(e_pred));
                }
            }
            st.i = held(st.i + g.ki * self.ts * x);
        }
        Sample {
            u,
            v,
            u_ff: uff,
            u_fb: g.kp * e + i_used + st.d,
            integrator: st.i,
            r_f: rf,
            r_c: rc,
            clamp: p_ref - rc,
            y_f: y,
            moving,
            saturated: pushes_out,
            approaching,
            u_shut,
            kp: g.kp,
            ki: g.ki,
            kd: g.kd,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tables::{Feedforward, Schedule};

    /// Small tables with round numbers: two schedule speeds, two feedforward rows of
    /// three duties.
    fn tables() -> Tables {
        Tables {
            ts_s: 0.01,
            omega_d_rad_s: 20.0,
            u_min_pct: 0.0,
            u_max_pct: 100.0,
            ref_margin_low_kpa: 1.0,
            ref_margin_high_kpa: 3.0,
            ref_filter_stages: 2,
            freeze_band_kpa: 1.0,
            integrator_clip_kpa: 2.0,
            actuator_lag_s: 0.09,
            meas_filter_tau_s: 0.0,
            approach_horizon_s: 0.0,
            schedule: Schedule {
                speeds_rpm: vec![2000.0, 4000.0],
                k_kpa_per_pct: vec![1.0, 2.0],
                zeta: vec![0.5, 0.8],
                t_s: vec![0.2, 0.1],
                lambda_s: vec![0.5, 0.25],
                integral_factor: vec![1.0, 1.0],
                tau_ref_s: vec![0.1, 0.3],
            },
            feedforward: Feedforward {
                speeds_rpm: vec![2000.0, 4000.0],
                p_low_kpa: vec![140.0, 150.0],
                p_high_kpa: vec![160.0, 210.0],
                u_pct: vec![vec![20.0, 50.0, 100.0], vec![10.0, 40.0, 80.0]],
                u_shut_pct: vec![vec![60.0, 80.0, 100.0], vec![50.0, 70.0, 90.0]],
            },
        }
    }

    /// A settled reference filter at `r`, the last measurement `y`, I = D = 0, the
    /// lag and the measurement filter to start at the next sample.
    fn at_rest(r: f64, y: f64) -> State {
        State {
            x: vec![r, r],
            i: 0.0,
            d: 0.0,
            y_prev: Some(y),
            u_lag: None,
            y_f: None,
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1.0)
    }

    #[test]
    fn lerp_clamps_and_interpolates() {
        let xs = [1.0, 2.0, 4.0];
        let vs = [10.0, 20.0, 0.0];
        assert_eq!(lerp(&xs, &vs, 0.0), 10.0);
        assert_eq!(lerp(&xs, &vs, 5.0), 0.0);
        assert_eq!(lerp(&xs, &vs, 1.5), 15.0);
        assert_eq!(lerp(&xs, &vs, 2.0), 20.0);
        assert_eq!(lerp(&xs, &vs, 3.0), 10.0);
        assert_eq!(lerp(&[3.0], &[7.0], 100.0), 7.0);
        assert_eq!(segment(&[0.0, 1.0, 2.0, 3.0, 4.0], 2.5), 2);
        assert_eq!(segment(&[0.0, 1.0, 2.0, 3.0, 4.0], 3.0), 3);
    }

    #[test]
    fn scheduled_imc_gains() {
        // At 3000 rpm the average of the two speeds' eq. 8 gains (4000 rpm: K = 2 kPa/%,
        // ζ = 0.8, T = 0.1 s, λ = 0.25 s: Kp = 0.32, Ki = 2, Kd = 0.02, the hand values of
        // crate::imc's test; 2000 rpm: λK = 0.5 too, Kp = 0.4, Ki = 2, Kd = 0.08).
        let c = Controller::new(&tables(), 0.01);
        let g = c.gains_at(3000.0);
        assert!(
            close(g.kp, 0.36) && close(g.ki, 2.0) && close(g.kd, 0.05),
            "{g:?}"
        );
        assert!(close(g.tau_ref, 0.2));
        assert_eq!(c.gains_at(1000.0).kp, c.gains_at(2000.0).kp);
    }

    #[test]
    fn feedforward_in_normalised_pressure() {
        let c = Controller::new(&tables(), 0.01);
        // At 2000 rpm, [140, 160] kPa: 150 kPa is s = 0.5 → 50 %; 145 → 35 %.
        assert!(close(c.ff(150.0, 2000.0), 50.0));
        assert!(close(c.ff(145.0, 2000.0), 35.0));
        assert_eq!(c.ff(100.0, 2000.0), 20.0);
        assert_eq!(c.ff(500.0, 2000.0), 100.0);
        // At 3000 rpm: lo = 145, hi = 185; p = 165 is s = 0.5 on both rows
        // → (50 + 40)/2 = 45 %.
        assert!(close(c.ff(165.0, 3000.0), 45.0));
        assert_eq!(c.boost_range(3000.0), (145.0, 185.0));
        // The reference is clamped to [lo + 1, hi - 3].
        assert_eq!(c.clamp_ref(100.0, 3000.0), 146.0);
        assert_eq!(c.clamp_ref(300.0, 3000.0), 182.0);
        assert_eq!(c.clamp_ref(170.0, 3000.0), 170.0);
        assert_eq!(c.bottom_duty(3000.0), 15.0);
        // The seat duty on the same grid: at 3000 rpm s = 0.5 → (80 + 70)/2;
        // at p_high it is that of the steady shut valve, FF(hi) = 90 %.
        assert!(close(c.shut_duty(165.0, 3000.0), 75.0));
        assert_eq!(c.shut_duty(185.0, 3000.0), 95.0);
        assert!(close(c.shut_duty(155.0, 3000.0), 65.0));
    }

    #[test]
    fn one_sample_by_hand() {
        // 3000 rpm: Kp = 0.36, Ki = 2, Kd = 0.05, τ_ref = 0.2; Ts = 0.01, Tf = 0.05.
        let mut c = Controller::new(&tables(), 0.01);
        c.state = State {
            x: vec![160.0, 160.0],
            i: 1.0,
            d: 0.5,
            y_prev: Some(161.0),
            u_lag: Some(30.0),
            y_f: None,
        };
        let s = c.update(165.0, 160.0, 3000.0);
        let a = 0.01 / 0.21;
        let x0 = 160.0 + a * 5.0;
        let x1 = 160.0 + a * (x0 - 160.0);
        assert!(close(c.state.x[0], x0) && close(s.r_f, x1), "{:?}", c.state);
        let e = x1 - 160.0;
        let d = (0.05 * 0.5 - 0.05 * (160.0 - 161.0)) / 0.06; // 0.8333 %
        assert!(close(c.state.d, d), "{}", c.state.d);
        let uff = 15.0 + (x1 - 145.0) / 40.0 * 60.0; // s < 0.5: rows 20 + 60 s, 10 + 60 s
        assert!(close(s.u_ff, uff), "{} {uff}", s.u_ff);
        assert!(close(s.v, uff + 0.36 * e + 1.0 + d));
        assert_eq!(s.u, s.v);
        // r_c - r_f ≈ 4.95 kPa > freeze band: the integrator holds.
        assert!(s.moving && s.integrator == 1.0);
        assert!(close(s.u_fb, s.v - s.u_ff));
    }

    #[test]
    fn a_boost_ahead_of_the_moving_reference_integrates() {
        // Filter moving up (r_c = 165, r_f ≈ 160.02) but the boost is at 162 kPa,
        // ahead of it: no planned lag, e = r_f − 162 < 0 integrates (Ki = 2 at 3000 rpm).
        let mut c = Controller::new(&tables(), 0.01);
        c.state = State {
            i: 1.0,
            ..at_rest(160.0, 162.0)
        };
        let s = c.update(165.0, 162.0, 3000.0);
        let e = s.r_f - 162.0;
        assert!(!s.moving && !s.saturated && e < 0.0);
        assert!(
            close(s.integrator, 1.0 + 2.0 * 0.01 * e),
            "{}",
            s.integrator
        );
        // The same filter with the boost behind it (158 kPa): the planned lag, frozen.
        c.state.x = vec![160.0, 160.0];
        c.state.y_prev = Some(158.0);
        let s = c.update(165.0, 158.0, 3000.0);
        assert!(s.moving && s.integrator == c.state.i);
    }

    #[test]
    fn conditional_integration() {
        let mut c = Controller::new(&tables(), 0.01);
        // Settled filter (not moving): e = +5 kPa is clipped to 2, and the boost at rest
        // 5 kPa short is a stall (step 8): x = 2 + 1.5·(5 − 2) → I += 2·0.01·6.5.
        // v = FF(170) + Kp·5 = 56.25 + 1.8 = 58.05 % is below the seat duty at the
        // measured 165 kPa, SHUT(165, 3000) = 75 %.
        c.state = at_rest(170.0, 165.0);
        let s = c.update(170.0, 165.0, 3000.0);
        assert!(!s.moving && !s.saturated);
        assert!(close(s.v, 58.05) && close(s.u_shut, 75.0), "{s:?}");
        assert!(close(s.integrator, 0.13), "{}", s.integrator);
        // v = 80 %: below FF(hi) = 90 % but above the seat duty at this boost — the
        // valve is held shut, a larger command cannot raise the boost faster: frozen.
        let held = |c: &mut Controller, i: f64, lag: f64| {
            c.state.i = i;
            c.state.u_lag = Some(lag);
            c.state.y_prev = Some(165.0);
            c.update(170.0, 165.0, 3000.0)
        };
        let s = held(&mut c, 80.0 - 58.05, 80.0);
        assert!(close(s.v, 80.0) && s.saturated && s.integrator == 80.0 - 58.05);
        // v = 70 % < 75 %, but the lagged command (95 → 95 + 0.1·(70 − 95) = 92.5 %)
        // says the valve has not left its seat yet: frozen.
        let s = held(&mut c, 70.0 - 58.05, 95.0);
        assert!(close(c.state.u_lag.unwrap(), 92.5) && s.saturated);
        // The same v with the lag caught up (50 → 52 %): integrates.
        let s = held(&mut c, 70.0 - 58.05, 50.0);
        assert!(close(c.state.u_lag.unwrap(), 52.0) && !s.saturated);
        assert!(close(s.integrator, 70.0 - 58.05 + 0.13));
        // Far above (u saturates at 100 %) with e > 0: frozen, no windup.
        let s = held(&mut c, 60.0, 100.0);
        assert!(s.v > 100.0 && s.u == 100.0 && s.integrator == 60.0);
        // Same v but e < 0 (the error pulls back in): integrates.
        c.state.y_prev = Some(171.0);
        let s = c.update(170.0, 171.0, 3000.0);
        assert!(close(s.integrator, 60.0 - 0.02), "{}", s.integrator);
        // Below the bottom duty FF(lo) = 15 % with e < 0: frozen.
        c.state.i = -60.0;
        let s = c.update(170.0, 171.0, 3000.0);
        assert!(s.v < 15.0 && s.integrator == -60.0 && s.u == s.v.max(0.0));
    }

    #[test]
    fn reference_outside_the_reachable_range_saturates_without_windup() {
        // 400 kPa at 3000 rpm: tracked as 182 kPa; the plant stays at 150 kPa.
        let mut c = Controller::new(&tables(), 0.01);
        c.initialise(150.0, 150.0, 3000.0, 20.0);
        let mut last = c.update(400.0, 150.0, 3000.0);
        for _ in 0..2000 {
            last = c.update(400.0, 150.0, 3000.0);
        }
        assert_eq!(last.r_c, 182.0);
        // The command is past the duty that shuts the wastegate (90 % at 3000 rpm):
        // the integrator is frozen there, it does not wind up.
        assert!(last.v > 90.0 && last.u == last.v.min(100.0), "{last:?}");
        for _ in 0..2000 {
            let s = c.update(400.0, 150.0, 3000.0);
            assert_eq!(s.integrator, last.integrator);
        }
        // Plain integration would have added Ki Ts clip = 0.04 % per sample.
        assert!(last.integrator < 5.0, "I = {}", last.integrator);
        // Back to a reachable reference, the output leaves the limit at once.
        let mut u = c.update(150.0, 150.0, 3000.0).u;
        for _ in 0..300 {
            u = c.update(150.0, 150.0, 3000.0).u;
        }
        assert!(u < 30.0, "u = {u}");
    }

    #[test]
    fn measurement_filter_and_integral_factor_by_hand() {
        // τ_m = 0.04 s, Ts = 0.01: c = 0.2. g = 3 at 2000 rpm, 1 at 4000 rpm.
        let mut t = tables();
        t.meas_filter_tau_s = 0.04;
        t.schedule.integral_factor = vec![3.0, 1.0];
        let mut c = Controller::new(&t, 0.01);
        // Ki at 3000 rpm: the mean of 3·2 and 1·2 %/(kPa s).
        assert!(close(c.gains_at(3000.0).ki, 4.0));
        c.state = State {
            y_f: Some(165.0),
            ..at_rest(170.0, 165.0)
        };
        // The measurement jumps to 170 kPa: y_f = 165 + 0.2·5 = 166 kPa, e = 4 kPa.
        let s = c.update(170.0, 170.0, 3000.0);
        assert!(close(s.y_f, 166.0) && close(c.state.y_f.unwrap(), 166.0));
        // D on y_f: (0.05·0 − 0.05·(166 − 165))/0.06; P on y_f.
        assert!(close(c.state.d, -0.05 / 0.06), "{}", c.state.d);
        let uff = c.ff(170.0, 3000.0);
        assert!(close(s.v, uff + 0.36 * 4.0 - 0.05 / 0.06), "{s:?}");
        // Not moving, not saturated: I += Ki Ts e = 4·0.01·2 (e clipped to 2 kPa).
        assert!(!s.moving && !s.saturated);
        assert!(close(s.integrator, 0.08), "{}", s.integrator);
        // A second sample at the same measurement: y_f = 166 + 0.2·4 = 166.8 kPa.
        let s = c.update(170.0, 170.0, 3000.0);
        assert!(close(s.y_f, 166.8));
        // τ_m = 0: y_f is the measurement.
        let mut c = Controller::new(&tables(), 0.01);
        c.initialise(170.0, 165.0, 3000.0, 40.0);
        assert!(close(c.update(170.0, 168.0, 3000.0).y_f, 168.0));
    }

    #[test]
    fn a_stalled_boost_integrates_beyond_the_clip() {
        // 3000 rpm: Ki = 2, Kd = 0.05, T = (0.2 + 0.1)/2 = 0.15 s; clip 2 kPa, h = 2.5
        // (h·T = 0.375 s), w = 1.5; Tf = 0.05, Ts = 0.01. Settled filter at 170 kPa, no
        // measurement filter; y = y_prev, so D = Tf·D0/(Tf + Ts) and the rate is −D/Kd.
        assert_eq!((STALL_HORIZON, STALL_WEIGHT), (2.5, 1.5));
        let run = |y: f64, d0: f64| {
            let mut c = Controller::new(&tables(), 0.01);
            c.state = State {
                d: d0,
                ..at_rest(170.0, y)
            };
            assert!(close(c.gains_at(3000.0).t, 0.15));
            let s = c.update(170.0, y, 3000.0);
            assert!(!s.moving && !s.saturated, "{s:?}");
            (c.state.d, s.integrator)
        };
        // e = 5 kPa, the boost at rest: e_pred = e, x = 2 + 1.5·(5 − 2) = 6.5 kPa.
        let (d, i) = run(165.0, 0.0);
        assert!(d == 0.0 && close(i, 0.13), "{d} {i}");
        // Rising at 4 kPa/s (D = −0.2 %): e_pred = 5 − 0.375·4 = 3.5 kPa,
        // x = 2 + 1.5·1.5 = 4.25 kPa.
        let (d, i) = run(165.0, -0.24);
        assert!(close(d, -0.2) && close(i, 0.085), "{d} {i}");
        // Rising at 10 kPa/s: e_pred = 1.25 kPa, within the clip: the plain clip.
        let (_, i) = run(165.0, -0.6);
        assert!(close(i, 0.04), "{i}");
        // Falling away at 4 kPa/s: e_pred = 6.5 kPa > e, not a stall: the plain clip.
        let (_, i) = run(165.0, 0.24);
        assert!(close(i, 0.04), "{i}");
        // Within the clip (e = 1 kPa, at rest): linear, x = e.
        let (_, i) = run(169.0, 0.0);
        assert!(close(i, 0.02), "{i}");
        // Ahead of the reference and stalled (e = −5 kPa): the mirror image.
        let (_, i) = run(175.0, 0.0);
        assert!(close(i, -0.13), "{i}");
        // The reference filter still moving (from 172 kPa down to r_c = 170 kPa, more
        // than the freeze band of 1 kPa away) towards a boost at rest 7 kPa below: it
        // integrates (the boost is ahead of the filter), but the plain clip.
        let mut c = Controller::new(&tables(), 0.01);
        c.state = at_rest(172.0, 165.0);
        let s = c.update(170.0, 165.0, 3000.0);
        assert!(
            !s.moving && !s.saturated && (s.r_c - s.r_f).abs() > 1.0,
            "{s:?}"
        );
        assert!(close(s.integrator, 0.04), "{}", s.integrator);
    }

    #[test]
    fn the_approach_cap_readies_the_valve_and_the_integrator_tracks_it() {
        // 3000 rpm: Kp = 0.36, Ki = 2, Kd = 0.05; Tf = 0.05, Ts = 0.01; h_a = 0.5 s.
        // Settled filter at r_c = 170 kPa, y = y_prev, so D = Tf·D0/(Tf + Ts) and the
        // boost's rate is −D/Kd: D0 = −1.8 % gives D = −1.5 %, y' = 30 kPa/s.
        let mut t = tables();
        t.approach_horizon_s = 0.5;
        let run = |t: &Tables, y: f64, d0: f64, i: f64| {
            let mut c = Controller::new(t, 0.01);
            c.state = State {
                d: d0,
                i,
                ..at_rest(170.0, y)
            };
            c.update(170.0, y, 3000.0)
        };
        // y = 160 kPa: 160 + 0.5·30 = 175 ≥ 170, the boost would pass the target.
        // v = FF(170) + Kp·10 + I + D = 56.25 + 3.6 + 20 − 1.5 = 78.35 % is above
        // SHUT(160, 3000) = (75 + 65)/2 = 70 %: u = 70 %, I = 20 + 70 − 78.35.
        let s = run(&t, 160.0, -1.8, 20.0);
        assert!(close(s.u_shut, 70.0) && s.approaching, "{s:?}");
        assert!(close(s.u, 70.0) && close(s.v, 70.0), "{s:?}");
        assert!(!s.moving && !s.saturated, "{s:?}");
        // Then the plain clipped integration (e = 10 → 2 kPa; e_pred = 10 − 0.375·30
        // < 0, no stall): I = 11.65 + 2·0.01·2.
        assert!(close(s.integrator, 11.65 + 0.04), "{}", s.integrator);
        // The same sample without the cap (h_a = 0): u = v = 78.35 %.
        let mut t0 = t.clone();
        t0.approach_horizon_s = 0.0;
        let s = run(&t0, 160.0, -1.8, 20.0);
        assert!(!s.approaching && close(s.u, 78.35), "{s:?}");
        // Too far below (150 + 15 = 165 < 170), falling, or above the target: no cap.
        assert!(!run(&t, 150.0, -1.8, 20.0).approaching);
        assert!(!run(&t, 160.0, 1.8, 20.0).approaching);
        assert!(!run(&t, 171.0, -1.8, 20.0).approaching);
        // The command already below the seat duty (I = 0: v = 58.35 %): untouched.
        let s = run(&t, 160.0, -1.8, 0.0);
        assert!(!s.approaching && close(s.u, 58.35), "{s:?}");
    }

    #[test]
    fn clamp_says_by_how_much() {
        // 3000 rpm: reachable [145, 185] kPa, margins 1 and 3 kPa.
        let mut c = Controller::new(&tables(), 0.01);
        assert_eq!(c.update(190.0, 170.0, 3000.0).clamp, 8.0);
        assert_eq!(c.update(170.0, 170.0, 3000.0).clamp, 0.0);
        assert_eq!(c.update(182.0, 170.0, 3000.0).clamp, 0.0);
        assert_eq!(c.update(140.0, 170.0, 3000.0).clamp, -6.0);
    }

    #[test]
    fn bumpless_start_and_first_sample() {
        let mut c = Controller::new(&tables(), 0.01);
        // First update after reset: filter at r_c, y_prev = y, so D = 0.
        let s = c.update(165.0, 160.0, 3000.0);
        assert_eq!(c.state.x, vec![165.0, 165.0]);
        assert_eq!(c.state.d, 0.0);
        assert!(close(s.u_ff, 45.0) && close(s.v, 45.0 + 0.36 * 5.0));
        // initialise: the next output equals u_now.
        c.initialise(165.0, 160.0, 3000.0, 37.0);
        let s = c.update(165.0, 160.0, 3000.0);
        assert!(close(s.u, 37.0), "{}", s.u);
    }

    /// The feedforward error: none at `from_kpa`, the full `relative` from `to_kpa`
    /// on, linear in between; everywhere when the two are equal.
    #[test]
    fn feedforward_error_ramps_over_its_band() {
        let e = FeedforwardError {
            relative: 0.1,
            from_kpa: 150.0,
            to_kpa: 170.0,
        };
        assert_eq!(e.apply(40.0, 150.0), 40.0);
        assert_eq!(e.apply(40.0, 140.0), 40.0);
        assert!((e.apply(40.0, 160.0) - 42.0).abs() < 1e-12);
        assert!((e.apply(40.0, 190.0) - 44.0).abs() < 1e-12);
        let flat = FeedforwardError {
            from_kpa: 0.0,
            to_kpa: 0.0,
            ..e
        };
        assert!((flat.apply(40.0, 120.0) - 44.0).abs() < 1e-12);
        let mut c = Controller::new(&tables(), 0.01);
        c.ff_error = flat;
        c.initialise(150.0, 150.0, 3000.0, 30.0);
        let s = c.update(150.0, 150.0, 3000.0);
        assert!((s.u_ff - 1.1 * c.ff(s.r_f, 3000.0)).abs() < 1e-12);
    }
}
