"""Thin fmpy runner for the WastegateEngine FMU.

This is the only place where SI units (Pa) meet the controller's units (kPa):
:meth:`FmuRunner.read` returns every pressure in **kPa**, every other output in
its FMU unit (x_wg in %, temperatures in K, omega_tc in rad/s, flows in kg/s,
Tq_e in N.m). Inputs are u_wg [%], throttle [%] and speed [rpm] (no conversion).

The runner extracts the FMU once, instantiates one ``FMU2Slave`` and re-uses it
for every run: :meth:`reset` calls ``fmi2Reset`` (or restores a cached FMUstate
of the same steady state), sets the parameters and the input start values, and
runs the initialisation, which puts the plant at the steady state of those
inputs at t = 0.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, fmi2, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.logging import addLoggerProxy

#: Outputs the FMU must have (names fixed by the interface, docs/model.md §3).
OUTPUTS = (
    "p_ac",
    "x_wg",
    "p_wg",
    "p_bc",
    "p_ic",
    "p_im",
    "T_im",
    "p_em",
    "T_em",
    "omega_tc",
    "W_af",
    "W_c",
    "W_wg",
    "Tq_e",
)
#: Outputs in Pa at the FMU boundary, in kPa everywhere in ``validation``.
PRESSURES = ("p_ac", "p_wg", "p_bc", "p_ic", "p_im", "p_em")
INPUTS = ("u_wg", "throttle", "speed")
#: The shipped parameter set of the bigger turbo (P13, the grid's robustness row): its
#: engine FMU is :meth:`FmuRunner.sibling` ``(BIG_TURBO)``.
BIG_TURBO = "big_turbo"


LOGS: dict = {}  # instance name -> list of (status, category, message)
#: Every message of a status other than fmi2OK, of every instance of the process: (instance
#: name, status, category, message). The layer returns the worst status a call logged,
#: so an empty list means every call returned OK, as a strict importer needs.
NOT_OK: list = []
_CALLBACKS = None


def capture(instance_name: str, messages: list) -> None:
    """File every log message (status, category, text) of the instance named
    ``instance_name`` into ``messages``, all of them (the runner's own instances
    keep only their last 500)."""
    LOGS[instance_name] = messages


def shared_callbacks():
    """One fmpy callback struct for the whole process.

    fmpy's native logger proxy (which formats the printf-style arguments) keeps
    a single global Python logger in a C global: a second registered logger would
    take over the first one's messages, and a freed one would be jumped into. So
    every instance of the process, the runners' and the tests', shares this one
    logger, kept alive for the process; it files each message under the instance
    name (see :func:`capture`).
    """
    global _CALLBACKS
    if _CALLBACKS is None:

        def logger(env, instance, status, category, message):
            name = (instance or b"").decode(errors="replace")
            log = LOGS.setdefault(name, [])
            if len(log) >= 500 and name.startswith("validation-"):
                del log[:100]
            entry = (
                int(status),
                (category or b"").decode(errors="replace"),
                (message or b"").decode(errors="replace"),
            )
            log.append(entry)
            if entry[0] != fmi2.fmi2OK:
                NOT_OK.append((name, *entry))

        cb = fmi2.fmi2CallbackFunctions()
        cb.logger = fmi2.fmi2CallbackLoggerTYPE(logger)
        cb.allocateMemory = fmi2.fmi2CallbackAllocateMemoryTYPE(fmi2.calloc)
        cb.freeMemory = fmi2.fmi2CallbackFreeMemoryTYPE(fmi2.free)
        try:
            addLoggerProxy(fmi2.byref(cb))
        except Exception:  # pragma: no cover - the proxy only formats printf arguments
            pass
        _CALLBACKS = (cb, logger)
    return _CALLBACKS[0]


def instantiate(path: Path, md, name: str):
    """Extract the FMU ``path`` (its model description ``md``) and instantiate its
    co-simulation slave as ``name`` on the process' :func:`shared_callbacks`: (extracted
    folder, ``FMU2Slave``, the list its log messages are filed in)."""
    unzip = extract(str(path))
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzip,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    log = LOGS.setdefault(name, [])  # (status, category, message)
    fmu.instantiate(loggingOn=False, callbacks=shared_callbacks())
    return unzip, fmu, log


class FmuMissing(RuntimeError):
    """The FMU file does not exist."""


def repo_root() -> Path:
    """The repository root: the parent of the ``validation`` package (``core``'s grandparent)."""
    return Path(__file__).resolve().parents[2]


def default_fmu_path() -> Path:
    """``$WASTEGATE_FMU`` if set, else ``<repo root>/target/fmu/WastegateEngine.fmu``."""
    env = os.environ.get("WASTEGATE_FMU")
    if env:
        return Path(env)
    return repo_root() / "target" / "fmu" / "WastegateEngine.fmu"


def speed_envelope(path: str | os.PathLike | None = None) -> tuple[float, float]:
    """The validated speed range [rpm] of the engine FMU ``path`` (default
    :func:`default_fmu_path`): ``n_env_min``, ``n_env_max`` of the parameter set in its
    ``resources/parameters.json`` (docs/model.md); an FMU without that file declares
    none: any speed."""
    path = Path(path) if path else default_fmu_path()
    if not path.is_file():
        raise FmuMissing(f"FMU not found: {path} (build it, or set WASTEGATE_FMU / --fmu)")
    with zipfile.ZipFile(path) as z:
        if "resources/parameters.json" not in z.namelist():
            return -math.inf, math.inf
        p = json.loads(z.read("resources/parameters.json"))
    return float(p["n_env_min"]), float(p["n_env_max"])


def file_digest(path: Path) -> str:
    """SHA-256 (first 16 hex digits) of a file: identifies one build of the FMU."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()[:16]


@dataclass
class Trace:
    """A recorded run. ``t`` [s]; ``data[name]`` per output (pressures in kPa)
    and per input (u_wg [%], throttle [%], speed [rpm]); optional ``ref`` [kPa]
    (closed loop) and ``extra`` (controller internals)."""

    t: np.ndarray
    data: dict
    ref: np.ndarray | None = None
    extra: dict = field(default_factory=dict)

    def __getitem__(self, name):
        if name == "ref":
            return self.ref
        return self.data[name]


class RunnerBase:
    """What the controller tool chain needs from a plant: ``reset``, ``set_inputs``,
    ``step``, ``read_vector`` (+ ``guid``, ``digest``); this base adds ``read`` and
    ``run_open_loop``. :class:`FmuRunner` implements it on the FMU."""

    def read(self) -> dict:
        """All outputs as a dict, pressures in kPa."""
        return dict(zip(OUTPUTS, self.read_vector()))

    def run_open_loop(
        self,
        u_of_t,
        t_end: float,
        dt: float = 0.01,
        throttle=100.0,
        speed=2500.0,
        params=None,
        u0=None,
    ) -> Trace:
        """Open-loop run from the steady state of u0 (default u_of_t(0)).

        ``u_of_t(t)`` gives u_wg [%] (applied at the start of each step, zero-order
        hold). Returns a :class:`Trace` sampled every dt.
        """
        n = int(round(t_end / dt))
        u_first = float(u_of_t(0.0) if u0 is None else u0)
        self.reset(u_first, throttle, speed, params)
        ys = np.empty((n + 1, len(OUTPUTS)))
        us = np.empty(n + 1)
        ys[0] = self.read_vector()
        us[0] = u_first
        for k in range(n):
            t = k * dt
            u = float(u_of_t(t))
            if u != self.inputs[0]:
                self.set_inputs(u_wg=u)
            self.step(dt)
            ys[k + 1] = self.read_vector()
            us[k] = u  # u_wg held over [t_k, t_k+1)
        us[-1] = float(u_of_t(n * dt))
        return make_trace(np.arange(n + 1) * dt, ys, us, throttle, speed)


class FmuRunner(RunnerBase):
    """Load the FMU once, then reset / step / read it cheaply.

    Parameters
    ----------
    path : the .fmu file (default :func:`default_fmu_path`).
    """

    def __init__(self, path: str | os.PathLike | None = None):
        self.path = Path(path) if path else default_fmu_path()
        if not self.path.is_file():
            raise FmuMissing(f"FMU not found: {self.path} (build it, or set WASTEGATE_FMU / --fmu)")
        self.digest = file_digest(self.path)
        self._load(self.path)
        self.guid = self.md.guid
        self._siblings: dict[str, FmuRunner] = {}
        self.time = 0.0
        self.inputs = [0.0, 100.0, 2500.0]
        self.params: dict = {}
        self.n_steps = 0

    def sibling_path(self, name: str) -> Path:
        """The engine FMU of the shipped parameter set ``name`` beside this one: build-fmu
        writes one FMU per set (its start values are the set's), ``<stem><Name>.fmu``, e.g.
        ``WastegateEngineBigTurbo.fmu`` for ``big_turbo``."""
        camel = "".join(w[:1].upper() + w[1:] for w in name.split("_"))
        return self.path.with_name(f"{self.path.stem}{camel}.fmu")

    def sibling(self, name: str) -> FmuRunner:
        """A runner of :meth:`sibling_path` ``(name)``, loaded once and closed with this one."""
        if name not in self._siblings:
            p = self.sibling_path(name)
            if not p.is_file():
                raise FmuMissing(f"{p} not found (build-fmu writes one FMU per shipped set)")
            self._siblings[name] = FmuRunner(p)
        return self._siblings[name]

    def _load(self, path: Path):
        self.md = read_model_description(str(path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        missing = [n for n in OUTPUTS + INPUTS if n not in self.vars]
        if missing:
            raise RuntimeError(f"FMU {path} lacks variables {missing}")
        self.instance_name = f"validation-{id(self):x}"
        self._unzip, self.fmu, self.log = instantiate(path, self.md, self.instance_name)
        self._out_vr = [self.vars[n].valueReference for n in OUTPUTS]
        self._in_vr = [self.vars[n].valueReference for n in INPUTS]
        self._scale = np.array([1e-3 if n in PRESSURES else 1.0 for n in OUTPUTS])
        self._initialised = False
        self._state_cache: dict = {}

    # -- parameters -----------------------------------------------------
    def _set_param(self, name, value):
        v = self.vars.get(name)
        if v is None:
            raise KeyError(f"FMU has no variable {name!r}")
        vr = [v.valueReference]
        if v.type == "Real":
            self.fmu.setReal(vr, [float(value)])
        elif v.type == "Boolean":
            self.fmu.setBoolean(vr, [bool(value)])
        elif v.type in ("Integer", "Enumeration"):
            self.fmu.setInteger(vr, [int(value)])
        elif v.type == "String":
            self.fmu.setString(vr, [str(value)])
        else:  # pragma: no cover
            raise TypeError(v.type)

    def has(self, name: str) -> bool:
        return name in self.vars

    def start_value(self, name: str):
        """The modelDescription start value of a variable (as a string), or None."""
        v = self.vars.get(name)
        return None if v is None else v.start

    # -- runs ----------------------------------------------------------
    def reset(
        self,
        u_wg: float,
        throttle: float = 100.0,
        speed: float = 2500.0,
        params: dict | None = None,
    ) -> dict:
        """Put the plant at the steady state of (u_wg, throttle, speed) at t = 0.

        ``params`` maps FMU parameter names to values (e.g.
        ``{"position_dynamics": False}``); the parameters not named take their start
        values. Returns :meth:`read`.
        """
        params = dict(params or {})
        self.params = dict(params)
        key = (tuple(sorted(params.items())), float(u_wg), float(throttle), float(speed))
        self.inputs = [float(u_wg), float(throttle), float(speed)]
        if self._initialised and key in self._state_cache:
            self.fmu.setFMUstate(self._state_cache[key])  # parameters included (checked in tests)
            self.fmu.setReal(self._in_vr, self.inputs)
        else:
            if self._initialised:
                self.fmu.reset()
            self.fmu.setupExperiment(startTime=0.0)
            for name, value in params.items():
                self._set_param(name, value)
            self.fmu.setReal(self._in_vr, self.inputs)
            self.fmu.enterInitializationMode()
            self.fmu.exitInitializationMode()
            self._initialised = True
            if len(self._state_cache) < 2000:
                self._state_cache[key] = self.fmu.getFMUstate()
        self.time = 0.0
        return self.read()

    def set_inputs(
        self, u_wg: float | None = None, throttle: float | None = None, speed: float | None = None
    ):
        """Set the inputs applied from the next step on (u_wg, throttle in %, speed in rpm)."""
        if u_wg is not None:
            self.inputs[0] = float(u_wg)
        if throttle is not None:
            self.inputs[1] = float(throttle)
        if speed is not None:
            self.inputs[2] = float(speed)
        self.fmu.setReal(self._in_vr, self.inputs)

    def step(self, h: float):
        """Advance the FMU by one communication step h [s]."""
        self.fmu.doStep(currentCommunicationPoint=self.time, communicationStepSize=h)
        self.time += h
        self.n_steps += 1

    def read_vector(self) -> np.ndarray:
        """All outputs in the order of :data:`OUTPUTS`, pressures in kPa."""
        return np.asarray(self.fmu.getReal(self._out_vr)) * self._scale

    def close(self):
        for s in self._siblings.values():
            s.close()
        self._siblings.clear()
        try:
            for s in self._state_cache.values():
                self.fmu.freeFMUstate(s)
            self._state_cache.clear()
            if self._initialised:
                self.fmu.terminate()
            self.fmu.freeInstance()
        except Exception:  # pragma: no cover - best effort
            pass
        shutil.rmtree(self._unzip, ignore_errors=True)


def make_trace(t, ys, us, throttle, speed, ref=None, extra=None) -> Trace:
    """Build a :class:`Trace` from an output matrix (columns = :data:`OUTPUTS`)."""
    data = {name: ys[:, i] for i, name in enumerate(OUTPUTS)}
    data["u_wg"] = np.asarray(us)
    data["throttle"] = np.full(len(t), float(throttle))
    data["speed"] = np.full(len(t), float(speed))
    return Trace(t=np.asarray(t), data=data, ref=ref, extra=extra or {})
