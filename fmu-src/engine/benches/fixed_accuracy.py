"""The fixed-cost mode against the adaptive one (issue 28, part 2): the largest
differences of p_ac [Pa] and x_wg [%-points] at communication steps of 1 ms and 10 ms
on the standard transient (100 s), the P10 closed loop with BoostController.fmu, the
throttle slam at 7000 rpm and the speed ramp, and the RHS evaluations per DoStep of the
fixed mode (the same runs as tests/python/test_realtime.py, which asserts 0.5 kPa and
0.5 %-points). Usage: .venv/bin/python fmu-src/engine/benches/fixed_accuracy.py
(needs the built FMUs)."""

from __future__ import annotations

import pathlib
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "tests" / "python"))

from test_realtime import SCENARIOS, closed_loop_p10, open_loop_deltas  # noqa: E402

from conftest import built_fmu  # noqa: E402


class _Tmp:
    """tmp_path_factory's mktemp for built_fmu."""

    def __init__(self, root: str) -> None:
        self.root = pathlib.Path(root)

    def mktemp(self, name: str) -> pathlib.Path:
        d = self.root / name
        d.mkdir()
        return d


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        t = _Tmp(tmp)
        engine, controller = built_fmu("WastegateEngine", t), built_fmu("BoostController", t)
        for h in (0.001, 0.01):
            for scenario in sorted(SCENARIOS):
                dp, dx, ev = open_loop_deltas(engine, scenario, h)
                print(
                    f"h = {h * 1e3:g} ms {scenario:14s}: max|dp_ac| {dp:.1f} Pa, "
                    f"max|dx_wg| {dx:.4f} %-points, solver_evaluations {sorted(ev)}"
                )
            dp, dx = closed_loop_p10(engine, controller, h)
            print(
                f"h = {h * 1e3:g} ms {'P10 closed loop':14s}: max|dp_ac| {dp:.1f} Pa, "
                f"max|dx_wg| {dx:.4f} %-points"
            )


if __name__ == "__main__":
    main()
