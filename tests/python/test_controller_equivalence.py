"""The Rust controller (BoostController.fmu) and the Python controller
(validation/controller.py) are one algorithm: the P10 reference steps at 2500 rpm,
each controller driving WastegateEngine.fmu through fmpy's FMU2Slave at 10 ms, give
p_ac traces that agree within 0.05 kPa at every sample (measured: they are identical).

The Python side is validation's own loop (loop.run_closed_loop): at t_k the controller
reads p_ac(t_k) and the reference, its command u_k is applied over [t_k, t_k + 10 ms).
With the FMU the same loop is the order "set the controller's inputs, step the
controller, pass u_wg, step the engine" (the controller samples at the start of its
step). Both read the same tables file, the one shipped in the FMU's resources/."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest
from fmpy.fmi2 import FMU2Slave

from conftest import ROOT, built_fmu

controller_py = pytest.importorskip("validation.controller",
                                    reason="the Python controller (validation/controller.py)")

TABLES = ROOT / "fmu-src" / "controller" / "resources" / "controller-baseline.json"
DT = 0.01
#: P10 (cf. the paper's Fig. 15): 2500 rpm, WOT, reference steps at t = 1 s, 6 s after;
#: also P11's (4500 rpm) and a step down between schedule speeds (interpolated tables).
STEPS = [("WastegateEngine", 2500.0, 150.0, 180.0), ("WastegateEngine", 2500.0, 170.0, 180.0),
         ("WastegateEngine", 4500.0, 160.0, 180.0), ("WastegateEngine", 4500.0, 170.0, 180.0),
         ("WastegateEngine", 3700.0, 190.0, 165.0), ("WastegateEngine", 2000.0, 145.0, 200.0),
         ("WastegateEngineBigTurbo", 3000.0, 170.0, 200.0)]
#: (the 2000 rpm one is beyond the reachable boost there: the reference is clamped; the
#: big-turbo one holds the wastegate on its seat through the slow spool-up, so the
#: integrator's seat-duty and actuator-lag rule decides the response)
T_PRE, T_POST = 1.0, 6.0


def instance(fmu, name: str) -> FMU2Slave:
    s = FMU2Slave(guid=fmu.md.guid, unzipDirectory=fmu.unzipdir,
                  modelIdentifier=fmu.md.coSimulation.modelIdentifier, instanceName=name)
    s.instantiate(loggingOn=False)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    return s


def engine_at(engine, u0: float, speed: float) -> FMU2Slave:
    """The engine at the steady state of u_wg = u0, WOT, ``speed``, at t = 0."""
    e = instance(engine, "engine")
    vr = engine.vr
    e.setReal([vr["u_wg"], vr["throttle"], vr["speed"]], [u0, 100.0, speed])
    e.exitInitializationMode()
    return e


def ref(t: float, r0: float, r1: float) -> float:
    return r0 if t < T_PRE - 1e-9 else r1


def python_loop(engine, speed, r0, r1):
    """validation's own closed loop (``loop.run_closed_loop`` on ``fmu.FmuRunner``)
    with the Python controller; returns (p_ac [kPa], u_wg [%]) per sample."""
    from validation.fmu import FmuRunner
    from validation.loop import run_closed_loop

    c = controller_py.BoostController(controller_py.Tables.load(TABLES))
    assert c.Ts == DT
    tr = run_closed_loop(FmuRunner(engine.path), c, speed, lambda t: ref(t, r0, r1),
                         T_PRE + T_POST)
    return np.asarray(tr["p_ac"]), np.asarray(tr["u_wg"])


def fmu_loop(engine, ctl, speed, r0, r1):
    """BoostController.fmu in the loop; returns (p_ac [kPa], u_wg [%]) per sample."""
    cv, ev = ctl.vr, engine.vr
    c = instance(ctl, "controller")
    c.setReal([cv["p_ref"], cv["speed"]], [r0 * 1e3, speed])
    u0 = c.getReal([cv["u_wg"]])[0]  # the feedforward of the start reference
    e = engine_at(engine, u0, speed)
    p = e.getReal([ev["p_ac"]])[0]
    c.setReal([cv["p_ac"]], [p])
    c.exitInitializationMode()
    ys, us = [], []
    for k in range(int(round((T_PRE + T_POST) / DT)) + 1):
        t = k * DT
        c.setReal([cv["p_ref"], cv["p_ac"]], [ref(t, r0, r1) * 1e3, p])
        c.doStep(currentCommunicationPoint=t, communicationStepSize=DT)
        u = c.getReal([cv["u_wg"]])[0]
        ys.append(p * 1e-3)
        us.append(u)
        e.setReal([ev["u_wg"]], [u])
        e.doStep(currentCommunicationPoint=t, communicationStepSize=DT)
        p = e.getReal([ev["p_ac"]])[0]
    for s in (c, e):
        s.freeInstance()
    return np.array(ys), np.array(us)


def test_shipped_tables_are_the_python_default():
    """One calibration: the file the FMU ships is the one validation loads by default."""
    default = pathlib.Path(controller_py.DEFAULT_TABLES)
    assert controller_py.Tables.load(default).to_dict() == controller_py.Tables.load(TABLES).to_dict()


@pytest.mark.parametrize("engine_name,speed,r0,r1", STEPS)
def test_steps_agree_with_the_python_controller(controller, tmp_path_factory, engine_name,
                                                speed, r0, r1):
    engine = built_fmu(engine_name, tmp_path_factory)
    y_py, u_py = python_loop(engine, speed, r0, r1)
    y_fmu, u_fmu = fmu_loop(engine, controller, speed, r0, r1)
    dy = np.max(np.abs(y_py - y_fmu))
    du = np.max(np.abs(u_py - u_fmu))
    print(f"{speed:.0f} rpm {r0:.0f}->{r1:.0f} kPa: max |dp_ac| = {dy:.3g} kPa, "
          f"max |du_wg| = {du:.3g} %, p_ac end {y_fmu[-1]:.2f} kPa")
    target = controller_py.BoostController(controller_py.Tables.load(TABLES)).clamp_ref(r1, speed)
    assert y_fmu[-1] == pytest.approx(target, abs=1.0), "the loop does not reach the reference"
    assert dy < 0.05, f"p_ac traces differ by up to {dy:.3f} kPa"
