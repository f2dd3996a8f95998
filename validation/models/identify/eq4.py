"""Eq. 4 on the ramps: u_min, u_max and the curvature kappa of the actuator pressure's
shape, by least squares with both continuity constraints built in.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ..actuator import actuator_pressure
from .data import DataError
from .limits import END_SHARE, MIN_SPAN_KPA
from .stats import confidence, fit_stats


@dataclass
class Eq4Fit:
    u_min: float
    u_max: float
    kappa: float
    ci: dict[str, float]
    stats: dict[str, float]


def fit_eq4(
    u: np.ndarray, p_ac: np.ndarray, p_bc: np.ndarray, p_wg: np.ndarray, source: str = "ramps"
) -> Eq4Fit:
    """Eq. 4 by least squares on p_wg: (u_min, u_max, κ), continuity built in.

    For fixed (u_min, u_max) the model is linear in κ, so a grid over the two
    limits with κ solved exactly gives the start; a joint least-squares refines it.
    """
    keep = np.abs(p_bc - p_ac) > MIN_SPAN_KPA
    if keep.sum() < 20:
        raise DataError(
            f"{source}: p_ac and p_bc never differ by more than {MIN_SPAN_KPA:g} kPa: "
            "eq. 4 needs boost"
        )
    u, p_ac, p_bc, p_wg = u[keep], p_ac[keep], p_bc[keep], p_wg[keep]
    d, y = p_bc - p_ac, p_wg - p_ac

    def kappa_for(lo: float, hi: float, idx: np.ndarray) -> tuple[float, float]:
        s = np.clip((u[idx] - lo) / (hi - lo), 0.0, 1.0)
        base, phi = d[idx] * s, d[idx] * (s - s * s)
        den = float(phi @ phi)
        kap = float(phi @ (y[idx] - base)) / den if den > 0 else 0.0
        r = y[idx] - base - kap * phi
        return kap, float(r @ r)

    sub = np.arange(0, len(u), max(1, len(u) // 4000))
    best = (np.inf, 0.0, 0.0, 0.0)
    for lo in np.arange(0.0, 60.0, 1.0):
        for hi in np.arange(lo + 10.0, 100.5, 1.0):
            kap, sse = kappa_for(lo, hi, sub)
            if sse < best[0]:
                best = (sse, lo, hi, kap)

    def resid(th: np.ndarray) -> np.ndarray:
        return actuator_pressure(u, p_ac, p_bc, th[0], th[1], th[2]) - p_wg

    # bounds: the FMU needs u_min > 0; |κ| > 1 would make p_wg non-monotone in u_wg
    lower, upper = np.array([0.01, 1.0, -1.0]), np.array([99.0, 100.0, 1.0])
    res = least_squares(
        resid,
        x0=np.clip([best[1], best[2], best[3]], lower, upper),
        x_scale=[1.0, 1.0, 0.1],
        bounds=(lower, upper),
    )
    lo, hi, kap = (float(v) for v in res.x)
    n_lo, n_hi = int(np.sum(u < lo)), int(np.sum(u > hi))
    if n_lo < END_SHARE * len(u):
        raise DataError(
            f"{source}: the ramps do not go below u_min ({lo:.1f} %, {n_lo} samples): "
            "ramp u_wg down to 0 %"
        )
    if n_hi < END_SHARE * len(u):
        raise DataError(
            f"{source}: the ramps do not reach u_max ({hi:.1f} %, {n_hi} samples) where "
            "p_wg = p_bc: start the ramps at 100 %"
        )
    ci = confidence(res, 3)
    return Eq4Fit(
        lo,
        hi,
        kap,
        dict(zip(("u_min", "u_max", "kappa"), map(float, ci))),
        fit_stats(res.fun, p_wg),
    )
