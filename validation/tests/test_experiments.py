"""P1-P14 on the FMU: each test asserts what the paper reports.

The numbers asserted here are the paper's (docs/validation.md §5), not ours: a test
fails when the FMU does not reproduce the paper.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from validation.core.fmu import BIG_TURBO, NOT_OK
from validation.core.report import result, write_report
from validation.studies.experiments.run import EXPERIMENTS, run_all


def _slow(x):
    return math.inf if x is None else x


def test_fmu_starts_at_steady_state(runner):
    y0 = runner.reset(30.0, 100.0, 2500.0)
    for _ in range(100):
        runner.step(0.01)
    y1 = runner.read()
    assert abs(y1["p_ac"] - y0["p_ac"]) < 0.2  # kPa drift in 1 s
    # docs/validation.md §2.1 reference: 162.7 kPa at 2500 rpm, u_wg = 30 %
    assert y0["p_ac"] == pytest.approx(162.7, rel=0.02)


def test_p1_ramp_wg_shut_until_p0_then_opens(experiment):
    r = experiment("P1")
    assert r["passed"], r["failed_checks"]


def test_p2_small_opening_correction(experiment):
    r = experiment("P2")
    m = r["metrics"]
    assert m["x_at_xbar0"] == pytest.approx(m["A_over_pi"], abs=0.15)
    assert r["passed"], r["failed_checks"]


def test_p3_actuator_pressure_quadratic_and_continuous(experiment):
    r = experiment("P3")
    assert r["passed"], r["failed_checks"]


def test_p4_pwg_and_xwg_overshoot(experiment):
    m = experiment("P4")["metrics"]
    assert m["p_wg_overshoot_kpa"]["dynamics"] > 0.3
    assert m["x_wg_overshoot_pct"]["dynamics"] > m["x_wg_overshoot_pct"]["static"] + 0.5


def test_p5_boost_overshoot_only_with_position_dynamics(experiment):
    m = experiment("P5")["metrics"]
    for n in ("2500", "4500"):
        assert m[f"{n} dyn"]["overshoot_kpa"] > 0.3
        assert m[f"{n} static"]["overshoot_kpa"] <= 0.01 * abs(m[f"{n} static"]["step_kpa"])


def test_p6_second_order_fit_quality_and_speed_dependence(experiment):
    r = experiment("P6")
    fits = r["metrics"]["fits"]
    assert min(f["r2"] for f in fits) >= 0.98
    assert all(f["zeta"] <= 1.0 for f in fits)
    assert sum(v > 0.10 for v in r["metrics"]["relative_range"].values()) >= 2


def test_p7_imc_gains_and_lambda_2_start(experiment):
    r = experiment("P7")
    assert r["passed"], r["failed_checks"]


def test_p8_pid_implementation(experiment):
    r = experiment("P8")
    assert r["passed"], r["failed_checks"]


def test_p9_closed_loop_two_speeds(experiment):
    r = experiment("P9")
    for m in r["metrics"].values():
        assert 1.0 <= m["overshoot_kpa"] <= 8.0
        assert m["oscillations"] <= 1


def test_p10_2500rpm_steps(experiment):
    m = experiment("P10")["metrics"]
    big, small = m["2500 rpm 150->180"], m["2500 rpm 170->180"]
    assert 3.0 <= big["overshoot_kpa"] <= 7.0
    assert 1.0 <= small["overshoot_kpa"] <= 5.0
    assert big["oscillations"] <= 1 and small["oscillations"] <= 1


def test_p11_4500rpm_steps(experiment):
    m = experiment("P11")["metrics"]
    big, small = m["4500 rpm 160->180"], m["4500 rpm 170->180"]
    assert 3.0 <= big["overshoot_kpa"] <= 7.0
    assert 1.0 <= small["overshoot_kpa"] <= 5.0
    assert big["oscillations"] <= 1 and small["oscillations"] <= 1


def test_p12_feedforward_error_slower_but_removed(experiment):
    m = experiment("P12")["metrics"]
    exact, low, high = m["ff error +0 %"], m["ff error -13 %"], m["ff error +13 %"]
    # the map 13 % high at 180 kPa: slower settling and more overshoot
    assert _slow(high["settling_time_s"]) >= 1.2 * _slow(exact["settling_time_s"])
    assert high["overshoot_kpa"] >= exact["overshoot_kpa"] + 1.0
    # a 13 % low map reaches the band later than the exact one
    assert _slow(low["time_to_band_s"]) > _slow(exact["time_to_band_s"])
    # and the integrator removes the error either way
    assert abs(low["final_error_kpa"]) < 0.5 and abs(high["final_error_kpa"]) < 0.5


def test_p13_big_turbo(experiment):
    m = experiment("P13")["metrics"]
    assert m["t63_ratio"] >= 1.5
    assert m["lambda_big"] < m["lambda_base"]
    assert m["big_small_lambda"]["overshoot_kpa"] <= 5.0
    assert _slow(m["big_small_lambda"]["rise_time_s"]) <= _slow(
        m["big_nominal_lambda"]["rise_time_s"]
    )


def test_lin_linearised_fmu_matches_map_and_step_fit(experiment):
    r = experiment("LIN")
    assert r["passed"], r["failed_checks"]
    for speed, m in r["metrics"].items():
        assert m["jacobian"].startswith("directional derivatives"), speed
        # the eq. 7 reduction of the linear model and the step fit (P6) agree on T
        assert m["eq7_linear"]["T"] == pytest.approx(m["eq7_step_fit"]["T"], rel=0.15), speed
        for key in ("imc_linear", "imc_step_fit"):
            assert m[key]["Kp"] > 0 and m[key]["Ki"] > 0, (speed, key)


def test_p14_lambda_too_small_too_large(experiment):
    m = experiment("P14")["metrics"]
    small, mid, large = m["0.5"], m["2"], m["8"]
    assert (
        small["oscillations"] > mid["oscillations"]
        or small["overshoot_kpa"] > mid["overshoot_kpa"] + 0.5
    )
    assert _slow(large["settling_time_s"]) > _slow(mid["settling_time_s"])
    assert m["0.07"]["oscillations"] >= 3  # well below T/2 the loop oscillates


def test_report_written(experiment, ctx, tmp_path):
    res = {pid: experiment(pid) for pid in ("P3", "P10")}
    md, js = write_report(res, tmp_path, {"FMU": str(ctx.runner.path)})
    d = json.loads(js.read_text())
    assert set(d) >= {"P3", "P10"} and isinstance(d["P10"]["passed"], bool)
    assert "| P10 |" in md.read_text()
    assert np.isfinite(d["P10"]["metrics"]["2500 rpm 150->180"]["overshoot_kpa"])


def test_feedforward_map_from_stationary_fmu_runs(ctx):
    """u_ff inverts the FMU's steady map (docs/validation.md §2.1: 2500 rpm 30 % -> 162.7 kPa,
    44 % -> 183.6 kPa; 4500 rpm 30 % -> 169.7 kPa), and 1500 rpm has no authority."""
    ff = ctx.base.feedforward
    assert ff(162.7, 2500.0) == pytest.approx(30.0, abs=0.5)
    assert ff(183.6, 2500.0) == pytest.approx(44.0, abs=0.5)
    assert ff(169.7, 4500.0) == pytest.approx(30.0, abs=0.5)
    assert ff.authority(1500.0) < 1.0 and ff.authority(2500.0) > 50.0
    p = np.linspace(*ff.boost_range(3500.0), 30)
    assert np.all(np.diff([ff(x, 3500.0, warn=False) for x in p]) >= 0)


def test_runner_state_cache_restores_parameters_and_inputs(runner):
    """reset() restores cached FMUstates: a run after one with other parameters and
    inputs, and one of the big_turbo FMU (``runner.sibling``), is the first run again."""

    def settle(r, params):
        y0 = r.reset(30.0, 100.0, 3500.0, params)["p_ac"]
        for _ in range(100):
            r.step(0.01)
        return y0, r.read()["p_ac"]

    a = settle(runner, {})
    b = settle(runner.sibling(BIG_TURBO), {})
    runner.set_inputs(u_wg=80.0)
    settle(runner, {"position_dynamics": False})
    c = settle(runner, {})
    assert abs(a[0] - b[0]) > 3.0  # the two FMUs differ
    assert c == pytest.approx(a, abs=1e-6)


def test_an_fmu_call_not_ok_fails_the_experiment(monkeypatch):
    """run_all fails an experiment during which an FMU logged a status other than OK (the
    layer returns the worst status a call logged: a strict importer stops there), and
    passes the same experiment when every call returned OK."""

    def quiet(ctx):
        return result("X", "", "", "ran", {"ran": True}, {}, None)

    def warned(ctx):
        NOT_OK.append(("validation-test", 1, "logStatusWarning", "not quite right"))
        return quiet(ctx)

    monkeypatch.setitem(EXPERIMENTS, "X", quiet)
    assert run_all(None, ["X"], progress=None)["X"]["passed"]
    monkeypatch.setitem(EXPERIMENTS, "X", warned)
    r = run_all(None, ["X"], progress=None)["X"]
    assert not r["passed"] and "returned status 1" in r["ours"], r["ours"]
    assert r["fmu_calls_not_ok"] == [["validation-test", 1, "logStatusWarning", "not quite right"]]
    NOT_OK.pop()


def test_the_runner_calls_return_ok_on_the_standard_transient(runner):
    """The engine through the validation's runner: 20 s of the standard transient (u_wg
    30/60 %, WOT, 2500 rpm), every call OK (the envelope's limits hold it)."""
    before = len(NOT_OK)
    runner.reset(30.0, 100.0, 2500.0)
    for k in range(2000):
        runner.set_inputs(u_wg=30.0 if (k // 200) % 2 == 0 else 60.0)
        runner.step(0.01)
    assert NOT_OK[before:] == []
