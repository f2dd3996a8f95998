"""The built system ``BoostLoop``: where its files are (``target/fmu/BoostLoop.ssp`` and
the unpacked ``target/fmu/BoostLoop/``), whether it is built, what its .ssd and OSP file
say (components, connections, parameters, base step), the reference's parameters of a
step, and the tables and sample time of its BoostController.fmu.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path

from fmpy import read_model_description

from ...core.fmu import repo_root

SYSTEM = "BoostLoop"


_SSD_NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}
_OSP_NS = {"osp": "http://opensimulationplatform.com/MSMI/OSPSystemStructure"}


class SystemMissing(RuntimeError):
    """The system (or an FMU of it) is not built."""


def system_dir() -> Path:
    """``target/fmu/BoostLoop/``: the unpacked system (OSP file, .ssd, resources/)."""
    return repo_root() / "target" / "fmu" / SYSTEM


def ssp_path() -> Path:
    """``target/fmu/BoostLoop.ssp``."""
    return repo_root() / "target" / "fmu" / f"{SYSTEM}.ssp"


def osp_path() -> Path:
    """The OSP system structure of the unpacked system."""
    return system_dir() / "OspSystemStructure.xml"


def engine_fmu() -> Path:
    """The WastegateEngine.fmu inside the system."""
    return system_dir() / "resources" / "WastegateEngine.fmu"


def check_built() -> None:
    """Raise :class:`SystemMissing` (saying how to build it) unless the system is built."""
    need = [ssp_path(), osp_path(), system_dir() / "SystemStructure.ssd"]
    need += [
        system_dir() / "resources" / f"{m}.fmu"
        for m in ("WastegateEngine", "BoostController", "BoostReference")
    ]
    missing = [str(p) for p in need if not p.is_file()]
    if missing:
        raise SystemMissing(
            f"the {SYSTEM} system is not built ({', '.join(missing)} missing): "
            "run `cargo run --release -p build-fmu` (it needs the BoostController "
            "crate fmu-src/controller)"
        )


def base_step() -> float:
    """The communication step [s] of the system files (the .ssd's OSP annotation; the OSP
    file's BaseStepSize must agree)."""
    ssd = ET.parse(system_dir() / "SystemStructure.ssd")
    fixed = ssd.find(".//osp:FixedStepAlgorithm", _SSD_NS)
    osp = ET.parse(osp_path()).find("osp:BaseStepSize", _OSP_NS)
    h_ssd, h_osp = float(fixed.get("baseStepSize")), float(osp.text)
    if h_ssd != h_osp:
        raise ValueError(f"SystemStructure.ssd says {h_ssd} s, OspSystemStructure.xml {h_osp} s")
    return h_ssd


def reference_parameters(speed: float, r0: float, r1: float, t_step: float = 1.0) -> dict:
    """BoostReference parameters (SI) for a step r0 -> r1 [kPa] at t_step [s] at speed [rpm]."""
    return {
        "p_ref_start": r0 * 1e3,
        "p_ref_end": r1 * 1e3,
        "p_ref_time": t_step,
        "p_ref_ramp": 0.0,
        "speed_start": speed,
        "speed_end": speed,
    }


def controller_fmu_path() -> Path:
    """The system's BoostController.fmu."""
    return system_dir() / "resources" / "BoostController.fmu"


def controller_tables() -> dict:
    """The tables the system's BoostController.fmu uses (the JSON file of its resources/
    that its ``tables`` parameter names by default)."""
    fmu = controller_fmu_path()
    md = read_model_description(str(fmu))
    name = next(v.start for v in md.modelVariables if v.name == "tables")
    with zipfile.ZipFile(fmu) as z:
        return json.loads(z.read(f"resources/{name}"))


def controller_ts() -> float:
    """The controller's sample time Ts [s] (its tables' ``Ts_s``)."""
    return float(controller_tables()["Ts_s"])


@dataclass
class SystemDescription:
    """What the .ssd says: components (name -> FMU file in resources/), connections
    (start component, connector, end component, connector), the connections with a
    linear transformation (the same tuples), the parameter values of each component
    (name -> (type, value text)) and the base step [s]."""

    components: dict
    connections: list
    transformed: list
    parameters: dict
    base_step: float


def read_ssd(text: bytes | str) -> SystemDescription:
    """Parse an SSP 1.0 SystemStructure.ssd of one flat system."""
    root = ET.fromstring(text)
    ns = _SSD_NS
    comps, params = {}, {}
    for c in root.iterfind("ssd:System/ssd:Elements/ssd:Component", ns):
        comps[c.get("name")] = Path(c.get("source")).name
        values = {}
        for p in c.iterfind(".//ssv:ParameterSet/ssv:Parameters/ssv:Parameter", ns):
            (typed,) = list(p)
            values[p.get("name")] = (typed.tag.split("}")[1], typed.get("value"))
        params[c.get("name")] = values
    conns, transformed = [], []
    for c in root.iterfind("ssd:System/ssd:Connections/ssd:Connection", ns):
        t = (
            c.get("startElement"),
            c.get("startConnector"),
            c.get("endElement"),
            c.get("endConnector"),
        )
        conns.append(t)
        if c.find("ssc:LinearTransformation", ns) is not None:
            transformed.append(t)
    step = root.find(".//osp:FixedStepAlgorithm", ns)
    return SystemDescription(comps, conns, transformed, params, float(step.get("baseStepSize")))
