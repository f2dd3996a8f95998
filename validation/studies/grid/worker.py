"""What a process that runs the grid's tasks holds: one FMU runner per thread, the
controller tables, the paper controller's designs, and the shipments it unpacked (once
each, into the dask worker's own directory).
"""

from __future__ import annotations

import tempfile
import threading
from pathlib import Path

from ...control.controller_fmu import default_controller_fmu, load_tables
from ...core.fmu import FmuRunner
from ...tuning.design import Design

CACHE: dict = {}  # per process: FMU runners (one per thread), designs, tables, shipments
_UNPACK = threading.Lock()


def thread_runner(fmu):
    """This thread's runner of ``fmu`` (a dask worker may run tasks on several threads)."""
    key = ("runner", fmu, threading.get_ident())
    r = CACHE.get(key)
    if r is None:
        r = CACHE[key] = FmuRunner(fmu)
    return r


def cached_tables(path):
    t = CACHE.get(("tables", path))
    if t is None:
        t = CACHE[("tables", path)] = load_tables(path)
    return t


def controller_fmu_beside(fmu) -> Path:
    """BoostController.fmu beside the engine FMU ``fmu`` (as build-fmu and a shipment
    put it), else :func:`~validation.control.controller_fmu.default_controller_fmu`."""
    p = Path(fmu).with_name("BoostController.fmu")
    return p if p.is_file() else default_controller_fmu()


def cached_design(fmu):
    d = CACHE.get(("design", fmu))
    if d is None:
        d = CACHE[("design", fmu)] = Design(thread_runner(fmu))
    return d


def _scratch() -> Path:
    """A folder of this process for unpacked shipments: the dask worker's own directory
    (removed with the worker), else a temporary folder removed at exit."""
    try:
        from distributed import get_worker

        return Path(get_worker().local_directory)
    except (ImportError, ValueError):  # not in a dask worker
        d = CACHE.get("scratch")
        if d is None:
            d = CACHE["scratch"] = tempfile.TemporaryDirectory(prefix="validation-grid-")
        return Path(d.name)


def unpack(ship: dict) -> tuple[str, str]:
    """(FMU path, tables key) of the shipment ``ship`` in this process, unpacked once per
    ``key`` (the threads of a worker wait for the first): the FMUs written to
    :func:`_scratch`, the tables and the paper design put in the process cache."""
    with _UNPACK:
        return CACHE.get(("shipment", ship["key"])) or _unpack_to_scratch(ship)


def _unpack_to_scratch(ship: dict) -> tuple[str, str]:
    folder = _scratch() / f"grid-{ship['key']}"
    folder.mkdir(parents=True, exist_ok=True)
    for name, data in ship["fmus"].items():
        (folder / name).write_bytes(data)
    fmu, tables = str(folder / ship["fmu"]), f"shipment:{ship['key']}"
    CACHE[("tables", tables)] = ship["tables"]
    if ship["design"] is not None:
        CACHE[("design", fmu)] = Design.from_dict(thread_runner(fmu), ship["design"])
    got = CACHE[("shipment", ship["key"])] = (fmu, tables)
    return got
