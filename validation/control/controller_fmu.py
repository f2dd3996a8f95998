"""The two-degree-of-freedom boost controller: BoostController.fmu (the Rust crate
fmu-src/controller), driven through fmpy.

The algorithm exists once, in the FMU; its tables are data, a JSON file (schema and
layout: fmu-src/controller/src/tables.rs and docs/controller.md) that the FMU reads
when its ``tables`` parameter names it (a file of its ``resources/`` or an absolute
path). Here:

- :class:`ControllerFmu`: the FMU loaded and instantiated once; every run resets the
  same instance (``fmi2Reset``) and sets its tables file and parameters again;
- :class:`TwoDofController`: one controller (a tables file, and the feedforward error
  of a robustness study) on a :class:`ControllerFmu`, with the interface the closed
  loop (:func:`validation.control.loop.run_closed_loop`) drives: ``Ts``, ``u_min``, ``u_max``,
  ``feedforward``, ``initialise``, ``update``, ``last``; and the table look-ups
  (reachable range, clamped reference, gains) read from the FMU's outputs at its
  initialization, so that no part of the algorithm is written twice;
- the tables as plain dicts (:func:`load_tables`, :func:`save_tables`) and
  :func:`write_controller_fmu`: the built FMU with its default tables file replaced
  (a re-tuned controller for another engine FMU, same interface and GUID).

Units: the FMU takes pressures in Pa, the loop works in kPa; the FMU converts back by
``* 1e-3``, so a pressure crosses as ``kPa * 1e3``.
"""

from __future__ import annotations

import ctypes
import hashlib
import json
import math
import os
import shutil
import tempfile
import threading
import zipfile
from pathlib import Path

import numpy as np
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException

from ..core.fmu import instantiate, repo_root

#: The shipped calibration of the baseline engine (the file the FMU ships in resources/).
DEFAULT_TABLES = repo_root() / "fmu-src" / "controller" / "resources" / "controller-baseline.json"

#: Outputs read after every sample (the FMU's names).
OUTPUTS = ("u_wg", "u_ff", "u_fb", "u_i", "p_ref_filtered", "p_ref_clamped", "p_ref_excess")
#: Outputs of the initialization the look-ups read.
LOOKUP_OUTPUTS = ("u_ff", "p_ref_clamped", "Kp", "Ki", "Kd")
#: fmi2Warning: a status above it is a failed call.
FMI2_WARNING = 1
#: p_ref far beyond any reachable boost [Pa] (the FMU's input range ends at 2 MPa).
P_REF_HIGH_PA = 2.0e6


def default_controller_fmu() -> Path:
    """``$BOOST_CONTROLLER_FMU`` if set, else ``<repo root>/target/fmu/BoostController.fmu``."""
    env = os.environ.get("BOOST_CONTROLLER_FMU")
    return Path(env) if env else repo_root() / "target" / "fmu" / "BoostController.fmu"


def load_tables(path: str | os.PathLike | None = None) -> dict:
    """The tables file ``path`` (default :data:`DEFAULT_TABLES`) as a dict."""
    return json.loads(Path(path or DEFAULT_TABLES).read_text())


def save_tables(tables: dict, path: str | os.PathLike) -> Path:
    """Write ``tables`` as the JSON file the FMU reads."""
    path = Path(path)
    path.write_text(json.dumps(tables, indent=1) + "\n")
    return path


def tables_schema() -> str:
    """The layout the FMU reads (the shipped file's ``schema``)."""
    return load_tables()["schema"]


class ControllerFmu:
    """BoostController.fmu, extracted and instantiated once (one instance: use one per
    thread); ``path`` default :func:`default_controller_fmu`."""

    def __init__(self, path: str | os.PathLike | None = None):
        self.path = Path(path) if path else default_controller_fmu()
        if not self.path.is_file():
            raise FileNotFoundError(
                f"controller FMU not found: {self.path} "
                "(cargo run --release -p build-fmu, or set BOOST_CONTROLLER_FMU)"
            )
        self.md = read_model_description(str(self.path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.instance_name = f"validation-controller-{id(self):x}"
        self._unzip, self.fmu, self.log = instantiate(self.path, self.md, self.instance_name)
        self._in_vr = [self.vr[n] for n in ("p_ref", "p_ac", "speed")]
        self._out_vr = [self.vr[n] for n in OUTPUTS]
        # The per-sample calls straight into the FMU's C functions (fmpy's low-level
        # API: the functions it loaded, with their argument types), on arrays made once.
        dll = self.fmu.dll
        self._c_set_real, self._c_do_step, self._c_get_real = (
            dll.fmi2SetReal,
            dll.fmi2DoStep,
            dll.fmi2GetReal,
        )
        self._c_in_vr = (ctypes.c_uint * 3)(*self._in_vr)
        self._c_in = (ctypes.c_double * 3)()
        self._c_out_vr = (ctypes.c_uint * len(OUTPUTS))(*self._out_vr)
        self._c_out = (ctypes.c_double * len(OUTPUTS))()
        self._lookup_vr = [self.vr[n] for n in LOOKUP_OUTPUTS]
        self._started = False
        self._files: dict = {}
        self.time = 0.0

    def tables_file(self, tables: dict | str | os.PathLike) -> str:
        """An absolute path of ``tables`` (a path, or a dict written once to a temporary
        file named by its content hash)."""
        if not isinstance(tables, dict):
            return str(Path(tables).resolve())
        text = json.dumps(tables, sort_keys=True)
        key = hashlib.sha256(text.encode()).hexdigest()[:16]
        path = self._files.get(key)
        if path is None:
            folder = Path(self._unzip) / "validation-tables"
            folder.mkdir(exist_ok=True)
            path = self._files[key] = str(folder / f"{key}.json")
            Path(path).write_text(text)
        return path

    def start(self, tables_file: str, p_ref: float, p_ac: float, speed: float, params: dict):
        """Reset the instance, set the tables, the parameters ``params`` (SI) and the
        inputs (kPa, kPa, rpm), and initialize it at t = 0."""
        self._initialize(tables_file, [p_ref * 1e3, p_ac * 1e3, float(speed)], params)

    def _initialize(self, tables_file: str, inputs_si: list, params: dict):
        f = self.fmu
        if self._started:
            f.reset()
        f.setupExperiment(startTime=0.0)
        f.setString([self.vr["tables"]], [tables_file])
        if params:
            f.setReal([self.vr[k] for k in params], list(params.values()))
        f.setReal(self._in_vr, inputs_si)
        f.enterInitializationMode()
        f.exitInitializationMode()
        self._started = True
        self.time = 0.0

    def sample(self, p_ref: float, p_ac: float, speed: float, ts: float) -> list:
        """One step of ``ts`` (one sample) with the inputs (kPa, kPa, rpm); returns
        :data:`OUTPUTS` (SI)."""
        c, x = self.fmu.component, self._c_in
        x[0], x[1], x[2] = p_ref * 1e3, p_ac * 1e3, speed
        status = max(
            self._c_set_real(c, self._c_in_vr, 3, x),
            self._c_do_step(c, self.time, ts, 1),
            self._c_get_real(c, self._c_out_vr, len(OUTPUTS), self._c_out),
        )
        if status > FMI2_WARNING:
            raise RuntimeError(
                f"BoostController.fmu: a sample at t = {self.time:g} s failed (fmi2Status {status}); "
                f"its log: {self.log[-3:]}"
            )
        self.time += ts
        return list(self._c_out)

    def lookup(self, tables_file: str, p_ref_pa: float, speed: float) -> dict:
        """The initialization outputs :data:`LOOKUP_OUTPUTS` (SI) at reference ``p_ref_pa``
        [Pa] and ``speed``: the exact feedforward of the clamped reference, the clamped
        reference and the gains."""
        self._initialize(tables_file, [p_ref_pa, p_ref_pa, float(speed)], {})
        return dict(zip(LOOKUP_OUTPUTS, self.fmu.getReal(self._lookup_vr)))

    def close(self):
        try:
            if self._started:
                self.fmu.terminate()
            self.fmu.freeInstance()
        except Exception:  # pragma: no cover - best effort
            pass
        shutil.rmtree(self._unzip, ignore_errors=True)


_INSTANCES: dict = {}


def controller_fmu(path: str | os.PathLike | None = None) -> ControllerFmu:
    """This thread's :class:`ControllerFmu` of ``path`` (loaded once per thread)."""
    p = str(Path(path) if path else default_controller_fmu())
    key = (p, threading.get_ident())
    c = _INSTANCES.get(key)
    if c is None:
        c = _INSTANCES[key] = ControllerFmu(p)
    return c


class TwoDofController:
    """The two-degree-of-freedom controller on ``tables`` (a dict or a file, default
    :data:`DEFAULT_TABLES`), run by BoostController.fmu ``fmu`` (a path or a
    :class:`ControllerFmu`; default this thread's :func:`controller_fmu`).

    ``ff_error``: the feedforward wrong by this fraction (the FMU's ``ff_error``), from 0
    at ``ff_error_band[0]`` to the full value at ``ff_error_band[1]`` [kPa] if a band is
    given (the "map wrong at the target, right at the start" robustness case)."""

    def __init__(self, tables=None, fmu=None, ff_error: float = 0.0, ff_error_band=None):
        self.fmu = fmu if isinstance(fmu, ControllerFmu) else controller_fmu(fmu)
        self.tables = load_tables(tables) if not isinstance(tables, dict) else tables
        self._file = self.fmu.tables_file(tables if tables is not None else DEFAULT_TABLES)
        t = self.tables
        self.Ts = float(t["Ts_s"])
        self.u_min, self.u_max = float(t["u_min_pct"]), float(t["u_max_pct"])
        self.ff_error = float(ff_error)
        a, b = ff_error_band if ff_error_band is not None else (0.0, 0.0)
        self._params = (
            {"ff_error": self.ff_error, "ff_error_from": a * 1e3, "ff_error_to": b * 1e3}
            if self.ff_error
            else {}
        )
        self._lookups: dict = {}
        self.last: dict = {}
        self._speed = None

    # -- the closed loop ----------------------------------------------------
    def initialise(self, p_ref: float, p_ac: float, speed: float, u_now: float):
        """Bumpless start at (p_ref, p_ac [kPa], speed [rpm]) from the command u_now [%]."""
        self.fmu.start(self._file, p_ref, p_ac, speed, {**self._params, "u_wg_start": u_now})
        self.last = {}

    def update(self, p_ref_kpa: float, p_ac_kpa: float, speed_rpm: float) -> float:
        """One sample -> u_wg [%]."""
        u, u_ff, u_fb, u_i, r_f, r_c, excess = self.fmu.sample(
            p_ref_kpa, p_ac_kpa, speed_rpm, self.Ts
        )
        self.last = {
            "u_ff": u_ff,
            "u_fb": u_fb,
            "I": u_i,
            "D": math.nan,  # inside u_fb; not an output of the FMU
            "r_f": r_f * 1e-3,
            "r_c": r_c * 1e-3,
            "clamp": excess * 1e-3,
        }
        return u

    # -- table look-ups (the FMU's initialization outputs) ----------------------
    def _lookup(self, p_ref_pa: float, speed: float) -> dict:
        key = (p_ref_pa, speed)
        got = self._lookups.get(key)
        if got is None:
            got = self._lookups[key] = self.fmu.lookup(self._file, p_ref_pa, speed)
        return got

    def reference_range(self, speed: float) -> tuple[float, float]:
        """(lo + ref_margin_low, hi - ref_margin_high) [kPa]: the references the
        controller tracks at ``speed`` unclamped (lo, hi: :meth:`boost_range`)."""
        return (
            self._lookup(0.0, speed)["p_ref_clamped"] * 1e-3,
            self._lookup(P_REF_HIGH_PA, speed)["p_ref_clamped"] * 1e-3,
        )

    def boost_range(self, speed: float) -> tuple[float, float]:
        """(lo, hi) [kPa]: the steady boost range u_wg can set at ``speed``."""
        a, b = self.reference_range(speed)
        return a - self.tables["ref_margin_low_kpa"], b + self.tables["ref_margin_high_kpa"]

    def clamp_ref(self, p_ref: float, speed: float) -> float:
        """r_c [kPa]: the reference clamped to the reachable range less the margins."""
        return self._lookup(p_ref * 1e3, speed)["p_ref_clamped"] * 1e-3

    def feedforward(self, p_ref: float, speed: float) -> float:
        """The exact feedforward of the clamped reference [%]: the steady duty for p_ref."""
        return self._lookup(p_ref * 1e3, speed)["u_ff"]

    def ff(self, p: float, speed: float) -> float:
        """FF(p, N) [%] for p inside :meth:`reference_range` (there it is not clamped)."""
        return self.feedforward(p, speed)

    def gains_at(self, speed: float) -> tuple[float, float, float, float]:
        """(Kp [%/kPa], Ki [%/(kPa s)], Kd [% s/kPa], tau_ref [s]) at ``speed``."""
        g = self._lookup(0.0, speed)
        s = self.tables["schedule"]
        tau = _interp(s["speeds_rpm"], s["tau_ref_s"], speed)
        return g["Kp"] * 1e3, g["Ki"] * 1e3, g["Kd"] * 1e3, tau

    def lam_at(self, speed: float) -> float:
        """λ [s] of the schedule at ``speed`` (for display)."""
        s = self.tables["schedule"]
        return _interp(s["speeds_rpm"], s["lambda_s"], speed)

    def schedule_speeds(self) -> tuple[float, float]:
        """The first and last feedforward speed [rpm]."""
        sp = self.tables["feedforward"]["speeds_rpm"]
        return float(sp[0]), float(sp[-1])


def _interp(xs, vs, x) -> float:
    return float(np.interp(x, xs, vs))


def write_controller_fmu(
    tables: dict, out: str | os.PathLike, src: str | os.PathLike | None = None
) -> Path:
    """Write ``out``: the controller FMU ``src`` (default :func:`default_controller_fmu`)
    with its default tables file replaced by ``tables``. The FMU checks the tables
    (read here through its ``tables`` parameter, which refuses bad ones); refuses
    tables whose sample time differs from the FMU's declared ``Ts`` start value (that
    value is part of the model description; change it by rebuilding with the new file
    in ``fmu-src/controller/resources/``)."""
    src = Path(src) if src else default_controller_fmu()
    if not src.is_file():
        raise FileNotFoundError(
            f"controller FMU not found: {src} (cargo run --release -p build-fmu, or set BOOST_CONTROLLER_FMU)"
        )
    starts = {v.name: v.start for v in read_model_description(str(src)).modelVariables}
    name, ts = starts.get("tables"), starts.get("Ts")
    if not name or ts is None:
        raise ValueError(f"{src} is not a BoostController FMU (no tables/Ts parameters)")
    if float(ts) != float(tables["Ts_s"]):
        raise ValueError(f"tables Ts_s = {tables['Ts_s']} s, but {src.name} declares Ts = {ts} s")
    with tempfile.TemporaryDirectory() as tmpdir:
        check = save_tables(tables, Path(tmpdir) / "tables.json")
        c = ControllerFmu(src)
        try:
            c.fmu.setString([c.vr["tables"]], [str(check)])
        except FMICallException as exc:
            said = "; ".join(m for _, _, m in c.log) or str(exc)
            raise ValueError(f"{src.name} refuses the tables: {said}") from exc
        finally:
            c.close()
    member = f"resources/{name}"
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zout:
        if member not in zin.namelist():
            raise ValueError(f"{src} has no {member}")
        for info in zin.infolist():
            if info.filename == member:
                zout.writestr(info, json.dumps(tables, indent=1) + "\n")
            else:
                zout.writestr(info, zin.read(info.filename))
    tmp.replace(out)
    return out
