"""Test-bench-like actuator data with a known answer, made by the FMU.

``python -m validation synth-data --out DIR [--noise LEVEL] [--seed N]`` writes

- ``ramps.csv``: wide-open throttle, u_wg held at 100 % then ramped slowly down
  to 0 at each speed (the paper's identification experiment for eqs. 1-4);
- ``steps.csv``: u_wg steps at WOT (the position-dynamics experiment of eq. 6);
- ``true_params.json``: the full parameter set the data came from (the FMU's
  baseline with the actuator replaced by :data:`TRUE_ACTUATOR`);
- ``truth.json``: the true actuator values and the noise that was added.

The FMU runs with the true set written into a copy of it (:func:`fmu_with_params`),
so every pressure is the FMU's. What the FMU averages away is put back: the
measured position is the mean over one firing period of the valve's motion
H(s)·x̄ plus a sine of amplitude A at the firing frequency, saturated at the seat
(0 %) and at 100 % (the oscillation the paper's eqs. 2-3 describe); for a slow
ramp that mean is the FMU's own x_wg (eqs. 2-3 are exactly that mean). Then
sensor noise: Gaussian, 0.5 kPa on every pressure and 0.3 %-points on the
position at ``noise`` = 1 (scaled by ``noise``). The CSV header names each
column with its unit; pressures are written in kPa.
"""

from __future__ import annotations

import json
import re
import shutil
import tempfile
import warnings
import zipfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.fmu import FmuRunner, Trace
from .actuator import ACTUATOR_KEYS, Actuator, actuator_pressure, position_unclamped

#: The true actuator of the synthetic engine (JSON keys and units: Pa, %/Pa, Pa/rpm).
#: k 1.3 %/kPa; p0 128 kPa up to 2500 rpm falling 14 kPa to 4500 rpm; κ 0.4;
#: u_min 10 %, u_max 92 %; A 4 %; β 2.5, T 0.3 s. All differ from the baseline.
TRUE_ACTUATOR: dict[str, float] = {
    "u_min": 10.0,
    "u_max": 92.0,
    "kappa": 0.4,
    "k_wg": 1.3e-3,
    "p0_ref": 128e3,
    "p0_slope": -7.0,
    "amp_a": 4.0,
    "beta_wg": 2.5,
    "t_wg": 0.3,
}

#: Sensor noise (1 σ) at noise level 1: pressures [kPa], position [%-points].
NOISE_PRESSURE_KPA = 0.5
NOISE_POSITION = 0.3

#: Ramp speeds [rpm]: below, at, between and above the p0(N) breakpoints.
RAMP_SPEEDS = (2000.0, 2500.0, 3500.0, 4500.0, 5500.0)
#: Step speeds [rpm] and the u_wg sequence [%] (each held STEP_HOLD s).
STEP_SPEEDS = (3500.0, 4500.0)
STEP_SEQUENCE = (30.0, 44.0, 30.0, 50.0, 36.0)
STEP_HOLD = 3.0

#: Columns of a measurement file, in order, with the units written.
COLUMNS = (
    ("time", "s"),
    ("speed", "rpm"),
    ("u_wg", "%"),
    ("p_ac", "kPa"),
    ("p_bc", "kPa"),
    ("p_wg", "kPa"),
    ("x_wg", "%"),
)

#: Points per firing period used to average the oscillating position.
_OSC_POINTS = 64


#: The resource of an engine FMU that holds its parameter set.
PARAMETER_FILE = "resources/parameters.json"


def resources_json(fmu: Path) -> dict:
    """The parameter set an engine FMU ships (:data:`PARAMETER_FILE`)."""
    with zipfile.ZipFile(fmu) as z:
        return json.loads(z.read(PARAMETER_FILE))


def actuator_of(runner, params: dict | None = None) -> Actuator:
    """The actuator constants of the engine FMU that ``runner`` simulates with ``params``:
    the :data:`PARAMETER_FILE` of its FMU (``runner.path``), with any actuator parameter
    ``params`` names (JSON units)."""
    params = params or {}
    d = resources_json(runner.path)
    d.update({k: v for k, v in params.items() if k in ACTUATOR_KEYS})
    return Actuator.from_json(d)


def fmu_with_params(fmu: Path, params: dict, out: Path) -> Path:
    """A copy of ``fmu`` whose parameter set (:data:`PARAMETER_FILE`) is ``params``.

    The FMU reads its set from that file at instantiation, so a master that sets no
    parameters (fmpy, :class:`~validation.core.fmu.FmuRunner`) simulates ``params``. The
    FMU refuses to instantiate when its GUID does not name its parameter file
    (:func:`guid_for_file`), so the copy's GUID is rewritten; its modelDescription
    still shows the original set's start values — for an FMU to hand on, build one
    from the JSON with ``build-fmu --params FILE --name NAME``.
    """
    out = Path(out)
    data = (json.dumps(params, indent=2) + "\n").encode()
    with zipfile.ZipFile(fmu) as zi, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zo:
        for item in zi.infolist():
            body = zi.read(item.filename)
            if item.filename == PARAMETER_FILE:
                body = data
            elif item.filename == "modelDescription.xml":
                old = re.search(rb'guid="([^"]*)"', body).group(1).decode()
                body = body.replace(old.encode(), guid_for_file(old, data).encode(), 1)
            zo.writestr(item, body)
    return out


def fnv1a64(data: bytes) -> int:
    """FNV-1a 64 of ``data`` (the FMUs' hash for FMUstate checksums and GUIDs)."""
    h = 0xCBF29CE484222325
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def guid_for_file(guid: str, data: bytes) -> str:
    """The GUID of an engine FMU of ``guid``'s interface whose :data:`PARAMETER_FILE`
    holds ``data``: its last 16 hex digits are the file's fingerprint (FNV-1a 64 of
    its bytes, ``file_fingerprint`` in ``fmu-src/engine/src/model.rs``)."""
    f = fnv1a64(data)
    return f"{guid[:20]}{f >> 48:04x}-{f & 0xFFFFFFFFFFFF:012x}}}"


def firing_frequency(speed_rpm: float, n_cyl: float) -> float:
    """Firing frequency [Hz] of a four-stroke engine: n_cyl/2 firings per revolution."""
    return speed_rpm / 60.0 * n_cyl / 2.0


def oscillating_position(
    t: np.ndarray, x_valve: np.ndarray, amp: float, f_fire: float, phase: float
) -> np.ndarray:
    """Mean of clamp(x_valve(τ) + A·sin(2π·f·τ + phase), 0, 100) over the firing
    period centred on each sample [%] (a cycle-averaged log without delay),
    x_valve linear between samples."""
    period = 1.0 / f_fire
    offs = (np.arange(_OSC_POINTS) + 0.5 - _OSC_POINTS / 2) * period / _OSC_POINTS
    tau = t[:, None] + offs[None, :]
    xv = np.interp(tau, t, x_valve)
    raw = np.clip(xv + amp * np.sin(2.0 * np.pi * f_fire * tau + phase), 0.0, 100.0)
    return raw.mean(axis=1)


@dataclass
class Segment:
    """One noise-free run: the FMU trace and the averaged oscillating position."""

    trace: Trace
    x_meas: np.ndarray


def run_segment(
    runner: FmuRunner,
    act: Actuator,
    n_cyl: float,
    speed: float,
    u_of_t: Callable[[float], float],
    t_end: float,
    dt: float,
    phase: float,
) -> Segment:
    """Run the FMU open loop from the steady state of u_of_t(0) at WOT and build
    the measured position (valve motion H·x̄ plus the saturated oscillation, averaged)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        tr = runner.run_open_loop(u_of_t, t_end, dt=dt, throttle=100.0, speed=speed)
    # row k: outputs sampled at t_k, u_wg[k] applied from t_k on (x̄ held over the step)
    p_wg = actuator_pressure(tr["u_wg"], tr["p_ac"], tr["p_bc"], act.u_min, act.u_max, act.kappa)
    x_bar = act.k_wg * (p_wg - act.p0(speed))
    x_valve = position_unclamped(x_bar, act.beta_wg, act.t_wg, dt)
    x_meas = oscillating_position(tr.t, x_valve, act.amp_a, firing_frequency(speed, n_cyl), phase)
    return Segment(tr, x_meas)


def ramp_schedule(t_hold: float, t_ramp: float, u_hi: float = 100.0) -> Callable[[float], float]:
    """u_wg(t): u_hi for t_hold, then linearly down to 0 over t_ramp, then 0."""
    return lambda t: float(np.clip(u_hi * (1.0 - (t - t_hold) / t_ramp), 0.0, u_hi))


def step_schedule(
    sequence: Sequence[float] = STEP_SEQUENCE, hold: float = STEP_HOLD
) -> Callable[[float], float]:
    """u_wg(t): each value of ``sequence`` held ``hold`` s (t in s)."""
    seq = np.asarray(sequence, float)
    return lambda t: float(seq[min(int((t + 1e-9) // hold), len(seq) - 1)])


def to_table(
    segments: list[Segment], speeds: list[float], rng: np.random.Generator, noise: float
) -> np.ndarray:
    """Concatenate segments (time running on) into rows of :data:`COLUMNS`, with
    sensor noise; pressures in kPa."""
    rows, t0 = [], 0.0
    for seg, n in zip(segments, speeds):
        tr = seg.trace
        m = len(tr.t)
        cols = [tr.t + t0, np.full(m, n), tr["u_wg"]]
        for name in ("p_ac", "p_bc", "p_wg"):
            cols.append(tr[name] + noise * NOISE_PRESSURE_KPA * rng.standard_normal(m))
        cols.append(seg.x_meas + noise * NOISE_POSITION * rng.standard_normal(m))
        rows.append(np.column_stack(cols))
        t0 += tr.t[-1] + (tr.t[1] - tr.t[0])
    return np.vstack(rows)


def write_csv(path: Path, table: np.ndarray, columns: Sequence[tuple[str, str]] = COLUMNS) -> Path:
    """A measurement CSV: header ``name [unit]``, one row per sample."""
    header = ",".join(f"{n} [{u}]" for n, u in columns)
    np.savetxt(path, table, delimiter=",", header=header, comments="", fmt="%.6g")
    return Path(path)


def generate(
    fmu: Path,
    out_dir: Path,
    noise: float = 1.0,
    seed: int = 0,
    ramp_speeds: Sequence[float] = RAMP_SPEEDS,
    step_speeds: Sequence[float] = STEP_SPEEDS,
    ramp_time: float = 100.0,
    dt: float = 0.01,
    true: dict | None = None,
    keep_fmu: bool = False,
) -> dict:
    """Write ``ramps.csv``, ``steps.csv``, ``true_params.json`` and ``truth.json``
    to ``out_dir`` (see the module docstring); returns their paths by name
    (and ``fmu``, the true-parameter FMU, when ``keep_fmu``)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    base = resources_json(Path(fmu))
    actuator = dict(TRUE_ACTUATOR if true is None else true)
    params = dict(base, **actuator)
    tmp = Path(tempfile.mkdtemp(prefix="synth-"))
    true_fmu = fmu_with_params(Path(fmu), params, tmp / "true.fmu")
    act = Actuator.from_json(params)
    rng = np.random.default_rng(seed)
    runner = FmuRunner(true_fmu)
    paths: dict = {}
    try:
        t_hold = 2.0
        if ramp_speeds:
            segs = [
                run_segment(
                    runner,
                    act,
                    params["n_cyl"],
                    n,
                    ramp_schedule(t_hold, ramp_time),
                    2.0 * t_hold + ramp_time,
                    dt,
                    rng.uniform(0, 2 * np.pi),
                )
                for n in ramp_speeds
            ]
            paths["ramps"] = write_csv(
                out_dir / "ramps.csv", to_table(segs, list(ramp_speeds), rng, noise)
            )
        if step_speeds:
            t_end = STEP_HOLD * len(STEP_SEQUENCE)
            segs = [
                run_segment(
                    runner,
                    act,
                    params["n_cyl"],
                    n,
                    step_schedule(),
                    t_end,
                    dt,
                    rng.uniform(0, 2 * np.pi),
                )
                for n in step_speeds
            ]
            paths["steps"] = write_csv(
                out_dir / "steps.csv", to_table(segs, list(step_speeds), rng, noise)
            )
    finally:
        runner.close()
    (out_dir / "true_params.json").write_text(json.dumps(params, indent=2) + "\n")
    truth = {
        "actuator": actuator,
        "noise_level": noise,
        "seed": seed,
        "noise_sigma": {
            "pressure_kPa": noise * NOISE_PRESSURE_KPA,
            "position_pct": noise * NOISE_POSITION,
        },
        "ramp_speeds_rpm": list(ramp_speeds),
        "step_speeds_rpm": list(step_speeds),
        "step_sequence_pct": list(STEP_SEQUENCE),
        "step_hold_s": STEP_HOLD,
        "ramp_time_s": ramp_time,
        "dt_s": dt,
    }
    (out_dir / "truth.json").write_text(json.dumps(truth, indent=2) + "\n")
    paths["true_params"] = out_dir / "true_params.json"
    paths["truth"] = out_dir / "truth.json"
    if keep_fmu:
        paths["fmu"] = Path(shutil.copy(true_fmu, out_dir / "true.fmu"))
    shutil.rmtree(tmp, ignore_errors=True)
    return paths
