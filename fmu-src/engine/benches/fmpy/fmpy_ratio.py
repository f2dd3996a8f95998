"""Cost per communication step through fmpy's FMU2Slave (set u_wg, doStep, get
p_ac; 10 ms, 100 s of the standard transient) of the engine FMU against a
do-nothing FMU (`null_fmu.rs`, built here with rustc), side by side in one run
(interleaved, best of 5 each). Prints both and their ratio.

Usage: .venv/bin/python fmu-src/engine/benches/fmpy/fmpy_ratio.py [path/to/WastegateEngine.fmu]
(default target/fmu/WastegateEngine.fmu; build it with `cargo run --release -p build-fmu`).
"""

import subprocess
import sys
import tempfile
import time
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from validation.core.fmu import shared_callbacks

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[3]  # validation itself: installed in .venv by scripts/setup.sh
H = 0.01
T_END = 100.0
PERIOD = 4.0
REPEATS = 5


def u_wg(k: int) -> float:
    """The standard transient: 30 % / 60 % square wave, 4 s period, 30 % first."""
    half = round(PERIOD / 2 / H)
    return 30.0 if (k // half) % 2 == 0 else 60.0


def quiet_slave(guid: str, unzip: str, identifier: str) -> FMU2Slave:
    """An instantiated FMU2Slave on the process's one shared callback struct
    (validation.core.fmu.shared_callbacks: fmpy's logger proxy allows only one)."""
    slave = FMU2Slave(
        guid=guid, unzipDirectory=unzip, modelIdentifier=identifier, instanceName=identifier
    )
    slave.instantiate(callbacks=shared_callbacks(), loggingOn=False)
    return slave


def run(slave: FMU2Slave, u: int, p: int) -> float:
    """Seconds per step of one 100 s pass (reset and initialization untimed)."""
    slave.reset()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.setReal([u], [30.0])
    slave.exitInitializationMode()
    n = round(T_END / H)
    set_real, do_step, get_real = slave.setReal, slave.doStep, slave.getReal
    start = time.perf_counter()
    for k in range(n):
        set_real([u], [u_wg(k)])
        do_step(k * H, H)
        get_real([p])
    elapsed = time.perf_counter() - start
    slave.terminate()
    return elapsed / n


def main() -> None:
    fmu = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "target/fmu/WastegateEngine.fmu"
    tmp = Path(tempfile.mkdtemp(prefix="fmpy-ratio-"))
    null_dir = tmp / "null"
    (null_dir / "binaries/linux64").mkdir(parents=True)
    subprocess.run(
        [
            "rustc",
            "--edition",
            "2021",
            "--crate-type",
            "cdylib",
            "-O",
            "-o",
            str(null_dir / "binaries/linux64/Null.so"),
            str(HERE / "null_fmu.rs"),
        ],
        check=True,
    )
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(str(fmu), str(tmp / "engine"))
    engine = quiet_slave(md.guid, unzip, md.coSimulation.modelIdentifier)
    null = quiet_slave("null", str(null_dir), "Null")
    best_e = best_n = float("inf")
    for _ in range(REPEATS):
        best_n = min(best_n, run(null, 0, 3))
        best_e = min(best_e, run(engine, vr["u_wg"], vr["p_ac"]))
    print(
        f"fmpy FMU2Slave, set u_wg + doStep(10 ms) + get p_ac, {round(T_END / H)} steps, best of {REPEATS}"
    )
    print(f"  do-nothing FMU : {best_n * 1e6:7.2f} us/step")
    print(f"  WastegateEngine: {best_e * 1e6:7.2f} us/step ({H / best_e:.0f}x real time)")
    print(f"  ratio          : {best_e / best_n:.2f}")


if __name__ == "__main__":
    main()
