"""One closed-loop run of the system, sampled every Ts (:class:`LoopTrace`), recorded
from an engine stepped one communication step at a time (:func:`record`), and two runs
compared (:func:`max_difference`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np


@dataclass
class LoopTrace:
    """One closed-loop run sampled every Ts: t [s], p_ac and p_ref [kPa], u_wg [%]."""

    engine: str
    t: np.ndarray
    p_ac: np.ndarray
    u_wg: np.ndarray
    p_ref: np.ndarray
    wall_s: float = 0.0


def samples(t_end: float, ts: float, h: float) -> tuple[int, int]:
    """(number of samples after t = 0, communication steps per sample)."""
    m = int(round(ts / h))
    if m < 1 or not math.isclose(m * h, ts, rel_tol=1e-9):
        raise ValueError(f"the base step {h} s does not divide the sample time {ts} s")
    return int(round(t_end / ts)), m


def record(
    engine: str, n: int, m: int, h: float, step, read_y, read_u, wall0: float, at_start: bool = True
) -> LoopTrace:
    """Record n samples of a system stepped by ``step(k)`` (k communication steps):
    ``read_y()`` -> (p_ac, p_ref) [Pa] at t_k, ``read_u()`` -> u_wg [%] one step after t_k
    (the command of the sample at t_k). ``at_start``: read at t = 0 too (else NaN there)."""
    p_ac, u_wg, p_ref = np.empty(n + 1), np.empty(n + 1), np.empty(n + 1)
    p_ac[0], p_ref[0] = read_y() if at_start else (math.nan, math.nan)
    for k in range(n + 1):
        step(1)
        u_wg[k] = read_u()
        if k == n:
            break
        if m > 1:
            step(m - 1)
        p_ac[k + 1], p_ref[k + 1] = read_y()
    return LoopTrace(
        engine, np.arange(n + 1) * m * h, p_ac * 1e-3, u_wg, p_ref * 1e-3, time.time() - wall0
    )


def max_difference(a: LoopTrace, b: LoopTrace) -> float:
    """max |p_ac_a - p_ac_b| [kPa] over the samples both recorded."""
    if len(a.t) != len(b.t) or not np.allclose(a.t, b.t):
        raise ValueError(f"{a.engine} and {b.engine} are sampled differently")
    d = np.abs(a.p_ac - b.p_ac)
    if np.count_nonzero(np.isfinite(d)) < len(d) - 1:
        raise ValueError(f"{a.engine} or {b.engine} has non-finite p_ac samples")
    return float(np.nanmax(d))
