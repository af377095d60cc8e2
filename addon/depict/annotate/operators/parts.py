# SPDX-License-Identifier: GPL-3.0-or-later
"""What the parts make: an armature (armature.py), one blended surface (one_surface.py) and the drawing's
colours as texture layers (colours.py)."""

import bpy
from bpy.props import FloatProperty, IntProperty

from ... import native
from ...texture import api as texture
from ...utils import long_work
from .. import api, armature, colours, model, one_surface
from ..messages import explain
from . import base


class DEPICT_OT_make_armature(base.ModelOperator, bpy.types.Operator):
    """Turn the model's spines into an armature joined at the connections, parent the parts weighted to their bones"""
    bl_idname = "depict.make_armature"
    bl_label = "Make Armature"

    bones_per_spine: IntProperty(name="Bones per Spine", default=3, min=1, max=32,
                                 description="Bones along each cylinder's spine (an ellipsoid gets one)")

    def run(self, context, an):
        scene = context.scene
        if not base.has_primitives(self, scene):
            return {'CANCELLED'}
        try:
            result, _ = api.rebuild(an, scene)
        except ValueError as error:
            self.report({'ERROR'}, explain(error))
            return {'CANCELLED'}
        if model.merged_object(scene) is not None:
            self.report({'ERROR'}, f"The model has {len(result.parts)} parts, shown as one mesh: an armature is "
                        f"made for up to {model.MERGED_PARTS} parts")
            return {'CANCELLED'}
        _obj, bones, parts = armature.make(context, result, self.bones_per_spine, one_surface.surface_object(scene))
        self.report({'INFO'}, f"Armature with {bones} bones for {parts} parts")
        return {'FINISHED'}


class DEPICT_OT_make_surface(long_work.LongWork, bpy.types.Operator):
    """Make the model's parts into one closed surface with smooth blends where they meet (remade on every rebuild)"""
    bl_idname = "depict.make_surface"
    bl_label = "Make One Surface"
    bl_options = {'REGISTER', 'UNDO'}
    long_work_text = "Making one surface"

    blend_radius: FloatProperty(name="Blend Radius", default=0.0, min=0.0, unit='LENGTH',
                                description="Width of the fillet where parts meet; 0: 2% of the drawing's width")
    voxel_size: FloatProperty(name="Voxel Size", default=0.0, min=0.0, unit='LENGTH',
                              description="Detail of the remeshed surface; 0: 0.4% of the drawing's width "
                                          "(at most half the blend radius)")

    @classmethod
    def poll(cls, context):
        return context.scene is not None and context.mode == 'OBJECT'

    def invoke(self, context, event):
        s = model.settings(context.scene)
        self.blend_radius, self.voxel_size = s.blend_radius, s.voxel_size
        return self.start(context)

    def work(self, context, token):
        core = native.require(self)
        if core is None:
            return {'CANCELLED'}
        scene = context.scene
        s = model.settings(scene)
        if not base.has_primitives(self, scene):
            return {'CANCELLED'}
        try:
            # The parts as the model has them (an unchanged part's mesh is left untouched).
            api.rebuild(core.annotate, scene, surface=False)
            V, F, _parts = yield from one_surface.make_steps(core.annotate, scene, token, self.blend_radius,
                                                             self.voxel_size)
        except ValueError as error:
            self.report({'ERROR'}, explain(error))
            return {'CANCELLED'}
        s["blend_radius"], s["voxel_size"] = self.blend_radius, self.voxel_size  # (no update: written below)
        note = one_surface.write(scene, V, F)
        obj = one_surface.surface_object(scene)
        radius, voxel = one_surface.resolved(scene)
        self.report({'INFO'}, f"One surface of {len(obj.data.vertices)} vertices from "
                    f"{len(model.part_objects(scene))} parts (blend radius {radius:.3g}, voxel {voxel:.3g})"
                    + (f"; {note}" if note else ""))
        return {'FINISHED'}


class DEPICT_OT_remove_surface(bpy.types.Operator):
    """Remove the one surface and show the separate parts again"""
    bl_idname = "depict.remove_surface"
    bl_label = "Remove One Surface"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        return context.scene is not None and context.mode == 'OBJECT' and \
            one_surface.surface_object(context.scene) is not None

    def execute(self, context):
        one_surface.remove(context.scene)
        return {'FINISHED'}


class DEPICT_OT_project_drawing(bpy.types.Operator):
    """Colour the model (its parts or its one surface) with the drawing, projected from its view as texture layers"""
    bl_idname = "depict.project_drawing"
    bl_label = "Colours from Drawing"
    bl_options = {'REGISTER', 'UNDO'}

    outline_width: bpy.props.FloatProperty(
        name="Outline Width", default=6.0, min=0.0, soft_max=40.0, subtype='PIXEL',
        description="Width of the drawing's outlines in drawing pixels: this much of each part's border in the "
                    "drawing is not taken as its colour")
    only_selected: bpy.props.BoolProperty(name="Only Selected Parts", default=False,
                                          description="Colour the selected parts only (all parts still hide "
                                                      "one another)")

    @classmethod
    def poll(cls, context):
        scene = context.scene
        if scene is None or context.mode != 'OBJECT' or model.settings(scene).image is None:
            return False
        return bool(model.part_objects(scene))

    def execute(self, context):
        parts = colours.shown_objects(context.scene)
        if self.only_selected:
            parts = [o for o in parts if o.select_get()]
            if not parts:
                self.report({'ERROR'}, "No part of the model is selected")
                return {'CANCELLED'}
        try:
            added, notes = colours.project_drawing(context, parts, self.outline_width)
        except (colours.ProjectionProblem, texture.TextureOperationError) as problem:
            self.report({'ERROR'}, str(problem))
            return {'CANCELLED'}
        for note in notes:
            self.report({'WARNING'}, note)
        self.report({'INFO'}, f"The drawing's colours on {len(parts)} parts ({added} texture layers)")
        return {'FINISHED'}


classes = (DEPICT_OT_make_armature, DEPICT_OT_make_surface, DEPICT_OT_remove_surface, DEPICT_OT_project_drawing)
