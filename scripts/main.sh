#!/usr/bin/env bash
# The main job: build every FMU (target/fmu/*.fmu) and run the paper's validation
# (writes validation/out/: a PNG per experiment, report.md, report.json).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/setup.sh
cargo run --release -p build-fmu
.venv/bin/python -m validation "$@"
