"""BoostLoop.fmu: the system as one FMI 2.0 container FMU (fmu-manipulation-toolbox), for
importers that run a single FMU, and its run in fmpy.
"""

from __future__ import annotations

import logging
import shutil
import tempfile
import time
import zipfile
from pathlib import Path

from fmpy import simulate_fmu

from .system import SystemMissing, controller_ts, read_ssd, ssp_path
from .trace import LoopTrace


def build_container(out: Path | None = None, ssp: Path | None = None) -> Path:
    """Combine the FMUs of the .ssp into one FMI 2.0 CS container FMU with
    fmu-manipulation-toolbox, for importers that run a single FMU (fmpy).

    The toolbox reads an .ssp itself, but only its components and connections (its SSP
    import ignores ParameterBindings, so the operating point would be lost); the container
    is therefore described to it from :func:`read_ssd`: every component, every
    connection, the parameter set as start values, each connection's source exposed as
    an output ``<component>.<connector>`` (e.g. ``engine.p_ac``), the .ssd's base step
    as the container's internal step (a connection with a linear transformation is
    refused: the toolbox links ports 1:1). Unconnected ports (the engine's throttle, the
    diagnostics) keep their start values; the toolbox lists them while it builds.
    Returns the written file (default ``target/fmu/BoostLoop.fmu``)."""
    from fmu_manipulation_toolbox.assembly import AssemblyNode

    ssp = Path(ssp) if ssp else ssp_path()
    out = Path(out) if out else ssp.with_suffix(".fmu")
    if not ssp.is_file():
        raise SystemMissing(f"{ssp} missing: run `cargo run --release -p build-fmu`")
    with tempfile.TemporaryDirectory() as tmp, zipfile.ZipFile(ssp) as z:
        desc = read_ssd(z.read("SystemStructure.ssd"))
        if desc.transformed:
            raise ValueError(
                f"{ssp}: the container would link {desc.transformed} 1:1, without "
                "their ssc:LinearTransformation"
            )
        for fmu in set(desc.components.values()):
            Path(tmp, fmu).write_bytes(z.read(f"resources/{fmu}"))
        node = AssemblyNode(
            out.name,
            step_size=desc.base_step,
            auto_link=False,
            auto_input=False,
            auto_output=False,
            auto_parameter=False,
        )
        for fmu in desc.components.values():
            node.add_fmu(fmu)
        exposed = set()
        for a, pa, b, pb in desc.connections:
            node.add_link(desc.components[a], pa, desc.components[b], pb)
            if (a, pa) not in exposed:
                exposed.add((a, pa))
                node.add_output(desc.components[a], pa, f"{a}.{pa}")
        for comp, values in desc.parameters.items():
            for name, (_, value) in values.items():
                node.add_start_value(desc.components[comp], name, value)
        log = logging.getLogger("fmu_manipulation_toolbox")
        level = log.level
        log.setLevel(logging.CRITICAL)  # it reports every unconnected port
        try:
            node.make_fmu(Path(tmp))
        finally:
            log.setLevel(level)
        out.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(str(Path(tmp, out.name)), out)
    return out


def run_container(
    fmu: Path | None = None, t_end: float = 7.0, start_values: dict | None = None
) -> LoopTrace:
    """The container FMU in fmpy (``simulate_fmu``), sampled every Ts. Its outputs at t_k
    are the values after the step to t_k, so its u_wg at t_k + Ts is the command of t_k."""
    fmu = Path(fmu) if fmu else ssp_path().with_suffix(".fmu")
    ts = controller_ts()
    wall0 = time.time()
    res = simulate_fmu(
        str(fmu),
        stop_time=t_end + ts,
        output_interval=ts,
        start_values=start_values or {},
        output=["engine.p_ac", "controller.u_wg", "reference.p_ref"],
    )
    n = int(round(t_end / ts))
    return LoopTrace(
        "container FMU (fmpy)",
        res["time"][: n + 1],
        res["engine.p_ac"][: n + 1] * 1e-3,
        res["controller.u_wg"][1 : n + 2],
        res["reference.p_ref"][: n + 1] * 1e-3,
        time.time() - wall0,
    )
