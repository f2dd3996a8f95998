"""The two-degree-of-freedom controller (BoostController.fmu driven by
validation.control.controller_fmu) in the closed loop on the engine FMU: feedforward accuracy,
the grid's targets on a subset, the tuning, noise and the clamp. (The per-sample
algorithm is tested against hand values in fmu-src/controller, the FMU's interface in
tests/python/test_controller_fmu.py.)"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from validation.__main__ import main
from validation.control import TWO_DOF
from validation.control.controller_fmu import DEFAULT_TABLES, TwoDofController
from validation.control.loop import run_step
from validation.core.fmu import BIG_TURBO
from validation.models.actuator import Actuator
from validation.studies import grid
from validation.studies.grid import run_grid, summary, summary_markdown
from validation.tuning.design import Design
from validation.tuning.step_targets import (
    NOISE_CASES,
    NOMINAL_T1_S,
    ROBUST_STEPS,
    SPOOL_LIMITED_BELOW,
    full_effort_time,
    grid_steps,
    noise_limits,
    targets,
)
from validation.tuning.tables_calibration import (
    ff_errors,
    ff_row,
    noise_refs,
    noise_score,
    seat_duty,
    single_speed_tables,
    tune_speed,
)

# -- on the FMU ---------------------------------------------------------------


def test_feedforward_accurate_to_half_a_kpa_between_rows(runner):
    c = TwoDofController()
    for n in (2031.25, 2140.0, 2210.0, 2400.0, 2625.0, 3125.0, 4375.0, 5375.0):
        lo, hi = c.boost_range(n)
        refs = [
            r
            for r in (lo + 2, 150.0, 165.0, 180.0, 195.0, 200.0)
            if lo + 1 <= r <= min(hi - 3, 200)
        ]
        err = ff_errors(runner, c, n, refs=refs)
        assert max(abs(err)) <= 0.5, (n, err)


SUBSET = (2000.0, 2250.0, 2500.0, 3500.0, 5500.0)


def _row(fmu_path, case, speed, r0, r1, tables=DEFAULT_TABLES):
    """One grid task of the shipped tables' controller (or of ``tables``), run in this
    process."""
    return grid.run_task(
        dict(
            fmu=str(fmu_path),
            tables=str(tables),
            controller=TWO_DOF,
            case=case,
            speed=speed,
            r0=r0,
            r1=r1,
        )
    )


@pytest.fixture(scope="module")
def subset_rows(fmu_path):
    """Nominal grid at SUBSET, ff +-10 % and noise at 3500 rpm, in this process (~20 s)."""
    c = TwoDofController()
    rows = []
    for n in SUBSET:
        steps = grid_steps(c, n)
        if n not in (2000.0, 2500.0):  # every other step at the fast speeds (time budget)
            steps = steps[::2]
        for a, b in steps:
            rows.append(
                grid.run_task(
                    dict(
                        fmu=str(fmu_path),
                        tables=str(DEFAULT_TABLES),
                        controller=TWO_DOF,
                        case="nominal",
                        speed=n,
                        r0=a,
                        r1=b,
                    )
                )
            )
    for case in ("ff+10%", "ff-10%", "noise"):
        for a, b in ROBUST_STEPS[:2]:
            rows.append(
                grid.run_task(
                    dict(
                        fmu=str(fmu_path),
                        tables=str(DEFAULT_TABLES),
                        controller=TWO_DOF,
                        case=case,
                        speed=3500.0,
                        r0=a,
                        r1=b,
                    )
                )
            )
    for r in rows:
        r["targets"] = targets(r)
    return rows


@pytest.mark.parametrize("speed", SUBSET)
def test_nominal_targets(subset_rows, speed):
    rows = [r for r in subset_rows if r["speed"] == speed and r["case"] == "nominal"]
    assert len(rows) >= 4
    bad = [
        (r["r0"], r["r1"], {k: v for k, v in r["targets"].items() if not v})
        for r in rows
        if not all(r["targets"].values())
    ]
    assert not bad, bad


def test_big_turbo_tuned_on_baseline(fmu_path):
    """Tuned on baseline, run on big_turbo (4x the turbo inertia): the valve sits on its
    seat through the slow spool-up; the integrator does not charge (it did, to 9.3 kPa
    of overshoot and two swings, before the seat-duty rule)."""
    for n, a, b in ((3000.0, 170.0, 200.0), (3000.0, 200.0, 170.0), (4500.0, 170.0, 200.0)):
        r = _row(fmu_path, "big_turbo", n, a, b)
        assert all(targets(r).values()), r
        assert abs(r["error_at_5s_kpa"]) <= 0.2, r


def test_robust_ff_error_and_noise_at_3500(subset_rows):
    """The feedforward +-10 % and noisy steps at 3500 rpm meet their targets (the
    feedforward 10 % low, 170 -> 200 kPa, took 1.75 s before the stalled-boost rule)."""
    rows = [r for r in subset_rows if r["case"] in ("ff+10%", "ff-10%", "noise")]
    assert len(rows) == 6
    for r in rows:
        assert all(r["targets"].values()), r
        if r["case"] == "noise":
            assert 0.0 < r["u_std_pct"] < 0.75, r


def test_stalled_boost_integrates_the_feedforward_error_out(fmu_path):
    """The feedforward 10 % low, 170 -> 200 kPa at 2500 and 3500 rpm: the boost stalls
    7.5-8 kPa short when the freeze ends; the stalled-boost rule brings it within +-1 kPa
    by 1.5 s (the clipped integrator alone: 1.56 s and 1.75 s)."""
    for n in (2500.0, 3500.0):
        r = _row(fmu_path, "ff-10%", n, 170.0, 200.0)
        assert all(targets(r).values()) and r["swings"] == 0, r


def test_approach_cap_stops_a_wrong_map_running_on(fmu_path, tmp_path):
    """The feedforward 10 % high, 170 -> 200 kPa at 2500 rpm: the boost reaches the
    reference still rising at about 40 kPa/s; the approach cap (the command at the seat
    duty while the boost would pass the target within approach_horizon_s) opens the valve
    in time: within the targets. The same tables without the cap (horizon 0) run on to
    7.3 kPa of overshoot, within +-1 kPa after 1.8 s."""
    r = _row(fmu_path, "ff+10%", 2500.0, 170.0, 200.0)
    assert all(targets(r).values()) and r["swings"] == 0, r
    assert r["overshoot_kpa"] <= 4.0 and r["time_to_1kpa_s"] <= 1.4, r
    tables = json.loads(DEFAULT_TABLES.read_text())
    assert tables["approach_horizon_s"] > 0.0
    tables["approach_horizon_s"] = 0.0
    uncapped = tmp_path / "uncapped.json"
    uncapped.write_text(json.dumps(tables))
    r0 = _row(fmu_path, "ff+10%", 2500.0, 170.0, 200.0, tables=uncapped)
    assert r0["overshoot_kpa"] > 6.0 and r0["time_to_1kpa_s"] > 1.5, r0


def test_grid_through_dask_one_speed(fmu_path, tmp_path):
    rows, wall = run_grid(
        fmu_path, DEFAULT_TABLES, speeds=(4000.0,), controllers=(TWO_DOF,), robust=False, workers=1
    )
    s = summary(rows)["per_speed"][TWO_DOF][4000.0]
    assert s["steps"] == len(rows) >= 10 and s["passed"] == s["steps"]
    assert s["worst_time_to_1kpa_s"] <= 1.2 and s["worst_overshoot_kpa"] <= 1.5


def test_step_below_2000_rpm_says_no_authority(capsys, fmu_path):
    rc = main(["step", "--speed", "1800", "--from", "150", "--to", "160", "--fmu", str(fmu_path)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "no boost control authority" in err[0]


def test_step_new_prints_the_new_fields(capsys, fmu_path):
    rc = main(
        [
            "step",
            "--speed",
            "3500",
            "--from",
            "160",
            "--to",
            "190",
            "--json",
            "--fmu",
            str(fmu_path),
        ]
    )
    d = json.loads(capsys.readouterr().out.strip())
    assert rc == 0 and d["controller"] == TWO_DOF
    assert (
        d["time_to_1kpa_s"] <= 1.2
        and abs(d["error_at_5s_kpa"]) <= 0.2
        and d["overshoot_kpa"] <= 1.5
    )


# -- the seat duties (validation.tuning.tables_calibration) -------------------------------------------


def _actuator(kappa: float):
    return Actuator(
        u_min=10.0,
        u_max=90.0,
        kappa=kappa,
        k_wg=0.1,
        p0_ref=130.0,
        p0_slope=0.0,
        n_p0_lo=2500.0,
        n_p0_hi=4500.0,
        amp_a=1.0,
        beta_wg=3.0,
        t_wg=0.25,
    )


def test_seat_duty_by_hand():
    """p_seat = p0 - A/k = 130 - 1/0.1 = 120 kPa; at p_ac = 160, p_bc = 100 kPa eq. 4 needs
    the shape value (160 - 120)/(160 - 100) = 2/3: s = 2/3 for kappa = 0 (u = 63.33 %),
    1.5 s - 0.5 s^2 = 2/3, s = (3 - sqrt(9 - 16/3))/2 for kappa = 0.5."""
    assert seat_duty(_actuator(0.0), 160.0, 100.0, 3000.0) == pytest.approx(10.0 + 80.0 * 2 / 3)
    s = (3.0 - math.sqrt(9.0 - 16.0 / 3.0)) / 2.0
    assert seat_duty(_actuator(0.5), 160.0, 100.0, 3000.0) == pytest.approx(10.0 + 80.0 * s)
    assert seat_duty(_actuator(0.5), 119.0, 100.0, 3000.0) == 0.0  # shut at any duty
    assert seat_duty(_actuator(0.5), 160.0, 125.0, 3000.0) == 100.0  # no duty shuts it


def test_seat_duty_is_where_the_static_position_reaches_zero():
    """Invariant with the actuator chain (eqs. 4, 1, 2-3): x_s = 0 at the seat duty and
    > 0 just below it."""
    act = _actuator(0.5)
    for p_ac, p_bc in ((150.0, 98.0), (180.0, 95.0), (240.0, 90.0)):
        u = seat_duty(act, p_ac, p_bc, 3000.0)
        assert act.static(u + 1e-6, p_ac, p_bc, 3000.0) == pytest.approx(0.0, abs=1e-6)
        assert act.static(u - 0.5, p_ac, p_bc, 3000.0) > 0.0


def test_seat_rows_meet_the_feedforward_at_p_high(runner):
    """On the FMU (both turbos, one actuator): the seat duty rises with the boost and at
    p_high equals FF(p_high), the duty at which the steady valve is shut, within the
    feedforward's 0.5 % duty grid."""
    big = runner.sibling(BIG_TURBO)
    for plant, n in (
        (runner, 2000.0),
        (runner, 3000.0),
        (runner, 5500.0),
        (big, 2500.0),
        (big, 4000.0),
    ):
        lo, hi, u, shut = ff_row(plant, n)
        assert np.all(np.diff(shut) > 0.0), (n, shut)
        assert abs(shut[-1] - u[-1]) <= 0.5, (n, shut[-1], u[-1])
        assert all(s >= f - 0.5 for s, f in zip(shut, u))  # never below the steady duty
    # big_turbo at 2000 rpm tops out at 123 kPa, below p0 - A/k: no authority, the
    # valve is shut at any duty (row of zeros)
    lo, hi, u, shut = ff_row(big, 2000.0)
    assert lo == hi and shut == [0.0] * len(shut)


def test_tune_speed_reproduces_the_shipped_choice(runner):
    """tune_speed at 4000 rpm on candidates around the shipped choice: it picks the
    shipped (lambda, tau_ref, g), which meets the nominal, noise and robustness targets on
    its steps (the larger lambda, quieter, misses one); at 2500 rpm the shipped lambda is
    larger (the noise target: the engine's gain is small there) and the integral factor > 1."""
    shipped = TwoDofController().tables["schedule"]
    j = shipped["speeds_rpm"].index(4000.0)
    fit = Design(runner).fit(4000.0)
    base = TwoDofController().tables
    lam, tau, g, summ = tune_speed(
        runner,
        base,
        fit,
        big_turbo=runner.sibling(BIG_TURBO),
        lambdas=(0.5, 0.6),
        taus=(0.12,),
        gains=(1.0, 2.0),
    )
    assert (lam, tau, g) == (
        shipped["lambda_s"][j],
        shipped["tau_ref_s"][j],
        shipped["integral_factor"][j],
    )
    assert summ["feasible"] and summ["quiet"] and summ["worst_time_to_1kpa_s"] <= 1.2
    assert summ["u_std_pct"] <= 0.75 * 0.9 and summ["u_std_1kpa_pct"] <= 1.5 * 0.9
    # 170 -> 200 and 200 -> 170 (150 kPa is below the reachable range at 4000 rpm) with
    # the feedforward +-10 %, and both on the big turbo
    assert summ["robust_misses"] == 0 and summ["robust_cases"] == 6
    k = shipped["speeds_rpm"].index(2500.0)
    assert shipped["lambda_s"][k] > shipped["lambda_s"][j] and shipped["integral_factor"][k] > 1.0


def test_noise_rows_meet_the_limits(fmu_path):
    """The steady noise rows of the grid at 2000, 2500 and 4500 rpm (both noise levels)."""
    c = TwoDofController()
    for n in (2000.0, 2500.0, 4500.0):
        for case in NOISE_CASES:
            p = noise_refs(c, n)[1]
            r = _row(fmu_path, case, n, p, p)
            assert all(targets(r).values()), r
            assert r["u_std_pct"] > 0.0 and r["p_ac_std_kpa"] > 0.0


def test_noise_limits():
    assert noise_limits(2500.0) == (0.75, 0.5) and noise_limits(2250.0) == (2.0, 0.5)
    assert noise_limits(4000.0, 1.0) == (1.5, 1.0) and noise_limits(2000.0, 1.0) == (1.5, 1.0)


def test_noise_score_sets_lambda_at_2000_rpm(runner):
    """At 2000 rpm the sigma = 1 kPa limit (1.5 %) sets lambda: with 2.5 s the duty cycle's
    deviation is above the tuning's 90 % of it (1.43 % measured), with the shipped 3 s
    within (1.19 %); at sigma = 0.5 kPa both are within 0.75 %, half of it (the loop is
    linear in the noise)."""
    base = TwoDofController().tables
    s = base["schedule"]
    j = s["speeds_rpm"].index(2000.0)
    assert s["lambda_s"][j] == 3.0
    fit = Design(runner).fit(2000.0)
    got = {}
    for lam in (2.5, 3.0):
        ctl = TwoDofController(
            single_speed_tables(base, fit, lam, s["tau_ref_s"][j], s["integral_factor"][j])
        )
        got[lam] = noise_score(runner, lambda: ctl, 2000.0)
    quiet, u05, p05, u1 = got[2.5]
    assert not quiet and 0.9 * 1.5 < u1 < 1.6 and u05 < 0.75, got
    quiet, u05, p05, u1 = got[3.0]
    assert quiet and u1 <= 0.9 * 1.5 and u05 <= 0.9 * 0.75 and p05 <= 0.5, got
    assert u1 == pytest.approx(2.0 * u05, rel=0.05)


def test_robustness_per_speed_summary():
    """grid.summary's feedforward +-10 % rows per speed: the worst overshoot and time of
    each case (None, never within +-1 kPa, counts as the worst) and the passes, and
    summary_markdown's table of them."""

    def row(case, speed, os_, t1):
        return {
            "controller": TWO_DOF,
            "case": case,
            "speed": speed,
            "r0": 170.0,
            "r1": 200.0,
            "overshoot_kpa": os_,
            "time_to_1kpa_s": t1,
            "oscillations": 0,
            "swings": 0,
            "error_at_5s_kpa": 0.0,
            "pass": t1 is not None and t1 <= 1.5 and os_ <= 5.0,
        }

    rows = [
        row("ff+10%", 2500.0, 3.0, 1.2),
        row("ff+10%", 2500.0, 6.0, 1.4),
        row("ff-10%", 2500.0, 1.0, None),
        row("ff-10%", 3000.0, 0.5, 1.1),
        row("ff+10%", 3000.0, 2.0, 1.3),
        row("nominal", 3000.0, 0.1, 0.5),
    ]
    s = summary(rows)["robust_per_speed"][TWO_DOF]
    assert s[2500.0]["ff+10%"] == {
        "steps": 2,
        "worst_overshoot_kpa": 6.0,
        "worst_time_to_1kpa_s": 1.4,
        "passed": 1,
    }
    assert s[2500.0]["ff-10%"]["worst_time_to_1kpa_s"] == math.inf
    assert s[3000.0]["ff-10%"]["passed"] == 1 and list(s) == [2500.0, 3000.0]
    lines = summary_markdown(summary(rows))
    assert "| 2500 | 6.00 | 1.40 | 1.00 | never | 1/3 |" in lines
    assert "| 3000 | 2.00 | 1.30 | 0.50 | 1.10 | 2/2 |" in lines


@pytest.mark.parametrize("speed", (2100.0, 2500.0, 4000.0))
def test_tracking_up_to_half_a_kpa_below_the_reachable_maximum(runner, speed):
    """A step to the reachable maximum - 0.5 kPa is tracked to +-1 kPa, without clamping,
    by the full-effort time + 0.5 s where the turbo limits the rise (as the grid judges the
    spool-limited speeds), else in 1.2 s."""
    c = TwoDofController()
    lo, hi = c.boost_range(speed)
    r0, r1 = max(lo + 1.0, hi - 20.0), hi - 0.5
    assert c.clamp_ref(r1, speed) == pytest.approx(r1)
    met, tr = run_step(runner, TwoDofController(), speed, r0, r1)
    assert met["final_error_kpa"] == pytest.approx(0.0, abs=1.0)
    assert met["time_to_1kpa_s"] is not None
    fe = full_effort_time(runner, speed, r0, r1, float(tr["u_wg"][0]))
    # near the top the turbo limits every speed: 1.2 s, or the full-effort time + 0.5 s
    # where that is longer (2500 rpm: 1.82 s with the wastegate shut from the step on)
    limit = fe + 0.5 if speed < SPOOL_LIMITED_BELOW else max(NOMINAL_T1_S, fe + 0.5)
    assert met["time_to_1kpa_s"] <= limit, (met, fe)


def test_step_reports_the_clamp(capsys, fmu_path):
    """Beyond the reachable maximum the step command says by how much it clamped, in its
    JSON and, without --json, as a warning line; inside it, nothing."""

    def step(to: str, *flags: str) -> int:
        """``validation step`` at 2100 rpm from 150 kPa to ``to``."""
        args = ["step", "--speed", "2100", "--from", "150", "--to", to, *flags]
        return main([*args, "--fmu", str(fmu_path)])

    hi = TwoDofController().boost_range(2100.0)[1]
    rc = step(f"{hi + 2.0:.3f}", "--json")
    d = json.loads(capsys.readouterr().out.strip())
    assert rc == 0 and d["reference_clamped_by_kpa"][0] == 0.0
    assert d["reference_clamped_by_kpa"][1] == pytest.approx(2.5, abs=1e-3)
    assert any("clamped by +2.5 kPa" in w for w in d["warnings"]), d["warnings"]
    rc = step(f"{hi + 2.0:.3f}")
    err = capsys.readouterr().err
    assert rc == 0 and "warning:" in err and "clamped by +2.5 kPa" in err
    rc = step("174.5", "--json")
    d = json.loads(capsys.readouterr().out.strip())
    assert d["reference_clamped_by_kpa"] == [0.0, 0.0] and d["warnings"] == []
    assert abs(d["final_error_kpa"]) <= 1.0
