#!/usr/bin/env bash
# Installs what the project needs beyond the Rust toolchain and python3, idempotently:
# - libclang-dev (the `fmi` crate's bindgen build, used by the Rust importer test),
#   when --with-libclang is given and it is missing; libtbb12 (ecospy's engine);
# - cargo-zigbuild (build-fmu's glibc 2.17 baseline and cross builds);
# - the Rust targets of the other platforms (Windows, macOS, ARM64 Linux) and what runs
#   their binaries here: wine, qemu-user and the ARM64 glibc (libc6-arm64-cross);
# - strace (the system-call count of the real-time test);
# - .venv/ at the repository root with requirements.txt.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

# Debian packages: libtbb12 (Ecos' engine, used by ecospy) always; libclang-dev with
# --with-libclang.
want_deb=(libtbb12)
[[ "${1:-}" == "--with-libclang" ]] && want_deb+=(libclang-dev)
# The tests run the win64 binaries under Wine and the ARM64 Linux ones under qemu-user;
# strace counts the system calls of the FMUs' steps (tests/python/test_realtime.py).
want_deb+=(wine qemu-user libc6-arm64-cross strace)
missing=()
for p in "${want_deb[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if (( ${#missing[@]} )); then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""
  [[ "$(id -u)" != 0 ]] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

# The Rust standard libraries of build-fmu's other targets (see build-fmu/src/main.rs).
want_targets=(x86_64-pc-windows-gnu x86_64-apple-darwin aarch64-apple-darwin
              aarch64-unknown-linux-gnu)
have_targets="$(rustup target list --installed)"
for t in "${want_targets[@]}"; do
  if ! grep -qx "$t" <<<"$have_targets"; then
    echo "setup: rustup target add $t" >&2
    rustup target add "$t" >/dev/null 2>&1
  fi
done

# cargo-zigbuild: build-fmu links the FMU binaries against glibc 2.17 with it (zig
# itself comes from the ziglang package in requirements.txt).
ZIGBUILD_VERSION=0.24.1
if ! cargo-zigbuild --version 2>/dev/null | grep -q "$ZIGBUILD_VERSION"; then
  echo "setup: installing cargo-zigbuild $ZIGBUILD_VERSION" >&2
  cargo install --locked --quiet cargo-zigbuild --version "$ZIGBUILD_VERSION"
fi

stamp=".venv/.requirements.sha256"
want="$(sha256sum requirements.txt | cut -d' ' -f1)"
if [[ ! -x .venv/bin/python || "$(cat "$stamp" 2>/dev/null)" != "$want" ]]; then
  echo "setup: creating .venv" >&2
  python3 -m venv .venv
  .venv/bin/pip install -q --upgrade pip >/dev/null
  .venv/bin/pip install -q -r requirements.txt
  echo "$want" > "$stamp"
fi

# The validation package (pyproject.toml) in .venv, editable: the dask workers of
# `python -m validation grid --scheduler` started from this .venv import it from any
# folder. Its dependencies are requirements.txt's pinned set (installed above, hence
# --no-deps; `pip check` fails if pyproject.toml names one that set lacks).
pkg_stamp=".venv/.validation-package.sha256"
pkg_want="$(cat pyproject.toml requirements.txt | sha256sum | cut -d' ' -f1)"
if [[ "$(cat "$pkg_stamp" 2>/dev/null)" != "$pkg_want" ]]; then
  echo "setup: installing the validation package (editable)" >&2
  .venv/bin/pip install -q --no-build-isolation --no-deps -e .
  .venv/bin/pip check >/dev/null
  echo "$pkg_want" > "$pkg_stamp"
fi

# Ecos' proxyfmu (ecospy/binaries/proxyfmu) runs an FMU in a process of its own
# (`proxyfmu://localhost?file=...`) or serves FMUs on a port (`proxyfmu boot --port N`).
# The ecospy wheel ships it without its execute bit, so Ecos cannot start it: give it the
# bit here (the file is ecospy's, inside .venv; validation/README.md, "Remote instances").
proxyfmu="$(.venv/bin/python -c 'import importlib.util, pathlib; print(pathlib.Path(importlib.util.find_spec("ecospy").origin).parent / "binaries" / "proxyfmu")')"
[[ -x "$proxyfmu" ]] || chmod +x "$proxyfmu"
