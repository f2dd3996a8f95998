"""P5-P6: the complete model in open loop: u_wg steps with and without position dynamics
(Fig. 10) and the open-loop steps with their eq. 7 fits (Fig. 12).
"""

from __future__ import annotations

import numpy as np

from ...core.plots import LABELS
from ...core.report import result
from ...models.step_model import fit_step, identify_step_model, step_experiment
from ...tuning.design import ident_step_duties
from .context import characteristics, open_step


def p5(ctx):
    """Fig. 10: complete MVEM, u_wg steps at two speeds, with and without position dynamics."""
    checks, metrics, lines_p, lines_x = {}, {}, [], []
    for n in (2500.0, 4500.0):
        for dyn in (True, False):
            tr, k0 = open_step(ctx, n, 30.0, 44.0, {"position_dynamics": dyn}, t_post=5.0)
            o, t63 = characteristics(tr, k0, "p_ac")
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
