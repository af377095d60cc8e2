# SPDX-License-Identifier: GPL-3.0-or-later
"""Annotate Drawing (the drawing's underlay, 2D camera and checking view: annotate/drawing.py) and the
work view's middle-mouse pan."""

import bpy
from bpy.props import FloatProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from ...utils import redo
from .. import api, drawing, model


class DEPICT_OT_work_view_pan(bpy.types.Operator):
    """Pan the view through the drawing's camera (middle mouse there pans and keeps the camera)"""
    bl_idname = "depict.work_view_pan"
    bl_label = "Pan Work View"
    bl_options = {'INTERNAL'}

    @classmethod
    def poll(cls, context):
        return drawing.in_work_view(context)

    def invoke(self, context, event):
        # Blender's own pan runs on (modal) in its place: this operator is done.
        return {'FINISHED'} if bpy.ops.view3d.move('INVOKE_DEFAULT') & {'RUNNING_MODAL', 'FINISHED'} \
            else {'PASS_THROUGH'}


class DEPICT_OT_annotate_drawing(redo.FileBrowserOperator, bpy.types.Operator, ImportHelper):
    """Open a drawing to annotate: image underlay, orthographic 2D camera and a 3D checking view"""
    bl_idname = "depict.annotate_drawing"
    bl_label = "Annotate Drawing"
    bl_options = {'REGISTER', 'UNDO'}

    filter_glob: StringProperty(default="*.png;*.jpg;*.jpeg;*.bmp;*.tif;*.tiff;*.webp", options={'HIDDEN'})
    size: FloatProperty(name="Size", default=4.0, min=1e-3, unit='LENGTH',
                        description="World width of the drawing's larger side")

    @classmethod
    def poll(cls, context):
        return context.scene is not None and context.mode == 'OBJECT'

    def execute(self, context):
        image, problem = drawing.load_image(bpy.path.abspath(self.filepath))
        if image is None:
            self.report({'ERROR'}, problem)
            return {'CANCELLED'}
        scene = context.scene
        s = model.settings(scene)
        s.image_path = self.filepath
        # Primitives are in world units: with some already placed, the drawing keeps its scale.
        api.set_up_drawing(context, image, keep_size=len(s.primitives) > 0, size=self.size)
        if len(s.primitives):
            api.rebuild_quietly(scene)
        hidden = drawing.hide_covering(scene)
        if getattr(context, "window", None) is not None and drawing.set_up_views(context) is None:
            self.report({'WARNING'}, "No second 3D view for checking the model: this screen cannot be "
                                     "split (leave full-screen mode, or open one with View > Area > Vertical Split)")
        note = f"; hid {', '.join(hidden)}, which covered it (Alt+H shows it again)" if hidden else ""
        self.report({'INFO'}, f"Annotating '{image.name}' ({image.size[0]} x {image.size[1]} px){note}")
        return {'FINISHED'}


classes = (DEPICT_OT_annotate_drawing, redo.file_browser_twin(DEPICT_OT_annotate_drawing), DEPICT_OT_work_view_pan)
