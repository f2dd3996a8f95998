"""The package's imports run one way: the graph of validation's own imports (at module
level and inside functions) has no cycle, and every module imports in a fresh
interpreter on its own."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent


def own_imports(path: Path) -> set[str]:
    """The validation modules ``path`` imports (relative imports, anywhere in it)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            if node.module:
                out.add(node.module.split(".")[0])
            else:
                out.update(a.name for a in node.names)
    return out


def graph() -> dict[str, set[str]]:
    modules = {p.stem: p for p in PACKAGE.glob("*.py") if p.stem != "__init__"}
    return {m: own_imports(p) & set(modules) for m, p in modules.items()}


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


def test_the_cycle_finder_finds_a_cycle():
    assert cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


def test_imports_run_one_way():
    found = cycle(graph())
    assert found is None, "import cycle: " + " -> ".join(found)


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
