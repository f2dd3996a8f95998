"""WastegateEngine as a Model Exchange FMU (the same binary as Co-Simulation): the
declared states and structure, fmpy with CVode against the Co-Simulation result, and
the calls an importer must not get away with."""

import math
from ctypes import POINTER, c_double, cast

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model

from validation.core.fmu import capture, shared_callbacks

N = 15
STATE_NAMES = [
    "p_bc",
    "T_af",
    "p_ac",
    "T_c",
    "p_ic",
    "T_ic",
    "p_im",
    "T_im",
    "p_em",
    "T_em",
    "p_es",
    "T_es",
    "omega_tc",
    "z1_wg",
    "z2_wg",
]


def square_wave(stop: float, period: float = 4.0) -> np.ndarray:
    """The standard transient's input: WOT, 2500 rpm, u_wg 30 % / 60 % alternating
    every half period, starting at 30 %."""
    rows = []
    half = period / 2
    k = 0
    while k * half <= stop + 1e-9:
        t = k * half
        u = 30.0 if k % 2 == 0 else 60.0
        if k > 0:
            rows.append((t, 60.0 if k % 2 == 0 else 30.0, 100.0, 2500.0))
        rows.append((t, u, 100.0, 2500.0))
        k += 1
    return np.array(
        rows, dtype=[("time", float), ("u_wg", float), ("throttle", float), ("speed", float)]
    )


def model(md, unzipdir, name="me") -> FMU2Model:
    m = FMU2Model(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.modelExchange.modelIdentifier,
        instanceName=name,
    )
    m.instantiate(loggingOn=False)
    return m


def initialized(md, unzipdir, vr, name="me", u_wg=30.0) -> FMU2Model:
    m = model(md, unzipdir, name)
    m.setupExperiment(startTime=0.0)
    m.enterInitializationMode()
    m.setReal([vr["u_wg"], vr["throttle"], vr["speed"]], [u_wg, 100.0, 2500.0])
    m.exitInitializationMode()
    return m


def array(n: int):
    return (c_double * n)()


def test_model_description_declares_model_exchange_beside_co_simulation(md):
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier
    assert md.numberOfEventIndicators == 0
    assert [d.variable.derivative.name for d in md.derivatives] == STATE_NAMES
    assert [d.variable.name for d in md.derivatives] == [f"der({n})" for n in STATE_NAMES]
    for d in md.derivatives:
        state = d.variable.derivative
        assert state.variability == "continuous" and state.causality in ("output", "local")
    deps = {d.variable.name: {k.name for k in d.dependencies} for d in md.derivatives}
    # the actuator's lags (eq. 6): z2 follows z1 only; z1 follows x_s(p_ac, p_bc, u_wg, N)
    assert deps["der(z2_wg)"] == {"z1_wg", "z2_wg"}
    assert deps["der(z1_wg)"] == {"p_bc", "p_ac", "z1_wg", "u_wg", "speed"}
    assert "throttle" in deps["der(p_im)"] and "throttle" not in deps["der(p_em)"]


def test_nominals_are_the_states_scales(md, unzipdir, vr):
    m = model(md, unzipdir, "nominal")
    nominal = array(N)
    m.getNominalsOfContinuousStates(nominal, N)  # legal in Instantiated
    by_name = {v.name: v.nominal for v in md.modelVariables}
    assert list(nominal) == [float(by_name[n]) for n in STATE_NAMES]
    assert nominal[0] == 1e5 and nominal[1] == 300.0 and nominal[9] == 1000.0
    assert nominal[12] == 1e4 and nominal[13] == 10.0
    m.freeInstance()


def test_initialization_is_the_steady_state_of_the_start_inputs(md, unzipdir, vr):
    m = initialized(md, unzipdir, vr, "steady")
    assert m.newDiscreteStates()[0] is False  # no discrete states: one event iteration
    m.enterContinuousTimeMode()
    x, dx, nominal = array(N), array(N), array(N)
    m.getContinuousStates(x, N)
    m.getDerivatives(dx, N)
    m.getNominalsOfContinuousStates(nominal, N)
    # the same steady state as Co-Simulation (p_ac 162.7 kPa at 30 %, 2500 rpm, WOT)
    assert abs(x[2] / 1e3 - 162.7) < 0.02 * 162.7
    assert m.getReal([vr["p_ac"]])[0] == x[2]
    rates = [abs(d) / n for d, n in zip(dx, nominal)]
    assert max(rates) < 1e-3, rates  # per second, relative to the nominal
    m.terminate()
    m.freeInstance()


def test_cvode_matches_co_simulation_on_the_standard_transient(fmu_path):
    """The square wave crosses the model's non-smooth points (x_wg reaches its 0 %
    clamp at u_wg = 60 %) without event indicators, and CVode follows the internal
    integrator within 0.05 kPa: the kinks are continuous, CVode's error control
    handles them. The whole standard transient (100 s) takes about 1 s."""
    stop = 100.0
    u = square_wave(stop)
    me = simulate_fmu(
        fmu_path,
        fmi_type="ModelExchange",
        solver="CVode",
        stop_time=stop,
        output_interval=0.01,
        input=u,
        relative_tolerance=1e-6,
        output=["p_ac", "x_wg"],
    )
    cs = simulate_fmu(
        fmu_path,
        fmi_type="CoSimulation",
        stop_time=stop,
        output_interval=0.01,
        input=u,
        output=["p_ac", "x_wg"],
    )
    # fmpy's ME result carries the event instants twice (before and after); compare
    # at the CS communication points
    p_me = np.interp(cs["time"], me["time"], me["p_ac"])
    err = np.abs(p_me - cs["p_ac"])
    assert err.max() < 50.0, (err.max(), cs["time"][np.argmax(err)])
    assert me["x_wg"].min() == 0.0 and me["x_wg"].max() > 50.0  # through the clamp
    assert cs["p_ac"].max() - cs["p_ac"].min() > 50e3  # the transient really moves


def test_cvode_needs_no_event_indicator_at_the_turbo_speed_limit(fmu_path):
    """The one jump of the right-hand side: at omega_max the acceleration is held at 0
    (E29). With omega_max lowered to 14 000 rad/s the square wave runs into the limit in
    every 60 % phase; CVode's error control finds the switch without an event indicator
    and follows Co-Simulation within 0.05 kPa."""
    stop = 20.0
    u = square_wave(stop)
    sv = {"omega_max": 14000.0}
    me = simulate_fmu(
        fmu_path,
        fmi_type="ModelExchange",
        solver="CVode",
        stop_time=stop,
        output_interval=0.01,
        input=u,
        relative_tolerance=1e-6,
        output=["p_ac", "omega_tc"],
        start_values=sv,
    )
    cs = simulate_fmu(
        fmu_path,
        fmi_type="CoSimulation",
        stop_time=stop,
        output_interval=0.01,
        input=u,
        output=["p_ac", "omega_tc"],
        start_values=sv,
    )
    at_limit = cs["omega_tc"] >= 14000.0 - 1e-6
    assert at_limit.mean() > 0.2  # the limit is really reached, often
    assert me["omega_tc"].max() <= 14000.0
    err = np.abs(np.interp(cs["time"], me["time"], me["p_ac"]) - cs["p_ac"])
    assert err.max() < 50.0, err.max()


def test_outputs_follow_the_inputs_at_once_in_model_exchange(md, unzipdir, vr):
    m = initialized(md, unzipdir, vr, "feedthrough")
    m.newDiscreteStates()
    m.enterContinuousTimeMode()
    before = m.getReal([vr["p_wg"], vr["p_ac"]])
    m.setReal([vr["u_wg"]], [80.0])
    after = m.getReal([vr["p_wg"], vr["p_ac"]])
    assert after[0] != before[0]  # p_wg (eq. 4) is algebraic in u_wg
    assert after[1] == before[1]  # p_ac is a state
    m.freeInstance()


def test_illegal_sequences_are_errors_with_the_state_named(md, unzipdir, vr):
    log = []
    capture("seq", log)
    m = FMU2Model(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.modelExchange.modelIdentifier,
        instanceName="seq",
    )
    m.instantiate(callbacks=shared_callbacks(), loggingOn=False)

    class Messages:
        def __contains__(self, text):
            return any(entry[2] == text for entry in log)

    messages = Messages()
    x = array(N)
    with pytest.raises(FMICallException):
        m.getDerivatives(x, N)  # Instantiated
    assert "fmi2GetDerivatives: illegal call in state Instantiated" in messages
    m.reset()
    m.setupExperiment(startTime=0.0)
    m.enterInitializationMode()
    m.exitInitializationMode()
    with pytest.raises(FMICallException):
        m.setContinuousStates(x, N)  # EventMode
    assert "fmi2SetContinuousStates: illegal call in state EventMode" in messages
    m.reset()
    m.setupExperiment(startTime=0.0)
    m.enterInitializationMode()
    m.exitInitializationMode()
    with pytest.raises(FMICallException):
        m.completedIntegratorStep()  # EventMode
    m.reset()
    m.setupExperiment(startTime=0.0)
    m.enterInitializationMode()
    m.exitInitializationMode()
    m.enterContinuousTimeMode()
    with pytest.raises(FMICallException):
        m.newDiscreteStates()  # ContinuousTimeMode
    assert "fmi2NewDiscreteStates: illegal call in state ContinuousTimeMode" in messages
    m.reset()
    with pytest.raises(FMICallException):
        m.setTime(1.0)  # Instantiated
    m.freeInstance()


@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_non_finite_states_are_refused_and_reset_recovers(md, unzipdir, vr, bad):
    m = initialized(md, unzipdir, vr, "nan")
    m.newDiscreteStates()
    m.enterContinuousTimeMode()
    x = array(N)
    m.getContinuousStates(x, N)
    good = list(x)
    x[4] = bad
    with pytest.raises(FMICallException):
        m.setContinuousStates(x, N)
    m.reset()
    m.setupExperiment(startTime=0.0)
    m.enterInitializationMode()
    m.exitInitializationMode()
    m.newDiscreteStates()
    m.enterContinuousTimeMode()
    y = array(N)
    m.getContinuousStates(y, N)
    assert list(y) == good
    m.freeInstance()


def test_an_unphysical_trial_state_is_held_and_refused_when_accepted(md, unzipdir, vr):
    """A negative pressure set by an integrator (a trial point) is held at 1e-3 of its
    nominal with finite derivatives (the integrator's error control rejects the step);
    completed as an integrator step, it is an error; a NaN state is refused at once."""
    m = initialized(md, unzipdir, vr, "negative")
    m.newDiscreteStates()
    m.enterContinuousTimeMode()
    x = array(N)
    m.getContinuousStates(x, N)
    good = list(x)
    x[6] = -1.0  # p_im
    m.setContinuousStates(x, N)
    dx = array(N)
    m.getDerivatives(dx, N)
    assert all(math.isfinite(d) for d in dx) and dx[6] > 0.0, list(dx)
    y = array(N)
    m.getContinuousStates(y, N)
    assert y[6] == 100.0
    with pytest.raises(FMICallException):
        m.completedIntegratorStep()
    m.freeInstance()
    m = initialized(md, unzipdir, vr, "nan")
    m.newDiscreteStates()
    m.enterContinuousTimeMode()
    for i, v in enumerate(good):
        x[i] = v
    m.setContinuousStates(x, N)
    assert m.completedIntegratorStep() == (False, False)
    x[6] = math.nan
    with pytest.raises(FMICallException):
        m.setContinuousStates(x, N)
    m.freeInstance()


@pytest.mark.parametrize(
    "call",
    [
        "setContinuousStates",
        "getContinuousStates",
        "getDerivatives",
        "getNominalsOfContinuousStates",
    ],
)
@pytest.mark.parametrize("n", [0, 14, 16])
def test_wrong_lengths_are_refused(md, unzipdir, vr, call, n):
    m = initialized(md, unzipdir, vr, "len")
    m.newDiscreteStates()
    m.enterContinuousTimeMode()
    buf = array(max(n, 1))
    if call == "setContinuousStates":
        full = array(N)
        m.getContinuousStates(full, N)
        for i in range(min(n, N)):
            buf[i] = full[i]
    with pytest.raises(FMICallException):
        getattr(m, call)(buf, n)
    m.freeInstance()


def test_null_arrays_and_event_indicators(md, unzipdir, vr):
    m = initialized(md, unzipdir, vr, "null")
    m.newDiscreteStates()
    m.enterContinuousTimeMode()
    null = cast(None, POINTER(c_double))
    with pytest.raises(FMICallException):
        m.getDerivatives(null, N)
    m.reset()
    m.setupExperiment(startTime=0.0)
    m.enterInitializationMode()
    m.exitInitializationMode()
    m.getEventIndicators(null, 0)  # none declared: an empty array is fine
    with pytest.raises(FMICallException):
        m.getEventIndicators(array(1), 1)
    m.freeInstance()


def test_fmu_state_of_model_exchange_round_trips(md, unzipdir, vr):
    m = initialized(md, unzipdir, vr, "state")
    m.newDiscreteStates()
    m.enterContinuousTimeMode()
    x = array(N)
    m.getContinuousStates(x, N)
    saved = m.serializeFMUstate(m.getFMUstate())
    y = array(N)
    for i in range(N):
        y[i] = x[i] * 1.01
    m.setContinuousStates(y, N)
    m.setFMUstate(m.deSerializeFMUstate(saved))
    z = array(N)
    m.getContinuousStates(z, N)
    assert list(z) == list(x)
    m.setContinuousStates(y, N)  # still in ContinuousTimeMode
    m.freeInstance()
