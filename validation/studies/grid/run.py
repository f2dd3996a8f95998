"""The grid run: its tasks on their shipment, through dask or in this process
(:func:`run_grid`), each row judged against its targets.
"""

from __future__ import annotations

import time
import warnings

from ...control import CONTROLLERS, PAPER_PID
from ...tuning.lambda_schedule import calibrate
from ...tuning.step_targets import GRID_SPEEDS, targets
from .cluster import run_on_cluster, shipment
from .tasks import run_here, tasks
from .worker import cached_design


def run_grid(
    fmu,
    tables_path,
    speeds=GRID_SPEEDS,
    controllers=CONTROLLERS,
    robust=True,
    scheduler=None,
    workers=None,
    local=False,
    design=None,
    progress=False,
):
    """Run every task; returns (rows, wall time [s]). ``local``: in this process, no dask.
    ``design``: the paper controller's :class:`~validation.tuning.design.Design` on ``fmu``
    (default: the one of the disk cache, calibrated here if it is not). ``progress``: show
    the tasks done on the terminal (dask's progress bar; a line on stderr with ``local``)."""
    t0 = time.time()
    fmu, tables_path = str(fmu), str(tables_path)
    if PAPER_PID in controllers:
        design = prepare_paper(fmu, design)
    todo = tasks(fmu, tables_path, speeds, controllers, robust)
    ship = shipment(fmu, tables_path, todo, design)
    if local:
        rows = run_here(todo, ship, progress)
    else:
        rows = run_on_cluster(todo, ship, scheduler, workers, progress)
    for r in rows:
        r["targets"] = targets(r)
        r["pass"] = all(r["targets"].values())
    return rows, time.time() - t0


def prepare_paper(fmu, design=None):
    """The paper controller's design (``design``, default :func:`cached_design`) with its fits and
    λ(N) calibration, computed here, on the client, where missing; the tasks carry it
    (:func:`shipment`)."""

    d = design or cached_design(fmu)
    d.fits()
    if not d.calibration:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            calibrate(d)
    return d
