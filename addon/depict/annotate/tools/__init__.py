# SPDX-License-Identifier: GPL-3.0-or-later
"""The Annotate tool (thesis §3.4): the toolbar tool and its modal operators.

    workspace.py     the workspace tool: keymap, settings line, overlay handler
    stroke.py        depict.annotate_stroke: strokes make primitives, connections, over-sketches; handle drags
    sections.py      the cross-section canvas (Alt+C) and same tilt / scale picking (Alt+T / Alt+S)
    context_menu.py  the right-click menu for the cross-section under the mouse
    overlay.py       what the tool draws (spines, handles, sheets, annotations), with utils/draw.py
    viewport.py      the mouse on the drawing plane, facing views, hints, the operators' shared bases
"""

from . import context_menu, sections, stroke, workspace

classes = (
    stroke.DEPICT_OT_annotate_stroke,
    *sections.classes,
    *context_menu.classes,
)


def register():
    """Register the workspace tool, its overlay and keymap (after ``classes``)."""
    workspace.register()


def unregister():
    """Undo ``register()`` (before ``classes`` are unregistered)."""
    workspace.unregister()
