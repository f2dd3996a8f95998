"""The FMU as fmpy and libcosim see it: validation, simulation, bad calls."""

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu


def slave(md, unzipdir, name="t"):
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    s.instantiate(loggingOn=True)
    return s


def start(s, vr, u_wg=30.0, speed=2500.0, stop=None):
    s.setupExperiment(startTime=0.0, stopTime=stop)
    s.enterInitializationMode()
    s.setReal([vr["u_wg"], vr["throttle"], vr["speed"]], [u_wg, 100.0, speed])
    s.exitInitializationMode()


def test_validate_fmu_reports_no_problems(fmu_path):
    assert validate_fmu(fmu_path) == []


def test_model_description_declares_units_and_capabilities(md):
    cs = md.coSimulation
    assert cs.canHandleVariableCommunicationStepSize
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert not cs.providesDirectionalDerivative
    names = {v.name: v for v in md.modelVariables}
    for n in ["u_wg", "throttle", "speed"]:
        assert names[n].causality == "input"
    for n in ["p_ac", "x_wg", "p_wg", "p_bc", "p_ic", "p_im", "T_im", "p_em", "T_em",
              "omega_tc", "W_af", "W_c", "W_wg", "Tq_e"]:
        assert names[n].causality == "output", n
        assert names[n].unit, n
    assert names["p_ac"].unit == "Pa" and names["p_ac"].displayUnit == "kPa"
    assert names["speed"].unit == "rpm"
    units = {u.name for u in md.unitDefinitions}
    assert {"Pa", "rpm", "%", "K", "kg/s", "N.m", "rad/s"} <= units


def test_simulate_fmu_with_input_array(fmu_path):
    t = [0.0, 1.0, 1.0, 3.0]
    u = np.array([(ti, uw, 100.0, 2500.0) for ti, uw in zip(t, [30.0, 30.0, 44.0, 44.0])],
                 dtype=[("time", float), ("u_wg", float), ("throttle", float), ("speed", float)])
    res = simulate_fmu(fmu_path, stop_time=3.0, output_interval=0.01, input=u,
                       output=["p_ac", "x_wg", "p_wg"])
    assert len(res) >= 300
    for n in ["p_ac", "x_wg", "p_wg"]:
        assert np.all(np.isfinite(res[n]))
    assert np.all((res["x_wg"] >= 0) & (res["x_wg"] <= 100))
    assert np.all(res["p_ac"] > 5e4)


def test_libcosim_runs_the_fmu_with_inputs_set(fmu_path, vr):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    ex = CosimExecution.from_step_size(step_size=int(0.01 * 1e9))
    idx = ex.add_local_slave(CosimLocalSlave(fmu_path=fmu_path, instance_name="engine"))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    man = CosimManipulator.create_override()
    ex.add_manipulator(man)
    ex.real_initial_value(idx, vr["u_wg"], 30.0)
    ex.real_initial_value(idx, vr["speed"], 2500.0)
    ex.real_initial_value(idx, vr["throttle"], 100.0)
    assert ex.simulate_until(target_time=int(1e9))
    p1 = obs.last_real_values(idx, [vr["p_ac"]])[0]
    man.slave_real_values(idx, [vr["u_wg"]], [60.0])
    assert ex.step(200)
    p2, x2 = obs.last_real_values(idx, [vr["p_ac"], vr["x_wg"]])
    assert np.isfinite(p1) and np.isfinite(p2) and p1 > 5e4
    assert 0.0 <= x2 <= 100.0
    u = obs.last_real_values(idx, [vr["u_wg"]])[0]
    assert u == 60.0


def test_illegal_sequence_is_an_error_and_reset_recovers(md, unzipdir, vr):
    s = slave(md, unzipdir, "illegal")
    with pytest.raises(FMICallException):
        s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    s.reset()
    start(s, vr)
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    assert np.isfinite(s.getReal([vr["p_ac"]])[0])
    s.terminate()
    s.freeInstance()


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_input_is_refused(md, unzipdir, vr, bad):
    s = slave(md, unzipdir, "nan")
    start(s, vr)
    with pytest.raises(FMICallException):
        s.setReal([vr["u_wg"]], [bad])
    s.reset()
    start(s, vr)
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    assert np.isfinite(s.getReal([vr["p_ac"]])[0])
    s.freeInstance()


def test_bad_values_and_references_are_refused(md, unzipdir, vr):
    s = slave(md, unzipdir, "bad")
    with pytest.raises(FMICallException):
        s.setReal([99999], [1.0])
    s.reset()
    with pytest.raises(FMICallException):
        s.setReal([vr["p_ac"]], [1e5])
    s.reset()
    with pytest.raises(FMICallException):
        s.setString([vr["parameter_set"]], ["no_such_set"])
    s.reset()
    with pytest.raises(FMICallException):
        s.setReal([vr["J_tc"]], [-1.0])
    s.reset()
    start(s, vr, stop=0.05)
    with pytest.raises(FMICallException):
        s.doStep(currentCommunicationPoint=0.0, communicationStepSize=1.0)
    s.reset()
    start(s, vr)
    with pytest.raises(FMICallException):
        s.doStep(currentCommunicationPoint=0.0, communicationStepSize=-0.01)
    s.reset()
    start(s, vr)
    with pytest.raises(FMICallException):
        s.setReal([vr["J_tc"]], [1e-4])  # fixed parameter after initialization
    s.freeInstance()


def test_out_of_range_input_is_clamped_with_a_warning(md, unzipdir, vr):
    s = slave(md, unzipdir, "clamp")
    start(s, vr)
    s.setReal([vr["speed"]], [1e6])
    assert s.getReal([vr["speed"]])[0] == 7000.0
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    assert np.all(np.isfinite(s.getReal([vr["p_ac"], vr["x_wg"]])))
    s.freeInstance()


def test_fmu_state_serialization_round_trip_and_corruption(md, unzipdir, vr):
    a = slave(md, unzipdir, "a")
    start(a, vr)
    t, h = 0.0, 0.01
    for _ in range(20):
        a.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
    st = a.getFMUstate()
    blob = a.serializeFMUstate(st)
    a.setReal([vr["u_wg"]], [55.0])
    ref = []
    for k in range(50):
        a.doStep(currentCommunicationPoint=t + k * h, communicationStepSize=h)
        ref.append(a.getReal([vr["p_ac"]])[0])
    b = slave(md, unzipdir, "b")
    start(b, vr, u_wg=70.0)
    st_b = b.deSerializeFMUstate(blob)
    b.setFMUstate(st_b)
    b.setReal([vr["u_wg"]], [55.0])
    again = []
    for k in range(50):
        b.doStep(currentCommunicationPoint=t + k * h, communicationStepSize=h)
        again.append(b.getReal([vr["p_ac"]])[0])
    assert ref == again
    corrupt = bytearray(blob)
    corrupt[len(corrupt) // 3] ^= 0xFF
    with pytest.raises(FMICallException):
        b.deSerializeFMUstate(bytes(corrupt))
    b.reset()
    with pytest.raises(FMICallException):
        b.deSerializeFMUstate(b"definitely not a state")
    a.freeFMUstate(st)
    a.freeInstance()
    b.freeInstance()


def test_wrong_guid_is_refused(md, unzipdir):
    s = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=unzipdir,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="guid")
    with pytest.raises(Exception):
        s.instantiate()


def test_many_instances_do_not_grow_memory(md, unzipdir):
    import resource

    def cycle(n):
        for i in range(n):
            s = slave(md, unzipdir, f"m{i}")
            s.freeInstance()

    cycle(200)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    cycle(2000)
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    assert after - before < 20_000, f"max RSS grew by {after - before} kB over 2000 cycles"
