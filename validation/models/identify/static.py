"""Eqs. 1-3 on the ramps (the static position): k and p0 per speed, in the model's speed
form, and the oscillation amplitude A; refitted with eq. 6 applied
(:func:`fit_static_global`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from ..actuator import X_MAX, opening_pressure, position_unclamped, small_opening
from .data import DataError, Measurement, is_uniform
from .limits import P0_RANGE, RAMP_SMOOTH, RATE_WINDOW, X_OPEN
from .stats import Z95, confidence, fit_stats, window_mean


@dataclass
class SpeedFit:
    speed: float
    k: float
    p0: float
    amp: float
    ci: dict[str, float]
    stats: dict[str, float]


@dataclass
class StaticFit:
    per_speed: list[SpeedFit]
    k: float
    p0_ref: float
    p0_slope: float
    amp: float
    n_lo: float
    n_hi: float
    ci: dict[str, float]
    stats: dict[str, float]
    closing_stats: dict[str, float]
    notes: list[str] = field(default_factory=list)
    dynamic: bool = False  # fitted with eq. 6 applied (the refinement after the steps)


def _static_start(p: np.ndarray, x: np.ndarray) -> tuple[float, float]:
    """(k, p0) from a straight line through the clearly open samples (which must
    span at least 2 kPa of p_wg), else k = 1 %/kPa through the opening point."""
    for thr in (8.0, 4.0, 2.0):
        sel = x > thr
        if sel.sum() >= 30 and np.ptp(p[sel]) > 2.0:
            k, c = np.polyfit(p[sel], x[sel], 1)
            if 0.01 < k < 50.0:
                return float(k), float(-c / k)
    opening = p[x > 1.0]
    return 1.0, float(np.min(opening)) if opening.size else float(np.max(p))


def fit_static(runs: list[Measurement], n_lo: float, n_hi: float) -> StaticFit:
    """Eqs. 1-3 on quasi-static ramps: per speed (k_N, p0_N, A_N), then the
    model's form (k, p0_ref, slope, A) jointly on all speeds."""
    by_speed: dict[float, list[Measurement]] = {}
    for m in runs:
        by_speed.setdefault(round(m.speed, -1), []).append(m)
    per = []
    for n, ms in sorted(by_speed.items()):
        p = np.concatenate([window_mean(m.t, m["p_wg"], RAMP_SMOOTH) for m in ms])
        x = np.concatenate([m["x_wg"] for m in ms])
        x_avg = max(float(np.max(window_mean(m.t, m["x_wg"], RATE_WINDOW))) for m in ms)
        if x_avg < X_OPEN:
            raise DataError(
                f"{ms[0].source}: at {n:.0f} rpm the wastegate never opens (x_wg at most "
                f"{x_avg:.2f} %): k and p0 cannot be found there; leave this speed out "
                "or lower u_wg further"
            )
        k0, p00 = _static_start(p, x)

        def resid(th: np.ndarray, p: np.ndarray = p, x: np.ndarray = x) -> np.ndarray:
            return small_opening(th[0] * (p - th[1]), th[2]) - x

        lower, upper = np.array([1e-3, P0_RANGE[0], 0.0]), np.array([100.0, P0_RANGE[1], 50.0])
        res = least_squares(
            resid,
            x0=np.clip([k0, p00, 2.0], lower, upper),
            x_scale=[0.1, 1.0, 1.0],
            bounds=(lower, upper),
        )
        ci = confidence(res, 3)
        per.append(
            SpeedFit(
                float(n),
                *map(float, res.x),
                dict(zip(("k", "p0", "amp"), map(float, ci))),
                fit_stats(res.fun, x),
            )
        )
    return fit_static_global(runs, per, n_lo, n_hi)


def fit_static_global(
    runs: list[Measurement],
    per: list[SpeedFit],
    n_lo: float,
    n_hi: float,
    dyn: tuple[float, float] | None = None,
    start: tuple[float, float, float, float] | None = None,
) -> StaticFit:
    """Eqs. 1-3 in the model's speed form, jointly on all ramps: (k, p0_ref, slope, A).

    With ``dyn`` = (β, T) the valve position x̄ first moves with eq. 6 and then
    oscillates and saturates at the seat (eqs. 2-3 on H(s)·x̄, the physical order
    for measured data): the finite ramp rate's lead/lag is then modelled rather
    than a bias (uniformly sampled ramps only; others stay static). Far from the
    seat this is the FMU's H(s)·x_s; near it, on a slow ramp, the two orders
    differ by the lead/lag alone.
    """
    segs = []
    for m in runs:
        h = float(np.median(np.diff(m.t)))
        segs.append(
            (window_mean(m.t, m["p_wg"], RAMP_SMOOTH), m["x_wg"], m.speed, h, is_uniform(m))
        )
    p = np.concatenate([s[0] for s in segs])
    x = np.concatenate([s[1] for s in segs])
    speed = np.concatenate([np.full(len(s[0]), s[2]) for s in segs])
    notes = []
    ns = np.array([f.speed for f in per])
    p0s = np.array([f.p0 for f in per])
    basis = np.clip(ns, n_lo, n_hi) - n_lo
    fit_slope = bool(np.ptp(basis) > 0)
    if fit_slope:
        slope0, ref0 = np.polyfit(basis, p0s, 1)
    else:
        slope0, ref0 = 0.0, float(np.mean(p0s))
        notes.append(
            f"all ramp speeds lie on one side of the p0(N) breakpoints {n_lo:.0f}-"
            f"{n_hi:.0f} rpm: the slope of p0(N) cannot be found and is kept at 0"
        )

    def model(th: np.ndarray) -> np.ndarray:
        slope = th[2] if fit_slope else 0.0
        out = []
        for ps, _, n, h, uniform in segs:
            x_bar = th[0] * (ps - opening_pressure(n, th[1], slope, n_lo, n_hi))
            if dyn and uniform:  # the valve moves with eq. 6, its oscillation saturates at the seat
                x_bar = position_unclamped(x_bar, dyn[0], dyn[1], h)
            out.append(np.minimum(small_opening(x_bar, th[3]), X_MAX))
        return np.concatenate(out)

    x0 = (
        list(start)
        if start
        else [np.mean([f.k for f in per]), ref0, slope0, np.mean([f.amp for f in per])]
    )
    lower = np.array([1e-3, P0_RANGE[0], -1.0, 0.0])
    upper = np.array([100.0, P0_RANGE[1], 1.0, 50.0])
    res = least_squares(
        lambda th: model(th) - x,
        x0=np.clip(x0, lower, upper),
        x_scale=[0.1, 1.0, 1e-3, 1.0],
        bounds=(lower, upper),
    )
    k, ref, slope, amp = (float(v) for v in res.x)
    ci = dict(zip(("k", "p0_ref", "p0_slope", "amp"), map(float, confidence(res, 4))))
    x_bar = k * (p - opening_pressure(speed, ref, slope, n_lo, n_hi))
    near = np.abs(x_bar) < 2.0 * max(amp, 0.5)
    ks = np.array([f.k for f in per])
    kci = np.array([f.ci["k"] for f in per])
    if np.any(np.abs(ks - k) > 3.0 * np.maximum(kci / Z95, 1e-12) + 0.02 * k):
        notes.append(
            "k differs between speeds by more than its uncertainty: the model's constant "
            "k is a compromise (see the per-speed table)"
        )
    return StaticFit(
        per,
        k,
        ref,
        slope,
        amp,
        n_lo,
        n_hi,
        ci,
        fit_stats(res.fun, x),
        fit_stats(res.fun[near], x[near]) if near.sum() > 2 else {},
        notes,
        dynamic=dyn is not None,
    )
