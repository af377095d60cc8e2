"""The add-on's modules import each other without cycles.

The graph is read from the sources (no Blender needed): an edge a -> b for
every ``import`` of add-on module b in module a, at module level or inside a
function, so that a function-local import cannot hide a cycle.
"""

import ast
from pathlib import Path

ADDON = Path(__file__).resolve().parents[2] / "addon" / "depict"

# Cycles still to be cut, as sets of modules. Each must still exist (a cut
# one fails the test until it is removed here).
PENDING = set()


def module_name(path, root=ADDON):
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules(root=ADDON):
    """{module name: path}; the package itself is ''."""
    return {module_name(p, root): p for p in sorted(root.rglob("*.py")) if "_vendor" not in p.parts}


def _resolve(importer, is_package, node, known):
    """The add-on modules an import node names, as known module names."""
    if isinstance(node, ast.Import):
        return []  # absolute imports: bpy, numpy, the standard library
    if node.level == 0:
        return []
    base = importer.split(".") if importer else []
    if not is_package:
        base = base[:-1]
    base = base[: len(base) - (node.level - 1)] if node.level > 1 else base
    target = ".".join(base + (node.module.split(".") if node.module else []))
    found = []
    for alias in node.names:
        sub = f"{target}.{alias.name}" if target else alias.name
        found.append(sub if sub in known else target)
    return [name for name in found if name in known and name != importer]


def import_graph(root=ADDON):
    """{module: set of add-on modules it imports anywhere in its body}."""
    known = modules(root)
    graph = {}
    for name, path in known.items():
        tree = ast.parse(path.read_text(), filename=str(path))
        is_package = path.name == "__init__.py"
        edges = set()
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                edges.update(_resolve(name, is_package, node, known))
        graph[name] = edges
    return graph


def cycles(graph):
    """The strongly connected components with more than one module (Tarjan)."""
    index, low, on_stack, stack, found = {}, {}, set(), [], []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(frozenset(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_graph_sees_relative_and_function_local_imports(tmp_path):
    package = tmp_path / "pkg"
    (package / "sub").mkdir(parents=True)
    (package / "__init__.py").write_text("from . import a\n")
    (package / "a.py").write_text("def f():\n    from .sub import b\n")
    (package / "sub" / "__init__.py").write_text("")
    (package / "sub" / "b.py").write_text("from ..a import f\nfrom .. import c\n")
    (package / "c.py").write_text("import os\n")
    graph = import_graph(package)
    assert graph == {"": {"a"}, "a": {"sub.b"}, "sub": set(), "sub.b": {"a", "c"}, "c": set()}
    assert cycles(graph) == [frozenset({"a", "sub.b"})]


def test_no_import_cycles():
    found = set(cycles(import_graph()))
    unexpected = found - PENDING
    assert not unexpected, "import cycles: " + "; ".join(" <-> ".join(sorted(c)) for c in sorted(unexpected, key=sorted))
    cut = PENDING - found
    assert not cut, "no longer cycles, remove from PENDING: " + "; ".join(" <-> ".join(sorted(c)) for c in cut)



def test_function_local_imports_say_why():
    """An import inside a function hides a dependency: each one carries a comment saying why
    (the modules of a pending cycle are left until it is cut)."""
    pending = set().union(*PENDING)
    unexplained = []
    for name, path in modules().items():
        if name in pending:
            continue
        lines = path.read_text().splitlines()
        for function in ast.walk(ast.parse("\n".join(lines))):
            if not isinstance(function, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(function):
                if isinstance(node, (ast.Import, ast.ImportFrom)):
                    here, above = lines[node.lineno - 1], lines[node.lineno - 2].strip()
                    if "#" not in here and not above.startswith("#"):
                        unexplained.append(f"{path.relative_to(ADDON)}:{node.lineno}: {here.strip()}")
    assert not unexplained, "function-local imports without a reason:\n" + "\n".join(unexplained)


SYSTEMS = ("annotate", "shading", "texture", "touch")


def test_systems_follow_the_template():
    """Each system's api imports none of its operators, tools or panel; a system reaches
    another only through that one's api or properties, and the shared modules (the sidebar,
    the preferences) through those or its panel (docs/architecture.md)."""
    graph = import_graph()
    wrong = []
    for system in SYSTEMS:
        ui = (f"{system}.operators", f"{system}.tools", f"{system}.panel")
        wrong += [f"{system}.api -> {m}" for m in graph[f"{system}.api"] if m.startswith(ui)]
    for module, imported in graph.items():
        own = module.split(".")[0]
        for m in imported:
            other = m.split(".")[0]
            allowed = {other, f"{other}.api", f"{other}.properties"}
            if own not in SYSTEMS:
                allowed.add(f"{other}.panel")
            if other in SYSTEMS and other != own and m not in allowed:
                wrong.append(f"{module} -> {m}")
    assert not wrong, "outside the template:\n" + "\n".join(sorted(wrong))
