"""Shared fixtures: the built FMU, extracted once per session."""

import pathlib

import pytest
from fmpy import extract, read_model_description

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU = ROOT / "target" / "fmu" / "WastegateEngine.fmu"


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
