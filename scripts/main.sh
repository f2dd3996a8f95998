#!/usr/bin/env bash
# The main job: build target/fmu/WastegateEngine.fmu and run the paper's validation
# (writes validation/out/: a PNG per experiment, report.md, report.json).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/setup.sh
cargo run --release -p build-fmu
if [[ -f validation/__main__.py ]]; then
  .venv/bin/python -m validation "$@"
else
  .venv/bin/python - <<'PY'
from fmpy import simulate_fmu
import numpy as np
u = np.array([(0.0, 30.0, 100.0, 2500.0), (2.0, 30.0, 100.0, 2500.0), (2.0, 44.0, 100.0, 2500.0), (8.0, 44.0, 100.0, 2500.0)],
             dtype=[("time", float), ("u_wg", float), ("throttle", float), ("speed", float)])
r = simulate_fmu("target/fmu/WastegateEngine.fmu", stop_time=8.0, output_interval=0.5, input=u, output=["p_ac", "x_wg"])
for t, p, x in zip(r["time"], r["p_ac"], r["x_wg"]):
    print(f"t = {t:4.1f} s   p_ac = {p/1e3:6.1f} kPa   x_wg = {x:5.1f} %")
PY
fi
