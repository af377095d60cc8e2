"""The shading package's modules import each other at module level only, without a cycle.

Read from the add-on's source (tests/../addon/depict/shading), not from the
installed copy: the check is about the code, not about what Blender loaded.
"""

import ast
from pathlib import Path

SHADING = Path(__file__).resolve().parents[2] / "addon" / "depict" / "shading"


def imports(path):
    """(module-level imports, function-level imports) of the shading modules in one file."""
    tree = ast.parse(path.read_text(), str(path))
    top, nested = set(), []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            names = [node.module] if node.module else [alias.name for alias in node.names]
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names = [None]
        else:
            continue
        if node in tree.body:
            top.update(name.split(".")[0] for name in names if name)
        else:
            nested.append(f"{path.name}:{node.lineno}")
    return top, nested


def test_no_function_local_imports_and_no_cycle():
    graph, nested = {}, []
    for path in sorted(SHADING.glob("*.py")):
        top, inner = imports(path)
        graph[path.stem] = top
        nested += inner
    assert not nested, f"function-local imports: {nested}"
    assert {"failure", "display", "tool"} <= graph.keys()

    def visit(module, path):
        assert module not in path, "import cycle: " + " -> ".join(path[path.index(module):] + [module])
        for other in graph.get(module, ()):
            visit(other, path + [module])

    for module in graph:
        visit(module, [])
    # The cuts that broke the two cycles: the display knows nothing of the tool, and the
    # mesh write-back raises the shared failure without importing the engine.
    assert "tool" not in graph["display"] and "engine" not in graph["mesh_data"]
