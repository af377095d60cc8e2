# SPDX-License-Identifier: GPL-3.0-or-later
"""Depict: 2D-centric modeling tools backed by a native geometry core.

Installs two ways from the same folder:
  * Blender 3.4 to 4.1: legacy add-on, read from ``bl_info`` below;
  * Blender 4.2+: extension, read from ``blender_manifest.toml`` (which also
    lists the native wheel).
Every import inside the package is relative, so it works as ``depict`` and
as ``bl_ext.<repo>.depict``.
"""

# Blender parses this literal without running the module: keep it a literal.
# The version must match blender_manifest.toml, pyproject.toml and
# version.py (tests/addon/test_version.py checks that they agree).
bl_info = {
    "name": "Depict",
    "author": "Depict developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > Depict",
    "description": "Direct texture placement, shading-based editing and structured annotations",
    "doc_url": "",
    "category": "Mesh",
}

import bpy

from . import annotate, interface, menus, native, operators, preferences, shading, texture, touch
from .utils import redo

# Each system package owns its classes, its properties on Blender's types
# and its tools (register()/unregister()); interface.py draws each one's
# panel contents (draw_panel). Tools join the toolbar in registration order,
# which is the workflow's (thesis conclusion): annotate, shading, texture.
SYSTEMS = (annotate, shading, texture, touch)

classes = (
    preferences.DepictPreferences,
    *operators.classes,
    *(cls for system in SYSTEMS for cls in system.classes),
    *interface.classes,
    *menus.classes,
)


def register():
    native.load()
    for cls in classes:
        bpy.utils.register_class(cls)
    for system in SYSTEMS:
        system.register()
    menus.register()
    if native.problem():
        # One console line, not a traceback: the panels and the operators'
        # reports carry the full message.
        print("Depict:", native.problem())


def unregister():
    redo.unregister()
    menus.unregister()
    for system in reversed(SYSTEMS):
        system.unregister()
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
