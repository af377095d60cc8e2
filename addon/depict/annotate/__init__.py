# SPDX-License-Identifier: GPL-3.0-or-later
"""Structured annotations (thesis ch. 3): primitives and annotations over a drawing."""

classes = ()


def register():
    """Add this system's properties to Blender's types and its tools (after ``classes``)."""


def unregister():
    """Undo ``register()``, in reverse order (before ``classes`` are unregistered)."""


def draw_panel(layout, context):
    layout.label(text="Structured annotations", icon='OUTLINER_OB_EMPTY')
