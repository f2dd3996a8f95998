"""The system in Ecos (ecospy), from the .ssp."""

from __future__ import annotations

import time
from pathlib import Path

from .system import base_step, check_built, controller_ts, reference_parameters, ssp_path
from .trace import LoopTrace, record, samples


def run_ecos(
    parameter_set: str | None = "operating_point",
    speed: float | None = None,
    r0: float | None = None,
    r1: float | None = None,
    t_pre: float = 1.0,
    t_post: float = 6.0,
    path: Path | None = None,
    check=None,
) -> LoopTrace:
    """The system in Ecos from ``BoostLoop.ssp`` (or ``path``) with the .ssp's parameter set; or, with
    ``parameter_set=None`` and a step (speed, r0, r1), the step's reference parameters
    (Ecos applies a named parameter set after values set by hand, and no set unless it
    is named: ``parameter_set=None`` without a step runs the FMUs' defaults). ``check``: called
    after the last sample, before Ecos terminates the instances."""
    from ecospy import EcosLib, EcosSimulation

    check_built()
    EcosLib.set_log_level("warn")
    wall0 = time.time()
    h = base_step()
    sim = EcosSimulation(ssp_path=str(path or ssp_path()), step_size=h)
    try:
        if parameter_set is None and speed is not None:
            for k, v in reference_parameters(speed, r0, r1, t_pre).items():
                sim.set_real(f"reference::{k}", float(v))
        sim.init(parameter_set=parameter_set)
        n, m = samples(t_pre + t_post, controller_ts(), h)

        def read_y():
            return sim.get_real("engine::p_ac"), sim.get_real("reference::p_ref")

        tr = record(
            "Ecos (ssp)",
            n,
            m,
            h,
            lambda k: sim.step(k),
            read_y,
            lambda: sim.get_real("controller::u_wg"),
            wall0,
        )
        if check is not None:
            check()
        sim.terminate()
    finally:
        sim.free()
    return tr
