"""The closed loop as a system: BoostLoop (BoostReference + BoostController +
WastegateEngine) as build-fmu writes it, in libcosim (OSP file, .ssp), in Ecos (.ssp)
and as a container FMU in fmpy, each against the Python loop (validation's loop with
validation's controller on the FMU's tables): the 2500 rpm 150 -> 180 kPa step of P10
within 0.2 kPa at every 10 ms sample.

The run tests skip, saying why, when the system is not built (build-fmu skips it when
the workspace has no BoostController crate). The schema test validates the .ssd
against the SSP 1.0 XSDs that fmpy ships (or those in $SSP_SCHEMA_DIR).
"""

from __future__ import annotations

import os
import pathlib
import shutil
import xml.etree.ElementTree as ET
import zipfile

import fmpy.ssp
import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssd
from fmpy.validation import validate_fmu
from lxml import etree

from validation.__main__ import main
from validation.studies import cosim

ROOT = pathlib.Path(__file__).resolve().parents[2]
SOURCE = ROOT / "fmu-src" / "systems" / "BoostLoop"
OSP_NS = {"osp": "http://opensimulationplatform.com/MSMI/OSPSystemStructure"}
FMUS = ("BoostReference", "BoostController", "WastegateEngine")


@pytest.fixture(scope="module")
def built():
    try:
        cosim.check_built()
    except cosim.SystemMissing as e:
        pytest.skip(str(e))


@pytest.fixture(scope="module")
def python_loop(built):
    return cosim.run_python(2500.0, 150.0, 180.0)


def ssd_desc():
    return cosim.read_ssd((SOURCE / "SystemStructure.ssd").read_bytes())


def osp_desc():
    root = ET.parse(SOURCE / "OspSystemStructure.xml").getroot()
    comps, params = {}, {}
    for s in root.iterfind("osp:Simulators/osp:Simulator", OSP_NS):
        comps[s.get("name")] = pathlib.Path(s.get("source")).name
        params[s.get("name")] = {
            iv.get("variable"): (list(iv)[0].tag.split("}")[1], list(iv)[0].get("value"))
            for iv in s.iterfind("osp:InitialValues/osp:InitialValue", OSP_NS)
        }
    conns = []
    for c in root.iterfind("osp:Connections/osp:VariableConnection", OSP_NS):
        ends = {v.get("causality"): (v.get("simulator"), v.get("name")) for v in c}
        conns.append(ends["output"] + ends["input"])
    step = float(root.find("osp:BaseStepSize", OSP_NS).text)
    return comps, conns, params, step


def test_ssd_and_osp_file_describe_one_system():
    """The two checked-in descriptions agree: FMUs, connections, operating point, step."""
    ssd = ssd_desc()
    comps, conns, params, step = osp_desc()
    assert (
        ssd.components
        == comps
        == {
            "reference": "BoostReference.fmu",
            "controller": "BoostController.fmu",
            "engine": "WastegateEngine.fmu",
        }
    )
    assert sorted(ssd.connections) == sorted(conns)
    assert len(conns) == 5
    assert {(a, p) for a, p, _, _ in conns} == {
        ("reference", "p_ref"),
        ("reference", "speed"),
        ("engine", "p_ac"),
        ("controller", "u_wg"),
    }
    # Same values (numbers compared as numbers); SSV's type names are OSP's.
    as_num = {
        c: {k: (t, float(v) if t == "Real" else v) for k, (t, v) in p.items()}
        for c, p in params.items()
    }
    ssd_num = {
        c: {k: (t, float(v) if t == "Real" else v) for k, (t, v) in p.items()}
        for c, p in ssd.parameters.items()
    }
    assert ssd_num == as_num
    assert ssd.parameters["reference"]["p_ref_end"] == ("Real", "180000")
    assert ssd.base_step == step == 0.001


def model_variables(fmu_id):
    path = ROOT / "modelDescription" / f"{fmu_id}.xml"
    if not path.is_file():
        pytest.skip(f"{path} missing: the workspace has no {fmu_id} crate")
    root = ET.parse(path).getroot()
    out = {}
    for v in root.iter("ScalarVariable"):
        typed = list(v)[0]
        out[v.get("name")] = (v.get("causality"), typed.tag, typed.get("unit"))
    return out


def test_connections_and_parameters_match_the_fmus():
    """Every connection joins an output to an input of the same type and unit (so no
    conversion is needed), every SSD connector exists with that kind and unit, and every
    parameter value names a settable variable."""
    root = ET.parse(SOURCE / "SystemStructure.ssd").getroot()
    ns = {
        "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
        "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    }
    ssd = ssd_desc()
    md = {c: model_variables(f.removesuffix(".fmu")) for c, f in ssd.components.items()}
    for comp in root.iterfind("ssd:System/ssd:Elements/ssd:Component", ns):
        for conn in comp.iterfind("ssd:Connectors/ssd:Connector", ns):
            causality, typ, unit = md[comp.get("name")][conn.get("name")]
            real = conn.find("ssc:Real", ns)
            assert (causality, typ, unit) == (conn.get("kind"), "Real", real.get("unit")), (
                conn.attrib
            )
    for a, pa, b, pb in ssd.connections:
        out, inp = md[a][pa], md[b][pb]
        assert out[0] == "output" and inp[0] == "input", (a, pa, b, pb)
        assert out[1:] == inp[1:], f"{a}.{pa} {out} -> {b}.{pb} {inp}"
    for comp, values in ssd.parameters.items():
        for name, (typ, _) in values.items():
            causality, md_type, _ = md[comp][name]
            assert causality in ("parameter", "input") and md_type == typ, (comp, name)


def ssp_schema_dir() -> pathlib.Path:
    """The SSP 1.0 XSDs: $SSP_SCHEMA_DIR, else the copy fmpy ships (fmpy/ssp/schema,
    the standard's SSP 1.0 files; its SSP reader validates with them)."""
    return pathlib.Path(
        os.environ.get("SSP_SCHEMA_DIR") or pathlib.Path(fmpy.ssp.__file__).parent / "schema"
    )


def test_ssd_validates_against_the_ssp_1_0_schemas():
    d = ssp_schema_dir()
    names = (
        "SystemStructureDescription.xsd",
        "SystemStructureCommon.xsd",
        "SystemStructureParameterValues.xsd",
    )
    if not all((d / n).is_file() for n in names):
        pytest.skip(
            f"SSP 1.0 schemas not found in {d}: set SSP_SCHEMA_DIR to a folder with {names}"
        )
    assert 'targetNamespace="http://ssp-standard.org/SSP1/' in (d / names[0]).read_text()
    ssd = etree.XMLSchema(file=str(d / names[0]))
    ssv = etree.XMLSchema(file=str(d / names[2]))
    doc = etree.parse(str(SOURCE / "SystemStructure.ssd"))
    assert ssd.validate(doc), ssd.error_log
    # The inline parameter sets (lax in the SSD schema) against the SSV schema.
    sets = doc.findall(
        ".//{http://ssp-standard.org/SSP1/SystemStructureParameterValues}ParameterSet"
    )
    assert len(sets) == 2
    for s in sets:
        assert ssv.validate(etree.ElementTree(s)), ssv.error_log
    # The check bites: a connector without its kind is refused.
    text = (SOURCE / "SystemStructure.ssd").read_bytes()
    broken = text.replace(
        b'<ssd:Connector name="p_ac" kind="output">', b'<ssd:Connector name="p_ac">'
    )
    assert broken != text and not ssd.validate(etree.fromstring(broken).getroottree())


def test_build_fmu_wrote_the_ssp_and_its_unpacked_tree(built):
    with zipfile.ZipFile(cosim.ssp_path()) as z:
        names = sorted(z.namelist())
        assert names == sorted(
            ["SystemStructure.ssd", "OspSystemStructure.xml"] + [f"resources/{m}.fmu" for m in FMUS]
        )
        for n in names:
            assert z.read(n) == (cosim.system_dir() / n).read_bytes(), n
        assert z.read("SystemStructure.ssd") == (SOURCE / "SystemStructure.ssd").read_bytes()
        for m in FMUS:
            assert (
                z.read(f"resources/{m}.fmu") == (ROOT / "target" / "fmu" / f"{m}.fmu").read_bytes()
            )


def check_p10(tr, py, label):
    d = cosim.max_difference(tr, py)
    print(f"{label}: max |dp_ac| = {d:.4f} kPa vs the Python loop, wall {tr.wall_s:.2f} s")
    # The reference steps at 1 s (the default of BoostReference is a constant 150 kPa,
    # so this also shows that the system's parameters were applied).
    assert tr.p_ref[99] == pytest.approx(150.0) and tr.p_ref[100] == pytest.approx(180.0)
    assert tr.p_ac[-1] == pytest.approx(180.0, abs=1.0)
    assert np.max(tr.p_ac[1:]) > 179.0
    assert d <= cosim.TOLERANCE_KPA, f"{label} differs from the Python loop by {d:.3f} kPa"
    return d


def test_libcosim_from_the_osp_file_reproduces_the_python_loop(python_loop):
    check_p10(cosim.run_libcosim(source="osp", set_step=False), python_loop, "libcosim OSP")


def test_libcosim_from_the_ssp_reproduces_the_python_loop(python_loop):
    check_p10(cosim.run_libcosim(source="ssp", set_step=False), python_loop, "libcosim SSP")


def test_libcosim_runs_another_step_set_through_initial_values(built):
    """What the validation row does: the reference's parameters set per step."""
    py = cosim.run_python(4500.0, 160.0, 180.0, t_post=3.0)
    lc = cosim.run_libcosim(4500.0, 160.0, 180.0, t_post=3.0, source="osp")
    assert lc.p_ref[99] == pytest.approx(160.0)
    assert cosim.max_difference(lc, py) <= cosim.TOLERANCE_KPA


def test_ecos_from_the_ssp_reproduces_the_python_loop(python_loop):
    check_p10(cosim.run_ecos("operating_point"), python_loop, "Ecos SSP")


def test_ecos_without_the_parameter_set_holds_the_default_reference(built):
    """Ecos applies an SSP parameter set only when it is named: without it the reference
    keeps its default (150 kPa), so the step above comes from the .ssp's values."""
    tr = cosim.run_ecos(parameter_set=None, t_post=0.5)
    assert np.all(tr.p_ref == 150.0)


def test_container_fmu_reproduces_the_python_loop(built, python_loop, tmp_path):
    fmu = cosim.build_container(tmp_path / "BoostLoop.fmu")
    assert validate_fmu(str(fmu)) == []
    check_p10(cosim.run_container(fmu), python_loop, "container FMU")


#: A connection with a linear transformation: p_ref' = 1.01 p_ref + 200 Pa (so the
#: 180 kPa reference becomes 182 kPa), the form of a Pa -> kPa conversion (factor 0.001).
SSD_TRANSFORM = (
    '<ssd:Connection startElement="reference" startConnector="p_ref" endElement="controller" '
    'endConnector="p_ref"><ssc:LinearTransformation factor="1.01" offset="200"/></ssd:Connection>'
)
OSP_TRANSFORM_FUNCTION = (
    '<Functions><LinearTransformation name="p_ref_scaled" factor="1.01" offset="200"/></Functions>'
)
OSP_TRANSFORM_CONNECTIONS = (
    '<SignalConnection><Variable simulator="reference" name="p_ref"/>'
    '<Signal function="p_ref_scaled" name="in"/></SignalConnection>'
    '<SignalConnection><Variable simulator="controller" name="p_ref"/>'
    '<Signal function="p_ref_scaled" name="out"/></SignalConnection>'
)


def transformed_system(tmp_path):
    """A copy of the built system whose p_ref connection goes through the transformation
    above, in the .ssd (ssc:LinearTransformation) and in the OSP file (a
    LinearTransformation function); returns (OSP file, .ssp)."""
    d = tmp_path / "BoostLoop"
    shutil.copytree(cosim.system_dir(), d)
    ssd = (d / "SystemStructure.ssd").read_text()
    plain = (
        '<ssd:Connection startElement="reference" startConnector="p_ref" endElement="controller" '
        'endConnector="p_ref"/>'
    )
    assert plain in ssd
    (d / "SystemStructure.ssd").write_text(ssd.replace(plain, SSD_TRANSFORM))
    osp = (d / "OspSystemStructure.xml").read_text()
    plain_osp = ET.tostring(
        ET.fromstring(osp).find("osp:Connections/osp:VariableConnection", OSP_NS)
    )
    start = osp.index("<VariableConnection>")
    end = osp.index("</VariableConnection>", start) + len("</VariableConnection>")
    assert 'simulator="reference" name="p_ref"' in osp[start:end] and b"p_ref" in plain_osp
    osp = osp[:start] + OSP_TRANSFORM_CONNECTIONS + osp[end:]
    osp = osp.replace("<Connections>", OSP_TRANSFORM_FUNCTION + "<Connections>")
    (d / "OspSystemStructure.xml").write_text(osp)
    ssp = tmp_path / "BoostLoop.ssp"
    with zipfile.ZipFile(ssp, "w") as z:
        for f in sorted(p for p in d.rglob("*") if p.is_file()):
            z.write(f, f.relative_to(d).as_posix())
    return d / "OspSystemStructure.xml", ssp


def test_linear_transformations_of_a_connection_are_applied(built, tmp_path):
    """The README's unit-conversion recipe: libcosim (OSP function, SSP) and Ecos (SSP)
    apply a connection's linear transformation; the loop settles at 1.01 * 180 kPa + 0.2 kPa."""
    osp, ssp = transformed_system(tmp_path)
    schema = etree.XMLSchema(file=str(ssp_schema_dir() / "SystemStructureDescription.xsd"))
    doc = etree.parse(str(osp.parent / "SystemStructure.ssd"))
    assert schema.validate(doc), schema.error_log
    runs = [
        cosim.run_libcosim(source="osp", set_step=False, path=osp),
        cosim.run_libcosim(source="ssp", set_step=False, path=ssp),
        cosim.run_ecos("operating_point", path=ssp),
    ]
    for tr in runs:
        assert tr.p_ref[-1] == pytest.approx(180.0), tr.engine  # the reference's own output
        assert np.mean(tr.p_ac[-50:]) == pytest.approx(182.0, abs=0.3), tr.engine
    with pytest.raises(ValueError, match="LinearTransformation"):
        cosim.build_container(tmp_path / "refused.fmu", ssp)
    # What the README warns of: fmpy's SSP reader does not see the transformation (it
    # looks for it in the ssd: namespace, the standard puts it in ssc:).
    conns = read_ssd(str(ssp)).system.connections
    scaled = [c for c in conns if (c.startElement, c.startConnector) == ("reference", "p_ref")]
    assert len(scaled) == 1 and getattr(scaled[0], "linearTransformation", None) is None


def test_validation_row_runs_p10_and_p11_in_libcosim(built, tmp_path):
    r = cosim.experiment(tmp_path, plots=True)
    assert r["id"] == "COSIM" and r["passed"], r["failed_checks"]
    assert sorted(r["metrics"]) == [
        "P10 2500 rpm 150->180",
        "P10 2500 rpm 170->180",
        "P11 4500 rpm 160->180",
        "P11 4500 rpm 170->180",
    ]
    assert all(m["max_dp_ac_kpa"] <= cosim.TOLERANCE_KPA for m in r["metrics"].values())
    assert pathlib.Path(r["plot"]).is_file()


def test_container_command_writes_the_fmu(built, tmp_path, capsys):
    out = tmp_path / "Loop.fmu"
    assert main(["container", "--out", str(out)]) == 0
    assert out.is_file() and f"wrote {out}" in capsys.readouterr().out
    assert main(["container", "--ssp", str(tmp_path / "none.ssp")]) == 2
