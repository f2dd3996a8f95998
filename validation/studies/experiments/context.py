"""What the experiments share: the run's :class:`Context` (the runner, the baseline and
big-turbo designs, the output folder, the nominal lambda) and the helpers of several
experiments (an open-loop u_wg step and its characteristics, number formatting).
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np

from ...control.loop import run_step
from ...control.pid import BoostPID
from ...core.fmu import BIG_TURBO
from ...core.plots import figure
from ...models.feedforward import FeedforwardWarning
from ...models.step_model import step_characteristics, step_experiment
from ...tuning.design import OUT_DIR, Design
from ...tuning.lambda_schedule import choose_lambda

NOMINAL_LAMBDA = "calibrated"


class Context:
    """Shared state of one validation run: the runner, the baseline and big-turbo
    designs, the output directory, and the nominal lambda."""

    def __init__(
        self,
        runner,
        out_dir: Path = OUT_DIR,
        plots: bool = True,
        cache: bool = True,
        nominal_lambda=NOMINAL_LAMBDA,
    ):
        self.runner = runner
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.plots = plots
        self.cache = cache
        self.nominal_lambda = nominal_lambda
        self.base = Design(runner, cache=cache)
        self._big = None

    @property
    def big(self) -> Design:
        if self._big is None:
            self._big = Design(
                self.runner.sibling(BIG_TURBO), speeds=(2500.0, 3500.0, 4500.0), cache=self.cache
            )
        return self._big

    def lam(self, design, speed) -> float:
        """The nominal lambda [s] at ``speed``: calibrated (default) or a fixed number."""
        if self.nominal_lambda == "calibrated":
            return self.best_lambda(design, speed)
        return float(self.nominal_lambda)

    def lam_label(self, design, speed) -> str:
        if self.nominal_lambda != "calibrated":
            return f"λ = {self.lam(design, speed):.2g} s (fixed)"
        lam = self.lam(design, speed)
        ok = design.extra[f"lambda@{float(speed):g}"]["met_target"]
        return f"λ = {lam:.2g} s ({'meets' if ok else 'least overshoot; misses'} the 5 kPa target)"

    def controller(self, design=None, lam=None, ff_error=0.0, speed=2500.0, **kw) -> BoostPID:
        """The PID of ``design`` (default baseline) with ``lam`` (default: nominal at ``speed``)."""
        design = design or self.base
        return design.controller(
            lam=self.lam(design, speed) if lam is None else lam, ff_error=ff_error, **kw
        )

    def best_lambda(self, design, speed):
        """lambda [s] chosen by :func:`~validation.tuning.lambda_schedule.choose_lambda` (cached)."""
        key = f"lambda@{float(speed):g}"
        if key not in design.extra:
            lam, met, _, ok = choose_lambda(design, speed)
            design.extra[key] = {"lambda": lam, "metrics": met, "met_target": ok}
            design.save()
        return design.extra[key]["lambda"]

    def step(self, speed, r0, r1, design=None, lam=None, ff_error=0.0, t_post=6.0, **kw):
        """One closed-loop reference step; returns (metrics, Trace)."""
        design = design or self.base
        if ff_error:
            kw.setdefault("ff_error_band", (r0, r1))  # wrong at the target, right at the start
        c = self.controller(design, lam, ff_error, speed=speed, **kw)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FeedforwardWarning)
            return run_step(design.runner, c, speed, r0, r1, t_post=t_post, params=design.params)

    def plot(self, pid, title, panels, **kw):
        if not self.plots:
            return None
        return figure(self.out_dir / f"{pid}.png", f"{pid}: {title}", panels, **kw)


def fmt(x, nd=1):
    """``x`` with ``nd`` decimals, "n/a" for None or a non-finite number."""
    return "n/a" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.{nd}f}"


def or_inf(x):
    """NaN/None (never settled) compares as +inf."""
    return math.inf if x is None or (isinstance(x, float) and math.isnan(x)) else x


def open_step(ctx, speed, u0, u1, params=None, t_pre=0.5, t_post=4.0, dt=0.01, runner=None):
    """An open-loop u_wg step u0 -> u1 [%] at ``speed`` (on ``ctx``'s runner unless
    ``runner``): (Trace, index of the step's sample)."""
    tr = step_experiment(runner or ctx.runner, speed, u0, u1, t_pre, t_post, dt, params)
    k0 = int(round(t_pre / dt))
    return tr, k0


def characteristics(tr, k0, sig):
    """The step characteristics of signal ``sig`` of ``tr`` after sample ``k0`` (its final
    value: the mean of the last 20 samples)."""
    y = tr[sig]
    return step_characteristics(tr.t[k0:] - tr.t[k0], y[k0:], y[k0], float(np.mean(y[-20:])))
