"""The FMI 3.0 twins of the FMUs (``target/fmu/fmi3/<id>.fmu``, from build-fmu):

- what can be checked without running them: fmpy's validation, the FMI 3.0 schemas
  (modelDescription.xml and terminalsAndIcons.xml), the description against the FMI 2.0
  one (same token, same variables, ``time`` added), the checked-in copy, the binaries
  (the FMI 2.0 ones under the FMI 3.0 platform tuples) and the boost-control terminals;
- running them (skipped, naming the missing piece, until the binaries export the fmi3
  functions): Co-Simulation equal to FMI 2.0 bit for bit on the same steps, Model
  Exchange under CVode within 0.001 kPa of Co-Simulation, the closed loop in Ecos equal
  to the FMI 2.0 one, the FMI 3.0 container.
"""

from __future__ import annotations

import glob
import pathlib
import re
import zipfile
from functools import partialmethod

import fmpy
import numpy as np
import pytest
from fmi_calls import begin, instance
from fmpy import platform_tuple, read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from lxml import etree
from test_model_exchange import square_wave

from conftest import FMI3_DIR, FMI3_FMUS, FMUS, ROOT, built_fmu, needs_fmi3_abi
from validation.studies import cosim

#: FMI 3.0's independent variable (fmi_layer::FMI3_TIME_VALUE_REFERENCE).
TIME_VR = 1_000_000
#: The FMI 3.0 tuples of each FMI 2.0 folder (darwin64 is one universal binary of both
#: darwin slices); aarch64-linux has no FMI 2.0 folder.
FMI3_OF_FMI2 = {
    "linux64": ["x86_64-linux"],
    "win64": ["x86_64-windows"],
    "darwin64": ["x86_64-darwin", "aarch64-darwin"],
}
NAMES = sorted(FMUS)
#: Inputs (and parameters) per FMU for the equality runs: (name, value at t = 0, value
#: from step 100, or None: not set again).
DRIVE = {
    "WastegateEngine": [
        ("u_wg", 30.0, 60.0),
        ("throttle", 100.0, 100.0),
        ("speed", 2500.0, 3000.0),
    ],
    "WastegateEngineBigTurbo": [
        ("u_wg", 30.0, 60.0),
        ("throttle", 100.0, 80.0),
        ("speed", 2500.0, 2500.0),
    ],
    "BoostController": [("p_ref", 150e3, 180e3), ("p_ac", 140e3, 150e3), ("speed", 2500.0, 2500.0)],
    "BoostReference": [
        ("p_ref_end", 180e3, None),
        ("p_ref_time", 0.05, None),
        ("speed_end", 3000.0, None),
        ("speed_time", 0.1, None),
    ],
}


def schema_dir() -> pathlib.Path:
    return pathlib.Path(fmpy.__file__).parent / "schema" / "fmi3"


def members(fmu: pathlib.Path) -> dict[str, bytes]:
    with zipfile.ZipFile(fmu) as z:
        return {n: z.read(n) for n in z.namelist()}


@pytest.mark.parametrize("name", NAMES)
def test_every_fmi3_fmu_passes_fmpy_validation(name):
    path = FMI3_FMUS[name]
    assert path.exists(), f"{path} missing: run `cargo run --release -p build-fmu` first"
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.fmiVersion == "3.0" and md.coSimulation is not None
    engine = name.startswith("WastegateEngine")
    assert (md.modelExchange is not None) == engine, "ME for both engine sets only"


@pytest.mark.parametrize("name", NAMES)
def test_the_files_pass_the_fmi3_schemas(name):
    files = members(FMI3_FMUS[name])
    for member, xsd in [
        ("modelDescription.xml", "fmi3ModelDescription.xsd"),
        ("terminalsAndIcons/terminalsAndIcons.xml", "fmi3TerminalsAndIcons.xsd"),
    ]:
        if member not in files:
            assert member != "modelDescription.xml"
            continue
        schema = etree.XMLSchema(etree.parse(str(schema_dir() / xsd)))
        doc = etree.fromstring(files[member])
        assert schema.validate(doc), (member, schema.error_log)


@pytest.mark.parametrize("name", NAMES)
def test_the_fmi3_description_is_the_fmi2_one_in_fmi3_terms(name):
    """The same token (the FMI 2.0 GUID, with the parameter set's fingerprint), the same
    variables with the same value references, units and starts, ``time`` added, the same
    capabilities; and the checked-in copy is the FMU's (without its date)."""
    two = read_model_description(str(FMUS[name]))
    three = read_model_description(str(FMI3_FMUS[name]))
    assert three.instantiationToken == two.guid
    time, *rest = three.modelVariables
    assert (time.name, time.valueReference, time.causality, time.declaredType.unit) == (
        "time",
        TIME_VR,
        "independent",
        "s",
    )
    assert len(rest) == len(two.modelVariables)
    fmi3_type = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}

    def declared(v, attr):  # FMI 3.0: unit, display unit and nominal come from the type
        return getattr(v.declaredType, attr) if v.declaredType is not None else getattr(v, attr)

    for a, b in zip(two.modelVariables, rest):
        assert (fmi3_type[a.type], a.name, a.valueReference, a.causality, a.variability) == (
            b.type,
            b.name,
            b.valueReference,
            b.causality,
            b.variability,
        )
        assert (a.unit, a.displayUnit, a.nominal) == tuple(
            declared(b, k) for k in ("unit", "displayUnit", "nominal")
        ), a.name
        assert (a.min, a.max, a.description) == (b.min, b.max, b.description), a.name
        assert a.start == b.start, a.name
        assert (a.derivative is None) == (b.derivative is None), a.name
        if a.derivative is not None:
            assert a.derivative.name == b.derivative.name
    by_name = [
        (
            [u.variable.name for u in getattr(md, key)],
            [sorted(d.name for d in u.dependencies) for u in getattr(md, key)],
        )
        for md in (two, three)
        for key in ("outputs", "derivatives")
    ]
    assert by_name[0] == by_name[2] and by_name[1] == by_name[3]

    def flags(fmu, element):
        root = etree.fromstring(members(fmu)["modelDescription.xml"])
        return {
            k: v == "true" for k, v in root.find(element).attrib.items() if v in ("true", "false")
        }

    for element in ("CoSimulation", "ModelExchange") if three.modelExchange else ("CoSimulation",):
        f2, f3 = flags(FMUS[name], element), flags(FMI3_FMUS[name], element)
        for cap in (
            "canGetAndSetFMUState",
            "canSerializeFMUState",
            "providesDirectionalDerivatives",
        ):
            assert f3[cap] == f2[cap.replace("FMUState", "FMUstate").removesuffix("s")], cap
        assert f3["providesAdjointDerivatives"] == f3["providesDirectionalDerivatives"]
    cs = flags(FMI3_FMUS[name], "CoSimulation")
    assert not any(
        cs[k]
        for k in (
            "hasEventMode",
            "mightReturnEarlyFromDoStep",
            "providesIntermediateUpdate",
            "canReturnEarlyAfterIntermediateUpdate",
        )
    )
    assert cs["canHandleVariableCommunicationStepSize"]
    xml = members(FMI3_FMUS[name])["modelDescription.xml"].decode()
    dated = re.sub(r' generationDateAndTime="[^"]*"', "", xml)
    checked_in = ROOT / "modelDescription" / "fmi3" / f"{name}.xml"
    assert checked_in.read_text() == dated, f"{checked_in} is stale"


@pytest.mark.parametrize("name", NAMES)
def test_the_fmi3_binaries_are_the_fmi2_ones_per_platform(name):
    """One binary per platform serves both versions: each FMI 3.0 binary is the FMI 2.0
    binary of its platform (darwin: the slices of the universal darwin64 binary, which
    FMI 3.0 ships one per architecture), and ARM64 Linux comes with a full build."""
    two, three = members(FMUS[name]), members(FMI3_FMUS[name])
    bins2 = {n.split("/")[1]: d for n, d in two.items() if n.startswith("binaries/")}
    bins3 = {n.split("/")[1]: d for n, d in three.items() if n.startswith("binaries/")}
    expected = [t for folder in bins2 for t in FMI3_OF_FMI2[folder]]
    if "win64" in bins2:  # a full build (not --native)
        expected.append("aarch64-linux")
    assert sorted(bins3) == sorted(expected)
    for folder, data in bins2.items():
        slices = [bins3[t] for t in FMI3_OF_FMI2[folder]]
        if len(slices) == 1:
            assert slices[0] == data, folder
        else:  # a fat Mach-O: each thin slice at its fat_arch offset
            count = int.from_bytes(data[4:8], "big")
            assert count == len(slices)
            for i, thin in enumerate(slices):
                off, size = (
                    int.from_bytes(data[8 + 20 * i + k : 12 + 20 * i + k], "big") for k in (8, 12)
                )
                assert data[off : off + size] == thin, (folder, i)
    # Everything else is the FMI 2.0 FMU's, plus the terminals.
    rest2 = {n: d for n, d in two.items() if not n.startswith("binaries/")}
    rest3 = {n: d for n, d in three.items() if not n.startswith("binaries/")}
    extra = set(rest3) - set(rest2)
    assert extra <= {"terminalsAndIcons/terminalsAndIcons.xml"}
    for n in set(rest2) - {"modelDescription.xml"}:
        assert rest2[n] == rest3[n], n


def terminals(name) -> dict[str, dict[str, str]]:
    """The FMU's terminals: name -> {memberName: variableName}."""
    files = members(FMI3_FMUS[name])
    data = files.get("terminalsAndIcons/terminalsAndIcons.xml")
    if data is None:
        return {}
    root = etree.fromstring(data)
    out = {}
    for t in root.iterfind("Terminals/Terminal"):
        assert t.get("matchingRule") == "plug"
        out[t.get("name")] = {
            m.get("memberName"): m.get("variableName") for m in t.iterfind("TerminalMemberVariable")
        }
    return out


def test_connecting_the_terminals_wires_the_loop():
    """Engine and controller carry the same boostControl terminal: connecting it joins
    u_wg (controller -> engine) and p_ac (engine -> controller) with matching units, and
    leaves speed an input of both (the reference drives it), as the BoostLoop system
    wires them. The reference, with no such members, carries no terminal."""
    md = {n: read_model_description(str(FMI3_FMUS[n])) for n in NAMES}
    engine, controller = terminals("WastegateEngine"), terminals("BoostController")
    assert set(engine) == set(controller) == {"boostControl"}
    assert terminals("WastegateEngineBigTurbo") == engine
    assert terminals("BoostReference") == {}
    e, c = engine["boostControl"], controller["boostControl"]
    assert set(e) == set(c) == {"u_wg", "p_ac", "speed"}
    var = {n: {v.name: v for v in md[n].modelVariables} for n in md}
    wired = []
    for member in e:
        ve, vc = var["WastegateEngine"][e[member]], var["BoostController"][c[member]]
        assert ve.declaredType.unit == vc.declaredType.unit, member
        causalities = {ve.causality, vc.causality}
        assert causalities in ({"input", "output"}, {"input"}), member
        if causalities == {"input", "output"}:
            src, dst = (
                ("engine", "controller") if ve.causality == "output" else ("controller", "engine")
            )
            wired.append((src, member, dst, member))
    ssd = cosim.read_ssd((ROOT / "fmu-src/systems/BoostLoop/SystemStructure.ssd").read_bytes())
    between = [c for c in ssd.connections if {c[0], c[2]} == {"engine", "controller"}]
    assert sorted(wired) == sorted(between)


# -- running the FMI 3.0 FMUs -----------------------------------------------------------


def run(fmu, drive, n: int, h: float) -> np.ndarray:
    """n DoSteps of h with the inputs of `drive` (switched half-way), through the FMU's
    version of FMI; every Real output after each step."""
    outs = [v.valueReference for v in fmu.md.modelVariables if v.causality == "output"]
    c = instance(fmu, f"fmi{fmu.fmi}", [], fmu.fmi)
    begin(c, fmu.vr, {k: a for k, a, _ in drive})
    rec = []
    for k in range(n):
        later = [(fmu.vr[name], b) for name, _, b in drive if b is not None]
        if k == n // 2 and later:
            c.set_real([r for r, _ in later], [b for _, b in later])
        flags = c.step(k * h, h)
        if fmu.fmi == 3:  # event, terminate, early return, last successful time
            assert flags[:3] == (False, False, False) and flags[3] == pytest.approx(k * h + h), (
                flags
            )
        rec.append(c.get_real(outs))
    c.terminate()
    c.free()
    return np.array(rec)


@needs_fmi3_abi
@pytest.mark.parametrize("name", NAMES)
def test_fmi3_co_simulation_equals_fmi2_bit_for_bit(name, tmp_path_factory):
    two, three = built_fmu(name, tmp_path_factory), built_fmu(name, tmp_path_factory, fmi=3)
    for h in (0.01, 0.001):
        a, b = run(two, DRIVE[name], 200, h), run(three, DRIVE[name], 200, h)
        assert a.shape == b.shape and a.shape[1] > 0
        assert a.tobytes() == b.tobytes(), np.max(np.abs(a - b))
        assert np.ptp(a, axis=0).max() > 0, "the run moves"


@needs_fmi3_abi
@pytest.mark.parametrize("name", ["WastegateEngine", "WastegateEngineBigTurbo"])
def test_fmi3_model_exchange_under_cvode_follows_co_simulation(name):
    """20 s of the standard transient (u_wg 30/60 % square wave, WOT, 2500 rpm): CVode
    on the FMI 3.0 Model Exchange interface stays within 0.001 kPa of the FMI 3.0
    Co-Simulation interface (measured: 0.48 Pa, 0.21 Pa with the big turbo), and gives
    what it gives on the FMI 2.0 interface."""
    stop = 20.0
    kw = dict(stop_time=stop, output_interval=0.01, input=square_wave(stop), output=["p_ac"])
    me = simulate_fmu(
        str(FMI3_FMUS[name]),
        fmi_type="ModelExchange",
        solver="CVode",
        relative_tolerance=1e-6,
        **kw,
    )
    cs = simulate_fmu(str(FMI3_FMUS[name]), fmi_type="CoSimulation", **kw)
    p_me = np.interp(cs["time"], me["time"], me["p_ac"])
    err = np.abs(p_me - cs["p_ac"])
    assert err.max() < 1.0, (err.max(), cs["time"][np.argmax(err)])  # 0.001 kPa
    assert cs["p_ac"].max() - cs["p_ac"].min() > 5e3, "the transient moves"
    me2 = simulate_fmu(
        str(FMUS[name]), fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-6, **kw
    )
    assert np.array_equal(me["p_ac"], me2["p_ac"])


@pytest.fixture(scope="module")
def fmi3_ssp() -> pathlib.Path:
    ssp = FMI3_DIR / "BoostLoop.ssp"
    if not ssp.exists():
        pytest.skip(f"{ssp} missing: run `cargo run --release -p build-fmu`")
    return ssp


def test_the_fmi3_system_holds_the_fmi3_fmus(fmi3_ssp):
    two = members(FMI3_DIR.parent / "BoostLoop.ssp")
    three = members(fmi3_ssp)
    assert sorted(two) == sorted(three)
    for n in three:
        if n.startswith("resources/"):
            fmu = FMI3_DIR / pathlib.Path(n).name
            assert three[n] == fmu.read_bytes(), n
        else:
            assert three[n] == two[n], n


@needs_fmi3_abi
def test_ecos_runs_the_fmi3_loop_as_the_fmi2_one(fmi3_ssp):
    """Ecos runs the FMI 3.0 reference, controller and engine in closed loop (the P10
    step): the same trace as with the FMI 2.0 FMUs, bit for bit."""
    two = cosim.run_ecos("operating_point")
    three = cosim.run_ecos("operating_point", path=fmi3_ssp)
    assert two.p_ac.tobytes() == three.p_ac.tobytes()
    assert two.u_wg.tobytes() == three.u_wg.tobytes()
    assert three.p_ac[-1] == pytest.approx(180.0, abs=1.0)


@needs_fmi3_abi
def test_the_fmi3_container_runs_the_loop(fmi3_ssp, tmp_path, monkeypatch):
    """fmu-manipulation-toolbox's FMI 3.0 container (``fmucontainer -fmi 3``) of the FMI
    3.0 system, in fmpy: the loop of the FMI 2.0 container."""
    from fmu_manipulation_toolbox.assembly import AssemblyNode

    two = cosim.run_container(cosim.build_container(tmp_path / "two" / "BoostLoop.fmu"))
    monkeypatch.setattr(
        AssemblyNode, "make_fmu", partialmethod(AssemblyNode.make_fmu, fmi_version=3)
    )
    fmu = cosim.build_container(tmp_path / "three" / "BoostLoop.fmu", ssp=fmi3_ssp)
    assert read_model_description(str(fmu)).fmiVersion.startswith("3.")
    assert validate_fmu(str(fmu)) == []
    three = cosim.run_container(fmu)
    assert cosim.max_difference(two, three) < 1e-9


def test_no_fmi3_fmu_lacks_this_hosts_binary():
    """Ecos crashes on an FMI 3.0 FMU without a binary for the host: every one has it."""
    fmus = glob.glob(str(FMI3_DIR / "*.fmu")) + glob.glob(
        str(FMI3_DIR / "BoostLoop/resources/*.fmu")
    )
    assert len(fmus) >= len(NAMES)
    for f in fmus:
        md = read_model_description(f)
        with zipfile.ZipFile(f) as z:
            ext = {"x86_64-linux": "so", "aarch64-linux": "so", "x86_64-windows": "dll"}.get(
                platform_tuple, "dylib"
            )
            assert (
                f"binaries/{platform_tuple}/{md.coSimulation.modelIdentifier}.{ext}" in z.namelist()
            ), f
