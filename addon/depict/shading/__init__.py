# SPDX-License-Identifier: GPL-3.0-or-later
"""Shading-based surface editing (thesis ch. 2): strokes drawn on the shaded image."""

classes = ()


def register():
    """Add this system's properties to Blender's types and its tools (after ``classes``)."""


def unregister():
    """Undo ``register()``, in reverse order (before ``classes`` are unregistered)."""


def draw_panel(layout, context):
    layout.operator("depict.analyze_mesh", icon='MOD_SMOOTH')
