"""The package's layering: no import cycle (imports inside functions included: a lazy import
only hides a cycle), and no lower layer imports the benchmarks, agents or baselines."""

from __future__ import annotations

import ast
from pathlib import Path

import sonobot

PACKAGE = Path(sonobot.__file__).resolve().parent


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def module_imports(path: Path, modules: set[str]) -> set[str]:
    """The sonobot modules `path` imports anywhere in it (module level or inside a function),
    resolved to the modules in `modules` (``from a.b import c`` counts a.b.c if it is a module, else a.b)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([base] if base else []))
            targets = [f"{base}.{a.name}" for a in node.names] + [base]
        else:
            continue
        for target in targets:
            while target and target not in modules:
                target = target.rpartition(".")[0]
            if target and target != name:
                out.add(target)
    return out


def import_graph() -> dict[str, set[str]]:
    files = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    modules = set(files)
    return {name: module_imports(path, modules) for name, path in files.items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of `graph` (a list of modules, the first repeated at the end), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


def test_find_cycle_finds_a_planted_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_policy_reads_the_run_format_from_config_not_train():
    graph = import_graph()
    assert "sonobot.agents.config" in graph["sonobot.agents.policy"]
    assert "sonobot.agents.train" not in graph["sonobot.agents.policy"]


def test_no_import_cycle_in_the_package():
    cycle = find_cycle(import_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_benchmarks_sit_above_what_they_time():
    graph = import_graph()
    for name, imports in graph.items():
        if name.startswith("sonobot.bench") or name == "sonobot.cli":
            continue
        assert not {m for m in imports if m.startswith("sonobot.bench")}, f"{name} imports a benchmark"
    for name in ("sonobot.sim", "sonobot.ultrasound", "sonobot.env", "sonobot.representation", "sonobot.control"):
        for mod, imports in graph.items():
            if mod.startswith(name + ".") or mod == name:
                bad = {m for m in imports if m.startswith(("sonobot.agents", "sonobot.baselines", "sonobot.bench"))}
                if name in ("sonobot.representation",):
                    bad = {m for m in bad if m.startswith("sonobot.bench")}  # collect drives baselines' controllers
                assert not bad, f"{mod} (layer {name}) imports {sorted(bad)}"
