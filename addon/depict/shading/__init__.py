# SPDX-License-Identifier: GPL-3.0-or-later
"""Shading-based surface editing (thesis ch. 2): strokes drawn on the shaded image.

Modules:
  properties     stroke list and brush/widget settings stored in the .blend
  api            the Python API: strokes on an object, the stroke list (record, re-solve, replay)
  operators/     depict.shading_stroke (scripted brush), the stroke list's operators, second view
  tools/         depict.shading_draw (the modal brush) and the Shading Stroke toolbar tool
  panel          the Shading panel's contents and sub-panels
  views          the stroke's view (3D viewport or scene camera) and the light
  failure        ShadingFailure, the one error every module raises for the user
  engine         one stroke on a Blender mesh through depict_native.shading
  sessions       the stroke session kept from one stroke to the next
  stroke_store   a stroke of the list as stored in the .blend and back
  mesh_data      mesh reads: attribute layers, sculpt mask, vertex-group weights
  refined_write  refinement's new vertices and faces written into the mesh
  display        Shading Edit display: the widget's rho drawn by a GPU shader (hold/release)
"""

import bpy

from . import display, operators, panel, properties, sessions, tools

classes = (
    *properties.classes,
    *operators.classes,
    *tools.classes,
    *panel.classes,
)


def register():
    """Add this system's properties to Blender's types, its sub-panels, display and tools (after
    ``classes``)."""
    properties.register()
    for cls in panel.SUB_PANELS:
        bpy.utils.register_class(cls)
    display.register()
    tools.register()


def unregister():
    """Undo ``register()``, in reverse order (before ``classes`` are unregistered)."""
    sessions.forget_sessions()
    tools.unregister()
    display.unregister()
    for cls in reversed(panel.SUB_PANELS):
        bpy.utils.unregister_class(cls)
    properties.unregister()


def draw_panel(layout, context):
    panel.draw_panel(layout, context)
