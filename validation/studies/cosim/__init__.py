"""The closed loop as a system: BoostReference + BoostController + WastegateEngine in
existing co-simulation engines, beside the Python loop.

``cargo run --release -p build-fmu`` writes the system ``BoostLoop`` (defined in
``fmu-src/systems/BoostLoop/``) as ``target/fmu/BoostLoop.ssp`` (SSP 1.0) and unpacked
in ``target/fmu/BoostLoop/`` (``SystemStructure.ssd``, ``OspSystemStructure.xml``,
``resources/*.fmu``). This subpackage runs it

- in libcosim (:func:`run_libcosim`, libcosimpy) from the OSP file or from the .ssp,
- in Ecos (:func:`run_ecos`, ecospy) from the .ssp, also with the engine behind Ecos'
  proxyfmu, in a process of its own or on a boot server (:func:`remote_engine_system`,
  :func:`run_ecos_isolated`),

and the same experiment in Python (:func:`run_python`): validation's loop
(:func:`validation.control.loop.run_step`) driving BoostController.fmu through fmpy
on the tables the FMU ships, driving the system's own WastegateEngine.fmu.

Timing. The engines exchange values only at communication points (Jacobi): the
controller samples its inputs at t_k = k Ts at the start of a step and its command
reaches the engine one communication step h later, at t_k + h, where the Python loop
applies it at t_k. The delay costs about (dp_ac/dt) h: with the systems' base step
h = 1 ms and Ts = 10 ms the 150 -> 180 kPa step at 2500 rpm stays within 0.043 kPa of
the Python loop (measured in libcosim: h = 2 ms 0.087 kPa, 5 ms 0.22 kPa, 10 ms 0.44 kPa). The reference is exact at every point (the
reference FMU's value at t_k is the one the controller samples at t_k).

Traces are sampled every Ts: ``p_ac`` at t_k, ``u_wg`` the command of the sample at
t_k (read after the step that computed it).

The modules: :mod:`.system` (the built system's files and what they say), :mod:`.trace`
(one run, sampled every Ts), one per engine: :mod:`.libcosim`, :mod:`.ecos`,
:mod:`.remote` (Ecos with a component behind proxyfmu), :mod:`.container` (the system as
one FMU, in fmpy) and :mod:`.python_loop` (the Python loop), then :mod:`.row` (the COSIM
row of ``python -m validation``). libcosimpy, ecospy and fmu-manipulation-toolbox (the
``cosim`` extra of pyproject.toml) are imported only by the functions that run them.
"""

from .container import build_container, run_container
from .ecos import run_ecos
from .libcosim import run_libcosim
from .python_loop import run_python
from .remote import (
    ISOLATED_TIMEOUT_S,
    RemoteInstanceError,
    proxyfmu_exe,
    proxyfmu_uri,
    remote_engine_system,
    run_ecos_isolated,
)
from .row import STEPS, TOLERANCE_KPA, experiment
from .system import (
    SYSTEM,
    SystemDescription,
    SystemMissing,
    base_step,
    check_built,
    read_ssd,
    ssp_path,
    system_dir,
)
from .trace import LoopTrace, max_difference

__all__ = [
    "ISOLATED_TIMEOUT_S",
    "STEPS",
    "SYSTEM",
    "TOLERANCE_KPA",
    "LoopTrace",
    "RemoteInstanceError",
    "SystemDescription",
    "SystemMissing",
    "base_step",
    "build_container",
    "check_built",
    "experiment",
    "max_difference",
    "proxyfmu_exe",
    "proxyfmu_uri",
    "read_ssd",
    "remote_engine_system",
    "run_container",
    "run_ecos",
    "run_ecos_isolated",
    "run_libcosim",
    "run_python",
    "ssp_path",
    "system_dir",
]
