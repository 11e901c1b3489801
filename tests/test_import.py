"""The math core is pure numpy: importing it must not pull in VTK or PyVista; no module imports itself
through others."""

import ast
import subprocess
import sys
from pathlib import Path

from _core_util import assert_no_vtk_after

CORE = ("explorer, explorer.surfaces, explorer.heights, explorer.bump, explorer.frame, explorer.representations, "
        "explorer.lighting, explorer.vecmath, explorer.limits, explorer.outputs, explorer.interrupts")


def _run(code):
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)


def test_core_import_does_not_load_vtk_or_pyvista():
    assert_no_vtk_after(f"import {CORE}\n")


def test_brief_one_liner():
    r = _run(
        "import explorer, explorer.bump, explorer.representations, explorer.lighting, sys; "
        "assert 'vtk' not in sys.modules and 'pyvista' not in sys.modules"
    )
    assert r.returncode == 0, r.stderr


def test_check_itself_can_fail():
    # Guard against a vacuous subprocess check: importing pyvista for real is detected.
    r = _run("import pyvista, sys; assert 'pyvista' not in sys.modules")
    assert r.returncode != 0


PACKAGE = Path(__file__).resolve().parent.parent / "explorer"


def import_graph(root: Path) -> dict[str, set[str]]:
    """Module -> the package's modules it imports anywhere in its text (lazy imports in functions too:
    a circle broken only by importing late is still a circle), for the package at ``root``."""
    def name(path):
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
        return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)

    files = {name(p): p for p in root.rglob("*.py")}
    graph = {}
    for mod, path in files.items():
        package = mod.split(".") if path.name == "__init__.py" else mod.split(".")[:-1]
        deps = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                deps |= {a.name for a in node.names if a.name in files}
            elif isinstance(node, ast.ImportFrom):
                base = ".".join(package[:len(package) - node.level + 1] + [node.module or ""]).strip(".") \
                    if node.level else node.module
                for a in node.names:  # "from . import x" imports the module x; "from .m import f" the module m
                    dep = f"{base}.{a.name}" if f"{base}.{a.name}" in files else base
                    if dep in files:
                        deps.add(dep)
        graph[mod] = deps - {mod}
    return graph


def import_circles(graph: dict[str, set[str]]) -> list[frozenset]:
    """The strongly connected parts of ``graph`` with more than one module (Tarjan's algorithm)."""
    index, low, stack, on_stack, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            part = set()
            while not part or v not in part:
                part.add(stack.pop())
            on_stack.difference_update(part)
            if len(part) > 1:
                out.append(frozenset(part))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_circles_in_any_package():
    graph = import_graph(PACKAGE)
    assert {"explorer.app.window", "explorer.render.renderer", "explorer.web.view", "explorer.bench.trade"} <= set(graph)
    assert "explorer.app.typeset" in graph["explorer.app.side_panel"]  # lazy and top-level imports alike are edges
    circles = set(import_circles(graph))
    assert not circles, sorted(sorted(c) for c in circles)


def test_the_circle_check_can_fail(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from .sub import b\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "b.py").write_text("def f():\n    from .. import a\n")  # late, still a circle
    (pkg / "c.py").write_text("import pkg.a\n")
    graph = import_graph(pkg)
    assert graph["pkg.a"] == {"pkg.sub.b"} and graph["pkg.sub.b"] == {"pkg.a"} and graph["pkg.c"] == {"pkg.a"}
    assert import_circles(graph) == [frozenset({"pkg.a", "pkg.sub.b"})]


FIRST_RUN = """
import io, os, sys
os.environ["NUMBA_CACHE_DIR"] = sys.argv[1]  # numba reads it on import
import numpy as np
from explorer.render.fast import jit, raster_kernels

class Terminal(io.StringIO):
    def isatty(self):
        return True

quiet = io.StringIO()
assert not jit.announce_first_compile(quiet) and quiet.getvalue() == ""  # not a terminal: nothing said
first = ("raster_kernels._bin_offsets",)  # a cheap kernel stands for the first picture's
said = Terminal()
told = jit.announce_first_compile(said, first)
assert said.getvalue().count("\\n") == int(told) and (not told or "compiling" in said.getvalue())
cold = jit.cold_kernels()
assert set(jit.FIRST_PICTURE) <= {jit._name(k) for k in jit._DECLARED}  # the real sentinels are kernels
if sys.argv[2] == "compile":
    raster_kernels._bin_offsets(np.zeros((1, 2), dtype=np.int64), np.ones(1))  # one kernel compiled and cached
    assert jit.cold_kernels() == [k for k in cold if k != first[0]]
    assert not jit.announce_first_compile(Terminal(), first)  # no longer a first run
print(len(cold), int(told))
"""


def test_a_first_run_says_it_compiles_once_and_a_warm_cache_is_recognized(tmp_path):
    """On a terminal, a first run (its first picture's kernels not cached) announces its 20 s of numba
    compiling in one line; scripts hear nothing; a kernel compiled once (cached on disk) no longer counts,
    in this process or the next, and with it cached the next start says nothing."""
    def run(mode):
        r = subprocess.run([sys.executable, "-c", FIRST_RUN, str(tmp_path), mode], capture_output=True, text=True,
                           timeout=300)
        assert r.returncode == 0, r.stderr
        return [int(x) for x in r.stdout.split()[-2:]]

    cold, told = run("compile")
    assert cold > 10 and told == 1  # an empty cache: every cached kernel is cold, and it is a first run
    assert run("look") == [cold - 1, 0]
