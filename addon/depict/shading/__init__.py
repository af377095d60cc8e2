# SPDX-License-Identifier: GPL-3.0-or-later
"""Shading-based surface editing (thesis ch. 2): strokes drawn on the shaded image.

Modules:
  properties  stroke list and brush/widget settings stored in the .blend
  views       the stroke's view (3D viewport or scene camera) and the light
  failure     ShadingFailure, the one error every module raises for the user
  engine      one stroke on a Blender mesh through depict_native.shading
  mesh_data   mesh reads; refinement's new vertices/faces with interpolated attributes
  history     the stroke list: record, re-solve and replay
  operators   depict.shading_stroke (scripted brush), list operators, second view
  display     Shading Edit display: the widget's rho drawn by a GPU shader (hold/release)
  tool        depict.shading_draw: the modal brush (mouse or pen)
  interface   panel contents and sub-panels
"""

import bpy

from . import display, history, interface, operators, properties, tool

classes = (
    *properties.classes,
    *operators.classes,
    *tool.classes,
    interface.DEPICT_UL_shading_strokes,
)
# Sub-panels of the Shading panel (interface.py of the add-on), which is
# registered after the systems' classes: they register in register().
_SUB_PANELS = tuple(cls for cls in interface.classes if cls is not interface.DEPICT_UL_shading_strokes)


def register():
    """Add this system's properties to Blender's types and its tools (after ``classes``)."""
    properties.register()
    for cls in _SUB_PANELS:
        bpy.utils.register_class(cls)
    display.register()
    tool.register()


def unregister():
    """Undo ``register()``, in reverse order (before ``classes`` are unregistered)."""
    history.forget_sessions()
    tool.unregister()
    display.unregister()
    for cls in reversed(_SUB_PANELS):
        bpy.utils.unregister_class(cls)
    properties.unregister()


def draw_panel(layout, context):
    interface.draw_panel(layout, context)
