# SPDX-License-Identifier: GPL-3.0-or-later
"""The one place that imports Depict's native core, ``depict_native``.

Two layouts are supported:
  * staged legacy add-on: a copy of the module in ``depict/_vendor/``;
  * extension or pip install: ``depict_native`` on ``sys.path`` (Blender
    installs the extension's wheel into its site-packages).

Whatever goes wrong (missing module, a build for another Python, a build
from other sources) ends up as one human message in ``problem()``:
registration never raises because of it, the panels show it and every
operator reports it through ``require()``.

The one capability check is the build identifier: a hash of the native
sources compiled into the module as ``__build_id__`` (tools/build_id.py).
A staged or packaged add-on records the identifier of the sources it was
made from in ``native_build.txt``; a module that carries another one was not
rebuilt after the sources changed, or is an older install found first. A
copy of the add-on without that file (the sources themselves) takes any build.
"""

import importlib
import platform
import re
import sys
from pathlib import Path

try:
    import tomllib
except ImportError:  # CPython 3.10 (Blender 3.x from blender.org): no manifest there to read
    tomllib = None


_HOW_TO_BUILD = (
    "Build it with 'cmake --build build' and reinstall the staged add-on "
    "(build/addon/depict), or install the Depict extension package, which "
    "bundles the native wheel."
)
_HERE = Path(__file__).resolve().parent
NATIVE_BUILD_FILE = "native_build.txt"  # written by tools/stage_addon.py and tools/package_extension.py


def packaged_for():
    """What the installed package carries the native core for, in words
    ('CPython 3.11 and 3.13 on Linux x86-64 with glibc 2.34 or newer'), or
    None for a development copy."""
    # An extension lists its wheels (depict_native-0.1.0-cp313-cp313-manylinux_2_34_x86_64.whl)
    # in its manifest; a legacy add-on keeps the wheel's tags in _vendor/*.dist-info/WHEEL.
    tags = []
    manifest = _HERE / "blender_manifest.toml"
    if tomllib is not None and manifest.is_file():
        try:
            tags = tomllib.loads(manifest.read_text()).get("wheels", [])
        except tomllib.TOMLDecodeError:
            pass
    for wheel_file in (_HERE / "_vendor").glob("*.dist-info/WHEEL"):
        tags += re.findall(r"(?m)^Tag: (.+)$", wheel_file.read_text())
    pythons = sorted({(m.group(1), m.group(2)) for t in tags if (m := re.search(r"cp(\d)(\d+)-", t))},
                     key=lambda v: (int(v[0]), int(v[1])))
    glibc = sorted({(int(m.group(1)), int(m.group(2))) for t in tags
                    if (m := re.search(r"manylinux_(\d+)_(\d+)_x86_64", t))})
    if not pythons:
        return None
    versions = " and ".join(".".join(v) for v in pythons)
    where = "Linux x86-64" + (" with glibc {}.{} or newer".format(*glibc[-1]) if glibc else "")
    return f"CPython {versions} on {where}"


def how_to_fix(failures=()):
    """What the user can do, given the import failures' messages."""
    packaged = packaged_for()
    glibc = next((m.group(1) for f in failures if (m := re.search(r"GLIBC_(\d+\.\d+)' not found", f))), None)
    if glibc:
        libc = " ".join(platform.libc_ver()).strip() or "an older C library"
        built = f" (it is built for {packaged})" if packaged else ""
        return (f"This Linux has {libc}, older than the glibc {glibc} the native core needs{built}. "
                "Use a newer Linux distribution.")
    if packaged is None:
        return _HOW_TO_BUILD
    here = "CPython {}.{} on {} {}".format(*sys.version_info[:2], platform.system(), platform.machine())
    return (f"The package carries it for {packaged}; this Blender runs {here}. "
            "Install the Depict package made for this Blender and system.")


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


def expected_build():
    """The build identifier of the native sources this add-on was staged or packaged with, or None."""
    path = _HERE / NATIVE_BUILD_FILE
    return path.read_text().strip() if path.is_file() else None


def _check(label, module):
    """Return why a module that imported cannot be used, or None."""
    expected = expected_build()
    build = getattr(module, "__build_id__", None)
    if expected is not None and build != expected:
        return (f"the {label} is build {build or '(none)'}, but this add-on was made from the sources of "
                f"build {expected}: the module is stale or from another version")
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
            + "; ".join(failures) + ". " + how_to_fix(failures)
        )
    else:
        _problem = (
            f"Depict's native core (depict_native) is not installed for Blender's "
            f"Python ({_python_tag()}). " + how_to_fix()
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
