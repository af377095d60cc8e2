# SPDX-License-Identifier: GPL-3.0-or-later
"""depict.bake_textures: all of a mesh's Depict textures into one image."""

import bpy
from bpy.props import BoolProperty, IntProperty, StringProperty

from ...utils import long_work
from .. import api, bake
from .common import OperatorProblem, TextureOperator


class DEPICT_OT_bake_textures(long_work.LongWork, TextureOperator, bpy.types.Operator):
    """Bake every Depict texture of the mesh into one image on a new UV map, with a material that shows it"""

    bl_idname = "depict.bake_textures"
    bl_label = "Bake to One Texture"
    bl_options = {'REGISTER', 'UNDO'}
    long_work_text = "Baking textures"

    resolution: IntProperty(name="Resolution", default=1024, min=16, max=bake.MAX_RESOLUTION, soft_max=4096,
                            description="Width and height of the baked image in pixels (a 4096² bake takes "
                                        "minutes and about 3 GB of memory)")
    margin: IntProperty(name="Margin", default=8, min=0, max=64, subtype='PIXEL')
    uv_map: StringProperty(name="UV Map", default=bake.BAKED_UV_MAP)
    assign: BoolProperty(name="Use Baked Material", default=True,
                         description="Put the baked material in the first material slot")

    def work(self, context, token):
        def body(core, obj):
            api.mesh_geometry(core, obj)  # refuses NaN, extreme scale or an inside-out mesh first
            try:
                image = yield from bake.bake_textures_steps(context, obj, self.resolution, self.margin,
                                                            self.uv_map, self.assign)
            except (bake.BakeProblem, RuntimeError) as error:  # Blender's bake raises RuntimeError
                raise OperatorProblem(f"Bake failed: {error}") from None
            return f"Baked into '{image.name}' on UV map '{self.uv_map}'"
        return (yield from self.run_steps(context, body))


classes = (DEPICT_OT_bake_textures,)
