"""The command line: errors are one clear line and a non-zero exit; a step prints JSON."""

from __future__ import annotations

import json

from validation.__main__ import main
from validation.control import PAPER_PID


def test_missing_fmu_is_one_line_and_exit_2(capsys, tmp_path):
    rc = main(
        [
            "step",
            "--speed",
            "2500",
            "--from",
            "150",
            "--to",
            "180",
            "--fmu",
            str(tmp_path / "nope.fmu"),
        ]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "FMU not found" in err[0]


def test_speed_outside_envelope(capsys, tmp_path):
    rc = main(
        [
            "step",
            "--speed",
            "9000",
            "--from",
            "150",
            "--to",
            "180",
            "--fmu",
            str(tmp_path / "nope.fmu"),
        ]
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "envelope" in err[0]


def test_step_prints_metrics_json(fmu_path, capsys, ctx):
    # ctx makes sure the design cache exists (shared with the experiment tests)
    ctx.base.fits()
    rc = main(
        [
            "step",
            "--controller",
            PAPER_PID,
            "--speed",
            "2500",
            "--from",
            "150",
            "--to",
            "180",
            "--lambda",
            "2",
            "--json",
            "--fmu",
            str(fmu_path),
        ]
    )
    out = capsys.readouterr().out.strip().splitlines()
    assert rc == 0 and len(out) == 1
    d = json.loads(out[0])
    for k in (
        "overshoot_kpa",
        "rise_time_s",
        "settling_time_s",
        "oscillations",
        "iae_kpa_s",
        "saturated",
        "gains",
    ):
        assert k in d
    assert set(d["gains"]) >= {"Kp", "Ki", "Kd", "lambda"} and d["gains"]["lambda"] == 2.0
