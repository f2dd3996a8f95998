"""The client's side of the grid on dask: the shipment (everything the tasks read, as
values; :func:`shipment`) and the tasks run on the workers of a running scheduler or of a
local cluster (:func:`run_on_cluster`).
"""

from __future__ import annotations

import hashlib
import json
import os

from ...control import PAPER_PID, TWO_DOF
from ...control.controller_fmu import load_tables
from ...core.fmu import BIG_TURBO
from .tasks import run_task
from .worker import cached_design, controller_fmu_beside, thread_runner


def _start_client(scheduler=None, workers=None):
    from dask.distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(
        n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=50
    )
    return Client(cluster), cluster


def shipment(fmu, tables_path, todo, design=None) -> dict:
    """Everything the tasks ``todo`` read, as values: the bytes of the FMU and of the
    ``big_turbo`` FMU beside it if a task runs it (:meth:`~validation.core.fmu.FmuRunner.sibling_path`),
    the controller tables, and the paper controller's design and calibration
    (``design``, default :func:`cached_design`; :meth:`~validation.tuning.design.Design.to_dict`, after
    :func:`.run.prepare_paper`). ``key``: SHA-256 of all of it (16 hex digits)."""
    runner = thread_runner(fmu)
    paths = [runner.path] + [runner.sibling_path(BIG_TURBO)] * any(
        t["case"] == BIG_TURBO for t in todo
    )  # run_task's
    fmus = {p.name: p.read_bytes() for p in paths}
    if any(t["controller"] == TWO_DOF for t in todo):
        c = controller_fmu_beside(fmu)
        fmus["BoostController.fmu"] = c.read_bytes()
    tables = load_tables(tables_path)
    runs_paper_pid = any(t["controller"] == PAPER_PID for t in todo)
    design = (design or cached_design(fmu)).to_dict() if runs_paper_pid else None
    h = hashlib.sha256()
    for name, data in sorted(fmus.items()):
        h.update(f"{name}:{len(data)}:".encode())
        h.update(data)
    h.update(json.dumps([tables, design], sort_keys=True).encode())
    return {
        "key": h.hexdigest()[:16],
        "fmu": runner.path.name,
        "fmus": fmus,
        "tables": tables,
        "design": design,
    }


def _carry(ship: dict) -> dict:
    """The shipment as the result of one task (run_grid)."""
    return ship


def run_on_cluster(todo, ship, scheduler=None, workers=None, progress=False) -> list:
    """The rows of the tasks ``todo`` (in their order), run on the dask cluster at
    ``scheduler`` (default: a local cluster of ``workers`` processes, one per core) on the
    shipment ``ship``. ``progress``: dask's progress bar."""
    client, cluster = _start_client(scheduler, workers)
    try:
        # One key holds the shipment and every task depends on it: a worker fetches it
        # once (from the scheduler's graph or a peer), and if the workers holding it die
        # dask recomputes it from the graph like any lost result.
        carried = client.submit(_carry, ship, pure=False)
        futures = client.map(run_task, todo, ship=carried, pure=False)
        if progress:
            from distributed import progress as dask_progress

            dask_progress(futures)
        return client.gather(futures)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
