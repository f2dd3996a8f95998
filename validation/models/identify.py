"""Actuator identification from test-bench data: the paper's method as a tool.

``python -m validation identify --ramps FILE.csv [...] [--steps FILE.csv ...]
--out PARAMS.json [--plot DIR]`` fits the actuator model of
:mod:`validation.models.actuator` to measurements and writes a parameter set the FMU
loads (the starting set, by default the shipped baseline, with the identified
keys replaced), a text report (``PARAMS.report.txt``), the same as data
(``PARAMS.fit.json``: estimates, 95 % intervals, fit quality) and, with
``--plot``, the figures laid out like the paper's Figs. 5-7 and 9.

Data: CSV files whose header names each column with its unit in brackets:
``time [s]``, ``speed [rpm]``, ``u_wg [%]``, ``p_ac``, ``p_bc``, ``p_wg`` (in
``[Pa]``, ``[kPa]`` or ``[bar]``), ``x_wg [%]``; other columns are ignored.
Row k holds the outputs sampled at t_k and the duty cycle applied from t_k on.
Several speeds may share one file (each contiguous run of one speed is one
experiment) or come in several files.

- Ramps (wide-open throttle, u_wg slowly through its whole range), for
  eq. 4: u_min, u_max and the curvature κ by least squares with both continuity
  constraints built in (the shape G(s) = (1 + κ)·s - κ·s² is 0 at u_min and 1
  at u_max by construction), with 95 % confidence intervals; eq. 1: k and p0 per
  speed, then in the model's speed form (k constant, p0 = p0_ref + slope·(N_c -
  N_lo), N_c = clamp(N, N_lo, N_hi) with the breakpoints of the starting set);
  eqs. 2-3: the oscillation amplitude A, which only the region near closing
  (|x̄| < A) shows.
- Steps (u_wg steps from a steady state), for eq. 6: β and T by least squares of
  the model's position response on the measured one, driven by the identified
  static chain (without position data: of the FMU's boost on the measured boost).
  Then eqs. 1-3 are refitted on the ramps with eq. 6 applied (the ramp's finite
  rate modelled, not a bias), and eq. 6 once more. Ramps faster than quasi-static
  in position are then fitted too, up to the rate that this lag model covers
  (:func:`lag_model_limit`, about 15 %/s) and with a warning beyond it.

Bad data stops the tool with one line naming the problem (:class:`DataError`):
a missing column, an unknown unit, non-finite values, a speed where the
wastegate never opens, a ramp faster than the tool can fit (p_wg faster than
quasi-static, or the position faster than quasi-static without steps), data that does not reach
u_min or u_max, a step file without a step or not starting at rest.
"""

from __future__ import annotations

import json
import re
import shutil
import tempfile
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import OptimizeResult, least_squares

from ..core.fmu import FmuRunner
from ..core.plots import figure
from .actuator import (
    ACTUATOR_KEYS,
    X_MAX,
    Actuator,
    actuator_pressure,
    opening_pressure,
    position_response,
    position_unclamped,
    shape,
    small_opening,
)
from .synth import fmu_with_params

#: Unit factors to the units used here (s, rpm, %, kPa).
UNITS: dict[str, dict[str, float]] = {
    "time": {"s": 1.0, "ms": 1e-3},
    "speed": {"rpm": 1.0, "1/min": 1.0},
    "u_wg": {"%": 1.0},
    "x_wg": {"%": 1.0},
    "p_ac": {"Pa": 1e-3, "kPa": 1.0, "bar": 100.0},
    "p_bc": {"Pa": 1e-3, "kPa": 1.0, "bar": 100.0},
    "p_wg": {"Pa": 1e-3, "kPa": 1.0, "bar": 100.0},
}
RAMP_COLUMNS = ("time", "speed", "u_wg", "p_ac", "p_bc", "p_wg", "x_wg")
STEP_COLUMNS = ("time", "speed", "u_wg", "p_ac", "p_bc")
#: FMI names of the eq. 6 parameters (the boost-based fit sets them on the FMU).
FMI_BETA, FMI_T = "beta_wg", "T_wg"

#: Quasi-static ramps: the position lag |2 - β|·T of eq. 6 and the lag of the
#: actuator chamber pressure are taken to stay below TAU_QS [s]; a ramp is
#: quasi-static when that lag costs at most X_LAG_TOL [%-points] of position and
#: P_LAG_TOL [kPa] of p_wg, i.e. |dx_wg/dt| <= 2 %/s and |dp_wg/dt| <= 3 kPa/s
#: (rates over RATE_WINDOW [s], which averages the sensor noise away).
TAU_QS = 0.5
X_LAG_TOL = 1.0
P_LAG_TOL = 1.5
RATE_WINDOW = 1.0
#: A speed "opens" the wastegate when the position (averaged over RATE_WINDOW)
#: exceeds X_OPEN [%]: below that k and p0 cannot be separated from A and noise.
X_OPEN = 1.0
#: Samples with |p_bc - p_ac| below this [kPa] say nothing about eq. 4's shape.
MIN_SPAN_KPA = 5.0
#: Smoothing of the pressures on ramps [s] (quasi-static: removes the sensor
#: noise from the regressor of eq. 1) and on steps [samples] (short: the boost moves).
RAMP_SMOOTH = 0.5
STEP_SMOOTH = 5
#: With steps the valve's lag is modelled on the ramps (eqs. 1-3 refitted with eq. 6
#: applied, :func:`fit_static_global`), so the position's rate no longer costs
#: |2 - β|·T·rate. What it still costs (the "lag" the model does not cover, per unit rate):
#: - the centred mean of p_wg over RAMP_SMOOTH = W: exact on a straight ramp, off by at
#:   most rate·W/8 where the slope changes from 0 to the rate (at u_max, where p_wg starts
#:   to move; the mean over [-W/2, W/2] of max(0, r·t) is r·W/8), i.e. SMOOTH_LAG = W/8 s;
#: - the uncertainty of the identified lag τ = (2 - β)·T: δτ = T·δβ + |2 - β|·δT (95 %).
#: The lag model covers a ramp while these cost at most X_LAG_TOL:
#: |dx_wg/dt| <= X_LAG_TOL / (SMOOTH_LAG + δτ), about 15 %/s (:func:`lag_model_limit`);
#: beyond it the ramps are still fitted, with a warning. The chamber-pressure lag is in no
#: model (steps carry no p_wg), so the p_wg limit holds with steps too.
SMOOTH_LAG = RAMP_SMOOTH / 8
#: A step must start with this much time at constant u_wg [s] (the model starts at rest).
REST_TIME = 0.5
#: Minimal share of ramp samples below u_min and above u_max (else that end is not seen).
END_SHARE = 0.005
#: Range of the opening pressure p0 [kPa] (the FMU's range of p0_ref).
P0_RANGE = (50.0, 500.0)
#: Confidence level of the intervals: 95 % (two-sided normal quantile).
Z95 = 1.959964


class DataError(ValueError):
    """Measurements that cannot be used; the message names the problem in one line."""


# ---------------------------------------------------------------- reading data
@dataclass
class Measurement:
    """One contiguous run at one speed, in s, rpm, %, kPa."""

    source: str
    speed: float
    data: dict[str, np.ndarray]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[name]

    @property
    def t(self) -> np.ndarray:
        return self.data["time"]


_HEADER = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[([^\]]*)\])?\s*$")


def read_csv(
    path: str | Path, required: tuple[str, ...], optional: tuple[str, ...] = ()
) -> dict[str, np.ndarray]:
    """Read a measurement CSV into arrays in s, rpm, %, kPa (see the module docstring)."""
    path = Path(path)
    if not path.is_file():
        raise DataError(f"{path}: no such file")
    with open(path, encoding="utf-8") as f:
        header = f.readline().strip()
    names: dict[str, tuple[int, str | None]] = {}
    for i, col in enumerate(header.split(",")):
        m = _HEADER.match(col)
        if m is None:
            raise DataError(f"{path}: cannot read column header {col!r} (write 'name [unit]')")
        names[m.group(1)] = (i, None if m.group(2) is None else m.group(2).strip())
    missing = [c for c in required if c not in names]
    if missing:
        raise DataError(
            f"{path}: missing column(s) {', '.join(missing)} (have: {', '.join(names) or 'none'})"
        )
    try:
        raw = np.loadtxt(path, delimiter=",", skiprows=1, dtype=float, ndmin=2)
    except ValueError as exc:
        raise DataError(
            f"{path}: non-numeric or missing value: {str(exc).splitlines()[-1].strip()}"
        ) from None
    if raw.size == 0:
        raise DataError(f"{path}: no data rows")
    out: dict[str, np.ndarray] = {}
    for name in required + tuple(o for o in optional if o in names):
        i, unit = names[name]
        if unit is None:
            raise DataError(
                f"{path}: column {name!r} has no unit (write e.g. "
                f"'{name} [{next(iter(UNITS[name]))}]')"
            )
        if unit not in UNITS[name]:
            raise DataError(
                f"{path}: unknown unit {unit!r} for {name!r} (known: {', '.join(UNITS[name])})"
            )
        col = raw[:, i] * UNITS[name][unit]
        bad = np.flatnonzero(~np.isfinite(col))
        if bad.size:
            raise DataError(
                f"{path}: non-finite value in column {name!r} at data row "
                f"{bad[0] + 1} ({bad.size} such rows)"
            )
        out[name] = col
    t = out["time"]
    if np.any(np.diff(t) <= 0):
        k = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 2
        raise DataError(f"{path}: time is not strictly increasing (data row {k})")
    return out


def split_by_speed(path: str | Path, data: dict[str, np.ndarray]) -> list[Measurement]:
    """The contiguous runs of one engine speed (to 1 %) in a file."""
    n = data["speed"]
    edges = [0]
    for k in range(1, len(n)):
        if abs(n[k] - n[edges[-1]]) > 0.01 * max(abs(n[edges[-1]]), 1.0):
            edges.append(k)
    edges.append(len(n))
    runs = []
    for a, b in zip(edges[:-1], edges[1:]):
        if b - a < 10:
            raise DataError(f"{path}: only {b - a} samples at {n[a]:.0f} rpm (rows {a + 1}-{b})")
        runs.append(
            Measurement(str(path), float(np.mean(n[a:b])), {k: v[a:b] for k, v in data.items()})
        )
    return runs


def load(
    paths: list[str | Path], required: tuple[str, ...], optional: tuple[str, ...] = ()
) -> list[Measurement]:
    """All runs of all files."""
    return [m for p in paths for m in split_by_speed(p, read_csv(p, required, optional))]


# --------------------------------------------------------------- signal helpers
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


def is_uniform(m: Measurement) -> bool:
    """Sampled at a constant rate (to 1 %): eq. 6 is applied to such ramps only."""
    dt = np.diff(m.t)
    h = float(np.median(dt))
    return bool(np.max(np.abs(dt - h)) <= 0.01 * h)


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


# ----------------------------------------------------------------- eq. 4 (p_wg)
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


# ------------------------------------------------------ eqs. 1-3 (static position)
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


# ------------------------------------------------------- eq. 6 (position dynamics)
@dataclass
class DynFit:
    beta: float
    t_const: float
    ci: dict[str, float]
    stats: dict[str, float]
    runs: list[tuple[Measurement, np.ndarray]]  # (run, model signal)
    signal: str = "x_wg"  # the signal fitted: the position, or p_ac without position data


def step_inputs(m: Measurement, act: Actuator) -> tuple[np.ndarray, float]:
    """x_s[k] of the identified static chain, held over [t_k, t_k+1), and the sample time."""
    h = float(np.median(np.diff(m.t)))
    p_ac = np.convolve(m["p_ac"], np.ones(STEP_SMOOTH) / STEP_SMOOTH, mode="same")
    p_bc = np.convolve(m["p_bc"], np.ones(STEP_SMOOTH) / STEP_SMOOTH, mode="same")
    half = STEP_SMOOTH // 2
    p_ac[:half], p_ac[-half:] = m["p_ac"][:half], m["p_ac"][-half:]
    p_bc[:half], p_bc[-half:] = m["p_bc"][:half], m["p_bc"][-half:]
    return act.static(m["u_wg"], p_ac, p_bc, m.speed), h


def _check_steps(m: Measurement) -> float:
    """The sample time of a step run; raise unless it holds a step from rest."""
    u = m["u_wg"]
    jumps = np.flatnonzero(np.abs(np.diff(u)) > 1.0)
    if jumps.size == 0:
        raise DataError(f"{m.source}: no u_wg step (> 1 %-point) at {m.speed:.0f} rpm")
    if m.t[jumps[0]] - m.t[0] < REST_TIME:
        raise DataError(
            f"{m.source}: the step data at {m.speed:.0f} rpm must start with "
            f"{REST_TIME:g} s at constant u_wg (the model starts at rest)"
        )
    dt = np.diff(m.t)
    h = float(np.median(dt))
    if np.max(np.abs(dt - h)) > 0.01 * h:
        raise DataError(
            f"{m.source}: the step data at {m.speed:.0f} rpm is not sampled at a constant rate"
        )
    return h


def _fit_beta_t(
    resid: Callable[[np.ndarray], np.ndarray], diff_step: float | None = None
) -> OptimizeResult:
    """Least squares over (β, T) from the best of a small grid of starts."""
    starts = [(b, t) for b in (1.5, 2.5, 4.0) for t in (0.1, 0.25, 0.5)]
    x0 = min(starts, key=lambda th: float(np.sum(resid(th) ** 2)))
    return least_squares(
        resid, x0=x0, bounds=([1.0 + 1e-6, 1e-3], [20.0, 10.0]), diff_step=diff_step
    )


def fit_dynamics(runs: list[Measurement], act: Actuator) -> DynFit:
    """Eq. 6 from the position: (β, T) by least squares of the model position on
    the measured one, the model driven by the identified static chain."""
    prepared = []
    for m in runs:
        _check_steps(m)
        x_s, h = step_inputs(m, act)
        prepared.append((m, x_s, h))
    x_all = np.concatenate([m["x_wg"] for m, _, _ in prepared])

    def model(th: np.ndarray) -> list[np.ndarray]:
        return [position_response(x_s, th[0], th[1], h) for _, x_s, h in prepared]

    def resid(th: np.ndarray) -> np.ndarray:
        return np.concatenate(model(th)) - x_all

    res = _fit_beta_t(resid)
    beta, tc = (float(v) for v in res.x)
    ci = dict(zip(("beta", "T"), map(float, confidence(res, 2))))
    return DynFit(
        beta,
        tc,
        ci,
        fit_stats(res.fun, x_all),
        [(m, y) for (m, _, _), y in zip(prepared, model(res.x))],
    )


def fit_dynamics_boost(runs: list[Measurement], params: dict, fmu: Path) -> DynFit:
    """Eq. 6 from the boost, without position data: (β, T) by least squares of the
    FMU's p_ac (the whole engine, with ``params``) on the measured p_ac.

    The FMU's steady boost before the first step is aligned with the data's (a
    constant offset per run, like the paper's bias removal before comparing
    transients); the rest of the engine model must match the engine.
    """
    hs = [_check_steps(m) for m in runs]
    tmp = Path(tempfile.mkdtemp(prefix="identify-"))
    runner = FmuRunner(fmu_with_params(Path(fmu), params, tmp / "engine.fmu"))
    try:
        for name in (FMI_BETA, FMI_T):
            if not runner.has(name):
                raise DataError(
                    f"{fmu}: the FMU has no parameter {name!r}: cannot fit eq. 6 on boost"
                )
        p_all = np.concatenate([m["p_ac"] for m in runs])

        def model(th: np.ndarray) -> list[np.ndarray]:
            out = []
            for m, h in zip(runs, hs):
                u = m["u_wg"]
                n = len(u)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    tr = runner.run_open_loop(
                        lambda t: u[min(int(round(t / h)), n - 1)],
                        (n - 1) * h,
                        dt=h,
                        throttle=100.0,
                        speed=m.speed,
                        params={FMI_BETA: float(th[0]), FMI_T: float(th[1])},
                    )
                y = tr["p_ac"][:n]
                rest = m.t - m.t[0] < REST_TIME
                out.append(y + float(np.mean(m["p_ac"][rest] - y[rest])))
            return out

        def resid(th: np.ndarray) -> np.ndarray:
            return np.concatenate(model(th)) - p_all

        res = _fit_beta_t(resid, diff_step=1e-3)
        beta, tc = (float(v) for v in res.x)
        ci = dict(zip(("beta", "T"), map(float, confidence(res, 2))))
        fits = model(res.x)
    finally:
        runner.close()
        shutil.rmtree(tmp, ignore_errors=True)
    return DynFit(beta, tc, ci, fit_stats(res.fun, p_all), list(zip(runs, fits)), signal="p_ac")


# -------------------------------------------------------------------- the tool
@dataclass
class Identification:
    eq4: Eq4Fit
    static: StaticFit
    dyn: DynFit | None
    params: dict
    identified: list[str]
    warnings: list[str] = field(default_factory=list)  # data beyond what the model covers


def identify(
    ramp_files: list[str | Path],
    step_files: list[str | Path],
    base: dict,
    fmu: Path | None = None,
    progress=None,
) -> Identification:
    """The whole chain; ``base`` is the starting parameter set (JSON units). Steps
    without ``x_wg`` are fitted on boost through ``fmu`` (:func:`fit_dynamics_boost`).
    ``progress(stage)`` is told each stage."""
    progress = progress or (lambda stage: None)
    progress("reading the ramps")
    ramps = load(ramp_files, RAMP_COLUMNS)
    rates = [RampRate.of(m) for m in ramps]
    for r in rates:
        check_ramp_rate(r, lag_modelled=bool(step_files) and is_uniform(r.m))
    cat = {c: np.concatenate([m[c] for m in ramps]) for c in ("u_wg", "p_ac", "p_bc", "p_wg")}
    src = ", ".join(sorted({str(Path(m.source).name) for m in ramps}))
    progress("eq. 4 on the ramps")
    eq4 = fit_eq4(cat["u_wg"], cat["p_ac"], cat["p_bc"], cat["p_wg"], src)
    progress("eqs. 1-3 per speed")
    st = fit_static(ramps, float(base["n_p0_lo"]), float(base["n_p0_hi"]))
    act = Actuator.from_json(base)
    act.u_min, act.u_max, act.kappa = eq4.u_min, eq4.u_max, eq4.kappa
    act.k_wg, act.p0_ref, act.p0_slope, act.amp_a = st.k, st.p0_ref, st.p0_slope, st.amp
    keys = ["u_min", "u_max", "kappa", "k_wg", "p0_ref", "p0_slope", "amp_a"]
    params = dict(base)
    dyn, warns = None, []
    if step_files:
        steps = load(step_files, STEP_COLUMNS, ("x_wg",))
        by_position = all("x_wg" in m.data for m in steps)
        if not by_position and (fmu is None or not Path(fmu).is_file()):
            raise DataError(
                f"steps without x_wg are fitted on boost through the engine FMU, "
                f"which was not found ({fmu}); give --fmu"
            )

        def fit_eq6() -> DynFit:
            if by_position:
                return fit_dynamics(steps, act)
            static = act.to_json()
            return fit_dynamics_boost(
                steps, dict(params, **{k: static[k] for k in keys}), Path(fmu)
            )

        progress("eq. 6 on the steps" + ("" if by_position else " (through the FMU)"))
        dyn = fit_eq6()
        progress("eqs. 1-3 with the lag of eq. 6")
        # refine: eqs. 1-3 on the ramps with the identified eq. 6 applied (the ramp's
        # lead/lag is then modelled, not a bias), then eq. 6 again on the refined chain
        st = fit_static_global(
            ramps,
            st.per_speed,
            st.n_lo,
            st.n_hi,
            (dyn.beta, dyn.t_const),
            (st.k, st.p0_ref, st.p0_slope, st.amp),
        )
        act.k_wg, act.p0_ref, act.p0_slope, act.amp_a = st.k, st.p0_ref, st.p0_slope, st.amp
        if by_position:  # (the boost fit runs the FMU: once is enough)
            progress("eq. 6 on the refined chain")
            dyn = fit_eq6()
        act.beta_wg, act.t_wg = dyn.beta, dyn.t_const
        keys += ["beta_wg", "t_wg"]
        notes, warns = lag_notes(rates, dyn)
        st.notes += notes
    fitted = act.to_json()
    for k in keys:
        params[k] = fitted[k]
    return Identification(eq4, st, dyn, params, keys, warns)


def estimates(r: Identification) -> dict[str, tuple[float, float]]:
    """Identified value and 95 % half-width per JSON key, in JSON units."""
    f = ACTUATOR_KEYS
    out = {
        "u_min": (r.eq4.u_min, r.eq4.ci["u_min"]),
        "u_max": (r.eq4.u_max, r.eq4.ci["u_max"]),
        "kappa": (r.eq4.kappa, r.eq4.ci["kappa"]),
        "k_wg": (r.static.k / f["k_wg"], r.static.ci["k"] / f["k_wg"]),
        "p0_ref": (r.static.p0_ref / f["p0_ref"], r.static.ci["p0_ref"] / f["p0_ref"]),
        "p0_slope": (r.static.p0_slope / f["p0_slope"], r.static.ci["p0_slope"] / f["p0_slope"]),
        "amp_a": (r.static.amp, r.static.ci["amp"]),
    }
    if r.dyn is not None:
        out["beta_wg"] = (r.dyn.beta, r.dyn.ci["beta"])
        out["t_wg"] = (r.dyn.t_const, r.dyn.ci["T"])
    return out


def fit_summary(r: Identification) -> dict:
    """The identification as data (PARAMS.fit.json): estimates with 95 % half-widths
    in JSON units, per-speed eq. 1 fits, fit quality per submodel."""
    st = r.static
    out = {
        "estimates": {k: {"value": v, "ci95": c} for k, (v, c) in estimates(r).items()},
        "per_speed": [
            {
                "speed_rpm": f.speed,
                "k_pct_per_kPa": f.k,
                "p0_kPa": f.p0,
                "A_pct": f.amp,
                "ci95": f.ci,
                **f.stats,
            }
            for f in st.per_speed
        ],
        "fit": {
            "eq4_p_wg_kPa": r.eq4.stats,
            "eq1_3_x_wg_pct": st.stats,
            "eq2_3_near_closing_pct": st.closing_stats,
        },
        "notes": st.notes,
        "warnings": r.warnings,
        "eq1_3_with_eq6": st.dynamic,
    }
    if r.dyn is not None:
        out["ramp_rate_limit_pct_per_s"] = {
            "quasi_static": X_RATE_QS,
            "lag_modelled": lag_model_limit(r.dyn),
        }
    if r.dyn is not None:
        out["fit"]["eq6_" + ("x_wg_pct" if r.dyn.signal == "x_wg" else "p_ac_kPa")] = r.dyn.stats
    return out


def report_text(r: Identification) -> str:
    """The short text report: parameters with 95 % intervals, fit quality per submodel."""
    display = {
        "u_min": ("u_min", "%", 1.0),
        "u_max": ("u_max", "%", 1.0),
        "kappa": ("kappa", "-", 1.0),
        "k_wg": ("k", "%/kPa", 1e3),
        "p0_ref": ("p0_ref", "kPa", 1e-3),
        "p0_slope": ("p0 slope", "kPa/1000 rpm", 1.0),
        "amp_a": ("A", "%", 1.0),
        "beta_wg": ("beta", "-", 1.0),
        "t_wg": ("T", "s", 1.0),
    }
    lines = [
        "Actuator identification (paper eqs. 1-6); 95 % confidence intervals",
        "",
        f"{'parameter':<10} {'value':>10} {'± 95 %':>9}  unit          JSON key",
    ]
    for key, (v, ci) in estimates(r).items():
        name, unit, fac = display[key]
        lines.append(f"{name:<10} {v * fac:>10.4g} {ci * fac:>9.2g}  {unit:<13} {key}")
    st = r.static
    lines += [
        "",
        f"eq. 1 per speed (p0(N) form: p0_ref up to {st.n_lo:.0f} rpm, linear to "
        f"{st.n_hi:.0f} rpm, constant above)",
        f"{'N [rpm]':>8} {'k [%/kPa]':>14} {'p0 [kPa]':>15} {'A [%]':>12} {'model p0':>9}"
        f" {'RMS [%]':>8}",
    ]
    for f in st.per_speed:
        p0m = opening_pressure(f.speed, st.p0_ref, st.p0_slope, st.n_lo, st.n_hi)
        lines.append(
            f"{f.speed:>8.0f} {f.k:>7.4f} ±{f.ci['k']:<6.2g} {f.p0:>7.2f} ±{f.ci['p0']:<6.2g}"
            f" {f.amp:>5.2f} ±{f.ci['amp']:<5.2g} {float(p0m):>9.2f} {f.stats['rms']:>8.3f}"
        )
    lines += ["", "fit quality", f"{'submodel':<42} {'RMS':>10} {'R²':>8} {'samples':>8}"]

    def row(name: str, s: dict, unit: str) -> str:
        return f"{name:<42} {s['rms']:>6.3f} {unit:<3} {s['r2']:>8.5f} {s['n']:>8d}"

    lines.append(row("eq. 4  p_wg(u_wg, p_ac, p_bc)", r.eq4.stats, "kPa"))
    lines.append(
        row(
            "eqs. 1-3  x_wg(p_wg, N), all ramp samples" + (" (+ eq. 6)" if st.dynamic else ""),
            st.stats,
            "%",
        )
    )
    if st.closing_stats:
        lines.append(row("eqs. 2-3  near closing (|x̄| < 2A)", st.closing_stats, "%"))
    if r.dyn is not None and r.dyn.signal == "x_wg":
        lines.append(row("eq. 6  x_wg step responses", r.dyn.stats, "%"))
    elif r.dyn is not None:
        lines.append(row("eq. 6  p_ac step responses (FMU, no x_wg)", r.dyn.stats, "kPa"))
    else:
        lines.append("eq. 6  not identified (no --steps): beta_wg, t_wg kept from the starting set")
    for n in st.notes:
        lines.append(f"note: {n}")
    for w in r.warnings:
        lines.append(f"warning: {w}")
    return "\n".join(lines) + "\n"


def plot(r: Identification, ramp_runs: list[Measurement], out_dir: Path) -> list[str]:
    """Figures laid out like the paper's: Fig. 5 (x_wg vs p_wg per speed, eq. 1),
    Fig. 6 (p_wg vs u_wg, eq. 4), Fig. 7 (near closing, eqs. 2-3), Fig. 9 (steps, eq. 6)."""

    out_dir.mkdir(parents=True, exist_ok=True)
    st, e4 = r.static, r.eq4
    paths = []
    dot = {"linestyle": "none", "marker": ".", "markersize": 1.5, "alpha": 0.4}
    panels = []
    for m in ramp_runs[:6]:
        p = window_mean(m.t, m["p_wg"], RAMP_SMOOTH)
        pp = np.linspace(p.min(), p.max(), 300)
        x_bar = st.k * (pp - opening_pressure(m.speed, st.p0_ref, st.p0_slope, st.n_lo, st.n_hi))
        panels.append(
            {
                "title": f"{m.speed:.0f} rpm",
                "xlabel": "p_wg [kPa]",
                "ylabel": "x_wg [%]",
                "lines": [
                    (m["p_wg"], m["x_wg"], "data", dot),
                    (pp, small_opening(x_bar, st.amp), "model (eqs. 1-3)", {"color": "k"}),
                ],
            }
        )
    paths.append(
        figure(
            out_dir / "fig5_static_position.png",
            "Fig. 5: static position vs actuator pressure (eq. 1)",
            panels,
            ncols=2,
        )
    )
    u = np.concatenate([m["u_wg"] for m in ramp_runs])
    g = np.concatenate([(m["p_wg"] - m["p_ac"]) / (m["p_bc"] - m["p_ac"]) for m in ramp_runs])
    uu = np.linspace(0, 100, 401)
    paths.append(
        figure(
            out_dir / "fig6_actuator_pressure.png",
            f"Fig. 6: actuator pressure vs duty cycle (eq. 4): u_min {e4.u_min:.2f} %, "
            f"u_max {e4.u_max:.2f} %, κ {e4.kappa:.3f}",
            [
                {
                    "xlabel": "u_wg [%]",
                    "ylabel": "(p_wg - p_ac)/(p_bc - p_ac) [-]",
                    "lines": [
                        (u, g, "data", dot),
                        (
                            uu,
                            shape(uu, e4.u_min, e4.u_max, e4.kappa),
                            "model (eq. 4)",
                            {"color": "k"},
                        ),
                    ],
                },
                {
                    "xlabel": "u_wg [%]",
                    "ylabel": "p_wg [kPa]",
                    "lines": [
                        (m["u_wg"], m["p_wg"], f"{m.speed:.0f} rpm", dot) for m in ramp_runs[:6]
                    ],
                },
            ],
        )
    )
    xb = np.concatenate(
        [
            st.k
            * (
                window_mean(m.t, m["p_wg"], RAMP_SMOOTH)
                - opening_pressure(m.speed, st.p0_ref, st.p0_slope, st.n_lo, st.n_hi)
            )
            for m in ramp_runs
        ]
    )
    x = np.concatenate([m["x_wg"] for m in ramp_runs])
    near = np.abs(xb) < 3 * max(st.amp, 1.0)
    xx = np.linspace(-3 * max(st.amp, 1.0), 3 * max(st.amp, 1.0), 300)
    paths.append(
        figure(
            out_dir / "fig7_small_opening.png",
            f"Fig. 7: near closing, A = {st.amp:.2f} % (eqs. 2-3)",
            [
                {
                    "xlabel": "x̄ = k (p_wg - p0(N)) [%]",
                    "ylabel": "x_wg [%]",
                    "lines": [
                        (xb[near], x[near], "data", dot),
                        (
                            xx,
                            small_opening(xx, st.amp),
                            "with correction (eqs. 2-3)",
                            {"color": "k"},
                        ),
                        (
                            xx,
                            np.maximum(xx, 0),
                            "without (A = 0)",
                            {"color": "grey", "linestyle": "--"},
                        ),
                    ],
                }
            ],
        )
    )
    if r.dyn is not None:
        sig = r.dyn.signal
        panels = [
            {
                "title": f"{m.speed:.0f} rpm: β = {r.dyn.beta:.3f}, T = {r.dyn.t_const:.3f} s",
                "xlabel": "t [s]",
                "ylabel": "x_wg [%]" if sig == "x_wg" else "p_ac [kPa]",
                "lines": [
                    (m.t, m[sig], "data", {"linewidth": 0.6, "alpha": 0.7}),
                    (m.t, y, "model (eq. 6)", {"color": "k"}),
                ],
            }
            for m, y in r.dyn.runs
        ]
        paths.append(
            figure(
                out_dir / "fig9_position_steps.png",
                "Fig. 9: wastegate position, duty-cycle steps (eq. 6)",
                panels,
            )
        )
    return paths


def repo_baseline() -> Path | None:
    """The shipped baseline set in this repository, wherever the engine crate keeps it."""
    root = Path(__file__).resolve().parents[2]
    for rel in ("fmu-src/engine/resources/baseline.json",):
        if (root / rel).is_file():
            return root / rel
    return None


def run(
    ramps: list[str],
    steps: list[str],
    out: Path,
    plot_dir: Path | None = None,
    base_path: Path | None = None,
    fmu: Path | None = None,
    progress=None,
) -> Identification:
    """The command: identify, write PARAMS.json and PARAMS.report.txt (and plots);
    ``progress(stage)`` is told each stage."""
    progress = progress or (lambda stage: None)
    base_path = base_path or repo_baseline()
    if base_path is None or not Path(base_path).is_file():
        raise DataError(f"starting parameter set not found ({base_path}); give --base FILE.json")
    base = json.loads(Path(base_path).read_text())
    r = identify(ramps, steps, base, fmu, progress)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(r.params, indent=2) + "\n")
    text = report_text(r)
    out.with_suffix(".report.txt").write_text(text)
    out.with_suffix(".fit.json").write_text(json.dumps(fit_summary(r), indent=2) + "\n")
    if plot_dir is not None:
        progress("plots")
        plot(r, load(ramps, RAMP_COLUMNS), Path(plot_dir))
    return r
