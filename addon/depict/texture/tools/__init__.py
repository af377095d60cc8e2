# SPDX-License-Identifier: GPL-3.0-or-later
"""The texture system's interactive tools in the 3D viewport (thesis ch. 1
§1.3). User guide: docs/texture_tools.md.

Modules:
  modal        TextureModal, the life cycle every modal tool shares
  place        depict.texture_place: G/R/S-like placement (Place tool)
  two_points   its method Two Points: click where two texture points go
  deform       depict.texture_deform: drag = live constraint, release = pin
  glue         depict.texture_glue: the glue brush
  blend        depict.texture_blend: the transparency airbrush
  radius       depict.texture_radius: F, the radius widget and brush radius
  workspace    the toolbar tools, their settings, spare keys, hover circle
  overlay      pins, glue and folds over the viewport while a tool is active
  motion       pure logic (no bpy): G/R/S, radius control, screen brush
  draw         the marks' colours and shapes (drawn with utils.draw)
"""

from . import blend, deform, glue, overlay, place, radius, workspace

classes = (
    *place.classes,
    *deform.classes,
    *glue.classes,
    *blend.classes,
    workspace.DEPICT_OT_texture_brush_modifier,
    *radius.classes,
)


def register():
    """The toolbar tools, spare keys and overlay (after ``classes``)."""
    workspace.register()
    overlay.register()


def unregister():
    """Undo ``register()`` (before ``classes`` are unregistered)."""
    overlay.unregister()
    workspace.unregister()
