# SPDX-License-Identifier: GPL-3.0-or-later
"""The one place that imports Depict's native core, ``depict_native``.

Two layouts are supported:
  * staged legacy add-on: a copy of the module in ``depict/_vendor/``;
  * extension or pip install: ``depict_native`` on ``sys.path`` (Blender
    installs the extension's wheel into its site-packages).

Whatever goes wrong (missing module, a build for another Python, an old
build without the functions the add-on calls) ends up as one human message
in ``problem()``: registration never raises because of it, the panels show
it and every operator reports it through ``require()``.
"""

import importlib
import sys

from .version import VERSION

# Functions and types the add-on calls. A build that lacks one of them is
# from another version of the sources.
REQUIRED_NAMES = (
    "MeshError",
    "validate_mesh",
    "cotan_laplacian",
    "mixed_voronoi_areas",
    "vertex_normals",
    "TriangleBvh",
    "texture",
)

_HOW_TO_FIX = (
    "Build it with 'cmake --build build' and reinstall the staged add-on "
    "(build/addon/depict), or install the Depict extension package, which "
    "bundles the native wheel."
)

_module = None
_problem = None
_loaded = False


def _python_tag():
    return "CPython {}.{}".format(*sys.version_info[:2])


def _import_candidates():
    """Yield (label, module or exception) for each place the module may be."""
    package = __package__  # "depict" or "bl_ext.<repo>.depict"
    for label, name in (
        ("vendored copy", package + "._vendor.depict_native"),
        ("installed module", "depict_native"),
    ):
        try:
            yield label, importlib.import_module(name)
        except ModuleNotFoundError as error:
            # Only "this layout is absent" is expected; a missing dependency
            # inside a present module (e.g. NumPy) is a real problem.
            absent = error.name is not None and (
                name == error.name or name.startswith(error.name + ".")
            )
            yield label, None if absent else error
        except Exception as error:  # an ABI mismatch raises ImportError, others anything
            yield label, error


def _check(label, module):
    """Return why a module that imported cannot be used, or None."""
    version = getattr(module, "__version__", None)
    if version != VERSION:
        return f"the {label} is version {version}, but this add-on is version {VERSION}"
    missing = [name for name in REQUIRED_NAMES if not hasattr(module, name)]
    if missing:
        return "the {} is incomplete (missing {})".format(label, ", ".join(missing))
    return None


def load():
    """Import the native core once; later calls return the cached result."""
    global _module, _problem, _loaded
    if _loaded:
        return _module
    _loaded = True
    failures = []
    for label, result in _import_candidates():
        if result is None:
            continue
        if isinstance(result, BaseException):
            failures.append(f"the {label} failed to import ({type(result).__name__}: {result})")
            continue
        failure = _check(label, result)
        if failure is None:
            _module, _problem = result, None
            return _module
        failures.append(failure)
    if failures:
        _problem = (
            f"Depict's native core could not be loaded in Blender's Python ({_python_tag()}): "
            + "; ".join(failures) + ". " + _HOW_TO_FIX
        )
    else:
        _problem = (
            f"Depict's native core (depict_native) is not installed for Blender's "
            f"Python ({_python_tag()}). " + _HOW_TO_FIX
        )
    return None


def available():
    """True if the native core imported and matches this add-on."""
    return load() is not None


def problem():
    """The human message explaining why the native core is unavailable, or None."""
    load()
    return _problem


def require(operator):
    """The native module, or None after reporting the problem on ``operator``."""
    module = load()
    if module is None:
        operator.report({'ERROR'}, _problem)
    return module
