"""rust-fmi's fmi-sim (crates.io, installed by scripts/setup.sh into target/tools/) runs
every FMU, Co-Simulation and Model Exchange, FMI 2.0 and FMI 3.0, as far as it supports
them; p_ac is compared with fmpy's. fmi-sim stops at any status but OK or Warning, and
it records outputs only at its communication points, so a run to the end is the check.

What fmi-sim 0.7.0 cannot run is an expected, named skip that checks its reason (it
fails, saying so, once a later fmi-sim runs it, and the FMU is then compared as shipped).
- FMI 3.0 descriptions: its fmi-schema 0.8 reads `<BaseUnit>`'s `A` and `K` as `a` and
  `k` and refuses the standard's spelling (docs/fmi.md, "Importers"). The FMI 3.0 FMUs
  are also run from a copy with those two attributes respelled, as
  tests/tests/fmi3_import.rs hands them to the `fmi` crate.
- Model Exchange: its one solver is forward Euler at the output interval; the engine's
  fastest mode (about -13 000 1/s) needs a step below 2/13 000 s, so the ME runs take
  50 µs and 2 s, and their p_ac is compared with fmpy's CVode within 0.5 kPa."""

import csv
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from conftest import FMI3_FMUS, FMUS, ROOT
from fmpy import simulate_fmu

FMI_SIM = ROOT / "target" / "tools" / "bin" / "fmi-sim"
#: fmi-sim 0.7.0's words for the FMI 3.0 BaseUnit spelling it refuses.
BASE_UNIT_REFUSAL = 'unknown field "K"'

#: The standard transient's inputs for 10 s: WOT, 2500 rpm, u_wg 30 -> 60 % at 2 s and
#: back at 6 s (between communication points, so that both importers, interpolating
#: linearly, switch on the same step).
ENGINE_INPUTS = [
    (0.0, 30.0, 100.0, 2500.0),
    (2.005, 30.0, 100.0, 2500.0),
    (2.005, 60.0, 100.0, 2500.0),
    (6.005, 60.0, 100.0, 2500.0),
    (6.005, 30.0, 100.0, 2500.0),
    (10.0, 30.0, 100.0, 2500.0),
]
#: The controller's inputs: the P10 reference step 150 -> 180 kPa at 1 s, p_ac following
#: the reference's own value as the engine would not (an open loop: the test is the run).
CONTROLLER_INPUTS = [
    (0.0, 150e3, 150e3, 2500.0),
    (1.005, 150e3, 150e3, 2500.0),
    (1.005, 180e3, 155e3, 2500.0),
    (10.0, 180e3, 175e3, 2500.0),
]
INPUTS = {
    "WastegateEngine": (("u_wg", "throttle", "speed"), ENGINE_INPUTS),
    "WastegateEngineBigTurbo": (("u_wg", "throttle", "speed"), ENGINE_INPUTS),
    "BoostController": (("p_ref", "p_ac", "speed"), CONTROLLER_INPUTS),
    "BoostReference": ((), []),
}
#: The output compared with fmpy per FMU.
COMPARED = {
    "WastegateEngine": "p_ac",
    "WastegateEngineBigTurbo": "p_ac",
    "BoostController": "u_wg",
    "BoostReference": "p_ref",
}


def write_inputs(path, names, rows) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(("time", *names))
        w.writerows(rows)


def fmpy_inputs(names, rows):
    if not names:
        return None
    return np.array(rows, dtype=[("time", float)] + [(n, float) for n in names])


def fmi_sim(
    fmu, interface, out, inputs=None, stop=10.0, interval=0.01
) -> subprocess.CompletedProcess:
    assert FMI_SIM.exists(), f"{FMI_SIM} missing: run scripts/setup.sh"
    cmd = [str(FMI_SIM), "--model", str(fmu), "--output-file", str(out)]
    if inputs is not None:
        cmd += ["--input-file", str(inputs)]
    cmd += [interface, "-f", str(stop), "--output-interval", str(interval)]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)


def read_output(path, name):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return np.array([float(r["time"]) for r in rows]), np.array([float(r[name]) for r in rows])


def respelled_copy(fmu, tmp_path):
    """The FMI 3.0 FMU with `<BaseUnit>`'s `A`/`K` written `a`/`k`, all else the same."""
    copy = tmp_path / fmu.name
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(copy, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                lines = data.decode().split("\n")
                lines = [
                    line.replace(' A="', ' a="').replace(' K="', ' k="')
                    if "<BaseUnit" in line
                    else line
                    for line in lines
                ]
                data = "\n".join(lines).encode()
            dst.writestr(item, data)
    return copy


def run_and_compare(fmu, name, interface, tmp_path, tolerance, stop=10.0, interval=0.01):
    names, rows = INPUTS[name]
    inputs = None
    if names:
        inputs = tmp_path / "inputs.csv"
        write_inputs(inputs, names, rows)
    out = tmp_path / "fmi-sim.csv"
    r = fmi_sim(fmu, interface, out, inputs, stop, interval)
    assert r.returncode == 0, r.stderr[-2000:]
    variable = COMPARED[name]
    t, y = read_output(out, variable)
    assert t[-1] == pytest.approx(stop), f"fmi-sim stopped at t = {t[-1]} s"
    assert np.all(np.isfinite(y))
    fmi_type = "CoSimulation" if interface == "cs" else "ModelExchange"
    ref = simulate_fmu(
        str(fmu),
        fmi_type=fmi_type,
        stop_time=stop,
        output_interval=0.01 if interface == "cs" else interval,
        input=fmpy_inputs(names, rows),
        output=[variable],
        relative_tolerance=1e-6,
    )
    expected = np.interp(t, ref["time"], ref[variable])
    worst = float(np.max(np.abs(y - expected)))
    assert worst <= tolerance, f"{name} {interface}: {variable} {worst:.3g} from fmpy's"
    return worst


def refusal(fmu, tmp_path) -> str | None:
    """fmi-sim's refusal of `fmu` at load when it is the known BaseUnit one, else None."""
    r = fmi_sim(fmu, "cs", tmp_path / "probe.csv", stop=0.01)
    if r.returncode == 0:
        return None
    assert BASE_UNIT_REFUSAL in r.stderr, r.stderr[-2000:]
    return r.stderr.strip().splitlines()[-1]


@pytest.mark.parametrize("name", sorted(FMUS))
def test_fmi2_co_simulation_equals_fmpy(name, tmp_path):
    """FMI 2.0 CS, 10 s at 10 ms: the compared output within 1 Pa (or 1e-9 %) of fmpy's."""
    run_and_compare(FMUS[name], name, "cs", tmp_path, tolerance=1.0)


@pytest.mark.parametrize("name", sorted(FMI3_FMUS))
def test_fmi3_co_simulation_equals_fmpy(name, tmp_path):
    """FMI 3.0 CS from the respelled copy; the FMU as shipped is refused for its BaseUnit
    spelling (asserted), or, by a fmi-sim that reads it, compared as well."""
    if refusal(FMI3_FMUS[name], tmp_path) is None:
        run_and_compare(FMI3_FMUS[name], name, "cs", tmp_path, tolerance=1.0)
    copy = respelled_copy(FMI3_FMUS[name], tmp_path)
    run_and_compare(copy, name, "cs", tmp_path, tolerance=1.0)


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("name", ["WastegateEngine", "WastegateEngineBigTurbo"])
def test_model_exchange_with_fmi_sims_euler(name, fmi, tmp_path):
    """ME, fmi-sim's forward Euler at 50 µs for 2 s, against fmpy's CVode: within 0.5 kPa."""
    fmu = (FMUS if fmi == 2 else FMI3_FMUS)[name]
    if fmi == 3:
        fmu = respelled_copy(fmu, tmp_path)
    run_and_compare(fmu, name, "me", tmp_path, tolerance=500.0, stop=2.0, interval=5e-5)


def test_the_fmi3_base_unit_refusal_is_what_the_skip_says(tmp_path):
    """The named limit: fmi-sim 0.7.0 refuses the FMI 3.0 description as shipped. When a
    fmi-sim reads it, this test fails and says so: drop the respelled copies then."""
    said = refusal(FMI3_FMUS["WastegateEngine"], tmp_path)
    if said is None:
        pytest.fail("fmi-sim now reads the FMI 3.0 BaseUnit spelling: drop respelled_copy")
    pytest.skip(f"fmi-sim {FMI_SIM.name} refuses the FMI 3.0 FMUs as shipped: {said}")


def test_fmi_sim_is_the_pinned_version():
    r = subprocess.run([str(FMI_SIM), "--version"], capture_output=True, text=True)
    assert r.returncode == 0 and "0.7.0" in r.stdout, (r.stdout, r.stderr)
    assert shutil.which(str(FMI_SIM))
