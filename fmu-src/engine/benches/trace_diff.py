"""Max |Δp_ac| [Pa] between two p_ac traces written by `fmu_step --single` with
FMU_STEP_DUMP (little-endian f64 per DoStep). Usage: python3 trace_diff.py A B.
If A has m times as many steps as B (a finer communication step over the same
time), A is compared at B's times."""

import struct
import sys


def load(path: str) -> list[float]:
    data = open(path, "rb").read()
    return list(struct.unpack(f"<{len(data) // 8}d", data))


a, b = load(sys.argv[1]), load(sys.argv[2])
m = len(a) // len(b)
assert m >= 1 and m * len(b) == len(a), (len(a), len(b))
a = a[m - 1 :: m]
print(f"{len(a)} steps, max |dp_ac| = {max(abs(x - y) for x, y in zip(a, b)):.3e} Pa")
