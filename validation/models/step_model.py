"""Identification of the reduced model (paper eq. 7) from open-loop u_wg steps.

G(s) = K / (T^2 s^2 + 2 T zeta s + 1), zeta <= 1, from u_wg [%] to p_ac [kPa].

Zero level = the boost before the step; K [kPa/%] = static gain of the step;
zeta from the overshoot ratio M (zeta = -ln M / sqrt(pi^2 + ln^2 M)); T [s] by
least squares. ``method``:

- ``"paper"``: K static, zeta from the overshoot, T by 1-D least squares;
- ``"lsq"`` (default): K static, zeta and T by joint least squares;
- ``"joint"``: K, zeta and T by one least-squares fit.

Every fit reports R^2 and the RMS residual [kPa].
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import least_squares, minimize_scalar

ZETA_MIN = 0.05


def unit_step_response(t, zeta, T):
    """Unit-step response of 1/(T^2 s^2 + 2 T zeta s + 1) for 0 < zeta <= 1, t >= 0 [s]."""
    tau = np.maximum(np.asarray(t, float), 0.0) / T
    a = np.sqrt(max(0.0, 1.0 - zeta * zeta))
    # sin(a tau)/a written with sinc so that zeta -> 1 is exact
    return 1.0 - np.exp(-zeta * tau) * (np.cos(a * tau) + zeta * tau * np.sinc(a * tau / np.pi))


def zeta_from_overshoot(m: float) -> float:
    """zeta from the overshoot ratio M = overshoot / step size (paper eq. 7); 1 if M <= 0."""
    if m <= 1e-6:
        return 1.0
    lm = np.log(m)
    return float(min(1.0, -lm / np.sqrt(np.pi**2 + lm**2)))


@dataclass
class StepFit:
    """Result of a fit: K [kPa/%], zeta [-], T [s]; r2, rms [kPa]; the step."""

    K: float
    zeta: float
    T: float
    r2: float
    rms: float
    y0: float
    du: float
    overshoot: float  # [kPa], beyond the final value in the step's direction
    t63: float  # [s] first 63.2 % crossing after the step
    method: str
    speed: float = float("nan")

    def model(self, t):
        """The fitted boost [kPa] at times t [s] after the step."""
        return self.y0 + self.K * self.du * unit_step_response(t, self.zeta, self.T)

    def to_dict(self):
        return asdict(self)


def step_characteristics(t, y, y0, y_end):
    """(overshoot [kPa] beyond y_end in the direction of the step, t63 [s])."""
    d = y_end - y0
    sgn = 1.0 if d >= 0 else -1.0
    over = max(0.0, float(np.max(sgn * (y - y_end))))
    idx = np.nonzero(sgn * (y - y0) >= 0.632 * abs(d))[0]
    t63 = float(t[idx[0]]) if len(idx) else float("nan")
    return over, t63


def fit_step(t, y, du, y0=None, method="lsq", tail=0.1):
    """Fit eq. 7 to a step response.

    t [s] from the step instant (t[0] = 0), y [kPa], du [%] the step in u_wg,
    y0 the zero level (default y[0]); the static gain uses the mean of the last
    ``tail`` fraction of the samples as the final value.
    """
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    y0 = float(y[0]) if y0 is None else float(y0)
    ntail = max(3, int(len(y) * tail))
    y_end = float(np.mean(y[-ntail:]))
    K = (y_end - y0) / du
    over, t63 = step_characteristics(t, y, y0, y_end)
    dy = y - y0

    def resid(K_, z, T_):
        return K_ * du * unit_step_response(t, z, T_) - dy

    T_guess = t63 / 2.0 if np.isfinite(t63) and t63 > 0 else 0.2
    if method == "paper":
        z = max(ZETA_MIN, zeta_from_overshoot(over / abs(y_end - y0) if y_end != y0 else 0.0))
        r = minimize_scalar(
            lambda T_: float(np.sum(resid(K, z, T_) ** 2)), bounds=(1e-3, 20.0), method="bounded"
        )
        T = float(r.x)
    elif method == "lsq":
        z0 = min(0.95, max(0.3, zeta_from_overshoot(over / abs(y_end - y0) if y_end != y0 else 0)))
        r = least_squares(
            lambda p: resid(K, p[0], p[1]), x0=[z0, T_guess], bounds=([ZETA_MIN, 1e-3], [1.0, 20.0])
        )
        z, T = map(float, r.x)
    elif method == "joint":
        r = least_squares(
            lambda p: resid(p[0], p[1], p[2]),
            x0=[K, 0.7, T_guess],
            bounds=([-np.inf, ZETA_MIN, 1e-3], [np.inf, 1.0, 20.0]),
        )
        K, z, T = map(float, r.x)
    else:
        raise ValueError(f"unknown method {method!r}")
    e = resid(K, z, T)
    ss_tot = float(np.sum((dy - dy.mean()) ** 2))
    r2 = 1.0 - float(np.sum(e**2)) / ss_tot if ss_tot > 0 else float("nan")
    return StepFit(
        K=float(K),
        zeta=float(z),
        T=float(T),
        r2=r2,
        rms=float(np.sqrt(np.mean(e**2))),
        y0=y0,
        du=float(du),
        overshoot=over,
        t63=t63,
        method=method,
    )


def step_experiment(
    runner, speed, u0, u1, t_pre=0.5, t_post=5.0, dt=0.01, params=None, throttle=100.0
):
    """Open-loop u_wg step u0 -> u1 [%] at t_pre from the steady state of u0; returns the Trace."""
    return runner.run_open_loop(
        lambda t: u0 if t < t_pre - 1e-9 else u1,
        t_pre + t_post,
        dt,
        throttle=throttle,
        speed=speed,
        params=params,
    )


def identify_step_model(
    runner, speed, u0, u1, t_pre=0.5, t_post=5.0, dt=0.01, params=None, method="lsq", signal="p_ac"
):
    """Step the FMU open loop and fit eq. 7 to ``signal``; returns (StepFit, Trace)."""
    tr = step_experiment(runner, speed, u0, u1, t_pre, t_post, dt, params)
    k0 = int(round(t_pre / dt))
    fit = fit_step(tr.t[k0:] - tr.t[k0], tr[signal][k0:], u1 - u0, y0=tr[signal][k0], method=method)
    fit.speed = float(speed)
    return fit, tr
