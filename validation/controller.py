"""The new boost controller: two-degree-of-freedom feedforward + IMC-PID (beyond the paper).

The structure is the paper's (Sec. 3.2): a static feedforward map plus a
speed-scheduled PID tuned by IMC (eq. 8), derivative on -y through a 20 rad/s
low-pass, conditional integration. Added:

- a **measurement filter**: the PID (P, I, D and the integrator's seat-duty rule)
  acts on y_f, the measured boost through a first-order low-pass of time constant
  ``meas_filter_tau_s`` (20 ms: -3 dB at 50 rad/s, ten times the loop's bandwidth),
  so that sensor noise reaches u_wg attenuated (white noise at Ts by
  sqrt(c/(2-c)), c = Ts/(tau_m + Ts): 0.45 at 20 ms), above all through the
  derivative; with the noise in the tuning's score (:mod:`validation.tune`) the
  lambda(N) chosen at low speed is larger than before (less high-frequency gain);
- an **integral time that may be shorter than eq. 8's**: K_i = g / (lambda K)
  with a factor g(N) >= 1 per schedule speed (eq. 8 is g = 1, T_i = 2 zeta T),
  chosen by the tuning, so that a feedforward error is integrated out within the
  robustness target's 1.5 s while lambda is large for the noise; the integrator
  is a low-pass, so this adds little noise (documented deviation from eq. 8,
  docs/controller.md);

- a **reference filter** (``ref_filter_stages`` cascaded first-order lags with a
  speed-dependent time constant tau_ref(N)); the feedforward and the PID both
  track its output r_f, so the planned transient is smooth and the feedback only
  acts on the deviation from it;
- **integrator management**: the integrator is frozen while the filtered
  reference is still moving (``|r_c - r_f| > freeze_band``) and the boost lags
  behind it as planned (a boost running ahead of the filtered reference is no
  planned lag: the feedforward is too high, and that error integrates), and otherwise
  integrates the error clipped to ``+-integrator_clip``, plus, once the reference
  filter has settled, the error a **stalled boost** would still show after a horizon
  beyond the clip (a feedforward error, not the planned lag); conditional integration
  stays, at the wastegate's **effective** limits: the duty that holds the valve on
  its seat at the *measured* boost (a table from the actuator model, eqs. 1-4),
  compared with both the command and the command lagged by the actuator's time
  constant (eq. 6), so that the integrator does not charge while the valve is shut
  and the turbo spools up (e.g. a turbo bigger or slower than the one tuned on);
- a small lambda(N) chosen for settling time and IAE (:mod:`validation.tune`);
- a **feedforward accurate to a fraction of a kPa** (rows dense in speed where
  the map bends, inverted in normalised pressure, see below);
- the **reference clamped** to the reachable boost range at the current speed
  (to 0.5 kPa below the steady boost of the shut wastegate), with the amount it
  clamped by reported (``last["clamp"]``, the FMU's output ``p_ref_excess``).

Every operation inside :meth:`BoostController.update` is a table look-up with
piecewise-linear interpolation or plain arithmetic, in the order written below,
so that the algorithm can be ported exactly (the Rust ``BoostController.fmu``
implements the same lines and loads the same JSON file).

Per-sample algorithm (sample time Ts; inputs p_ref [kPa], y = p_ac [kPa], N [rpm])
---------------------------------------------------------------------------------
``lerp(xs, vs, x)``: piecewise-linear interpolation of the table (xs, vs) at x,
with x clamped to [xs[0], xs[-1]]; the segment is the last i with xs[i] <= x
(i <= len-2), w = (x - xs[i]) / (xs[i+1] - xs[i]),
value = vs[i] + w * (vs[i+1] - vs[i]).

1. Gains at N: for every schedule speed j, eq. 8 gives
   Kp_j = 2 T_j zeta_j / (lambda_j K_j), Ki_j = g_j / (lambda_j K_j) (g_j =
   schedule.integral_factor; eq. 8 has g = 1), Kd_j = T_j^2 / (lambda_j K_j); then
   Kp = lerp(speeds, Kp_j, N), likewise Ki,
   Kd and tau_ref = lerp(speeds, tau_ref_j, N). (Computed once per speed.)
2. Reachable range at N: lo = lerp(ff.speeds, ff.p_low, N),
   hi = lerp(ff.speeds, ff.p_high, N).
   Clamped reference r_c = min(max(p_ref, lo + ref_margin_low), hi - ref_margin_high);
   it clamped by p_ref - r_c (0 inside the range).
3. Reference filter, stages x_1..x_n (n = ref_filter_stages >= 1). On the first
   sample after :meth:`reset` every x_k = r_c. Otherwise, with
   a = Ts / (tau_ref + Ts): x_1 += a (r_c - x_1), then x_k += a (x_{k-1} - x_k)
   for k = 2..n (each with the already updated x_{k-1}). r_f = x_n.
4. Feedforward u_ff = FF(r_f, N) [%] (see below).
5. Measurement filter: on the first sample after :meth:`reset` y_f = y (the
   measured p_ac), otherwise y_f += c (y - y_f), c = Ts / (meas_filter_tau + Ts).
   From here on ``y`` means y_f. e = r_f - y.
6. Derivative on -y: on the first sample after :meth:`reset` y_prev = y.
   Tf = 1 / omega_d; D = (Tf D - Kd (y - y_prev)) / (Tf + Ts); y_prev = y.
7. v = u_ff + Kp e + I + D; u = min(max(v, u_min), u_max).
8. Integrator (after computing u, so it acts from the next sample on):
   moving = |r_c - r_f| > freeze_band and e (r_c - r_f) >= 0 (the boost lags behind
   the filtered reference in the direction it moves, or is on it);
   the lagged command: on the first sample after :meth:`reset` u_lag = u,
   otherwise u_lag += b (u - u_lag), b = Ts / (actuator_lag + Ts);
   the effective limits: u_shut = SHUT(y, N) (below), the duty beyond which the
   wastegate stays on its seat at the measured boost y, and u_bot = FF(lo, N), the
   duty below which the steady boost cannot fall further (valve open as far as the
   boost lets it); beyond them a larger command only holds the valve where it is,
   so the loop is effectively saturated there (while the turbo spools up, or at
   low speed where even a shut valve cannot reach the reference);
   pushes_out = (max(v, u_lag) > min(u_shut, u_max) and e > 0)
                or (v < max(u_bot, u_min) and e < 0);
   if not moving and not pushes_out: I += Ki Ts x, x = min(max(e, -clip), clip), plus,
   where the boost stalls beyond the clip, a weight w of what it does not close within
   the horizon h T (h = STALL_HORIZON = 2.5, w = STALL_WEIGHT = 1.5,
   T = lerp(speeds, T_j, N)): with the rate y' = -D / Kd (the derivative term's
   filtered rate; only if Kd > 0) the error left after the horizon is
   e_pred = e + h T D / Kd; if the reference filter has settled (|r_c - r_f| <=
   freeze_band), e e_pred > 0 and clip < |e_pred| <= |e| (the boost
   approaches, too slowly to close the error beyond the clip, or not at all),
   x += w (e_pred - copysign(clip, e_pred)). (The clip bounds the integration of the
   planned lag, a boost still on its way; a boost that stalls short of the reference
   shows a feedforward error. Within the clip, |e| <= clip, the integrator is linear.)
   I and D are held within +-FEEDBACK_STATE_LIMIT_PCT (a guard against hostile
   tables and inputs; the shipped tables stay far inside it).
9. Return u [%].

Feedforward FF(p, N)
--------------------
Each row i of the table (speed ff.speeds[i]) holds the steady boost range
[p_low_i, p_high_i] that u_wg can set at that speed and the duty cycle u_ik
[%] at the normalised pressures s_k = k / (M - 1), k = 0..M-1 (M = len of a row),
i.e. at p = p_low_i + s_k (p_high_i - p_low_i). At speed N (clamped to the table):
i, w = the lerp segment and weight of N in ff.speeds; lo, hi as in step 2;
s = min(max((p - lo) / (hi - lo), 0), 1) (s = 0 if hi <= lo);
u_i(s) = lerp(s_k, u_ik, s) for rows i and i+1; FF = u_i(s) + w (u_{i+1}(s) - u_i(s)).
Interpolating in normalised pressure keeps the start and the end of every row's
authority aligned across speed (the duty where the wastegate is shut moves fast
with speed near 2000-2500 rpm); rows are dense where the map still bends.

Seat duty SHUT(p, N)
--------------------
The same interpolation on the rows ``u_shut_pct`` (same speeds, same s_k): the
duty at which the wastegate is just held on its seat (the static position of
eqs. 1-3 is 0) when the boost is p. It rises with p (the blender has more
pressure to work with) and meets FF at p_high, where the steady valve is shut.
The calibration computes it from the actuator model (eq. 4 solved for the duty
at which p_wg = p0(N) - A/k, with the row's steady p_bc), i.e. from the actuator
identification, not from the turbo: it stays right when the turbo changes.

Bumpless start (:meth:`BoostController.initialise`): every filter stage = r_c,
y_f = y_prev = y, D = 0, u_lag = u_now and I = u_now - FF(r_c, N) - Kp (r_c - y), so
that the first output equals u_now.

JSON tables (schema ``"boost-controller/3"``), one file
------------------------------------------------------
``{``

- ``"schema"``: ``"boost-controller/3"`` (this layout; readers refuse others;
  ``/2`` had no ``meas_filter_tau_s`` and no ``integral_factor``, ``/1`` no
  ``u_shut_pct`` and no ``actuator_lag_s``).
- ``"Ts_s"``: sample time Ts [s].
- ``"omega_d_rad_s"``: derivative low-pass corner omega_d [rad/s].
- ``"u_min_pct"``, ``"u_max_pct"``: output limits of u_wg [%].
- ``"ref_margin_low_kpa"``, ``"ref_margin_high_kpa"``: the reference is clamped
  to [lo + low, hi - high] [kPa].
- ``"ref_filter_stages"``: number n of cascaded first-order stages (integer >= 1).
- ``"freeze_band_kpa"``: the integrator is frozen while |r_c - r_f| exceeds it [kPa].
- ``"integrator_clip_kpa"``: the integrator's input error is clipped to +- this [kPa].
- ``"actuator_lag_s"``: time constant of the lagged command u_lag [s] (the
  actuator's eq. 6 time constant T; >= 0, 0 = no lag).
- ``"meas_filter_tau_s"``: time constant tau_m of the measurement filter [s]
  (>= 0, 0 = no filter).
- ``"schedule"``: ``{"speeds_rpm": [..] (strictly increasing), "K_kpa_per_pct": [..]
  (eq. 7 static gain [kPa/%]), "zeta": [..] (eq. 7 damping [-]), "T_s": [..]
  (eq. 7 time constant [s]), "lambda_s": [..] (IMC closed-loop time constant [s]),
  "integral_factor": [..] (g, K_i = g / (lambda K) [-], > 0; 1 = eq. 8),
  "tau_ref_s": [..] (reference filter time constant per stage [s])}``, one value
  per speed.
- ``"feedforward"``: ``{"speeds_rpm": [..] (strictly increasing),
  "p_low_kpa": [..], "p_high_kpa": [..] (steady boost at the start / end of the
  u_wg authority per speed [kPa]), "u_pct": [[..], ..] (one row of M duty cycles
  [%] per speed, at s_k = k / (M - 1)), "u_shut_pct": [[..], ..] (the seat duty
  SHUT [%], rows like u_pct)}``.
- ``"source"``: free-form provenance (FMU GUID and digest, parameter set, date,
  measured feedforward accuracy); not used by the algorithm.

``}``
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

SCHEMA = "boost-controller/3"

# Bound of the integrator I and the derivative state D [%] (the Rust controller's
# FEEDBACK_STATE_LIMIT_PCT; the FMU's tables reader gives every field its range).
FEEDBACK_STATE_LIMIT_PCT = 1e5

#: The horizon h of the stalled-boost rule, in units of the eq. 7 time constant T, and the
#: weight w of the error the boost does not close within it (step 8; the Rust
#: controller's STALL_HORIZON and STALL_WEIGHT).
STALL_HORIZON = 2.5
STALL_WEIGHT = 1.5


def _held(x: float) -> float:
    """x within +-FEEDBACK_STATE_LIMIT_PCT."""
    return min(max(x, -FEEDBACK_STATE_LIMIT_PCT), FEEDBACK_STATE_LIMIT_PCT)

#: The checked-in calibration of the shipped baseline engine.
DEFAULT_TABLES = Path(__file__).resolve().parent / "controller-baseline.json"


def lerp(xs, vs, x: float) -> float:
    """Piecewise-linear interpolation of (xs, vs) at x, x clamped to the table's ends."""
    n = len(xs)
    if n == 1 or x <= xs[0]:
        return float(vs[0])
    if x >= xs[-1]:
        return float(vs[-1])
    i = _segment(xs, x)
    w = (x - xs[i]) / (xs[i + 1] - xs[i])
    return float(vs[i] + w * (vs[i + 1] - vs[i]))


def _segment(xs, x: float) -> int:
    """The last i <= len(xs) - 2 with xs[i] <= x (x inside the table)."""
    lo, hi = 0, len(xs) - 2
    while lo < hi:  # binary search
        mid = (lo + hi + 1) // 2
        if xs[mid] <= x:
            lo = mid
        else:
            hi = mid - 1
    return lo


def _seg_weight(xs, x: float):
    """(i, w) of x in xs (x clamped), as used by :func:`lerp`."""
    if len(xs) == 1:
        return 0, 0.0
    x = min(max(x, xs[0]), xs[-1])
    i = _segment(xs, x)
    return i, (x - xs[i]) / (xs[i + 1] - xs[i])


@dataclass
class Tables:
    """The controller's tables (the JSON file, see the module docstring); units in the names."""

    Ts_s: float
    omega_d_rad_s: float
    u_min_pct: float
    u_max_pct: float
    ref_margin_low_kpa: float
    ref_margin_high_kpa: float
    ref_filter_stages: int
    freeze_band_kpa: float
    integrator_clip_kpa: float
    actuator_lag_s: float
    meas_filter_tau_s: float
    schedule: dict
    feedforward: dict
    source: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"schema": SCHEMA, "Ts_s": self.Ts_s, "omega_d_rad_s": self.omega_d_rad_s,
                "u_min_pct": self.u_min_pct, "u_max_pct": self.u_max_pct,
                "ref_margin_low_kpa": self.ref_margin_low_kpa,
                "ref_margin_high_kpa": self.ref_margin_high_kpa,
                "ref_filter_stages": self.ref_filter_stages,
                "freeze_band_kpa": self.freeze_band_kpa,
                "integrator_clip_kpa": self.integrator_clip_kpa,
                "actuator_lag_s": self.actuator_lag_s,
                "meas_filter_tau_s": self.meas_filter_tau_s,
                "schedule": self.schedule, "feedforward": self.feedforward, "source": self.source}

    @classmethod
    def from_dict(cls, d: dict) -> "Tables":
        if d.get("schema") != SCHEMA:
            raise ValueError(f"controller tables: schema {d.get('schema')!r}, expected {SCHEMA!r}")
        t = cls(**{k: d[k] for k in ("Ts_s", "omega_d_rad_s", "u_min_pct", "u_max_pct",
                                     "ref_margin_low_kpa", "ref_margin_high_kpa",
                                     "ref_filter_stages", "freeze_band_kpa",
                                     "integrator_clip_kpa", "actuator_lag_s",
                                     "meas_filter_tau_s", "schedule",
                                     "feedforward")},
                source=d.get("source", {}))
        t.validate()
        return t

    def validate(self):
        """Raise ValueError on an inconsistent table (lengths, order, signs)."""
        s, f = self.schedule, self.feedforward
        n = len(s["speeds_rpm"])
        for k in ("K_kpa_per_pct", "zeta", "T_s", "lambda_s", "integral_factor", "tau_ref_s"):
            if len(s[k]) != n:
                raise ValueError(f"schedule.{k}: {len(s[k])} values for {n} speeds")
        if any(b <= a for a, b in zip(s["speeds_rpm"], s["speeds_rpm"][1:])):
            raise ValueError("schedule.speeds_rpm must be strictly increasing")
        if any(k <= 0 for k in s["K_kpa_per_pct"]) or any(x <= 0 for x in s["lambda_s"]):
            raise ValueError("schedule: K and lambda must be > 0")
        if any(x < 0 for x in s["tau_ref_s"]):
            raise ValueError("schedule: tau_ref must be >= 0")
        m = len(f["speeds_rpm"])
        if any(b <= a for a, b in zip(f["speeds_rpm"], f["speeds_rpm"][1:])):
            raise ValueError("feedforward.speeds_rpm must be strictly increasing")
        if len(f["p_low_kpa"]) != m or len(f["p_high_kpa"]) != m or len(f["u_pct"]) != m:
            raise ValueError("feedforward: one p_low, p_high and u row per speed")
        if len({len(r) for r in f["u_pct"]}) != 1 or len(f["u_pct"][0]) < 2:
            raise ValueError("feedforward.u_pct: rows of equal length >= 2")
        if len(f["u_shut_pct"]) != m or any(len(r) != len(f["u_pct"][0]) for r in f["u_shut_pct"]):
            raise ValueError("feedforward.u_shut_pct: one row per speed, as long as the u_pct rows")
        if self.actuator_lag_s < 0:
            raise ValueError("actuator_lag_s must be >= 0")
        if self.meas_filter_tau_s < 0:
            raise ValueError("meas_filter_tau_s must be >= 0")
        if any(g <= 0 for g in s["integral_factor"]):
            raise ValueError("schedule: integral_factor must be > 0")
        if self.Ts_s <= 0 or self.omega_d_rad_s <= 0 or self.ref_filter_stages < 1:
            raise ValueError("Ts, omega_d > 0 and ref_filter_stages >= 1 required")

    @classmethod
    def load(cls, path: str | Path | None = None) -> "Tables":
        return cls.from_dict(json.loads(Path(path or DEFAULT_TABLES).read_text()))

    def save(self, path: str | Path):
        Path(path).write_text(json.dumps(self.to_dict(), indent=1) + "\n")


class BoostController:
    """The per-sample algorithm of the module docstring on a :class:`Tables`.

    ``update(p_ref_kpa, p_ac_kpa, speed_rpm) -> u_wg_pct`` once every ``Ts``.

    Python-only test hook (not part of the tables, not in the Rust port):
    ``ff_error`` scales the feedforward by (1 + ff_error), ramped from 0 at
    ``ff_error_band[0]`` to the full value at ``ff_error_band[1]`` [kPa] if a band
    is given (the "map is wrong at the target, right at the start" robustness case).
    """

    def __init__(self, tables: Tables | None = None, ff_error: float = 0.0, ff_error_band=None):
        self.tables = tables or Tables.load()
        t = self.tables
        self.Ts = float(t.Ts_s)
        self.Tf = 1.0 / float(t.omega_d_rad_s)
        self.u_min, self.u_max = float(t.u_min_pct), float(t.u_max_pct)
        s = t.schedule
        self._sp = [float(x) for x in s["speeds_rpm"]]
        self._Kp, self._Ki, self._Kd = [], [], []
        for K, z, T, lam, g in zip(s["K_kpa_per_pct"], s["zeta"], s["T_s"], s["lambda_s"],
                                   s["integral_factor"]):
            d = lam * K  # eq. 8 (K_i times g)
            self._Kp.append(2.0 * T * z / d)
            self._Ki.append(g / d)
            self._Kd.append(T * T / d)
        self._tau = [float(x) for x in s["tau_ref_s"]]
        f = t.feedforward
        self._fs = [float(x) for x in f["speeds_rpm"]]
        self._plo = [float(x) for x in f["p_low_kpa"]]
        self._phi = [float(x) for x in f["p_high_kpa"]]
        self._u = [[float(x) for x in row] for row in f["u_pct"]]
        self._shut = [[float(x) for x in row] for row in f["u_shut_pct"]]
        m = len(self._u[0])
        self._sk = [k / (m - 1) for k in range(m)]
        self.ff_error = float(ff_error)
        self.ff_error_band = ff_error_band
        self._g_speed = None
        self._a_speed = None
        self.reset()

    # -- tables ----------------------------------------------------------
    def gains_at(self, speed: float):
        """(Kp [%/kPa], Ki [%/(kPa s)], Kd [% s/kPa], tau_ref [s]) at ``speed`` (step 1)."""
        if self._g_speed != speed:
            self._g = (lerp(self._sp, self._Kp, speed), lerp(self._sp, self._Ki, speed),
                       lerp(self._sp, self._Kd, speed), lerp(self._sp, self._tau, speed))
            self._g_speed = speed
        return self._g

    def lam_at(self, speed: float) -> float:
        return lerp(self._sp, self.tables.schedule["lambda_s"], speed)

    def boost_range(self, speed: float):
        """(lo, hi) [kPa]: the steady boost range u_wg can set at ``speed`` (step 2)."""
        return lerp(self._fs, self._plo, speed), lerp(self._fs, self._phi, speed)

    def clamp_ref(self, p_ref: float, speed: float) -> float:
        """r_c [kPa]: the reference clamped to the reachable range (step 2)."""
        lo, hi = self.boost_range(speed)
        t = self.tables
        return min(max(p_ref, lo + t.ref_margin_low_kpa), hi - t.ref_margin_high_kpa)

    def _map(self, rows, p: float, speed: float) -> float:
        """Rows (one per feedforward speed, at s_k) at boost p [kPa] and speed [rpm]:
        normalised pressure along the two neighbouring rows, then linear in speed."""
        i, w = _seg_weight(self._fs, speed)
        lo, hi = self.boost_range(speed)
        s = 0.0 if hi <= lo else min(max((p - lo) / (hi - lo), 0.0), 1.0)
        a = lerp(self._sk, rows[i], s)
        if w == 0.0:
            return a
        b = lerp(self._sk, rows[i + 1], s)
        return a + w * (b - a)

    def ff(self, p: float, speed: float) -> float:
        """FF(p, N) [%] of the module docstring (exact tables, no test error)."""
        return self._map(self._u, p, speed)

    def shut_duty(self, p: float, speed: float) -> float:
        """SHUT(p, N) [%]: the duty that just holds the wastegate on its seat at boost p."""
        return self._map(self._shut, p, speed)

    def bottom_duty(self, speed: float) -> float:
        """u_bot = FF(lo, N) [%]: below it the steady boost cannot fall further (step 8)."""
        if self._a_speed != speed:
            self._a = self.ff(self.boost_range(speed)[0], speed)
            self._a_speed = speed
        return self._a

    def feedforward(self, p_ref: float, speed: float) -> float:
        """FF of the clamped reference [%]: the duty that holds p_ref in steady state."""
        return self.ff(self.clamp_ref(p_ref, speed), speed)

    def _u_ff(self, r: float, speed: float) -> float:
        u = self.ff(r, speed)
        e = self.ff_error
        if e:
            if self.ff_error_band is not None:
                a, b = self.ff_error_band
                e *= min(1.0, max(0.0, (r - a) / (b - a))) if b != a else 1.0
            u *= 1.0 + e
        return u

    # -- state -------------------------------------------------------------
    def reset(self):
        """Clear the state: the next :meth:`update` starts the filter at r_c and y_prev at y."""
        self.x: list | None = None  # reference filter stages [kPa]
        self.I = 0.0
        self.D = 0.0
        self.y_prev: float | None = None
        self.u_lag: float | None = None
        self.y_f: float | None = None  # measurement filter [kPa]
        self.last: dict = {}

    def initialise(self, p_ref: float, p_ac: float, speed: float, u_now: float):
        """Bumpless start at (p_ref, p_ac [kPa], speed): the first output equals u_now [%]."""
        self.reset()
        rc = self.clamp_ref(p_ref, speed)
        self.x = [rc] * self.tables.ref_filter_stages
        self.y_prev = p_ac
        self.y_f = p_ac
        self.u_lag = u_now
        Kp = self.gains_at(speed)[0]
        self.I = _held(u_now - self._u_ff(rc, speed) - Kp * (rc - p_ac))

    def update(self, p_ref_kpa: float, p_ac_kpa: float, speed_rpm: float) -> float:
        """One sample (steps 1-9 of the module docstring) -> u_wg [%]."""
        t = self.tables
        Kp, Ki, Kd, tau = self.gains_at(speed_rpm)
        rc = self.clamp_ref(p_ref_kpa, speed_rpm)
        x = self.x
        if x is None:
            x = self.x = [rc] * t.ref_filter_stages
        else:
            a = self.Ts / (tau + self.Ts)
            x[0] += a * (rc - x[0])
            for k in range(1, len(x)):
                x[k] += a * (x[k - 1] - x[k])
        rf = x[-1]
        uff = self._u_ff(rf, speed_rpm)
        if self.y_f is None:
            self.y_f = p_ac_kpa
        else:
            self.y_f += self.Ts / (t.meas_filter_tau_s + self.Ts) * (p_ac_kpa - self.y_f)
        y = self.y_f
        e = rf - y
        if self.y_prev is None:
            self.y_prev = y
        self.D = _held((self.Tf * self.D - Kd * (y - self.y_prev)) / (self.Tf + self.Ts))
        self.y_prev = y
        v = uff + Kp * e + self.I + self.D
        u = min(max(v, self.u_min), self.u_max)
        moving = abs(rc - rf) > t.freeze_band_kpa and e * (rc - rf) >= 0.0
        if self.u_lag is None:
            self.u_lag = u
        else:
            self.u_lag += self.Ts / (t.actuator_lag_s + self.Ts) * (u - self.u_lag)
        u_shut = self.shut_duty(y, speed_rpm)
        pushes_out = ((max(v, self.u_lag) > min(u_shut, self.u_max) and e > 0)
                      or (v < max(self.bottom_duty(speed_rpm), self.u_min) and e < 0))
        if not moving and not pushes_out:
            clip = t.integrator_clip_kpa
            x = min(max(e, -clip), clip)
            if Kd > 0.0 and abs(rc - rf) <= t.freeze_band_kpa:  # settled reference, T > 0
                T = lerp(self._sp, t.schedule["T_s"], speed_rpm)
                e_pred = e + STALL_HORIZON * T * self.D / Kd
                if e * e_pred > 0.0 and clip < abs(e_pred) <= abs(e):
                    x += STALL_WEIGHT * (e_pred - math.copysign(clip, e_pred))
            self.I = _held(self.I + Ki * self.Ts * x)
        self.last = {"u_ff": uff, "P": Kp * e, "I": self.I, "D": self.D, "v": v, "r_f": rf,
                     "r_c": rc, "clamp": p_ref_kpa - rc, "y_f": y, "frozen": moving, "u_shut": u_shut, "u_lag": self.u_lag,
                     "saturated": pushes_out}
        return u


def is_finite_tables(t: Tables) -> bool:
    """Every number of the tables is finite."""
    def ok(x):
        if isinstance(x, dict):
            return all(ok(v) for v in x.values())
        if isinstance(x, (list, tuple)):
            return all(ok(v) for v in x)
        if isinstance(x, (int, float)):
            return math.isfinite(x)
        return True
    return ok({k: v for k, v in t.to_dict().items() if k != "source"})
