"""Unit tests of the controller pieces on synthetic plants (no FMU needed)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from validation.control.imc import Gains, GainSchedule, imc_gains
from validation.control.loop import run_step, step_metrics
from validation.control.pid import BoostPID
from validation.models.actuator import small_opening
from validation.models.feedforward import FeedforwardMap, FeedforwardWarning
from validation.models.step_model import (
    fit_step,
    identify_step_model,
    unit_step_response,
    zeta_from_overshoot,
)
from validation.studies.experiments.controller import d_filter_gain
from validation.tests.synthetic import SyntheticRunner
from validation.tuning.design import Design


@pytest.mark.parametrize("K,zeta,T", [(1.5, 0.6, 0.3), (0.8, 1.0, 0.15), (2.2, 0.35, 0.5)])
@pytest.mark.parametrize("method", ["paper", "lsq", "joint"])
def test_identification_recovers_second_order(K, zeta, T, method):
    t = np.arange(0.0, 8.0, 0.01)
    du = 12.0
    y = 150.0 + K * du * unit_step_response(t, zeta, T)
    f = fit_step(t, y, du, method=method)
    assert f.K == pytest.approx(K, rel=0.02)
    assert f.zeta == pytest.approx(zeta, rel=0.02)
    assert f.T == pytest.approx(T, rel=0.02)
    assert f.r2 > 0.999


def test_identification_on_synthetic_plant_steps():
    r = SyntheticRunner(zeta=0.55, T=0.25)
    f, tr = identify_step_model(r, 2500.0, 30.0, 40.0, t_post=8.0)
    # the synthetic plant is 2nd order around a piecewise-linear static map
    assert f.K == pytest.approx((176.5 - 162.7) / 10.0, rel=0.02)
    assert f.zeta == pytest.approx(0.55, rel=0.02)
    assert f.T == pytest.approx(0.25, rel=0.02)
    assert f.r2 > 0.999 and f.rms < 0.05


def test_zeta_from_overshoot_inverts_the_formula():
    z = 0.45
    m = math.exp(-z * math.pi / math.sqrt(1 - z * z))
    assert zeta_from_overshoot(m) == pytest.approx(z, rel=1e-9)
    assert zeta_from_overshoot(0.0) == 1.0


def test_imc_gains_eq8():
    g = imc_gains(K=1.5, zeta=0.7, T=0.2, lam=2.0)
    assert g.Kp == pytest.approx(2 * 0.2 * 0.7 / (2 * 1.5))
    assert g.Ki == pytest.approx(1 / (2 * 1.5))
    assert g.Kd == pytest.approx(0.2**2 / (2 * 1.5))


def test_gain_schedule_interpolates_over_speed():
    s = GainSchedule([(2500, 1.5, 0.7, 0.2), (4500, 1.2, 0.5, 0.15)], lam=2.0)
    a, b, mid = s(2500), s(4500), s(3500)
    assert mid.Kp == pytest.approx((a.Kp + b.Kp) / 2)
    assert mid.Ki == pytest.approx((a.Ki + b.Ki) / 2)
    assert s(1000).Kp == a.Kp and s(6000).Kd == b.Kd
    s2 = s.with_lambda(lambda n: 1.0 if n < 3000 else 4.0)
    assert s2(2500).Ki == pytest.approx(2 * a.Ki) and s2(4500).Ki == pytest.approx(b.Ki / 2)


def test_anti_windup_integrator_does_not_grow_at_saturation():
    c = BoostPID(Gains(Kp=0.5, Ki=2.0, Kd=0.0), feedforward=lambda r, n: 90.0)
    c.reset(y=150.0)
    history = []
    for _ in range(500):  # reference far above the measurement: output held at 100 %
        u = c.update(250.0, 150.0, 2500.0)
        assert u == 100.0
        history.append(c.I)
    assert max(history) - min(history) == 0.0
    # and it integrates again as soon as the error pulls the output back in range
    c.update(140.0, 150.0, 2500.0)
    assert c.I < history[-1]
    # without anti-windup the same situation winds up
    w = BoostPID(Gains(Kp=0.5, Ki=2.0, Kd=0.0), feedforward=lambda r, n: 90.0, anti_windup=False)
    for _ in range(500):
        w.update(250.0, 150.0, 2500.0)
    assert w.I > 100.0


def test_pid_output_saturated_and_derivative_on_measurement_only():
    c = BoostPID(Gains(Kp=5.0, Ki=0.0, Kd=1.0), feedforward=None)
    c.reset(y=150.0)
    assert c.update(150.0, 150.0, 2500.0) == 0.0  # clamped at 0 %
    c.update(300.0, 150.0, 2500.0)  # reference step, y constant
    assert c.last["D"] == 0.0  # beta = 0: no derivative kick
    assert c.update(300.0, 150.0, 2500.0) == 100.0  # clamped at 100 %
    c.update(300.0, 151.0, 2500.0)
    assert c.last["D"] < 0.0  # D acts on -y


def test_derivative_low_pass_corner_20_rad_s():
    assert d_filter_gain(20.0) == pytest.approx(1 / math.sqrt(2), abs=0.05)
    assert d_filter_gain(1.0) == pytest.approx(1.0, abs=0.01)
    assert d_filter_gain(200.0) < 0.15


def test_feedforward_monotone_and_warns_outside_grid():
    duties = [0, 12.5, 20, 30, 40, 60, 100]
    ff = FeedforwardMap(
        [2500, 4500],
        duties,
        [
            [146.8, 146.8, 152.7, 162.7, 176.5, 227.9, 246.3],
            [152.3, 152.3, 158.8, 169.7, 184.2, 230.5, 278.2],
        ],
    )
    p = np.linspace(147, 245, 50)
    u = [ff(x, 2500) for x in p]
    assert np.all(np.diff(u) > 0)
    assert ff(162.7, 2500) == pytest.approx(30.0)
    assert ff(146.8, 2500) == pytest.approx(12.5)
    assert ff(170, 3500) == pytest.approx(0.5 * ff(170, 2500) + 0.5 * ff(170, 4500))
    with pytest.warns(FeedforwardWarning):
        assert ff(300, 2500) == pytest.approx(100.0)
    with pytest.warns(FeedforwardWarning):
        ff(170, 6000)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ff(170, 3000)  # inside: no warning


def test_step_metrics_on_known_signal():
    t = np.arange(0, 10, 0.01)
    y = np.where(t < 1, 150.0, 180.0 - 30.0 * np.exp(-(t - 1) / 0.5) * np.cos(4 * (t - 1)))
    y[t < 1] = 150.0
    m = step_metrics(t, y, np.full_like(t, 40.0), 1.0, 150.0, 180.0)
    assert m["overshoot_kpa"] == pytest.approx(np.max(y) - 180.0)
    assert m["oscillations"] >= 2
    assert m["saturated"] is False
    assert 0.0 < m["rise_time_s"] < 0.5
    assert m["settling_time_s"] is not None and m["settling_time_s"] > m["rise_time_s"]
    # a first-order response: no overshoot, no oscillation, rise = 2.2 tau
    y1 = np.where(t < 1, 150.0, 180.0 - 30.0 * np.exp(-(t - 1) / 0.5))
    m1 = step_metrics(t, y1, np.full_like(t, 40.0), 1.0, 150.0, 180.0)
    assert m1["overshoot_kpa"] == 0.0 and m1["oscillations"] == 0
    assert m1["rise_time_s"] == pytest.approx(0.5 * math.log(9), abs=0.02)
    assert m1["settling_time_s"] == pytest.approx(0.5 * math.log(50), abs=0.02)
    assert m1["swings"] == 0


def test_swings_count_what_follows_the_overshoot():
    """One overshoot of 2 kPa that decays without crossing back: 1 excursion beyond
    1 kPa (oscillations), no swing; an undershoot of 1.5 kPa after it is one swing."""
    t = np.arange(800) * 0.01
    k = t - 1.0  # time after the step
    # 64 kPa/s up to 182 kPa at k = 0.5 s, down 4 kPa/s to 180 kPa at k = 1 s, then held
    once = np.clip(np.minimum(150.0 + 64.0 * k, 182.0 - 4.0 * (k - 0.5)), 150.0, None)
    once[k > 1.0] = 180.0
    m = step_metrics(t, once, np.full_like(t, 40.0), 1.0, 150.0, 180.0)
    assert m["overshoot_kpa"] == pytest.approx(2.0) and m["oscillations"] == 1 and m["swings"] == 0
    back = once.copy()
    back[(k > 1.2) & (k < 1.5)] = 178.5  # then 1.5 kPa below
    m = step_metrics(t, back, np.full_like(t, 40.0), 1.0, 150.0, 180.0)
    assert m["oscillations"] == 2 and m["swings"] == 1


def test_step_times_are_exact_on_the_sample_grid():
    """The last entry into +-1 kPa 1.2 s after the step reads 1.2 (not 1.2000000000000002)."""
    t = np.arange(801) * 0.01
    y = np.where(t < 2.2 - 1e-9, 150.0, 180.0)
    m = step_metrics(t, y, np.full_like(t, 40.0), 1.0, 150.0, 180.0)
    assert m["time_to_1kpa_s"] == 1.2


def test_closed_loop_on_synthetic_plant_tracks_and_lambda_orders_speed():
    r = SyntheticRunner(zeta=0.7, T=0.2)
    d = Design(r, cache=False, speeds=(2500.0, 4500.0))
    fast, _ = run_step(r, d.controller(lam=0.5), 2500.0, 150.0, 180.0, t_post=10.0)
    slow, _ = run_step(r, d.controller(lam=8.0), 2500.0, 150.0, 180.0, t_post=10.0)
    assert abs(fast["final_error_kpa"]) < 0.2
    assert slow["settling_time_s"] is None or slow["settling_time_s"] > fast["settling_time_s"]


def test_small_opening_reference_curve():
    A = 5.0
    assert small_opening(-A, A) == pytest.approx(0.0)
    assert small_opening(0.0, A) == pytest.approx(A / math.pi)
    assert small_opening(A, A) == pytest.approx(A)
    x = np.linspace(-10, 10, 401)
    xs = small_opening(x, A)
    assert np.all(np.diff(xs) >= -1e-12)
