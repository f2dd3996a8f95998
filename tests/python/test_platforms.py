"""The FMUs' other binaries, run here: win64 under Wine, ARM64 Linux under qemu-user,
each through the same C harness (tests/platforms/harness.c) as the linux64 binary,
with the same scripts of FMI calls; what they compute must equal linux64's within
1e-9 relative. darwin64 cannot run here: its Mach-O is checked instead (type,
architectures, exports, linked libraries), and so are the Windows DLL's exports and
imports."""

from __future__ import annotations

import io
import pathlib
import shutil
import struct
import subprocess
import zipfile

import platform_harness as ph
import pytest
from fmpy import read_model_description
from test_fmu import FMI3_FUNCTIONS, ME_FUNCTIONS

from conftest import built_fmu, needs_fmi3_abi
from validation.studies import cosim

REL = 1e-9
H = 0.01
ENGINE_OUT = ["p_ac", "x_wg", "p_wg", "p_im", "omega_tc", "Tq_e"]
CONTROLLER_OUT = ["u_wg", "u_ff", "u_fb", "u_i", "p_ref_filtered"]
RUN_ON = [ph.WIN64, ph.AARCH64_LINUX]


def uri(platform: ph.Platform, unzipdir: str) -> str:
    return "file://" + platform.uri_path(pathlib.Path(unzipdir) / "resources") + "/"


def resources(platform: ph.Platform, fmu) -> str:
    """What the FMU's Instantiate takes for its resources: FMI 2.0 a file: URI, FMI 3.0
    a folder path."""
    if fmu.fmi == 3:
        return platform.folder_path(pathlib.Path(fmu.unzipdir) / "resources")
    return uri(platform, fmu.unzipdir)


def vrs(fmu, names) -> str:
    return " ".join(str(fmu.vr[n]) for n in names)


def started(
    fmu, slot: int, name: str, u_wg: float, resources: str, kind: str = "cs", lib: int = 0
) -> list[str]:
    """Instantiate `fmu` into `slot` and initialize it at (u_wg, WOT, 2500 rpm)."""
    v = fmu.vr
    inst = "inst3" if fmu.fmi == 3 else "inst"
    return [
        f"{inst} {slot} {lib} {name} {kind} {fmu.md.guid} {resources}",
        f"setup {slot} 0 -",
        f"enter {slot}",
        f"setr {slot} {v['u_wg']} {u_wg} {v['throttle']} 100 {v['speed']} 2500",
        f"exit {slot}",
    ]


def stepping(fmu, slot: int, t0: float, n: int, u_wg: float) -> list[str]:
    """n steps of H from t0 with u_wg held, the outputs after each."""
    lines = [f"setr {slot} {fmu.vr['u_wg']} {u_wg}"]
    for k in range(n):
        lines += [f"step {slot} {t0 + k * H!r} {H}", f"getr {slot} {vrs(fmu, ENGINE_OUT)}"]
    return lines


def engine_script(fmu, resources: str) -> str:
    """Co-Simulation: 20 s of the standard square wave (30/60 %, 4 s period); FMUstate
    get/set and serialization into a second instance, corrupt bytes; the CS directional
    derivatives; the full 100 s standard transient's last p_ac; Model Exchange states,
    derivatives, nominals and directional derivatives."""
    v = fmu.vr
    s = started(fmu, 0, "engine", 30.0, resources)
    s.append(f"getr 0 {vrs(fmu, ENGINE_OUT)}")
    for p in range(5):
        s += stepping(fmu, 0, 4.0 * p, 200, 30.0)
        s += stepping(fmu, 0, 4.0 * p + 2.0, 200, 60.0)
    s += ["sget 0 0"] + stepping(fmu, 0, 20.0, 100, 45.0)
    s += ["sset 0 0"] + stepping(fmu, 0, 20.0, 100, 45.0)
    s += ["ser 0 0 0"] + started(fmu, 1, "second", 80.0, resources)
    s += ["deser 1 0 1", "sset 1 1"] + stepping(fmu, 1, 20.0, 100, 45.0)
    s += ["flip 0 40", "deser 1 0 2", "reset 1", "cut 0 1", "deser 1 0 3"]
    outs, ins = vrs(fmu, ["p_ac", "x_wg"]), vrs(fmu, ["u_wg", "speed"])
    s += [f"dd 0 2 {outs} 2 {ins} 1 0", f"dd 0 2 {outs} 2 {ins} 0 1"]
    s += started(fmu, 2, "transient", 30.0, resources)
    s.append(f"square 2 {v['u_wg']} 30 60 200 {H} 10000 {v['p_ac']}")
    ders = [x.name for x in fmu.md.modelVariables if x.name.startswith("der(")]
    n = len(ders)
    dd = f"{vrs(fmu, ders[:2] + ['p_ac'])} 2 {vrs(fmu, ['u_wg', 'p_ac'])}"
    s += started(fmu, 3, "me", 45.0, resources, "me")
    s += [
        "event 3",
        "cont 3",
        f"x 3 {n}",
        f"nom 3 {n}",
        f"dx 3 {n}",
        "time 3 0.5",
        f"dx 3 {n}",
        f"dd 3 3 {dd} 1 0",
        f"dd 3 3 {dd} 0 1",
    ]
    s += ["term 0", "free 0", "free 1", "free 2", "free 3"]
    return "\n".join(s) + "\n"


def loop_script(engine, controller, engine_res: str, controller_res: str) -> str:
    """The controller (library 1) driving the engine (library 0): p_ref 150 -> 180 kPa
    at 1 s, 2500 rpm, 3 s; at each communication point the controller gets p_ac and
    steps, then its u_wg goes to the engine, which steps (the order of validation's own
    loop, validation/control/loop.py)."""
    e, c = engine.vr, controller.vr
    s = [
        f"inst 0 1 ctl cs {controller.md.guid} {controller_res}",
        "setup 0 0 -",
        "enter 0",
        f"setr 0 {c['p_ref']} 150000 {c['p_ac']} 150000 {c['speed']} 2500",
        "exit 0",
        f"inst 1 0 engine cs {engine.md.guid} {engine_res}",
        "setup 1 0 -",
        "enter 1",
        f"copy 0 {c['u_wg']} 1 {e['u_wg']}",
        f"setr 1 {e['throttle']} 100 {e['speed']} 2500",
        "exit 1",
    ]
    for k in range(300):
        t = k * H
        s += [
            f"copy 1 {e['p_ac']} 0 {c['p_ac']}",
            f"setr 0 {c['p_ref']} {150000 if k < 100 else 180000}",
            f"step 0 {t!r} {H}",
            f"copy 0 {c['u_wg']} 1 {e['u_wg']}",
            f"step 1 {t!r} {H}",
            f"getr 1 {e['p_ac']}",
            f"getr 0 {vrs(controller, CONTROLLER_OUT)}",
        ]
    return "\n".join(s + ["free 0", "free 1"]) + "\n"


def assert_same(lines: list[str], reference: list[str], what: str) -> float:
    """Every result line equal in command and status to linux64's, every value within
    REL of it; returns the largest difference. A value is compared relative to itself,
    or, where it passes near zero, to a millionth of its signal's largest magnitude
    in the run (the controller's integral part and feedback cross zero); a state
    derivative relative to its state's nominal per second (near a steady state it is
    a residual; the `nom` line comes before)."""
    a, b = ph.results(lines), ph.results(reference)
    assert len(a) == len(b), f"{what}: {len(a)} result lines, linux64 {len(b)}"
    signal = lambda ys, k: (ys[0], len(ys), k)  # noqa: E731  (command, width, column)
    largest: dict = {}
    for y in b:
        ys = y.split()
        for k, q in enumerate(ys[2:]):
            try:
                largest[signal(ys, k)] = max(largest.get(signal(ys, k), 0.0), abs(float(q)))
            except ValueError:
                pass
    worst, nominals = 0.0, []
    for i, (x, y) in enumerate(zip(a, b)):
        xs, ys = x.split(), y.split()
        assert xs[:2] == ys[:2], f"{what} line {i}: {x!r} vs linux64 {y!r}"
        if xs[0] in ("load", "ser", "clock", "inst"):
            assert xs[0] == "clock" or xs == ys, f"{what} line {i}: {x!r} vs linux64 {y!r}"
            continue
        if xs[0] == "nom":
            nominals = [float(q) for q in ys[2:]]
        for k, (p, q) in enumerate(zip(xs[2:], ys[2:])):
            fp, fq = float(p), float(q)
            floor = nominals[k] if xs[0] == "dx" else 1e-6 * largest[signal(ys, k)]
            d = 0.0 if fp == fq else abs(fp - fq) / max(abs(fq), floor, 1e-300)
            assert d <= REL, f"{what} line {i}: {x!r} vs linux64 {y!r} ({d:.2e})"
            worst = max(worst, d)
    return worst


def largest_relative(
    script: str, lines: list[str], reference: list[str], prefix: str, column: int = 0
) -> float:
    """The largest relative difference of one signal (pure, no floor)."""
    a = ph.values_of(script, lines, prefix, column)
    b = ph.values_of(script, reference, prefix, column)
    return max(abs(x - y) / abs(y) for x, y in zip(a, b))


def command_lines(lines: list[str], command: str) -> list[str]:
    return [ln for ln in ph.results(lines) if ln.split()[0] == command]


@pytest.fixture(scope="module")
def engine(tmp_path_factory):
    return built_fmu("WastegateEngine", tmp_path_factory)


@pytest.fixture(scope="module")
def big(tmp_path_factory):
    return built_fmu("WastegateEngineBigTurbo", tmp_path_factory)


@pytest.fixture(scope="module")
def ctl(tmp_path_factory):
    return built_fmu("BoostController", tmp_path_factory)


@pytest.fixture(scope="module")
def linux_engine_run(engine):
    lib = ph.fmu_library(engine.unzipdir, ph.LINUX64, engine.name)
    return ph.LINUX64.run([lib], engine_script(engine, uri(ph.LINUX64, engine.unzipdir)))


@pytest.fixture(scope="module")
def linux_loop_run(engine, ctl):
    return run_loop(ph.LINUX64, engine, ctl)


def run_loop(platform: ph.Platform, engine, ctl) -> list[str]:
    libs = [
        ph.fmu_library(engine.unzipdir, platform, engine.name),
        ph.fmu_library(ctl.unzipdir, platform, ctl.name),
    ]
    script = loop_script(engine, ctl, uri(platform, engine.unzipdir), uri(platform, ctl.unzipdir))
    return platform.run(libs, script)


def test_the_scripts_on_linux64_do_what_they_say(engine, ctl, linux_engine_run, linux_loop_run):
    """The reference run itself: no call fails but the corrupt FMUstates, restoring an
    FMUstate repeats the run bit for bit (also in a second instance), p_ac moves, and
    the loop follows the reference step."""
    lines = linux_engine_run
    script = engine_script(engine, uri(ph.LINUX64, engine.unzipdir))
    assert lines[0] == "load 0 cs+me 2.0 default"
    pairs = ph.paired(script, lines)
    failed = [(c, r) for c, r in pairs if int(r.split()[1]) > 1 and not c.startswith("deser")]
    assert failed == []
    assert [r.split()[1] for c, r in pairs if c.startswith("deser")] == ["0", "3", "3"]
    first = [r for c, r in pairs if c.startswith("getr 0 ")]
    after_state = first[-200:]  # 100 steps, then the same 100 again
    assert after_state[:100] == after_state[100:]
    assert [r for c, r in pairs if c.startswith("getr 1 ")] == after_state[:100]
    p_ac = ph.values_of(script, lines, "getr 0 ")
    assert 1.3e5 < min(p_ac) < 1.7e5 < max(p_ac) < 2.6e5
    loop_script_ = loop_script(
        engine, ctl, uri(ph.LINUX64, engine.unzipdir), uri(ph.LINUX64, ctl.unzipdir)
    )
    boost = ph.values_of(loop_script_, linux_loop_run, "getr 1 ")
    assert abs(boost[-1] - 180e3) < 1e3, f"boost {boost[-1]:.0f} Pa after 3 s"
    assert max(boost[:100]) < 151e3 and min(boost[:100]) > 149e3  # at rest before 1 s


@pytest.mark.parametrize("platform", RUN_ON, ids=lambda p: p.name)
def test_the_engine_computes_what_linux64_computes(platform, engine, linux_engine_run):
    """CS stepping, FMUstate and serialization, directional derivatives, the standard
    transient, Model Exchange: the same calls, the same statuses, the same values."""
    lib = ph.fmu_library(engine.unzipdir, platform, engine.name)
    lines = platform.run([lib], engine_script(engine, uri(platform, engine.unzipdir)))
    assert lines[0] == "load 0 cs+me 2.0 default"
    worst = assert_same(lines, linux_engine_run, platform.name)
    script = engine_script(engine, uri(ph.LINUX64, engine.unzipdir))
    p_ac = largest_relative(script, lines, linux_engine_run, "getr 0 ")
    print(
        f"{platform.name}: engine, largest difference from linux64 {worst:.2e}, "
        f"p_ac {p_ac:.2e} relative"
    )


@pytest.mark.parametrize("platform", RUN_ON, ids=lambda p: p.name)
def test_the_controller_drives_the_engine_as_on_linux64(platform, engine, ctl, linux_loop_run):
    lines = run_loop(platform, engine, ctl)
    assert lines[1] == "load 0 cs 2.0 default"
    worst = assert_same(lines, linux_loop_run, platform.name)
    script = loop_script(
        engine, ctl, uri(ph.LINUX64, engine.unzipdir), uri(ph.LINUX64, ctl.unzipdir)
    )
    p_ac = largest_relative(script, lines, linux_loop_run, "getr 1 ")
    u_wg = largest_relative(script, lines, linux_loop_run, "getr 0 ")
    print(
        f"{platform.name}: closed loop, largest difference from linux64 {worst:.2e}, "
        f"p_ac {p_ac:.2e}, u_wg {u_wg:.2e} relative"
    )


@pytest.mark.parametrize("platform", RUN_ON, ids=lambda p: p.name)
def test_the_reference_fmu_loads_and_steps(platform, tmp_path_factory):
    ref = built_fmu("BoostReference", tmp_path_factory)
    script = (
        f"inst 0 0 ref cs {ref.md.guid} {uri(platform, ref.unzipdir)}\nsetup 0 0 -\n"
        f"enter 0\nsetr 0 {ref.vr['p_ref_end']} 180000 {ref.vr['p_ref_time']} 1\nexit 0\n"
        + "".join(f"step 0 {k * H!r} {H}\ngetr 0 {ref.vr['p_ref']}\n" for k in range(120))
    )
    lines = platform.run([ph.fmu_library(ref.unzipdir, platform, ref.name)], script)
    p_ref = ph.values_of(script, lines, "getr 0 ")
    assert p_ref[98] == 150e3 and p_ref[99] == 180e3


# --- resource URIs on Windows (RFC 8089, Appendix E), with the big-turbo set ---------


def wine_resource_uris(big, tmp_path) -> dict[str, str]:
    """The big-turbo FMU's resources at C:\\fmu dir\\resources\\ of the Wine prefix and
    on the UNC share \\\\fileserver\\share (Wine maps a UNC share to the folder that
    dosdevices/unc/<server>/<share> links to); the URIs that name them."""
    drive_c = ph.WINE_PREFIX / "drive_c"
    if not drive_c.is_dir():  # a first Wine run creates the prefix
        ph.WIN64.run([ph.fmu_library(big.unzipdir, ph.WIN64, big.name)], "")
    local = drive_c / "fmu dir" / "resources"
    shutil.rmtree(local.parent, ignore_errors=True)
    shutil.copytree(pathlib.Path(big.unzipdir) / "resources", local)
    share = tmp_path / "share"
    shutil.copytree(pathlib.Path(big.unzipdir) / "resources", share / "fmu dir" / "resources")
    unc = ph.WINE_PREFIX / "dosdevices" / "unc" / "fileserver"
    unc.mkdir(parents=True, exist_ok=True)
    link = unc / "share"
    if link.is_symlink() or link.exists():
        link.unlink()
    link.symlink_to(share)
    return {
        "drive": "file:///C:/fmu%20dir/resources/",
        "localhost": "file://localhost/C:/fmu%20dir/resources/",
        "drive-bar": "file:///c|/fmu%20dir/resources/",
        "unc-host": "file://fileserver/share/fmu%20dir/resources/",
        "unc-path": "file:////fileserver/share/fmu%20dir/resources/",
        "Z-drive": uri(ph.WIN64, big.unzipdir),
    }


def steady_p_ac(platform, fmu, resources: str, lib: pathlib.Path) -> tuple[float, list[str]]:
    lines = platform.run(
        [lib],
        "\n".join(started(fmu, 0, "r", 30.0, resources) + [f"getr 0 {fmu.vr['p_ac']}", "free 0"])
        + "\n",
    )
    assert [r.split()[1] for r in ph.results(lines)[1:]] == ["0"] * 7, lines
    return float(command_lines(lines, "getr")[0].split()[2]), [
        ln for ln in lines if ln.startswith("log ")
    ]


def test_windows_reads_the_parameter_set_from_every_rfc_8089_uri(big, engine, tmp_path):
    """Under Wine, the big-turbo FMU initializes on its own parameters.json, read
    through each kind of file: URI (it refuses to instantiate on any other data), to
    the value linux64 computes from the same file; the baseline (the built-in set
    without resources) differs by kilopascals."""
    linux_big, _ = steady_p_ac(
        ph.LINUX64,
        big,
        uri(ph.LINUX64, big.unzipdir),
        ph.fmu_library(big.unzipdir, ph.LINUX64, big.name),
    )
    baseline, _ = steady_p_ac(
        ph.LINUX64,
        engine,
        uri(ph.LINUX64, engine.unzipdir),
        ph.fmu_library(engine.unzipdir, ph.LINUX64, engine.name),
    )
    assert abs(linux_big - baseline) > 1e3, (linux_big, baseline)
    dll = ph.fmu_library(big.unzipdir, ph.WIN64, big.name)
    for kind, u in wine_resource_uris(big, tmp_path).items():
        p_ac, logs = steady_p_ac(ph.WIN64, big, u, dll)
        assert logs == [], f"{kind} {u}: {logs}"
        assert abs(p_ac - linux_big) <= REL * linux_big, f"{kind} {u}: {p_ac} vs {linux_big}"
    # A share that does not exist: nothing is read, and the big-turbo FMU (whose GUID
    # names its parameter set) refuses to run on the built-in baseline.
    lines = ph.WIN64.run(
        [dll], f"inst 0 0 r cs {big.md.guid} file://nosuchserver/share/resources/\n"
    )
    assert "inst 3 null" in lines and any("not a readable folder" in ln for ln in lines), lines
    # The same share with the baseline FMU: a warning, and its built-in set.
    base_dll = ph.fmu_library(engine.unzipdir, ph.WIN64, engine.name)
    p_ac, logs = steady_p_ac(ph.WIN64, engine, "file://nosuchserver/share/resources/", base_dll)
    assert abs(p_ac - baseline) <= REL * baseline and any(
        "not a readable folder" in ln for ln in logs
    ), logs


# --- binaries checked, not run: exports and libraries ----------------------------------

FMI2_CS = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
]


def fmi_functions(fmu) -> set[str]:
    me = ME_FUNCTIONS if fmu.md.modelExchange is not None else set()
    return set(FMI2_CS) | me | FMI3_FUNCTIONS


# What zig's linkers add that cannot be hidden (zig 0.17 ignores the export list of
# rustc for COFF and Mach-O): Rust's unwinder personality and its empty-panic
# static (the FMU catches panics, so it unwinds), the Mach-O header symbols ld64
# would keep private, and the MinGW runtime's exports. Everything else of Rust's is
# internal (LTO), so this list is closed: a new symbol fails the test.
MACHO_RUNTIME = {"___dso_handle", "__mh_dylib_header", "_rust_eh_personality"}
PE_RUNTIME = {
    "_CRT_INIT",
    "__mingw_module_is_dll",
    "__unw_getcontext",
    "unw_getcontext",
    "atexit",
    "rust_eh_personality",
}
EMPTY_PANIC = "3std9panicking11EMPTY_PANIC"


def without_empty_panic(names: set[str]) -> set[str]:
    return {n for n in names if not n.endswith(EMPTY_PANIC)}


def uleb(b: bytes, i: int) -> tuple[int, int]:
    value = shift = 0
    while True:
        byte = b[i]
        i += 1
        value |= (byte & 0x7F) << shift
        shift += 7
        if byte < 0x80:
            return value, i


def export_trie(b: bytes, start: int) -> set[str]:
    """The names in a Mach-O export trie (dyld's table of exported symbols)."""
    names, stack = set(), [(start, "")]
    while stack:
        node, prefix = stack.pop()
        size, i = uleb(b, node)
        if size:
            names.add(prefix)
        i += size
        count, i = b[i], i + 1
        for _ in range(count):
            end = b.index(b"\0", i)
            edge = b[i:end].decode()
            child, i = uleb(b, end + 1)
            stack.append((start + child, prefix + edge))
    return names


CPU = {0x01000007: "x86_64", 0x0100000C: "arm64"}
LC_LOAD_DYLIBS = {0xC, 0x18 | 0x80000000, 0x1F | 0x80000000, 0x20}
LC_DYLD_INFO_ONLY, LC_DYLD_EXPORTS_TRIE, LC_BUILD_VERSION = 0x80000022, 0x80000033, 0x32


def macho_slice(b: bytes) -> dict:
    """Type, CPU, exported symbols, linked libraries and minimum macOS of a thin
    64-bit Mach-O."""
    magic, cpu, _sub, filetype, ncmds, _size, _flags, _ = struct.unpack_from("<8I", b, 0)
    assert magic == 0xFEEDFACF, hex(magic)
    info = {
        "cpu": CPU.get(cpu, hex(cpu)),
        "filetype": filetype,
        "libraries": [],
        "exports": set(),
        "minos": None,
    }
    at = 32
    for _ in range(ncmds):
        cmd, size = struct.unpack_from("<2I", b, at)
        if cmd in LC_LOAD_DYLIBS:
            (name_at,) = struct.unpack_from("<I", b, at + 8)
            name = b[at + name_at : at + size].split(b"\0")[0].decode()
            info["libraries"].append(name)
        elif cmd == LC_DYLD_INFO_ONLY:
            off, length = struct.unpack_from("<2I", b, at + 40)
            if length:
                info["exports"] = export_trie(b, off)
        elif cmd == LC_DYLD_EXPORTS_TRIE:
            off, length = struct.unpack_from("<2I", b, at + 8)
            info["exports"] = export_trie(b, off)
        elif cmd == LC_BUILD_VERSION:
            (minos,) = struct.unpack_from("<I", b, at + 12)
            info["minos"] = (minos >> 16, (minos >> 8) & 0xFF)
        at += size
    return info


def macho_slices(path: str) -> list[dict]:
    b = pathlib.Path(path).read_bytes()
    magic, n = struct.unpack_from(">2I", b, 0)
    assert magic == 0xCAFEBABE, f"{path}: not a universal Mach-O ({magic:#x})"
    slices = []
    for k in range(n):
        cpu, _sub, off, size, align = struct.unpack_from(">5I", b, 8 + 20 * k)
        assert off % (1 << align) == 0 and off + size <= len(b)
        s = macho_slice(b[off : off + size])
        assert s["cpu"] == CPU[cpu]
        slices.append(s)
    return slices


def test_darwin64_is_a_universal_dylib_exporting_the_fmi_functions_and_linking_libsystem(any_fmu):
    """darwin64 (built and checked, not run here): x86_64 and arm64 slices, each a
    dylib (MH_DYLIB) for macOS 11 or later that exports exactly the FMI functions
    (plus the closed list above) and links only libSystem."""
    path = pathlib.Path(any_fmu.unzipdir) / "binaries" / "darwin64" / f"{any_fmu.name}.dylib"
    slices = macho_slices(str(path))
    assert sorted(s["cpu"] for s in slices) == ["arm64", "x86_64"]
    for s in slices:
        assert s["filetype"] == 6, s["filetype"]  # MH_DYLIB
        assert s["minos"] == (11, 0), s["minos"]
        assert s["libraries"] == ["/usr/lib/libSystem.B.dylib"], s["libraries"]
        fmi = {"_" + f for f in fmi_functions(any_fmu)}
        assert without_empty_panic(s["exports"]) == fmi | MACHO_RUNTIME, sorted(
            without_empty_panic(s["exports"]) ^ (fmi | MACHO_RUNTIME)
        )


def pe_tables(path: pathlib.Path) -> tuple[set[str], set[str]]:
    """(exported names, imported DLLs) of a PE DLL, from binutils' objdump."""
    out = subprocess.run(
        ["objdump", "-p", str(path)], check=True, capture_output=True, text=True
    ).stdout
    exports = set()
    if "[Ordinal/Name Pointer] Table" in out:
        table = out.split("[Ordinal/Name Pointer] Table", 1)[1].split("\n\n", 1)[0]
        exports = {ln.split()[-1] for ln in table.splitlines() if "]" in ln}
    dlls = {ln.split(":", 1)[1].strip() for ln in out.splitlines() if "DLL Name:" in ln}
    return exports, dlls


def test_win64_exports_the_fmi_functions_and_imports_only_windows_dlls(any_fmu):
    dll = pathlib.Path(any_fmu.unzipdir) / "binaries" / "win64" / f"{any_fmu.name}.dll"
    exports, dlls = pe_tables(dll)
    assert without_empty_panic(exports) == fmi_functions(any_fmu) | PE_RUNTIME, sorted(
        without_empty_panic(exports) ^ (fmi_functions(any_fmu) | PE_RUNTIME)
    )
    system = {
        "kernel32.dll",
        "ntdll.dll",
        "bcryptprimitives.dll",
        "ws2_32.dll",
        "userenv.dll",
        "advapi32.dll",
        "msvcrt.dll",
    }
    odd = {d for d in dlls if d.lower() not in system and not d.lower().startswith("api-ms-win-")}
    assert odd == set(), odd


def test_the_aarch64_linux_binaries_export_the_fmi_functions_only(any_fmu):
    lib = ph.cross_library(ph.AARCH64_LINUX, any_fmu.name)
    out = subprocess.run(
        ["nm", "-D", "--defined-only", str(lib)], check=True, capture_output=True, text=True
    ).stdout
    assert {ln.split()[-1] for ln in out.splitlines() if ln.strip()} == fmi_functions(any_fmu)


# --- the system: the .ssp's copies and the container FMU -------------------------------


def binaries_of(fmu_bytes_or_path) -> dict[str, bytes]:
    src = (
        io.BytesIO(fmu_bytes_or_path) if isinstance(fmu_bytes_or_path, bytes) else fmu_bytes_or_path
    )
    with zipfile.ZipFile(src) as z:
        return {n: z.read(n) for n in z.namelist() if n.startswith("binaries/")}


def test_the_ssp_carries_the_fmus_with_every_platform(tmp_path_factory):
    ssp = ph.ROOT / "target" / "fmu" / "BoostLoop.ssp"
    with zipfile.ZipFile(ssp) as z:
        inner = {n: z.read(n) for n in z.namelist() if n.endswith(".fmu")}
    assert inner, "no FMU inside BoostLoop.ssp"
    for name, data in inner.items():
        own = binaries_of(ph.ROOT / "target" / "fmu" / pathlib.Path(name).name)
        assert binaries_of(data) == own, name
        assert {pathlib.PurePosixPath(n).parent.name for n in own} == {
            "linux64",
            "win64",
            "darwin64",
        }, name


def test_the_container_fmu_runs_under_wine_as_on_linux64(tmp_path):
    """BoostLoop.fmu (fmu-manipulation-toolbox's container): its win64 runtime runs the
    embedded win64 FMUs under Wine; the P10 step (150 -> 180 kPa at 1 s) for 2 s in
    1 ms steps gives engine.p_ac and controller.u_wg as linux64's container does."""
    fmu = cosim.build_container(tmp_path / "BoostLoop.fmu")
    unzipdir = tmp_path / "BoostLoop"
    zipfile.ZipFile(fmu).extractall(unzipdir)
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outs = f"{vr['engine.p_ac']} {vr['controller.u_wg']}"

    def script(platform: ph.Platform) -> str:
        s = [
            f"inst 0 0 loop cs {md.guid} {uri(platform, str(unzipdir))}",
            "setup 0 0 -",
            "enter 0",
            "exit 0",
        ]
        for k in range(2000):
            s.append(f"step 0 {k * 0.001!r} 0.001")
            if k % 50 == 49:
                s.append(f"getr 0 {outs}")
        return "\n".join(s + ["free 0"]) + "\n"

    ext = {"linux64": "so", "win64": "dll"}
    runs = {
        p.name: p.run([unzipdir / "binaries" / p.name / f"BoostLoop.{ext[p.name]}"], script(p))
        for p in (ph.LINUX64, ph.WIN64)
    }
    boost = ph.values_of(script(ph.LINUX64), runs["linux64"], "getr 0 ")
    assert boost[-1] > 175e3 and max(boost[:19]) < 151e3, boost
    worst = assert_same(runs["win64"], runs["linux64"], "win64 container")
    print(f"win64 container: largest difference from linux64 {worst:.2e}")


# --- the FMI 3.0 functions of the same binaries --------------------------------------


@pytest.fixture(scope="module")
def engine3(tmp_path_factory):
    return built_fmu("WastegateEngine", tmp_path_factory, fmi=3)


def fmi3_engine_run(platform: ph.Platform, engine3) -> list[str]:
    """The engine script through the FMI 3.0 functions of the FMI 3.0 FMU's binary for
    `platform`, with the inst3 lines written as inst (what an FMI 2.0 run prints)."""
    lib = ph.fmu_library(engine3.unzipdir, platform, engine3.name, fmi=3)
    lines = platform.run([lib], engine_script(engine3, resources(platform, engine3)))
    return [ln.replace("inst3 ", "inst ", 1) for ln in lines]


@needs_fmi3_abi
def test_fmi3_on_linux64_computes_what_fmi2_computes(engine3, linux_engine_run):
    """The whole engine script (CS stepping, FMUstates and their corrupt bytes,
    directional derivatives, the standard transient, Model Exchange) through the FMI 3.0
    functions prints what the FMI 2.0 functions print, bit for bit."""
    lines = fmi3_engine_run(ph.LINUX64, engine3)
    assert ph.results(lines) == ph.results(linux_engine_run)


@needs_fmi3_abi
@pytest.mark.parametrize("platform", RUN_ON, ids=lambda p: p.name)
def test_fmi3_on_other_platforms_computes_what_linux64_computes(platform, engine3):
    """The FMI 3.0 binaries the FMI 3.0 FMU ships for Windows (under Wine) and ARM64 Linux
    (under qemu), through the FMI 3.0 functions: linux64's values within REL."""
    reference = fmi3_engine_run(ph.LINUX64, engine3)
    worst = assert_same(fmi3_engine_run(platform, engine3), reference, f"{platform.name} fmi3")
    print(f"{platform.name}: FMI 3.0 engine, largest difference from linux64 {worst:.2e}")


@needs_fmi3_abi
@pytest.mark.parametrize("fmi", [2, 3])
def test_the_engine_script_is_clean_under_memcheck(fmi, engine, engine3, linux_engine_run):
    """The whole engine script (CS, FMUstates with their corrupt and truncated bytes,
    directional derivatives, the 100 s transient, Model Exchange) through the FMI `fmi`
    functions of the linux64 binary under valgrind's memcheck: no memory error and no
    definite leak (else the harness exits with MEMCHECK_EXIT and `run` raises), and the
    values are the native run's, bit for bit."""
    fmu = engine3 if fmi == 3 else engine
    lib = ph.fmu_library(fmu.unzipdir, ph.LINUX64, fmu.name, fmi=fmi)
    lines = ph.LINUX64_MEMCHECK.run(
        [lib], engine_script(fmu, resources(ph.LINUX64, fmu)), timeout=1200
    )
    lines = [ln.replace("inst3 ", "inst ", 1) for ln in lines]
    assert ph.results(lines) == ph.results(linux_engine_run)


def test_the_closed_loop_is_clean_under_memcheck(engine, ctl, linux_loop_run):
    """The controller driving the engine (two FMU binaries in one process) under
    memcheck: no memory error, no definite leak, the native run's values."""
    assert ph.results(run_loop(ph.LINUX64_MEMCHECK, engine, ctl)) == ph.results(linux_loop_run)
