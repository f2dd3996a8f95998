"""Runs the FMUs' binaries of other platforms here: the C harness of tests/platforms
(a script of FMI calls in, one result line per call out) built with `zig cc` for each
platform and run natively (linux64), under Wine (win64) or under qemu-user (ARM64
Linux). Used by tests/python/test_platforms.py and
fmu-src/engine/benches/platforms/wine_ratio.py.

Builds go to target/platform-harness/<platform>/ (rebuilt when a source changes);
Wine uses its own prefix target/wine-prefix/ (created on first use, about 10 s)."""

from __future__ import annotations

import hashlib
import os
import pathlib
import shutil
import subprocess
import sys
from dataclasses import dataclass

ROOT = pathlib.Path(__file__).resolve().parents[2]
SOURCES = ROOT / "tests" / "platforms"
BUILD = ROOT / "target" / "platform-harness"
WINE_PREFIX = ROOT / "target" / "wine-prefix"
# The ARM64 glibc of Debian's libc6-arm64-cross (qemu-aarch64 -L).
ARM64_SYSROOT = pathlib.Path("/usr/aarch64-linux-gnu")

# The FMU binaries of each FMU crate, as cargo leaves them (build-fmu's [[example]]).
CRATE_LIBRARY = {
    "WastegateEngine": "wastegate_engine_fmu",
    "WastegateEngineBigTurbo": "wastegate_engine_fmu",
    "BoostController": "boost_controller_fmu",
    "BoostReference": "boost_reference_fmu",
}


def zig_cc(target: str, out: pathlib.Path, sources: list[pathlib.Path], flags: list[str]) -> None:
    """Compiles `sources` with the project's zig (the ziglang package) for `target`."""
    cmd = [
        sys.executable,
        "-m",
        "ziglang",
        "cc",
        "-target",
        target,
        "-O2",
        "-g0",
        "-o",
        str(out),
        *map(str, sources),
        *flags,
    ]
    subprocess.run(cmd, check=True, capture_output=True, cwd=out.parent)


@dataclass
class Platform:
    """How one platform's binaries run here."""

    name: str  # the FMI 2.0 folder, or the FMI 3.0 tuple where FMI 2.0 has none
    zig_target: str
    exe_suffix: str = ""

    @property
    def folder(self) -> pathlib.Path:
        return BUILD / self.name

    @property
    def harness(self) -> pathlib.Path:
        return self.folder / f"harness{self.exe_suffix}"

    def build(self) -> pathlib.Path:
        """The harness for this platform (and, for Windows, the test-only
        bcryptprimitives.dll beside it), built when missing or stale."""
        sources = [SOURCES / "harness.c"]
        extra = [SOURCES / "bcryptprimitives.c"] if self.name == "win64" else []
        digest = hashlib.sha256(b"".join(p.read_bytes() for p in sources + extra)).hexdigest()
        stamp = self.folder / "sources.sha256"
        if self.harness.exists() and stamp.exists() and stamp.read_text() == digest:
            return self.harness
        shutil.rmtree(self.folder, ignore_errors=True)
        self.folder.mkdir(parents=True)
        flags = [] if self.exe_suffix else ["-ldl"]
        zig_cc(self.zig_target, self.harness, sources, flags)
        if extra:
            zig_cc(
                self.zig_target,
                self.folder / "bcryptprimitives.dll",
                extra,
                ["-shared", "-ladvapi32"],
            )
        stamp.write_text(digest)
        return self.harness

    def command(self, libraries: list[pathlib.Path]) -> list[str]:
        return [str(self.harness), *map(str, libraries)]

    def env(self) -> dict:
        return dict(os.environ)

    def uri_path(self, path: pathlib.Path) -> str:
        """`path` (absolute, of this machine) as the path part of a file: URI."""
        return path.resolve().as_posix()

    def folder_path(self, path: pathlib.Path) -> str:
        """Folder `path` as the platform's programs name it, with a trailing separator
        (FMI 3.0's resourcePath)."""
        return path.resolve().as_posix() + "/"

    def run(self, libraries: list[pathlib.Path], script: str, timeout: float = 600) -> list[str]:
        """Runs `script` with `libraries` loaded (library 0, 1, ... of `inst`); the
        harness's output lines."""
        self.build()
        out = subprocess.run(
            self.command(libraries),
            input=script,
            capture_output=True,
            text=True,
            env=self.env(),
            timeout=timeout,
            cwd=self.folder,
        )
        lines = out.stdout.splitlines()
        loaded = lines[: len(libraries)]
        if (
            out.returncode != 0
            or len(loaded) < len(libraries)
            or not all(ln.startswith("load 0") for ln in loaded)
        ):
            raise RuntimeError(
                f"{self.name} harness failed (exit {out.returncode}):\n"
                f"{out.stdout[-2000:]}\n{out.stderr[-2000:]}"
            )
        return lines


class Wine(Platform):
    """win64 under Wine: Windows paths are Z:\\ + the Linux path."""

    def command(self, libraries: list[pathlib.Path]) -> list[str]:
        return [wine(), str(self.harness), *map(windows_path, libraries)]

    def env(self) -> dict:
        env = dict(os.environ)
        # No Mono/Gecko installers when Wine creates its prefix, no debug chatter.
        env.update(
            WINEPREFIX=str(WINE_PREFIX), WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree,mshtml="
        )
        return env

    def uri_path(self, path: pathlib.Path) -> str:
        return "/Z:" + path.resolve().as_posix()

    def folder_path(self, path: pathlib.Path) -> str:
        return windows_path(path) + "\\"


class Qemu(Platform):
    def command(self, libraries: list[pathlib.Path]) -> list[str]:
        return [qemu(), "-L", str(ARM64_SYSROOT), str(self.harness), *map(str, libraries)]


class Memcheck(Platform):
    """linux64 under valgrind's memcheck: any invalid read or write, use of an
    uninitialised value, bad free or definite leak in the FMU's binary (or the harness)
    makes the harness exit with MEMCHECK_EXIT, which `run` reports with valgrind's
    stderr."""

    def command(self, libraries: list[pathlib.Path]) -> list[str]:
        valgrind = shutil.which("valgrind")
        if valgrind is None:
            raise RuntimeError("valgrind is not installed (Debian package valgrind)")
        return [
            valgrind,
            "-q",
            f"--error-exitcode={MEMCHECK_EXIT}",
            "--leak-check=full",
            "--errors-for-leak-kinds=definite",
            str(self.harness),
            *map(str, libraries),
        ]


MEMCHECK_EXIT = 97
LINUX64 = Platform("linux64", "x86_64-linux-gnu.2.17")
LINUX64_MEMCHECK = Memcheck("linux64", "x86_64-linux-gnu.2.17")
WIN64 = Wine("win64", "x86_64-windows-gnu", ".exe")
AARCH64_LINUX = Qemu("aarch64-linux", "aarch64-linux-gnu.2.17")


def windows_path(path: pathlib.Path) -> str:
    """The Wine path of a Linux path (drive Z: is the Linux root)."""
    return "Z:" + str(path.resolve()).replace("/", "\\")


def _tool(name: str, package: str) -> str:
    found = shutil.which(name)
    if not found:
        raise RuntimeError(f"{name} not found: run `bash scripts/setup.sh` (installs {package})")
    return found


def wine() -> str:
    return _tool("wine", "wine")


def qemu() -> str:
    if not ARM64_SYSROOT.is_dir():
        raise RuntimeError(
            f"{ARM64_SYSROOT} missing: run `bash scripts/setup.sh` (installs libc6-arm64-cross)"
        )
    return _tool("qemu-aarch64", "qemu-user")


def cross_library(platform: Platform, fmu_name: str) -> pathlib.Path:
    """The binary of FMU `fmu_name` for a platform that FMI 2.0 FMUs do not carry
    (ARM64 Linux), where build-fmu's cargo run left it."""
    triple = {"aarch64-linux": "aarch64-unknown-linux-gnu"}[platform.name]
    lib = ROOT / "target" / triple / "release" / "examples" / f"lib{CRATE_LIBRARY[fmu_name]}.so"
    if not lib.exists():
        raise RuntimeError(f"{lib} missing: run `cargo run --release -p build-fmu` first")
    return lib


#: The FMI 3.0 platform tuple of each platform that runs here.
FMI3_TUPLE = {
    "linux64": "x86_64-linux",
    "win64": "x86_64-windows",
    "aarch64-linux": "aarch64-linux",
}


def fmu_library(unzipdir: str, platform: Platform, fmu_name: str, fmi: int = 2) -> pathlib.Path:
    """The binary of an extracted FMU of FMI version `fmi` for `platform` (from the FMU
    where it carries one: FMI 3.0 FMUs carry every platform's)."""
    ext = {"linux64": "so", "win64": "dll", "darwin64": "dylib", "aarch64-linux": "so"}
    if fmi == 3:
        return (
            pathlib.Path(unzipdir)
            / "binaries"
            / FMI3_TUPLE[platform.name]
            / f"{fmu_name}.{ext[platform.name]}"
        )
    if platform.name not in ext or platform.name == "aarch64-linux":
        return cross_library(platform, fmu_name)
    return pathlib.Path(unzipdir) / "binaries" / platform.name / f"{fmu_name}.{ext[platform.name]}"


def reals(line: str) -> tuple[int, list[float]]:
    """(status, values) of a harness result line."""
    parts = line.split()
    return int(parts[1]), [float(v) for v in parts[2:]]


def results(lines: list[str]) -> list[str]:
    """The result lines (log messages dropped)."""
    return [ln for ln in lines if not ln.startswith("log ")]


def paired(script: str, lines: list[str]) -> list[tuple[str, str]]:
    """(command, result) for every command of `script` (each prints one line, after
    one `load` line per library)."""
    commands = [c for c in script.splitlines() if c.strip() and not c.startswith("#")]
    res = [r for r in results(lines) if not r.startswith("load ")]
    assert len(res) == len(commands), f"{len(commands)} commands, {len(res)} results"
    return list(zip(commands, res))


def values_of(script: str, lines: list[str], prefix: str, column: int = 0) -> list[float]:
    """Value `column` of the results of the commands that start with `prefix`."""
    return [float(r.split()[2 + column]) for c, r in paired(script, lines) if c.startswith(prefix)]
