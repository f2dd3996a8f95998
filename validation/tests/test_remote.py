"""BoostLoop in Ecos with its engine behind proxyfmu (validation/README.md, "Remote
instances"): in a process of its own (``proxyfmu://localhost``) and on a ``proxyfmu boot``
server on 127.0.0.1; the traces are those of the engine in Ecos' own process, and a
remote that is closed, dies or stops answering gives :class:`RemoteInstanceError` within
a bounded time.

The boot server binds every interface and has no authentication, so its tests run it in
a private network namespace (``unshare -n``: only a loopback of its own), as this file
run as a script (:func:`_scenario`), together with the Ecos run against it. Every process
a test starts is in a session of its own and stopped by its id; each wait is bounded.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from validation.studies import cosim

#: The boot server's port inside the private network namespace (no other user there).
BOOT_PORT = 9123
#: Bound [s] on one scenario; the isolated runs' own bound; the run that loses its remote.
SCENARIO_S, RUN_S, LONG_T_POST = 120.0, 60.0, 30.0


def _built():
    try:
        cosim.check_built()
        cosim.proxyfmu_exe()
    except (cosim.SystemMissing, cosim.RemoteInstanceError) as exc:
        pytest.skip(str(exc))


@pytest.fixture(scope="module")
def in_process():
    """The system in Ecos with every FMU in this process: the full P10 run and a short one."""
    _built()
    return cosim.run_ecos(), cosim.run_ecos(t_post=2.0)


def _same(a, b):
    return np.array_equal(a.p_ac, b.p_ac, equal_nan=True) and np.array_equal(a.u_wg, b.u_wg)


def _descendants(root: int) -> list[tuple[int, str]]:
    """(pid, command name) of every descendant of ``root`` (from /proc)."""
    kids: dict[int, list] = {}
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
        except OSError:
            continue
        comm, rest = (
            stat[stat.index("(") + 1 : stat.rindex(")")],
            stat[stat.rindex(")") + 2 :].split(),
        )
        kids.setdefault(int(rest[1]), []).append((int(d.name), comm))
    out, todo = [], [root]
    while todo:
        for child in kids.get(todo.pop(), []):
            out.append(child)
            todo.append(child[0])
    return out


def _instances(root: int) -> list[int]:
    """The proxyfmu instance processes (``proxyfmu --fmu ... --instanceName ...``; not
    the short ``proxyfmu -v`` Ecos runs first, nor their ``unzip``) below ``root``."""
    out = []
    for pid, comm in _descendants(root):
        try:
            cmd = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if comm == "proxyfmu" and b"--instanceName" in cmd:
            out.append(pid)
    return out


def _free_port() -> int:
    """A port below 32768 that nothing listens on (Ecos 0.7.2 reads a port as a 16-bit
    signed number: 39869 becomes -25667)."""
    for port in range(23000, 32000, 7):
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", port))
            except OSError:
                continue
            return port
    raise RuntimeError("no free port in 23000-32000")


def _wait(probe, timeout: float, what: str):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        got = probe()
        if got:
            return got
        time.sleep(0.05)
    raise TimeoutError(what)


def _lose_instance(system: Path, find, sig, timeout: float) -> dict:
    """Run ``system`` isolated (a long run), send ``sig`` to the instance process ``find()``
    gives once it runs; {"error": the RemoteInstanceError's text or None, "seconds": from
    the signal to the run's end}."""
    box: dict = {}

    def run():
        try:
            cosim.run_ecos_isolated(system, timeout=timeout, t_post=LONG_T_POST)
            box["error"] = None
        except cosim.RemoteInstanceError as exc:
            box["error"] = str(exc)
        box["end"] = time.monotonic()

    t = threading.Thread(target=run, daemon=True)
    t.start()
    pid = _wait(find, 30.0, "no proxyfmu instance appeared")[0]
    time.sleep(0.5)  # into the run
    os.kill(pid, sig)
    t_sig = time.monotonic()
    t.join(timeout + 30.0)
    if sig == signal.SIGSTOP:  # the stopped instance: ended here
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    return {"error": box.get("error"), "seconds": box["end"] - t_sig if "end" in box else None}


# -- the engine in a process of its own (proxyfmu://localhost) ----------------------------------


def test_engine_in_its_own_process_gives_identical_traces(in_process, tmp_path):
    system = cosim.remote_engine_system(tmp_path / "system", cosim.proxyfmu_uri())
    assert (
        'source="proxyfmu://localhost?file=resources/WastegateEngine.fmu"'
        in (system / "SystemStructure.ssd").read_text()
    )
    tr = cosim.run_ecos_isolated(system, timeout=RUN_S)
    assert _same(tr, in_process[0]) and len(tr.p_ac) == len(in_process[0].p_ac) > 600


def test_closed_port_is_a_clear_error(tmp_path):
    _built()
    port = _free_port()
    system = cosim.remote_engine_system(tmp_path / "system", cosim.proxyfmu_uri("127.0.0.1", port))
    t0 = time.monotonic()
    with pytest.raises(cosim.RemoteInstanceError, match=f"Failed to connect to: 127.0.0.1:{port}"):
        cosim.run_ecos_isolated(system, timeout=RUN_S)
    assert time.monotonic() - t0 < 20.0


def test_local_instance_killed_mid_run_is_a_clear_error(tmp_path):
    """Ecos' own process crashes (SIGSEGV) when its local instance dies: here only the
    isolated child does, and the caller gets the error."""
    _built()
    system = cosim.remote_engine_system(tmp_path / "system", cosim.proxyfmu_uri())
    got = _lose_instance(system, lambda: _instances(os.getpid()), signal.SIGKILL, RUN_S)
    assert got["error"] and "Ecos running" in got["error"], got
    assert got["seconds"] < 20.0, got


# -- the engine on a proxyfmu boot server on 127.0.0.1 (private network namespace) --------------


def _in_private_network(mode: str, tmp_path: Path) -> dict:
    """This file's :func:`_scenario` ``mode`` in a network namespace of its own; its JSON."""
    if os.geteuid() != 0 or shutil.which("unshare") is None or shutil.which("ip") is None:
        pytest.skip(
            "needs root, unshare and ip to keep the boot server in a private network namespace"
        )
    _built()
    cmd = [
        "unshare",
        "-n",
        "sh",
        "-c",
        'ip link set lo up && exec "$@"',
        "sh",
        sys.executable,
        str(Path(__file__).resolve()),
        mode,
        str(tmp_path),
    ]
    p = subprocess.Popen(
        cmd,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    try:
        out, err = p.communicate(timeout=SCENARIO_S)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait(10.0)
    assert p.returncode == 0, err.decode(errors="replace")[-3000:]
    return json.loads(out.decode().strip().splitlines()[-1])


def test_engine_on_a_boot_server_gives_identical_traces(in_process, tmp_path):
    got = _in_private_network("boot-ok", tmp_path)
    short = in_process[1]
    assert np.array_equal(np.array(got["p_ac"], dtype=float), short.p_ac, equal_nan=True)
    assert np.array_equal(np.array(got["u_wg"]), short.u_wg) and len(short.p_ac) > 200


def test_boot_instance_killed_mid_run_is_a_clear_error(tmp_path):
    got = _in_private_network("boot-die", tmp_path)
    assert got["error"] and "Ecos" in got["error"], got
    assert got["seconds"] < 20.0, got


def test_boot_instance_that_stops_answering_times_out(tmp_path):
    got = _in_private_network("boot-stop", tmp_path)
    assert got["error"] and "did not finish" in got["error"], got
    assert "within 5 s" in got["error"] and got["seconds"] < 20.0, got


def _scenario(mode: str, tmp: Path) -> dict:
    """In the private network namespace: a boot server on BOOT_PORT, and ``mode``:
    ``boot-ok`` (a short run), ``boot-die`` (its instance killed), ``boot-stop`` (its
    instance stopped: SIGSTOP, the run bounded to 5 s)."""
    system = cosim.remote_engine_system(tmp / "system", cosim.proxyfmu_uri("127.0.0.1", BOOT_PORT))
    log = tmp / "boot.log"
    with open(log, "wb") as f:
        boot = subprocess.Popen(
            [str(cosim.proxyfmu_exe()), "boot", "--port", str(BOOT_PORT)],
            stdin=subprocess.DEVNULL,
            stdout=f,
            stderr=subprocess.STDOUT,
            env=dict(os.environ, TMPDIR=str(tmp)),  # its unpacked FMUs
            cwd=tmp,
            start_new_session=True,
        )  # its instances' logs/
    try:
        _wait(lambda: b"serving on port" in log.read_bytes(), 20.0, "the boot server did not start")
        if mode == "boot-ok":
            tr = cosim.run_ecos_isolated(system, timeout=RUN_S, t_post=2.0)
            return {"p_ac": tr.p_ac.tolist(), "u_wg": tr.u_wg.tolist(), "wall_s": tr.wall_s}
        sig, timeout = {"boot-die": (signal.SIGKILL, RUN_S), "boot-stop": (signal.SIGSTOP, 5.0)}[
            mode
        ]
        return _lose_instance(system, lambda: _instances(boot.pid), sig, timeout)
    finally:
        try:
            os.killpg(boot.pid, signal.SIGKILL)  # the server and the instances it started
        except ProcessLookupError:
            pass
        boot.wait(10.0)


if __name__ == "__main__":
    print(json.dumps(_scenario(sys.argv[1], Path(sys.argv[2]))))
