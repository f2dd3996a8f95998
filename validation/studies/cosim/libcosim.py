"""The system in libcosim (libcosimpy), from its OSP file or from the .ssp."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from .system import base_step, check_built, controller_ts, osp_path, reference_parameters, ssp_path
from .trace import LoopTrace, samples


def run_libcosim(
    speed: float = 2500.0,
    r0: float = 150.0,
    r1: float = 180.0,
    t_pre: float = 1.0,
    t_post: float = 6.0,
    source: str = "osp",
    set_step: bool = True,
    path: Path | None = None,
) -> LoopTrace:
    """The system in libcosim, from ``OspSystemStructure.xml`` (``source="osp"``) or from
    ``BoostLoop.ssp`` (``"ssp"``, step size from its OSP annotation). ``set_step``: set the
    reference's parameters for this step (False: run the files' own operating point).
    ``path``: another OSP file or .ssp of the same system (default: the built ones)."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    check_built()
    log_output_level(CosimLogLevel.ERROR)
    wall0 = time.time()
    if source == "osp":
        ex = CosimExecution.from_osp_config_file(str(path or osp_path()))
    elif source == "ssp":
        ex = CosimExecution.from_ssp_file(str(path or ssp_path()))
    else:
        raise ValueError(f"source must be 'osp' or 'ssp', not {source!r}")
    idx = {s.name.decode(): s.index for s in ex.slave_infos()}
    vr = {
        name: {v.name.decode(): v.reference for v in ex.slave_variables(i)}
        for name, i in idx.items()
    }
    if set_step:
        for k, v in reference_parameters(speed, r0, r1, t_pre).items():
            ex.real_initial_value(idx["reference"], vr["reference"][k], float(v))
    n, m = samples(t_pre + t_post, controller_ts(), base_step())
    steps = n * m + 1  # one more for the command of the last sample
    # A time-series observer (libcosim's last-value observer reads every variable of
    # every FMU at every step: 40x slower here).
    obs = CosimObserver.create_time_series(buffer_size=steps + 10)
    ex.add_observer(obs)
    signals = {
        "p_ac": ("engine", "p_ac"),
        "u_wg": ("controller", "u_wg"),
        "p_ref": ("reference", "p_ref"),
    }
    for inst, var in signals.values():
        obs.start_time_series(idx[inst], vr[inst][var], CosimVariableType.REAL)
    h_ns = int(round(base_step() * 1e9))
    ex.simulate_until(steps * h_ns)
    got = {}
    for key, (inst, var) in signals.items():
        _, step_no, values = obs.time_series_real_samples(idx[inst], vr[inst][var], 1, steps)
        got[key] = dict(zip(step_no, values))
    # libcosim initializes the system in its first step: nothing is recorded at t = 0.
    at = [k * m for k in range(n + 1)]
    p_ac = np.array([got["p_ac"].get(i, math.nan) for i in at]) * 1e-3
    p_ref = np.array([got["p_ref"].get(i, math.nan) for i in at]) * 1e-3
    u_wg = np.array([got["u_wg"][i + 1] for i in at])
    return LoopTrace(
        f"libcosim ({source})",
        np.arange(n + 1) * m * base_step(),
        p_ac,
        u_wg,
        p_ref,
        time.time() - wall0,
    )
