"""The paper's experiments P1-P14 on the FMU.

Each ``pN(ctx)`` runs one experiment of ``docs/validation.md`` §5 and returns a
result dict: ``id``, ``figure`` (the paper's figure/section), ``paper`` (what the
paper reports), ``ours`` (what the FMU gives), ``checks`` (name -> bool),
``passed``, ``metrics`` (numbers) and ``plot`` (PNG path). All closed-loop
experiments use :func:`validation.control.loop.run_step`; all plots use
:func:`validation.core.plots.figure`.

Nominal controller: the paper's way of tuning, i.e. lambda chosen per speed so
that a 30 kPa step overshoots at most 5 kPa with the fastest rise
(:func:`validation.tuning.lambda_schedule.choose_lambda`; the paper's design target), with the
gain schedule identified on the FMU. ``Context(nominal_lambda=2.0)`` uses the
paper's starting point lambda = 2 s instead.
"""

from __future__ import annotations

import math
import time
import warnings
from pathlib import Path

import numpy as np

from ..control.controller_fmu import TwoDofController
from ..control.imc import Gains, GainSchedule, imc_gains
from ..control.loop import run_closed_loop, run_step, step_metrics
from ..control.pid import BoostPID
from ..core.fmu import BIG_TURBO
from ..core.plots import LABELS, figure, trace_panels
from ..core.report import result
from ..models.actuator import small_opening
from ..models.feedforward import FeedforwardWarning
from ..models.step_model import fit_step, identify_step_model, step_characteristics, step_experiment
from ..models.synth import actuator_of
from ..tuning.design import OUT_DIR, Design, ident_step_duties
from ..tuning.lambda_schedule import choose_lambda
from .cosim import experiment as cosim_experiment
from .linearize import check, linearize

NOMINAL_LAMBDA = "calibrated"
NO_DYN = {"position_dynamics": False}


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


def _fmt(x, nd=1):
    return "n/a" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.{nd}f}"


def _slow(x):
    """NaN/None (never settled) compares as +inf."""
    return math.inf if x is None or (isinstance(x, float) and math.isnan(x)) else x


# ---------------------------------------------------------------------------
def p1(ctx):
    """Fig. 3: WOT, slow ramp of u_wg from 100 % down to 0 at two speeds."""
    speeds = (2500.0, 4500.0)
    t_hold, t_ramp, dt = 2.0, 120.0, 0.1
    u_of_t = lambda t: float(np.clip(100.0 - 100.0 * (t - t_hold) / t_ramp, 0.0, 100.0))  # noqa: E731
    checks, metrics, traces = {}, {}, []
    act = actuator_of(ctx.runner)
    for n in speeds:
        tr = ctx.runner.run_open_loop(u_of_t, t_hold + t_ramp + 2.0, dt, speed=n)
        traces.append((f"{n:.0f} rpm", tr))
        m = tr.t >= t_hold
        pwg, x, pac = tr["p_wg"][m], tr["x_wg"][m], tr["p_ac"][m]
        p0 = float(act.p0(n))
        p_open = p0 - act.amp_a / act.k_wg
        shut = pwg < p_open - 1.5
        openm = pwg > p0 + 2.0
        k1s = int(round(1.0 / dt))
        # p0 estimate: p_wg where x_wg first exceeds A/pi (x_s(0) = A/pi)
        above = np.nonzero(x > act.amp_a / np.pi)[0]
        p0_est = float(pwg[above[0]]) if len(above) else float("nan")
        tag = f"{n:.0f}"
        checks[f"{tag}: p_wg rises as u_wg falls"] = np.min(np.diff(pwg[::k1s])) > -0.3
        checks[f"{tag}: x_wg = 0 while p_wg < p0-A/k"] = shut.any() and np.max(x[shut]) <= 0.05
        checks[f"{tag}: x_wg > 0 once p_wg > p0"] = openm.any() and np.min(x[openm]) > 1.0
        checks[f"{tag}: p_ac falls as the WG opens"] = (
            pac[-1] < pac[0] - 20.0 and np.max(np.diff(pac[::k1s])) < 0.3
        )
        metrics[tag] = {
            "p0_estimate_kpa": p0_est,
            "p0_spec_kpa": p0,
            "p_ac_at_u100_kpa": float(pac[0]),
            "p_ac_at_u0_kpa": float(pac[-1]),
            "x_wg_at_u0": float(x[-1]),
        }
    checks["p0 falls with speed"] = (
        metrics["2500"]["p0_estimate_kpa"] > metrics["4500"]["p0_estimate_kpa"]
    )
    panels = trace_panels(traces, ("u_wg", "p_wg", "x_wg", "p_ac"))
    panels.append(
        {
            "ylabel": "x_wg [%]",
            "xlabel": "p_wg [kPa]",
            "lines": [(tr["p_wg"], tr["x_wg"], lbl, {}) for lbl, tr in traces],
        }
    )
    plot = ctx.plot("P1", "WOT, slow u_wg ramp 100 -> 0 % (cf. Fig. 3)", panels)
    ours = "; ".join(
        f"{k} rpm: WG opens at p_wg = {_fmt(v['p0_estimate_kpa'])} kPa "
        f"(FMU set p0 {v['p0_spec_kpa']:.0f}), p_ac {v['p_ac_at_u100_kpa']:.0f} -> "
        f"{v['p_ac_at_u0_kpa']:.0f} kPa"
        for k, v in metrics.items()
    )
    return result(
        "P1",
        "Fig. 3",
        "as u_wg falls p_wg rises; WG shut until p_wg > p0(N), then x_wg rises and p_ac falls",
        ours,
        checks,
        metrics,
        plot,
    )


def _stationary_sweep(ctx, speed, duties, params=None):
    rows = [ctx.runner.reset(u, 100.0, speed, params) for u in duties]
    return {k: np.array([r[k] for r in rows]) for k in rows[0]}


def p2(ctx):
    """Fig. 4, eq. 2-3: the small-opening correction, seen through the FMU."""
    speed = 2500.0
    duties = np.unique(np.r_[np.arange(45.0, 75.0, 0.25), np.arange(75.0, 100.1, 2.5)])
    on = _stationary_sweep(ctx, speed, duties, {"small_opening_correction": True})
    off = _stationary_sweep(ctx, speed, duties, {"small_opening_correction": False})
    sel = off["x_wg"] > 0.5
    k, c = np.polyfit(off["p_wg"][sel], off["x_wg"][sel], 1)
    p0 = -c / k
    xbar = k * (on["p_wg"] - p0)
    A = actuator_of(ctx.runner).amp_a
    model = small_opening(xbar, A)
    order = np.argsort(xbar)
    xs, xo = xbar[order], on["x_wg"][order]
    err = float(np.max(np.abs(on["x_wg"] - model)))
    at0 = float(np.interp(0.0, xs, xo))
    low = xs <= -A - 0.2
    high = xs >= A + 0.2
    checks = {
        "x_wg = 0 for xbar <= -A": low.any() and np.max(xo[low]) <= 0.01,
        "x_wg = A/pi at xbar = 0": abs(at0 - A / np.pi) < 0.15,
        "dx = 0 for xbar >= A": high.any() and np.max(np.abs(xo[high] - xs[high])) < 0.1,
        "monotone": np.min(np.diff(xo)) > -1e-3,
        "continuous (no jump > 0.6 %/0.5 %-xbar)": np.max(
            np.abs(np.diff(xo)) / np.maximum(np.diff(xs), 0.5)
        )
        < 1.2,
        "matches eq. 2-3 within 0.2 %": err < 0.2,
    }
    xg = np.linspace(-2 * A, 2 * A, 201)
    panels = [
        {
            "ylabel": "x_wg [%]",
            "xlabel": "static position x̄ = k(p_wg - p0) [%]",
            "lines": [
                (xs, xo, "FMU, correction on", {"marker": ".", "linestyle": "none"}),
                (
                    off_x := k * (off["p_wg"] - p0),
                    off["x_wg"],
                    "FMU, correction off",
                    {"marker": "x", "linestyle": "none", "markersize": 3},
                ),
                (xg, small_opening(xg, A), f"eq. 2-3, A = {A:g} %", {"color": "k"}),
                (xg, np.maximum(xg, 0), "max(0, x̄)", {"color": "grey", "linestyle": ":"}),
            ],
            "title": "small-opening correction (cf. Fig. 4)",
        },
        {
            "ylabel": "Δx [%]",
            "xlabel": "x̄ [%]",
            "lines": [
                (xs, xo - np.maximum(xs, 0), "FMU", {"marker": ".", "linestyle": "none"}),
                (xg, small_opening(xg, A) - np.maximum(xg, 0), "eq. 2-3", {"color": "k"}),
            ],
        },
    ]
    del off_x
    plot = ctx.plot("P2", f"small-opening correction at {speed:.0f} rpm (stationary)", panels)
    metrics = {
        "k_fit_pct_per_kpa": float(k),
        "p0_fit_kpa": float(p0),
        "x_at_xbar0": at0,
        "A_over_pi": A / np.pi,
        "max_dev_from_eq23": err,
    }
    ours = (
        f"from stationary FMU runs: k = {k:.2f} %/kPa, p0 = {p0:.1f} kPa; x_wg(x̄=0) = {at0:.2f} % "
        f"(A/π = {A / np.pi:.2f}); max deviation from eq. 2-3 {err:.3f} %"
    )
    return result(
        "P2",
        "Fig. 4, eq. 2-3",
        "x_wg = 0 at x̄ = -A, Δx = A/π at x̄ = 0, Δx = 0 for x̄ ≥ A; continuous and monotone",
        ours,
        checks,
        metrics,
        plot,
    )


def p3(ctx):
    """Fig. 6, eq. 4: actuator pressure versus duty cycle (stationary)."""
    u_min, u_max = 12.5, 94.5
    duties = np.unique(np.r_[np.arange(0.0, 100.1, 2.5), 12.4, 12.6, 94.4, 94.6])
    checks, metrics, panels = {}, {}, []
    for n in (2500.0, 4500.0):
        d = _stationary_sweep(ctx, n, duties)
        lo, hi = duties < u_min, duties > u_max
        mid = (duties >= u_min) & (duties <= u_max)
        s = (duties[mid] - u_min) / (u_max - u_min)
        f = (d["p_wg"][mid] - d["p_ac"][mid]) / (d["p_bc"][mid] - d["p_ac"][mid])
        c2, c1, c0 = np.polyfit(s, f, 2)
        res = float(np.max(np.abs(np.polyval([c2, c1, c0], s) - f)))
        tag = f"{n:.0f}"
        checks[f"{tag}: p_wg = p_ac below u_min"] = (
            np.max(np.abs(d["p_wg"][lo] - d["p_ac"][lo])) < 0.05
        )
        checks[f"{tag}: p_wg = p_bc above u_max"] = (
            np.max(np.abs(d["p_wg"][hi] - d["p_bc"][hi])) < 0.05
        )
        checks[f"{tag}: quadratic in between"] = res < 0.005 and abs(c2) > 0.02
        checks[f"{tag}: continuous at u_min and u_max"] = (
            abs(c0) < 0.005 and abs(c0 + c1 + c2 - 1) < 0.005
        )
        metrics[tag] = {
            "kappa": float(-c2),
            "fit_residual": res,
            "f(0)": float(c0),
            "f(1)": float(c0 + c1 + c2),
        }
        panels.append(
            {
                "ylabel": "pressure [kPa]",
                "xlabel": "u_wg [%]",
                "title": f"{tag} rpm",
                "lines": [
                    (duties, d["p_wg"], "p_wg", {"marker": ".", "color": "C0"}),
                    (duties, d["p_ac"], "p_ac", {"color": "C1"}),
                    (duties, d["p_bc"], "p_bc", {"color": "C2"}),
                ],
                "vspans": [(0, u_min), (u_max, 100)],
            }
        )
    plot = ctx.plot("P3", "actuator pressure vs duty cycle, stationary (cf. Fig. 6)", panels)
    ours = "; ".join(
        f"{k} rpm: κ = {v['kappa']:.3f}, quadratic residual {v['fit_residual']:.1e}, "
        f"f(u_min) = {v['f(0)']:.3f}, f(u_max) = {v['f(1)']:.3f}"
        for k, v in metrics.items()
    )
    return result(
        "P3",
        "Fig. 6, eq. 4",
        "p_wg = p_ac below u_min = 12.5 %, p_bc above u_max = 94.5 %, "
        "quadratic in between, continuous at both ends",
        ours,
        checks,
        metrics,
        plot,
    )


def _open_step(ctx, speed, u0, u1, params=None, t_pre=0.5, t_post=4.0, dt=0.01, runner=None):
    tr = step_experiment(runner or ctx.runner, speed, u0, u1, t_pre, t_post, dt, params)
    k0 = int(round(t_pre / dt))
    return tr, k0


def _over(tr, k0, sig):
    y = tr[sig]
    return step_characteristics(tr.t[k0:] - tr.t[k0], y[k0:], y[k0], float(np.mean(y[-20:])))


def p4(ctx):
    """Figs. 8-9, eq. 6: u_wg steps, p_wg at 4000 rpm and x_wg at 4500 rpm."""
    runs = {}
    for dyn in (True, False):
        p = {"position_dynamics": dyn}
        runs[("pwg", dyn)] = _open_step(ctx, 4000.0, 30.0, 44.0, p)
        runs[("xwg", dyn)] = _open_step(ctx, 4500.0, 44.0, 30.0, p)
    o_pwg = {d: _over(*runs[("pwg", d)], "p_wg")[0] for d in (True, False)}
    o_xwg = {d: _over(*runs[("xwg", d)], "x_wg")[0] for d in (True, False)}
    checks = {
        "p_wg overshoots (dynamics on)": o_pwg[True] > 0.3,
        "p_wg overshoots (static model)": o_pwg[False] > 0.3,
        "x_wg overshoots with eq. 6": o_xwg[True] > 1.0,
        "x_wg overshoot larger with eq. 6 than static": o_xwg[True] > o_xwg[False] + 0.5,
    }
    lab = {True: "with position dynamics (6)", False: "static position"}
    t0 = 0.5
    panels = [
        {
            "ylabel": LABELS["p_wg"],
            "title": "4000 rpm, u_wg 30 -> 44 %",
            "lines": [
                (runs[("pwg", d)][0].t - t0, runs[("pwg", d)][0]["p_wg"], lab[d], {})
                for d in (True, False)
            ],
        },
        {
            "ylabel": LABELS["x_wg"],
            "title": "4500 rpm, u_wg 44 -> 30 %",
            "lines": [
                (runs[("xwg", d)][0].t - t0, runs[("xwg", d)][0]["x_wg"], lab[d], {})
                for d in (True, False)
            ],
        },
        {
            "ylabel": LABELS["u_wg"],
            "lines": [
                (runs[("pwg", True)][0].t - t0, runs[("pwg", True)][0]["u_wg"], "4000 rpm", {}),
                (runs[("xwg", True)][0].t - t0, runs[("xwg", True)][0]["u_wg"], "4500 rpm", {}),
            ],
        },
    ]
    plot = ctx.plot("P4", "actuator step responses (cf. Figs. 8-9)", panels)
    metrics = {
        "p_wg_overshoot_kpa": {"dynamics": o_pwg[True], "static": o_pwg[False]},
        "x_wg_overshoot_pct": {"dynamics": o_xwg[True], "static": o_xwg[False]},
    }
    ours = (
        f"p_wg overshoot {o_pwg[True]:.1f} kPa (static: {o_pwg[False]:.1f}); x_wg overshoot "
        f"{o_xwg[True]:.1f} %-pt with (6) vs {o_xwg[False]:.1f} static"
    )
    note = (
        f"the x_wg peaks differ by only {o_xwg[True] - o_xwg[False]:.1f} %-pt: in the model the static "
        f"position also spikes, because p_wg itself jumps with u_wg and then recovers with p_ac (p_wg "
        f"overshoot {o_pwg[False]:.1f} kPa × k); the dynamics (6) delay the peak, raise it and add an "
        f"undershoot (see the plot)"
    )
    return result(
        "P4",
        "Figs. 8-9, eq. 6",
        "p_wg overshoots (coupling through p_ac); x_wg overshoots "
        "more with the dynamics (6), β > 1, than static",
        ours,
        checks,
        metrics,
        plot,
        note=note,
    )


def p5(ctx):
    """Fig. 10: complete MVEM, u_wg steps at two speeds, with and without position dynamics."""
    checks, metrics, lines_p, lines_x = {}, {}, [], []
    for n in (2500.0, 4500.0):
        for dyn in (True, False):
            tr, k0 = _open_step(ctx, n, 30.0, 44.0, {"position_dynamics": dyn}, t_post=5.0)
            o, t63 = _over(tr, k0, "p_ac")
            step = float(np.mean(tr["p_ac"][-20:]) - tr["p_ac"][k0])
            key = f"{n:.0f} {'dyn' if dyn else 'static'}"
            metrics[key] = {"overshoot_kpa": o, "t63_s": t63, "step_kpa": step}
            lbl = f"{n:.0f} rpm, {'with' if dyn else 'without'} position dynamics"
            lines_p.append((tr.t - 0.5, tr["p_ac"], lbl, {} if dyn else {"linestyle": "--"}))
            lines_x.append((tr.t - 0.5, tr["x_wg"], lbl, {} if dyn else {"linestyle": "--"}))
        checks[f"{n:.0f}: p_ac overshoots with dynamics"] = (
            metrics[f"{n:.0f} dyn"]["overshoot_kpa"] > 0.3
        )
        checks[f"{n:.0f}: no overshoot without"] = metrics[f"{n:.0f} static"][
            "overshoot_kpa"
        ] <= 0.01 * abs(metrics[f"{n:.0f} static"]["step_kpa"])
    panels = [
        {"ylabel": LABELS["p_ac"], "lines": lines_p},
        {"ylabel": LABELS["x_wg"], "lines": lines_x},
    ]
    plot = ctx.plot("P5", "complete MVEM, u_wg 30 -> 44 % (cf. Fig. 10)", panels)
    ours = "; ".join(
        f"{k}: overshoot {v['overshoot_kpa']:.2f} kPa of {v['step_kpa']:.1f}"
        for k, v in metrics.items()
    )
    return result(
        "P5",
        "Fig. 10",
        "p_ac overshoots then settles; no overshoot without the position dynamics",
        ours,
        checks,
        metrics,
        plot,
    )


def p6(ctx):
    """Fig. 12, eq. 7: open-loop steps at several speeds and second-order fits."""
    d = ctx.base
    fits = d.fits()
    shown = [
        n for n in (1500.0, 2000.0, 2500.0, 3500.0, 4500.0, 5500.0) if n in d.controllable_speeds()
    ]
    lines = []
    paper_fits = []
    for (
        n
    ) in d.controllable_speeds():  # the paper's recipe (zeta from the overshoot) on the same steps
        u0, u1 = ident_step_duties(d.feedforward, n)
        tr = step_experiment(ctx.runner, n, u0, u1, 0.5, 5.0)
        pf = fit_step(tr.t[50:] - tr.t[50], tr["p_ac"][50:], u1 - u0, method="paper")
        pf.speed = n
        paper_fits.append(pf)
    for i, n in enumerate(shown):
        u0, u1 = ident_step_duties(d.feedforward, n)
        f, tr = identify_step_model(ctx.runner, n, u0, u1)
        k0 = 50
        tt = tr.t[k0:] - tr.t[k0]
        lines.append(
            (
                tt,
                tr["p_ac"][k0:] - f.y0,
                f"{n:.0f} rpm (u {u0:.0f}->{u1:.0f} %)",
                {"color": f"C{i}"},
            )
        )
        lines.append(
            (tt, f.model(tt) - f.y0, None, {"color": f"C{i}", "linestyle": "--", "linewidth": 0.9})
        )
    sp = [f.speed for f in fits]
    rel = {
        p: (max(getattr(f, p) for f in fits) / max(1e-12, min(getattr(f, p) for f in fits)) - 1.0)
        for p in ("K", "zeta", "T")
    }
    skipped = [n for n in d.speeds if n not in d.controllable_speeds()]
    checks = {
        "R² >= 0.98 at every speed": min(f.r2 for f in fits) >= 0.98,
        "K, ζ, T vary with speed (>= 2 of them by > 10 %)": sum(v > 0.10 for v in rel.values())
        >= 2,
        "ζ <= 1": max(f.zeta for f in fits) <= 1.0,
    }
    panels = [
        {
            "ylabel": "p_ac - p_ac(0) [kPa]",
            "title": "FMU (solid) and fitted G(s) (dashed)",
            "lines": lines,
        },
        {
            "ylabel": "K [kPa/%]",
            "xlabel": "N [rpm]",
            "lines": [(sp, [f.K for f in fits], None, {"marker": "o"})],
        },
        {
            "ylabel": "ζ [-]",
            "xlabel": "N [rpm]",
            "lines": [(sp, [f.zeta for f in fits], None, {"marker": "o"})],
        },
        {
            "ylabel": "T [s]",
            "xlabel": "N [rpm]",
            "lines": [(sp, [f.T for f in fits], None, {"marker": "o"})],
        },
    ]
    plot = ctx.plot("P6", "open-loop u_wg steps and eq. 7 fits (cf. Fig. 12)", panels)
    metrics = {
        "fits": [f.to_dict() for f in fits],
        "relative_range": rel,
        "paper_method_fits": [f.to_dict() for f in paper_fits],
    }
    ours = (
        f"{len(fits)} speeds {fits[0].speed:.0f}-{fits[-1].speed:.0f} rpm"
        + (
            f" ({', '.join(f'{x:.0f}' for x in skipped)} rpm: no authority, WG shut at any u_wg)"
            if skipped
            else ""
        )
        + f": R² {min(f.r2 for f in fits):.4f}-{max(f.r2 for f in fits):.4f}; "
        f"K {min(f.K for f in fits):.2f}-{max(f.K for f in fits):.2f} kPa/%, "
        f"ζ {min(f.zeta for f in fits):.2f}-{max(f.zeta for f in fits):.2f}, "
        f"T {min(f.T for f in fits):.3f}-{max(f.T for f in fits):.3f} s (ζ, T by least squares); "
        f"the paper's recipe (ζ from the overshoot): R² {min(f.r2 for f in paper_fits):.3f}-"
        f"{max(f.r2 for f in paper_fits):.3f}"
    )
    note = (
        ""
        if not skipped
        else f"{', '.join(f'{x:.0f}' for x in skipped)} rpm: the wastegate never opens (p_wg = p_ac stays "
        f"below the opening pressure p0), so u_wg has no effect on the boost; no model is identified there"
    )
    return result(
        "P6",
        "Fig. 12, eq. 7",
        "second-order fit explains the step (R² ≥ 0.98); K, ζ, T vary with speed",
        ours,
        checks,
        metrics,
        plot,
        note=note,
    )


def p7(ctx):
    """Eq. 8: IMC tuning; lambda = 2 as a starting point."""
    lam = 2.0
    sched = ctx.base.schedule(lam)
    formula_ok = True
    for row in sched.table():
        g = imc_gains(row["K"], row["zeta"], row["T"], lam)
        formula_ok &= (
            math.isclose(g.Kp, 2 * row["T"] * row["zeta"] / (lam * row["K"]))
            and math.isclose(g.Ki, 1 / (lam * row["K"]))
            and math.isclose(g.Kd, row["T"] ** 2 / (lam * row["K"]))
            and math.isclose(g.Kp, row["Kp"])
            and math.isclose(g.Kd, row["Kd"])
        )
    runs = [(2500.0, 150.0, 180.0), (4500.0, 160.0, 180.0)]
    mets, traces = {}, []
    for n, a, b in runs:
        m, tr = ctx.step(n, a, b, lam=lam, t_post=8.0)
        mets[f"{n:.0f}"] = m
        traces.append((f"{n:.0f} rpm, λ = {lam:g} s", tr))
    checks = {
        "gains follow eq. 8": formula_ok,
        "λ = 2 is a usable start: stable, ≤ 1 oscillation, error removed": all(
            m["oscillations"] <= 1 and abs(m["final_error_kpa"]) < 0.5 for m in mets.values()
        ),
    }
    tab = sched.table()
    sp = [r["speed"] for r in tab]
    panels = [
        {
            "ylabel": "Kp [%/kPa]",
            "xlabel": "N [rpm]",
            "lines": [(sp, [r["Kp"] for r in tab], "λ = 2 s", {"marker": "o"})],
        },
        {
            "ylabel": "Ki [%/(kPa s)]",
            "xlabel": "N [rpm]",
            "lines": [(sp, [r["Ki"] for r in tab], "λ = 2 s", {"marker": "o"})],
        },
        {
            "ylabel": "Kd [% s/kPa]",
            "xlabel": "N [rpm]",
            "lines": [(sp, [r["Kd"] for r in tab], "λ = 2 s", {"marker": "o"})],
        },
    ]
    panels += trace_panels(traces, ("p_ac", "u_wg"), t_shift=1.0)
    plot = ctx.plot("P7", "IMC gains over speed (eq. 8) and λ = 2 closed loop", panels)
    ours = (
        "; ".join(
            f"{k} rpm λ=2: overshoot {v['overshoot_kpa']:.1f} kPa, settling {_fmt(v['settling_time_s'])} s"
            for k, v in mets.items()
        )
        + "; gains = eq. 8 exactly"
    )
    return result(
        "P7",
        "eq. 8",
        "Kp = 2Tζ/(λK), Ki = 1/(λK), Kd = T²/(λK); λ ≈ 2 as a starting point",
        ours,
        checks,
        {"gains": tab, "closed_loop": mets},
        plot,
    )


def _d_filter_gain(omega, Ts=0.01, omega_d=20.0):
    """|D(jω)| / (Kd ω) of the implemented derivative path (Kd = 1), from a simulated sinusoid."""
    c = BoostPID(Gains(0.0, 0.0, 1.0), None, Ts=Ts, omega_d=omega_d, u_min=-1e9, u_max=1e9)
    t = np.arange(0, 40 * 2 * np.pi / omega + 2.0, Ts)
    y = np.sin(omega * t)
    d = np.array([c.update(0.0, yy, 2500.0) for yy in y])
    tail = t > t[-1] - 10 * 2 * np.pi / omega
    return float((d[tail].max() - d[tail].min()) / 2.0 / omega)


def p8(ctx):
    """Sec. 3.2: the PID implementation (D filter, beta = 0, conditional integration, feedforward)."""
    g20 = _d_filter_gain(20.0)
    g2 = _d_filter_gain(2.0)
    # beta = 0: a reference step with constant y gives no derivative kick
    c = BoostPID(Gains(0.1, 0.3, 0.05), None)
    c.reset(y=160.0)
    c.update(160.0, 160.0, 2500.0)
    c.update(180.0, 160.0, 2500.0)
    no_kick = c.last["D"] == 0.0
    # conditional integration on the FMU: an unreachable reference for 4 s
    speed = 2500.0
    hi = ctx.base.feedforward.boost_range(speed)[1]
    ref = lambda t: 160.0 if t < 1.0 else (hi + 15.0 if t < 5.0 else 165.0)  # noqa: E731
    traces, mets, frozen = [], {}, {}
    for aw in (True, False):
        ctl = ctx.controller(anti_windup=aw, speed=speed)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FeedforwardWarning)
            tr = run_closed_loop(ctx.runner, ctl, speed, ref, 12.0)
        traces.append(("conditional integration" if aw else "plain integration", tr))
        # samples where the output is at 100 % and the error pushes it further out:
        # the integration done there (I_k - I_k-1) must be zero with conditional integration
        sat = (tr["u_wg"] >= 100.0 - 1e-9) & (tr.ref > tr["p_ac"])
        d_i = np.diff(tr.extra["I"], prepend=tr.extra["I"][0])
        frozen[aw] = float(np.sum(np.abs(d_i[sat]))) if sat.sum() > 1 else float("nan")
        mets["aw" if aw else "plain"] = step_metrics(
            tr.t, tr["p_ac"], tr["u_wg"], 5.0, hi + 15.0, 165.0
        )
    u_map = {}
    ff = ctx.base.feedforward
    mono = True
    for n in ff.speeds:
        lo, top = ff.boost_range(n)
        p = np.linspace(lo, top, 40)
        u = np.array([ff(x, n, warn=False) for x in p])
        mono &= bool(np.all(np.diff(u) >= -1e-9))
        u_map[n] = (p, u)
    checks = {
        "D low-pass corner at 20 rad/s (|D|/ideal = 1/√2 ± 0.05)": abs(g20 - 1 / np.sqrt(2)) < 0.05,
        "D ideal well below the corner (2 rad/s: > 0.97)": g2 > 0.97,
        "β = 0: no derivative kick on a reference step": no_kick,
        "integrator frozen while saturated (AW)": frozen[True] < 1e-9,
        "integrator winds up without AW": frozen[False] > 1.0,
        "AW recovers faster after saturation (IAE)": mets["aw"]["iae_kpa_s"]
        < mets["plain"]["iae_kpa_s"],
        "feedforward map monotone in p_ref": mono,
    }
    panels = [
        {
            "ylabel": "u_ff [%]",
            "xlabel": "p_ref [kPa]",
            "title": "feedforward map from stationary FMU runs",
            "lines": [(p, u, f"{n:.0f} rpm", {}) for n, (p, u) in u_map.items()],
        }
    ]
    panels += trace_panels(traces, ("p_ac", "u_wg"))
    panels.append(
        {
            "ylabel": "integrator I [%]",
            "lines": [(tr.t, tr.extra["I"], lbl, {}) for lbl, tr in traces],
        }
    )
    w = np.logspace(0, 2, 12)
    panels.append(
        {
            "ylabel": "|D| / (Kd ω) [-]",
            "xlabel": "ω [rad/s]",
            "title": "derivative low-pass",
            "lines": [
                (w, [_d_filter_gain(x) for x in w], "implemented", {"marker": "o"}),
                (w, 1 / np.sqrt(1 + (w / 20.0) ** 2), "1/(1+s/20)", {"color": "k"}),
            ],
        }
    )
    plot = ctx.plot("P8", "PID implementation (Sec. 3.2)", panels)
    metrics = {
        "d_gain_at_20": g20,
        "d_gain_at_2": g2,
        "integrator_range_saturated": frozen,
        "recovery": mets,
    }
    ours = (
        f"|D|/ideal at 20 rad/s = {g20:.3f}; no D kick; saturated for 4 s at {speed:.0f} rpm: integrator "
        f"moves {frozen[True]:.2g} % with AW vs {frozen[False]:.1f} % without; IAE after release "
        f"{mets['aw']['iae_kpa_s']:.0f} vs {mets['plain']['iae_kpa_s']:.0f} kPa·s"
    )
    return result(
        "P8",
        "Sec. 3.2",
        "D low-pass 20 rad/s on -y (β = 0); conditional integration; "
        "feedforward u_ff(p_ref, N) from stationary runs",
        ours,
        checks,
        metrics,
        plot,
    )


def _closed_loop_steps(ctx, pid, title, steps, bands, paper, fig, lam=None, max_osc=1):
    """Shared body of P9-P11: run ``steps`` [(speed, r0, r1)], check overshoot bands."""
    mets, traces, checks = {}, [], {}
    for (n, a, b), (lo, hi) in zip(steps, bands):
        m, tr = ctx.step(n, a, b, lam=lam, t_post=10.0)
        key = f"{n:.0f} rpm {a:.0f}->{b:.0f}"
        mets[key] = m
        traces.append((key, tr))
        checks[f"{key}: overshoot {lo:g}-{hi:g} kPa"] = lo <= m["overshoot_kpa"] <= hi
        checks[f"{key}: ≤ {max_osc} oscillation"] = m["oscillations"] <= max_osc
    plot = ctx.plot(pid, title, trace_panels(traces, ("p_ac", "u_wg", "x_wg", "p_wg"), t_shift=1.0))
    ours = "; ".join(
        f"{k}: overshoot {v['overshoot_kpa']:.1f} kPa, rise {_fmt(v['rise_time_s'], 2)} s, "
        f"settle {_fmt(v['settling_time_s'], 2)} s, {v['oscillations']} osc."
        for k, v in mets.items()
    )
    lams = sorted({n for n, _, _ in steps})
    lam_note = ", ".join(
        f"{n:.0f} rpm {ctx.lam_label(ctx.base, n)}" if lam is None else f"λ = {lam:g} s"
        for n in lams
    )
    return result(
        pid,
        fig,
        paper,
        f"{lam_note}: {ours}",
        checks,
        mets,
        plot,
        note=_lambda_note(ctx, ctx.base, lams) if lam is None else "",
    )


def _lambda_note(ctx, design, speeds):
    """Why the nominal lambda misses the 5 kPa target at some speeds (empty if it does not)."""
    if ctx.nominal_lambda != "calibrated":
        return ""
    bad = [n for n in speeds if not design.extra[f"lambda@{float(n):g}"]["met_target"]]
    if not bad:
        return ""
    parts = []
    for n in bad:
        e = design.extra[f"lambda@{float(n):g}"]
        f = design.fit(n)
        parts.append(
            f"{n:.0f} rpm: {e['metrics']['overshoot_kpa']:.1f} kPa at λ = {e['lambda']:g} s (ζ = {f.zeta:.2f})"
        )
    return (
        "no λ in 0.25-8 s keeps a 30 kPa step within 5 kPa ("
        + "; ".join(parts)
        + "): the identified "
        "plant is underdamped, so the feedforward jump alone overshoots; λ only trades the integrator's "
        "extra overshoot against slower settling. The λ with the least overshoot is used; "
        "`calibrate` adds a feedforward low-pass to meet the target"
    )


def p9(ctx):
    """Fig. 14: closed loop on the model at two speeds (3000 and 5000 rpm, 150 -> 180 kPa)."""
    return _closed_loop_steps(
        ctx,
        "P9",
        "closed loop on the model (cf. Fig. 14)",
        [(3000.0, 150.0, 180.0), (5000.0, 150.0, 180.0)],
        [(1.0, 8.0)] * 2,
        "smooth, overshoot near 5 kPa (7 and 3 kPa at two speeds)",
        "Fig. 14",
    )


def p10(ctx):
    """Fig. 15: 2500 rpm, 150 -> 180 and 170 -> 180 kPa."""
    return _closed_loop_steps(
        ctx,
        "P10",
        "2500 rpm reference steps (cf. Fig. 15)",
        [(2500.0, 150.0, 180.0), (2500.0, 170.0, 180.0)],
        [(3.0, 7.0), (1.0, 5.0)],
        "overshoot ≈ 5 kPa (150→180), ≈ 3 kPa (170→180), no significant oscillation",
        "Fig. 15",
    )


def p11(ctx):
    """Fig. 16: 4500 rpm, 160 -> 180 and 170 -> 180 kPa."""
    return _closed_loop_steps(
        ctx,
        "P11",
        "4500 rpm reference steps (cf. Fig. 16)",
        [(4500.0, 160.0, 180.0), (4500.0, 170.0, 180.0)],
        [(3.0, 7.0), (1.0, 5.0)],
        "overshoot ≈ 5 kPa (160→180), ≈ 3 kPa (170→180), never above 5 kPa, "
        "no significant oscillation",
        "Fig. 16",
    )


def p12(ctx, ff_error=0.13):
    """Fig. 17: the feedforward map 13 % wrong at the target, 2500 rpm 150 -> 180 kPa.

    The map is right at 150 kPa and wrong by -13 % (reads low) and +13 % (high)
    at 180 kPa, linearly in between; the loop starts bumplessly at 150 kPa."""
    mets, traces = {}, []
    for e in (0.0, -ff_error, ff_error):
        m, tr = ctx.step(2500.0, 150.0, 180.0, ff_error=e, t_post=12.0)
        key = f"ff error {e * 100:+.0f} %"
        mets[key] = m
        traces.append((key, tr))
    m0, mlo, mhi = (mets[k] for k in mets)
    checks = {
        "+13 %: visibly slower (settling ≥ 1.2× the exact map's)": _slow(mhi["settling_time_s"])
        >= 1.2 * _slow(m0["settling_time_s"]),
        "+13 %: overshoots more (≥ 1 kPa more)": mhi["overshoot_kpa"] >= m0["overshoot_kpa"] + 1.0,
        "the integrator removes the error (|e| < 0.5 kPa at the end, both signs)": abs(
            mlo["final_error_kpa"]
        )
        < 0.5
        and abs(mhi["final_error_kpa"]) < 0.5,
    }
    note = (
        "u_ff scaled by (1 ± 0.13) at 180 kPa, exact at 150 kPa, linear in between. The paper does "
        "not give the sign of its error. -13 % (map low): first entry into the ±2 % band "
        f"{_fmt(mlo['time_to_band_s'], 2)} s vs {_fmt(m0['time_to_band_s'], 2)} s with the exact map, "
        f"settling {_fmt(mlo['settling_time_s'], 2)} vs {_fmt(m0['settling_time_s'], 2)} s"
        + (
            " — not slower by settling time: with the exact map the feedforward and the integrator "
            "together overshoot, and a low map offsets that"
            if _slow(mlo["settling_time_s"]) < 1.2 * _slow(m0["settling_time_s"])
            else ""
        )
    )
    panels = trace_panels(traces, ("p_ac", "u_wg", "x_wg"), t_shift=1.0)
    panels.insert(
        2,
        {
            "ylabel": "u_ff and I [%]",
            "xlabel": "t [s]",
            "lines": [
                (tr.t - 1.0, tr.extra["u_ff"], f"u_ff ({k})", {"color": f"C{i}"})
                for i, (k, tr) in enumerate(traces)
            ]
            + [
                (tr.t - 1.0, tr.extra["I"], f"I ({k})", {"linestyle": "--", "color": f"C{i}"})
                for i, (k, tr) in enumerate(traces)
            ],
        },
    )
    plot = ctx.plot(
        "P12", "13 % feedforward error at 180 kPa, 2500 rpm 150 -> 180 kPa (cf. Fig. 17)", panels
    )
    ours = "; ".join(
        f"{k}: settling {_fmt(v['settling_time_s'], 2)} s, overshoot {v['overshoot_kpa']:.1f} kPa, "
        f"IAE {v['iae_kpa_s']:.1f} kPa·s, final error {v['final_error_kpa']:.2f} kPa"
        for k, v in mets.items()
    )
    return result(
        "P12",
        "Fig. 17",
        "13 % FF error at 180 kPa: the integrator removes it, but the "
        "response is visibly slower (or overshoots more)",
        ours,
        checks,
        mets,
        plot,
        note=note,
    )


def p13(ctx, speed=3500.0):
    """Fig. 18: the bigger turbo: slower open loop; a smaller lambda keeps the loop fast."""
    t63 = {}
    ol = []
    for name, runner in (("baseline", ctx.runner), (BIG_TURBO, ctx.runner.sibling(BIG_TURBO))):
        tr, k0 = _open_step(ctx, speed, 30.0, 44.0, t_post=6.0, runner=runner)
        t63[name] = _over(tr, k0, "p_ac")[1]
        ol.append((f"{name}, open loop u 30->44 %", tr))
    big = ctx.big
    lam_base = ctx.lam(ctx.base, speed)
    lam_big = ctx.lam(big, speed)
    lo_b, hi_b = big.feedforward.boost_range(speed)
    lo_a, hi_a = ctx.base.feedforward.boost_range(speed)
    r1 = min(180.0, hi_b - 5.0, hi_a - 5.0)
    r0 = max(r1 - 30.0, lo_b + 2.0, lo_a + 2.0)
    m_base, tr_base = ctx.step(speed, r0, r1, lam=lam_base)
    m_big_nom, tr_big_nom = ctx.step(speed, r0, r1, design=big, lam=lam_base)
    m_big, tr_big = ctx.step(speed, r0, r1, design=big, lam=lam_big)
    ratio = t63["big_turbo"] / t63["baseline"]
    checks = {
        "open loop slower (t63 ≥ 1.5× baseline)": ratio >= 1.5,
        "a smaller λ is chosen for the big turbo": lam_big < lam_base,
        "big turbo, smaller λ: overshoot ≤ 5 kPa, ≤ 1 oscillation": m_big["overshoot_kpa"] <= 5.0
        and m_big["oscillations"] <= 1,
        "big turbo, smaller λ: still fast (rise ≤ the baseline λ's)": _slow(m_big["rise_time_s"])
        <= _slow(m_big_nom["rise_time_s"]),
    }
    cl = [
        (f"baseline, λ = {lam_base:.2g} s", tr_base),
        (f"big turbo, λ = {lam_base:.2g} s", tr_big_nom),
        (f"big turbo, λ = {lam_big:.2g} s", tr_big),
    ]
    panels = [
        {
            "ylabel": LABELS["p_ac"],
            "title": f"open loop, {speed:.0f} rpm",
            "lines": [(tr.t - 0.5, tr["p_ac"], lbl, {}) for lbl, tr in ol],
        }
    ]
    panels += trace_panels(cl, ("p_ac", "u_wg"), t_shift=1.0)
    panels[1]["title"] = f"closed loop {r0:.0f} -> {r1:.0f} kPa"
    plot = ctx.plot("P13", f"bigger turbo at {speed:.0f} rpm (cf. Fig. 18)", panels)
    metrics = {
        "t63_s": t63,
        "t63_ratio": ratio,
        "lambda_base": lam_base,
        "lambda_big": lam_big,
        "step": [r0, r1],
        "baseline": m_base,
        "big_nominal_lambda": m_big_nom,
        "big_small_lambda": m_big,
    }
    ours = (
        f"open-loop t63 {t63['baseline']:.2f} -> {t63['big_turbo']:.2f} s ({ratio:.1f}×); calibrated λ "
        f"{lam_base:.2g} (baseline) -> {lam_big:.2g} s (big): overshoot {m_big['overshoot_kpa']:.1f} kPa, rise "
        f"{_fmt(m_big['rise_time_s'], 2)} s, IAE {m_big['iae_kpa_s']:.1f} kPa·s (big turbo with λ = {lam_base:.2g}: "
        f"{m_big_nom['overshoot_kpa']:.1f} kPa, rise {_fmt(m_big_nom['rise_time_s'], 2)} s, IAE "
        f"{m_big_nom['iae_kpa_s']:.1f} kPa·s)"
    )
    return result(
        "P13",
        "Fig. 18",
        "bigger turbo: slower open-loop response; with a smaller λ the closed "
        "loop is still fast with small overshoot",
        ours,
        checks,
        metrics,
        plot,
        note=_lambda_note(ctx, ctx.base, [speed]),
    )


def p14(ctx, lams=(0.5, 2.0, 8.0), lam_osc=0.07):
    """Sec. 4: lambda too small / too large at 2500 rpm, 150 -> 180 kPa.

    The brief's values 0.5 / 2 / 8 s, plus ``lam_osc`` = 0.07 s: with T = 0.24 s at
    2500 rpm, 0.5 s is 'too small' by overshoot only; the loop starts to oscillate
    once lambda is below about T/2 (found by a sweep, see the report note)."""
    mets, traces = {}, []
    for lam in (lam_osc,) + tuple(lams):
        m, tr = ctx.step(2500.0, 150.0, 180.0, lam=lam, t_post=15.0)
        mets[f"{lam:g}"] = m
        traces.append((f"λ = {lam:g} s", tr))
    small, mid, large = (mets[f"{x:g}"] for x in lams)
    osc = mets[f"{lam_osc:g}"]
    checks = {
        f"λ = {lams[0]:g}: oscillates or overshoots more than λ = {lams[1]:g}": small[
            "oscillations"
        ]
        > mid["oscillations"]
        or small["overshoot_kpa"] > mid["overshoot_kpa"] + 0.5,
        f"λ = {lams[2]:g}: settles slower than λ = {lams[1]:g}": _slow(large["settling_time_s"])
        > _slow(mid["settling_time_s"]),
        f"λ = {lam_osc:g}: oscillates (≥ 3 excursions beyond ±1 kPa)": osc["oscillations"] >= 3,
    }
    plot = ctx.plot(
        "P14",
        "λ too small / too large, 2500 rpm 150 -> 180 kPa",
        trace_panels(traces, ("p_ac", "u_wg", "x_wg"), t_shift=1.0),
    )
    ours = "; ".join(
        f"λ={k}: overshoot {v['overshoot_kpa']:.1f} kPa, {v['oscillations']} osc., settle "
        f"{_fmt(v['settling_time_s'], 2)} s"
        for k, v in mets.items()
    )
    note = (
        f"λ = {lams[0]:g} s overshoots ({small['overshoot_kpa']:.1f} kPa) but does not oscillate "
        f"({small['oscillations']} excursion); oscillations appear below λ ≈ 0.1 s (about T/2, T = "
        f"{ctx.base.fit(2500.0).T:.2f} s), shown with λ = {lam_osc:g} s ({osc['oscillations']} excursions, "
        f"u_wg saturating: {osc['saturated']})"
    )
    return result(
        "P14",
        "Sec. 4",
        "λ too small: oscillations; too large: slow",
        ours,
        checks,
        mets,
        plot,
        note=note,
    )


def cosim(ctx):
    """P10 and P11 with BoostController.fmu in libcosim beside the Python loop
    (:func:`validation.studies.cosim.experiment`)."""
    return cosim_experiment(ctx.out_dir, ctx.plots)


#: Operating points of the LIN row: WOT, u_wg 40 % (where the wastegate has authority).
LIN_SPEEDS = (2500.0, 3500.0, 4500.0, 5500.0)
LIN_U_WG = 40.0


def lin(ctx):
    """Beyond the paper: the FMU linearised by its exact directional derivatives
    (:mod:`validation.studies.linearize`) at several speeds; DC gain against the stationary
    map, the eq. 7 reduction against the step fit (P6), a +1 % step against the FMU,
    and the IMC gains of eq. 8 from both, side by side."""

    rows, checks = {}, {}
    for n in LIN_SPEEDS:
        lz = linearize(str(ctx.runner.path), n, LIN_U_WG)
        c = check(lz, ctx.runner)
        tag = f"{n:.0f}"
        rows[tag] = {"jacobian": lz.jacobian, **c}
        checks[f"{tag}: DC gain within 2 % of the map slope"] = c["dc_gain_error_rel"] <= 0.02
        checks[f"{tag}: +1 % step within 5 % of its amplitude over 5 s"] = (
            c["step_max_error_rel"] <= 0.05
        )
    ours = "; ".join(
        f"{k} rpm: K {v['eq7_linear']['K']:.2f} kPa/% (map {v['map_slope_kpa_per_pct']:.2f}), "
        f"T {v['eq7_linear']['T']:.3f} s / zeta {v['eq7_linear']['zeta']:.2f} "
        f"(step fit {v['eq7_step_fit']['T']:.3f} s / {v['eq7_step_fit']['zeta']:.2f}), "
        f"IMC Kp {v['imc_linear']['Kp']:.3g} vs {v['imc_step_fit']['Kp']:.3g} %/kPa, "
        f"step error {100 * v['step_max_error_rel']:.1f} %"
        for k, v in rows.items()
    )
    return result(
        "LIN",
        "beyond the paper",
        "eq. 7 / eq. 8 from the linearised FMU agree with the step identification",
        ours,
        checks,
        rows,
        None,
        note=f"u_wg {LIN_U_WG:g} %, WOT; Jacobian: {rows[f'{LIN_SPEEDS[0]:.0f}']['jacobian']}",
    )


EXPERIMENTS = {
    "P1": p1,
    "P2": p2,
    "P3": p3,
    "P4": p4,
    "P5": p5,
    "P6": p6,
    "P7": p7,
    "P8": p8,
    "P9": p9,
    "P10": p10,
    "P11": p11,
    "P12": p12,
    "P13": p13,
    "P14": p14,
    "COSIM": cosim,
    "LIN": lin,
}


#: The README's picture: P10's first step (2500 rpm, WOT, 150 -> 180 kPa).
PICTURE_STEP = (2500.0, 150.0, 180.0)


def closed_loop_picture(ctx, path) -> str:
    """PNG ``path``: the closed-loop step :data:`PICTURE_STEP`, the paper's controller (as
    P10 runs it) beside the two-degree-of-freedom one (BoostController.fmu on its shipped
    tables): p_ac and the reference, then u_wg; small enough for the README."""
    speed, r0, r1 = PICTURE_STEP
    _, paper = ctx.step(speed, r0, r1)
    _, two_dof = run_step(ctx.runner, TwoDofController(), speed, r0, r1)
    traces = [
        ("paper's controller (feedforward + IMC-PID)", paper),
        ("two-degree-of-freedom (BoostController.fmu)", two_dof),
    ]
    panels = trace_panels(traces, ("p_ac", "u_wg"), t_shift=1.0)
    title = f"Closed-loop reference step {r0:g} -> {r1:g} kPa at {speed:g} rpm, WOT"
    return figure(path, title, panels, width=6.4, panel_height=1.8)


def run_all(ctx, ids=None, progress=print):
    """Run the experiments (all by default); returns {id: result}."""
    out = {}
    for pid in ids or EXPERIMENTS:
        t0 = time.time()
        try:
            r = EXPERIMENTS[pid](ctx)
        except Exception as exc:  # an experiment that crashes is a fail, with the reason
            r = result(pid, "", "", f"error: {type(exc).__name__}: {exc}", {"ran": False}, {}, None)
        r["wall_s"] = time.time() - t0
        out[pid] = r
        if progress:
            progress(
                f"{pid:>4} {'PASS' if r['passed'] else 'FAIL'} ({r['wall_s']:.1f} s) {r['ours']}"
            )
    return out


__all__ = [
    "Context",
    "EXPERIMENTS",
    "run_all",
    "small_opening",
    "actuator_of",
    "fit_step",
    "GainSchedule",
]
