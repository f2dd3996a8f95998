"""The COSIM row of ``python -m validation``: P10 and P11 in libcosim beside the Python
loop (:func:`experiment`).
"""

from __future__ import annotations

from pathlib import Path

from ...control.loop import step_metrics
from ...core.fmu import Trace
from ...core.plots import figure, trace_panels
from ...core.report import result
from .libcosim import run_libcosim
from .python_loop import run_python
from .system import SystemMissing, base_step, check_built, controller_ts
from .trace import max_difference

#: The experiments of the validation row: P10 (2500 rpm) and P11 (4500 rpm) steps [kPa].
STEPS = {
    "P10": [(2500.0, 150.0, 180.0), (2500.0, 170.0, 180.0)],
    "P11": [(4500.0, 160.0, 180.0), (4500.0, 170.0, 180.0)],
}
#: Largest |p_ac difference| [kPa] between an engine's run and the Python loop.
TOLERANCE_KPA = 0.2


def experiment(out_dir: Path, plots: bool = True) -> dict:
    """The row of ``python -m validation``: P10 and P11 with BoostController.fmu in
    libcosim (OspSystemStructure.xml, the reference set per step) beside the Python loop
    (validation's controller on the same tables and engine); passes when every step's
    p_ac traces agree within :data:`TOLERANCE_KPA`."""

    fig = "P10, P11 as a system"
    paper = "Figs. 15-16 steps, the controller as an FMU in an existing co-simulation engine"
    try:
        check_built()
    except SystemMissing as e:
        return result("COSIM", fig, paper, f"not run: {e}", {"BoostLoop built": False}, {}, None)
    mets, checks, panels, parts = {}, {}, [], []
    for pid, steps in STEPS.items():
        for speed, r0, r1 in steps:
            t_post = 10.0  # as P10/P11
            py = run_python(speed, r0, r1, t_post=t_post)
            lc = run_libcosim(speed, r0, r1, t_post=t_post, source="osp")
            d = max_difference(lc, py)
            key = f"{pid} {speed:.0f} rpm {r0:.0f}->{r1:.0f}"
            m = step_metrics(lc.t[1:], lc.p_ac[1:], lc.u_wg[1:], 1.0, r0, r1)
            mets[key] = {
                "max_dp_ac_kpa": d,
                "libcosim_wall_s": lc.wall_s,
                "overshoot_kpa": m["overshoot_kpa"],
                "time_to_band_s": m["time_to_band_s"],
            }
            checks[f"{key}: |p_ac libcosim - Python| ≤ {TOLERANCE_KPA:g} kPa"] = d <= TOLERANCE_KPA
            parts.append(f"{key}: max |Δp_ac| {d:.3f} kPa, overshoot {m['overshoot_kpa']:.1f} kPa")
            traces = [
                (tr.engine, Trace(tr.t, {"p_ac": tr.p_ac, "u_wg": tr.u_wg}, ref=tr.p_ref))
                for tr in (lc, py)
            ]
            for p in trace_panels(traces, ("p_ac", "u_wg"), t_shift=1.0):
                p["title"] = key
                # The Python loop dashed on top of libcosim's wider line: both stay visible.
                p["lines"] = [
                    (
                        x,
                        y,
                        lbl,
                        {"linestyle": "--", "linewidth": 1.0}
                        if lbl == py.engine
                        else ({"linewidth": 2.6, "alpha": 0.6} if lbl == lc.engine else st),
                    )
                    for x, y, lbl, st in p["lines"]
                ]
                panels.append(p)
    plot = None
    if plots:
        plot = figure(
            Path(out_dir) / "COSIM.png",
            "P10/P11: BoostController.fmu in libcosim vs the Python loop",
            panels,
            ncols=2,
        )
    ours = (
        f"libcosim, OspSystemStructure.xml (h = {base_step() * 1e3:g} ms, Ts = {controller_ts() * 1e3:g} ms): "
        + "; ".join(parts)
    )
    return result(
        "COSIM",
        fig,
        paper,
        ours,
        checks,
        mets,
        plot,
        note="the engines exchange values at communication points only, so the command of a "
        "sample reaches the engine one base step after the Python loop applies it",
    )
