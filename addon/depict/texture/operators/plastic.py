# SPDX-License-Identifier: GPL-3.0-or-later
"""depict.make_plastic (thesis §1.3, §1.4 "plastic deformation", Figs. 1.4, 1.5)."""

import bpy

from .. import api
from .common import TextureOperator


class DEPICT_OT_make_plastic(TextureOperator, bpy.types.Operator):
    """Keep the texture's current deformation without its pins, so that later deformations start from here"""

    bl_idname = "depict.make_plastic"
    bl_label = "Make Plastic"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        def body(core, obj):
            live = api.get_session(obj, self.target_layer(obj), core)
            pins = len(live.pins)
            live.make_plastic()
            live.commit()
            return f"Texture '{live.name}' made plastic ({pins} pins dropped)"
        return self.run(context, body)


classes = (DEPICT_OT_make_plastic,)
