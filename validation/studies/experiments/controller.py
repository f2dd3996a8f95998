"""P7-P8: the controller: the IMC gains over speed (eq. 8) and the PID as implemented
(Sec. 3.2: D filter, beta = 0, conditional integration, feedforward).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ...control.imc import Gains, imc_gains
from ...control.loop import run_closed_loop, step_metrics
from ...control.pid import BoostPID
from ...core.plots import trace_panels
from ...core.report import result
from ...models.feedforward import FeedforwardWarning
from .context import fmt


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
            f"{k} rpm λ=2: overshoot {v['overshoot_kpa']:.1f} kPa, settling {fmt(v['settling_time_s'])} s"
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


def d_filter_gain(omega, Ts=0.01, omega_d=20.0):
    """|D(jω)| / (Kd ω) of the implemented derivative path (Kd = 1), from a simulated sinusoid."""
    c = BoostPID(Gains(0.0, 0.0, 1.0), None, Ts=Ts, omega_d=omega_d, u_min=-1e9, u_max=1e9)
    t = np.arange(0, 40 * 2 * np.pi / omega + 2.0, Ts)
    y = np.sin(omega * t)
    d = np.array([c.update(0.0, yy, 2500.0) for yy in y])
    tail = t > t[-1] - 10 * 2 * np.pi / omega
    return float((d[tail].max() - d[tail].min()) / 2.0 / omega)


def p8(ctx):
    """Sec. 3.2: the PID implementation (D filter, beta = 0, conditional integration, feedforward)."""
    g20 = d_filter_gain(20.0)
    g2 = d_filter_gain(2.0)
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
                (w, [d_filter_gain(x) for x in w], "implemented", {"marker": "o"}),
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
