#!/usr/bin/env bash
# The main job: build every FMU for every platform (target/fmu/*.fmu) and the BoostLoop system
# (target/fmu/BoostLoop.ssp, BoostLoop/, the container FMU BoostLoop.fmu) and run the
# paper's validation (writes validation/out/: a PNG per experiment, report.md, report.json), and
# refresh the README's picture (docs/images/closed-loop-step.png).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
# .venv/bin first: cargo-zigbuild finds zig there (the ziglang package).
export PATH="$ROOT/.venv/bin:$HOME/.cargo/bin:$PATH"
bash scripts/setup.sh
cargo run --release -p build-fmu
.venv/bin/python -m validation container
picture=validation/out/closed-loop-step.png  # the README's picture (python -m validation, PICTURE)
rm -f "$picture"
.venv/bin/python -m validation "$@"
if [[ -f "$picture" ]]; then mkdir -p docs/images && cp "$picture" docs/images/closed-loop-step.png; fi
