"""The rooms of backend/vlmppi talk one way: every import (top-level or inside a function; not those under
``if TYPE_CHECKING``) is read with ``ast``; the lower rooms import nothing from runtime, server or eval,
runtime nothing from server or eval, and no two rooms import each other, directly or round a loop."""

import ast
from pathlib import Path

from conftest import ROOT

PACKAGE = ROOT / "backend" / "vlmppi"
LOWER = {"modes", "world", "planning", "control", "grounding", "sim", "vehicle", "messages", "config"}
FORBIDDEN = {room: {"runtime", "server", "eval"} for room in LOWER} | {
    "runtime": {"server", "eval"},
    "eval": {"server"},
}


def room_of(module: str) -> str | None:
    """'vlmppi.planning.costs' -> 'planning'; the package's own __init__ is the root room ''."""
    parts = module.split(".")
    if parts[0] != "vlmppi":
        return None
    return parts[1] if len(parts) > 1 else ""


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _type_checking_only(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING"
    )


def imports_of(path: Path) -> list[tuple[str, int]]:
    """(absolute module imported, line) for every import in the file."""
    me = module_name(path)
    package = me if path.name == "__init__.py" else me.rsplit(".", 1)[0]
    out = []

    def visit(node):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _type_checking_only(child):
                for sub in child.orelse:
                    visit(sub)
                continue
            if isinstance(child, ast.Import):
                out.extend((a.name, child.lineno) for a in child.names)
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.split(".")
                    base = base[: len(base) - (child.level - 1)]
                    target = ".".join(base + ([child.module] if child.module else []))
                else:
                    target = child.module or ""
                if child.module is None:  # from . import a, b: a module of that package, or a name in it
                    for a in child.names:
                        sub = PACKAGE.parent.joinpath(*target.split("."), a.name)
                        is_module = sub.is_dir() or sub.with_suffix(".py").is_file()
                        out.append((f"{target}.{a.name}" if is_module else target, child.lineno))
                else:
                    out.append((target, child.lineno))
            visit(child)

    visit(ast.parse(path.read_text(), str(path)))
    return out


def room_graph() -> dict[str, dict[str, list[str]]]:
    """room -> room it imports -> where ("file:line")."""
    graph: dict[str, dict[str, list[str]]] = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        src = room_of(module_name(path))
        for target, line in imports_of(path):
            dst = room_of(target)
            if dst is None or dst == src or dst == "":
                continue
            graph.setdefault(src, {}).setdefault(dst, []).append(f"{path.relative_to(PACKAGE)}:{line}")
    return graph


def cycles(graph: dict[str, dict]) -> list[list[str]]:
    """Strongly connected components with more than one room (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def strong(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, {}):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in list(graph):
        if v not in index:
            strong(v)
    return out


def test_no_forbidden_arrows():
    graph = room_graph()
    bad = [
        f"{src} -> {dst} ({', '.join(where[:3])})"
        for src, deps in graph.items()
        for dst, where in deps.items()
        if dst in FORBIDDEN.get(src, ())
    ]
    assert not bad, "\n".join(bad)


def test_no_cycles_between_rooms():
    graph = room_graph()
    loops = cycles(graph)
    detail = [f"{a} -> {b}: {graph[a][b][:2]}" for comp in loops for a in comp for b in graph.get(a, {}) if b in comp]
    assert not loops, f"rooms in a cycle: {loops}\n" + "\n".join(detail)


def test_the_checker_sees_lazy_imports_and_cycles():
    graph = {"a": {"b": []}, "b": {"c": []}, "c": {"a": []}, "d": {"a": []}}
    assert cycles(graph) == [["a", "b", "c"]]
    found = imports_of(PACKAGE / "runtime" / "flight.py")
    assert any(t == "vlmppi.grounding.scheduler" for t, _ in found)  # imported inside fly_language
    assert room_graph()["runtime"].keys() >= {"planning", "world", "modes"}
