"""The identification's figures, laid out like the paper's Figs. 5-7 and 9."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...core.plots import figure
from ..actuator import opening_pressure, shape, small_opening
from .data import Measurement
from .identification import Identification
from .limits import RAMP_SMOOTH
from .stats import window_mean


def plot(r: Identification, ramp_runs: list[Measurement], out_dir: Path) -> list[str]:
    """Figures laid out like the paper's: Fig. 5 (x_wg vs p_wg per speed, eq. 1),
    Fig. 6 (p_wg vs u_wg, eq. 4), Fig. 7 (near closing, eqs. 2-3), Fig. 9 (steps, eq. 6)."""

    out_dir.mkdir(parents=True, exist_ok=True)
    st, e4 = r.static, r.eq4
    paths = []
    dot = {"linestyle": "none", "marker": ".", "markersize": 1.5, "alpha": 0.4}
    panels = []
    for m in ramp_runs[:6]:
        p = window_mean(m.t, m["p_wg"], RAMP_SMOOTH)
        pp = np.linspace(p.min(), p.max(), 300)
        x_bar = st.k * (pp - opening_pressure(m.speed, st.p0_ref, st.p0_slope, st.n_lo, st.n_hi))
        panels.append(
            {
                "title": f"{m.speed:.0f} rpm",
                "xlabel": "p_wg [kPa]",
                "ylabel": "x_wg [%]",
                "lines": [
                    (m["p_wg"], m["x_wg"], "data", dot),
                    (pp, small_opening(x_bar, st.amp), "model (eqs. 1-3)", {"color": "k"}),
                ],
            }
        )
    paths.append(
        figure(
            out_dir / "fig5_static_position.png",
            "Fig. 5: static position vs actuator pressure (eq. 1)",
            panels,
            ncols=2,
        )
    )
    u = np.concatenate([m["u_wg"] for m in ramp_runs])
    g = np.concatenate([(m["p_wg"] - m["p_ac"]) / (m["p_bc"] - m["p_ac"]) for m in ramp_runs])
    uu = np.linspace(0, 100, 401)
    paths.append(
        figure(
            out_dir / "fig6_actuator_pressure.png",
            f"Fig. 6: actuator pressure vs duty cycle (eq. 4): u_min {e4.u_min:.2f} %, "
            f"u_max {e4.u_max:.2f} %, κ {e4.kappa:.3f}",
            [
                {
                    "xlabel": "u_wg [%]",
                    "ylabel": "(p_wg - p_ac)/(p_bc - p_ac) [-]",
                    "lines": [
                        (u, g, "data", dot),
                        (
                            uu,
                            shape(uu, e4.u_min, e4.u_max, e4.kappa),
                            "model (eq. 4)",
                            {"color": "k"},
                        ),
                    ],
                },
                {
                    "xlabel": "u_wg [%]",
                    "ylabel": "p_wg [kPa]",
                    "lines": [
                        (m["u_wg"], m["p_wg"], f"{m.speed:.0f} rpm", dot) for m in ramp_runs[:6]
                    ],
                },
            ],
        )
    )
    xb = np.concatenate(
        [
            st.k
            * (
                window_mean(m.t, m["p_wg"], RAMP_SMOOTH)
                - opening_pressure(m.speed, st.p0_ref, st.p0_slope, st.n_lo, st.n_hi)
            )
            for m in ramp_runs
        ]
    )
    x = np.concatenate([m["x_wg"] for m in ramp_runs])
    near = np.abs(xb) < 3 * max(st.amp, 1.0)
    xx = np.linspace(-3 * max(st.amp, 1.0), 3 * max(st.amp, 1.0), 300)
    paths.append(
        figure(
            out_dir / "fig7_small_opening.png",
            f"Fig. 7: near closing, A = {st.amp:.2f} % (eqs. 2-3)",
            [
                {
                    "xlabel": "x̄ = k (p_wg - p0(N)) [%]",
                    "ylabel": "x_wg [%]",
                    "lines": [
                        (xb[near], x[near], "data", dot),
                        (
                            xx,
                            small_opening(xx, st.amp),
                            "with correction (eqs. 2-3)",
                            {"color": "k"},
                        ),
                        (
                            xx,
                            np.maximum(xx, 0),
                            "without (A = 0)",
                            {"color": "grey", "linestyle": "--"},
                        ),
                    ],
                }
            ],
        )
    )
    if r.dyn is not None:
        sig = r.dyn.signal
        panels = [
            {
                "title": f"{m.speed:.0f} rpm: β = {r.dyn.beta:.3f}, T = {r.dyn.t_const:.3f} s",
                "xlabel": "t [s]",
                "ylabel": "x_wg [%]" if sig == "x_wg" else "p_ac [kPa]",
                "lines": [
                    (m.t, m[sig], "data", {"linewidth": 0.6, "alpha": 0.7}),
                    (m.t, y, "model (eq. 6)", {"color": "k"}),
                ],
            }
            for m, y in r.dyn.runs
        ]
        paths.append(
            figure(
                out_dir / "fig9_position_steps.png",
                "Fig. 9: wastegate position, duty-cycle steps (eq. 6)",
                panels,
            )
        )
    return paths
