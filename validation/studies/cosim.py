"""The closed loop as a system: BoostReference + BoostController + WastegateEngine in
existing co-simulation engines, beside the Python loop.

``cargo run --release -p build-fmu`` writes the system ``BoostLoop`` (defined in
``fmu-src/systems/BoostLoop/``) as ``target/fmu/BoostLoop.ssp`` (SSP 1.0) and unpacked
in ``target/fmu/BoostLoop/`` (``SystemStructure.ssd``, ``OspSystemStructure.xml``,
``resources/*.fmu``). This module runs it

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
"""

from __future__ import annotations

import html
import importlib.util
import json
import logging
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu

from ..control.controller_fmu import TwoDofController
from ..control.loop import run_step, step_metrics
from ..core.fmu import FmuRunner, Trace, repo_root
from ..core.plots import figure, trace_panels
from ..core.report import result

SYSTEM = "BoostLoop"
#: The experiments of the validation row: P10 (2500 rpm) and P11 (4500 rpm) steps [kPa].
STEPS = {
    "P10": [(2500.0, 150.0, 180.0), (2500.0, 170.0, 180.0)],
    "P11": [(4500.0, 160.0, 180.0), (4500.0, 170.0, 180.0)],
}
#: Largest |p_ac difference| [kPa] between an engine's run and the Python loop.
TOLERANCE_KPA = 0.2

_SSD_NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}
_OSP_NS = {"osp": "http://opensimulationplatform.com/MSMI/OSPSystemStructure"}


class SystemMissing(RuntimeError):
    """The system (or an FMU of it) is not built."""


def system_dir() -> Path:
    """``target/fmu/BoostLoop/``: the unpacked system (OSP file, .ssd, resources/)."""
    return repo_root() / "target" / "fmu" / SYSTEM


def ssp_path() -> Path:
    """``target/fmu/BoostLoop.ssp``."""
    return repo_root() / "target" / "fmu" / f"{SYSTEM}.ssp"


def osp_path() -> Path:
    """The OSP system structure of the unpacked system."""
    return system_dir() / "OspSystemStructure.xml"


def engine_fmu() -> Path:
    """The WastegateEngine.fmu inside the system."""
    return system_dir() / "resources" / "WastegateEngine.fmu"


def check_built() -> None:
    """Raise :class:`SystemMissing` (saying how to build it) unless the system is built."""
    need = [ssp_path(), osp_path(), system_dir() / "SystemStructure.ssd"]
    need += [
        system_dir() / "resources" / f"{m}.fmu"
        for m in ("WastegateEngine", "BoostController", "BoostReference")
    ]
    missing = [str(p) for p in need if not p.is_file()]
    if missing:
        raise SystemMissing(
            f"the {SYSTEM} system is not built ({', '.join(missing)} missing): "
            "run `cargo run --release -p build-fmu` (it needs the BoostController "
            "crate fmu-src/controller)"
        )


def base_step() -> float:
    """The communication step [s] of the system files (the .ssd's OSP annotation; the OSP
    file's BaseStepSize must agree)."""
    ssd = ET.parse(system_dir() / "SystemStructure.ssd")
    fixed = ssd.find(".//osp:FixedStepAlgorithm", _SSD_NS)
    osp = ET.parse(osp_path()).find("osp:BaseStepSize", _OSP_NS)
    h_ssd, h_osp = float(fixed.get("baseStepSize")), float(osp.text)
    if h_ssd != h_osp:
        raise ValueError(f"SystemStructure.ssd says {h_ssd} s, OspSystemStructure.xml {h_osp} s")
    return h_ssd


def reference_parameters(speed: float, r0: float, r1: float, t_step: float = 1.0) -> dict:
    """BoostReference parameters (SI) for a step r0 -> r1 [kPa] at t_step [s] at speed [rpm]."""
    return {
        "p_ref_start": r0 * 1e3,
        "p_ref_end": r1 * 1e3,
        "p_ref_time": t_step,
        "p_ref_ramp": 0.0,
        "speed_start": speed,
        "speed_end": speed,
    }


@dataclass
class LoopTrace:
    """One closed-loop run sampled every Ts: t [s], p_ac and p_ref [kPa], u_wg [%]."""

    engine: str
    t: np.ndarray
    p_ac: np.ndarray
    u_wg: np.ndarray
    p_ref: np.ndarray
    wall_s: float = 0.0


def _samples(t_end: float, ts: float, h: float) -> tuple[int, int]:
    """(number of samples after t = 0, communication steps per sample)."""
    m = int(round(ts / h))
    if m < 1 or not math.isclose(m * h, ts, rel_tol=1e-9):
        raise ValueError(f"the base step {h} s does not divide the sample time {ts} s")
    return int(round(t_end / ts)), m


def controller_fmu_path() -> Path:
    """The system's BoostController.fmu."""
    return system_dir() / "resources" / "BoostController.fmu"


def controller_tables() -> dict:
    """The tables the system's BoostController.fmu uses (the JSON file of its resources/
    that its ``tables`` parameter names by default)."""
    fmu = controller_fmu_path()
    md = read_model_description(str(fmu))
    name = next(v.start for v in md.modelVariables if v.name == "tables")
    with zipfile.ZipFile(fmu) as z:
        return json.loads(z.read(f"resources/{name}"))


def controller_ts() -> float:
    """The controller's sample time Ts [s] (its tables' ``Ts_s``)."""
    return float(controller_tables()["Ts_s"])


def _record(
    engine: str, n: int, m: int, h: float, step, read_y, read_u, wall0: float, at_start: bool = True
) -> LoopTrace:
    """Record n samples of a system stepped by ``step(k)`` (k communication steps):
    ``read_y()`` -> (p_ac, p_ref) [Pa] at t_k, ``read_u()`` -> u_wg [%] one step after t_k
    (the command of the sample at t_k). ``at_start``: read at t = 0 too (else NaN there)."""
    p_ac, u_wg, p_ref = np.empty(n + 1), np.empty(n + 1), np.empty(n + 1)
    p_ac[0], p_ref[0] = read_y() if at_start else (math.nan, math.nan)
    for k in range(n + 1):
        step(1)
        u_wg[k] = read_u()
        if k == n:
            break
        if m > 1:
            step(m - 1)
        p_ac[k + 1], p_ref[k + 1] = read_y()
    return LoopTrace(
        engine, np.arange(n + 1) * m * h, p_ac * 1e-3, u_wg, p_ref * 1e-3, time.time() - wall0
    )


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
    n, m = _samples(t_pre + t_post, controller_ts(), base_step())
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
        n, m = _samples(t_pre + t_post, controller_ts(), h)

        def read_y():
            return sim.get_real("engine::p_ac"), sim.get_real("reference::p_ref")

        tr = _record(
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


# -- remote instances: a component through Ecos' proxyfmu --------------------------------

#: Bound [s] on one :func:`run_ecos_isolated` run unless the caller gives another.
ISOLATED_TIMEOUT_S = 120.0


class RemoteInstanceError(RuntimeError):
    """A system run with a component behind proxyfmu failed: the remote was not reached, its
    process died, Ecos reported an error, or the run did not end in time."""


def proxyfmu_exe() -> Path:
    """ecospy's ``proxyfmu`` executable: Ecos starts it for a ``proxyfmu://localhost``
    component, and ``proxyfmu boot --port N`` serves instances to other hosts. The ecospy
    wheel ships it without its execute bit (scripts/setup.sh sets it)."""
    exe = Path(importlib.util.find_spec("ecospy").origin).parent / "binaries" / "proxyfmu"
    if not os.access(exe, os.X_OK):
        raise RemoteInstanceError(
            f"{exe} is not executable (the ecospy wheel ships it without its "
            f"execute bit): run scripts/setup.sh, or chmod +x {exe}"
        )
    return exe


def proxyfmu_uri(
    host: str = "localhost", port: int | None = None, fmu: str = "resources/WastegateEngine.fmu"
) -> str:
    """The .ssd source of a component behind proxyfmu: ``proxyfmu://localhost?file=FMU`` (an
    instance in a process of its own, started by Ecos on this host), or
    ``proxyfmu://HOST:PORT?file=FMU`` (an instance on the ``proxyfmu boot --port PORT``
    server at HOST, which receives the FMU's bytes from Ecos). ``fmu``: relative to the
    system's folder."""
    where = host if port is None else f"{host}:{int(port)}"
    return f"proxyfmu://{where}?file={fmu}"


def remote_engine_system(out: Path, uri: str, component: str = "engine") -> Path:
    """A copy of the built system (:func:`system_dir`) in ``out`` in which Ecos loads
    ``component`` from ``uri`` (:func:`proxyfmu_uri`); ``run_ecos(path=out)`` or
    :func:`run_ecos_isolated` runs it. Returns ``out``."""
    check_built()
    out = Path(out)
    shutil.copytree(system_dir(), out, dirs_exist_ok=True)
    ssd = out / "SystemStructure.ssd"
    pattern = re.compile(r'(<ssd:Component\s+name="%s"\s+source=")[^"]*(")' % re.escape(component))
    text, n = pattern.subn(lambda m: m.group(1) + html.escape(uri) + m.group(2), ssd.read_text())
    if n != 1:
        raise ValueError(f"{ssd} has no component {component!r}")
    ssd.write_text(text)
    return out


def run_ecos_isolated(path: Path, timeout: float = ISOLATED_TIMEOUT_S, **kw) -> LoopTrace:
    """``run_ecos(path=path, **kw)`` in a child process, bounded by ``timeout`` [s].

    Ecos 0.7.2 does not survive a remote's death cleanly: when a ``proxyfmu://localhost``
    instance dies mid-run the process running Ecos crashes (SIGSEGV), and when a boot
    server's instance dies Ecos logs ``[error]`` lines and goes on with values that are no
    longer the engine's. So the run is a child of its own, and a child that dies, exits
    with an error, logs an Ecos ``[error]`` or overruns ``timeout`` (then it is killed)
    raises :class:`RemoteInstanceError` here, with Ecos' lines; the caller's process
    is never taken down. The FMUs Ecos and a local proxyfmu unpack, and proxyfmu's
    ``logs/``, go to a temporary folder of the run (TMPDIR, working folder), removed after it.
    """
    with tempfile.TemporaryDirectory(prefix="validation-ecos-") as tmp:
        out = Path(tmp) / "trace.json"
        arg = json.dumps({"path": str(Path(path).resolve()), "kw": kw, "out": str(out)})
        env = dict(
            os.environ,
            TMPDIR=tmp,
            PYTHONPATH=os.pathsep.join(
                [str(repo_root())] + os.environ.get("PYTHONPATH", "").split(os.pathsep)
            ),
        )
        child = subprocess.Popen(
            [
                sys.executable,
                "-c",
                "import sys; from validation.studies.cosim import _isolated_child; "
                "_isolated_child(sys.argv[1])",
                arg,
            ],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            env=env,
            cwd=tmp,
            start_new_session=True,
        )  # cwd: a local proxyfmu writes logs/<instance>.txt there
        try:
            log, _ = child.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(child.pid, signal.SIGKILL)  # the child and the proxyfmu it started
            log, _ = child.communicate()
            raise RemoteInstanceError(
                f"Ecos did not finish {path} within {timeout:g} s (a remote "
                f"that does not answer?): {_tail(log)}"
            ) from None
        lines = log.decode(errors="replace").splitlines()
        errors = [ln for ln in lines if "[error]" in ln]
        if child.returncode != 0:
            how = (
                f"died of {signal.Signals(-child.returncode).name}"
                if child.returncode < 0
                else f"exited with status {child.returncode}"
            )
            raise RemoteInstanceError(f"Ecos running {path} {how}: {_tail(log, errors)}")
        if errors:
            raise RemoteInstanceError(
                f"Ecos reported errors running {path} (its values are not "
                f"the engine's): {_tail(log, errors)}"
            )
        d = json.loads(out.read_text())
    return LoopTrace(
        d["engine"],
        np.array(d["t"]),
        np.array(d["p_ac"]),
        np.array(d["u_wg"]),
        np.array(d["p_ref"]),
        d["wall_s"],
    )


def _tail(log: bytes, errors=()) -> str:
    """Ecos' error lines of an isolated run and its last line (an exception's message)."""
    lines = [ln.strip() for ln in log.decode(errors="replace").splitlines() if ln.strip()]
    pick = [ln.strip() for ln in errors] + lines[-1:]
    return " | ".join(dict.fromkeys(pick)) or "(no output)"


def _check_links() -> None:
    """Raise RemoteInstanceError if a TCP connection of this process broke (Linux, /proc):
    Ecos 0.7.2 goes on silently with the last values when a boot server's instance dies.
    Broken: a TCP socket no longer ESTABLISHED (CLOSE_WAIT, ...), or a socket of this
    process that no table of /proc/self/net lists any more (closed by a reset)."""
    fds = Path("/proc/self/fd")
    if not fds.is_dir():
        return
    mine = set()
    for fd in os.listdir(fds):
        try:
            link = os.readlink(fds / fd)
        except OSError:
            continue
        if link.startswith("socket:["):
            mine.add(link[8:-1])
    listed, broken = set(), []
    for table, inode_col in (
        ("tcp", 9),
        ("tcp6", 9),
        ("udp", 9),
        ("udp6", 9),
        ("raw", 9),
        ("raw6", 9),
        ("unix", 6),
        ("netlink", 8),
        ("packet", 8),
    ):
        try:
            rows = Path(f"/proc/self/net/{table}").read_text().splitlines()[1:]
        except OSError:
            continue
        for row in rows:
            f = row.split()
            if len(f) <= inode_col or f[inode_col] not in mine:
                continue
            listed.add(f[inode_col])
            if table.startswith("tcp") and f[3] not in ("01", "0A"):  # ESTABLISHED, LISTEN
                broken.append(f"to port {int(f[2].rsplit(':', 1)[1], 16)} in TCP state {f[3]}")
    broken += [f"socket {n} closed" for n in sorted(mine - listed)]
    if broken:
        raise RemoteInstanceError(
            "a remote instance's connection broke during the run ("
            + ", ".join(broken)
            + "): its values are not the engine's"
        )


def _isolated_child(arg: str) -> None:
    """The child of :func:`run_ecos_isolated`: one run_ecos, its trace as JSON."""
    a = json.loads(arg)
    tr = run_ecos(path=Path(a["path"]), check=_check_links, **a["kw"])
    Path(a["out"]).write_text(
        json.dumps(
            {
                "engine": tr.engine,
                "t": tr.t.tolist(),
                "p_ac": tr.p_ac.tolist(),
                "u_wg": tr.u_wg.tolist(),
                "p_ref": tr.p_ref.tolist(),
                "wall_s": tr.wall_s,
            }
        )
    )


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


def max_difference(a: LoopTrace, b: LoopTrace) -> float:
    """max |p_ac_a - p_ac_b| [kPa] over the samples both recorded."""
    if len(a.t) != len(b.t) or not np.allclose(a.t, b.t):
        raise ValueError(f"{a.engine} and {b.engine} are sampled differently")
    d = np.abs(a.p_ac - b.p_ac)
    if np.count_nonzero(np.isfinite(d)) < len(d) - 1:
        raise ValueError(f"{a.engine} or {b.engine} has non-finite p_ac samples")
    return float(np.nanmax(d))


# -- the system description (read from the .ssd) ---------------------------------------


@dataclass
class SystemDescription:
    """What the .ssd says: components (name -> FMU file in resources/), connections
    (start component, connector, end component, connector), the connections with a
    linear transformation (the same tuples), the parameter values of each component
    (name -> (type, value text)) and the base step [s]."""

    components: dict
    connections: list
    transformed: list
    parameters: dict
    base_step: float


def read_ssd(text: bytes | str) -> SystemDescription:
    """Parse an SSP 1.0 SystemStructure.ssd of one flat system."""
    root = ET.fromstring(text)
    ns = _SSD_NS
    comps, params = {}, {}
    for c in root.iterfind("ssd:System/ssd:Elements/ssd:Component", ns):
        comps[c.get("name")] = Path(c.get("source")).name
        values = {}
        for p in c.iterfind(".//ssv:ParameterSet/ssv:Parameters/ssv:Parameter", ns):
            (typed,) = list(p)
            values[p.get("name")] = (typed.tag.split("}")[1], typed.get("value"))
        params[c.get("name")] = values
    conns, transformed = [], []
    for c in root.iterfind("ssd:System/ssd:Connections/ssd:Connection", ns):
        t = (
            c.get("startElement"),
            c.get("startConnector"),
            c.get("endElement"),
            c.get("endConnector"),
        )
        conns.append(t)
        if c.find("ssc:LinearTransformation", ns) is not None:
            transformed.append(t)
    step = root.find(".//osp:FixedStepAlgorithm", ns)
    return SystemDescription(comps, conns, transformed, params, float(step.get("baseStepSize")))


# -- BoostLoop.fmu: the system as one container FMU ------------------------------------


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


# -- the validation row ------------------------------------------------------------------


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
