"""One Co-Simulation instance behind the calls that FMI 2.0 and FMI 3.0 share, so that a
test of call sequences runs against both ABIs of an FMU without being written twice.

:func:`instance` returns a :class:`Calls` over fmpy's FMU2Slave or FMU3Slave of an
extracted FMU (``conftest.Fmu``), whose log messages go to a list as (status, category,
text). An FMU call that fails raises fmpy's ``FMICallException`` in both versions. FMI
3.0 has no SetupExperiment: :meth:`Calls.setup` keeps the experiment for the next
EnterInitializationMode, which carries it."""

from __future__ import annotations

from fmpy.fmi3 import FMU3Slave

from conftest import Fmu, capturing_slave

#: The fmpy method of each shared call that takes the same arguments in both versions.
METHODS = {
    2: {
        "exit": "exitInitializationMode",
        "set_real": "setReal",
        "get_real": "getReal",
        "set_string": "setString",
        "set_boolean": "setBoolean",
        "step": "doStep",
        "reset": "reset",
        "terminate": "terminate",
        "get_state": "getFMUstate",
        "set_state": "setFMUstate",
        "free_state": "freeFMUstate",
        "serialize": "serializeFMUstate",
        "deserialize": "deSerializeFMUstate",
        "free": "freeInstance",
    },
    3: {
        "exit": "exitInitializationMode",
        "set_real": "setFloat64",
        "get_real": "getFloat64",
        "set_string": "setString",
        "set_boolean": "setBoolean",
        "step": "doStep",
        "reset": "reset",
        "terminate": "terminate",
        "get_state": "getFMUState",
        "set_state": "setFMUState",
        "free_state": "freeFMUState",
        "serialize": "serializeFMUState",
        "deserialize": "deserializeFMUState",
        "free": "freeInstance",
    },
}


class Calls:
    """The shared calls of one instance: ``setup(start, stop)``, ``enter()`` and the
    calls of :data:`METHODS` (``step(t, h)``, ``set_real(vrs, values)``, ...)."""

    def __init__(self, slave, fmi: int):
        self.s, self.fmi = slave, fmi
        self.experiment: tuple[float, float | None] = (0.0, None)

    def setup(self, start: float, stop: float | None = None) -> None:
        if self.fmi == 3:
            self.experiment = (start, stop)
        else:
            self.s.setupExperiment(startTime=start, stopTime=stop)

    def enter(self) -> None:
        if self.fmi == 3:
            start, stop = self.experiment
            self.s.enterInitializationMode(startTime=start, stopTime=stop)
        else:
            self.s.enterInitializationMode()

    def __getattr__(self, name: str):
        return getattr(self.s, METHODS[self.fmi][name])


def fmi3_slave(fmu: Fmu, name: str, messages: list):
    """An instantiated FMU3Slave (Co-Simulation without event mode) whose log messages
    are appended to `messages`."""

    def log(_env, status, category, message):
        messages.append((status, (category or b"").decode(), (message or b"").decode()))

    s = FMU3Slave(
        guid=fmu.md.guid,
        unzipDirectory=fmu.unzipdir,
        modelIdentifier=fmu.md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    s.instantiate(loggingOn=False, logMessage=log)
    return s


def instance(fmu: Fmu, name: str, messages: list, fmi: int) -> Calls:
    """An instantiated instance of `fmu` (extracted in version `fmi`) behind the shared
    calls."""
    if fmi == 3:
        return Calls(fmi3_slave(fmu, name, messages), 3)
    return Calls(capturing_slave(fmu.md, fmu.unzipdir, name, messages), 2)


def begin(c: Calls, vr: dict, inputs: dict, stop: float | None = None) -> None:
    """Initialize instance `c` from t = 0 (to `stop`) with the inputs {name: value}."""
    c.setup(0.0, stop)
    c.enter()
    c.set_real([vr[n] for n in inputs], list(inputs.values()))
    c.exit()
