"""The discrete boost PID of the paper's Sec. 3.2.

    u = u_ff(r, N) + Kp e + I + D,   e = r - y  (kPa),  u saturated to [0, 100] %

- fixed sample time ``Ts`` (10 ms default);
- derivative on -y only (set-point weight beta = 0), through a first-order
  low-pass at ``omega_d`` = 20 rad/s, discretised with backward Euler:
  D_k = (Tf D_{k-1} - Kd (y_k - y_{k-1})) / (Tf + Ts), Tf = 1/omega_d;
- conditional integration: the integrator is frozen while the unsaturated output
  is beyond a limit and the error would push it further out;
- gains scheduled over speed (a :class:`~validation.control.imc.GainSchedule` or fixed
  :class:`~validation.control.imc.Gains`); the integrator state is kept in % so gain
  changes do not bump.
"""

from __future__ import annotations

from .imc import Gains

U_MIN, U_MAX = 0.0, 100.0


class BoostPID:
    """Discrete PID with feedforward, D on -y with low-pass, conditional integration.

    Parameters
    ----------
    gains : Gains or callable speed [rpm] -> Gains.
    feedforward : callable (p_ref [kPa], speed [rpm]) -> u_ff [%], or None (u_ff = 0).
    Ts : sample time [s]. omega_d : derivative low-pass corner [rad/s].
    ff_error : relative feedforward error (0.13 = the map reads 13 % high).
    ff_error_band : None = the error applies at every reference; (p_a, p_b) [kPa] =
        the error is zero at p_a and grows linearly to ``ff_error`` at p_b (then
        stays), i.e. the map is "ff_error wrong at p_b" and right at p_a.
    anti_windup : conditional integration on (True) or plain integration (False).
    ff_tau : time constant [s] of a first-order low-pass on the feedforward (a number
        or a callable speed -> tau); 0 = the paper's unfiltered feedforward. Not in the
        paper: :mod:`validation.tuning.lambda_schedule` uses it where lambda alone cannot keep the
        overshoot of an underdamped plant below the target.
    """

    def __init__(
        self,
        gains,
        feedforward=None,
        Ts: float = 0.01,
        omega_d: float = 20.0,
        ff_error: float = 0.0,
        ff_error_band=None,
        anti_windup: bool = True,
        u_min: float = U_MIN,
        u_max: float = U_MAX,
        ff_tau=0.0,
    ):
        self.gains = gains
        self.feedforward = feedforward
        self.Ts = float(Ts)
        self.Tf = 1.0 / float(omega_d)
        self.ff_error = float(ff_error)
        self.ff_error_band = ff_error_band
        self.anti_windup = bool(anti_windup)
        self.u_min, self.u_max = float(u_min), float(u_max)
        self.ff_tau = ff_tau
        self._g_cache = None
        self._ff_cache = None
        self.reset()

    def gains_at(self, speed: float) -> Gains:
        if not callable(self.gains):
            return self.gains
        if self._g_cache is None or self._g_cache[0] != speed:  # speed rarely changes
            self._g_cache = (speed, self.gains(speed))
        return self._g_cache[1]

    def u_ff(self, r: float, speed: float) -> float:
        """Feedforward [%] including the configured error."""
        if self.feedforward is None:
            return 0.0
        key = (r, speed)
        if self._ff_cache is not None and self._ff_cache[0] == key:  # r is piecewise constant
            return self._ff_cache[1]
        v = self._u_ff(r, speed)
        self._ff_cache = (key, v)
        return v

    def _u_ff(self, r, speed):
        e = self.ff_error
        if e and self.ff_error_band is not None:
            a, b = self.ff_error_band
            e *= min(1.0, max(0.0, (r - a) / (b - a))) if b != a else 1.0
        return self.feedforward(r, speed) * (1.0 + e)

    def reset(self, integrator: float = 0.0, y: float | None = None):
        """Clear the state; optionally preset the integrator [%] and the last measurement [kPa]."""
        self.I = float(integrator)
        self.D = 0.0
        self.uf = None  # filtered feedforward [%]
        self.y_prev = y
        self.saturated = False
        self.last = {}

    def initialise(self, r: float, y: float, speed: float, u_now: float):
        """Bumpless start: preset the integrator so that the first output equals ``u_now`` [%]."""
        g = self.gains_at(speed)
        self.reset(integrator=u_now - self.u_ff(r, speed) - g.Kp * (r - y), y=y)
        self.uf = self.u_ff(r, speed)

    def update(self, r: float, y: float, speed: float) -> float:
        """One sample: reference r and measurement y [kPa] at speed [rpm] -> u_wg [%]."""
        g = self.gains_at(speed)
        e = r - y
        if self.y_prev is None:
            self.y_prev = y
        self.D = (self.Tf * self.D - g.Kd * (y - self.y_prev)) / (self.Tf + self.Ts)
        self.y_prev = y
        uff = self.u_ff(r, speed)
        tau = self.ff_tau(speed) if callable(self.ff_tau) else self.ff_tau
        if tau and tau > 0 and self.uf is not None:
            self.uf += self.Ts / (tau + self.Ts) * (uff - self.uf)
            uff = self.uf
        else:
            self.uf = uff
        v = uff + g.Kp * e + self.I + self.D
        u = min(max(v, self.u_min), self.u_max)
        self.saturated = u != v
        pushes_out = (v > self.u_max and e > 0) or (v < self.u_min and e < 0)
        if not (self.anti_windup and pushes_out):
            self.I += g.Ki * self.Ts * e
        self.last = {"u_ff": uff, "P": g.Kp * e, "I": self.I, "D": self.D, "v": v}
        return u
