"""The step grid of the boost controllers, run in parallel through dask.distributed.

Grid: WOT, 2000-5500 rpm every 250 rpm; reference levels every 10 kPa inside
:func:`validation.tuning.tables_calibration.reference_band` (150-200 kPa and the reachable range;
the whole reachable range near 2000 rpm, with levels every 5 kPa), plus the
band's ends; every step of 10-40 kPa between two levels, up and down. Each
step runs 1 s before and 6 s after the reference step.

Both controllers run the same grid: ``two_dof`` (BoostController.fmu on the tables JSON,
:class:`validation.control.controller_fmu.TwoDofController`) and ``paper_pid`` (the paper's: :class:`validation.control.pid.BoostPID`
with the calibrated lambda(N), tau_f(N) of :mod:`validation.tuning.lambda_schedule`).

Robustness rows (both controllers, 2500-5500 rpm every 500 rpm, steps 150->180,
170->200, 200->170, 180->150 where reachable): the feedforward 10 % high / low at
the target (right at the start, as in P12); tuned on ``baseline`` and run on the
``big_turbo`` plant (started at its own steady state of the initial reference);
0.5 kPa white noise on the measured p_ac (a step under noise: the metrics are of
the true p_ac; the standard deviation of u_wg over the last 3 s is reported).

Noise rows (both controllers, every grid speed): steady references at the ends and
the middle of the reference band (:func:`validation.tuning.tables_calibration.noise_refs`), white noise of
0.5 kPa (``noise_steady``) and 1 kPa (``noise_1kpa``) on the measured p_ac, 8 s; the
standard deviations of u_wg and of the true p_ac over the last 5 s.

Targets (:func:`targets`): at 2500-5500 rpm overshoot <= 1.5 kPa, within +-1 kPa
<= 1.2 s after the step and staying, no oscillation beyond +-1 kPa, |error| <=
0.2 kPa 5 s after the step; at 2000-2250 rpm (spool-limited) overshoot <= 1 kPa,
no oscillation, within +-1 kPa by the full-effort time (u_wg = 100 % from the
step on) + 0.5 s; robust: feedforward +-10 % overshoot <= 5 kPa and within
+-1 kPa <= 1.5 s, big_turbo overshoot <= 3 kPa and no oscillation; a step under
0.5 kPa of noise: overshoot <= 1.5 kPa and within +-1 kPa <= 1.5 s (true p_ac); the
noise rows: the limits of :func:`noise_limits`. "No oscillation"
is ``swings == 0`` (:func:`validation.control.loop.step_metrics`): after the overshoot, which
its own target bounds, no excursion beyond +-1 kPa.

The tasks carry what they read (:func:`shipment`): the FMUs' bytes (the engine's and
BoostController.fmu), the controller tables and the paper controller's design and calibration, computed on the client. A
worker needs the installed ``validation`` package and nothing of the client's files; it
unpacks a shipment once (:func:`_unpack`, keyed by its content hash), loads the FMU once
(:func:`_runner`) and re-uses both for all its tasks. ``--local`` runs the same tasks on
the same shipment in this process.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import tempfile
import threading
import time
import warnings
from pathlib import Path

import numpy as np

from ..control import CONTROLLERS, PAPER_PID, TWO_DOF
from ..control.controller_fmu import (
    TwoDofController,
    controller_fmu,
    default_controller_fmu,
    load_tables,
)
from ..control.loop import run_step
from ..core.fmu import BIG_TURBO, FmuRunner
from ..core.plots import plt
from ..core.progress import Progress
from ..tuning.design import Design
from ..tuning.lambda_schedule import calibrate
from ..tuning.step_targets import (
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
    targets,
)

_W: dict = {}  # per process: FMU runners (one per thread), designs, tables, shipments
_UNPACK = threading.Lock()


def _runner(fmu):
    """This thread's runner of ``fmu`` (a dask worker may run tasks on several threads)."""
    key = ("runner", fmu, threading.get_ident())
    r = _W.get(key)
    if r is None:
        r = _W[key] = FmuRunner(fmu)
    return r


def _tables(path):
    t = _W.get(("tables", path))
    if t is None:
        t = _W[("tables", path)] = load_tables(path)
    return t


def controller_fmu_beside(fmu) -> Path:
    """BoostController.fmu beside the engine FMU ``fmu`` (as build-fmu and a shipment
    put it), else :func:`~validation.control.controller_fmu.default_controller_fmu`."""
    p = Path(fmu).with_name("BoostController.fmu")
    return p if p.is_file() else default_controller_fmu()


def _design(fmu):
    d = _W.get(("design", fmu))
    if d is None:
        d = _W[("design", fmu)] = Design(_runner(fmu))
    return d


def make_controller(kind, fmu, tables_path, ff_error=0.0, band=None):
    """The controller ``kind`` (:data:`~validation.control.TWO_DOF` or
    :data:`~validation.control.PAPER_PID`) tuned on the baseline engine."""
    if kind == TWO_DOF:
        return TwoDofController(
            _tables(tables_path),
            controller_fmu(controller_fmu_beside(fmu)),
            ff_error=ff_error,
            ff_error_band=band,
        )
    if kind == PAPER_PID:
        d = _design(fmu)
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
    metrics. ``ship``: the :func:`shipment` it runs on (the task's own ``fmu`` and
    ``tables`` paths, the client's, are then not read); without it, those paths."""

    fmu, tables = _unpack(ship) if ship is not None else (task["fmu"], task["tables"])
    kind, case = task["controller"], task["case"]
    speed, r0, r1 = task["speed"], task["r0"], task["r1"]
    runner = _runner(fmu)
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
    r = _runner(fmu).sibling(BIG_TURBO)
    sp = np.array(ROBUST_SPEEDS)
    return (
        sp,
        np.array([r.reset(0.0, 100.0, s)["p_ac"] for s in sp]),
        np.array([r.reset(100.0, 100.0, s)["p_ac"] for s in sp]),
    )


def _start_client(scheduler=None, workers=None):
    from dask.distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(
        n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=50
    )
    return Client(cluster), cluster


def run_grid(
    fmu,
    tables_path,
    speeds=GRID_SPEEDS,
    controllers=CONTROLLERS,
    robust=True,
    scheduler=None,
    workers=None,
    local=False,
    design=None,
    progress=False,
):
    """Run every task; returns (rows, wall time [s]). ``local``: in this process, no dask.
    ``design``: the paper controller's :class:`~validation.tuning.design.Design` on ``fmu``
    (default: the one of the disk cache, calibrated here if it is not). ``progress``: show
    the tasks done on the terminal (dask's progress bar; a line on stderr with ``local``)."""
    t0 = time.time()
    fmu, tables_path = str(fmu), str(tables_path)
    if PAPER_PID in controllers:
        design = _prepare_paper(fmu, design)
    todo = tasks(fmu, tables_path, speeds, controllers, robust)
    ship = shipment(fmu, tables_path, todo, design)
    if local:
        bar = Progress("grid", len(todo), enabled=progress)
        rows = []
        for t in todo:
            rows.append(run_task(t, ship))
            bar.advance(f"{t['controller']} {t['case']} {t['speed']:.0f} rpm")
        bar.close()
    else:
        client, cluster = _start_client(scheduler, workers)
        try:
            # One key holds the shipment and every task depends on it: a worker fetches it
            # once (from the scheduler's graph or a peer), and if the workers holding it die
            # dask recomputes it from the graph like any lost result.
            carried = client.submit(_carry, ship, pure=False)
            futures = client.map(run_task, todo, ship=carried, pure=False)
            if progress:
                from distributed import progress as dask_progress  # dask: heavy, as above

                dask_progress(futures)
            rows = client.gather(futures)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    for r in rows:
        r["targets"] = targets(r)
        r["pass"] = all(r["targets"].values())
    return rows, time.time() - t0


def _prepare_paper(fmu, design=None):
    """The paper controller's design (``design``, default :func:`_design`) with its fits and
    λ(N) calibration, computed here, on the client, where missing; the tasks carry it
    (:func:`shipment`)."""

    d = design or _design(fmu)
    d.fits()
    if not d.calibration:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            calibrate(d)
    return d


# -- what the tasks carry: the workers of a cluster share no files with the client ------


def shipment(fmu, tables_path, todo, design=None) -> dict:
    """Everything the tasks ``todo`` read, as values: the bytes of the FMU and of the
    ``big_turbo`` FMU beside it if a task runs it (:meth:`~validation.core.fmu.FmuRunner.sibling_path`),
    the controller tables, and the paper controller's design and calibration
    (``design``, default :func:`_design`; :meth:`~validation.tuning.design.Design.to_dict`, after
    :func:`_prepare_paper`). ``key``: SHA-256 of all of it (16 hex digits)."""
    runner = _runner(fmu)
    paths = [runner.path] + [runner.sibling_path(BIG_TURBO)] * any(
        t["case"] == BIG_TURBO for t in todo
    )  # run_task's
    fmus = {p.name: p.read_bytes() for p in paths}
    if any(t["controller"] == TWO_DOF for t in todo):
        c = controller_fmu_beside(fmu)
        fmus["BoostController.fmu"] = c.read_bytes()
    tables = load_tables(tables_path)
    runs_paper_pid = any(t["controller"] == PAPER_PID for t in todo)
    design = (design or _design(fmu)).to_dict() if runs_paper_pid else None
    h = hashlib.sha256()
    for name, data in sorted(fmus.items()):
        h.update(f"{name}:{len(data)}:".encode())
        h.update(data)
    h.update(json.dumps([tables, design], sort_keys=True).encode())
    return {
        "key": h.hexdigest()[:16],
        "fmu": runner.path.name,
        "fmus": fmus,
        "tables": tables,
        "design": design,
    }


def _carry(ship: dict) -> dict:
    """The shipment as the result of one task (run_grid)."""
    return ship


def _scratch() -> Path:
    """A folder of this process for unpacked shipments: the dask worker's own directory
    (removed with the worker), else a temporary folder removed at exit."""
    try:
        from distributed import get_worker

        return Path(get_worker().local_directory)
    except (ImportError, ValueError):  # not in a dask worker
        d = _W.get("scratch")
        if d is None:
            d = _W["scratch"] = tempfile.TemporaryDirectory(prefix="validation-grid-")
        return Path(d.name)


def _unpack(ship: dict) -> tuple[str, str]:
    """(FMU path, tables key) of the shipment ``ship`` in this process, unpacked once per
    ``key`` (the threads of a worker wait for the first): the FMUs written to
    :func:`_scratch`, the tables and the paper design put in the process cache."""
    with _UNPACK:
        return _W.get(("shipment", ship["key"])) or _unpack_to_scratch(ship)


def _unpack_to_scratch(ship: dict) -> tuple[str, str]:
    folder = _scratch() / f"grid-{ship['key']}"
    folder.mkdir(parents=True, exist_ok=True)
    for name, data in ship["fmus"].items():
        (folder / name).write_bytes(data)
    fmu, tables = str(folder / ship["fmu"]), f"shipment:{ship['key']}"
    _W[("tables", tables)] = ship["tables"]
    if ship["design"] is not None:
        _W[("design", fmu)] = Design.from_dict(_runner(fmu), ship["design"])
    got = _W[("shipment", ship["key"])] = (fmu, tables)
    return got


def _worst(vals, key=max):
    vals = [math.inf if v is None else v for v in vals]
    return key(vals) if vals else None


def summary(rows) -> dict:
    """Worst cases per (controller, speed) of the nominal grid, and per (controller, case) of
    the robustness rows."""
    out = {"per_speed": {}, "robust": {}, "robust_per_speed": {}, "noise": {}}
    for kind in sorted({r["controller"] for r in rows}, key=CONTROLLERS.index):
        ps = {}
        for n in sorted(
            {r["speed"] for r in rows if r["controller"] == kind and r["case"] == "nominal"}
        ):
            rs = [
                r
                for r in rows
                if r["controller"] == kind and r["case"] == "nominal" and r["speed"] == n
            ]
            ps[n] = {
                "steps": len(rs),
                "worst_overshoot_kpa": _worst([r["overshoot_kpa"] for r in rs]),
                "worst_time_to_1kpa_s": _worst([r["time_to_1kpa_s"] for r in rs]),
                "worst_abs_error_at_5s_kpa": _worst(
                    [
                        None if r["error_at_5s_kpa"] is None else abs(r["error_at_5s_kpa"])
                        for r in rs
                    ]
                ),
                "max_oscillations": _worst([r["oscillations"] for r in rs]),
                "max_swings": _worst([r["swings"] for r in rs]),
                "passed": sum(r["pass"] for r in rs),
            }
            if n < 2500.0:
                ps[n]["worst_margin_to_full_effort_s"] = _worst(
                    [
                        (r["time_to_1kpa_s"] if r["time_to_1kpa_s"] is not None else math.inf)
                        - (
                            r.get("full_effort_s")
                            if r.get("full_effort_s") is not None
                            else math.nan
                        )
                        for r in rs
                    ]
                )
        out["per_speed"][kind] = ps
        rb = {}
        for case in ("ff+10%", "ff-10%", "big_turbo", "noise"):
            rs = [r for r in rows if r["controller"] == kind and r["case"] == case]
            if not rs:
                continue
            rb[case] = {
                "steps": len(rs),
                "worst_overshoot_kpa": _worst([r["overshoot_kpa"] for r in rs]),
                "worst_time_to_1kpa_s": _worst([r["time_to_1kpa_s"] for r in rs]),
                "max_oscillations": _worst([r["oscillations"] for r in rs]),
                "max_swings": _worst([r["swings"] for r in rs]),
                "passed": sum(r["pass"] for r in rs),
            }
            if case == "noise":
                rb[case]["u_std_pct_max"] = _worst([r["u_std_pct"] for r in rs])
                rb[case]["u_std_pct_mean"] = float(np.mean([r["u_std_pct"] for r in rs]))
        out["robust"][kind] = rb
        rs_speed = {}
        for r in rows:
            if r["controller"] == kind and r["case"] in FF_CASES:
                c = rs_speed.setdefault(r["speed"], {}).setdefault(
                    r["case"],
                    {
                        "steps": 0,
                        "worst_overshoot_kpa": 0.0,
                        "worst_time_to_1kpa_s": 0.0,
                        "passed": 0,
                    },
                )
                c["steps"] += 1
                c["worst_overshoot_kpa"] = max(c["worst_overshoot_kpa"], r["overshoot_kpa"])
                c["worst_time_to_1kpa_s"] = _worst([c["worst_time_to_1kpa_s"], r["time_to_1kpa_s"]])
                c["passed"] += bool(r["pass"])
        out["robust_per_speed"][kind] = dict(sorted(rs_speed.items()))
        nz = {}
        for n in sorted(
            {r["speed"] for r in rows if r["controller"] == kind and r["case"] in NOISE_CASES}
        ):
            cell = {}
            for case in NOISE_CASES:
                rs = [
                    r
                    for r in rows
                    if r["controller"] == kind and r["case"] == case and r["speed"] == n
                ]
                if rs:
                    cell[case] = {
                        "rows": len(rs),
                        "u_std_pct_max": max(r["u_std_pct"] for r in rs),
                        "p_ac_std_kpa_max": max(r["p_ac_std_kpa"] for r in rs),
                        "passed": sum(r["pass"] for r in rs),
                    }
            nz[n] = cell
        out["noise"][kind] = nz
    return out


SIGNED_SIZES = (40.0, 30.0, 20.0, 10.0, -10.0, -20.0, -30.0, -40.0)


#: The feedforward-error robustness cases.
FF_CASES = ("ff+10%", "ff-10%")
#: The noise strips of the heat map: (row key, label, colour scale maximum).
NOISE_STRIPS = (("u_std_pct", "u_wg std [%]", 2.0), ("p_ac_std_kpa", "true p_ac std [kPa]", 1.0))


def _noise_strip(ax, rows, kind, speeds, key="u_std_pct", label="u_wg std [%]", vmax=2.0):
    """The worst ``key`` per speed of the steady noise rows (one line per noise level),
    colours over 0-``vmax`` (for u_wg: the largest limit at 0.5 kPa, 2 %)."""
    cases = list(NOISE_CASES)
    m = np.full((len(cases), len(speeds)), np.nan)
    for r in rows:
        if r["controller"] == kind and r["case"] in NOISE_CASES and r["speed"] in speeds:
            a, b = cases.index(r["case"]), speeds.index(r["speed"])
            m[a, b] = r[key] if np.isnan(m[a, b]) else max(m[a, b], r[key])
    ax.imshow(m, aspect="auto", cmap="magma_r", vmin=0, vmax=vmax)
    ax.set_xticks(range(len(speeds)), [f"{s:.0f}" for s in speeds], rotation=90, fontsize=7)
    ax.set_yticks(range(len(cases)), [f"σ {NOISE_CASES[c]:g} kPa" for c in cases], fontsize=7)
    ax.set_title(f"{kind}: worst {label} with noise on p_ac, steady references", fontsize=9)
    for a in range(m.shape[0]):
        for b in range(m.shape[1]):
            if not np.isnan(m[a, b]):
                ax.text(
                    b,
                    a,
                    f"{m[a, b]:.2f}",
                    ha="center",
                    va="center",
                    fontsize=6,
                    color="w" if m[a, b] > 0.6 * vmax else "k",
                )


def heatmap(rows, path: Path):
    """PNG: worst time to +-1 kPa and worst overshoot over (speed, signed step size), and
    the worst u_wg and true p_ac deviations of the steady noise rows per speed
    (:data:`NOISE_STRIPS`), one column per controller."""

    kinds = sorted({r["controller"] for r in rows}, key=CONTROLLERS.index)
    nom = [r for r in rows if r["case"] == "nominal"]
    speeds = sorted({r["speed"] for r in nom})
    speeds = speeds or sorted({r["speed"] for r in rows})

    def cls(d):  # signed size class (10..40, low-speed 15 -> 20)
        s = min(SIGNED_SIZES, key=lambda x: abs(x - d))
        return s

    fig, axes = plt.subplots(
        2 + len(NOISE_STRIPS),
        len(kinds),
        figsize=(6.5 * len(kinds), 12.5),
        squeeze=False,
        gridspec_kw={"height_ratios": [4, 4] + [1.6] * len(NOISE_STRIPS)},
    )
    for j, kind in enumerate(kinds):
        for i, (key, label, vmax) in enumerate(
            (
                ("time_to_1kpa_s", "time to ±1 kPa [s]", 3.0),
                ("overshoot_kpa", "overshoot [kPa]", 6.0),
            )
        ):
            m = np.full((len(SIGNED_SIZES), len(speeds)), np.nan)
            for r in nom:
                if r["controller"] != kind:
                    continue
                a = SIGNED_SIZES.index(cls(r["r1"] - r["r0"]))
                b = speeds.index(r["speed"])
                v = r[key]
                v = vmax * 2 if v is None else v
                m[a, b] = v if np.isnan(m[a, b]) else max(m[a, b], v)
            ax = axes[i][j]
            im = ax.imshow(m, aspect="auto", cmap="viridis", vmin=0, vmax=vmax, origin="upper")
            ax.set_xticks(range(len(speeds)), [f"{s:.0f}" for s in speeds], rotation=90, fontsize=7)
            ax.set_yticks(range(len(SIGNED_SIZES)), [f"{s:+.0f}" for s in SIGNED_SIZES])
            ax.set_xlabel("speed [rpm]")
            ax.set_ylabel("step [kPa]")
            ax.set_title(f"{kind}: worst {label}")
            for a in range(m.shape[0]):
                for b in range(m.shape[1]):
                    if not np.isnan(m[a, b]):
                        ax.text(
                            b,
                            a,
                            f"{m[a, b]:.1f}",
                            ha="center",
                            va="center",
                            fontsize=6,
                            color="w" if m[a, b] < 0.6 * vmax else "k",
                        )
            fig.colorbar(im, ax=ax)
        for i, (key, label, vmax) in enumerate(NOISE_STRIPS):
            _noise_strip(axes[2 + i][j], rows, kind, speeds, key, label, vmax)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _robust_per_speed_lines(summ, kinds, f) -> list:
    """Markdown lines: the feedforward +-10 % rows per speed (summary's robust_per_speed)."""
    rps = summ.get("robust_per_speed", {})
    rspeeds = sorted({n for k in kinds for n in rps.get(k, {})})
    if not rspeeds:
        return []
    cols = " | ".join(
        f"{k}: ff+10% overshoot [kPa] | {k}: ff+10% t ±1 kPa [s] | {k}: ff-10% overshoot [kPa] | "
        f"{k}: ff-10% t ±1 kPa [s] | {k}: pass"
        for k in kinds
    )
    lines = [
        "",
        "The feedforward ±10 % rows per speed (worst of the steps; targets: overshoot ≤ 5 kPa, "
        "within ±1 kPa ≤ 1.5 s):",
        "",
        f"| speed [rpm] | {cols} |",
        "|---|" + "---|" * (5 * len(kinds)),
    ]
    for n in rspeeds:
        cells = []
        for k in kinds:
            c = rps.get(k, {}).get(n, {})
            a, b = c.get("ff+10%"), c.get("ff-10%")
            if not a or not b:
                cells += ["-"] * 5
                continue
            cells += [
                f(a["worst_overshoot_kpa"]),
                f(a["worst_time_to_1kpa_s"]),
                f(b["worst_overshoot_kpa"]),
                f(b["worst_time_to_1kpa_s"]),
                f"{a['passed'] + b['passed']}/{a['steps'] + b['steps']}",
            ]
        lines.append(f"| {n:.0f} | " + " | ".join(cells) + " |")
    return lines


#: What the controller labels of the grid's tables and rows stand for.
LEGEND = (
    f"{TWO_DOF} = the two-degree-of-freedom controller (feedforward + IMC-PID), "
    "BoostController.fmu on its shipped tables "
    "(`fmu-src/controller/resources/controller-baseline.json`); "
    f"{PAPER_PID} = the paper's PID with the calibrated λ(N), τ_f(N) above."
)


def summary_markdown(summ, wall=None) -> list:
    """Markdown lines: the worst case per speed, the two-degree-of-freedom
    controller beside the paper's PID, then the robustness rows."""
    kinds = [k for k in CONTROLLERS if k in summ["per_speed"]]
    head = (
        "| speed [rpm] | "
        + " | ".join(
            f"{k}: overshoot [kPa] | {k}: t ±1 kPa [s] | {k}: abs(e) at 5 s [kPa] | {k}: pass"
            for k in kinds
        )
        + " |"
    )
    lines = [head, "|---|" + "---|" * (4 * len(kinds))]

    def f(x, nd=2):
        return (
            "never"
            if x is None or (isinstance(x, float) and not math.isfinite(x))
            else f"{x:.{nd}f}"
        )

    speeds = sorted({n for k in kinds for n in summ["per_speed"][k]})
    for n in speeds:
        cells = []
        for k in kinds:
            p = summ["per_speed"][k].get(n)
            if p is None:
                cells += ["-"] * 4
                continue
            cells += [
                f(p["worst_overshoot_kpa"]),
                f(p["worst_time_to_1kpa_s"]),
                f(p["worst_abs_error_at_5s_kpa"]),
                f"{p['passed']}/{p['steps']}",
            ]
        lines.append(f"| {n:.0f} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "| robustness | "
        + " | ".join(
            f"{k}: worst overshoot [kPa] | {k}: worst t ±1 kPa [s] | {k}: pass" for k in kinds
        )
        + " |",
        "|---|" + "---|" * (3 * len(kinds)),
    ]
    for case in ("ff+10%", "ff-10%", "big_turbo", "noise"):
        cells = []
        for k in kinds:
            p = summ["robust"].get(k, {}).get(case)
            if p is None:
                cells += ["-"] * 3
                continue
            extra = (
                f" (u_wg std max {p['u_std_pct_max']:.2f} %, mean {p['u_std_pct_mean']:.2f} %)"
                if case == "noise"
                else ""
            )
            cells += [
                f(p["worst_overshoot_kpa"]),
                f(p["worst_time_to_1kpa_s"]) + extra,
                f"{p['passed']}/{p['steps']}",
            ]
        lines.append(
            f"| {'noise (step, σ 0.5 kPa)' if case == 'noise' else case} | "
            + " | ".join(cells)
            + " |"
        )
    lines += _robust_per_speed_lines(summ, kinds, f)
    nz = summ.get("noise", {})
    nspeeds = sorted({n for k in kinds for n in nz.get(k, {})})
    if nspeeds:
        lines += [
            "",
            "Noise on the measured p_ac at steady references (the ends and the middle of the "
            "band; worst of the three): standard deviations of u_wg and of the true p_ac. Limits: "
            "σ 0.5 kPa: u_wg ≤ 0.75 % (2 % below 2500 rpm), p_ac ≤ 0.5 kPa; σ 1 kPa: u_wg ≤ 1.5 % "
            "at every speed, no limit cycle.",
            "",
            "| speed [rpm] | "
            + " | ".join(
                f"{k}: u_wg std σ 0.5 [%] | {k}: p_ac std σ 0.5 [kPa] | {k}: u_wg std σ 1 [%] | "
                f"{k}: p_ac std σ 1 [kPa] | {k}: pass"
                for k in kinds
            )
            + " |",
            "|---|" + "---|" * (5 * len(kinds)),
        ]
        for n in nspeeds:
            cells = []
            for k in kinds:
                c = nz.get(k, {}).get(n, {})
                a, b = c.get("noise_steady"), c.get("noise_1kpa")
                if not a or not b:
                    cells += ["-"] * 5
                    continue
                cells += [
                    f(a["u_std_pct_max"]),
                    f(a["p_ac_std_kpa_max"]),
                    f(b["u_std_pct_max"]),
                    f(b["p_ac_std_kpa_max"]),
                    f"{a['passed'] + b['passed']}/{a['rows'] + b['rows']}",
                ]
            lines.append(f"| {n:.0f} | " + " | ".join(cells) + " |")
    if wall is not None:
        lines += ["", f"Grid wall time: {wall:.1f} s."]
    return lines
