"""Signal helpers and fit statistics: centred window means and rates, the quality of a
fit, the 95 % confidence intervals of a least-squares fit, two numbers told apart.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import OptimizeResult

#: Confidence level of the intervals: 95 % (two-sided normal quantile).
Z95 = 1.959964


def window_mean(t: np.ndarray, y: np.ndarray, width: float) -> np.ndarray:
    """Centred moving mean of y over a time window ``width`` [s]."""
    c = np.concatenate([[0.0], np.cumsum(y)])
    lo = np.searchsorted(t, t - width / 2, side="left")
    hi = np.searchsorted(t, t + width / 2, side="right")
    return (c[hi] - c[lo]) / (hi - lo)


def window_rate(t: np.ndarray, y: np.ndarray, width: float) -> np.ndarray:
    """Rate of change of y [unit/s]: mean over the next ``width`` s minus mean over
    the previous ``width`` s, divided by the distance of the two windows' mean times
    (noise-robust, exact on a straight line); NaN near the ends."""
    c = np.concatenate([[0.0], np.cumsum(y)])
    ct = np.concatenate([[0.0], np.cumsum(t)])
    k = np.arange(len(t))
    lo = np.searchsorted(t, t - width, side="left")
    hi = np.searchsorted(t, t + width, side="right")
    with np.errstate(invalid="ignore", divide="ignore"):
        after, t_after = (c[hi] - c[k]) / (hi - k), (ct[hi] - ct[k]) / (hi - k)
        before, t_before = (c[k] - c[lo]) / (k - lo), (ct[k] - ct[lo]) / (k - lo)
        rate = (after - before) / (t_after - t_before)
    ok = (t - t[0] >= width) & (t[-1] - t >= width)
    return np.where(ok, rate, np.nan)


def fit_stats(residual: np.ndarray, data: np.ndarray) -> dict[str, float]:
    """RMS of the residual and R² = 1 - SSE/SST."""
    sse = float(np.sum(residual**2))
    sst = float(np.sum((data - np.mean(data)) ** 2))
    return {
        "rms": float(np.sqrt(sse / len(residual))),
        "r2": 1.0 - sse / sst if sst > 0 else float("nan"),
        "n": int(len(residual)),
    }


def confidence(res: OptimizeResult, n_par: int) -> np.ndarray:
    """95 % half-widths of least-squares estimates from the Jacobian at the optimum:
    cov = s²·(JᵀJ)⁻¹, s² = SSE/(n - p)."""
    j = res.jac
    dof = max(len(res.fun) - n_par, 1)
    s2 = float(np.sum(res.fun**2)) / dof
    try:
        cov = np.linalg.inv(j.T @ j) * s2
    except np.linalg.LinAlgError:
        return np.full(n_par, np.inf)
    return Z95 * np.sqrt(np.clip(np.diag(cov), 0.0, None))


def distinct(value: float, limit: float) -> tuple[str, str]:
    """``value`` and ``limit`` with the fewest significant digits (at least 2) that
    tell them apart: (2.03, 2) -> ("2.03", "2"), not ("2", "2")."""
    a = b = ""
    for digits in range(2, 10):
        a, b = f"{value:.{digits}g}", f"{limit:.{digits}g}"
        if a != b:
            break
    return a, b
