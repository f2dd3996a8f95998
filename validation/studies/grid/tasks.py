"""The grid's tasks: the list of them (:func:`tasks`) and one task run to a row of
metrics (:func:`run_task`), in a dask worker or in this process.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from ...control import CONTROLLERS, PAPER_PID, TWO_DOF
from ...control.controller_fmu import TwoDofController, controller_fmu, load_tables
from ...control.loop import run_step
from ...core.fmu import BIG_TURBO
from ...core.progress import Progress
from ...tuning.step_targets import (
    GRID_SPEEDS,
    NOISE_CASES,
    NOISE_KPA,
    ROBUST_SPEEDS,
    T_POST,
    T_PRE,
    full_effort_time,
    grid_steps,
    noise_refs,
    robust_steps,
    steady_duty,
    steady_noise,
)
from .worker import cached_design, cached_tables, controller_fmu_beside, thread_runner, unpack


def make_controller(kind, fmu, tables_path, ff_error=0.0, band=None):
    """The controller ``kind`` (:data:`~validation.control.TWO_DOF` or
    :data:`~validation.control.PAPER_PID`) tuned on the baseline engine."""
    if kind == TWO_DOF:
        return TwoDofController(
            cached_tables(tables_path),
            controller_fmu(controller_fmu_beside(fmu)),
            ff_error=ff_error,
            ff_error_band=band,
        )
    if kind == PAPER_PID:
        d = cached_design(fmu)
        if not d.calibration:
            raise RuntimeError(
                "the paper controller needs the λ(N) calibration "
                f"(python -m validation calibrate --controller {PAPER_PID})"
            )
        return d.controller(ff_error=ff_error, ff_error_band=band)
    raise ValueError(f"unknown controller {kind!r}")


def _noise_row(task, runner, fmu, tables) -> dict:
    """A steady noise row: standard deviations of u_wg and the true p_ac."""
    ctl = make_controller(task["controller"], fmu, tables)
    sigma = NOISE_CASES[task["case"]]
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        su, sp, bias, u_lo, u_hi = steady_noise(
            runner, ctl, task["speed"], task["r0"], sigma, seed=int(task["speed"] + 7 * task["r0"])
        )
    row = {k: task[k] for k in ("controller", "case", "speed", "r0", "r1")}
    row.update(
        {
            "noise_kpa": sigma,
            "u_std_pct": su,
            "p_ac_std_kpa": sp,
            "p_ac_bias_kpa": bias,
            "u_min_pct": u_lo,
            "u_max_pct": u_hi,
            "wall_s": time.perf_counter() - t0,
        }
    )
    return row


def run_task(task: dict, ship: dict | None = None) -> dict:
    """One closed-loop step (a grid or robustness case) or steady noise row -> a row of
    metrics. ``ship``: the :func:`.cluster.shipment` it runs on (the task's own ``fmu`` and
    ``tables`` paths, the client's, are then not read); without it, those paths."""

    fmu, tables = unpack(ship) if ship is not None else (task["fmu"], task["tables"])
    kind, case = task["controller"], task["case"]
    speed, r0, r1 = task["speed"], task["r0"], task["r1"]
    runner = thread_runner(fmu)
    if case in NOISE_CASES:
        return _noise_row(task, runner, fmu, tables)
    fe = {"ff+10%": 0.10, "ff-10%": -0.10}.get(case, 0.0)
    ctl = make_controller(kind, fmu, tables, ff_error=fe, band=(r0, r1) if fe else None)
    u_init = None
    if case == BIG_TURBO:  # the plant is the bigger turbo, from its own steady state
        runner = runner.sibling(BIG_TURBO)
        u_init = steady_duty(runner, speed, r0)
    noise = NOISE_KPA if case == "noise" else 0.0
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        met, tr = run_step(
            runner,
            ctl,
            speed,
            r0,
            r1,
            t_pre=T_PRE,
            t_post=T_POST,
            u_init=u_init,
            noise_kpa=noise,
            seed=int(speed + 7 * r0 + 13 * r1),
        )
    row = {k: task[k] for k in ("controller", "case", "speed", "r0", "r1")}
    row.update(
        {
            k: met[k]
            for k in (
                "overshoot_kpa",
                "time_to_1kpa_s",
                "error_at_5s_kpa",
                "oscillations",
                "swings",
                "iae_kpa_s",
                "saturated",
            )
        }
    )
    if case == "noise":
        tail = tr.t >= tr.t[-1] - 3.0
        row["u_std_pct"] = float(np.std(tr["u_wg"][tail]))
    if case == "nominal" and speed < 2500.0:
        u0 = float(tr["u_wg"][0])
        row["full_effort_s"] = full_effort_time(runner, speed, r0, r1, u0)
    row["wall_s"] = time.perf_counter() - t0
    return row


def tasks(fmu, tables_path, speeds=GRID_SPEEDS, controllers=CONTROLLERS, robust=True):
    probe = TwoDofController(load_tables(tables_path), controller_fmu(controller_fmu_beside(fmu)))
    big = None
    out = []

    def task(kind, case, speed, r0, r1):
        return dict(
            fmu=fmu, tables=tables_path, controller=kind, case=case, speed=speed, r0=r0, r1=r1
        )

    for kind in controllers:
        for n in speeds:
            for a, b in grid_steps(probe, n):
                out.append(task(kind, "nominal", n, a, b))
        if not robust:
            continue
        for n in speeds:
            for p in noise_refs(probe, n):
                for case in NOISE_CASES:
                    out.append(task(kind, case, n, p, p))
        for n in [s for s in ROBUST_SPEEDS if s in speeds or len(speeds) > 3]:
            for a, b in robust_steps(probe, n):
                for case in ("ff+10%", "ff-10%", "noise"):
                    out.append(task(kind, case, n, a, b))
                if big is None:
                    big = _big_ranges(fmu)
                lo, hi = np.interp(n, big[0], big[1]), np.interp(n, big[0], big[2])
                if lo + 1.0 <= min(a, b) and max(a, b) <= hi - 3.0:
                    out.append(task(kind, BIG_TURBO, n, a, b))
    return out


def _big_ranges(fmu):
    r = thread_runner(fmu).sibling(BIG_TURBO)
    sp = np.array(ROBUST_SPEEDS)
    return (
        sp,
        np.array([r.reset(0.0, 100.0, s)["p_ac"] for s in sp]),
        np.array([r.reset(100.0, 100.0, s)["p_ac"] for s in sp]),
    )


def run_here(todo, ship, progress=False) -> list:
    """The rows of the tasks ``todo`` run one after the other in this process on the
    shipment ``ship``. ``progress``: a line on stderr."""
    bar = Progress("grid", len(todo), enabled=progress)
    rows = []
    for t in todo:
        rows.append(run_task(t, ship))
        bar.advance(f"{t['controller']} {t['case']} {t['speed']:.0f} rpm")
    bar.close()
    return rows
