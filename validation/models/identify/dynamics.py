"""Eq. 6 on the steps (the position dynamics): beta and T by least squares of the model's
position response on the measured one, or, without position data, of the FMU's boost
on the measured boost (:func:`fit_dynamics_boost`).
"""

from __future__ import annotations

import shutil
import tempfile
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import OptimizeResult, least_squares

from ...core.fmu import FmuRunner
from ..actuator import Actuator, position_response
from ..synth import fmu_with_params
from .data import DataError, Measurement
from .limits import REST_TIME, STEP_SMOOTH
from .stats import confidence, fit_stats

#: FMI names of the eq. 6 parameters (the boost-based fit sets them on the FMU).
FMI_BETA, FMI_T = "beta_wg", "T_wg"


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
