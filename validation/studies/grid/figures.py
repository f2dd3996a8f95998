"""The grid's heat map (:func:`heatmap`): the worst time to +-1 kPa and overshoot over
(speed, signed step size), and the steady noise rows per speed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...control import CONTROLLERS
from ...core.plots import plt
from ...tuning.step_targets import NOISE_CASES

SIGNED_SIZES = (40.0, 30.0, 20.0, 10.0, -10.0, -20.0, -30.0, -40.0)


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
