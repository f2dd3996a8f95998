"""Beyond the paper: choose lambda(N) per speed, then verify it over a grid of steps.

Design target (the paper's, Sec. 4): a 30 kPa reference step overshoots at most
``max_overshoot`` = 5 kPa with at most one oscillation beyond +-1 kPa, with the
fastest rise.

1. :func:`choose_lambda` is the paper's knob alone: lambda is scanned from slow
   to fast on :data:`LAMBDA_GRID` and the smallest lambda meeting the target is
   kept (refined by bisection). If no lambda meets it, the lambda with the least
   overshoot is returned, flagged. This is what the P-experiments use.
2. :func:`calibrate` adds, only where lambda alone cannot meet the target, a
   first-order low-pass on the feedforward (``ff_tau``, :data:`TAU_GRID`): an
   underdamped plant (zeta ~ 0.45) overshoots after the feedforward jump even
   with no feedback at all, so no lambda can help there. The smallest ``ff_tau``
   for which some lambda meets the target is chosen (the least rise-time cost),
   and the fastest-rising lambda with it.
3. The chosen pair is verified on every step of :func:`step_grid` (10 kPa levels
   in the reachable range up to 200 kPa, 10/20/30 kPa steps up and down) at each
   speed. Steps of the grid that miss the target are added to the set the pair
   is chosen on, and the choice is repeated (at most ``max_rounds`` times).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ..control.imc import GainSchedule
from ..control.loop import run_step
from ..control.pid import BoostPID
from ..models.feedforward import FeedforwardWarning
from .design import MIN_AUTHORITY

LAMBDA_GRID = (8.0, 5.6, 4.0, 2.8, 2.0, 1.4, 1.0, 0.7, 0.5, 0.35, 0.25)
TAU_GRID = (0.0, 0.1, 0.2, 0.3, 0.45, 0.6, 0.8)
CAL_SPEEDS = (1500.0, 2000.0, 2500.0, 3000.0, 3500.0, 4000.0, 4500.0, 5000.0, 5500.0)


def design_step(ffmap, speed, size=30.0):
    """(r0, r1) [kPa]: a ``size`` kPa up-step from 150 kPa, or from 2 kPa above the
    lowest reachable boost; the top is capped 5 kPa below the highest."""
    lo, hi = ffmap.boost_range(speed)
    r0 = max(150.0, lo + 2.0)
    r1 = min(r0 + size, hi - 5.0)
    return float(r0), float(r1)


def step_grid(ffmap, speed, spacing=10.0, sizes=(10.0, 20.0, 30.0), top=200.0):
    """Every (r0, r1) on a ``spacing`` kPa level grid inside the reachable range
    (2 kPa above the lowest, 5 kPa below the highest boost, at most ``top`` = 200 kPa,
    where the C_ηvol fit of the model's source ends; the valid envelope goes on to
    230 kPa of p_im, docs/model.md §7) with |r1 - r0| in ``sizes``, up and down."""
    lo, hi = ffmap.boost_range(speed)
    span = min(hi - 5.0, top) - (lo + 2.0)
    if span < 3 * spacing:  # a narrow range (low speed): a finer grid, smaller steps
        spacing, sizes = 5.0, (5.0, 10.0)
    levels = np.arange(
        math.ceil((lo + 2.0) / spacing) * spacing, min(hi - 5.0, top) + 1e-9, spacing
    )
    steps = []
    for a in levels:
        for b in levels:
            if any(abs(abs(b - a) - s) < 1e-6 for s in sizes):
                steps.append((float(a), float(b)))
    return steps


def _controller(design, speed, lam, ff_tau=0.0):
    f = design.fit(speed)
    return BoostPID(
        GainSchedule([(speed, f.K, f.zeta, f.T)], lam), design.feedforward, ff_tau=ff_tau
    )


def evaluate(design, speed, lam, r0, r1, t_post=6.0, ff_tau=0.0):
    """Metrics of one closed-loop step at ``speed`` with a fixed lambda [s] and ff_tau [s]."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FeedforwardWarning)
        met, _ = run_step(
            design.runner,
            _controller(design, speed, lam, ff_tau),
            speed,
            r0,
            r1,
            t_post=t_post,
            params=design.params,
        )
    return met


def evaluate_set(design, speed, lam, steps, ff_tau=0.0, t_post=6.0):
    """Worst case over ``steps`` [(r0, r1)]: max overshoot, max oscillations, max rise time."""
    mets = [evaluate(design, speed, lam, a, b, t_post=t_post, ff_tau=ff_tau) for a, b in steps]
    if len(mets) == 1:
        return mets[0]
    worst = dict(mets[0])
    worst["overshoot_kpa"] = max(m["overshoot_kpa"] for m in mets)
    worst["oscillations"] = max(m["oscillations"] for m in mets)
    rises = [m["rise_time_s"] for m in mets]
    worst["rise_time_s"] = None if any(r is None for r in rises) else max(rises)
    worst["worst_step"] = list(steps[int(np.argmax([m["overshoot_kpa"] for m in mets]))])
    return worst


def acceptable(met, max_overshoot=5.0):
    """The design target: overshoot <= max_overshoot [kPa] and at most one oscillation."""
    return met["overshoot_kpa"] <= max_overshoot and met["oscillations"] <= 1


def choose_lambda(
    design, speed, max_overshoot=5.0, grid=LAMBDA_GRID, refine=2, ff_tau=0.0, steps=None
):
    """The smallest lambda [s] meeting the target on the design step (paper's knob),
    or on every one of ``steps`` [(r0, r1)] if given.

    Returns (lambda, metrics at that lambda, list of (lambda, metrics) tried,
    met: bool). When no lambda of the grid meets the target, the one with the least
    overshoot is returned with met = False."""
    steps = steps or [design_step(design.feedforward, speed)]
    tried = []
    best = None
    fail = None
    for lam in grid:
        met = evaluate_set(design, speed, lam, steps, ff_tau=ff_tau)
        tried.append((lam, met))
        if acceptable(met, max_overshoot):
            best = (lam, met)
        elif best is not None:
            fail = lam
            break
    if best is None:
        lam, met = min(tried, key=lambda x: x[1]["overshoot_kpa"])
        return lam, met, tried, False
    if fail is not None:
        hi, lo = best[0], fail
        for _ in range(refine):
            mid = math.sqrt(hi * lo)
            met = evaluate_set(design, speed, mid, steps, ff_tau=ff_tau)
            tried.append((mid, met))
            if acceptable(met, max_overshoot):
                hi, best = mid, (mid, met)
            else:
                lo = mid
    return best[0], best[1], tried, True


def choose_pair(design, speed, max_overshoot=5.0, taus=TAU_GRID, steps=None):
    """(lambda, ff_tau, metrics, met): the smallest ff_tau for which a lambda meets the
    target (on ``steps``), with its smallest passing lambda."""
    last = None
    for tau in taus:
        lam, met, _, ok = choose_lambda(design, speed, max_overshoot, ff_tau=tau, steps=steps)
        last = (lam, tau, met, ok)
        if ok:
            return last
    return last


def calibrate(
    design, speeds=CAL_SPEEDS, max_overshoot=5.0, verify=True, progress=None, max_rounds=4
):
    """Choose (lambda, ff_tau) at each speed and (optionally) verify on :func:`step_grid`.

    Stores the result in ``design.calibration`` (and the cache) and returns it:
    ``{"per_speed": [{speed, lambda, ff_tau, lambda_only: {...}, design_step, metrics,
    design_ok, grid: {n, worst_overshoot_kpa, max_oscillations, passed, steps}}],
    "passed": bool}``. Speeds without control authority get ``no_authority``.
    """

    rows = []
    for n in speeds:
        if design.feedforward.authority(n) < MIN_AUTHORITY:
            lo, hi = design.feedforward.boost_range(n)
            rows.append(
                {
                    "speed": float(n),
                    "lambda": None,
                    "no_authority": True,
                    "note": f"steady p_ac {lo:.1f}-{hi:.1f} kPa over u_wg 0-100 %: nothing to control",
                }
            )
            if progress:
                progress(rows[-1])
            continue
        lam0, met0, _, ok0 = choose_lambda(design, n, max_overshoot)
        grid = step_grid(design.feedforward, n)
        hard = [design_step(design.feedforward, n)]
        for _ in range(max_rounds):
            lam, tau, met, ok = choose_pair(design, n, max_overshoot, TAU_GRID, steps=hard)
            if not verify:
                break
            res = [(a, b, evaluate(design, n, lam, a, b, ff_tau=tau)) for a, b in grid]
            bad = sorted(
                (x for x in res if not acceptable(x[2], max_overshoot)),
                key=lambda x: -x[2]["overshoot_kpa"],
            )
            if not ok or not bad:
                break
            hard += [(a, b) for a, b, _ in bad[:2] if (a, b) not in hard]  # cutting plane
        row = {
            "speed": float(n),
            "lambda": float(lam),
            "ff_tau": float(tau),
            "design_step": design_step(design.feedforward, n),
            "metrics": met,
            "design_ok": ok,
            "hard_steps": [list(h) for h in hard],
            "lambda_only": {
                "lambda": float(lam0),
                "met": ok0,
                "overshoot_kpa": met0["overshoot_kpa"],
                "rise_time_s": met0["rise_time_s"],
            },
        }
        if verify:
            row["grid"] = {
                "n": len(res),
                "worst_overshoot_kpa": max((m["overshoot_kpa"] for *_, m in res), default=0.0),
                "max_oscillations": max((m["oscillations"] for *_, m in res), default=0),
                "passed": all(acceptable(m, max_overshoot) for *_, m in res),
                "steps": [
                    [a, b, m["overshoot_kpa"], m["rise_time_s"], m["oscillations"]]
                    for a, b, m in res
                ],
            }
        rows.append(row)
        if progress:
            progress(row)
    cal = {
        "per_speed": rows,
        "max_overshoot_kpa": max_overshoot,
        "passed": all(
            r["design_ok"] and r.get("grid", {}).get("passed", True)
            for r in rows
            if not r.get("no_authority")
        ),
    }
    design.calibration = cal
    design.save()
    return cal
