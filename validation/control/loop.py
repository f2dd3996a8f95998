"""The closed loop (FMU + :class:`~validation.control.pid.BoostPID`) and step metrics.

One runner (:func:`run_closed_loop`), one step wrapper (:func:`run_step`) and one
metrics function (:func:`step_metrics`) serve every closed-loop experiment.
The controlled variable is p_ac [kPa]; the loop samples every ``controller.Ts``
and holds u_wg between samples (the FMU's communication step = Ts).
"""

from __future__ import annotations

import math

import numpy as np

from ..core.fmu import OUTPUTS, make_trace

_IDX_PAC = OUTPUTS.index("p_ac")


def run_closed_loop(
    runner,
    controller,
    speed,
    ref_of_t,
    t_end,
    params=None,
    throttle=100.0,
    u_init=None,
    noise_kpa=0.0,
    seed=0,
):
    """Run the loop for t_end [s] from a steady state; returns a Trace (ref in kPa).

    The plant starts at the steady state of ``u_init`` [%] (default: the exact
    feedforward, i.e. ``controller.feedforward(r(0), speed)`` without any
    ``ff_error``) and the controller starts bumplessly from there.
    ``noise_kpa`` > 0 adds white Gaussian noise of that standard deviation to the
    p_ac the controller sees (the recorded p_ac stays the plant's).
    """
    rng = np.random.default_rng(seed) if noise_kpa > 0 else None
    dt = controller.Ts
    n = int(round(t_end / dt))
    r0 = float(ref_of_t(0.0))
    if u_init is None:
        if controller.feedforward is None:
            raise ValueError("u_init needed without feedforward")
        u_init = controller.feedforward(r0, speed)
    u_init = float(min(max(u_init, controller.u_min), controller.u_max))
    runner.reset(u_init, throttle, speed, params)
    y = runner.read_vector()

    def measured(v):
        return v + noise_kpa * rng.standard_normal() if rng is not None else v

    controller.initialise(r0, measured(y[_IDX_PAC]), speed, u_init)
    ys = np.empty((n + 1, len(OUTPUTS)))
    us = np.empty(n + 1)
    rs = np.empty(n + 1)
    ext = {k: np.empty(n + 1) for k in ("u_ff", "I", "D")}
    for k in range(n + 1):
        t = k * dt
        r = float(ref_of_t(t))
        ys[k] = y
        rs[k] = r
        u = controller.update(r, measured(y[_IDX_PAC]), speed)
        us[k] = u
        last = controller.last
        for name, values in ext.items():
            values[k] = last.get(name, math.nan)
        if k == n:
            break
        runner.set_inputs(u_wg=u)
        runner.step(dt)
        y = runner.read_vector()
    return make_trace(np.arange(n + 1) * dt, ys, us, throttle, speed, ref=rs, extra=ext)


def _nan_to_none(x):
    return None if (isinstance(x, float) and not math.isfinite(x)) else x


def step_metrics(t, y, u, t_step, r0, r1, band=1.0, settle_frac=0.02, u_lim=(0.0, 100.0)):
    """Metrics of a reference step r0 -> r1 [kPa] at t_step [s].

    Returns a dict: overshoot_kpa (beyond r1 in the step's direction, >= 0);
    rise_time_s (10-90 % of the step); settling_time_s (after t_step, the last
    entry into r1 +- settle_frac*|r1-r0|; None if it never settles); time_to_band_s
    (the first entry into that band); oscillations
    (after the first crossing of r1, the excursions to either side whose
    extreme lies beyond +-band kPa; a single overshoot beyond the band counts 1);
    swings (those excursions after the first one, i.e. the swings back and on
    once the overshoot, which overshoot_kpa measures, is over: 0 = no oscillation
    beyond +-band); iae_kpa_s (integral of |r - y| after the
    step); saturated (u at a limit after the step); final_error_kpa (mean
    r1 - y over the last 0.5 s); time_to_1kpa_s (the last entry into r1 +- band
    kPa, i.e. within the band from then on; 0 if never outside, None if outside
    at the end); error_at_5s_kpa (r1 - y 5 s after the step, None if the run is
    shorter). Times after the step are rounded to 1 ns, so that a sample 1.2 s after
    the step reads 1.2 and not 1.2000000000000002.
    """
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    u = np.asarray(u, float)
    m = t >= t_step - 1e-9
    tt, yy, uu = np.round(t[m] - t_step, 9), y[m], u[m]
    d = r1 - r0
    sgn = 1.0 if d >= 0 else -1.0
    z = sgn * (yy - r0) / abs(d)  # normalised progress 0 -> 1
    overshoot = max(0.0, float(np.max(sgn * (yy - r1))))

    def first(th):
        idx = np.nonzero(z >= th)[0]
        return float(tt[idx[0]]) if len(idx) else float("nan")

    rise = first(0.9) - first(0.1)
    tol = settle_frac * abs(d)
    inside = np.nonzero(np.abs(yy - r1) <= tol)[0]
    to_band = float(tt[inside[0]]) if len(inside) else float("nan")

    def stays_within(width: float) -> float:
        """Time from which |y - r1| <= width to the end: 0 if always, nan if it ends
        outside."""
        outside = np.nonzero(np.abs(yy - r1) > width)[0]
        if len(outside) == 0:
            return 0.0
        if outside[-1] == len(yy) - 1:
            return float("nan")
        return float(tt[outside[-1] + 1])

    settle = stays_within(tol)
    to_1kpa = stays_within(band)
    k5 = np.nonzero(tt >= 5.0 - 1e-9)[0]
    err5 = float(r1 - yy[k5[0]]) if len(k5) else float("nan")
    osc = swings = 0
    cross = np.nonzero(z >= 1.0)[0]
    if len(cross):
        e = yy[cross[0] :] - r1
        s = np.sign(e)
        # split into runs of constant sign and count the big excursions
        start = 0
        first = True
        for i in range(1, len(e) + 1):
            if i == len(e) or (s[i] != s[start] and s[i] != 0):
                if np.max(np.abs(e[start:i])) > band:
                    osc += 1
                    swings += 0 if first else 1
                first = False
                start = i
    dt = np.diff(tt)
    err = np.abs(r1 - yy)
    iae = float(np.sum(0.5 * (err[1:] + err[:-1]) * dt))
    sat = bool(np.any((uu <= u_lim[0] + 1e-9) | (uu >= u_lim[1] - 1e-9)))
    tail = tt >= tt[-1] - 0.5
    return {
        "overshoot_kpa": overshoot,
        "rise_time_s": _nan_to_none(rise),
        "settling_time_s": _nan_to_none(settle),
        "time_to_band_s": _nan_to_none(to_band),
        "oscillations": int(osc),
        "swings": int(swings),
        "iae_kpa_s": iae,
        "saturated": sat,
        "final_error_kpa": float(np.mean(r1 - yy[tail])),
        "time_to_1kpa_s": _nan_to_none(to_1kpa),
        "error_at_5s_kpa": _nan_to_none(err5),
    }


def run_step(
    runner,
    controller,
    speed,
    r0,
    r1,
    t_pre=1.0,
    t_post=6.0,
    params=None,
    throttle=100.0,
    u_init=None,
    noise_kpa=0.0,
    seed=0,
):
    """A reference step r0 -> r1 [kPa] at t_pre [s]; returns (metrics, Trace).
    ``u_init``, ``noise_kpa``, ``seed``: see :func:`run_closed_loop`."""
    tr = run_closed_loop(
        runner,
        controller,
        speed,
        lambda t: r0 if t < t_pre - 1e-9 else r1,
        t_pre + t_post,
        params=params,
        throttle=throttle,
        u_init=u_init,
        noise_kpa=noise_kpa,
        seed=seed,
    )
    met = step_metrics(tr.t, tr["p_ac"], tr["u_wg"], t_pre, r0, r1)
    return met, tr
