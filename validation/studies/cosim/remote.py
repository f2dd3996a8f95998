"""Remote instances: a component of the system behind Ecos' proxyfmu, in a process of its
own (``proxyfmu://localhost``) or on a boot server (``proxyfmu://HOST:PORT``), and the
run of such a system in a child process bounded in time (:func:`run_ecos_isolated`).
"""

from __future__ import annotations

import html
import importlib.util
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from ...core.fmu import repo_root
from .ecos import run_ecos
from .system import check_built, system_dir
from .trace import LoopTrace

#: Bound [s] on one :func:`run_ecos_isolated` run unless the caller gives another.
ISOLATED_TIMEOUT_S = 120.0


class RemoteInstanceError(RuntimeError):
    """A system run with a component behind proxyfmu failed: the remote was not reached, its
    process died, Ecos reported an error, or the run did not end in time."""


def proxyfmu_exe() -> Path:
    """ecospy's ``proxyfmu`` executable: Ecos starts it for a ``proxyfmu://localhost``
    component, and ``proxyfmu boot --port N`` serves instances to other hosts. The ecospy
    wheel ships it without its execute bit (scripts/setup.sh sets it)."""
    exe = Path(importlib.util.find_spec("ecospy").origin).parent / "binaries" / "proxyfmu"
    if not os.access(exe, os.X_OK):
        raise RemoteInstanceError(
            f"{exe} is not executable (the ecospy wheel ships it without its "
            f"execute bit): run scripts/setup.sh, or chmod +x {exe}"
        )
    return exe


def proxyfmu_uri(
    host: str = "localhost", port: int | None = None, fmu: str = "resources/WastegateEngine.fmu"
) -> str:
    """The .ssd source of a component behind proxyfmu: ``proxyfmu://localhost?file=FMU`` (an
    instance in a process of its own, started by Ecos on this host), or
    ``proxyfmu://HOST:PORT?file=FMU`` (an instance on the ``proxyfmu boot --port PORT``
    server at HOST, which receives the FMU's bytes from Ecos). ``fmu``: relative to the
    system's folder."""
    where = host if port is None else f"{host}:{int(port)}"
    return f"proxyfmu://{where}?file={fmu}"


def remote_engine_system(out: Path, uri: str, component: str = "engine") -> Path:
    """A copy of the built system (:func:`system_dir`) in ``out`` in which Ecos loads
    ``component`` from ``uri`` (:func:`proxyfmu_uri`); ``run_ecos(path=out)`` or
    :func:`run_ecos_isolated` runs it. Returns ``out``."""
    check_built()
    out = Path(out)
    shutil.copytree(system_dir(), out, dirs_exist_ok=True)
    ssd = out / "SystemStructure.ssd"
    pattern = re.compile(r'(<ssd:Component\s+name="%s"\s+source=")[^"]*(")' % re.escape(component))
    text, n = pattern.subn(lambda m: m.group(1) + html.escape(uri) + m.group(2), ssd.read_text())
    if n != 1:
        raise ValueError(f"{ssd} has no component {component!r}")
    ssd.write_text(text)
    return out


def run_ecos_isolated(path: Path, timeout: float = ISOLATED_TIMEOUT_S, **kw) -> LoopTrace:
    """``run_ecos(path=path, **kw)`` in a child process, bounded by ``timeout`` [s].

    Ecos 0.7.2 does not survive a remote's death cleanly: when a ``proxyfmu://localhost``
    instance dies mid-run the process running Ecos crashes (SIGSEGV), and when a boot
    server's instance dies Ecos logs ``[error]`` lines and goes on with values that are no
    longer the engine's. So the run is a child of its own, and a child that dies, exits
    with an error, logs an Ecos ``[error]`` or overruns ``timeout`` (then it is killed)
    raises :class:`RemoteInstanceError` here, with Ecos' lines; the caller's process
    is never taken down. The FMUs Ecos and a local proxyfmu unpack, and proxyfmu's
    ``logs/``, go to a temporary folder of the run (TMPDIR, working folder), removed after it.
    """
    with tempfile.TemporaryDirectory(prefix="validation-ecos-") as tmp:
        out = Path(tmp) / "trace.json"
        arg = json.dumps({"path": str(Path(path).resolve()), "kw": kw, "out": str(out)})
        env = dict(
            os.environ,
            TMPDIR=tmp,
            PYTHONPATH=os.pathsep.join(
                [str(repo_root())] + os.environ.get("PYTHONPATH", "").split(os.pathsep)
            ),
        )
        child = subprocess.Popen(
            [
                sys.executable,
                "-c",
                "import sys; from validation.studies.cosim.remote import _isolated_child; "
                "_isolated_child(sys.argv[1])",
                arg,
            ],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            env=env,
            cwd=tmp,
            start_new_session=True,
        )  # cwd: a local proxyfmu writes logs/<instance>.txt there
        try:
            log, _ = child.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(child.pid, signal.SIGKILL)  # the child and the proxyfmu it started
            log, _ = child.communicate()
            raise RemoteInstanceError(
                f"Ecos did not finish {path} within {timeout:g} s (a remote "
                f"that does not answer?): {_tail(log)}"
            ) from None
        lines = log.decode(errors="replace").splitlines()
        errors = [ln for ln in lines if "[error]" in ln]
        if child.returncode != 0:
            how = (
                f"died of {signal.Signals(-child.returncode).name}"
                if child.returncode < 0
                else f"exited with status {child.returncode}"
            )
            raise RemoteInstanceError(f"Ecos running {path} {how}: {_tail(log, errors)}")
        if errors:
            raise RemoteInstanceError(
                f"Ecos reported errors running {path} (its values are not "
                f"the engine's): {_tail(log, errors)}"
            )
        d = json.loads(out.read_text())
    return LoopTrace(
        d["engine"],
        np.array(d["t"]),
        np.array(d["p_ac"]),
        np.array(d["u_wg"]),
        np.array(d["p_ref"]),
        d["wall_s"],
    )


def _tail(log: bytes, errors=()) -> str:
    """Ecos' error lines of an isolated run and its last line (an exception's message)."""
    lines = [ln.strip() for ln in log.decode(errors="replace").splitlines() if ln.strip()]
    pick = [ln.strip() for ln in errors] + lines[-1:]
    return " | ".join(dict.fromkeys(pick)) or "(no output)"


def _check_links() -> None:
    """Raise RemoteInstanceError if a TCP connection of this process broke (Linux, /proc):
    Ecos 0.7.2 goes on silently with the last values when a boot server's instance dies.
    Broken: a TCP socket no longer ESTABLISHED (CLOSE_WAIT, ...), or a socket of this
    process that no table of /proc/self/net lists any more (closed by a reset)."""
    fds = Path("/proc/self/fd")
    if not fds.is_dir():
        return
    mine = set()
    for fd in os.listdir(fds):
        try:
            link = os.readlink(fds / fd)
        except OSError:
            continue
        if link.startswith("socket:["):
            mine.add(link[8:-1])
    listed, broken = set(), []
    for table, inode_col in (
        ("tcp", 9),
        ("tcp6", 9),
        ("udp", 9),
        ("udp6", 9),
        ("raw", 9),
        ("raw6", 9),
        ("unix", 6),
        ("netlink", 8),
        ("packet", 8),
    ):
        try:
            rows = Path(f"/proc/self/net/{table}").read_text().splitlines()[1:]
        except OSError:
            continue
        for row in rows:
            f = row.split()
            if len(f) <= inode_col or f[inode_col] not in mine:
                continue
            listed.add(f[inode_col])
            if table.startswith("tcp") and f[3] not in ("01", "0A"):  # ESTABLISHED, LISTEN
                broken.append(f"to port {int(f[2].rsplit(':', 1)[1], 16)} in TCP state {f[3]}")
    broken += [f"socket {n} closed" for n in sorted(mine - listed)]
    if broken:
        raise RemoteInstanceError(
            "a remote instance's connection broke during the run ("
            + ", ".join(broken)
            + "): its values are not the engine's"
        )


def _isolated_child(arg: str) -> None:
    """The child of :func:`run_ecos_isolated`: one run_ecos, its trace as JSON."""
    a = json.loads(arg)
    tr = run_ecos(path=Path(a["path"]), check=_check_links, **a["kw"])
    Path(a["out"]).write_text(
        json.dumps(
            {
                "engine": tr.engine,
                "t": tr.t.tolist(),
                "p_ac": tr.p_ac.tolist(),
                "u_wg": tr.u_wg.tolist(),
                "p_ref": tr.p_ref.tolist(),
                "wall_s": tr.wall_s,
            }
        )
    )
