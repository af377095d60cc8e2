# SPDX-License-Identifier: GPL-3.0-or-later
"""Direct texture placement (thesis ch. 1): textures that slide over the surface.

Modules: properties (what a mesh stores), session (the Python API that the
operators and the modal tools call), arrays (pure NumPy), picking, images,
material, bake, operators/, panel.
"""

import bpy

from . import images, operators, panel, properties, session

classes = (
    *properties.classes,
    *operators.classes,
    *panel.classes,
)


@bpy.app.handlers.persistent
def _after_load(*_args):
    session.clear_caches()


@bpy.app.handlers.persistent
def _after_undo(*_args):
    images.refresh_stale_masks()


_HANDLERS = (
    (bpy.app.handlers.load_post, _after_load),
    (bpy.app.handlers.undo_post, _after_undo),
    (bpy.app.handlers.redo_post, _after_undo),
)


def register():
    """Add this system's properties to Blender's types and its tools (after ``classes``)."""
    properties.register()
    for handlers, handler in _HANDLERS:
        if handler not in handlers:
            handlers.append(handler)


def unregister():
    """Undo ``register()``, in reverse order (before ``classes`` are unregistered)."""
    for handlers, handler in reversed(_HANDLERS):
        if handler in handlers:
            handlers.remove(handler)
    session.clear_caches()
    properties.unregister()


def draw_panel(layout, context):
    panel.draw(layout, context)
