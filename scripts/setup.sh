#!/usr/bin/env bash
# Installs what the project needs beyond the Rust toolchain and python3, idempotently:
# - libclang-dev (the `fmi` crate's bindgen build, used by the Rust importer test),
#   when --with-libclang is given and it is missing; libtbb12 (ecospy's engine);
# - the Rust targets of the other platforms (Windows, macOS, ARM64 Linux) and what runs
#   their binaries here: wine, qemu-user and the ARM64 glibc (libc6-arm64-cross);
# - strace (the system-call count of the real-time test);
# - .venv/ at the repository root with requirements.txt (with it cargo-zigbuild, for
#   build-fmu's glibc 2.17 baseline and cross builds, and zig);
# - with --with-fmi-sim, rust-fmi's fmi-sim (the strict simulator of the tests), built
#   from crates.io into ~/.cargo/bin.
# The Debian packages, the Rust targets and .venv/ are fetched in parallel (each waits
# on the network more than on the CPU).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

# Debian packages: libtbb12 (Ecos' engine, used by ecospy) always; libclang-dev with
# --with-libclang.
want_deb=(libtbb12)
with_fmi_sim=false
for arg in "$@"; do
  case "$arg" in
    --with-libclang) want_deb+=(libclang-dev) ;;
    --with-fmi-sim) with_fmi_sim=true ;;
    *) echo "setup: unknown option $arg (known: --with-libclang, --with-fmi-sim)" >&2; exit 2 ;;
  esac
done
# The tests run the win64 binaries under Wine and the ARM64 Linux ones under qemu-user;
# strace counts the system calls of the FMUs' steps (tests/python/test_realtime.py).
want_deb+=(wine qemu-user libc6-arm64-cross strace)
debian_packages() {
  local missing=() p
  for p in "${want_deb[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
  if (( ${#missing[@]} )); then
    echo "setup: installing ${missing[*]}" >&2
    local sudo=""
    [[ "$(id -u)" != 0 ]] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
  fi
}

# The Rust standard libraries of build-fmu's other targets (see build-fmu/src/main.rs).
rust_targets() {
  local want_targets=(x86_64-pc-windows-gnu x86_64-apple-darwin aarch64-apple-darwin
                      aarch64-unknown-linux-gnu)
  local have_targets t
  have_targets="$(rustup target list --installed)"
  for t in "${want_targets[@]}"; do
    if ! grep -qx "$t" <<<"$have_targets"; then
      echo "setup: rustup target add $t" >&2
      rustup target add "$t" >/dev/null 2>&1
    fi
  done
}

# .venv/ with requirements.txt: the Python packages, zig (ziglang) and cargo-zigbuild
# (a wheel with its binary: build-fmu links the FMU binaries against glibc 2.17 with it).
python_packages() {
  local stamp=".venv/.requirements.sha256" want
  want="$(sha256sum requirements.txt | cut -d' ' -f1)"
  if [[ ! -x .venv/bin/python || "$(cat "$stamp" 2>/dev/null)" != "$want" ]]; then
    echo "setup: creating .venv" >&2
    python3 -m venv .venv
    .venv/bin/pip install -q --upgrade pip >/dev/null
    .venv/bin/pip install -q -r requirements.txt
    echo "$want" > "$stamp"
  fi
}

pids=()
debian_packages & pids+=($!)
rust_targets & pids+=($!)
python_packages & pids+=($!)
for pid in "${pids[@]}"; do wait "$pid"; done

# fmi-sim: rust-fmi's command-line simulator, which the tests run every FMU through
# (tests/python/test_fmi_sim.py). Its dev profile: it only drives the FMUs' release
# binaries, and compiles in about 3 CPU-minutes here (the release profile, mostly arrow,
# took over 5 minutes).
FMI_SIM_VERSION=0.7.0
if $with_fmi_sim && ! cargo install --list | grep -qx "fmi-sim v$FMI_SIM_VERSION:"; then
  echo "setup: installing fmi-sim $FMI_SIM_VERSION" >&2
  cargo install --locked --quiet --debug fmi-sim --version "$FMI_SIM_VERSION"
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
