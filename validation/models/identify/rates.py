"""How fast a ramp moves (:class:`RampRate`) against what the tool can fit: quasi-static,
or within the lag that the identified eq. 6 covers (:func:`lag_model_limit`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .data import DataError, Measurement, is_uniform
from .dynamics import DynFit
from .limits import P_LAG_TOL, RATE_WINDOW, SMOOTH_LAG, TAU_QS, X_LAG_TOL
from .stats import distinct, window_rate


@dataclass
class RampRate:
    """The largest rates of a ramp over RATE_WINDOW: position [%/s] and p_wg [kPa/s]."""

    m: Measurement
    x: float
    p: float

    @classmethod
    def of(cls, m: Measurement) -> RampRate:
        rx = np.nanmax(np.abs(window_rate(m.t, m["x_wg"], RATE_WINDOW)), initial=0.0)
        rp = np.nanmax(np.abs(window_rate(m.t, m["p_wg"], RATE_WINDOW)), initial=0.0)
        return cls(m, float(rx), float(rp))

    def where(self) -> str:
        return f"{self.m.source}: the ramp at {self.m.speed:.0f} rpm"


#: The quasi-static limits (no lag modelled): position [%/s], p_wg [kPa/s].
X_RATE_QS = X_LAG_TOL / TAU_QS
P_RATE_QS = P_LAG_TOL / TAU_QS


def lag_model_limit(dyn: DynFit) -> float:
    """The position rate [%/s] up to which the identified eq. 6 covers a ramp's lag
    (see :data:`SMOOTH_LAG`): X_LAG_TOL / (SMOOTH_LAG + δτ), δτ the 95 % uncertainty of
    the lag (2 - β)·T from the intervals of β and T."""
    d_tau = dyn.t_const * dyn.ci["beta"] + abs(2.0 - dyn.beta) * dyn.ci["T"]
    return X_LAG_TOL / (SMOOTH_LAG + d_tau)


def check_ramp_rate(r: RampRate, lag_modelled: bool) -> None:
    """Raise :class:`DataError` if the ramp is faster than the tool can fit: p_wg faster
    than quasi-static (the chamber's lag is in no model), or the position faster than
    quasi-static when its lag is not modelled (no steps, or not sampled uniformly)."""
    if r.p > P_RATE_QS:
        v, lim = distinct(r.p, P_RATE_QS)
        raise DataError(
            f"{r.where()} is too fast: p_wg changes by up to {v} kPa/s (limit "
            f"{lim} kPa/s: the actuator chamber's lag of up to {TAU_QS:g} s is in no "
            "model); ramp u_wg more slowly"
        )
    if r.x > X_RATE_QS and not lag_modelled:
        v, lim = distinct(r.x, X_RATE_QS)
        why = (
            "give --steps: the valve's lag is then modelled on the ramps"
            if is_uniform(r.m)
            else "it is not sampled at a constant rate, so the valve's lag cannot be modelled"
        )
        raise DataError(
            f"{r.where()} is not slow enough to be quasi-static: x_wg changes by up "
            f"to {v} %/s (quasi-static: <= {lim} %/s, a lag of up to {TAU_QS:g} s "
            f"costing <= {X_LAG_TOL:g} %-point); ramp u_wg more slowly, or {why}"
        )


def lag_notes(rates: list[RampRate], dyn: DynFit) -> tuple[list[str], list[str]]:
    """(notes, warnings) on the ramps faster than quasi-static, fitted with eq. 6:
    a note when the lag model covers them, a warning beyond its limit."""
    limit = lag_model_limit(dyn)
    notes, warns = [], []
    for r in rates:
        if r.x <= X_RATE_QS:
            continue
        if r.x <= limit:
            v, lim = distinct(r.x, X_RATE_QS)
            notes.append(
                f"{r.where()}: x_wg changes by up to {v} %/s, faster than quasi-static "
                f"({lim} %/s); fitted with the valve's lag from the steps (eq. 6 covers "
                f"up to {limit:.3g} %/s)"
            )
        else:
            v, lim = distinct(r.x, limit)
            warns.append(
                f"{r.where()}: x_wg changes by up to {v} %/s, beyond the {lim} %/s "
                f"that the valve's lag model covers (to {X_LAG_TOL:g} %-point: p_wg "
                f"smoothing {SMOOTH_LAG:g} s + lag uncertainty); fitted, but k, p0 and "
                "A may be biased: ramp u_wg more slowly"
            )
    return notes, warns
