"""The import graph of the product has no circles (every import counted, those inside functions too)."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent / "explorer"
# circles still to be cut: the app's colours and text (explorer/app), heights and images (the web server
# imports images.load_image_height)
KNOWN = [{"explorer.app.fonts", "explorer.app.text"}, {"explorer.heights", "explorer.images"}]


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(path: Path, modules: set) -> set:
    """The product modules ``path`` imports (``from . import x`` counts x if it is a module)."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([node.module] if node.module else []))
            subs = {f"{base}.{a.name}" for a in node.names} & modules
            found.update(subs)
            if len(subs) < len(node.names):  # names defined in ``base`` itself, not its submodules
                found.add(base)
    # a package is imported before its submodules anyway: an edge to an enclosing package is no circle
    return {m for m in found if m in modules and m != name and not name.startswith(m + ".")}


def circles() -> list[set]:
    paths = {module_name(p): p for p in ROOT.rglob("*.py")}
    graph = {m: imports_of(p, set(paths)) for m, p in paths.items()}
    # strongly connected components (Tarjan), those of more than one module
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            part = set()
            while True:
                w = stack.pop()
                on.discard(w)
                part.add(w)
                if w == v:
                    break
            if len(part) > 1:
                out.append(part)

    for v in graph:
        if v not in index:
            visit(v)
    return out


def test_no_import_circles_but_the_known_ones():
    found = circles()
    for c in found:
        assert any(c <= k for k in KNOWN), f"an import circle: {sorted(c)}"


def test_the_bench_and_the_renderer_import_in_one_direction():
    for c in circles():
        assert not any(m.startswith(("explorer.bench", "explorer.render")) for m in c), sorted(c)
