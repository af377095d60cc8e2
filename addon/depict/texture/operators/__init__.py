# SPDX-License-Identifier: GPL-3.0-or-later
"""The texture system's operators (thesis ch. 1), one module per group;
each is a thin shell over texture.api (the Python API)."""

from . import bake, blend, common, constraints, glue, layers, placement, plastic

classes = (
    common.DepictStrokePoint,
    *layers.classes,
    *placement.classes,
    *constraints.classes,
    *glue.classes,
    *plastic.classes,
    *blend.classes,
    *bake.classes,
)
