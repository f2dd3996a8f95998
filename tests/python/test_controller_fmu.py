"""BoostController.fmu as fmpy sees it: interface, sampling, states, bad calls.

(validate_fmu, the exported symbols, GUID and Instantiate checks and the random call
sequences run on both FMUs, in test_fmu.py and test_robustness.py.)"""

import json
import math
import pathlib
import resource

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from conftest import Fmu, built_fmu, capturing_slave
from validation.control.controller_fmu import load_tables, write_controller_fmu


def slave(c, name="c"):
    s = FMU2Slave(
        guid=c.md.guid,
        unzipDirectory=c.unzipdir,
        modelIdentifier=c.md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    s.instantiate(loggingOn=False)
    return s


def start(s, vr, p_ref=150e3, p_ac=150e3, speed=2500.0, stop=None, ts=None):
    s.setupExperiment(startTime=0.0, stopTime=stop)
    s.enterInitializationMode()
    if ts is not None:
        s.setReal([vr["Ts"]], [ts])
    s.setReal([vr["p_ref"], vr["p_ac"], vr["speed"]], [p_ref, p_ac, speed])
    s.exitInitializationMode()


OUTPUTS = [
    "u_wg",
    "u_ff",
    "u_fb",
    "u_i",
    "Kp",
    "Ki",
    "Kd",
    "p_ref_filtered",
    "p_ref_clamped",
    "p_ref_excess",
]


def run(s, vr, n, h, t0=0.0, p_ref=170e3, p_ac=lambda k: 150e3 + 50.0 * k):
    """n steps of h with a reference step to p_ref; returns all outputs per step."""
    out = []
    s.setReal([vr["p_ref"]], [p_ref])
    for k in range(n):
        s.setReal([vr["p_ac"]], [p_ac(k)])
        s.doStep(currentCommunicationPoint=t0 + k * h, communicationStepSize=h)
        out.append(s.getReal([vr[n_] for n_ in OUTPUTS]))
    return out


def test_interface_units_match_the_engine(controller, tmp_path_factory):
    engine = built_fmu("WastegateEngine", tmp_path_factory)
    v = {x.name: x for x in controller.md.modelVariables}
    assert [n for n in v if v[n].causality == "input"] == ["p_ref", "p_ac", "speed"]
    assert set(OUTPUTS) <= {n for n in v if v[n].causality == "output"}
    assert v["u_wg"].unit == "%" and v["p_ac"].unit == "Pa" and v["p_ac"].displayUnit == "kPa"
    assert v["Ts"].causality == "parameter" and float(v["Ts"].start) == 0.01
    assert v["tables"].start == "controller-baseline.json"
    e = {x.name: x for x in engine.md.modelVariables}
    for name in ["p_ac", "u_wg", "speed"]:
        assert v[name].unit == e[name].unit, name

    def unit_defs(md):
        keys = ("kg", "m", "s", "A", "K", "mol", "cd", "rad", "factor", "offset")
        return {
            u.name: (
                tuple(getattr(u.baseUnit, k) for k in keys),
                [(d.name, d.factor, d.offset) for d in u.displayUnits],
            )
            for u in md.unitDefinitions
        }

    cu, eu = unit_defs(controller.md), unit_defs(engine.md)
    for name in ["Pa", "rpm", "%"]:
        assert cu[name] == eu[name], name


def test_output_is_held_between_samples_and_steps_agree(controller):
    """h = 2.5 ms and h = 10 ms give the same command at every multiple of 10 ms
    (the inputs change only at the samples); 30 ms steps see the last of three."""
    vr = controller.vr
    a = slave(controller, "fine")
    start(a, vr)
    fine = run(a, vr, 400, 0.0025, p_ac=lambda k: 150e3 + 200.0 * (k // 4))
    b = slave(controller, "ts")
    start(b, vr)
    even = run(b, vr, 100, 0.01, p_ac=lambda k: 150e3 + 200.0 * k)
    # The command after sample j is visible after the step that took it.
    assert [fine[4 * j][0] for j in range(100)] == [x[0] for x in even]
    for j in range(100):  # held in between
        assert fine[4 * j + 1] == fine[4 * j + 2] == fine[4 * j + 3] == fine[4 * j]
    assert len({x[0] for x in even}) > 50, "the command never moved"
    for s in (a, b):
        s.freeInstance()


def test_non_finite_input_is_refused_with_a_message(controller):
    vr = controller.vr
    messages = []
    s = capturing_slave(controller.md, controller.unzipdir, "nan", messages)
    start(s, vr)
    for bad in (float("nan"), float("inf")):
        with pytest.raises(FMICallException):
            s.setReal([vr["p_ac"]], [bad])
        assert any("p_ac" in m[2] and "not a finite number" in m[2] for m in messages), messages
        s.reset()
        start(s, vr)
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    assert all(math.isfinite(x) for x in s.getReal([vr[n] for n in OUTPUTS]))
    s.freeInstance()


def test_bad_calls_are_refused(controller, tmp_path):
    vr = controller.vr
    messages = []
    s = capturing_slave(controller.md, controller.unzipdir, "bad", messages)
    with pytest.raises(FMICallException):
        s.setReal([vr["u_wg"]], [50.0])  # an output
    s.reset()
    with pytest.raises(FMICallException):
        s.setReal([vr["Ts"]], [0.0])  # outside [1e-4, 1] s
    s.reset()
    with pytest.raises(FMICallException):
        s.setString([vr["tables"]], ["no-such-tables.json"])
    assert any("no-such-tables.json" in m[2] for m in messages)
    s.reset()
    bad = json.loads((pathlib_resources(controller) / "controller-baseline.json").read_text())
    bad["schedule"]["lambda_s"][2] = -0.3
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(bad))
    with pytest.raises(FMICallException):
        s.setString([vr["tables"]], [str(path)])
    assert any("schedule.lambda_s[2]" in m[2] and "bad.json" in m[2] for m in messages), messages
    s.reset()
    start(s, vr)
    with pytest.raises(FMICallException):
        s.setReal([vr["Ts"]], [0.02])  # fixed parameter after initialization
    s.reset()
    start(s, vr)
    with pytest.raises(FMICallException):
        s.doStep(currentCommunicationPoint=1.0, communicationStepSize=0.01)
    s.reset()
    start(s, vr)
    s.setReal([vr["speed"]], [1e6])  # clamped with a notice
    assert s.getReal([vr["speed"]])[0] == 1e4
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    assert any(m[:2] == (0, "logNotices") and "speed" in m[2] for m in messages)
    s.freeInstance()


def pathlib_resources(c):
    return pathlib.Path(c.unzipdir, "resources")


def test_unreachable_reference_saturates_and_is_noticed_once(controller):
    vr = controller.vr
    messages = []
    s = capturing_slave(controller.md, controller.unzipdir, "sat", messages)
    start(s, vr)
    run(s, vr, 1, 0.01, p_ref=150e3, p_ac=lambda k: 150e3)  # the bumpless first sample
    out = run(s, vr, 600, 0.01, t0=0.01, p_ref=400e3, p_ac=lambda k: 150e3)
    warn = [m for m in messages if m[:2] == (0, "logNotices") and "p_ref = 400.0 kPa" in m[2]]
    assert len(warn) == 1, messages
    # the command holds the wastegate shut (beyond the feedforward of the clamped reference)
    assert out[-1][0] > out[-1][OUTPUTS.index("u_ff")] + 10.0
    i = OUTPUTS.index("u_i")
    assert out[-1][i] == out[-300][i], "the integrator winds up"
    clamped = out[-1][OUTPUTS.index("p_ref_clamped")]
    assert clamped < 300e3
    # the diagnostic says by how much, and so does the notice
    assert out[-1][OUTPUTS.index("p_ref_excess")] == pytest.approx(400e3 - clamped, abs=1e-6)
    assert f"clamped by {(400e3 - clamped) / 1e3:+.1f} kPa" in warn[0][2], warn
    # inside the range again: no excess; out again: a second notice (once per excursion)
    out = run(s, vr, 10, 0.01, t0=6.01, p_ref=200e3, p_ac=lambda k: 150e3)
    assert out[-1][OUTPUTS.index("p_ref_excess")] == 0.0
    run(s, vr, 10, 0.01, t0=6.11, p_ref=400e3, p_ac=lambda k: 150e3)
    assert len([m for m in messages if "p_ref = 400.0 kPa" in m[2]]) == 2, messages
    s.freeInstance()


def test_fmu_state_round_trip_reset_and_corruption(controller):
    vr = controller.vr
    a = slave(controller, "a")
    start(a, vr)
    run(a, vr, 37, 0.01)
    st = a.getFMUstate()
    blob = a.serializeFMUstate(st)
    first = run(a, vr, 100, 0.01, t0=0.37, p_ref=160e3)
    a.setFMUstate(st)
    again = run(a, vr, 100, 0.01, t0=0.37, p_ref=160e3)
    assert first == again
    b = slave(controller, "b")
    start(b, vr, p_ref=190e3, ts=0.02)
    b.setFMUstate(b.deSerializeFMUstate(blob))
    assert run(b, vr, 100, 0.01, t0=0.37, p_ref=160e3) == first
    corrupt = bytearray(blob)
    corrupt[len(corrupt) // 2] ^= 0x04
    with pytest.raises(FMICallException):
        b.deSerializeFMUstate(bytes(corrupt))
    # Reset repeats the first run bit for bit.
    b.reset()
    start(b, vr)
    r1 = run(b, vr, 137, 0.01)
    b.reset()
    start(b, vr)
    assert run(b, vr, 137, 0.01) == r1
    a.freeFMUstate(st)
    a.freeInstance()
    b.freeInstance()


def test_outputs_do_not_feed_through(controller):
    vr = controller.vr
    s = slave(controller, "feedthrough")
    start(s, vr)
    run(s, vr, 10, 0.01)
    outs = [vr[n] for n in OUTPUTS]
    before = s.getReal(outs)
    s.setReal([vr["p_ref"], vr["p_ac"], vr["speed"]], [190e3, 120e3, 4000.0])
    assert s.getReal(outs) == before
    s.doStep(currentCommunicationPoint=0.1, communicationStepSize=0.01)
    assert s.getReal(outs) != before
    s.freeInstance()


def test_many_instances_do_not_grow_memory(controller):
    """Load, instantiate, initialize, step, take an FMUstate, free and unload, as a
    master that creates a fresh slave per run does: memory stays flat."""
    vr = controller.vr

    def cycle(n):
        for i in range(n):
            s = slave(controller, f"m{i}")
            start(s, vr)
            s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.05)
            s.getFMUstate()  # left for fmi2FreeInstance to free
            s.freeInstance()

    cycle(200)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    cycle(1000)
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    # Max RSS is the process's high-water mark, which other work of the session can
    # move by ~2 MB; the leak this guards against (a table in a static) cost 12 kB
    # per cycle, i.e. 12 MB here.
    assert after - before < 4_000, f"max RSS grew by {after - before} kB over 1000 cycles"


def test_simulate_fmu_with_a_reference_step(controller):
    """fmpy's own master (inputs from a table, 10 ms output interval)."""
    u = np.array(
        [
            (0.0, 150e3, 150e3, 2500.0),
            (0.5, 150e3, 150e3, 2500.0),
            (0.5, 170e3, 150e3, 2500.0),
            (2.0, 170e3, 150e3, 2500.0),
        ],
        dtype=[("time", float), ("p_ref", float), ("p_ac", float), ("speed", float)],
    )
    res = simulate_fmu(
        controller.path,
        stop_time=2.0,
        output_interval=0.01,
        input=u,
        output=["u_wg", "u_i", "p_ref_filtered"],
    )
    assert len(res) >= 200 and np.all(np.isfinite(res["u_wg"]))
    assert np.all((res["u_wg"] >= 0.0) & (res["u_wg"] <= 100.0))
    before, after = res["u_wg"][res["time"] < 0.45], res["u_wg"][res["time"] > 1.5]
    assert np.ptp(before) < 1e-9 and after[-1] > before[-1] + 1.0
    assert res["p_ref_filtered"][-1] == pytest.approx(170e3, abs=100.0)


def test_a_controller_fmu_with_other_tables(controller, tmp_path):
    """validation.control.controller_fmu: the built FMU with its tables replaced is a valid FMU
    that runs the new tables (halving lambda doubles every gain of eq. 8); tables the FMU
    refuses are refused before writing."""
    t = load_tables(pathlib_resources(controller) / "controller-baseline.json")
    t["schedule"]["lambda_s"] = [x / 2 for x in t["schedule"]["lambda_s"]]
    out = write_controller_fmu(t, tmp_path / "Retuned.fmu", src=controller.path)
    assert validate_fmu(str(out)) == []
    md = read_model_description(str(out))
    assert md.guid == controller.md.guid
    retuned = Fmu(
        "BoostController", str(out), md, extract(str(out), str(tmp_path / "x")), controller.vr
    )
    gains = []
    for c in (controller, retuned):
        s = slave(c, "retuned")
        start(s, controller.vr)
        gains.append(s.getReal([controller.vr[n] for n in ("Kp", "Ki", "Kd")]))
        s.freeInstance()
    for old, new in zip(*gains):
        assert new == pytest.approx(2 * old, rel=1e-12)
    bad = dict(t, Ts_s=0.02)
    with pytest.raises(ValueError, match="Ts"):
        write_controller_fmu(bad, tmp_path / "Bad.fmu", src=controller.path)
    t["schedule"]["lambda_s"][2] = -0.3
    with pytest.raises(ValueError, match="lambda_s"):
        write_controller_fmu(t, tmp_path / "Bad.fmu", src=controller.path)
    assert not (tmp_path / "Bad.fmu").exists()


def test_start_duty_and_feedforward_error_parameters(controller):
    """u_wg_start: the first sample starts bumplessly from it (not the feedforward);
    ff_error scales the feedforward part over its band (full beyond ff_error_to)."""
    vr = controller.vr
    s = slave(controller, "params")
    start(s, vr)
    u_ff0 = s.getReal([vr["u_wg"]])[0]
    s.reset()
    s.setupExperiment(startTime=0.0)
    s.setReal([vr["u_wg_start"]], [u_ff0 + 7.0])
    s.enterInitializationMode()
    s.setReal([vr["p_ref"], vr["p_ac"], vr["speed"]], [150e3, 150e3, 2500.0])
    s.exitInitializationMode()
    assert s.getReal([vr["u_wg"]])[0] == pytest.approx(u_ff0 + 7.0)
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    assert s.getReal([vr["u_wg"]])[0] == pytest.approx(u_ff0 + 7.0, abs=1e-9)
    s.reset()
    s.setupExperiment(startTime=0.0)
    s.setReal([vr["ff_error"], vr["ff_error_from"], vr["ff_error_to"]], [0.1, 140e3, 145e3])
    s.enterInitializationMode()
    s.setReal([vr["p_ref"], vr["p_ac"], vr["speed"]], [150e3, 150e3, 2500.0])
    s.exitInitializationMode()
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    assert s.getReal([vr["u_ff"]])[0] == pytest.approx(1.1 * u_ff0, rel=1e-12)
    s.freeInstance()
