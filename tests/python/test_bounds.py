"""Bounded time and honest ranges, tried as a hostile host would: the slow cases of
the robustness report, parameter files and forged FMUstates outside the declared
ranges, and a seeded search for slow calls. Wall-time limits here are generous (the
machine is shared); the budgets themselves are counts of RHS evaluations, tested
exactly in fmu-src/engine/tests/plant_budget.rs."""

import json
import math
import random
import shutil
import struct
import time

import pytest
from fmpy.fmi1 import FMICallException

from conftest import built_fmu, capturing_slave
from validation.models.synth import fnv1a64

#: Design budget of one initialization (INIT_RHS_BUDGET): about 0.4-0.6 s on the
#: reference machine; the limit allows for a loaded machine.
INIT_LIMIT_S = 3.0
#: One 10 ms DoStep may cost at most 700 RHS evaluations (about 1 ms).
STEP_LIMIT_S = 0.25


def forge(blob: bytes, old: float, new: float) -> bytes:
    """Replace the one occurrence of the double `old` in a serialized FMUstate by
    `new` and fix the checksum, as a forger would."""
    needle = struct.pack("<d", old)
    body = blob[:-8]
    assert body.count(needle) == 1, old
    body = body.replace(needle, struct.pack("<d", new))
    return body + struct.pack("<Q", fnv1a64(body))


def initialize(s, vr, reals=(), strings=()):
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    for name, v in strings:
        s.setString([vr[name]], [v])
    for name, v in reals:
        s.setReal([vr[name]], [v])
    t = time.perf_counter()
    try:
        s.exitInitializationMode()
        ok = True
    except FMICallException:
        ok = False
    return ok, time.perf_counter() - t


@pytest.mark.parametrize("inputs", [{}, {"u_wg": 1.553, "throttle": 85.71}])
def test_slow_initialization_ends_within_its_budget(big_turbo, inputs):
    # Before: big_turbo, D_c = 0.2 m, V_es = 0.2 m3 (then both maxima), 557.5 rpm took
    # 50.6 s (warning) and 95 s (error after 600 s of pre-simulation). D_c's range
    # is now 0.02-0.08 m; the same case at the new maximum must end within budget.
    md, unzipdir, vr = big_turbo.md, big_turbo.unzipdir, big_turbo.vr
    messages = []
    s = capturing_slave(md, unzipdir, "slowinit", messages)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    with pytest.raises(FMICallException):
        s.setReal([vr["D_c"]], [0.2])
    assert "D_c = 0.2" in messages[-1][2], messages[-1]
    s.reset()
    reals = [("D_c", 0.08), ("V_es", 0.2), ("speed", 557.5)] + list(inputs.items())
    ok, dt = initialize(s, vr, reals)
    assert dt < INIT_LIMIT_S, dt
    if not ok:
        text = " ".join(m[2] for m in messages)
        assert "no steady state found" in text and "557.5 rpm" in text, text
        assert "check" in text, text
    # the instance recovers: a reset and an ordinary start work
    s.reset()
    ok, _ = initialize(s, vr)
    assert ok
    s.freeInstance()


@pytest.mark.parametrize(
    "key,value",
    [("a1", -1.0), ("v_im", 1e308), ("p_amb", 5e-324), ("k_wg", 1.0), ("lambda", float("nan"))],
)
def test_a_parameter_file_outside_the_ranges_is_refused(md, unzipdir, tmp_path, key, value):
    d = tmp_path / "fmu"
    shutil.copytree(unzipdir, d)
    f = d / "resources" / "parameters.json"
    p = json.loads(f.read_text())
    p[key] = value
    f.write_text(json.dumps(p))  # NaN is written as the JSON extension NaN
    messages = []
    with pytest.raises(Exception):
        capturing_slave(md, str(d), "badfile", messages)
    text = " ".join(m[2] for m in messages)
    assert "parameters.json" in text, text
    if not math.isnan(value):
        assert f"`{key}`" in text and "allowed range" in text, text


def test_forged_states_outside_the_ranges_are_refused(md, unzipdir, vr):
    messages = []
    s = capturing_slave(md, unzipdir, "forge", messages)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setReal([vr["u_wg"], vr["speed"], vr["V_im"]], [37.125, 2345.625, 0.00123])
    s.exitInitializationMode()
    s.doStep(0.0, 0.01)
    blob = s.serializeFMUstate(s.getFMUstate())
    s.setFMUstate(s.deSerializeFMUstate(blob))  # the honest one loads
    for old, new, name in [
        (37.125, -1.7e308, "u_wg"),
        (2345.625, 0.0, "speed"),
        (0.00123, 1e308, "v_im"),
    ]:
        messages.clear()
        with pytest.raises(FMICallException):
            s.deSerializeFMUstate(forge(blob, old, new))
        assert any(name in m[2] for m in messages), messages
        s.reset()
    s.freeInstance()


@pytest.mark.parametrize("name", ["WastegateEngine", "WastegateEngineBigTurbo"])
def test_seeded_search_finds_no_slow_call(name, tmp_path_factory):
    """Random legal parameters (each FMI parameter at its min, its max or inside),
    random start inputs, then 10 ms steps with random input jumps: no call may take
    long, with either shipped parameter set. Prints the slowest initialization and
    step found."""
    f = built_fmu(name, tmp_path_factory)
    md, unzipdir, vr = f.md, f.unzipdir, f.vr
    rng = random.Random(13 if name == "WastegateEngine" else 14)
    params = [
        v
        for v in md.modelVariables
        if v.causality == "parameter" and v.type == "Real" and v.name != "tolerance"
    ]
    messages = []
    s = capturing_slave(md, unzipdir, "search", messages)
    slowest_init = (0.0, None)
    slowest_step = (0.0, None)
    for _ in range(13):
        chosen = []
        for v in rng.sample(params, 3):
            lo, hi = float(v.min), float(v.max)
            chosen.append((v.name, rng.choice([lo, hi, rng.uniform(lo, hi)])))
        u = [
            ("u_wg", rng.uniform(0, 100)),
            ("throttle", rng.choice([0.0, 5.0, rng.uniform(0, 100), 100.0])),
            ("speed", rng.uniform(500, 7000)),
        ]
        pset = [("fmu", name)]
        s.reset()
        ok, dt = initialize(s, vr, chosen + u)
        if dt > slowest_init[0]:
            slowest_init = (dt, pset + chosen + u, ok)
        if not ok:
            continue
        t = 0.0
        for _ in range(20):
            s.setReal(
                [vr["u_wg"], vr["throttle"]],
                [rng.choice([0.0, 100.0, rng.uniform(0, 100)]), rng.choice([0.0, 5.0, 100.0])],
            )
            t0 = time.perf_counter()
            try:
                s.doStep(t, 0.01)
                t += 0.01
                failed = False
            except FMICallException:
                failed = True
            dt = time.perf_counter() - t0
            if dt > slowest_step[0]:
                slowest_step = (dt, pset + chosen, failed)
            if failed:
                break
    print(f"slowest initialization {slowest_init}\nslowest 10 ms step {slowest_step}")
    assert slowest_init[0] < INIT_LIMIT_S, slowest_init
    assert slowest_step[0] < STEP_LIMIT_S, slowest_step
    s.freeInstance()


@pytest.mark.parametrize("name", ["WastegateEngine", "WastegateEngineBigTurbo"])
def test_every_declared_parameter_limit_works(name, tmp_path_factory):
    """The FMU initializes and steps at each Real parameter's declared min and max
    (the others at their start values), with either shipped parameter set."""
    f = built_fmu(name, tmp_path_factory)
    md, vr = f.md, f.vr
    messages = []
    s = capturing_slave(md, f.unzipdir, "limits", messages)
    failures = []
    for v in md.modelVariables:
        if v.causality != "parameter" or v.type != "Real":
            continue
        for x in [float(v.min), float(v.max)]:
            s.reset()
            ok, dt = initialize(s, vr, [(v.name, x)])
            try:
                if ok:
                    s.setReal([vr["u_wg"]], [60.0])
                    s.doStep(0.0, 0.1)
                    ok = all(math.isfinite(y) for y in s.getReal([vr["p_ac"], vr["omega_tc"]]))
            except FMICallException:
                ok = False
            if not ok:
                failures.append((v.name, x, messages[-1][2] if messages else ""))
    assert not failures, failures
    s.freeInstance()


@pytest.mark.parametrize(
    "form",
    [
        "FILE://{}",
        "File://{}",
        "file://LOCALHOST{}",
        "file://{}?x=1",
        "file://{}#frag",
        "file:{}?a#b",
    ],
)
def test_resource_uris_follow_rfc_8089(big_turbo, tmp_path, form):
    """Scheme and localhost in any case, query and fragment ignored: the FMU reads
    the given folder (the bigger turbo's J_tc shows it; falling back to the built-in
    baseline set, it would refuse to instantiate)."""
    md, vr = big_turbo.md, big_turbo.vr
    d = tmp_path / "fmu"
    shutil.copytree(big_turbo.unzipdir, d)
    messages = []
    s = capturing_slave(md, str(d), "uri", messages, resource_uri=form.format(d / "resources"))
    assert not any("not a readable folder" in m[2] for m in messages), messages
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    j_tc = json.loads((d / "resources" / "parameters.json").read_text())["j_tc"]
    assert s.getReal([vr["J_tc"]]) == [j_tc] and j_tc == 1.252e-4
    s.freeInstance()


def test_the_throttle_slam_takes_one_long_step(md, unzipdir, vr):
    """Issue 22: from WOT at 7000 rpm with the wastegate at 100 %, throttle to 0 and
    one DoStep of 1, 2, 4 or 6 s: it succeeds (it was discarded at 0.77 s of 1 s) and
    lands where 10 ms steps do."""
    messages = []
    s = capturing_slave(md, unzipdir, "slam", messages)
    start = [("u_wg", 100.0), ("throttle", 100.0), ("speed", 7000.0)]
    for h in (1.0, 2.0, 4.0, 6.0):
        ends = []
        for step in (h, 0.01):
            s.reset()
            ok, _ = initialize(s, vr, start)
            assert ok
            s.setReal([vr["throttle"]], [0.0])
            t0 = time.perf_counter()
            for k in range(round(h / step)):
                s.doStep(k * step, step)
            if step == h:
                assert time.perf_counter() - t0 < 10 * STEP_LIMIT_S, h
            ends.append(s.getReal([vr["p_ac"], vr["omega_tc"]]))
        (p_long, w_long), (p_short, w_short) = ends
        assert abs(p_long - p_short) < 1000.0, (h, ends)
        assert abs(w_long - w_short) < 5e-3 * w_short, (h, ends)
    s.freeInstance()
