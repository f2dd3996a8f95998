"""The standard transient (WOT, 2500 rpm, u_wg 30/60 % square wave with a 4 s period,
100 s in 10 ms steps, from the steady state at 30 %) through each platform's binary
of WastegateEngine.fmu, in the C harness of tests/platforms: linux64 natively, win64
under Wine, ARM64 Linux under qemu-user (emulated: says nothing about an ARM CPU's
speed). Wall time of the step loop alone (the harness's `clock` around its `square`
command; also the thread's CPU time, which Wine counts in ticks of about 10 ms),
the fastest of ROUNDS x 5 fresh instances, the platforms taking turns round
by round (the machine is shared: the fastest run is the least disturbed); prints
the ratio to linux64.

    .venv/bin/python fmu-src/engine/benches/platforms/wine_ratio.py [ROUNDS]

Build the FMUs first (`cargo run --release -p build-fmu`)."""

from __future__ import annotations

import pathlib
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[4]
sys.path.insert(0, str(ROOT / "tests" / "python"))

import platform_harness as ph  # noqa: E402
from fmpy import extract, read_model_description  # noqa: E402

H, STEPS, HALF = 0.01, 10_000, 200


def script(md, vr: dict, resources: str, repeats: int) -> str:
    lines = []
    for r in range(repeats):
        lines += [
            f"inst 0 0 bench{r} cs {md.guid} {resources}",
            "setup 0 0 -",
            "enter 0",
            f"setr 0 {vr['u_wg']} 30 {vr['throttle']} 100 {vr['speed']} 2500",
            "exit 0",
            "clock",
            f"square 0 {vr['u_wg']} 30 60 {HALF} {H} {STEPS} {vr['p_ac']}",
            "clock",
            "free 0",
        ]
    return "\n".join(lines) + "\n"


def main() -> None:
    rounds, repeats = (int(sys.argv[1]) if len(sys.argv) > 1 else 6), 5
    fmu = ROOT / "target" / "fmu" / "WastegateEngine.fmu"
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipdir = extract(str(fmu), unzipdir=tempfile.mkdtemp(prefix="wine_ratio"))
    res = pathlib.Path(unzipdir) / "resources"
    platforms = (ph.LINUX64, ph.WIN64, ph.AARCH64_LINUX)
    best = {p.name: float("inf") for p in platforms}
    best_cpu = dict(best)
    p_ac: dict = {}
    for r in range(rounds):
        for platform in platforms:
            if platform is ph.AARCH64_LINUX and r > 0:
                continue  # emulated: one round says enough
            lib = ph.fmu_library(unzipdir, platform, "WastegateEngine")
            lines = ph.results(
                platform.run([lib], script(md, vr, f"file://{platform.uri_path(res)}/", repeats))
            )
            clocks = [ln.split()[2:4] for ln in lines if ln.startswith("clock")]
            for col, table in ((0, best), (1, best_cpu)):
                ticks = [float(c[col]) for c in clocks]
                table[platform.name] = min(
                    [table[platform.name]] + [b - a for a, b in zip(ticks[::2], ticks[1::2])]
                )
            p_ac[platform.name] = [float(ln.split()[2]) for ln in lines if ln.startswith("square")][
                0
            ]
    base, base_cpu = best["linux64"], best_cpu["linux64"]
    print(
        f"standard transient, {STEPS} DoSteps of {H * 1e3:.0f} ms, fastest of "
        f"{rounds} x {repeats} (aarch64: 1 x {repeats}); wall, and the thread's CPU time:"
    )
    for name, t in best.items():
        c = best_cpu[name]
        print(
            f"  {name:14s} wall {t * 1e3:7.1f} ms {t / STEPS * 1e6:6.2f} us/DoStep "
            f"x{t / base:5.2f}  cpu {c * 1e3:7.1f} ms x{c / base_cpu:5.2f}  "
            f"p_ac(100 s) {p_ac[name]:.6f} Pa"
        )


if __name__ == "__main__":
    main()
