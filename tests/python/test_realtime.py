"""Real time (issue 28): the engine's fixed-cost solver mode against the adaptive one,
its constant cost per DoStep, an input sweep, and zero system calls in the steps of
every FMU.

- Accuracy: p_ac within 0.5 kPa and x_wg within 0.5 %-points of the adaptive solver at
  communication steps of 1 ms and 10 ms, on the standard transient (100 s), the P10
  closed-loop step with BoostController.fmu, the throttle slam at 7000 rpm (throttle
  100 -> 0 % with the wastegate open) and the speed ramp 1500 -> 6000 rpm in 10 s.
- Constant cost: `solver_evaluations` is the same for every DoStep of a run
  (5 per internal step + 1 for the outputs).
- Sweep: random jumps of every input across its declared range, no failure, finite
  bounded states.
- System calls: the C harness's `rt` loop (set, DoStep, get every step) under strace,
  between its two marker calls, for every FMU in FMI 2.0 and 3.0 and the engine in both
  modes: none.
"""

from __future__ import annotations

import pathlib
import random
import shutil
import subprocess

import numpy as np
import pytest
from fmpy.fmi2 import FMU2Slave
from platform_harness import LINUX64, fmu_library

from conftest import Fmu, built_fmu, needs_fmi3_abi

ENGINE = "WastegateEngine"
P_TOL = 500.0  # Pa
X_TOL = 0.5  # %-points


def engine_slave(e: Fmu, name: str, fixed: bool, u0: dict) -> FMU2Slave:
    s = FMU2Slave(
        guid=e.md.guid,
        unzipDirectory=e.unzipdir,
        modelIdentifier=e.md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    s.instantiate()
    s.setBoolean([e.vr["fixed_cost_solver"]], [fixed])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setReal([e.vr[k] for k in u0], list(u0.values()))
    s.exitInitializationMode()
    return s


def run_open_loop(e: Fmu, fixed: bool, h: float, t_end: float, inputs) -> tuple:
    """(p_ac, x_wg, solver_evaluations) after each step; `inputs(t)` -> dict."""
    u0 = inputs(0.0)
    s = engine_slave(e, f"ol{fixed}{h}", fixed, u0)
    vrs = [e.vr[k] for k in u0]
    out_vr = [e.vr["p_ac"], e.vr["x_wg"]]
    n = round(t_end / h)
    y = np.zeros((n, 2))
    ev = np.zeros(n, dtype=int)
    for k in range(n):
        t = k * h
        s.setReal(vrs, list(inputs(t).values()))
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)  # raises on an error
        y[k] = s.getReal(out_vr)
        ev[k] = s.getInteger([e.vr["solver_evaluations"]])[0]
    s.terminate()
    s.freeInstance()
    return y[:, 0], y[:, 1], ev


def standard(t: float) -> dict:
    return {
        "u_wg": 30.0 if int(round(t * 1000)) // 2000 % 2 == 0 else 60.0,
        "throttle": 100.0,
        "speed": 2500.0,
    }


def throttle_slam(t: float) -> dict:
    return {"u_wg": 0.0, "throttle": 100.0 if t < 1.0 else 0.0, "speed": 7000.0}


def speed_ramp(t: float) -> dict:
    return {"u_wg": 30.0, "throttle": 100.0, "speed": 1500.0 + 450.0 * min(max(t - 1.0, 0.0), 10.0)}


SCENARIOS = {
    "standard": (standard, 100.0),
    "throttle_slam": (throttle_slam, 5.0),
    "speed_ramp": (speed_ramp, 12.0),
}


@pytest.fixture(scope="module")
def engine(tmp_path_factory) -> Fmu:
    return built_fmu(ENGINE, tmp_path_factory)


@pytest.mark.parametrize("h", [0.001, 0.01])
@pytest.mark.parametrize("scenario", sorted(SCENARIOS))
def test_fixed_mode_is_accurate_and_of_constant_cost(engine, scenario, h):
    dp, dx, ev = open_loop_deltas(engine, scenario, h)
    assert dp < P_TOL and dx < X_TOL, f"{scenario} h={h}: {dp:.1f} Pa, {dx:.3f} %-points"
    n_internal = max(1, round(h / 1e-3))
    assert ev == {5 * n_internal + 1}, sorted(ev)


def closed_loop_p10(engine: Fmu, controller: Fmu, h: float) -> tuple[float, float]:
    """P10: the reference steps 150 -> 180 kPa at 2 s, 2500 rpm, WOT, BoostController.fmu
    in the loop (controller first, then the engine, as validation/ does), 12 s; the
    largest differences fixed - adaptive of (p_ac [Pa], x_wg [%-points])."""

    def loop(fixed: bool) -> np.ndarray:
        c = FMU2Slave(
            guid=controller.md.guid,
            unzipDirectory=controller.unzipdir,
            modelIdentifier=controller.md.coSimulation.modelIdentifier,
            instanceName=f"c{fixed}",
        )
        c.instantiate()
        c.setupExperiment(startTime=0.0)
        c.enterInitializationMode()
        cv = controller.vr
        c.setReal([cv["p_ref"], cv["p_ac"], cv["speed"]], [150e3, 150e3, 2500.0])
        c.exitInitializationMode()
        e = engine_slave(
            engine, f"e{fixed}", fixed, {"u_wg": 30.0, "throttle": 100.0, "speed": 2500.0}
        )
        p_ac = engine.vr["p_ac"]
        p = e.getReal([p_ac])[0]
        n = round(12.0 / h)
        out = np.zeros((n, 2))
        for k in range(n):
            t = k * h
            c.setReal(
                [cv["p_ref"], cv["p_ac"], cv["speed"]], [150e3 if t < 2.0 else 180e3, p, 2500.0]
            )
            c.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            u = c.getReal([cv["u_wg"]])[0]
            e.setReal([engine.vr["u_wg"]], [u])
            e.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            p, x = e.getReal([p_ac, engine.vr["x_wg"]])
            out[k] = (p, x)
        for s in (c, e):
            s.terminate()
            s.freeInstance()
        return out

    a, f = loop(False), loop(True)
    return float(np.max(np.abs(f[:, 0] - a[:, 0]))), float(np.max(np.abs(f[:, 1] - a[:, 1])))


def open_loop_deltas(engine: Fmu, scenario: str, h: float) -> tuple[float, float, set]:
    """The largest differences fixed - adaptive of (p_ac [Pa], x_wg [%-points]) on an
    open-loop scenario, and the set of `solver_evaluations` of the fixed run."""
    inputs, t_end = SCENARIOS[scenario]
    pa, xa, _ = run_open_loop(engine, False, h, t_end, inputs)
    pf, xf, ev = run_open_loop(engine, True, h, t_end, inputs)
    return float(np.max(np.abs(pf - pa))), float(np.max(np.abs(xf - xa))), set(ev.tolist())


@pytest.mark.parametrize("h", [0.001, 0.01])
def test_fixed_mode_in_the_closed_loop_p10(engine, controller, h):
    dp, dx = closed_loop_p10(engine, controller, h)
    assert dp < P_TOL and dx < X_TOL, f"P10 h={h}: {dp:.1f} Pa, {dx:.3f} %-points"


@pytest.mark.parametrize("h", [0.001, 0.01])
def test_fixed_mode_is_stable_across_the_input_ranges(engine, h):
    """Random jumps of u_wg, throttle (0-100 %) and speed (500-7000 rpm, the declared
    ranges), held 0.05-0.5 s each, corners included: every DoStep succeeds and the
    states stay finite and physical."""
    rng = random.Random(28)
    corners = [
        (0.0, 0.0, 500.0),
        (100.0, 100.0, 7000.0),
        (0.0, 100.0, 7000.0),
        (100.0, 0.0, 500.0),
        (100.0, 100.0, 500.0),
        (0.0, 0.0, 7000.0),
    ]
    s = engine_slave(engine, f"sweep{h}", True, {"u_wg": 30.0, "throttle": 100.0, "speed": 2500.0})
    vrs = [engine.vr[k] for k in ("u_wg", "throttle", "speed")]
    watch = [engine.vr[k] for k in ("p_ac", "p_im", "p_em", "T_em", "omega_tc", "x_wg")]
    t, k = 0.0, 0
    for seg in range(60 if h == 0.01 else 16):
        u = (
            corners[seg]
            if seg < len(corners)
            else (rng.uniform(0, 100), rng.uniform(0, 100), rng.uniform(500, 7000))
        )
        s.setReal(vrs, list(u))
        for _ in range(round(rng.uniform(0.05, 0.5) / h)):
            s.doStep(currentCommunicationPoint=t, communicationStepSize=h)  # raises on an error
            k += 1
            t = k * h
        y = s.getReal(watch)
        assert all(np.isfinite(y)) and 0.0 < min(y[:4]) and max(y[:3]) < 1e6, (t, u, y)
    s.terminate()
    s.freeInstance()


# --- system calls ---------------------------------------------------------------------

STRACE = shutil.which("strace")
needs_strace = pytest.mark.skipif(
    STRACE is None, reason="strace missing: run `bash scripts/setup.sh`"
)

#: What the `rt` loop drives per FMU: (input, low, high, output, Integer to read or -).
RT_LOOP = {
    "WastegateEngine": ("u_wg", 30.0, 45.0, "p_ac", "solver_evaluations"),
    "BoostController": ("p_ac", 150e3, 170e3, "u_wg", "-"),
    "BoostReference": (None, 0.0, 0.0, "p_ref", "-"),
}


def syscalls_of_steps(f: Fmu, fixed: bool, h: float, steps: int) -> list[str]:
    """The system calls between the `rt` loop's markers (strace -f, logging off)."""
    lib = fmu_library(f.unzipdir, LINUX64, f.md.coSimulation.modelIdentifier, f.fmi)
    inp, lo, hi, out, integer = RT_LOOP[f.name]
    uri = "file://" + LINUX64.uri_path(pathlib.Path(f.unzipdir) / "resources")
    res = str(pathlib.Path(f.unzipdir) / "resources") + "/"
    script = (
        [f"inst 0 0 rt cs {f.md.guid} {uri}"]
        if f.fmi == 2
        else [f"inst3 0 0 rt cs {f.md.instantiationToken} {res}"]
    )
    if fixed:
        script.append(f"setb 0 {f.vr['fixed_cost_solver']} 1")
    script += ["setup 0 0 -", "enter 0", "exit 0"]
    vr_in = f.vr[inp] if inp else "-"
    vr_n = f.vr[integer] if integer != "-" else "-"
    script.append(f"rt 0 {vr_in} {lo} {hi} {max(1, steps // 4)} {h} {steps} {f.vr[out]} {vr_n}")
    script.append("free 0")
    LINUX64.build()
    trace = pathlib.Path(LINUX64.folder) / f"strace-{f.name}-{f.fmi}-{fixed}.txt"
    cmd = [STRACE, "-f", "-qq", "-o", str(trace), *LINUX64.command([lib])]
    done = subprocess.run(
        cmd,
        input="\n".join(script) + "\n",
        capture_output=True,
        text=True,
        timeout=300,
        cwd=LINUX64.folder,
    )
    lines = done.stdout.splitlines()
    assert any(ln.startswith("rt 0") or ln.startswith("rt 1") for ln in lines), done.stdout
    calls = trace.read_text().splitlines()
    trace.unlink()
    begin = next(i for i, c in enumerate(calls) if '"rt-begin"' in c)
    end = next(i for i, c in enumerate(calls) if '"rt-end"' in c)
    # The tracer sees the process: loading the FMU's library opened files.
    assert any("openat(" in c for c in calls[:begin]), calls[:begin]
    return calls[begin + 1 : end]


@needs_strace
@pytest.mark.parametrize("fmi", [2, pytest.param(3, marks=needs_fmi3_abi)])
@pytest.mark.parametrize(
    "name,fixed",
    [(ENGINE, False), (ENGINE, True), ("BoostController", False), ("BoostReference", False)],
)
def test_steps_make_no_system_calls(tmp_path_factory, name, fixed, fmi):
    f = built_fmu(name, tmp_path_factory, fmi)
    calls = syscalls_of_steps(f, fixed, 0.001, 2000)
    assert calls == [], calls[:20]
