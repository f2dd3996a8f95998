"""The same experiment in Python: validation's loop driving the system's
BoostController.fmu and WastegateEngine.fmu (:func:`run_python`), the reference the
engines' runs are compared with.
"""

from __future__ import annotations

import time

from ...control.controller_fmu import TwoDofController
from ...control.loop import run_step
from ...core.fmu import FmuRunner
from .system import check_built, controller_fmu_path, controller_tables, engine_fmu
from .trace import LoopTrace


def run_python(
    speed: float = 2500.0,
    r0: float = 150.0,
    r1: float = 180.0,
    t_pre: float = 1.0,
    t_post: float = 6.0,
    runner=None,
) -> LoopTrace:
    """The Python loop: :func:`validation.control.loop.run_step` driving the system's
    BoostController.fmu (its own tables) and WastegateEngine.fmu (or ``runner``)."""
    own = runner is None
    if own:
        check_built()
        runner = FmuRunner(engine_fmu())
    wall0 = time.time()
    try:
        c = TwoDofController(controller_tables(), controller_fmu_path())
        _, tr = run_step(runner, c, speed, r0, r1, t_pre=t_pre, t_post=t_post)
    finally:
        if own:
            runner.close()
    return LoopTrace("Python loop", tr.t, tr["p_ac"], tr["u_wg"], tr.ref, time.time() - wall0)
