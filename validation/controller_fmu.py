"""A BoostController.fmu for other controller tables (re-tuning for another engine FMU).

The tables are data in the FMU's ``resources/`` (the file named by the start value of
its ``tables`` parameter), so a re-tuned controller FMU is the built one with that
file replaced: no Rust build, same interface and GUID. ``python -m validation
calibrate --fmu ENGINE.fmu --controller-fmu OUT.fmu`` calibrates the tables on an
engine FMU and writes such a controller FMU.
"""
from __future__ import annotations

import json
import os
import zipfile
from pathlib import Path

from .controller import Tables
from .fmu import repo_root


def default_controller_fmu() -> Path:
    """``$BOOST_CONTROLLER_FMU`` if set, else ``<repo root>/target/fmu/BoostController.fmu``."""
    env = os.environ.get("BOOST_CONTROLLER_FMU")
    return Path(env) if env else repo_root() / "target" / "fmu" / "BoostController.fmu"


def _start_values(src: Path) -> dict:
    from fmpy import read_model_description

    md = read_model_description(str(src))
    return {v.name: v.start for v in md.modelVariables if v.causality == "parameter"}


def write_controller_fmu(tables: Tables, out: str | os.PathLike,
                         src: str | os.PathLike | None = None) -> Path:
    """Write ``out``: the controller FMU ``src`` (default :func:`default_controller_fmu`)
    with its default tables file replaced by ``tables``. Refuses tables whose sample
    time differs from the FMU's declared ``Ts`` start value (that value is part of
    the model description; change it by rebuilding with the new file in
    ``fmu-src/controller/resources/``)."""
    src = Path(src) if src else default_controller_fmu()
    if not src.is_file():
        raise FileNotFoundError(f"controller FMU not found: {src} "
                                "(cargo run --release -p build-fmu, or set BOOST_CONTROLLER_FMU)")
    tables.validate()
    starts = _start_values(src)
    name, ts = starts.get("tables"), starts.get("Ts")
    if not name or ts is None:
        raise ValueError(f"{src} is not a BoostController FMU (no tables/Ts parameters)")
    if float(ts) != float(tables.Ts_s):
        raise ValueError(f"tables Ts_s = {tables.Ts_s} s, but {src.name} declares Ts = {ts} s")
    member = f"resources/{name}"
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    data = Tables.from_dict(tables.to_dict()).to_dict()  # checks the schema, as the FMU does
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zout:
        names = zin.namelist()
        if member not in names:
            raise ValueError(f"{src} has no {member}")
        for info in zin.infolist():
            if info.filename == member:
                zout.writestr(info, json.dumps(data, indent=1) + "\n")
            else:
                zout.writestr(info, zin.read(info.filename))
    tmp.replace(out)
    return out
