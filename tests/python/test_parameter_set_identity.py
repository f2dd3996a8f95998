"""Issue 22: an engine FMU never runs with another FMU's parameter set. The GUID's
last 16 hex digits are the fingerprint of the FMU's resources/parameters.json; the
binary checks the file it loads (or, with no readable resource location, its
built-in baseline set) against the GUID the importer passes, and fmi2Instantiate
returns NULL with a message naming what it loaded from where. Tried for both shipped
FMUs and a user's FMU (a copy with another set, as validation.models.synth.fmu_with_params
and build-fmu --params make it), with every kind of resource location."""

import json
from ctypes import byref
from pathlib import Path

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CoSimulation

from conftest import FMUS, Fmu, built_fmu
from validation.core.fmu import capture, shared_callbacks
from validation.models.synth import fmu_with_params, guid_for_file

DEFAULT = object()


@pytest.fixture(scope="module")
def fmus(tmp_path_factory) -> dict[str, Fmu]:
    base = built_fmu("WastegateEngine", tmp_path_factory)
    big = built_fmu("WastegateEngineBigTurbo", tmp_path_factory)
    params = json.loads((Path(base.unzipdir) / "resources" / "parameters.json").read_text())
    params["j_tc"] *= 1.1
    d = tmp_path_factory.mktemp("user")
    path = fmu_with_params(FMUS["WastegateEngine"], params, d / "user.fmu")
    md = read_model_description(str(path))
    user = Fmu(
        "user",
        str(path),
        md,
        extract(str(path), unzipdir=str(d / "x")),
        {v.name: v.valueReference for v in md.modelVariables},
    )
    return {"baseline": base, "big_turbo": big, "user": user}


def instantiate(fmu: Fmu, name: str, messages: list, location=DEFAULT, guid=None):
    """fmi2Instantiate of `fmu` with `location` (a string, None for NULL, or the FMU's
    own resources URI) and `guid` (default: the FMU's); the slave, whose component
    is None when refused."""
    cb = shared_callbacks()
    capture(name, messages)
    s = FMU2Slave(
        guid=fmu.md.guid,
        unzipDirectory=fmu.unzipdir,
        modelIdentifier=fmu.md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    s.callbacks = cb
    if location is DEFAULT:
        location = (Path(fmu.unzipdir) / "resources").as_uri()
    loc = None if location is None else location.encode()
    s.component = s.fmi2Instantiate(
        name.encode(),
        fmi2CoSimulation,
        (guid or fmu.md.guid).encode(),
        loc,
        byref(cb),
        False,
        False,
    )
    return s


def j_tc_of(s, fmu: Fmu) -> float:
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    v = s.getReal([fmu.vr["J_tc"]])[0]
    s.freeInstance()
    return v


def own_j_tc(fmu: Fmu) -> float:
    return json.loads((Path(fmu.unzipdir) / "resources" / "parameters.json").read_text())["j_tc"]


def test_the_guids_name_the_sets(fmus):
    guids = {k: f.md.guid for k, f in fmus.items()}
    assert len(set(guids.values())) == 3, guids
    assert len({g[:20] for g in guids.values()}) == 1, guids  # one interface
    for f in fmus.values():
        data = (Path(f.unzipdir) / "resources" / "parameters.json").read_bytes()
        assert guid_for_file(f.md.guid, data) == f.md.guid


@pytest.mark.parametrize("which", ["baseline", "big_turbo", "user"])
def test_each_fmu_runs_its_own_set(fmus, which):
    f = fmus[which]
    messages = []
    s = instantiate(f, f"own-{which}", messages)
    assert s.component is not None, messages
    assert j_tc_of(s, f) == own_j_tc(f)


@pytest.mark.parametrize("which", ["baseline", "big_turbo", "user"])
@pytest.mark.parametrize("case", ["null", "wrong folder", "other form", "relative"])
def test_without_readable_resources_only_the_baseline_runs(fmus, tmp_path, which, case):
    """No location, a folder that does not exist, a URI of another scheme, a relative
    path: no resources are read, and only the baseline FMU may use the built-in set."""
    f = fmus[which]
    location = {
        "null": None,
        "wrong folder": (tmp_path / "nowhere").as_uri(),
        "other form": "http://localhost/resources",
        "relative": "resources",
    }[case]
    messages = []
    s = instantiate(f, f"{case}-{which}", messages, location=location)
    text = " ".join(m[2] for m in messages)
    if which == "baseline":
        assert s.component is not None, text
        assert j_tc_of(s, f) == own_j_tc(f)
        return
    assert s.component is None, text
    assert "built-in baseline parameter set" in text and "refusing" in text, text
    assert f.md.guid in text, text
    if case == "null":
        assert "fmuResourceLocation is NULL" in text, text
    else:
        assert "not a readable folder" in text and location in text, text


@pytest.mark.parametrize("which", ["baseline", "big_turbo", "user"])
def test_a_folder_without_the_file_is_refused(fmus, tmp_path, which):
    f = fmus[which]
    messages = []
    s = instantiate(f, f"empty-{which}", messages, location=tmp_path.as_uri())
    text = " ".join(m[2] for m in messages)
    assert s.component is None, text
    assert "cannot read" in text and str(tmp_path / "parameters.json") in text, text


@pytest.mark.parametrize(
    "which,other",
    [
        ("baseline", "big_turbo"),
        ("big_turbo", "baseline"),
        ("user", "baseline"),
        ("baseline", "user"),
    ],
)
def test_a_file_of_another_set_is_refused(fmus, which, other):
    """The FMU `which` given the resources of `other`."""
    f, o = fmus[which], fmus[other]
    res = Path(o.unzipdir) / "resources"
    messages = []
    s = instantiate(f, f"{which}-with-{other}", messages, location=res.as_uri())
    text = " ".join(m[2] for m in messages)
    assert s.component is None, text
    assert str(res / "parameters.json") in text and o.md.guid in text, text
    assert "names other data" in text, text


def test_another_interface_is_refused(fmus):
    f = fmus["baseline"]
    messages = []
    wrong = "{00000000-0000-0000" + f.md.guid[19:]
    s = instantiate(f, "interface", messages, guid=wrong)
    text = " ".join(m[2] for m in messages)
    assert s.component is None and "does not match" in text, text
