# SPDX-License-Identifier: GPL-3.0-or-later
"""The annotate system's operators (thesis ch. 3), one module per group; each is a thin shell over
annotate.api:

    primitives.py   add a cylinder or an ellipsoid, remove one, drag a handle, handles and cross-section keys
    annotations.py  add, remove and edit annotations
    files.py        load and save the JSON description
    drawing.py      Annotate Drawing, the work view's pan
    parts.py        Make Armature, Make One Surface, Colours from Drawing
    base.py         what they share (the native core, stroke points, the redo panel)
"""

from . import annotations, drawing, files, parts, primitives

classes = (
    *primitives.classes,
    *annotations.classes,
    *files.classes,
    *drawing.classes,
    *parts.classes,
)
