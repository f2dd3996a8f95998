"""The FMU as fmpy and libcosim see it: validation, simulation, bad calls."""

import os
import pathlib
import re
import resource
import subprocess
from concurrent.futures import ThreadPoolExecutor
from ctypes import byref

import numpy as np
import pytest
from fmi_calls import begin, instance
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, defaultCallbacks
from fmpy.validation import validate_fmu

from conftest import built_fmu, capturing_slave, needs_fmi3_abi


def slave(md, unzipdir, name="t"):
    s = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    s.instantiate(loggingOn=True)
    return s


def start(s, vr, u_wg=30.0, speed=2500.0, stop=None):
    s.setupExperiment(startTime=0.0, stopTime=stop)
    s.enterInitializationMode()
    s.setReal([vr["u_wg"], vr["throttle"], vr["speed"]], [u_wg, 100.0, speed])
    s.exitInitializationMode()


def test_validate_fmu_reports_no_problems(any_fmu):
    assert validate_fmu(any_fmu.path) == []


def test_model_description_declares_units_and_capabilities(md):
    cs = md.coSimulation
    assert cs.canHandleVariableCommunicationStepSize
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert cs.providesDirectionalDerivative and md.modelExchange.providesDirectionalDerivative
    names = {v.name: v for v in md.modelVariables}
    for n in ["u_wg", "throttle", "speed"]:
        assert names[n].causality == "input"
    for n in [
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
    ]:
        assert names[n].causality == "output", n
        assert names[n].unit, n
    assert names["p_ac"].unit == "Pa" and names["p_ac"].displayUnit == "kPa"
    assert names["speed"].unit == "rpm"
    units = {u.name for u in md.unitDefinitions}
    assert {"Pa", "rpm", "%", "K", "kg/s", "N.m", "rad/s"} <= units


def test_simulate_fmu_with_input_array(fmu_path):
    t = [0.0, 1.0, 1.0, 3.0]
    u = np.array(
        [(ti, uw, 100.0, 2500.0) for ti, uw in zip(t, [30.0, 30.0, 44.0, 44.0])],
        dtype=[("time", float), ("u_wg", float), ("throttle", float), ("speed", float)],
    )
    res = simulate_fmu(
        fmu_path, stop_time=3.0, output_interval=0.01, input=u, output=["p_ac", "x_wg", "p_wg"]
    )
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


START = {"u_wg": 30.0, "throttle": 100.0, "speed": 2500.0}


def test_illegal_sequence_is_an_error_and_reset_recovers(engine_both):
    vr = engine_both.vr
    s = instance(engine_both, "illegal", [], engine_both.fmi)
    with pytest.raises(FMICallException):
        s.step(0.0, 0.01)
    with pytest.raises(FMICallException):
        s.exit()
    s.reset()
    begin(s, vr, START)
    s.step(0.0, 0.01)
    assert np.isfinite(s.get_real([vr["p_ac"]])[0])
    s.terminate()
    s.free()


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_input_is_refused(engine_both, bad):
    vr = engine_both.vr
    s = instance(engine_both, "nan", [], engine_both.fmi)
    begin(s, vr, START)
    with pytest.raises(FMICallException):
        s.set_real([vr["u_wg"]], [bad])
    s.reset()
    begin(s, vr, START)
    s.step(0.0, 0.01)
    assert np.isfinite(s.get_real([vr["p_ac"]])[0])
    s.free()


def test_bad_values_and_references_are_refused(engine_both):
    vr = engine_both.vr
    s = instance(engine_both, "bad", [], engine_both.fmi)
    with pytest.raises(FMICallException):
        s.set_real([99999], [1.0])
    s.reset()
    with pytest.raises(FMICallException):
        s.set_real([vr["p_ac"]], [1e5])
    s.reset()
    with pytest.raises(FMICallException):
        s.set_string([vr["J_tc"]], ["no_such_set"])  # a String on a Real
    s.reset()
    with pytest.raises(FMICallException):
        s.set_real([vr["J_tc"]], [-1.0])
    s.reset()
    begin(s, vr, START, stop=0.05)
    with pytest.raises(FMICallException):
        s.step(0.0, 1.0)
    s.reset()
    begin(s, vr, START)
    with pytest.raises(FMICallException):
        s.step(0.0, -0.01)
    s.reset()
    begin(s, vr, START)
    with pytest.raises(FMICallException):
        s.set_real([vr["J_tc"]], [1e-4])  # fixed parameter after initialization
    s.free()


def test_out_of_range_input_is_clamped_with_a_notice(engine_both):
    vr = engine_both.vr
    messages = []
    s = instance(engine_both, "clamp", messages, engine_both.fmi)
    begin(s, vr, START)
    s.set_real([vr["speed"]], [1e6])  # fmpy raises on a status above fmi2Warning
    assert s.get_real([vr["speed"]])[0] == 7000.0
    # a notice: logged with status OK in its category, the call returns OK
    assert any(m[:2] == (0, "logNotices") and "clamped to 7000" in m[2] for m in messages), messages
    assert not [m for m in messages if m[0] != 0], messages
    s.step(0.0, 0.01)
    assert np.all(np.isfinite(s.get_real([vr["p_ac"], vr["x_wg"]])))
    s.free()


def test_fmu_state_serialization_round_trip_and_corruption(engine_both):
    vr = engine_both.vr
    a = instance(engine_both, "a", [], engine_both.fmi)
    begin(a, vr, START)
    t, h = 0.0, 0.01
    for _ in range(20):
        a.step(t, h)
        t += h
    st = a.get_state()
    blob = a.serialize(st)
    a.set_real([vr["u_wg"]], [55.0])
    ref = []
    for k in range(50):
        a.step(t + k * h, h)
        ref.append(a.get_real([vr["p_ac"]])[0])
    b = instance(engine_both, "b", [], engine_both.fmi)
    begin(b, vr, dict(START, u_wg=70.0))
    st_b = b.deserialize(blob)
    b.set_state(st_b)
    b.set_real([vr["u_wg"]], [55.0])
    again = []
    for k in range(50):
        b.step(t + k * h, h)
        again.append(b.get_real([vr["p_ac"]])[0])
    assert ref == again
    corrupt = bytearray(blob)
    corrupt[len(corrupt) // 3] ^= 0xFF
    with pytest.raises(FMICallException):
        b.deserialize(bytes(corrupt))
    b.reset()
    with pytest.raises(FMICallException):
        b.deserialize(b"definitely not a state")
    a.free_state(st)
    a.free()
    b.free()


@needs_fmi3_abi
def test_one_fmu_state_format_serves_both_versions(tmp_path_factory):
    """A state serialized through FMI 2.0 continues through FMI 3.0 (and back) exactly
    as it would have in its own version: one instance core, one FMUstate format."""
    two = built_fmu("WastegateEngine", tmp_path_factory, 2)
    three = built_fmu("WastegateEngine", tmp_path_factory, 3)
    vr = two.vr
    runs = []
    for first, second in ((two, three), (three, two), (two, two)):
        a = instance(first, "from", [], first.fmi)
        begin(a, vr, START)
        for k in range(20):
            a.step(k * 0.01, 0.01)
        blob = a.serialize(a.get_state())
        a.free()
        b = instance(second, "to", [], second.fmi)
        begin(b, vr, dict(START, u_wg=70.0))
        b.set_state(b.deserialize(blob))
        b.set_real([vr["u_wg"]], [55.0])
        out = []
        for k in range(20, 70):
            b.step(k * 0.01, 0.01)
            out.append(b.get_real([vr["p_ac"]])[0])
        b.free()
        runs.append(out)
    assert runs[0] == runs[1] == runs[2]


def test_wrong_guid_is_refused(any_fmu):
    md, unzipdir = any_fmu.md, any_fmu.unzipdir
    s = FMU2Slave(
        guid="{00000000-0000-0000-0000-000000000000}",
        unzipDirectory=unzipdir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="guid",
    )
    with pytest.raises(Exception):
        s.instantiate()


def test_many_instances_do_not_grow_memory(md, unzipdir, vr):
    """Load, instantiate, initialize, step, take an FMUstate, free and unload: as a
    master that creates a fresh slave per run does. Memory must stay flat."""

    def cycle(n):
        for i in range(n):
            s = slave(md, unzipdir, f"m{i}")
            start(s, vr)
            s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
            s.getFMUstate()  # left for fmi2FreeInstance to free
            s.freeInstance()

    cycle(200)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    cycle(2000)
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    assert after - before < 4_000, f"max RSS grew by {after - before} kB over 2000 cycles"


ME_FUNCTIONS = {
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
}


# Every function of fmi3Functions.h: the same binary serves FMI 3.0 (what an FMU does
# not provide refuses with fmi3Error).
FMI3_FUNCTIONS = {
    "fmi3ActivateModelPartition",
    "fmi3CompletedIntegratorStep",
    "fmi3DeserializeFMUState",
    "fmi3DoStep",
    "fmi3EnterConfigurationMode",
    "fmi3EnterContinuousTimeMode",
    "fmi3EnterEventMode",
    "fmi3EnterInitializationMode",
    "fmi3EnterStepMode",
    "fmi3EvaluateDiscreteStates",
    "fmi3ExitConfigurationMode",
    "fmi3ExitInitializationMode",
    "fmi3FreeFMUState",
    "fmi3FreeInstance",
    "fmi3GetAdjointDerivative",
    "fmi3GetBinary",
    "fmi3GetBoolean",
    "fmi3GetClock",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetContinuousStates",
    "fmi3GetDirectionalDerivative",
    "fmi3GetEventIndicators",
    "fmi3GetFMUState",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt16",
    "fmi3GetInt32",
    "fmi3GetInt64",
    "fmi3GetInt8",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetOutputDerivatives",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3GetString",
    "fmi3GetUInt16",
    "fmi3GetUInt32",
    "fmi3GetUInt64",
    "fmi3GetUInt8",
    "fmi3GetVariableDependencies",
    "fmi3GetVersion",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateScheduledExecution",
    "fmi3Reset",
    "fmi3SerializeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SetBinary",
    "fmi3SetBoolean",
    "fmi3SetClock",
    "fmi3SetContinuousStates",
    "fmi3SetDebugLogging",
    "fmi3SetFMUState",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt16",
    "fmi3SetInt32",
    "fmi3SetInt64",
    "fmi3SetInt8",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3SetString",
    "fmi3SetTime",
    "fmi3SetUInt16",
    "fmi3SetUInt32",
    "fmi3SetUInt64",
    "fmi3SetUInt8",
    "fmi3Terminate",
    "fmi3UpdateDiscreteStates",
}


def test_only_the_fmi_functions_are_exported(any_fmu):
    """34 of Co-Simulation, plus the 10 of Model Exchange where it is declared, and
    the 75 of FMI 3.0."""
    so = os.path.join(any_fmu.unzipdir, "binaries", "linux64", f"{any_fmu.name}.so")
    out = subprocess.run(
        ["nm", "-D", "--defined-only", so], check=True, capture_output=True, text=True
    ).stdout
    names = sorted(line.split()[-1] for line in out.splitlines() if line.strip())
    me = any_fmu.md.modelExchange is not None
    assert len(names) == 34 + (10 if me else 0) + len(FMI3_FUNCTIONS), names
    assert FMI3_FUNCTIONS <= set(names), sorted(FMI3_FUNCTIONS - set(names))
    assert all(n.startswith(("fmi2", "fmi3")) for n in names), names
    assert (ME_FUNCTIONS <= set(names)) == me
    assert me == any_fmu.name.startswith("WastegateEngine")  # controller, reference: CS only


GLIBC_BASELINE = (2, 17)


def test_the_binary_needs_no_glibc_newer_than_the_baseline(unzipdir):
    # build-fmu links against glibc 2.17 (cargo zigbuild), so the FMU loads on older
    # Linux hosts (RHEL/CentOS 7, Ubuntu 14.04 and later).
    so = os.path.join(unzipdir, "binaries", "linux64", "WastegateEngine.so")
    out = subprocess.run(["objdump", "-T", so], check=True, capture_output=True, text=True).stdout
    versions = {tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_([0-9.]+)", out)}
    assert versions, "no versioned glibc symbols found"
    newest = max(versions)
    assert newest <= GLIBC_BASELINE, f"needs GLIBC_{'.'.join(map(str, newest))}"


def test_status_queries(md, unzipdir, vr):
    s = slave(md, unzipdir, "status")
    start(s, vr)
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.25)
    assert s.getRealStatus(2) == 0.25  # fmi2LastSuccessfulTime
    assert s.getBooleanStatus(3) is False or s.getBooleanStatus(3) == 0  # fmi2Terminated
    s.freeInstance()


def test_log_messages_are_never_format_strings(md, unzipdir, vr):
    s = slave(md, unzipdir, "fmt")
    s.setDebugLogging(True, ["%s%s%n%n%p"])  # an unknown category: warned about, by name
    s.reset()
    start(s, vr)
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    s.freeInstance()


def test_instances_run_in_parallel_threads_independently(engine_both):
    vr = engine_both.vr

    def trajectory(args):
        name, u = args
        s = instance(engine_both, name, [], engine_both.fmi)
        begin(s, vr, START)
        s.set_real([vr["u_wg"]], [u])
        out = []
        for k in range(300):
            s.step(k * 0.01, 0.01)
            out.append(s.get_real([vr["p_ac"]])[0])
        s.free()
        return out

    jobs = [("t0", 44.0), ("t1", 60.0), ("t2", 44.0), ("t3", 60.0)]
    sequential = [trajectory(j) for j in jobs[:2]]
    with ThreadPoolExecutor(max_workers=4) as ex:
        parallel = list(ex.map(trajectory, jobs))
    assert parallel[0] == sequential[0] == parallel[2]
    assert parallel[1] == sequential[1] == parallel[3]
    assert parallel[0] != parallel[1]


def test_any_step_size_gives_the_same_answer(md, unzipdir, vr):
    """1 ms and 100 ms communication steps agree at shared times (inputs held)."""

    def run(h, n):
        s = slave(md, unzipdir, f"h{h}")
        start(s, vr, u_wg=30.0)
        s.setReal([vr["u_wg"]], [60.0])
        t = 0.0
        out = {}
        for k in range(n):
            s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            t = (k + 1) * h
            if (k + 1) % round(0.1 / h) == 0:
                out[round(t, 6)] = s.getReal([vr["p_ac"]])[0]
        s.freeInstance()
        return out

    fine = run(0.001, 3000)
    coarse = run(0.1, 30)
    worst = max(abs(fine[t] - coarse[t]) for t in coarse)
    assert worst < 50.0, f"1 ms vs 100 ms: {worst:.1f} Pa apart"


def test_envelope_excursion_logs_one_notice(md, unzipdir, vr):
    messages = []
    s = capturing_slave(md, unzipdir, "env", messages)
    start(s, vr, speed=3000.0)
    s.setReal([vr["speed"]], [1000.0])
    for k in range(20):
        status = s.fmi2DoStep(s.component, k * 0.01, 0.01, 1)
        assert status == 0, messages  # fmi2OK: a strict importer runs on
    notices = [m for m in messages if "engine speed" in m[2]]
    assert len(notices) == 1, messages
    assert notices[0][:2] == (0, "logNotices")
    assert "outside the valid envelope 1500-6000 rpm" in notices[0][2]
    s.freeInstance()


def test_errors_are_logged_with_the_illegal_call_message(any_fmu):
    messages = []
    s = capturing_slave(any_fmu.md, any_fmu.unzipdir, "err", messages)
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    assert (
        3,
        "logStatusError",
        "fmi2ExitInitializationMode: illegal call in state Instantiated",
    ) in messages
    s.freeInstance()


def test_instantiate_refuses_bad_arguments(any_fmu):
    """NULL callbacks, an empty name, a wrong GUID, Model Exchange on a CS-only FMU or
    an unknown fmuType give NULL."""
    md, unzipdir = any_fmu.md, any_fmu.unzipdir
    s = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="raw",
    )
    res = pathlib.Path(unzipdir, "resources").as_uri().encode()
    guid = md.guid.encode()
    cb = byref(defaultCallbacks)
    ok = s.fmi2Instantiate(b"ok", 1, guid, res, cb, 0, 0)
    assert ok is not None
    s.fmi2FreeInstance(ok)
    me = s.fmi2Instantiate(b"me", 0, guid, res, cb, 0, 0)
    assert (me is not None) == (md.modelExchange is not None)
    if me is not None:
        s.fmi2FreeInstance(me)
    assert s.fmi2Instantiate(b"type", 2, guid, res, cb, 0, 0) is None
    assert s.fmi2Instantiate(b"", 1, guid, res, cb, 0, 0) is None
    assert s.fmi2Instantiate(None, 1, guid, res, cb, 0, 0) is None
    assert s.fmi2Instantiate(b"g", 1, b"{wrong}", res, cb, 0, 0) is None
    assert s.fmi2Instantiate(b"n", 1, guid, res, None, 0, 0) is None
    # No resource location: the built-in parameter set (tables) is used, which is
    # not the bigger turbo's: that FMU refuses (issue 22).
    nores = s.fmi2Instantiate(b"nores", 1, guid, None, cb, 0, 0)
    assert (nores is None) == (any_fmu.name == "WastegateEngineBigTurbo")
    if nores is not None:
        s.fmi2FreeInstance(nores)
