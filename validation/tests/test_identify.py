"""Actuator identification (validation.models.identify) on synthetic data with a known answer.

The data sets come from the FMU with the true actuator of ``synth.TRUE_ACTUATOR``
(validation.models.synth), at two sensor-noise levels; the tool must recover every
parameter within 3 % (β and T within 5 %), and the FMU loaded with the
identified JSON must reproduce the true step responses within 1 kPa of boost. Ramps
faster than quasi-static are refused without steps and fitted with them (the limits
printed with the digits that tell value and limit apart).
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from validation.__main__ import main
from validation.core.fmu import FmuRunner
from validation.models.actuator import (
    Actuator,
    actuator_pressure,
    position_response,
    shape,
    small_opening,
)
from validation.models.identify.data import STEP_COLUMNS, DataError, Measurement, load
from validation.models.identify.dynamics import DynFit, fit_dynamics, fit_dynamics_boost
from validation.models.identify.eq4 import fit_eq4
from validation.models.identify.limits import SMOOTH_LAG
from validation.models.identify.rates import (
    P_RATE_QS,
    X_RATE_QS,
    RampRate,
    check_ramp_rate,
    lag_model_limit,
    lag_notes,
)
from validation.models.identify.run import repo_baseline, run
from validation.models.identify.stats import distinct, window_mean
from validation.models.synth import (
    TRUE_ACTUATOR,
    fmu_with_params,
    generate,
    oscillating_position,
    ramp_schedule,
    resources_json,
    run_segment,
    step_schedule,
)

NOISE_LEVELS = (0.5, 1.0)
TOL = {k: 0.03 for k in TRUE_ACTUATOR} | {"beta_wg": 0.05, "t_wg": 0.05}


# ---------------------------------------------------------------- the equations
def test_eq4_shape_ends_and_hand_value():
    u_min, u_max, kap = 10.0, 92.0, 0.4
    assert shape(5.0, u_min, u_max, kap) == 0.0 and shape(95.0, u_min, u_max, kap) == 1.0
    assert (
        abs(shape(u_min, u_min, u_max, kap)) < 1e-15
        and abs(shape(u_max, u_min, u_max, kap) - 1) < 1e-15
    )
    # s = 0.5: (1 + 0.4)·0.5 - 0.4·0.25 = 0.6; p_wg = 200 + (100 - 200)·0.6 = 140 kPa
    assert abs(actuator_pressure(51.0, 200.0, 100.0, u_min, u_max, kap) - 140.0) < 1e-12


def test_small_opening_is_the_mean_of_the_saturated_oscillation():
    amp = 4.0
    assert small_opening(-5.0, amp) == 0.0 and abs(small_opening(0.0, amp) - amp / np.pi) < 1e-12
    assert small_opening(6.0, amp) == 6.0
    t = np.arange(0.0, 0.2, 0.01)
    for x in (-3.0, -1.0, 0.0, 1.5, 3.9):
        avg = oscillating_position(t, np.full(len(t), x), amp, 83.3, 0.7)
        assert np.allclose(avg, small_opening(x, amp), atol=1e-3), x


def test_position_response_overshoot_and_peak_time():
    beta, tc, h = 2.5, 0.3, 1e-3
    y = position_response(np.r_[0.0, np.ones(5000)], beta, tc, h)
    k = int(np.argmax(y))
    assert abs(y[k] - 1 - (beta - 1) * np.exp(-beta / (beta - 1))) < 1e-4
    assert abs((k - 1) * h - tc * beta / (beta - 1)) < 2e-3
    assert y[0] == 0.0 and abs(y[-1] - 1.0) < 1e-5  # at 16.7 T the tail is ~ t·exp(-t/T)


def test_python_chain_matches_the_fmu(fmu_path, tmp_path):
    """The generator's averaged position is the FMU's x_wg: on slow ramps within
    0.15 %-points (the valve's lag before vs after the seat saturation), on steps
    within 0.35 (the cycle average across the kink of a step)."""
    params = dict(resources_json(fmu_path), **TRUE_ACTUATOR)
    r = FmuRunner(fmu_with_params(fmu_path, params, tmp_path / "t.fmu"))
    act = Actuator.from_json(params)
    try:
        s = run_segment(r, act, 4.0, 4500.0, ramp_schedule(2.0, 100.0), 104.0, 0.01, 0.3)
        assert np.max(np.abs(s.x_meas - s.trace["x_wg"])) < 0.15
        assert s.trace["x_wg"].max() > 40 and s.trace["x_wg"].min() == 0.0
        s = run_segment(r, act, 4.0, 3500.0, step_schedule(), 15.0, 0.01, 0.3)
        assert np.max(np.abs(s.x_meas - s.trace["x_wg"])) < 0.35
    finally:
        r.close()


def test_eq4_fit_recovers_exact_data():
    u = np.linspace(100, 0, 2001)
    p_ac = 150 + 0.5 * (100 - u)
    p_bc = np.full(len(u), 99.0)
    p_wg = actuator_pressure(u, p_ac, p_bc, 12.0, 90.0, -0.3)
    f = fit_eq4(u, p_ac, p_bc, p_wg)
    assert abs(f.u_min - 12.0) < 1e-6 and abs(f.u_max - 90.0) < 1e-6 and abs(f.kappa + 0.3) < 1e-6
    assert f.stats["rms"] < 1e-6


# ------------------------------------------------------- recovery on synthetic data
@pytest.fixture(scope="module")
def identify_at(fmu_path, tmp_path_factory):
    """identify_at(level) -> the data set at that noise level and what the tool made of it
    (each level generated and identified once per module)."""
    done: dict = {}

    def get(level: float) -> dict:
        if level in done:
            return done[level]
        d = tmp_path_factory.mktemp(f"noise{level:g}")
        paths = generate(fmu_path, d, noise=level, seed=12)
        out = d / "params.json"
        if level == 1.0:  # through the command line, with plots
            rc = main(
                [
                    "identify",
                    "--ramps",
                    str(paths["ramps"]),
                    "--steps",
                    str(paths["steps"]),
                    "--out",
                    str(out),
                    "--plot",
                    str(d / "plots"),
                    "--fmu",
                    str(fmu_path),
                ]
            )
            assert rc == 0
            assert sorted(p.name for p in (d / "plots").iterdir()) == [
                "fig5_static_position.png",
                "fig6_actuator_pressure.png",
                "fig7_small_opening.png",
                "fig9_position_steps.png",
            ]
            r = None
        else:
            r = run([str(paths["ramps"])], [str(paths["steps"])], out)
        done[level] = {
            "dir": d,
            "paths": paths,
            "params": json.loads(out.read_text()),
            "result": r,
            "report": out.with_suffix(".report.txt").read_text(),
            "noise": level,
        }
        return done[level]

    return get


@pytest.fixture(params=NOISE_LEVELS, ids=lambda n: f"noise{n:g}")
def identified(request, identify_at):
    return identify_at(request.param)


def test_recovers_every_parameter(identified):
    p = identified["params"]
    errors = {k: (p[k] - v) / v for k, v in TRUE_ACTUATOR.items()}
    bad = {k: f"{100 * e:+.2f} %" for k, e in errors.items() if abs(e) > TOL[k]}
    assert not bad, bad
    # the rest of the set is the starting set, untouched
    base = json.loads((identified["dir"] / "true_params.json").read_text())
    assert {k for k in p if p[k] != base[k]} <= set(TRUE_ACTUATOR)
    assert set(p) == set(base)


def test_ramps_alone_give_the_static_parameters(identify_at, tmp_path):
    """Without steps: eqs. 1-4 from the ramps (static fit, the ramp's lead/lag left
    as a bias), β and T kept from the starting set."""
    data = identify_at(1.0)
    r = run([str(data["paths"]["ramps"])], [], tmp_path / "ramps_only.json")
    assert "beta_wg" not in r.identified and not r.static.dynamic
    static_keys = [k for k in TRUE_ACTUATOR if k not in ("beta_wg", "t_wg")]
    bad = {k: r.params[k] for k in static_keys if abs(r.params[k] / TRUE_ACTUATOR[k] - 1) > TOL[k]}
    assert not bad, bad
    base = json.loads((data["dir"] / "true_params.json").read_text())
    assert (
        r.params["beta_wg"] != base["beta_wg"]
    )  # the starting set's value (baseline), not the truth
    assert "eq. 6  not identified" in (tmp_path / "ramps_only.report.txt").read_text()


def test_report_has_fit_quality_per_submodel(identified):
    text = identified["report"]
    for part in ("eq. 4", "eqs. 1-3", "eqs. 2-3  near closing", "eq. 6", "RMS", "R²"):
        assert part in text, part
    fit = json.loads((identified["dir"] / "params.fit.json").read_text())
    assert set(fit["estimates"]) == set(TRUE_ACTUATOR) and len(fit["per_speed"]) == 5
    assert fit["eq1_3_with_eq6"] and {"eq4_p_wg_kPa", "eq6_x_wg_pct"} <= set(fit["fit"])
    for k, e in fit["estimates"].items():
        assert e["value"] == identified["params"][k] and 0 < e["ci95"] < 0.03 * abs(e["value"]), k
    if identified["result"] is not None:
        r = identified["result"]
        assert r.eq4.stats["r2"] > 0.99 and r.static.stats["r2"] > 0.99 and r.dyn.stats["r2"] > 0.99
        # the residual is the sensor noise: RMS of x_wg near 0.3 %-points times the level
        assert abs(r.static.stats["rms"] / (0.3 * identified["noise"]) - 1) < 0.2
        lo, hi = r.eq4.u_min - r.eq4.ci["u_min"], r.eq4.u_min + r.eq4.ci["u_min"]
        assert hi - lo < 0.2  # a tight interval (its width is checked, not its coverage)


def test_identified_fmu_reproduces_the_steps(identified, fmu_path, tmp_path):
    """The FMU with the identified JSON vs the FMU with the true one, on the steps
    of the data set and at two more speeds: boost within 1 kPa."""
    d = identified["dir"]
    true = FmuRunner(
        fmu_with_params(
            fmu_path, json.loads((d / "true_params.json").read_text()), tmp_path / "true.fmu"
        )
    )
    ident = FmuRunner(fmu_with_params(fmu_path, identified["params"], tmp_path / "ident.fmu"))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for n in (2500.0, 3500.0, 4500.0, 5500.0):
                a = true.run_open_loop(step_schedule(), 15.0, 0.01, speed=n)
                b = ident.run_open_loop(step_schedule(), 15.0, 0.01, speed=n)
                assert np.ptp(a["p_ac"]) > 20  # real steps
                assert np.max(np.abs(a["p_ac"] - b["p_ac"])) < 1.0, n
    finally:
        true.close()
        ident.close()


def test_beta_and_t_from_boost_without_position(identify_at, fmu_path, tmp_path):
    """Without x_wg in the step file, β and T come from the boost through the FMU
    (at the nominal noise only: the FMU-in-the-loop fit is the slow one)."""
    identified = identify_at(1.0)
    src = identified["paths"]["steps"]
    a = np.loadtxt(src, delimiter=",", skiprows=1)
    header = src.read_text().splitlines()[0].split(",")
    keep = [i for i, h in enumerate(header) if not h.startswith(("x_wg", "p_wg"))]
    f = tmp_path / "steps_boost.csv"
    np.savetxt(f, a[:, keep], delimiter=",", header=",".join(header[i] for i in keep), comments="")
    fit = fit_dynamics_boost(load([f], STEP_COLUMNS), identified["params"], fmu_path)
    assert fit.signal == "p_ac" and fit.stats["r2"] > 0.99
    assert abs(fit.beta / TRUE_ACTUATOR["beta_wg"] - 1) < 0.05, fit.beta
    assert abs(fit.t_const / TRUE_ACTUATOR["t_wg"] - 1) < 0.05, fit.t_const


# --------------------------------------------------------------------- bad data
@pytest.fixture(scope="module")
def small_set(fmu_path, tmp_path_factory):
    """A quick ramp data set (2 speeds) to corrupt."""
    d = tmp_path_factory.mktemp("small")
    return generate(fmu_path, d, noise=1.0, seed=5, ramp_speeds=(3500.0, 4500.0), step_speeds=())


def _edit(src: Path, dst: Path, header=None, row=None) -> Path:
    lines = src.read_text().splitlines()
    if header:
        lines[0] = header(lines[0])
    if row:
        k, f = row
        lines[k] = f(lines[k])
    dst.write_text("\n".join(lines) + "\n")
    return dst


def _bad_cases(fmu_path: Path, small: dict, tmp: Path) -> dict:
    ramps = small["ramps"]
    never = generate(
        fmu_path,
        tmp / "never",
        noise=1.0,
        seed=1,
        ramp_speeds=(1500.0,),
        step_speeds=(),
        ramp_time=30.0,
    )["ramps"]
    fast = generate(
        fmu_path,
        tmp / "fast",
        noise=1.0,
        seed=1,
        ramp_speeds=(4500.0,),
        step_speeds=(),
        ramp_time=8.0,
    )["ramps"]
    return {
        "missing column": (
            _edit(ramps, tmp / "m.csv", header=lambda h: h.replace("x_wg [%]", "pos [%]")),
            "missing column(s) x_wg",
        ),
        "unknown unit": (
            _edit(ramps, tmp / "u.csv", header=lambda h: h.replace("p_ac [kPa]", "p_ac [psi]")),
            "unknown unit 'psi' for 'p_ac'",
        ),
        "no unit": (
            _edit(ramps, tmp / "n.csv", header=lambda h: h.replace("p_bc [kPa]", "p_bc")),
            "'p_bc' has no unit",
        ),
        "non-finite": (
            _edit(ramps, tmp / "f.csv", row=(100, lambda r: r.rsplit(",", 1)[0] + ",nan")),
            "non-finite value in column 'x_wg' at data row 100",
        ),
        "never opens": (never, "at 1500 rpm the wastegate never opens"),
        "too fast": (fast, "is too fast: p_wg changes by up to"),
    }


def test_each_bad_data_case_gives_its_error(fmu_path, small_set, tmp_path, capsys):
    for name, (path, expected) in _bad_cases(fmu_path, small_set, tmp_path).items():
        rc = main(
            [
                "identify",
                "--ramps",
                str(path),
                "--out",
                str(tmp_path / "p.json"),
                "--fmu",
                str(fmu_path),
            ]
        )
        err = capsys.readouterr().err.strip().splitlines()
        assert rc == 2 and len(err) == 1, (name, err)
        assert expected in err[0], (name, err[0])
    assert not (tmp_path / "p.json").exists()


def test_pa_units_and_a_step_file_without_a_step(small_set, tmp_path):
    """Pressures in Pa read as the same kPa; steps need a step from rest."""
    src = small_set["ramps"]
    a = np.loadtxt(src, delimiter=",", skiprows=1)
    a[:, 3:6] *= 1e3
    header = src.read_text().splitlines()[0].replace("[kPa]", "[Pa]")
    assert header.count("[Pa]") == 3
    pa = tmp_path / "pa.csv"
    np.savetxt(pa, a, delimiter=",", header=header, comments="", fmt="%.10g")
    (kpa_run, *_), (pa_run, *_) = load([src], STEP_COLUMNS), load([pa], STEP_COLUMNS)
    for c in ("p_ac", "p_bc"):
        assert np.allclose(kpa_run[c], pa_run[c], rtol=1e-9, atol=0) and kpa_run[c].mean() > 90
    act = Actuator.from_json(dict(resources_json_default(), **TRUE_ACTUATOR))
    with pytest.raises(DataError, match="no u_wg step"):
        fit_dynamics(load([src], STEP_COLUMNS), act)


def resources_json_default() -> dict:
    return json.loads(repo_baseline().read_text())


# ------------------------------------------------------------ ramp rate limits
def _ramp(x_rate: float, p_rate: float, t_end: float = 20.0, h: float = 0.01) -> Measurement:
    """A straight ramp: x_wg and p_wg at the given rates [%/s, kPa/s]."""
    t = np.arange(0.0, t_end, h)
    data = {
        "time": t,
        "speed": np.full(len(t), 3500.0),
        "x_wg": x_rate * t,
        "p_wg": 100.0 + p_rate * t,
    }
    return Measurement("ramp.csv", 3500.0, data)


def test_limits_print_with_the_digits_that_tell_them_apart():
    assert distinct(2.03, 2.0) == ("2.03", "2") and distinct(2.0004, 2.0) == ("2.0004", "2")
    assert distinct(5.1, 3.0) == ("5.1", "3")
    # the case: a ramp just above 2 %/s used to print "2 %/s (quasi-static: <= 2 %/s)"
    r = RampRate.of(_ramp(2.03, 1.0))
    assert abs(r.x - 2.03) < 1e-9 and abs(r.p - 1.0) < 1e-9  # window rate of a straight line
    with pytest.raises(
        DataError, match=r"x_wg changes by up to 2\.03 %/s \(quasi-static: <= 2 %/s"
    ) as e:
        check_ramp_rate(r, lag_modelled=False)
    assert "give --steps" in str(e.value)
    check_ramp_rate(r, lag_modelled=True)  # with steps the lag is modelled: no error
    with pytest.raises(DataError, match=r"p_wg changes by up to 3\.2 kPa/s \(limit 3 kPa/s"):
        check_ramp_rate(RampRate.of(_ramp(1.0, 3.2)), lag_modelled=True)
    assert X_RATE_QS == 2.0 and P_RATE_QS == 3.0


def test_lag_model_limit_hand_value_and_warning():
    """X_LAG_TOL / (W/8 + T·δβ + |2 - β|·δT): 1 / (0.0625 + 0.3·0.01 + 0.5·0.002) = 15.04 %/s."""
    assert SMOOTH_LAG == 0.0625
    # the bound W/8: the centred mean of max(0, r·t) at the kink is r·W/8
    t = np.arange(-2.0, 2.0, 0.001)
    err = window_mean(t, np.maximum(0.0, 4.0 * t), 0.5) - np.maximum(0.0, 4.0 * t)
    inner = np.abs(t) < 1.0  # (the window is cut at the ends of the record)
    assert abs(np.max(np.abs(err[inner])) - 4.0 * 0.5 / 8) < 0.01
    dyn = DynFit(2.5, 0.3, {"beta": 0.01, "T": 0.002}, {}, [])
    limit = lag_model_limit(dyn)
    assert abs(limit - 1.0 / 0.0665) < 1e-9
    slow, covered, fast = (RampRate.of(_ramp(x, 1.0)) for x in (1.5, 10.0, 15.2))
    notes, warns = lag_notes([slow, covered, fast], dyn)
    assert len(notes) == 1 and "10 %/s" in notes[0] and "15 %/s" in notes[0]
    assert len(warns) == 1 and "up to 15.2 %/s, beyond the 15 %/s" in warns[0], warns


@pytest.fixture(scope="module")
def ramp_80s(fmu_path, tmp_path_factory):
    """The issue's case, a little faster: the 90 s ramp it tried measures 2.0 %/s at 4500 rpm
    (refused then by the rate estimator's +0.5 % bias, h/(2·RATE_WINDOW), since removed);
    80 s ramps at 3500 and 4500 rpm move x_wg by just over 2 %/s and p_wg by < 3 kPa/s."""
    d = tmp_path_factory.mktemp("ramp80")
    return generate(
        fmu_path,
        d,
        noise=1.0,
        seed=3,
        ramp_speeds=(3500.0, 4500.0),
        step_speeds=(3500.0,),
        ramp_time=80.0,
    )


def test_a_fast_ramp_is_refused_without_steps_with_digits(ramp_80s, tmp_path, capsys):
    rc = main(["identify", "--ramps", str(ramp_80s["ramps"]), "--out", str(tmp_path / "p.json")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "not slow enough to be quasi-static" in err, err
    value = float(err.split("x_wg changes by up to ")[1].split(" %/s")[0])
    assert 2.0 < value < 2.5 and "<= 2 %/s" in err and "give --steps" in err, err


def test_a_fast_ramp_with_steps_is_fitted(ramp_80s, fmu_path, tmp_path, capsys):
    out = tmp_path / "p.json"
    rc = main(
        [
            "identify",
            "--ramps",
            str(ramp_80s["ramps"]),
            "--steps",
            str(ramp_80s["steps"]),
            "--out",
            str(out),
            "--fmu",
            str(fmu_path),
        ]
    )
    text = capsys.readouterr().out
    assert rc == 0
    assert "faster than quasi-static (2 %/s); fitted with the valve's lag" in text, text
    fit = json.loads(out.with_suffix(".fit.json").read_text())
    assert fit["warnings"] == [] and fit["ramp_rate_limit_pct_per_s"]["lag_modelled"] > 10
    p = json.loads(out.read_text())
    bad = {k: p[k] for k, v in TRUE_ACTUATOR.items() if abs(p[k] / v - 1) > TOL[k]}
    assert not bad, bad
