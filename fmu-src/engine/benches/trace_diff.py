"""Max |Δp_ac| [Pa] between two p_ac traces written by `fmu_step --single` with
FMU_STEP_DUMP (little-endian f64 per DoStep). Usage: python3 trace_diff.py A B."""
import struct
import sys


def load(path: str) -> list[float]:
    data = open(path, "rb").read()
    return list(struct.unpack(f"<{len(data) // 8}d", data))


a, b = load(sys.argv[1]), load(sys.argv[2])
assert len(a) == len(b), (len(a), len(b))
print(f"{len(a)} steps, max |dp_ac| = {max(abs(x - y) for x, y in zip(a, b)):.3e} Pa")
