"""One plot helper for every experiment (matplotlib, Agg backend).

A figure is a column of panels; a panel is a dict ``{"ylabel", "xlabel"?,
"lines": [(x, y, label, style_dict)], "hlines"?: [(y, label)], "vspans"?: [(x0, x1)]}``.
:func:`trace_panels` builds the usual time-domain panels (reference, p_ac, u_wg,
x_wg, p_wg, ...) from recorded :class:`~validation.core.fmu.Trace` objects.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

#: y labels (with units) of the signals, as the controller sees them.
LABELS = {
    "p_ac": "p_ac [kPa]",
    "p_wg": "p_wg [kPa]",
    "p_bc": "p_bc [kPa]",
    "p_ic": "p_ic [kPa]",
    "p_im": "p_im [kPa]",
    "p_em": "p_em [kPa]",
    "x_wg": "x_wg [%]",
    "u_wg": "u_wg [%]",
    "omega_tc": "omega_tc [rad/s]",
    "Tq_e": "Tq_e [N.m]",
    "ref": "p_ref [kPa]",
}


def trace_panels(traces, signals=("p_ac", "u_wg", "x_wg", "p_wg"), ref=True, t_shift=0.0):
    """Time-domain panels: one per signal, one line per (label, Trace); the
    reference (dashed) is drawn in the p_ac panel when ``ref``."""
    panels = []
    for sig in signals:
        lines = []
        for i, (label, tr) in enumerate(traces):
            lines.append((tr.t - t_shift, tr[sig], label, {}))
            if sig == "p_ac" and ref and tr.ref is not None:
                lines.append(
                    (
                        tr.t - t_shift,
                        tr.ref,
                        "reference" if i == 0 else None,
                        {"linestyle": "--", "color": "k", "linewidth": 0.8},
                    )
                )
        panels.append({"ylabel": LABELS.get(sig, sig), "xlabel": "t [s]", "lines": lines})
    return panels


def figure(path, title, panels, ncols=1, width=7.5, panel_height=2.1):
    """Draw ``panels`` into ``path`` (PNG); returns the path."""
    n = len(panels)
    nrows = (n + ncols - 1) // ncols
    fig, axes = plt.subplots(
        nrows,
        ncols,
        figsize=(width * (1 if ncols == 1 else 0.62 * ncols), panel_height * nrows + 0.6),
        squeeze=False,
    )
    for ax, p in zip(axes.flat, panels):
        for x, y, label, style in p["lines"]:
            ax.plot(x, y, label=label, **({"linewidth": 1.2} | dict(style)))
        for y, label in p.get("hlines", []):
            ax.axhline(y, color="grey", linestyle=":", linewidth=0.8, label=label)
        for x0, x1 in p.get("vspans", []):
            ax.axvspan(x0, x1, color="grey", alpha=0.12)
        ax.set_ylabel(p["ylabel"])
        ax.set_xlabel(p.get("xlabel", "t [s]"))
        if p.get("title"):
            ax.set_title(p["title"], fontsize=9)
        ax.grid(True, alpha=0.3)
        if any(lbl for *_, lbl, _ in p["lines"]) or p.get("hlines"):
            ax.legend(fontsize=7, loc=p.get("legend", "best"))
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return str(path)
