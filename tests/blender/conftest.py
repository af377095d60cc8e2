"""Enable the Depict add-on once per session, and reset Blender's file around each test.

The add-on comes in one of two ways:
  * legacy add-on "depict" from BLENDER_USER_SCRIPTS (Blender 3.4, or bpy);
  * extension "bl_ext.user_default.depict", installed from the package zip
    named by DEPICT_EXTENSION_ZIP (Blender 4.2+ / bpy only): this proves the
    manifest and the bundled wheel.
"""

import importlib
import os
import sys
from pathlib import Path

import bpy  # first: under the bpy module, importing it puts addon_utils on sys.path
import addon_utils  # noqa: E402
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tests/real_data.py

EXTENSION_ZIP = os.environ.get("DEPICT_EXTENSION_ZIP")


def _raise(error):
    raise error


def _enable():
    if EXTENSION_ZIP:
        result = bpy.ops.extensions.package_install_files(
            filepath=EXTENSION_ZIP, repo="user_default", enable_on_install=True
        )
        assert result == {'FINISHED'}, result
        name = "bl_ext.user_default.depict"
    else:
        name = "depict"
        addon_utils.enable(name, default_set=True, handle_error=_raise)
    assert name in bpy.context.preferences.addons, f"add-on {name} did not enable"
    return name


@pytest.fixture(scope="session")
def addon_name():
    """The add-on's module name: "depict" or "bl_ext.user_default.depict"."""
    name = _enable()
    yield name
    addon_utils.disable(name, default_set=True)


@pytest.fixture
def addon(addon_name):
    """The add-on's package (e.g. ``addon.native``, ``addon.bridge.mesh``)."""
    return importlib.import_module(addon_name)


@pytest.fixture(autouse=True)
def factory_file(addon_name):
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    yield
    bpy.ops.wm.read_homefile(use_factory_startup=True)
