"""The linear model of the FMU (validation.studies.linearize) against the FMU itself."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from validation.studies.linearize import check, linearize


@pytest.fixture(scope="module")
def lin(fmu_path):
    return linearize(str(fmu_path), 3500.0, 50.0)


@pytest.mark.parametrize(
    "speed,u_wg,throttle",
    [(2500.0, 40.0, 100.0), (3500.0, 50.0, 100.0), (4500.0, 30.0, 100.0), (3000.0, 50.0, 70.0)],
)
def test_the_linear_model_agrees_with_the_fmu(fmu_path, runner, speed, u_wg, throttle):
    """A +1 % step over 5 s within 5 % of its amplitude; the DC gain within 2 % of the
    stationary map's slope; the eq. 7 reduction near the step fit of the same step."""
    lin = linearize(str(fmu_path), speed, u_wg, throttle)
    c = check(lin, runner)
    assert c["step_amplitude_kpa"] > 0.3, c
    assert c["step_max_error_rel"] < 0.05, c
    assert c["dc_gain_error_rel"] < 0.02, c
    lin7, fit = c["eq7_linear"], c["eq7_step_fit"]
    assert abs(lin7["T"] - fit["T"]) < 0.25 * fit["T"], c
    assert abs(lin7["zeta"] - fit["zeta"]) < 0.25, c
    # eq. 8: Ki = 1/(lambda K) from both reductions, K within 2 % of each other here
    gl, gf = c["imc_linear"], c["imc_step_fit"]
    assert gl["Ki"] == pytest.approx(1.0 / (2.0 * lin7["K"]))
    assert gl["Ki"] == pytest.approx(gf["Ki"], rel=0.05)


def test_matrices_are_named_and_stable(lin):
    # the engine FMU provides exact directional derivatives: no finite differences
    assert lin.jacobian == "directional derivatives (fmi2GetDirectionalDerivative)"
    assert lin.states[:3] == ["p_bc", "T_af", "p_ac"] and len(lin.states) == 15
    assert lin.inputs == ["u_wg", "throttle", "speed"]
    assert lin.outputs[0] == "p_ac" and len(lin.outputs) == 14
    assert lin.A.shape == (15, 15) and lin.B.shape == (15, 3)
    assert lin.C.shape == (14, 15) and lin.D.shape == (14, 3)
    assert np.all(lin.poles().real < 0)
    # p_ac is the state p_c: its row of C is a unit row, no feedthrough
    p = lin.outputs.index("p_ac")
    assert np.allclose(lin.C[p], np.eye(15)[2]) and np.all(lin.D[p] == 0.0)
    # the actuator's second lag (eq. 6): dz2/dt = (z1 - z2)/T_wg
    z1, z2 = lin.states.index("z1_wg"), lin.states.index("z2_wg")
    assert lin.A[z2, z1] == pytest.approx(-lin.A[z2, z2], rel=1e-6)
    assert np.count_nonzero(lin.A[z2]) == 2
    assert lin.y0[p] == lin.x0[2] > 1e5


def test_transfer_function_and_dc_gain_agree(lin):
    num, den = lin.transfer_function()
    assert num[-1] / den[-1] == pytest.approx(lin.dc_gain(), rel=1e-6)
    d = lin.dominant()
    assert d["K"] == lin.dc_gain() and 0.0 < d["zeta"] <= 1.0 and d["share"] > 0.5


def test_cli_writes_json_and_a_bode_plot(fmu_path, tmp_path):
    def linearize(speed: str, *flags: str, check: bool = True) -> subprocess.CompletedProcess:
        """``python -m validation linearize`` at ``speed`` and u_wg 45 %."""
        args = ["linearize", "--fmu", str(fmu_path), "--speed", speed, "--u-wg", "45", *flags]
        return subprocess.run(
            [sys.executable, "-m", "validation", *args],
            capture_output=True,
            text=True,
            check=check,
        )

    png = tmp_path / "bode.png"
    d = json.loads(linearize("3000", "--json", "--plot", str(png)).stdout)
    assert len(d["A"]) == 15 and len(d["B"][0]) == 3 and len(d["poles"]) == 15
    assert d["checks"]["step_max_error_rel"] < 0.05
    assert png.stat().st_size > 10_000
    text = linearize("3000", "--lambda", "1").stdout
    assert "DC gain" in text and "IMC PID (eq. 8, lambda 1 s) from the linear model" in text
    bad = linearize("9000", check=False)
    assert bad.returncode == 2 and "9000" in bad.stderr
