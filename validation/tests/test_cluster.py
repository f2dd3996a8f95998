"""The step grid on a dask cluster whose workers share no files with the client
(validation/README.md, "The grid on a cluster").

A real ``dask scheduler`` and two ``dask worker`` processes (one thread each, no nanny)
listen on 127.0.0.1 only. Each runs in a mount namespace of its own (``unshare -m``) where
a tmpfs covers the checkout's ``target/`` and ``validation/`` (so ``validation/out/``, the
disk cache, and the package's sources too), from a working folder outside the checkout:
they import ``validation`` from a copy installed by pip into a temporary folder, and get
the FMUs, the controller tables and the paper design with the tasks
(:func:`validation.studies.grid.cluster.shipment`). Each process starts in a session of its own and is
stopped by its process group id at teardown, also when a test fails (SIGTERM, SIGKILL
after 5 s); every wait has a bound, and a grid that does not finish fails its test.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import pytest

import validation
from validation.__main__ import main
from validation.control import CONTROLLERS, TWO_DOF
from validation.control.controller_fmu import DEFAULT_TABLES
from validation.core.fmu import FmuRunner, repo_root
from validation.studies import grid
from validation.studies.grid import worker as grid_worker
from validation.tuning.design import Design
from validation.tuning.lambda_schedule import calibrate

ROOT = repo_root()
VENV_BIN = Path(sys.executable).parent
#: Bound [s] on starting the cluster and on one grid of these tests.
START_S, GRID_S = 60.0, 180.0
#: The grids of these tests (a few seconds each): one speed, its robustness rows too.
SPEEDS = (4000.0,)

pytestmark = pytest.mark.skipif(
    sys.platform != "linux"
    or os.geteuid() != 0
    or shutil.which("unshare") is None
    or not (VENV_BIN / "dask").is_file(),
    reason="needs Linux, root and unshare (util-linux) to hide the checkout from the workers, "
    "and the dask command beside this python",
)

# In a mount namespace of its own: a tmpfs over target/ and validation/ of the checkout
# ($0), then the command. The namespace (and its mounts) ends with the process.
_HIDE = (
    'mount -t tmpfs -o size=1m tmpfs "$0/target" && '
    'mount -t tmpfs -o size=1m tmpfs "$0/validation" && exec "$@"'
)


def strip(rows):
    """Rows without the per-task wall time (the only field that may differ)."""
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]


def bounded(fn, timeout):
    """fn() in a daemon thread, its result within ``timeout`` s (TimeoutError otherwise;
    the teardown then stops the cluster under the stuck thread)."""
    out = {}

    def run():
        try:
            out["value"] = fn()
        except BaseException as exc:  # noqa: BLE001 - handed to the caller
            out["error"] = exc

    t = threading.Thread(target=run, daemon=True)
    t.start()
    t.join(timeout)
    if t.is_alive():
        raise TimeoutError(f"{getattr(fn, '__name__', fn)} did not finish within {timeout:.0f} s")
    if "error" in out:
        raise out["error"]
    return out["value"]


class Processes:
    """The processes a test started: each in a session of its own, stopped by its process
    group id (its pid), SIGTERM then SIGKILL."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.procs: dict[str, subprocess.Popen] = {}
        self.stopped: dict[str, float] = {}

    def start(self, name: str, args, env=None, cwd=None) -> subprocess.Popen:
        log = open(self.folder / f"{name}.log", "wb")
        try:
            p = subprocess.Popen(
                args,
                stdin=subprocess.DEVNULL,
                stdout=log,
                stderr=subprocess.STDOUT,
                env=env,
                cwd=cwd,
                start_new_session=True,
            )
        finally:
            log.close()
        self.procs[name] = p
        return p

    def log(self, name: str) -> str:
        return (self.folder / f"{name}.log").read_text(errors="replace")[-3000:]

    def kill(self, name: str, sig=signal.SIGKILL):
        p = self.procs[name]
        if p.poll() is None:
            os.killpg(p.pid, sig)

    def stop(self, grace=5.0):
        """Workers first, then the scheduler (the order they started in, reversed)."""
        for name, p in reversed(self.procs.items()):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
            try:
                p.wait(grace)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(5.0)
            self.stopped[name] = time.monotonic()


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """``validation`` installed (not editable) by pip from a copy of pyproject.toml and the
    package into a temporary folder: what a worker of a real cluster has."""
    tmp = tmp_path_factory.mktemp("install")
    src = tmp / "src"
    src.mkdir()
    shutil.copy(ROOT / "pyproject.toml", src)
    shutil.copytree(
        ROOT / "validation",
        src / "validation",
        ignore=shutil.ignore_patterns("out", "tests", "__pycache__"),
    )
    site = tmp / "site"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "install",
            "-q",
            "--no-build-isolation",
            "--no-deps",
            "--target",
            str(site),
            str(src),
        ],
        check=True,
        timeout=300,
        stdout=subprocess.DEVNULL,
    )
    # every layer installed (pyproject.toml's package discovery), the tests not
    installed = {p.parent.name for p in (site / "validation").glob("*/__init__.py")}
    assert installed == {"core", "models", "control", "tuning", "studies"}, installed
    assert (site / "validation" / "studies" / "grid" / "worker.py").is_file()  # subpackages too
    assert (site / "validation" / "control" / "controller_fmu.py").is_file()
    return site


@pytest.fixture(scope="module")
def cluster(site, tmp_path_factory, fmu_path):
    """(scheduler address, :class:`Processes`, start_worker(name)) of a loopback cluster of
    two hidden workers; stopped at the end of the module."""
    from dask.distributed import Client

    folder = tmp_path_factory.mktemp("cluster")
    procs = Processes(folder)
    env = dict(os.environ, PYTHONPATH=str(site))
    env.pop("WASTEGATE_FMU", None)
    sched_file = folder / "scheduler.json"

    def hidden(*cmd):
        return [
            "unshare",
            "-m",
            "--propagation",
            "private",
            "sh",
            "-c",
            _HIDE,
            str(ROOT),
            str(VENV_BIN / "dask"),
            *cmd,
        ]

    def start_worker(name):
        (folder / name).mkdir(exist_ok=True)
        return procs.start(
            name,
            hidden(
                "worker",
                "--scheduler-file",
                str(sched_file),
                "--nthreads",
                "1",
                "--no-nanny",
                "--no-dashboard",
                "--host",
                "127.0.0.1",
                "--name",
                name,
                "--local-directory",
                str(folder / name),
            ),
            env=env,
            cwd=folder,
        )

    try:
        procs.start(
            "scheduler",
            hidden(
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--no-dashboard",
                "--scheduler-file",
                str(sched_file),
            ),
            env=env,
            cwd=folder,
        )
        deadline = time.monotonic() + START_S
        while not sched_file.is_file() and time.monotonic() < deadline:
            assert procs.procs["scheduler"].poll() is None, procs.log("scheduler")
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:"), address
        for name in ("w1", "w2"):
            start_worker(name)
        with Client(address, timeout=START_S) as c:
            c.wait_for_workers(2, timeout=START_S)
        yield address, procs, start_worker
    finally:
        procs.stop()
        assert all(p.poll() is not None for p in procs.procs.values())


@pytest.fixture(scope="module")
def paper_design(fmu_path):
    """The paper controller's design calibrated at 4000 rpm only (a private one: no disk
    cache read or written; ~3 s)."""
    runner = FmuRunner(fmu_path)
    d = Design(runner, speeds=SPEEDS, cache=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        calibrate(d, speeds=SPEEDS)
    assert d.calibration
    yield d
    runner.close()


def test_workers_import_the_installed_package_and_see_no_checkout(cluster, site, fmu_path):
    from dask.distributed import Client

    address, _, _ = cluster

    def look():
        return (
            validation.__file__,
            os.getcwd(),
            os.path.exists(fmu_path),
            os.listdir(ROOT / "validation"),
            os.listdir(ROOT / "target"),
        )

    with Client(address, timeout=START_S) as c:
        seen = bounded(lambda: c.run(look), GRID_S)
    assert len(seen) == 2
    for path, cwd, fmu_seen, val, tgt in seen.values():
        assert Path(path).is_relative_to(site), path
        assert not Path(cwd).is_relative_to(ROOT), cwd
        assert not fmu_seen and val == [] and tgt == []


def test_cluster_rows_identical_to_local(cluster, fmu_path, paper_design):
    """Both controllers, the nominal grid, the robustness rows (big_turbo included:
    its FMU travels too) and the steady noise rows at 4000 rpm: the same rows from the cluster as in this process."""
    from dask.distributed import Client

    address, _, _ = cluster
    run = dict(speeds=SPEEDS, controllers=CONTROLLERS, robust=True, design=paper_design)
    local, _ = grid.run_grid(fmu_path, DEFAULT_TABLES, local=True, **run)
    remote, _ = bounded(
        lambda: grid.run_grid(fmu_path, DEFAULT_TABLES, scheduler=address, **run), GRID_S
    )
    assert {r["case"] for r in local} == {
        "nominal",
        "ff+10%",
        "ff-10%",
        "noise",
        "big_turbo",
        "noise_steady",
        "noise_1kpa",
    }
    assert {r["controller"] for r in local} == set(CONTROLLERS)
    assert len(remote) == len(local) >= 50
    assert strip(remote) == strip(local)
    # both workers unpacked the shipment and ran tasks
    with Client(address, timeout=START_S) as c:
        held = c.run(
            lambda: sorted(
                k[1] for k in grid_worker.CACHE if isinstance(k, tuple) and k[0] == "shipment"
            )
        )
    assert len(held) == 2 and all(held.values()), held


def test_cli_grid_on_the_scheduler_matches_local(cluster, fmu_path, tmp_path, capsys):
    """``python -m validation grid --scheduler ADDRESS`` against ``--local`` (grid.json rows)."""
    address, _, _ = cluster
    args = [
        "grid",
        "--fmu",
        str(fmu_path),
        "--speeds",
        "4000",
        "--controller",
        TWO_DOF,
        "--no-robust",
        "--json",
    ]
    rows = {}
    for mode, extra in (("local", ["--local"]), ("cluster", ["--scheduler", address])):
        out = tmp_path / mode
        rc = bounded(lambda: main(args + extra + ["--out", str(out)]), GRID_S)
        assert rc == 0, capsys.readouterr()
        rows[mode] = json.loads((out / "grid.json").read_text())["rows"]
    assert len(rows["local"]) >= 10 and strip(rows["cluster"]) == strip(rows["local"])


def test_worker_killed_mid_grid_rows_identical(cluster, fmu_path):
    """A third worker joins, runs some tasks and is killed (SIGKILL) while the grid runs:
    dask reruns its tasks (and recomputes the results it held) on the other two; the rows
    are those of the local run."""
    from dask.distributed import Client

    address, procs, start_worker = cluster
    run = dict(speeds=(3500.0, 4000.0, 4500.0), controllers=(TWO_DOF,), robust=False)
    local, _ = grid.run_grid(fmu_path, DEFAULT_TABLES, local=True, **run)
    with Client(address, timeout=START_S) as c:
        start_worker("victim")
        c.wait_for_workers(3, timeout=START_S)
        victim = next(
            a for a, w in c.scheduler_info(n_workers=-1)["workers"].items() if w["name"] == "victim"
        )
        killed = {}

        def kill_when_busy():
            """Kill the victim once it holds finished results and the grid is not done."""
            deadline = time.monotonic() + GRID_S
            while time.monotonic() < deadline and "done" not in killed:
                held = [
                    k for k in c.has_what([victim]).get(victim, ()) if str(k).startswith("run_task")
                ]
                if held:
                    procs.kill("victim")
                    killed.update(held=len(held), at=time.monotonic())
                    return
                time.sleep(0.01)

        monitor = threading.Thread(target=kill_when_busy, daemon=True)
        monitor.start()
        try:
            rows, _ = bounded(
                lambda: grid.run_grid(fmu_path, DEFAULT_TABLES, scheduler=address, **run), GRID_S
            )
            end = time.monotonic()
        finally:
            killed["done"] = True
            monitor.join(5.0)
        assert "held" in killed, "the grid finished before the victim held a result"
        assert killed["at"] < end  # its results were lost before the client had them
        assert procs.procs["victim"].wait(10.0) is not None
        deadline = time.monotonic() + START_S
        while len(c.scheduler_info(n_workers=-1)["workers"]) != 2 and time.monotonic() < deadline:
            time.sleep(0.1)
        assert len(c.scheduler_info(n_workers=-1)["workers"]) == 2
    assert len(rows) == len(local) >= 30
    assert strip(rows) == strip(local)
