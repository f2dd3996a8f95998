"""A seeded random sequence of FMI calls, legal and illegal, with good and bad
arguments (parameters at the ends of their declared ranges, forged FMUstates with a
valid checksum): the FMU must answer every one with a status (never crash the host)
in bounded time, and whatever it returns from a Get must be finite."""

import math
import random
import struct
import time

from fmi_calls import instance
from fmpy.fmi1 import FMICallException
from test_bounds import INIT_LIMIT_S, STEP_LIMIT_S, fnv1a64

#: Per FMU: random start inputs, a String parameter with good and bad values, and a
#: variable for SetBoolean (a Real where the FMU has no Boolean: always refused).
SPECS = {
    "WastegateEngine": {
        "start": lambda rng: {"u_wg": rng.uniform(0, 100), "speed": rng.uniform(800, 6500)},
        "string": ("J_tc", ["baseline", "x"]),  # no String parameter: always refused
        "boolean": "position_dynamics",
    },
    "WastegateEngineBigTurbo": {
        "start": lambda rng: {"u_wg": rng.uniform(0, 100), "speed": rng.uniform(800, 6500)},
        "string": ("J_tc", ["baseline", "x"]),
        "boolean": "position_dynamics",
    },
    "BoostController": {
        "start": lambda rng: {
            "p_ref": rng.uniform(0, 3e5),
            "p_ac": rng.uniform(5e4, 3e5),
            "speed": rng.uniform(800, 6500),
        },
        "string": ("tables", ["controller-baseline.json", "missing.json", "/nonexistent/t.json"]),
        "boolean": "Ts",
    },
    "BoostReference": {
        "start": lambda rng: {"p_ref_end": rng.uniform(0, 2e6), "speed_end": rng.uniform(0, 1e4)},
        "string": ("p_ref_table", ["0 150e3; 1 180e3", "", "1 x", "2 1; 1 2"]),
        "boolean": "p_ref_time",
    },
}


def test_random_call_sequences_never_crash(any_fmu_both):
    """In FMI 2.0 and in FMI 3.0: the same sequence through either ABI."""
    fmu = any_fmu_both
    md, vr = fmu.md, fmu.vr
    spec = SPECS[fmu.name]
    rng = random.Random(20261214)
    real = [
        v
        for v in md.modelVariables
        if v.type in ("Real", "Float64") and v.causality != "independent"
    ]
    reals = [v.valueReference for v in real]
    edges = [
        (v.valueReference, float(v.min), float(v.max)) for v in real if v.causality == "parameter"
    ]
    messages = []
    s = instance(fmu, "fuzz", messages, fmu.fmi)
    t = 0.0
    states = []
    blob = None
    values = [0.0, 1.0, -1.0, 50.0, 1e9, -1e9, float("nan"), float("inf"), 3000.0, 1e-300]
    ok = errors = steps = 0

    def start_run():
        s.setup(0.0)
        s.enter()
        start = spec["start"](rng)
        s.set_real([vr[n] for n in start], list(start.values()))
        s.exit()

    slowest = {}
    for _ in range(3000):
        op = rng.choice(
            [
                "start",
                "setup",
                "enter",
                "exit",
                "step",
                "step",
                "step",
                "set",
                "get",
                "reset",
                "terminate",
                "getstate",
                "setstate",
                "serialize",
                "deserialize",
                "badbytes",
                "setstring",
                "setbool",
                "edge",
                "forge",
            ]
        )
        t0 = time.perf_counter()
        try:
            if op == "start":
                start_run()
                t = 0.0
            elif op == "setup":
                s.setup(0.0)
                t = 0.0
            elif op == "enter":
                s.enter()
            elif op == "exit":
                s.exit()
            elif op == "step":
                h = rng.choice([1e-6, 1e-3, 0.01, 0.1, 1.0, 0.0, -0.1])
                start = t if rng.random() < 0.9 else t + 1.0
                s.step(start, h)
                t = start + h
            elif op == "set":
                s.set_real([rng.choice(reals + [10_000])], [rng.choice(values)])
            elif op == "get":
                out = s.get_real(reals)
                assert all(math.isfinite(x) for x in out), out
            elif op == "reset":
                s.reset()
                t = 0.0
            elif op == "terminate":
                s.terminate()
            elif op == "getstate":
                states.append(s.get_state())
            elif op == "setstate" and states:
                s.set_state(rng.choice(states))
            elif op == "serialize" and states:
                blob = s.serialize(rng.choice(states))
            elif op == "deserialize" and blob:
                states.append(s.deserialize(blob))
            elif op == "badbytes" and blob:
                b = bytearray(blob)
                b[rng.randrange(len(b))] ^= 1 << rng.randrange(8)
                s.deserialize(bytes(b[: rng.randrange(1, len(b) + 1)]))
            elif op == "setstring":
                name, choices = spec["string"]
                s.set_string([vr[name]], [rng.choice(choices)])
            elif op == "setbool":
                s.set_boolean([vr[spec["boolean"]]], [rng.random() < 0.5])
            elif op == "edge":  # a parameter at the end of its declared range
                ref, lo, hi = rng.choice(edges)
                s.set_real([ref], [rng.choice([lo, hi])])
            elif op == "forge" and blob:  # an extreme double with a valid checksum
                body = bytearray(blob[:-8])
                at = rng.randrange(len(body) - 8)
                x = rng.choice([-1.7e308, 1.7e308, 0.0, -1.0, 5e-324, float("nan"), 1e4])
                body[at : at + 8] = struct.pack("<d", x)
                states.append(s.deserialize(bytes(body) + struct.pack("<Q", fnv1a64(body))))
            ok += 1
            if op == "step":
                steps += 1
        except FMICallException:
            errors += 1
        finally:
            dt = time.perf_counter() - t0
            if dt > slowest.get(op, (0.0,))[0]:
                slowest[op] = (dt, t)
            if rng.random() < 0.8:  # a master that recovers by Reset and a new start
                s.reset()
                start_run()
                t = 0.0
    assert ok > 1000 and errors > 1000 and steps > 150, (ok, errors, steps)
    print("slowest call per kind:", slowest)
    # initialization happens in exit (or a Get in initialization mode, or start)
    assert max(v[0] for v in slowest.values()) < INIT_LIMIT_S, slowest
    assert slowest["step"][0] < STEP_LIMIT_S * 40, slowest  # steps of up to 1 s
    assert all(m[0] >= 3 or m[0] <= 1 for m in messages if m[0] != 2), "unexpected status"
    assert any("illegal call in state" in m[2] for m in messages)
    s.free()
