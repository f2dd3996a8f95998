"""P1-P4: the actuator model (eqs. 1-6) seen through the FMU: the slow u_wg ramp (Fig. 3),
the small-opening correction (Fig. 4), the actuator pressure against the duty cycle
(Fig. 6) and the actuator's step responses (Figs. 8-9).
"""

from __future__ import annotations

import numpy as np

from ...core.plots import LABELS, trace_panels
from ...core.report import result
from ...models.actuator import small_opening
from ...models.synth import actuator_of
from .context import characteristics, fmt, open_step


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
        f"{k} rpm: WG opens at p_wg = {fmt(v['p0_estimate_kpa'])} kPa "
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


def p4(ctx):
    """Figs. 8-9, eq. 6: u_wg steps, p_wg at 4000 rpm and x_wg at 4500 rpm."""
    runs = {}
    for dyn in (True, False):
        p = {"position_dynamics": dyn}
        runs[("pwg", dyn)] = open_step(ctx, 4000.0, 30.0, 44.0, p)
        runs[("xwg", dyn)] = open_step(ctx, 4500.0, 44.0, 30.0, p)
    o_pwg = {d: characteristics(*runs[("pwg", d)], "p_wg")[0] for d in (True, False)}
    o_xwg = {d: characteristics(*runs[("xwg", d)], "x_wg")[0] for d in (True, False)}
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
