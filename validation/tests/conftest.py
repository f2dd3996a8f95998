"""Shared fixtures: one FMU runner and one experiment context for the whole session.

Tests that need the FMU skip (with the reason) only when the FMU file is
missing; everything else is a real failure.
"""

from __future__ import annotations

import warnings

import pytest

from validation.core.fmu import FmuRunner, default_fmu_path
from validation.studies.experiments import EXPERIMENTS, Context
from validation.tuning.design import OUT_DIR


@pytest.fixture(scope="session")
def fmu_path():
    p = default_fmu_path()
    if not p.is_file():
        pytest.skip(f"FMU not built: {p} is missing (build it, or set WASTEGATE_FMU)")
    return p


@pytest.fixture(scope="session")
def runner(fmu_path):
    r = FmuRunner(fmu_path)
    yield r
    r.close()


@pytest.fixture(scope="session")
def ctx(runner):
    return Context(runner, out_dir=OUT_DIR / "test", plots=False)


@pytest.fixture(scope="session")
def experiment(ctx):
    """experiment("P10") -> the result dict (each experiment runs once per session)."""
    done = {}

    def run(pid):
        if pid not in done:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                done[pid] = EXPERIMENTS[pid](ctx)
        return done[pid]

    return run
