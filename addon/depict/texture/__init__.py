# SPDX-License-Identifier: GPL-3.0-or-later
"""Direct texture placement (thesis ch. 1): textures that slide over the surface.

Modules:
  properties   what a mesh stores (Mesh.depict_texture) and the tools' settings
  api          the Python API: what operators, tools, touch, the workflow,
               other systems and scripts call
  operators/   the depict.* texture operators (buttons, F3), thin over api
  tools/       the modal viewport tools and the toolbar's WorkSpaceTools
  panel        the Texture sidebar panel's contents and sub-panels
  live         LiveSession: one layer's native deformation session
  sessions     the cache of live sessions
  stack        a mesh's layers: add (initial placement), remove, reorder
  layers       finding a layer; state tokens
  geometry     a mesh's triangle arrays, cached and checked
  airbrush     one airbrush stroke, the mask's upload throttled
  errors       TextureOperationError; the native core or why it is missing
  arrays       pure NumPy (image units, UV loops, similarities)
  picking      surface points from region pixels and locations
  images, material, bake   the mask images, the layered material, baking
"""

import bpy

from . import images, operators, panel, properties, sessions, tools

classes = (
    *properties.classes,
    *operators.classes,
    *tools.classes,
    *panel.classes,
)


@bpy.app.handlers.persistent
def _after_load(*_args):
    sessions.clear_caches()


@bpy.app.handlers.persistent
def _after_undo(*_args):
    images.refresh_stale_masks()


_HANDLERS = (
    (bpy.app.handlers.load_post, _after_load),
    (bpy.app.handlers.undo_post, _after_undo),
    (bpy.app.handlers.redo_post, _after_undo),
)


def register():
    """Add this system's properties to Blender's types, its handlers and its tools (after ``classes``)."""
    properties.register()
    for handlers, handler in _HANDLERS:
        if handler not in handlers:
            handlers.append(handler)
    tools.register()


def unregister():
    """Undo ``register()``, in reverse order (before ``classes`` are unregistered)."""
    tools.unregister()
    for handlers, handler in reversed(_HANDLERS):
        if handler in handlers:
            handlers.remove(handler)
    sessions.clear_caches()
    properties.unregister()


def draw_panel(layout, context):
    panel.draw(layout, context)
