"""Instructions of every single fmi2DoStep of the shipped linux64 binary (callgrind,
collecting only inside fmi2DoStep and dumping after each call), on the runs of issue 28:
the standard transient (WOT, 2500 rpm, u_wg 30/60 % square wave, 4 s period), throttle
slams at 7000 rpm (u_wg 0 %, throttle 100 -> 0 % at 1 s, back to 100 % at 2 s, and so on
every second) and the speed ramp 1500 -> 6000 rpm over the run (WOT, u_wg 30 %), in
either solver mode. Prints per run the number of
calls, the mean, the maximum and max/mean.

Usage: .venv/bin/python fmu-src/engine/benches/per_call.py [--fixed] [--h H] [--t T]
(default h = 0.001 s; T = the simulated seconds of each run, default 8 s for the
standard transient (two periods), 5 s for the slam and 10 s for the ramp). Needs
valgrind, the native FMUs (`cargo run --release -p build-fmu -- --native`) and .venv.
"""

from __future__ import annotations

import argparse
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "tests" / "python"))

from fmpy import extract, read_model_description  # noqa: E402
from platform_harness import LINUX64, fmu_library  # noqa: E402

#: name: (initial inputs, swept input, low, high, HALF in steps per second or 0 = ramp, T)
RUNS = {
    "standard": ({"u_wg": 30.0, "throttle": 100.0, "speed": 2500.0}, "u_wg", 30.0, 60.0, 2.0, 8.0),
    "throttle_slam": (
        {"u_wg": 0.0, "throttle": 100.0, "speed": 7000.0},
        "throttle",
        100.0,
        0.0,
        1.0,
        5.0,
    ),
    "speed_ramp": (
        {"u_wg": 30.0, "throttle": 100.0, "speed": 1500.0},
        "speed",
        1500.0,
        6000.0,
        0.0,
        10.0,
    ),
}


def per_call(unzipdir: str, md, fixed: bool, h: float, run: str, t: float | None) -> list[int]:
    vr = {v.name: v.valueReference for v in md.modelVariables}
    start, swept, lo, hi, half_s, t_default = RUNS[run]
    n = round((t or t_default) / h)
    half = round(half_s / h) if half_s else 0
    uri = "file://" + (pathlib.Path(unzipdir) / "resources").resolve().as_posix()
    script = [f"inst 0 0 cg cs {md.guid} {uri}"]
    if fixed:
        script.append(f"setb 0 {vr['fixed_cost_solver']} 1")
    script += [
        "setup 0 0 -",
        "enter 0",
        "setr 0 " + " ".join(f"{vr[k]} {v}" for k, v in start.items()),
        "exit 0",
        f"rt 0 {vr[swept]} {lo} {hi} {half} {h} {n} {vr['p_ac']} -",
        "free 0",
    ]
    lib = fmu_library(unzipdir, LINUX64, md.coSimulation.modelIdentifier)
    LINUX64.build()
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "cg.out"
        subprocess.run(
            [
                "valgrind",
                "--tool=callgrind",
                "--collect-atstart=no",
                "--toggle-collect=fmi2DoStep",
                "--dump-after=fmi2DoStep",
                f"--callgrind-out-file={out}",
                *LINUX64.command([lib]),
            ],
            input="\n".join(script) + "\n",
            capture_output=True,
            text=True,
            check=True,
            cwd=LINUX64.folder,
        )
        counts = []
        for f in sorted(pathlib.Path(tmp).glob("cg.out.*"), key=lambda p: int(p.suffix[1:])):
            m = re.search(r"^totals:\s*(\d+)", f.read_text(), re.M)
            if m:
                counts.append(int(m.group(1)))
    return counts


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--fixed", action="store_true")
    ap.add_argument("--h", type=float, default=0.001)
    ap.add_argument("--t", type=float, default=None)
    ap.add_argument("--fmu", default=str(ROOT / "target" / "fmu" / "WastegateEngine.fmu"))
    a = ap.parse_args()
    md = read_model_description(a.fmu)
    with tempfile.TemporaryDirectory() as tmp:
        unzipdir = extract(a.fmu, unzipdir=tmp)
        total, top = [], 0
        for run in RUNS:
            c = per_call(unzipdir, md, a.fixed, a.h, run, a.t)
            mean = sum(c) / len(c)
            total += c
            top = max(top, max(c))
            at = c.index(max(c))
            print(
                f"{run:14s} {'fixed' if a.fixed else 'adaptive'} h = {a.h} s: {len(c)} DoSteps, "
                f"mean {mean:.0f}, max {max(c)} instructions (DoStep {at}, t = {at * a.h:g} s), "
                f"max/mean {max(c) / mean:.3f}, min {min(c)}"
            )
        mean = sum(total) / len(total)
        print(f"{'all three':14s}: mean {mean:.0f}, max {top}, max/mean {top / mean:.3f}")


if __name__ == "__main__":
    main()
