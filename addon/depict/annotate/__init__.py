# SPDX-License-Identifier: GPL-3.0-or-later
"""Structured annotations (thesis ch. 3): primitives and annotations over a drawing.

    properties.py   the model in the .blend (Scene.depict_annotate), the operators' stroke points
    api.py          the Python API: rebuild, and one edit at a time (add, replace, annotate)
    operators/      the operators: primitives, annotations, JSON files, the drawing, armature/surface/colours
    tools/          the Annotate tool: strokes, handle drags, cross-section modes, context menu, overlay
    panel.py        the sidebar's Annotate panel and sub-panels
    schema.py       the JSON format (pure Python)
    model.py        scene data -> canonical dict -> native ModelBuilder -> part objects; the model frame
    handles.py      handle positions and drags (pure, over the native core)
    messages.py     user-facing messages for the native core's errors
    drawing.py      the drawing's underlay, 2D camera, checking view
    upright.py      scenes made before the upright frame, converted once
    armature.py     bones along the spines, joined at connections
    one_surface.py  the parts' voxel union with blended junctions
    colours.py      the drawing projected onto the parts as texture layers
"""

from . import operators, panel, properties, tools, upright

classes = (
    *properties.classes,
    *operators.classes,
    *tools.classes,
    *panel.classes,
)


def register():
    """Add this system's properties to Blender's types, its load handler and its tools (after ``classes``)."""
    properties.register()
    tools.register()
    upright.register()


def unregister():
    """Undo ``register()``, in reverse order (before ``classes`` are unregistered)."""
    upright.unregister()
    tools.unregister()
    properties.unregister()


def draw_panel(layout, context):
    panel.draw(layout, context)
