"""A missing or mismatched native core gives a clear message, never a traceback.

The add-on is disabled, its modules are dropped, the native module is hidden
(or replaced by a stand-in of the wrong version) through sys.modules, and
the add-on is enabled again, so native.py runs its import for real.
"""

import sys
import types

import addon_utils
import bpy
import pytest

from test_registration import PANELS, draw_panel


def _reload_addon(addon_name):
    """Disable, forget and enable the add-on again; returns the registration errors."""
    addon_utils.disable(addon_name)
    for name in [n for n in sys.modules if n == addon_name or n.startswith(addon_name + ".")]:
        if "._vendor" not in name:  # a C extension cannot be unloaded; keep the vendored copy
            del sys.modules[name]
    errors = []
    addon_utils.enable(addon_name, default_set=True, handle_error=errors.append)
    return errors


class _FailingImport:
    """A meta path finder that fails the import of some names like a bad build does."""

    def __init__(self, names):
        self.names = set(names)

    def find_spec(self, name, path=None, target=None):
        if name in self.names:
            raise ImportError(f"{name}: undefined symbol: _PyObject_SomethingFromAnotherPython")
        return None


FAILS = object()  # replacement meaning "the import raises ImportError"


@pytest.fixture
def native_replaced(addon_name):
    """Call with {module name: replacement module, None or FAILS}; restored afterwards."""
    saved = {}
    finder = _FailingImport(())
    sys.meta_path.insert(0, finder)

    def replace(replacements):
        for name, module in replacements.items():
            saved.setdefault(name, sys.modules.get(name))
            if module is FAILS:
                sys.modules.pop(name, None)
                finder.names.add(name)
            else:
                sys.modules[name] = module
        return _reload_addon(addon_name)

    yield replace
    sys.meta_path.remove(finder)
    for name, module in saved.items():
        if module is None:
            sys.modules.pop(name, None)
        else:
            sys.modules[name] = module
    assert _reload_addon(addon_name) == []
    assert sys.modules[addon_name].native.available()


def _native_names(addon_name):
    return (addon_name + "._vendor.depict_native", "depict_native")


def test_missing_native_core(addon_name, native_replaced):
    errors = native_replaced({name: None for name in _native_names(addon_name)})
    assert errors == [], "registration raised"
    native = sys.modules[addon_name].native
    assert not native.available()
    message = native.problem()
    assert "native core (depict_native) is not installed" in message
    python = "CPython {}.{}".format(*sys.version_info[:2])
    if native.packaged_for() is None:  # a development copy: how to build it
        assert "cmake --build build" in message
    else:  # a package: what it carries, and what this Blender runs
        assert f"The package carries it for {native.packaged_for()}; this Blender runs {python}" in message
        assert "CPython 3.11 and 3.13 on Linux x86-64 with glibc 2." in message

    # Every panel shows it.
    for name in PANELS:
        assert "native core (depict_native) is not installed" in draw_panel(name).text()

    # The operator reports it as an error (bpy.ops raises it as RuntimeError)
    # and changes nothing.
    bpy.ops.mesh.primitive_ico_sphere_add()
    names_before = set(bpy.context.object.data.attributes.keys())
    with pytest.raises(RuntimeError, match=r"native core \(depict_native\) is not installed"):
        bpy.ops.depict.analyze_mesh()
    assert set(bpy.context.object.data.attributes.keys()) == names_before


def test_stale_native_core(addon_name, native_replaced):
    # The real module under another build identifier: same version, every
    # function there, but built from other sources.
    native = sys.modules[addon_name].native
    expected = native.expected_build()
    assert expected is not None and native.load().__build_id__ == expected, "the staged add-on records its build"
    stale = types.ModuleType("depict_native")
    stale.__dict__.update(native.load().__dict__)
    stale.__build_id__ = "0123456789abcdef"
    errors = native_replaced({name: stale for name in _native_names(addon_name)})
    assert errors == []
    message = sys.modules[addon_name].native.problem()
    assert f"is build 0123456789abcdef, but this add-on was made from the sources of build {expected}" in message
    assert "stale" in message
    bpy.ops.mesh.primitive_ico_sphere_add()
    with pytest.raises(RuntimeError, match="build 0123456789abcdef"):
        bpy.ops.depict.analyze_mesh()


def test_native_core_that_fails_to_import(addon_name, native_replaced):
    # A build for another Python raises ImportError from inside the import.
    errors = native_replaced({name: FAILS for name in _native_names(addon_name)})
    assert errors == []
    message = sys.modules[addon_name].native.problem()
    assert message.startswith("Depict's native core could not be loaded")
    assert "undefined symbol" in message
    bpy.ops.mesh.primitive_ico_sphere_add()
    with pytest.raises(RuntimeError, match="could not be loaded"):
        bpy.ops.depict.analyze_mesh()


def test_a_linux_older_than_the_package_is_named(addon):
    failure = ("the installed module failed to import (ImportError: /lib/x86_64-linux-gnu/libm.so.6: "
               "version `GLIBC_2.35' not found (required by .../_core.cpython-311-x86_64-linux-gnu.so))")
    message = addon.native.how_to_fix([failure])
    assert "older than the glibc 2.35 the native core needs" in message
    assert "Use a newer Linux distribution" in message
