#!/usr/bin/env bash
# Every test: formatting and lints (Rust and ruff), the Rust unit tests, the FMU build (every platform),
# the Rust importer test (fmi crate), the Python FMU tests (fmpy, libcosim; the win64
# and ARM64 Linux binaries under Wine and qemu-user) and the validation tests.
# Installs what it needs (scripts/setup.sh: libclang-dev, wine, qemu-user, .venv/, ...).
# Each phase prints its wall time, and the table of all of them closes the run (builds:
# build-fmu, with clippy and the Rust tests' build beside it).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
# .venv/bin first: cargo-zigbuild finds zig there (the ziglang package).
export PATH="$ROOT/.venv/bin:$HOME/.cargo/bin:$PATH"

phases=()
phase() { # phase NAME COMMAND...: runs COMMAND, records its wall time under NAME
  local name="$1" start=$SECONDS
  shift
  echo "== $name"
  "$@"
  phases+=("$(printf '%-10s %4d s' "$name" $((SECONDS - start)))")
  echo "== $name: $((SECONDS - start)) s"
}

# What the tests may not touch: the tracked tree (git status) and what ships
# (target/fmu/, as build-fmu wrote it) or the main job writes (validation/out/).
outputs() {
  local d
  for d in target/fmu validation/out; do
    if [[ -d "$d" ]]; then find "$d" -type f; fi
  done | sort
}
tree_unchanged() {
  local changed
  changed="$(git status --porcelain)"
  if [[ -n "$changed" ]]; then echo "the tests changed the tree:" >&2; echo "$changed" >&2; return 1; fi
  if ! diff <(echo "$shipped") <(outputs) >&2; then
    echo "the tests changed target/fmu or validation/out (above: < before, > after)" >&2
    return 1
  fi
  echo "git status clean; target/fmu holds the $(grep -c '' <<<"$shipped") files build-fmu wrote"
}

phase setup bash scripts/setup.sh --with-libclang --with-fmi-sim
phase fmt cargo fmt --all --check
phase ruff bash -c '.venv/bin/ruff check --no-cache . && .venv/bin/ruff format --no-cache --check .'
# clippy and the Rust tests' debug build run beside build-fmu's release builds, in a target
# folder of their own (target/check: cargo locks a target folder per build), so that
# they use the core that build-fmu's LTO links leave idle. No doctests exist, and the
# examples are the FMUs' cdylibs, which build-fmu builds.
tests_dir=(env CARGO_TARGET_DIR=target/check)
rust_tests=(cargo test --workspace --lib --bins --tests)
lints_and_test_build() {
  "${tests_dir[@]}" cargo clippy --workspace --all-targets -- -D warnings &&
    "${tests_dir[@]}" "${rust_tests[@]}" --no-run
}
builds() {
  mkdir -p target
  local log=target/lints-and-test-build.log pid
  lints_and_test_build > "$log" 2>&1 &
  pid=$!
  cargo run --release -p build-fmu
  if ! wait "$pid"; then cat "$log" >&2; echo "clippy or the tests' build failed (above)" >&2; return 1; fi
  grep -E "^(warning|error)" "$log" || true
  echo "clippy clean; the Rust tests built ($log)"
}
phase builds builds
shipped="$(outputs)"
phase cargo-test "${tests_dir[@]}" "${rust_tests[@]}"
# Two workers, one test file each at a time (module fixtures stay in one process).
phase pytest .venv/bin/python -m pytest -q -n 2 --dist loadfile tests/python validation/tests
phase tree tree_unchanged
echo "== wall time per phase"
printf '%s\n' "${phases[@]}"
echo "total      $SECONDS s"
