"""Calibrate the two-degree-of-freedom controller (BoostController.fmu,
:mod:`validation.control.controller_fmu`) on an engine FMU -> its tables, one JSON file.

1. **Feedforward** (:func:`build_feedforward`): per speed row the steady boost is
   measured on a fine duty grid (:data:`FF_DUTIES`, the FMU initialises at the
   steady state of its inputs), the authority range [p_low, p_high] is cut out and
   inverted at normalised pressures s_k (the row format of the tables); the seat
   duties of the same points (:func:`seat_row`) come from the actuator model with
   the FMU's own actuator constants and the row's steady p_bc. Rows start
   every 250 rpm over 2000-5500 rpm; an interval is split in two while the map at
   its middle speed misses the FMU's steady boost by more than ``tol`` kPa (checked
   by running the FMU at the feedforward's duty), down to 31.25 rpm.
2. **Models** (eq. 7) per schedule speed from open-loop steps
   (:meth:`validation.tuning.design.Design.fit`).
3. **lambda(N), g(N), tau_ref(N)** (:func:`tune_speed`): per schedule speed, the
   triple of :data:`LAMBDAS` x :data:`INTEGRAL_FACTORS` x :data:`TAUS` chosen, in
   this order of preference: meeting the overshoot (with a margin), no-swing and
   error-at-5-s targets on :func:`tuning_steps` (10-40 kPa up and down); meeting the
   noise target (:func:`noise_score`: the duty cycle's and the true p_ac's standard
   deviations with 0.5 kPa and with 1 kPa of white noise on the measured p_ac at three
   steady references of the band, within :data:`NOISE_MARGIN` of
   :func:`validation.tuning.step_targets.noise_limits`);
   meeting the time-to-+-1-kPa target there (1.2 s from 2500 rpm on; below, the
   spool-limited target: the full-effort time + 0.5 s);
   the fewest misses of the grid's robustness targets (with the feedforward 10 % high
   and 10 % low at the target: overshoot <= 5 kPa and within +-1 kPa <= 1.5 s; on the
   ``big_turbo`` plant where the grid runs it: overshoot <= 3 kPa and no swing; on the
   grid's robustness steps, from 2500 rpm on); then, among the triples meeting all of
   that, the largest lambda (the least feedback gain: least noise through to u_wg),
   the smallest g (closest to eq. 8), then the least worst-case time to +-1 kPa and the
   least IAE. The search runs lambda from the largest down and stops after the first
   lambda at which a triple meets every target (no smaller lambda can be preferred);
   a candidate's steps stop at its first nominal miss (it cannot be preferred to one
   meeting the targets, and the score of the others does not depend on it).
"""

from __future__ import annotations

import datetime as _dt
import math
import warnings

import numpy as np

from ..control.controller_fmu import TwoDofController, tables_schema
from ..control.loop import run_step
from ..core.fmu import BIG_TURBO
from ..models.actuator import Actuator, shape
from ..models.synth import actuator_of
from .design import Design
from .step_targets import (
    GRID_SPEEDS,
    NOISE_CASES,
    NOISE_KPA,
    NOMINAL_T1_S,
    SPOOL_LIMITED_BELOW,
    full_effort_time,
    noise_limits,
    noise_refs,
    reference_band,
    robust_steps,
    steady_duty,
    steady_noise,
    targets,
)

FF_DUTIES = tuple(float(u) for u in np.arange(0.0, 100.0001, 0.5))
FF_POINTS = 41
LAMBDAS = (0.2, 0.25, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0)
INTEGRAL_FACTORS = (1.0, 2.0, 3.0)
TAUS = (0.03, 0.05, 0.08, 0.12, 0.16)
#: The tuning's noise check must pass with this fraction of the grid's limits (the
#: grid measures with other noise seeds and references).
NOISE_MARGIN = 0.9


#: Global constants of the algorithm (the tables' scalars, docs/controller.md).
DEFAULTS = {
    "Ts_s": 0.01,
    "omega_d_rad_s": 20.0,
    "u_min_pct": 0.0,
    "u_max_pct": 100.0,
    "ref_margin_low_kpa": 1.0,
    "ref_margin_high_kpa": 0.5,
    "ref_filter_stages": 2,
    "freeze_band_kpa": 0.5,
    "integrator_clip_kpa": 3.0,
    "actuator_lag_s": 0.25,
    "meas_filter_tau_s": 0.02,
    "approach_horizon_s": 0.35,
}


def seat_duty(act: Actuator, p_ac: float, p_bc: float, speed: float) -> float:
    """The duty [%] that just holds the wastegate on its seat at boost p_ac [kPa]:
    eq. 4 solved for p_wg = p0(N) - A/k, where eqs. 1-3 give x_s = 0 (bisection on the
    monotonic shape). 0 if the valve is shut at any duty (p_ac <= p0 - A/k), 100 if
    no duty holds it shut."""
    p_seat = float(act.p0(speed)) - act.amp_a / act.k_wg
    if p_ac <= p_seat:
        return 0.0
    if p_bc >= p_seat:
        return 100.0
    g = (p_ac - p_seat) / (p_ac - p_bc)  # in (0, 1): the shape value needed
    lo, hi = act.u_min, act.u_max
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if float(shape(mid, act.u_min, act.u_max, act.kappa)) < g:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def seat_row(runner, act: Actuator, speed, p_low, p_high, u_row, params=None):
    """u_shut_pct row: :func:`seat_duty` at p = p_low + s_k (p_high - p_low), with the
    p_bc of the steady state at the row's feedforward duty u_row[k]."""
    m = len(u_row)
    out = []
    for k, u in enumerate(u_row):
        p = p_low + k / (m - 1) * (p_high - p_low)
        p_bc = runner.reset(u, 100.0, speed, params)["p_bc"]
        out.append(round(seat_duty(act, p, p_bc, speed), 6))
    return out


def ff_row(runner, speed, params=None, duties=FF_DUTIES, points=FF_POINTS, act=None):
    """(p_low, p_high, u_k, u_shut_k) [kPa, kPa, %, %] of one feedforward row at ``speed``
    (u_shut_k by :func:`seat_row`; ``act`` default :func:`actuator_of`)."""
    d = np.asarray(duties, float)
    p = np.maximum.accumulate([runner.reset(u, 100.0, speed, params)["p_ac"] for u in d])
    eps = 1e-3
    a = int(np.nonzero(p > p[0] + eps)[0][0]) - 1 if p[-1] > p[0] + eps else 0
    b = int(np.nonzero(p >= p[-1] - eps)[0][0])
    pp, uu = p[a : b + 1], d[a : b + 1]
    if len(pp) < 2:
        u_row = [float(d[a])] * points
        lo_p = hi_p = float(p[0])
    else:
        s = np.linspace(0.0, 1.0, points)
        u_row = [round(float(x), 6) for x in np.interp(pp[0] + s * (pp[-1] - pp[0]), pp, uu)]
        lo_p, hi_p = float(pp[0]), float(pp[-1])
    act = act or actuator_of(runner, params)
    return lo_p, hi_p, u_row, seat_row(runner, act, speed, lo_p, hi_p, u_row, params)


def ff_errors(runner, ctl, speed, params=None, refs=None, top=210.0):
    """Steady-boost error [kPa] of the feedforward at ``speed``: FMU p_ac at u = FF(r) minus r,
    for references r inside the reachable range (default every 2.5 kPa up to ``top``)."""
    lo, hi = ctl.boost_range(speed)
    if refs is None:
        refs = np.arange(lo + 1.0, min(hi - 1.0, top) + 1e-9, 2.5)
    out = []
    for r in refs:
        u = ctl.ff(float(r), speed)
        out.append(runner.reset(u, 100.0, speed, params)["p_ac"] - r)
    return np.asarray(out)


def _ff_tables(rows):
    sp = sorted(rows)
    return {
        "speeds_rpm": sp,
        "p_low_kpa": [rows[s][0] for s in sp],
        "p_high_kpa": [rows[s][1] for s in sp],
        "u_pct": [rows[s][2] for s in sp],
        "u_shut_pct": [rows[s][3] for s in sp],
    }


def _probe_controller(ff):
    sched = {
        "speeds_rpm": [2000.0],
        "K_kpa_per_pct": [1.0],
        "zeta": [1.0],
        "T_s": [0.1],
        "lambda_s": [1.0],
        "integral_factor": [1.0],
        "tau_ref_s": [0.0],
    }
    return TwoDofController(tables_of(DEFAULTS, sched, ff))


def tables_of(consts: dict, schedule: dict, feedforward: dict, source=None) -> dict:
    """The tables file (a dict of the FMU's layout) of these parts."""
    d = {"schema": tables_schema(), **consts, "schedule": schedule, "feedforward": feedforward}
    if source is not None:
        d["source"] = source
    return d


def build_feedforward(
    runner, params=None, speeds=GRID_SPEEDS, tol=0.3, min_spacing=31.25, progress=None, act=None
):
    """The feedforward table (dict of the JSON layout) and its accuracy.

    Returns (feedforward dict, accuracy dict: max |error| [kPa] at the row speeds and
    at the middle of every final interval)."""
    act = act or actuator_of(runner, params)
    rows = {float(s): ff_row(runner, s, params, act=act) for s in speeds}
    todo = list(zip(sorted(rows)[:-1], sorted(rows)[1:]))
    mids = {}
    while todo:
        a, b = todo.pop(0)
        m = 0.5 * (a + b)
        ctl = _probe_controller(_ff_tables(rows))
        err = float(np.max(np.abs(ff_errors(runner, ctl, m, params)), initial=0.0))
        if err > tol and b - a > 2 * min_spacing - 1e-9:
            rows[m] = ff_row(runner, m, params, act=act)
            todo += [(a, m), (m, b)]
            if progress:
                progress(f"feedforward: {err:.2f} kPa at {m:g} rpm -> row added")
        else:
            mids[m] = err
    ff = _ff_tables(rows)
    ctl = _probe_controller(ff)
    at_rows = max(
        float(np.max(np.abs(ff_errors(runner, ctl, s, params)), initial=0.0)) for s in rows
    )
    acc = {
        "max_error_at_rows_kpa": at_rows,
        "max_error_between_rows_kpa": max(mids.values()),
        "rows": len(rows),
        "tolerance_kpa": tol,
    }
    return ff, acc


def tuning_steps(ctl, speed, sizes=(10.0, 20.0, 30.0, 40.0)):
    """Reference steps (r0, r1) [kPa] inside :func:`reference_band`: for each size, one
    step up and one down at the top of the band (the least authority left) and the same
    at the bottom."""
    a, b = reference_band(ctl, speed)
    steps = []
    for s in sizes:
        if b - a < s - 1e-9:
            continue
        for r0, r1 in ((b - s, b), (b, b - s), (a, a + s), (a + s, a)):
            if (r0, r1) not in steps:
                steps.append((round(r0, 3), round(r1, 3)))
    return steps


def schedule_tables(fits, lambdas, taus, gains=None):
    return {
        "speeds_rpm": [float(f.speed) for f in fits],
        "K_kpa_per_pct": [float(f.K) for f in fits],
        "zeta": [float(f.zeta) for f in fits],
        "T_s": [float(f.T) for f in fits],
        "lambda_s": [float(x) for x in lambdas],
        "integral_factor": [float(x) for x in (gains or [1.0] * len(fits))],
        "tau_ref_s": [float(x) for x in taus],
    }


def single_speed_tables(base: dict, fit, lam, tau, g=1.0) -> dict:
    return {**base, "schedule": schedule_tables([fit], [lam], [tau], [g])}


def noise_score(runner, ctl_of, speed, params=None):
    """(meets the noise target within :data:`NOISE_MARGIN`, worst u_wg std [%] and worst true
    p_ac std [kPa] with 0.5 kPa of noise, worst u_wg std [%] with 1 kPa) at :func:`noise_refs`,
    for both noise levels of the grid's steady noise rows (NOISE_CASES) against
    :func:`~validation.tuning.step_targets.noise_limits`."""
    worst = {}
    quiet = True
    for sigma in NOISE_CASES.values():
        u_lim, p_lim = noise_limits(speed, sigma)
        us = ps = 0.0
        for k, p in enumerate(noise_refs(ctl_of(), speed)):
            su, sp = steady_noise(runner, ctl_of(), speed, p, sigma, params, seed=k + 1)[:2]
            us, ps = max(us, su), max(ps, sp)
        worst[sigma] = (us, ps)
        quiet = quiet and us <= NOISE_MARGIN * u_lim and ps <= NOISE_MARGIN * p_lim
    high = max(NOISE_CASES.values())
    return quiet, worst[NOISE_KPA][0], worst[NOISE_KPA][1], worst[high][0]


def meets(m, limits) -> bool:
    """The step metrics ``m`` meet the overshoot, error-at-5-s and no-swing limits."""
    e5 = m["error_at_5s_kpa"]
    return not (
        m["overshoot_kpa"] > limits["overshoot_kpa"]
        or e5 is None
        or abs(e5) > limits["error_at_5s_kpa"]
        or m["swings"] > 0
    )


def score(mets, limits):
    """(feasible, worst time to +-1 kPa, total IAE) of a list of step metrics."""
    worst_t = 0.0
    iae = 0.0
    ok = True
    for m in mets:
        t1 = m["time_to_1kpa_s"]
        worst_t = max(worst_t, 99.0 if t1 is None else t1)
        iae += m["iae_kpa_s"]
        ok = ok and meets(m, limits)
    return ok, worst_t, iae


def big_turbo_cases(big, speed, steps):
    """(r0, r1, u_init) of ``steps`` that the grid runs on the ``big_turbo`` plant (its
    runner ``big``) at ``speed`` (inside its reachable range less 1 / 3 kPa), with its
    steady duty at r0."""
    lo = big.reset(0.0, 100.0, speed)["p_ac"]
    hi = big.reset(100.0, 100.0, speed)["p_ac"]
    return [
        (a, b, steady_duty(big, speed, a))
        for a, b in steps
        if lo + 1.0 <= min(a, b) and max(a, b) <= hi - 3.0
    ]


def robust_misses(runner, ctl_of, speed, steps, params=None, t_post=5.5, big=(), big_turbo=None):
    """How many of the feedforward +-10 % cases (each of ``steps`` with the map 10 % high
    and 10 % low at the target, as in the grid) and of the ``big_turbo`` cases ``big``
    (:func:`big_turbo_cases`, run on ``big_turbo``) miss the grid's target for them
    (:func:`validation.tuning.step_targets.targets`); ``ctl_of(ff_error, band)`` makes the controller."""
    misses = 0
    for a, b in steps:
        for case, fe in (("ff+10%", 0.10), ("ff-10%", -0.10)):
            m = run_step(runner, ctl_of(fe, (a, b)), speed, a, b, t_post=t_post, params=params)[0]
            misses += not all(targets(dict(m, case=case, speed=speed)).values())
    for a, b, u0 in big:
        m = run_step(big_turbo, ctl_of(0.0, None), speed, a, b, t_post=t_post, u_init=u0)[0]
        misses += not all(targets(dict(m, case=BIG_TURBO, speed=speed)).values())
    return misses


def tune_speed(
    runner,
    base: dict,
    fit,
    params=None,
    big_turbo=None,
    lambdas=LAMBDAS,
    taus=TAUS,
    gains=INTEGRAL_FACTORS,
    limits=None,
    t_post=5.5,
):
    """(lambda, tau_ref, g, summary) at one speed: see the module docstring. ``big_turbo``:
    the runner of the ``big_turbo`` plant, whose grid cases the choice must also pass (the
    baseline's ``runner.sibling(BIG_TURBO)``); None: no such cases."""
    speed = float(fit.speed)
    if limits is None:  # spool-limited below 2500 rpm: no error-at-5-s target there
        limits = (
            {"overshoot_kpa": 0.9, "error_at_5s_kpa": 1.0}
            if speed < 2500.0
            else {"overshoot_kpa": 1.2, "error_at_5s_kpa": 0.15, "time_to_1kpa_s": NOMINAL_T1_S}
        )
    probe = TwoDofController(single_speed_tables(base, fit, 1.0, 0.0))
    steps = tuning_steps(probe, speed)
    rsteps = robust_steps(probe, speed) if speed >= SPOOL_LIMITED_BELOW else []
    big = big_turbo_cases(big_turbo, speed, rsteps) if big_turbo is not None else []
    n_cases = 2 * len(rsteps) + len(big)
    # the spool-limited speeds' time limit per step: the full-effort time + 0.5 s
    t_lim = (
        [limits.get("time_to_1kpa_s", math.inf)] * len(steps)
        if speed >= SPOOL_LIMITED_BELOW
        else [
            math.inf if fe is None else fe + 0.5
            for fe in (
                full_effort_time(runner, speed, a, b, probe.feedforward(a, speed), params)
                for a, b in steps
            )
        ]
    )
    best = None
    for lam in sorted(lambdas, reverse=True):
        for g in gains:
            noisy = TwoDofController(single_speed_tables(base, fit, lam, 0.1, g))
            quiet, u_std, p_std, u_std_1 = noise_score(runner, lambda: noisy, speed, params)
            if not quiet and best is not None and not best[0][0] and not best[0][1]:
                continue  # noisier than a candidate already meeting the nominal and noise targets
            for tau in taus:
                tables = single_speed_tables(base, fit, lam, tau, g)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    mets = []
                    for a, b in steps:
                        mets.append(
                            run_step(
                                runner,
                                TwoDofController(tables),
                                speed,
                                a,
                                b,
                                t_post=t_post,
                                params=params,
                            )[0]
                        )
                        if not meets(mets[-1], limits):
                            break
                    ok, wt, iae = score(mets, limits)
                    ok = ok and len(mets) == len(steps)
                    miss = (
                        robust_misses(
                            runner,
                            lambda fe, band: TwoDofController(
                                tables, ff_error=fe, ff_error_band=band
                            ),
                            speed,
                            rsteps,
                            params,
                            t_post=t_post,
                            big=big,
                            big_turbo=big_turbo,
                        )
                        if ok
                        else n_cases
                    )
                over = max(m["overshoot_kpa"] for m in mets)
                t_ok = ok and all(
                    m["time_to_1kpa_s"] is not None and m["time_to_1kpa_s"] <= lim
                    for m, lim in zip(mets, t_lim)
                )
                good = ok and quiet and t_ok
                key = (
                    not ok,
                    not quiet,
                    not t_ok,
                    miss,
                    -lam if good else 0.0,
                    g if good else 0.0,
                    wt if ok else over,
                    iae,
                )
                if best is None or key < best[0]:
                    best = (
                        key,
                        lam,
                        tau,
                        g,
                        {
                            "feasible": ok,
                            "worst_time_to_1kpa_s": wt,
                            "iae_kpa_s": iae,
                            "worst_overshoot_kpa": over,
                            "steps": len(steps),
                            "robust_misses": miss,
                            "robust_cases": n_cases,
                            "u_std_pct": u_std,
                            "p_ac_std_kpa": p_std,
                            "u_std_1kpa_pct": u_std_1,
                            "quiet": quiet,
                        },
                    )
        if best is not None and best[0][:4] == (False, False, False, 0):
            break  # every target met: no smaller lambda is preferred
    return best[1], best[2], best[3], best[4]


def calibrate_tables(
    runner,
    params=None,
    big_turbo=None,
    design=None,
    progress=None,
    tick=None,
    tune=True,
    sched_speeds=GRID_SPEEDS,
    **overrides,
) -> dict:
    """Every table of the two-degree-of-freedom controller from the FMU (see the module
    docstring); ``big_turbo``: as :func:`tune_speed`'s."""

    params = dict(params or {})
    design = design or Design(runner, params, speeds=tuple([1500.0] + list(sched_speeds)))
    act = actuator_of(runner, params)
    ff, acc = build_feedforward(runner, params, progress=progress, act=act)
    if progress:
        progress(
            f"feedforward: {acc['rows']} rows, max error {acc['max_error_at_rows_kpa']:.2f} kPa at "
            f"the rows, {acc['max_error_between_rows_kpa']:.2f} kPa between"
        )
    fits = design.fits(list(sched_speeds))
    consts = {**DEFAULTS, "actuator_lag_s": act.t_wg, **overrides}
    base = tables_of(consts, schedule_tables(fits, [0.3] * len(fits), [0.2] * len(fits)), ff)
    lams, taus, gis, rows = [], [], [], []
    for f in fits:
        if tune:
            lam, tau, g, summ = tune_speed(runner, base, f, params, big_turbo)
        else:
            lam, tau, g, summ = 0.3, 0.2, 1.0, {}
        lams.append(lam)
        taus.append(tau)
        gis.append(g)
        rows.append(dict(speed=f.speed, **summ))
        if progress:
            progress(f"{f.speed:.0f} rpm: λ = {lam:g} s, g = {g:g}, τ_ref = {tau:g} s {summ}")
        if tick:
            tick(f"{f.speed:.0f} rpm tuned")
    src = {
        "fmu_guid": runner.guid,
        "fmu_sha256_16": runner.digest,
        "fmu": runner.path.name,
        "parameters": params or {},
        "created": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "feedforward_accuracy": acc,
        "tuning": rows,
        "schema": tables_schema(),
    }
    return tables_of(consts, schedule_tables(fits, lams, taus, gis), ff, src)
