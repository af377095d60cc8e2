"""The shading package's modules import each other at module level only, without a cycle.

Read from the add-on's source (tests/../addon/depict/shading), not from the
installed copy: the check is about the code, not about what Blender loaded.
"""

import ast
from pathlib import Path

SHADING = Path(__file__).resolve().parents[2] / "addon" / "depict" / "shading"


def module_name(path):
    """'api', 'tools.brush', 'operators' (a package's __init__) for a file of the shading package."""
    parts = list(path.relative_to(SHADING).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports(path):
    """(module-level imports, function-level imports) of the shading modules in one file."""
    tree = ast.parse(path.read_text(), str(path))
    package = module_name(path).split(".") if path.name == "__init__.py" else module_name(path).split(".")[:-1]
    package = [part for part in package if part]
    top, nested = set(), []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and 0 < node.level <= len(package) + 1:
            base = package[:len(package) - (node.level - 1)]
            if node.module:
                names = [".".join(base + node.module.split("."))]
            else:
                names = [".".join(base + [alias.name]) for alias in node.names]
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names = [None]
        else:
            continue
        if node in tree.body:
            top.update(name for name in names if name)
        else:
            nested.append(f"{path.name}:{node.lineno}")
    return top, nested


def test_no_function_local_imports_and_no_cycle():
    graph, nested = {}, []
    for path in sorted(SHADING.rglob("*.py")):
        top, inner = imports(path)
        graph[module_name(path)] = top
        nested += inner
    assert not nested, f"function-local imports: {nested}"
    assert {"failure", "display", "api", "tools.brush", "operators.stroke"} <= graph.keys()

    def visit(module, path):
        assert module not in path, "import cycle: " + " -> ".join(path[path.index(module):] + [module])
        for other in graph.get(module, ()):
            if other != module:
                visit(other, path + [module])

    for module in graph:
        visit(module, [])
    # The cuts that broke the two cycles: the display knows nothing of the tool, and the
    # mesh write-back raises the shared failure without importing the engine.
    assert not any(name.startswith("tools") for name in graph["display"])
    assert "engine" not in graph["refined_write"] and "engine" not in graph["mesh_data"]
    # The API is the operators' and the tool's way in, never the other way round.
    assert not any(name.startswith(("operators", "tools", "panel")) for name in graph["api"])
