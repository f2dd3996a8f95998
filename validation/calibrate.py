"""Beyond the paper: choose lambda(N) per speed, then verify it over a grid of steps.

Per speed the design step is a 30 kPa reference step inside the reachable boost
range (150 -> 180 kPa where possible). Lambda is searched on a geometric grid
from slow to fast; the chosen lambda is the smallest (fastest rise) for which
the design step overshoots at most ``max_overshoot`` (5 kPa) with at most one
oscillation beyond +-1 kPa, refined by bisection. The result is then checked on
every step of a reference grid (10 kPa levels, 10-30 kPa steps up and down) at
each speed.
"""
from __future__ import annotations

import math
import warnings

import numpy as np

from .feedforward import FeedforwardWarning
from .identification import StepFit  # noqa: F401  (re-exported for users)
from .imc import GainSchedule
from .loop import run_step
from .pid import BoostPID

LAMBDA_GRID = (4.0, 2.8, 2.0, 1.4, 1.0, 0.7, 0.5, 0.35, 0.25)
CAL_SPEEDS = (1500.0, 2000.0, 2500.0, 3000.0, 3500.0, 4000.0, 4500.0, 5000.0, 5500.0)


def design_step(ffmap, speed, size=30.0):
    """(r0, r1) [kPa]: a ``size`` kPa up-step, 150 -> 180 where reachable."""
    lo, hi = ffmap.boost_range(speed)
    r1 = min(180.0, hi - 5.0)
    r0 = max(r1 - size, lo + 2.0)
    return float(r0), float(r1)


def step_grid(ffmap, speed, spacing=10.0, sizes=(10.0, 20.0, 30.0), top=220.0):
    """Every (r0, r1) on a ``spacing`` kPa level grid inside the reachable range with
    |r1 - r0| in ``sizes``, up and down."""
    lo, hi = ffmap.boost_range(speed)
    levels = np.arange(math.ceil((lo + 2.0) / spacing) * spacing, min(hi - 5.0, top) + 1e-9, spacing)
    steps = []
    for a in levels:
        for b in levels:
            if any(abs(abs(b - a) - s) < 1e-6 for s in sizes):
                steps.append((float(a), float(b)))
    return steps


def _controller(design, speed, lam, ff_error=0.0):
    f = design.fit(speed)
    return BoostPID(GainSchedule([(speed, f.K, f.zeta, f.T)], lam), design.feedforward,
                    ff_error=ff_error)


def evaluate(design, speed, lam, r0, r1, t_post=6.0):
    """Metrics of one closed-loop step at ``speed`` with a fixed lambda."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FeedforwardWarning)
        met, _ = run_step(design.runner, _controller(design, speed, lam), speed, r0, r1,
                          t_post=t_post, params=design.params)
    return met


def acceptable(met, max_overshoot=5.0):
    return met["overshoot_kpa"] <= max_overshoot and met["oscillations"] <= 1


def choose_lambda(design, speed, max_overshoot=5.0, grid=LAMBDA_GRID, refine=2):
    """The smallest lambda [s] meeting the overshoot/oscillation target on the design step.

    Returns (lambda, metrics at that lambda, list of (lambda, metrics) tried)."""
    r0, r1 = design_step(design.feedforward, speed)
    tried = []
    best = None
    fail = None
    for lam in grid:
        met = evaluate(design, speed, lam, r0, r1)
        tried.append((lam, met))
        if acceptable(met, max_overshoot):
            best = (lam, met)
        else:
            fail = lam
            break
    if best is None:  # even the slowest lambda fails: report it, flagged
        return grid[0], tried[0][1], tried
    if fail is not None:
        hi, lo = best[0], fail
        for _ in range(refine):
            mid = math.sqrt(hi * lo)
            met = evaluate(design, speed, mid, r0, r1)
            tried.append((mid, met))
            if acceptable(met, max_overshoot):
                hi, best = mid, (mid, met)
            else:
                lo = mid
    return best[0], best[1], tried


def calibrate(design, speeds=CAL_SPEEDS, max_overshoot=5.0, verify=True, progress=None):
    """Choose lambda(N) at each speed and (optionally) verify it on :func:`step_grid`.

    Stores the result in ``design.calibration`` (and the cache) and returns it:
    ``{"per_speed": [{speed, lambda, design_step, metrics, grid: {n, worst_overshoot_kpa,
    max_oscillations, passed}}], "passed": bool}``.
    """
    from .design import MIN_AUTHORITY

    rows = []
    for n in speeds:
        if design.feedforward.authority(n) < MIN_AUTHORITY:
            lo, hi = design.feedforward.boost_range(n)
            rows.append({"speed": float(n), "lambda": None, "no_authority": True,
                         "note": f"steady p_ac {lo:.1f}-{hi:.1f} kPa over u_wg 0-100 %: nothing to control"})
            if progress:
                progress(rows[-1])
            continue
        lam, met, tried = choose_lambda(design, n, max_overshoot)
        row = {"speed": float(n), "lambda": float(lam), "design_step": design_step(design.feedforward, n),
               "metrics": met, "design_ok": acceptable(met, max_overshoot),
               "tried": [[float(l), m["overshoot_kpa"], m["rise_time_s"]] for l, m in tried]}
        if verify:
            res = [(a, b, evaluate(design, n, lam, a, b)) for a, b in step_grid(design.feedforward, n)]
            worst = max((m["overshoot_kpa"] for _, _, m in res), default=0.0)
            row["grid"] = {"n": len(res), "worst_overshoot_kpa": worst,
                           "max_oscillations": max((m["oscillations"] for *_, m in res), default=0),
                           "passed": all(acceptable(m, max_overshoot) for *_, m in res),
                           "steps": [[a, b, m["overshoot_kpa"], m["rise_time_s"],
                                      m["oscillations"]] for a, b, m in res]}
        rows.append(row)
        if progress:
            progress(row)
    cal = {"per_speed": rows, "max_overshoot_kpa": max_overshoot,
           "passed": all(r["design_ok"] and r.get("grid", {}).get("passed", True)
                         for r in rows if not r.get("no_authority"))}
    design.calibration = cal
    design.save()
    return cal
