"""The experiments by id (:data:`EXPERIMENTS`), all of them run (:func:`run_all`), and the
README's picture (:func:`closed_loop_picture`).
"""

from __future__ import annotations

import time

from ...control.controller_fmu import TwoDofController
from ...control.loop import run_step
from ...core.fmu import NOT_OK
from ...core.plots import figure, trace_panels
from ...core.report import result
from .actuator import p1, p2, p3, p4
from .beyond import cosim, lin
from .closed_loop import p9, p10, p11, p12, p13, p14
from .controller import p7, p8
from .plant import p5, p6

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
    """Run the experiments (all by default); returns {id: result}. An experiment during
    which an FMU call returned a status other than OK fails: a strict importer (the
    Reference-FMUs' fmusim) would have stopped there."""
    out = {}
    for pid in ids or EXPERIMENTS:
        t0 = time.time()
        not_ok = len(NOT_OK)
        try:
            r = EXPERIMENTS[pid](ctx)
        except Exception as exc:  # an experiment that crashes is a fail, with the reason
            r = result(pid, "", "", f"error: {type(exc).__name__}: {exc}", {"ran": False}, {}, None)
        r["fmu_calls_not_ok"] = [list(m) for m in NOT_OK[not_ok:]]
        if r["fmu_calls_not_ok"]:
            r["passed"] = False
            first = r["fmu_calls_not_ok"][0]
            r["ours"] += f"; an FMU call returned status {first[1]} ({first[0]}: {first[3]})"
        r["wall_s"] = time.time() - t0
        out[pid] = r
        if progress:
            progress(
                f"{pid:>4} {'PASS' if r['passed'] else 'FAIL'} ({r['wall_s']:.1f} s) {r['ours']}"
            )
    return out
