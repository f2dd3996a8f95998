#!/usr/bin/env bash
# Every test: formatting and lints (Rust and ruff), the Rust unit tests, the FMU build (every platform),
# the Rust importer test (fmi crate), the Python FMU tests (fmpy, libcosim; the win64
# and ARM64 Linux binaries under Wine and qemu-user) and the validation tests.
# Installs what it needs (scripts/setup.sh: libclang-dev, wine, qemu-user, .venv/, ...).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
# .venv/bin first: cargo-zigbuild finds zig there (the ziglang package).
export PATH="$ROOT/.venv/bin:$HOME/.cargo/bin:$PATH"
bash scripts/setup.sh --with-libclang

echo "== cargo fmt --check"
cargo fmt --all --check
echo "== ruff (validation/)"
.venv/bin/ruff check validation && .venv/bin/ruff format --check validation
echo "== cargo clippy"
cargo clippy --workspace --all-targets -- -D warnings
echo "== build the FMUs"
cargo run --release -p build-fmu
echo "== cargo test"
cargo test --workspace
echo "== pytest"
.venv/bin/python -m pytest -q tests/python validation/tests
