"""The Blender API names the add-on's code uses, checked against the running Blender.

Drawing code cannot run in the bpy module's background mode, and the code
behind a ``bpy.app.version`` branch runs on some versions only, so tests
alone do not show that every call exists in every supported Blender. This
reads the add-on's sources (ast) the way the running Blender would execute
them and lists what they use:

* every attribute chain rooted at a Blender module (``gpu.state.blend_set``,
  ``bpy.types.WorkSpaceTool``, ``bpy.utils.register_tool``,
  ``bpy.ops.mesh.primitive_grid_add``, ``from bpy.props import ...``), taking
  only the branch of an ``if`` / conditional expression that this version
  takes when the test is a comparison of ``bpy.app.version`` with a tuple,
  a ``hasattr`` on such a chain, or a module-level name bound to one;
* the built-in shader names passed to ``gpu.shader.from_builtin``, chosen
  the same way.

``missing_names`` resolves the chains in the running Blender (RNA properties
and functions of ``bpy.types`` classes included); ``missing_shaders``
compiles the shader names where a GPU context can be had (``gpu.init`` in
the bpy module of Blender 5.1 on, or a window), and otherwise checks them
against the built-in shader names of Blender's API reference since 4.0.
``bpy.context`` and ``bpy.data`` chains depend on the scene and are not
checked here (the tests run them).

Used by tests/blender/test_blender_api.py (Blender 3.4 and the newest bpy),
tests/packages/install_smoke.py (every tested bpy) and
tests/gui/test_blender_api.py (Blender 3.4 with a window, shaders compiled).
"""

import ast
from dataclasses import dataclass
from pathlib import Path

import bpy
import gpu

ROOTS = ("bpy", "gpu", "gpu_extras", "blf", "bmesh", "mathutils", "bpy_extras", "bl_math", "idprop")
SCENE_DEPENDENT = ("bpy.context", "bpy.data")
SHADER_FUNCTION = "gpu.shader.from_builtin"

# gpu.shader.from_builtin's names in Blender's API reference for 4.0 and
# later (the 2D_/3D_ names were removed in 4.0); later releases add more.
BUILTIN_SHADERS_SINCE_4_0 = frozenset({
    "FLAT_COLOR", "IMAGE", "IMAGE_COLOR", "SMOOTH_COLOR", "UNIFORM_COLOR",
    "POLYLINE_FLAT_COLOR", "POLYLINE_SMOOTH_COLOR", "POLYLINE_UNIFORM_COLOR",
})


@dataclass(frozen=True)
class Use:
    file: str
    line: int
    name: str          # a dotted chain, or a shader name
    shader: bool = False

    def __str__(self):
        return f"{self.file}:{self.line}: {self.name}"


def _chain(node):
    """'a.b.c' for a Name/Attribute chain, else None."""
    parts = []
    while isinstance(node, ast.Attribute):
        parts.append(node.attr)
        node = node.value
    if isinstance(node, ast.Name):
        parts.append(node.id)
        return ".".join(reversed(parts))
    return None


def resolve(chain):
    """The object a dotted Blender chain names in this Blender, or raise LookupError."""
    root, *attributes = chain.split(".")
    try:
        value = __import__(root)
    except ImportError as error:
        raise LookupError(root) from error
    path = root
    for attribute in attributes:
        path += "." + attribute
        if path.startswith("bpy.ops.") and path.count(".") == 3:
            try:
                getattr(value, attribute).get_rna_type()
            except (AttributeError, KeyError) as error:
                raise LookupError(path) from error
            return getattr(value, attribute)
        try:
            value = getattr(value, attribute)
            continue
        except AttributeError:
            pass
        try:
            value = __import__(path, fromlist=["_"])  # a submodule not imported yet
            continue
        except ImportError:
            pass
        rna = getattr(value, "bl_rna", None)
        if rna is not None and (attribute in rna.properties or attribute in rna.functions):
            return value  # an RNA property or function of a bpy.types class
        raise LookupError(path)
    return value


class _Scanner(ast.NodeVisitor):
    """Collects the uses of one module, following this version's branches."""

    def __init__(self, file):
        self.file = file
        self.aliases = {}     # local name -> Blender chain
        self.constants = {}   # module-level name -> static truth value
        self.uses = []

    # -- what a name or expression means here ------------------------------------------

    def blender_chain(self, node):
        chain = _chain(node)
        if chain is None:
            return None
        head, _, rest = chain.partition(".")
        if head not in self.aliases:
            return None
        return self.aliases[head] + ("." + rest if rest else "")

    def static_value(self, node):
        """True/False when this Blender decides the expression, else None."""
        if isinstance(node, ast.Constant):
            return node.value
        if isinstance(node, ast.Name) and node.id in self.constants:
            return self.constants[node.id]
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not):
            value = self.static_value(node.operand)
            return None if value is None else not value
        if isinstance(node, ast.BoolOp):
            values = [self.static_value(v) for v in node.values]
            if isinstance(node.op, ast.And):
                return False if False in values else (None if None in values else True)
            return True if True in values else (None if None in values else False)
        if isinstance(node, ast.Compare) and len(node.ops) == 1 \
                and self.blender_chain(node.left) == "bpy.app.version":
            try:
                other = ast.literal_eval(node.comparators[0])
            except ValueError:
                return None
            compare = {ast.Lt: tuple.__lt__, ast.LtE: tuple.__le__, ast.Gt: tuple.__gt__,
                       ast.GtE: tuple.__ge__, ast.Eq: tuple.__eq__, ast.NotEq: tuple.__ne__}
            operation = compare.get(type(node.ops[0]))
            return None if operation is None else operation(tuple(bpy.app.version), tuple(other))
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "hasattr" \
                and len(node.args) == 2 and isinstance(node.args[1], ast.Constant):
            chain = self.blender_chain(node.args[0])
            if chain is not None and not chain.startswith(SCENE_DEPENDENT):
                try:
                    return hasattr(resolve(chain), node.args[1].value)
                except LookupError:
                    return False
        return None

    def static_strings(self, node):
        """The string values this Blender gives the expression ([] if unknown)."""
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            return [node.value]
        if isinstance(node, ast.IfExp):
            value = self.static_value(node.test)
            if value is None:
                return self.static_strings(node.body) + self.static_strings(node.orelse)
            return self.static_strings(node.body if value else node.orelse)
        return []

    # -- statements --------------------------------------------------------------------

    def visit_block(self, statements):
        for statement in statements:
            if isinstance(statement, ast.If):
                value = self.static_value(statement.test)
                if value is None:
                    self.visit(statement.test)
                    self.visit_block(statement.body)
                    self.visit_block(statement.orelse)
                    continue
                taken = statement.body if value else statement.orelse
                self.visit_block(taken)
                if taken and isinstance(taken[-1], (ast.Return, ast.Raise, ast.Continue, ast.Break)):
                    return  # the rest of this block does not run in this Blender
                continue
            self.visit(statement)

    def generic_visit(self, node):
        for _, value in ast.iter_fields(node):
            if isinstance(value, list) and value and all(isinstance(v, ast.stmt) for v in value):
                self.visit_block(value)
            elif isinstance(value, list):
                for item in value:
                    if isinstance(item, ast.AST):
                        self.visit(item)
            elif isinstance(value, ast.AST):
                self.visit(value)

    def visit_Module(self, node):
        # First the module-level names and version flags (a function may
        # use a flag defined below it), then the code.
        for statement in node.body:
            if isinstance(statement, (ast.Import, ast.ImportFrom)):
                self.register_aliases(statement)
            elif isinstance(statement, ast.Assign) and len(statement.targets) == 1 \
                    and isinstance(statement.targets[0], ast.Name):
                value = self.static_value(statement.value)
                if value is not None:
                    self.constants[statement.targets[0].id] = value
        self.visit_block(node.body)

    def register_aliases(self, node):
        """Registers and returns {local name: Blender chain} of an import statement."""
        chains = {}
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] in ROOTS:
                    local = alias.asname or alias.name.split(".")[0]
                    chains[local] = alias.name if alias.asname else local
        elif node.level == 0 and node.module and node.module.split(".")[0] in ROOTS:
            for alias in node.names:
                chains[alias.asname or alias.name] = f"{node.module}.{alias.name}"
        self.aliases.update(chains)
        return chains

    def visit_Import(self, node):
        for chain in self.register_aliases(node).values():
            self.use(node, chain)

    visit_ImportFrom = visit_Import

    def visit_IfExp(self, node):
        value = self.static_value(node.test)
        if value is None:
            self.generic_visit(node)
        else:
            self.visit(node.body if value else node.orelse)

    def visit_Call(self, node):
        if self.blender_chain(node.func) == SHADER_FUNCTION and node.args:
            for name in self.static_strings(node.args[0]):
                self.uses.append(Use(self.file, node.lineno, name, shader=True))
        self.generic_visit(node)

    def visit_Attribute(self, node):
        chain = self.blender_chain(node)
        if chain is None:
            self.generic_visit(node)
            return
        if isinstance(node.ctx, ast.Load):
            self.use(node, chain)

    def visit_Name(self, node):
        if node.id in self.aliases and isinstance(node.ctx, ast.Load):
            self.use(node, self.aliases[node.id])

    def use(self, node, chain):
        if not chain.startswith(SCENE_DEPENDENT):
            self.uses.append(Use(self.file, node.lineno, chain))


def scan(package_dir):
    """Every Use in the add-on package's Python files (vendored modules left out)."""
    package_dir = Path(package_dir)
    uses = []
    for path in sorted(package_dir.rglob("*.py")):
        relative = path.relative_to(package_dir)
        if relative.parts[0] in ("_vendor", "wheels"):
            continue
        scanner = _Scanner(relative.as_posix())
        scanner.visit(ast.parse(path.read_text(), filename=str(path)))
        uses.extend(scanner.uses)
    return uses


def missing_names(uses):
    """The uses whose chain this Blender does not have."""
    missing, known = [], {}
    for use in uses:
        if use.shader:
            continue
        if use.name not in known:
            try:
                resolve(use.name)
                known[use.name] = True
            except LookupError:
                known[use.name] = False
        if not known[use.name]:
            missing.append(use)
    return missing


_gpu_initialized = []


def gpu_context():
    """Whether shaders can be compiled here: a window, or gpu.init() in the bpy module."""
    if not bpy.app.background:
        return True
    if not _gpu_initialized and hasattr(gpu, "init"):
        try:
            gpu.init()
        except SystemError:
            return False
        _gpu_initialized.append(True)
    return bool(_gpu_initialized)


def missing_shaders(uses):
    """(the shader uses this Blender does not have, how they were checked)."""
    shaders = [u for u in uses if u.shader]
    if gpu_context():
        missing = []
        for use in shaders:
            try:
                gpu.shader.from_builtin(use.name)
            except ValueError:
                missing.append(use)
        return missing, "compiled"
    if bpy.app.version >= (4, 0, 0):
        return [u for u in shaders if u.name not in BUILTIN_SHADERS_SINCE_4_0], "the 4.0+ API reference"
    return None, "not checked (no GPU in background mode; tests/gui/test_blender_api.py compiles them)"
