# SPDX-License-Identifier: GPL-3.0-or-later
"""What the model operators share: the native core checked once, stroke points in pixels or world units,
and the redo panel's layout."""

import numpy as np
from bpy.props import EnumProperty

from ... import native
from .. import model

UNITS = (
    ('PIXELS', "Pixels", "Drawing pixels: origin top-left, y down"),
    ('WORLD', "World", "World units on the drawing plane: x right, y up from the drawing's centre "
                       "(the model frame, model.world_matrix)"),
)


def units_property(default):
    return EnumProperty(name="Units", items=UNITS, default=default)


def coords(collection):
    """The (n, 2) coordinates of a DepictStrokePoint collection."""
    P = np.empty(len(collection) * 2, dtype=np.float64)
    collection.foreach_get("co", P)
    return P.reshape(-1, 2)


def points(op, context, collection):
    """A DepictStrokePoint collection as drawing-plane xy (n, 2), from the operator's units."""
    P = coords(collection)
    if op.units == 'WORLD':
        return P
    return model.pixels_to_drawing(context.scene, P)


class ModelOperator:
    """Base of the model operators: execute() checks for the native core once, then calls
    ``run(context, an)`` (``an`` = ``depict_native.annotate``), which returns the operator's status."""
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return context.scene is not None and context.mode == 'OBJECT'

    def execute(self, context):
        core = native.require(self)
        if core is None:
            return {'CANCELLED'}
        return self.run(context, core.annotate)


def has_primitives(op, scene):
    """Whether the scene's model has a primitive; reports what to do when it has none."""
    if len(model.settings(scene).primitives):
        return True
    op.report({'ERROR'}, "The model has no primitives: add a cylinder or an ellipsoid first")
    return False


def draw_redo(layout, op, names):
    """The redo panel (F9) of an operator: its properties ``names``."""
    layout.use_property_split = True
    for name in names:
        layout.prop(op, name)
