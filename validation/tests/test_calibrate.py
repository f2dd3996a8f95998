"""calibrate (beyond the paper): lambda(N) for <= 5 kPa on a 30 kPa step, verified on a step grid."""

from __future__ import annotations

import warnings

import pytest

from validation.tuning.design import Design
from validation.tuning.lambda_schedule import (
    acceptable,
    calibrate,
    choose_lambda,
    design_step,
    step_grid,
)


@pytest.fixture(scope="module")
def design(runner):
    # a private design (no cache) so that a one-speed calibration does not replace the full one
    return Design(runner, speeds=(2500.0, 4500.0), cache=False)


def test_calibrate_4500_meets_target_on_every_grid_step(design):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cal = calibrate(design, speeds=(4500.0,))
    row = cal["per_speed"][0]
    r0, r1 = row["design_step"]
    assert r1 - r0 == pytest.approx(30.0)
    assert row["design_ok"] and row["metrics"]["overshoot_kpa"] <= 5.0
    g = row["grid"]
    assert g["n"] >= 10 and g["passed"]
    assert g["worst_overshoot_kpa"] <= 5.0 and g["max_oscillations"] <= 1
    # every grid step really was run and meets the target
    assert len(g["steps"]) == len(step_grid(design.feedforward, 4500.0))
    assert all(s[2] <= 5.0 and s[4] <= 1 for s in g["steps"])
    # the controller built from the calibration uses it
    ctl = design.controller()
    assert ctl.gains_at(4500.0).lam == pytest.approx(row["lambda"])


def test_choose_lambda_is_the_smallest_passing_lambda(design):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        lam, met, tried, ok = choose_lambda(design, 2500.0)
    assert ok and acceptable(met)
    assert design_step(design.feedforward, 2500.0) == (150.0, 180.0)
    # every lambda tried below the chosen one failed the target
    assert all(not acceptable(m) for lam_tried, m in tried if lam_tried < lam - 1e-9)
