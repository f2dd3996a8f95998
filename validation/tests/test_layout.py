"""The package's imports run one way: its modules sit in layered subpackages (a layer's
module may itself be a subpackage of modules, e.g. ``studies.grid``), and a module imports
(at module level or inside a function) only from its own layer or the layers below it,
with no cycle, inside a subpackage either; every module imports in a fresh interpreter on
its own."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent
#: The layers, lowest first; ``__main__`` (the CLI) is the package's top.
LAYERS = ("core", "models", "control", "tuning", "studies")
TOP = "__main__"


def dotted(path: Path) -> str:
    """The dotted name below ``validation`` of the module at ``path`` (``core.fmu``,
    ``studies.grid`` for ``studies/grid/__init__.py``, ``__main__``)."""
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    """Every module of the package (its tests excepted), by dotted name below ``validation``
    (``core.fmu``, ``studies.grid.run``, ``__main__``), the layers' subpackages included."""
    out = {p.stem: p for p in PACKAGE.glob("*.py") if p.stem != "__init__"}
    for layer in LAYERS:
        out.update({dotted(p): p for p in (PACKAGE / layer).rglob("*.py")})
    return out


def own_imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The package's modules that module ``name`` (at ``path``) imports, by relative
    import anywhere in it (``from .x import``, ``from ..core.fmu import``, ``from ..core
    import fmu``); ``known``: the package's modules. A package's ``__init__`` is its
    package: ``from .x`` in ``studies/grid/__init__.py`` is ``studies.grid.x``."""
    here = name.split(".") if path.stem == "__init__" else name.split(".")[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if not (isinstance(node, ast.ImportFrom) and node.level):
            continue
        assert node.level <= len(here) + 1, f"{name}: import above the package"
        base = here[: len(here) - node.level + 1]
        target = ".".join(base + (node.module.split(".") if node.module else []))
        found = {f"{target}.{a.name}".lstrip(".") for a in node.names} & known
        out |= found or {target}
    return out & known


def graph() -> dict[str, set[str]]:
    mods = modules()
    return {m: own_imports(m, p, set(mods)) for m, p in mods.items()}


def layer(module: str) -> int:
    """The rank of ``module``'s layer: 0 for ``core`` ... ``len(LAYERS)`` for the top."""
    head = module.split(".")[0]
    return LAYERS.index(head) if head in LAYERS else len(LAYERS)


def cycle(g: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``g``, or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for n in sorted(g[m]):
            if state.get(n) == 1:
                return stack[stack.index(n) :] + [n]
            if n not in state:
                found = visit(n)
                if found:
                    return found
        state[m] = 2
        stack.pop()
        return None

    for m in sorted(g):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return None


def upward(g: dict[str, set[str]]) -> list[str]:
    """Every import of ``g`` from a lower layer into a higher one."""
    return sorted(f"{m} -> {n}" for m, ns in g.items() for n in ns if layer(n) > layer(m))


def test_the_cycle_finder_finds_a_cycle():
    assert cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


def test_the_layer_check_finds_an_upward_import():
    g = {"core.fmu": {"tuning.design"}, "tuning.design": {"core.fmu"}, TOP: {"studies.grid"}}
    assert upward(g) == ["core.fmu -> tuning.design"]


def test_the_graph_sees_every_kind_of_relative_import(tmp_path):
    p = tmp_path / "m.py"
    p.write_text(
        "from .pid import BoostPID\nfrom ..core.fmu import FmuRunner\nfrom ..models import synth\n"
        "def f():\n    from ..tuning import design\n"
    )
    known = {"control.pid", "core.fmu", "models.synth", "tuning.design"}
    assert own_imports("control.loop", p, known) == known
    g = graph()
    assert "core.fmu" in g["control.loop"] and "studies.experiments.run" in g[TOP]


def test_the_graph_resolves_the_imports_of_a_subpackage(tmp_path):
    init, run = tmp_path / "__init__.py", tmp_path / "run.py"
    init.write_text("from .run import run_grid\n")
    run.write_text("from .tasks import tasks\nfrom ...core.fmu import FmuRunner\n")
    known = {"studies.grid", "studies.grid.run", "studies.grid.tasks", "core.fmu"}
    assert own_imports("studies.grid", init, known) == {"studies.grid.run"}
    assert own_imports("studies.grid.run", run, known) == {"studies.grid.tasks", "core.fmu"}
    assert dotted(PACKAGE / "studies" / "grid" / "__init__.py") == "studies.grid"
    assert dotted(PACKAGE / "studies" / "grid" / "run.py") == "studies.grid.run"


def test_the_graph_holds_the_subpackages():
    """The modules of a subpackage are in the graph, with the imports between them (so
    the cycle and layer checks see inside it)."""
    g = graph()
    assert "studies.grid.tasks" in g["studies.grid.run"]
    assert "studies.grid.worker" in g["studies.grid.tasks"]
    assert "studies.grid.run" in g[TOP]


def test_every_folder_of_the_package_is_a_package():
    """Each folder with Python files has its ``__init__.py``: pyproject.toml installs only
    those (``namespaces = false``), so a folder without one would be missing on a worker."""
    folders = {p.parent for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts}
    bare = sorted(str(f.relative_to(PACKAGE)) for f in folders if not (f / "__init__.py").is_file())
    assert not bare, f"folders without __init__.py: {bare}"


def test_every_module_sits_in_a_layer():
    stray = [m for m in modules() if m != TOP and m.split(".")[0] not in LAYERS]
    assert not stray, f"modules outside the layers {LAYERS}: {stray}"
    assert set(LAYERS) == {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").is_file()} - {
        "tests"
    }


def test_imports_run_one_way():
    g = graph()
    found = cycle(g)
    assert found is None, "import cycle: " + " -> ".join(found)
    bad = upward(g)
    assert not bad, f"imports against the layer order {LAYERS}: {bad}"


def test_every_module_imports_in_layer_order():
    """In a fresh interpreter, in an order of the graph (the imported ones first)."""
    g = graph()
    done: list[str] = []
    while len(done) < len(g):
        ready = sorted(m for m in g if m not in done and g[m] <= set(done))
        assert ready, "no module is ready: a cycle"
        done += ready
    code = "; ".join(f"import validation.{m}" for m in done)
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
