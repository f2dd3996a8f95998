"""Shared fixtures: the built FMUs, extracted once per session.

``fmu_path``/``md``/``unzipdir``/``vr`` are WastegateEngine's; ``big_turbo`` is
WastegateEngineBigTurbo's (the same binary with the big_turbo set); ``controller`` is
BoostController's; ``any_fmu`` runs a test once per FMU (BoostReference too).
``FMI3_FMUS`` are the FMI 3.0 twins (``target/fmu/fmi3/``); ``built_fmu(name, tmp,
fmi=3)`` extracts one, ``any_fmu_both`` runs a test per FMU in both versions, and
``needs_fmi3_abi`` skips a test until the binaries export the fmi3 functions."""

import ctypes
import pathlib
import tempfile
import zipfile
from ctypes import byref
from dataclasses import dataclass

import pytest
from fmpy import extract, platform_tuple, read_model_description, sharedLibraryExtension
from fmpy.fmi2 import FMU2Slave, fmi2CoSimulation

from validation.core.fmu import capture, shared_callbacks

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU = ROOT / "target" / "fmu" / "WastegateEngine.fmu"
CONTROLLER_FMU = ROOT / "target" / "fmu" / "BoostController.fmu"
BIG_TURBO_FMU = ROOT / "target" / "fmu" / "WastegateEngineBigTurbo.fmu"
REFERENCE_FMU = ROOT / "target" / "fmu" / "BoostReference.fmu"
FMUS = {
    "WastegateEngine": FMU,
    "WastegateEngineBigTurbo": BIG_TURBO_FMU,
    "BoostController": CONTROLLER_FMU,
    "BoostReference": REFERENCE_FMU,
}
#: The FMI 3.0 twins: the same binaries under the FMI 3.0 description.
FMI3_DIR = ROOT / "target" / "fmu" / "fmi3"
FMI3_FMUS = {name: FMI3_DIR / path.name for name, path in FMUS.items()}


def fmi3_abi_missing() -> str | None:
    """Why the built binaries cannot run as FMI 3.0 (None when they can): this host's
    binary of the FMI 3.0 engine must export the functions of fmi3Functions.h."""
    path = FMI3_FMUS["WastegateEngine"]
    if not path.exists():
        return f"{path} missing: run `cargo run --release -p build-fmu` first"
    member = f"binaries/{platform_tuple}/WastegateEngine{sharedLibraryExtension}"
    with zipfile.ZipFile(path) as z, tempfile.TemporaryDirectory() as tmp:
        if member not in z.namelist():
            return f"{path.name} has no {member}"
        lib = ctypes.CDLL(z.extract(member, tmp))
        missing = [
            f
            for f in (
                "fmi3InstantiateCoSimulation",
                "fmi3DoStep",
                "fmi3GetFloat64",
                "fmi3InstantiateModelExchange",
                "fmi3SerializeFMUState",
            )
            if not hasattr(lib, f)
        ]
    if missing:
        return (
            f"the FMU binary exports no FMI 3.0 C ABI yet ({', '.join(missing)} missing; "
            "the layer's fmi3 exports, branch issue18layer)"
        )
    return None


#: Skip marker for tests that run the FMI 3.0 FMUs (they need the fmi3 exports).
needs_fmi3_abi = pytest.mark.skipif(fmi3_abi_missing() is not None, reason=str(fmi3_abi_missing()))


@dataclass
class Fmu:
    """One built FMU: path, model description, extracted folder, name -> value reference."""

    name: str
    path: str
    md: object
    unzipdir: str
    vr: dict
    #: The FMI version it was built for (2 or 3).
    fmi: int = 2


_EXTRACTED: dict = {}


def built_fmu(name, tmp_path_factory, fmi: int = 2) -> Fmu:
    """The FMU `name` of target/fmu (FMI 2.0) or target/fmu/fmi3 (`fmi=3`), extracted
    once per session."""
    if (name, fmi) not in _EXTRACTED:
        path = (FMI3_FMUS if fmi == 3 else FMUS)[name]
        assert path.exists(), f"{path} missing: run `cargo run --release -p build-fmu` first"
        md = read_model_description(str(path))
        unzipdir = extract(str(path), unzipdir=str(tmp_path_factory.mktemp(f"{name}-fmi{fmi}")))
        _EXTRACTED[(name, fmi)] = Fmu(
            name,
            str(path),
            md,
            unzipdir,
            {v.name: v.valueReference for v in md.modelVariables},
            fmi,
        )
    return _EXTRACTED[(name, fmi)]


@pytest.fixture(scope="session")
def big_turbo(tmp_path_factory) -> Fmu:
    return built_fmu("WastegateEngineBigTurbo", tmp_path_factory)


@pytest.fixture(scope="session")
def controller(tmp_path_factory) -> Fmu:
    return built_fmu("BoostController", tmp_path_factory)


@pytest.fixture(scope="session", params=sorted(FMUS))
def any_fmu(request, tmp_path_factory) -> Fmu:
    return built_fmu(request.param, tmp_path_factory)


def both_versions(names) -> list:
    """pytest params (name, fmi) of each FMU in FMI 2.0 and 3.0 (3.0 skipped while the
    binaries export no fmi3 functions)."""
    return [
        pytest.param((n, f), id=f"{n}-fmi{f}", marks=[needs_fmi3_abi] if f == 3 else [])
        for n in names
        for f in (2, 3)
    ]


@pytest.fixture(scope="session", params=both_versions(sorted(FMUS)))
def any_fmu_both(request, tmp_path_factory) -> Fmu:
    """Each FMU in each FMI version."""
    name, fmi = request.param
    return built_fmu(name, tmp_path_factory, fmi)


@pytest.fixture(scope="session", params=both_versions(["WastegateEngine"]))
def engine_both(request, tmp_path_factory) -> Fmu:
    """WastegateEngine in each FMI version."""
    name, fmi = request.param
    return built_fmu(name, tmp_path_factory, fmi)


@pytest.fixture(scope="session")
def fmu_path():
    assert FMU.exists(), f"{FMU} missing: run `cargo run --release -p build-fmu` first"
    return str(FMU)


@pytest.fixture(scope="session")
def md(fmu_path):
    return read_model_description(fmu_path)


@pytest.fixture(scope="session")
def unzipdir(fmu_path, tmp_path_factory):
    return extract(fmu_path, unzipdir=str(tmp_path_factory.mktemp("fmu")))


@pytest.fixture(scope="session")
def vr(md):
    return {v.name: v.valueReference for v in md.modelVariables}


def capturing_slave(md, unzipdir, name, messages, resource_uri=None):
    """An instantiated FMU2Slave whose log messages (status, category, text) are
    appended to `messages` instead of printed; `resource_uri` replaces the
    fmuResourceLocation fmpy would pass. It logs through the process's one shared
    callback struct (see validation.core.fmu.shared_callbacks: fmpy's logger proxy keeps
    one logger in a C global)."""
    cb = shared_callbacks()
    capture(name, messages)
    s = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    if resource_uri is None:
        s.instantiate(callbacks=cb, loggingOn=False)
        return s
    s.callbacks = cb
    s.component = s.fmi2Instantiate(
        name.encode(),
        fmi2CoSimulation,
        md.guid.encode(),
        resource_uri.encode(),
        byref(cb),
        False,
        False,
    )
    if s.component is None:
        raise RuntimeError("fmi2Instantiate returned NULL")
    return s
