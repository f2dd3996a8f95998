"""rust-fmi's fmi-sim (crates.io, installed by `scripts/setup.sh --with-fmi-sim` into
~/.cargo/bin) runs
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
  50 µs and 2 s, and their p_ac is compared with fmpy's CVode within 20 Pa (measured 0.9 Pa)."""

import csv
import re
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmi_calls import begin, instance
from fmpy import simulate_fmu

from conftest import FMI3_FMUS, FMUS, ROOT, built_fmu

#: The simulator on PATH (scripts/test.sh puts ~/.cargo/bin there).
FMI_SIM = shutil.which("fmi-sim") or "fmi-sim"
#: fmi-sim 0.7.0's words for the FMI 3.0 BaseUnit spelling it refuses.
BASE_UNIT_REFUSAL = 'unknown field "K"'

#: Piecewise-constant inputs per FMU: (time the values start, values), held to the
#: next row. The engine's: the standard transient for 10 s (WOT, 2500 rpm, u_wg 30 ->
#: 60 % at 2 s and back at 6 s), switched half a step after a communication point:
#: fmi-sim interpolates its CSV at each point and takes a repeated time's first row, so
#: the new value holds from the next point on, as in fmpy's loop here.
ENGINE = (
    ("u_wg", "throttle", "speed"),
    [(0.0, (30.0, 100.0, 2500.0)), (2.005, (60.0, 100.0, 2500.0)), (6.005, (30.0, 100.0, 2500.0))],
)
#: The controller's: the P10 reference step 150 -> 180 kPa at 1 s with the boost held at
#: 160 kPa (an open loop: the integrator winds the command up to its limit).
CONTROLLER = (
    ("p_ref", "p_ac", "speed"),
    [(0.0, (150e3, 150e3, 2500.0)), (1.005, (180e3, 160e3, 2500.0))],
)
INPUTS = {
    "WastegateEngine": ENGINE,
    "WastegateEngineBigTurbo": ENGINE,
    "BoostController": CONTROLLER,
    "BoostReference": ((), [(0.0, ())]),
}
#: Model Exchange runs 2 s: the u_wg step at 0.5 s.
ENGINE_ME = (ENGINE[0], [(0.0, (30.0, 100.0, 2500.0)), (0.5, (60.0, 100.0, 2500.0))])
#: The output compared with fmpy per FMU.
COMPARED = {
    "WastegateEngine": "p_ac",
    "WastegateEngineBigTurbo": "p_ac",
    "BoostController": "u_wg",
    "BoostReference": "p_ref",
}
H = 0.01


def held(rows, t):
    """The values of the piecewise-constant `rows` at time `t`."""
    return [v for start, v in rows if start <= t][-1]


def breakpoints(rows, stop):
    """The breakpoints of the piecewise-constant `rows` up to `stop`: each row's values at
    its start and again at the next row's (a repeated time is a step for both fmi-sim's
    CSV and fmpy's input array)."""
    ends = [start for start, _ in rows[1:]] + [stop]
    return [(t, *values) for (start, values), end in zip(rows, ends) for t in (start, end)]


def write_inputs(path, names, rows, stop) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(("time", *names))
        w.writerows(breakpoints(rows, stop))


def fmi_sim(fmu, interface, out, inputs=None, stop=10.0, interval=H) -> subprocess.CompletedProcess:
    assert shutil.which(FMI_SIM), "fmi-sim missing: run scripts/setup.sh --with-fmi-sim"
    cmd = [FMI_SIM, "--model", str(fmu), "--output-file", str(out)]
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


def fmi_sim_run(fmu, interface, tmp_path, inputs, stop, variable, interval=H):
    """`variable`'s trace (time, value) from fmi-sim, which must run to `stop`."""
    names, rows = inputs
    csv_in = None
    if names:
        csv_in = tmp_path / "inputs.csv"
        write_inputs(csv_in, names, rows, stop)
    out = tmp_path / "fmi-sim.csv"
    r = fmi_sim(fmu, interface, out, csv_in, stop, interval)
    assert r.returncode == 0, r.stderr[-2000:]
    t, y = read_output(out, variable)
    assert t[-1] == pytest.approx(stop), f"fmi-sim stopped at t = {t[-1]} s"
    return t, y


def fmpy_cs(name, fmi, tmp_path_factory, stop):
    """fmpy's trace of the compared output on fmi-sim's grid, inputs held over each step:
    the communication points k·h, and in FMI 3.0 also the inputs' step times (fmi-sim's
    FMI 3.0 loop steps onto them); the output after each step at its end time."""
    fmu = built_fmu(name, tmp_path_factory, fmi)
    names, rows = INPUTS[name]
    grid = set(np.arange(round(stop / H) + 1) * H)
    if fmi == 3:
        grid |= {start for start, _ in rows[1:]}
    grid = sorted(grid)
    messages: list = []
    c = instance(fmu, f"fmi-sim-{name}-{fmi}", messages, fmi)
    begin(c, fmu.vr, dict(zip(names, held(rows, 0.0))))
    out = fmu.vr[COMPARED[name]]
    trace = [c.get_real([out])[0]]
    for t0, t1 in zip(grid, grid[1:]):
        if names:
            c.set_real([fmu.vr[v] for v in names], list(held(rows, t0)))
        c.step(t0, t1 - t0)
        trace.append(c.get_real([out])[0])
    c.terminate()
    c.free()
    return np.array(grid), np.array(trace)


def compare_cs(fmu, name, fmi, tmp_path, tmp_path_factory, stop=10.0):
    t, y = fmi_sim_run(fmu, "cs", tmp_path, INPUTS[name], stop, COMPARED[name])
    t_ref, y_ref = fmpy_cs(name, fmi, tmp_path_factory, stop)
    # fmi-sim's FMI 3.0 loop records an input's step time twice: the last one counts
    at = {round(ti, 9): yi for ti, yi in zip(t, y)}
    assert sorted(at) == [round(ti, 9) for ti in t_ref], "fmi-sim's grid"
    y = np.array([at[round(ti, 9)] for ti in t_ref])
    worst = float(np.max(np.abs(y - y_ref)))
    assert worst <= 1.0, f"{name} FMI {fmi} CS: {COMPARED[name]} {worst:.3g} from fmpy's"
    if name in ("WastegateEngine", "WastegateEngineBigTurbo"):
        assert y[-1] != y[100], "p_ac follows the u_wg steps"


def refusal(fmu, tmp_path) -> str | None:
    """fmi-sim's refusal of `fmu` at load when it is the known BaseUnit one, else None."""
    r = fmi_sim(fmu, "cs", tmp_path / "probe.csv", stop=0.01)
    if r.returncode == 0:
        return None
    assert BASE_UNIT_REFUSAL in r.stderr, r.stderr[-2000:]
    return r.stderr.strip().splitlines()[-1]


@pytest.mark.parametrize("name", sorted(FMUS))
def test_fmi2_co_simulation_equals_fmpy(name, tmp_path, tmp_path_factory):
    """FMI 2.0 CS, 10 s at 10 ms: the compared output within 1 Pa (1e-9 %) of fmpy's."""
    compare_cs(FMUS[name], name, 2, tmp_path, tmp_path_factory)


@pytest.mark.parametrize("name", sorted(FMI3_FMUS))
def test_fmi3_co_simulation_equals_fmpy(name, tmp_path, tmp_path_factory):
    """FMI 3.0 CS from the respelled copy; the FMU as shipped is refused for its BaseUnit
    spelling (asserted), or, by a fmi-sim that reads it, compared as well."""
    if refusal(FMI3_FMUS[name], tmp_path) is None:
        compare_cs(FMI3_FMUS[name], name, 3, tmp_path, tmp_path_factory)
    compare_cs(respelled_copy(FMI3_FMUS[name], tmp_path), name, 3, tmp_path, tmp_path_factory)


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("name", ["WastegateEngine", "WastegateEngineBigTurbo"])
def test_model_exchange_with_fmi_sims_euler(name, fmi, tmp_path):
    """ME, fmi-sim's forward Euler at 50 µs for 2 s (u_wg 30 -> 60 % at 0.5 s), against
    fmpy's CVode (relative tolerance 1e-6): p_ac within 20 Pa (measured 0.9 Pa)."""
    fmu = (FMUS if fmi == 2 else FMI3_FMUS)[name]
    if fmi == 3:
        fmu = respelled_copy(fmu, tmp_path)
    stop = 2.0
    t, y = fmi_sim_run(fmu, "me", tmp_path, ENGINE_ME, stop, "p_ac", interval=5e-5)
    names, rows = ENGINE_ME
    inputs = np.array(
        breakpoints(rows, stop), dtype=[("time", float)] + [(n, float) for n in names]
    )
    ref = simulate_fmu(
        str((FMUS if fmi == 2 else FMI3_FMUS)[name]),
        fmi_type="ModelExchange",
        stop_time=stop,
        output_interval=0.01,
        input=inputs,
        output=["p_ac"],
        relative_tolerance=1e-6,
    )
    worst = float(np.max(np.abs(np.interp(ref["time"], t, y) - ref["p_ac"])))
    assert worst <= 20.0, f"{name} FMI {fmi} ME: p_ac {worst:.3g} Pa from fmpy's CVode"
    assert y[-1] - y[0] > 2e3, "p_ac follows the u_wg step"


def test_the_fmi3_base_unit_refusal_is_what_the_skip_says(tmp_path):
    """The named limit: fmi-sim 0.7.0 refuses the FMI 3.0 description as shipped. When a
    fmi-sim reads it, this test fails and says so: drop the respelled copies then."""
    said = refusal(FMI3_FMUS["WastegateEngine"], tmp_path)
    if said is None:
        pytest.fail("fmi-sim now reads the FMI 3.0 BaseUnit spelling: drop respelled_copy")
    pytest.skip(f"fmi-sim 0.7.0 refuses the FMI 3.0 FMUs as shipped: {said}")


def test_fmi_sim_is_the_pinned_version():
    """The fmi-sim on PATH is the one scripts/setup.sh pins (FMI_SIM_VERSION)."""
    setup = (ROOT / "scripts" / "setup.sh").read_text()
    pinned = re.search(r"^FMI_SIM_VERSION=(\S+)$", setup, re.M).group(1)
    # fmi-sim 0.7.0 prints its version as an error (clap's --version through anyhow)
    r = subprocess.run([FMI_SIM, "--version"], capture_output=True, text=True)
    assert f"fmi-sim {pinned}" in r.stdout + r.stderr, (pinned, r.stdout, r.stderr)
