"""One Co-Simulation instance behind the calls that FMI 2.0 and FMI 3.0 share, so that a
test of call sequences runs against both ABIs of an FMU without being written twice.

:func:`instance` returns a :class:`Fmi2Calls` (fmpy's FMU2Slave) or :class:`Fmi3Calls`
(FMU3Slave) of an extracted FMU (``conftest.Fmu``), whose log messages go to a list as
(status, category, text). An FMU call that fails raises fmpy's ``FMICallException``
in both versions. FMI 3.0 has no SetupExperiment: :meth:`Fmi3Calls.setup` keeps the
start time for the next EnterInitializationMode, which carries it."""
from __future__ import annotations

from conftest import Fmu, capturing_slave


class Fmi2Calls:
    """The FMI 2.0 calls of one instance."""

    def __init__(self, fmu: Fmu, name: str, messages: list):
        self.s = capturing_slave(fmu.md, fmu.unzipdir, name, messages)

    def setup(self, start: float, stop: float | None = None) -> None:
        self.s.setupExperiment(startTime=start, stopTime=stop)

    def enter(self) -> None:
        self.s.enterInitializationMode()

    def exit(self) -> None:
        self.s.exitInitializationMode()

    def set_real(self, vrs: list[int], values: list[float]) -> None:
        self.s.setReal(vrs, values)

    def get_real(self, vrs: list[int]) -> list[float]:
        return self.s.getReal(vrs)

    def set_string(self, vrs: list[int], values: list[str]) -> None:
        self.s.setString(vrs, values)

    def set_boolean(self, vrs: list[int], values: list[bool]) -> None:
        self.s.setBoolean(vrs, values)

    def step(self, t: float, h: float) -> None:
        self.s.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def reset(self) -> None:
        self.s.reset()

    def terminate(self) -> None:
        self.s.terminate()

    def get_state(self):
        return self.s.getFMUstate()

    def set_state(self, state) -> None:
        self.s.setFMUstate(state)

    def serialize(self, state) -> bytes:
        return self.s.serializeFMUstate(state)

    def deserialize(self, data: bytes):
        return self.s.deSerializeFMUstate(data)

    def free_state(self, state) -> None:
        self.s.freeFMUstate(state)

    def free(self) -> None:
        self.s.freeInstance()


class Fmi3Calls:
    """The FMI 3.0 calls of one instance (Co-Simulation without event mode)."""

    def __init__(self, fmu: Fmu, name: str, messages: list):
        from fmpy.fmi3 import FMU3Slave

        def log(_env, status, category, message):
            messages.append((status, (category or b"").decode(), (message or b"").decode()))

        self.start, self.stop = 0.0, None
        self.s = FMU3Slave(guid=fmu.md.guid, unzipDirectory=fmu.unzipdir,
                           modelIdentifier=fmu.md.coSimulation.modelIdentifier,
                           instanceName=name)
        self.s.instantiate(loggingOn=False, logMessage=log)

    def setup(self, start: float, stop: float | None = None) -> None:
        self.start, self.stop = start, stop

    def enter(self) -> None:
        self.s.enterInitializationMode(startTime=self.start, stopTime=self.stop)

    def exit(self) -> None:
        self.s.exitInitializationMode()

    def set_real(self, vrs: list[int], values: list[float]) -> None:
        self.s.setFloat64(vrs, values)

    def get_real(self, vrs: list[int]) -> list[float]:
        return self.s.getFloat64(vrs)

    def set_string(self, vrs: list[int], values: list[str]) -> None:
        self.s.setString(vrs, values)

    def set_boolean(self, vrs: list[int], values: list[bool]) -> None:
        self.s.setBoolean(vrs, values)

    def step(self, t: float, h: float) -> None:
        self.s.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def reset(self) -> None:
        self.s.reset()

    def terminate(self) -> None:
        self.s.terminate()

    def get_state(self):
        return self.s.getFMUState()

    def set_state(self, state) -> None:
        self.s.setFMUState(state)

    def serialize(self, state) -> bytes:
        return self.s.serializeFMUState(state)

    def deserialize(self, data: bytes):
        return self.s.deserializeFMUState(data)

    def free_state(self, state) -> None:
        self.s.freeFMUState(state)

    def free(self) -> None:
        self.s.freeInstance()


def begin(c: Fmi2Calls | Fmi3Calls, vr: dict, inputs: dict, stop: float | None = None) -> None:
    """Initialize instance `c` from t = 0 (to `stop`) with the inputs {name: value}."""
    c.setup(0.0, stop)
    c.enter()
    c.set_real([vr[n] for n in inputs], list(inputs.values()))
    c.exit()


def instance(fmu: Fmu, name: str, messages: list, fmi: int) -> Fmi2Calls | Fmi3Calls:
    """An instantiated instance of `fmu` (extracted in version `fmi`) behind the shared
    calls."""
    return (Fmi3Calls if fmi == 3 else Fmi2Calls)(fmu, name, messages)
