"""What importers trip over: rounding at a bound, repeated notices, foreign log
categories, the dependencies the model description declares."""

import json
import os
import subprocess
import sys
from datetime import datetime, timezone
from pathlib import Path

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave, fmi2OK
from fmpy.validation import validate_fmu

from conftest import built_fmu, capturing_slave


def _started(md, unzipdir, vr, name, messages):
    s = capturing_slave(md, unzipdir, name, messages)
    s.setDebugLogging(True, [])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setReal([vr["u_wg"], vr["throttle"], vr["speed"]], [30.0, 100.0, 2500.0])
    s.exitInitializationMode()
    return s


def _notices(messages):
    """The notices: status OK in the category logNotices (no warning among the messages)."""
    assert not [m for m in messages if m[0] != fmi2OK], messages
    return [m for m in messages if m[:2] == (fmi2OK, "logNotices")]


def test_an_input_beyond_its_bound_by_rounding_is_taken_silently(md, unzipdir, vr):
    messages = []
    s = _started(md, unzipdir, vr, "rounding", messages)
    before = len(_notices(messages))
    # fmpy and the compliance checker interpolate inputs; 100 % comes out one ulp high.
    s.setReal([vr["throttle"]], [100.00000000000001])
    assert s.getReal([vr["throttle"]])[0] == 100.0
    assert len(_notices(messages)) == before
    s.freeInstance()


def test_a_real_excursion_is_noticed_once_not_on_every_set(md, unzipdir, vr):
    messages = []
    s = _started(md, unzipdir, vr, "flood", messages)
    before = len(_notices(messages))
    t, h = 0.0, 0.01
    for _ in range(1000):  # 10 s at 10 ms, u_wg = 120 % set before every step
        s.setReal([vr["u_wg"]], [120.0])
        s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
    clamp = [m for m in _notices(messages)[before:] if "u_wg" in m[2]]
    assert len(clamp) == 1, clamp
    assert "clamped to 100" in clamp[0][2]
    assert s.getReal([vr["u_wg"]])[0] == 100.0
    # Inside again, then out again: a second excursion, a second notice.
    s.setReal([vr["u_wg"]], [50.0])
    s.setReal([vr["u_wg"]], [-5.0])
    clamp = [m for m in _notices(messages)[before:] if "u_wg" in m[2]]
    assert len(clamp) == 2, clamp
    s.freeInstance()


def test_an_unknown_log_category_is_noticed_and_goes_on(md, unzipdir, vr):
    messages = []
    s = capturing_slave(md, unzipdir, "logall", messages)
    s.setDebugLogging(True, ["logAll"])  # ignored with a notice: the call returns OK
    assert [m for m in _notices(messages) if "logAll" in m[2]], messages
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    assert s.getReal([vr["p_ac"]])[0] > 1e5
    s.freeInstance()


def test_outputs_declare_no_direct_dependency_on_inputs(any_fmu):
    """The controlled variable p_ac and the CS-only FMUs' outputs feed no input through
    (no algebraic loop in the boost loop). The engine's ModelStructure also serves
    Model Exchange, where the algebraic outputs (p_wg, x_wg, W_wg, Tq_e) follow the
    inputs at once; those declare them (conservative for Co-Simulation)."""
    md = any_fmu.md
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    assert {u.variable.name for u in md.outputs} == {v.name for v in outputs}
    states = {d.variable.derivative.name for d in md.derivatives}
    for u in md.outputs:
        deps = {d.name for d in u.dependencies}
        assert deps <= states | {v.name for v in md.modelVariables if v.causality == "input"}
        if not any_fmu.name.startswith("WastegateEngine") or u.variable.name == "p_ac":
            assert not any(d.causality == "input" for d in u.dependencies), u.variable.name
    expected = {v.name for v in outputs} | states | {d.variable.name for d in md.derivatives}
    assert {u.variable.name for u in md.initialUnknowns} == expected


def test_the_outputs_really_do_not_feed_through(md, unzipdir, vr):
    messages = []
    s = _started(md, unzipdir, vr, "feedthrough", messages)
    s.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    outs = [vr[n] for n in ["p_ac", "x_wg", "p_wg", "W_wg"]]
    before = s.getReal(outs)
    s.setReal([vr["u_wg"], vr["speed"], vr["throttle"]], [90.0, 4000.0, 20.0])
    assert s.getReal(outs) == before
    s.freeInstance()


def test_generation_date_is_the_build_epoch_not_the_wall_clock(md):
    # build-fmu takes SOURCE_DATE_EPOCH or the last commit's time: reproducible builds.
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run(
        ["git", "log", "-1", "--format=%ct"], cwd=root, capture_output=True, text=True
    )
    if out.returncode != 0 or not out.stdout.strip():
        pytest.skip("not a git checkout")
    epoch = int(os.environ.get("SOURCE_DATE_EPOCH", out.stdout.strip()))
    want = datetime.fromtimestamp(epoch, tz=timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    assert md.generationDateAndTime == want


def _initial_outputs(f, write_every_start: bool):
    s = FMU2Slave(
        guid=f.md.guid,
        unzipDirectory=f.unzipdir,
        modelIdentifier=f.md.coSimulation.modelIdentifier,
        instanceName="starts",
    )
    s.instantiate(loggingOn=False)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    if write_every_start:  # as Modelica tools and Simulink's FMU block do
        for v in f.md.modelVariables:
            if v.causality in ("parameter", "input") and v.start is not None:
                if v.type == "Real":
                    s.setReal([v.valueReference], [float(v.start)])
                elif v.type == "Boolean":
                    s.setBoolean([v.valueReference], [v.start in (True, "true", "1")])
    s.exitInitializationMode()
    out = s.getReal([f.vr["p_ac"], f.vr["omega_tc"]])
    s.terminate()
    s.freeInstance()
    return out


def test_an_importer_writing_every_start_value_gets_exactly_the_fmus_set(tmp_path_factory):
    # Was: parameter_set="big_turbo" plus the description's (baseline) D_c and J_tc
    # gave a hybrid (p_ac 150.09 vs 152.23 kPa). Now one FMU is one set.
    results = {}
    for name in ("WastegateEngine", "WastegateEngineBigTurbo"):
        f = built_fmu(name, tmp_path_factory)
        alone = _initial_outputs(f, False)
        written = _initial_outputs(f, True)
        assert written == alone, (name, alone, written)
        results[name] = alone
    base, big = results["WastegateEngine"], results["WastegateEngineBigTurbo"]
    assert abs(base[1] - big[1]) > 100.0, (base, big)  # another turbo: another speed


def test_build_fmu_params_makes_an_fmu_of_a_users_set(tmp_path):
    # `build-fmu --params FILE.json --name NAME`: one more FMU whose start values,
    # and behaviour, are the file's.
    root = Path(__file__).resolve().parents[2]
    params = json.loads((root / "fmu-src/engine/resources/baseline.json").read_text())
    params["j_tc"] = 4.5e-5
    params["d_c"] = 0.042
    f = tmp_path / "mine.json"
    f.write_text(json.dumps(params))
    # into a folder of the test's own (--out): target/fmu holds what ships, untouched
    out_dir = tmp_path / "fmu"
    out = out_dir / "MyTestEngine.fmu"
    shipped = root / "target" / "fmu"
    before = sorted(p.relative_to(shipped) for p in shipped.rglob("*.fmu"))
    env = dict(os.environ)  # zig comes from the venv's ziglang package
    env["PATH"] = os.path.dirname(sys.executable) + os.pathsep + env.get("PATH", "")
    build = ["cargo", "run", "--release", "-q", "-p", "build-fmu", "--", "--out", str(out_dir)]
    r = subprocess.run(
        [*build, "--params", str(f), "--name", "MyTestEngine"],
        cwd=root,
        capture_output=True,
        text=True,
        env=env,
    )
    assert r.returncode == 0, r.stderr
    assert sorted(p.relative_to(out_dir) for p in out_dir.rglob("*.fmu")) == [
        Path("MyTestEngine.fmu"),
        Path("fmi3/MyTestEngine.fmu"),
    ]
    assert sorted(p.relative_to(shipped) for p in shipped.rglob("*.fmu")) == before
    for fmu in (out, out_dir / "fmi3" / "MyTestEngine.fmu"):
        assert validate_fmu(str(fmu)) == []
    md = read_model_description(str(out))
    assert md.coSimulation.modelIdentifier == "MyTestEngine"
    starts = {v.name: v.start for v in md.modelVariables}
    assert float(starts["J_tc"]) == 4.5e-5 and float(starts["D_c"]) == 0.042
    res = simulate_fmu(str(out), stop_time=0.1, output_interval=0.05, output=["p_ac"])
    assert 1e5 < res["p_ac"][-1] < 3e5
    bad = subprocess.run(
        [*build, "--params", str(f)], cwd=root, capture_output=True, text=True, env=env
    )
    assert bad.returncode != 0 and "go together" in bad.stderr
