"""For every test of the repository (tests/python and validation/tests): tests write only
into temporary folders, so the validation's output folder (validation/out: plots, report,
the designs' cache) is a temporary one, for this process and the commands it starts
(``VALIDATION_OUT``, read by validation.tuning.design). Set before any test module
imports the validation."""

import os
import shutil
import tempfile

_OUT = tempfile.mkdtemp(prefix="validation-out-")
os.environ["VALIDATION_OUT"] = _OUT


def pytest_unconfigure(config):
    shutil.rmtree(_OUT, ignore_errors=True)
