"""The layers (CONTRIBUTING.md, "Where things live"): fsw/ <- cli/ <- node/ <- sil/, targets/ <-
tools/, with gsscommon/ below every Python layer. No include or import runs from a lower layer
into a higher one, and the Python modules import each other without a circle (function-level
imports included: a circle there is a circle all the same)."""
from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
# C: what each layer's sources may include from the project (by the folder the header is in)
C_LAYERS = {"fsw": {"fsw"}, "cli": {"fsw", "cli"}, "node": {"fsw", "cli", "node"},
            "sil/node": {"fsw", "cli", "node", "sil/node"}, "targets": {"fsw", "cli", "node", "targets"}}
PY_LAYERS = {"gsscommon": {"gsscommon"}, "sil": {"gsscommon", "sil"}, "tools": {"gsscommon", "sil", "tools"}}


def header_homes() -> dict[str, str]:
    """Each project header's name -> the layer folder it lives in."""
    homes = {}
    for layer in ("fsw", "cli", "node", "sil/node", "targets", "sil/plant", "tools/gss_design"):
        for h in (ROOT / layer).rglob("*.h"):
            homes[h.name] = layer
    return homes


def test_c_includes_run_downwards_only():
    homes = header_homes()
    bad = []
    for layer, allowed in C_LAYERS.items():
        for src in (ROOT / layer).rglob("*.[ch]"):
            for name in re.findall(r'#include "([^"]+)"', src.read_text()):
                home = homes.get(Path(name).name)
                if home is not None and home not in allowed:
                    bad.append(f"{src.relative_to(ROOT)} includes {name} ({home}/)")
    assert not bad, "\n".join(bad)
    assert homes["gss_flight.h"] == "fsw" and homes["node_core.h"] == "node"  # the check sees the headers


def imports(path: Path) -> set[str]:
    """The project modules a Python file imports (anywhere in it)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
            found.update(f"{node.module}.{a.name}" for a in node.names)
    return {m for m in found if m.split(".")[0] in PY_LAYERS}


def modules() -> dict[str, Path]:
    out = {}
    for pkg in PY_LAYERS:
        for p in (ROOT / pkg).rglob("*.py"):
            rel = p.relative_to(ROOT).with_suffix("")
            out[".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)] = p
    return out


def test_python_imports_run_downwards_only():
    bad = [f"{name} imports {m}" for name, p in modules().items() for m in imports(p)
           if m.split(".")[0] not in PY_LAYERS[name.split(".")[0]]]
    assert not bad, "\n".join(bad)


def find_circle(graph: dict[str, set[str]]) -> list[str] | None:
    """A circle of the import graph (as a path that closes), or None."""
    done, path = set(), []

    def visit(n):
        if n in path:
            return path[path.index(n):] + [n]
        if n in done:
            return None
        path.append(n)
        for m in sorted(graph.get(n, ())):
            found = visit(m)
            if found:
                return found
        path.pop()
        done.add(n)
        return None

    for n in sorted(graph):
        found = visit(n)
        if found:
            return found
    return None


def test_no_import_circle():
    mods = modules()
    graph = {name: {m for m in imports(p) if m in mods and m != name} for name, p in mods.items()}
    assert "sil.run" in graph and "sil.links" in graph["sil.run"]  # the graph is the project's
    circle = find_circle(graph)
    assert circle is None, "import circle: " + " -> ".join(circle)


def test_the_circle_check_can_fail():
    assert find_circle({"sil.a": {"sil.b"}, "sil.b": {"sil.c"}, "sil.c": {"sil.a"}}) == ["sil.a", "sil.b", "sil.c",
                                                                                          "sil.a"]
    assert find_circle({"sil.a": {"sil.b"}, "sil.b": set()}) is None
