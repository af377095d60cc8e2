# SPDX-License-Identifier: GPL-3.0-or-later
"""depict.add_texture, depict.remove_texture, depict.move_texture_layer."""

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty, IntProperty, StringProperty

from ...utils import framing, redo
from .. import api, images, picking
from .common import PointProperties, TextureOperator, find_view_area, surface_point


class DEPICT_OT_add_texture(redo.FileBrowserOperator, TextureOperator, PointProperties, bpy.types.Operator):
    """Put an image on the active mesh around a surface point, ready to place and deform (no unwrapping)"""

    bl_idname = "depict.add_texture"
    bl_label = "Add Texture"
    bl_options = {'REGISTER', 'UNDO'}
    needs_layer = False

    filepath: StringProperty(name="Image", subtype='FILE_PATH', options={'SKIP_SAVE'},
                             description="The image file (never modified)")
    filter_image: BoolProperty(default=True, options={'HIDDEN', 'SKIP_SAVE'})
    filter_folder: BoolProperty(default=True, options={'HIDDEN', 'SKIP_SAVE'})
    height: FloatProperty(name="Height", default=0.0, min=0.0, subtype='DISTANCE',
                          description="Image height on the surface in mesh units (0: 0.3 of what the view shows "
                                      "at the point, at most 0.3 of the mesh's size)")
    up: FloatVectorProperty(name="Up", size=3, default=(0.0, 0.0, 0.0), subtype='DIRECTION',
                            description="Mesh direction of the image's top (zero: the view's up, else +Z)")
    mask_resolution: IntProperty(name="Mask Resolution", default=images.DEFAULT_MASK_SIDE, min=16, max=8192,
                                 description="Longest side of the blending mask, in pixels")

    def draw(self, context):
        """The redo panel and the file browser's options: what a user sets (scripts also give the point)."""
        layout = self.layout
        layout.use_property_split = True
        for name in ("filepath", "height", "up", "mask_resolution"):
            layout.prop(self, name)

    def invoke(self, context, event):
        if not self.filepath:  # from the panel or a menu: pick the image
            return super().invoke(context, event)
        return self.execute(context)

    def execute(self, context):
        return self.run(context, lambda core, obj: self._add(context, core, obj))

    def _add(self, context, core, obj):
        geo = api.mesh_geometry(core, obj)
        point = surface_point(context, geo, obj, self.face, self.barycentric, self.location, required=False)
        area, region, rv3d = find_view_area(context)
        if point is None:
            covered = framing.sidebar_width(area, context.preferences) if area is not None else 0
            point = self._default_point(geo, obj, context, region, rv3d, covered)
        height = self.height
        if height <= 0.0:
            height = api.default_height(geo, picking.view_height(obj, region, rv3d, geo.positions([point])[0]))
        up = np.array(self.up, dtype=np.float64)
        if np.linalg.norm(up) < 1e-9:
            corners = geo.V[geo.F[point.face]]
            normal = np.cross(corners[1] - corners[0], corners[2] - corners[0])
            up = picking.view_up(obj, rv3d, normal) if rv3d is not None else None
        existing = {image.name for image in bpy.data.images}
        image = images.load_image(self.filepath)
        try:
            layer, warnings = api.add_texture(obj, image, point, height=height, up=up,
                                                  mask_side=self.mask_resolution, core=core)
        except Exception:
            if image.name not in existing and image.users == 0:
                bpy.data.images.remove(image)
            raise
        for warning in warnings:
            self.report({'WARNING'}, warning)
        self._show_in_view(context, area, obj.data, layer)
        return (f"Texture '{layer.name}' added to '{obj.name}' (UV map '{layer.uv_map}', "
                f"{len(layer['rest_uv']) // 2} patch vertices)")

    def _show_in_view(self, context, area, mesh, layer):
        """The screen's 3D viewports show the texture: Solid shading's colour turns to Texture (its
        image and UV map are the new layer's) in each of them, the one the user is in first."""
        uv_layer = mesh.uv_layers.get(layer.uv_map)
        if uv_layer is not None:
            mesh.uv_layers.active = uv_layer
        screen = getattr(context, "screen", None)
        areas = [a for a in screen.areas if a.type == 'VIEW_3D' and a != area] if screen is not None else []
        if area is not None:
            areas.insert(0, area)
        if not areas:
            return
        changed = False
        for view in areas:
            shading = view.spaces.active.shading
            if shading.type == 'SOLID' and shading.color_type != 'TEXTURE':
                shading.color_type = 'TEXTURE'
                changed = True
        if changed:
            self.report({'INFO'}, "Solid shading now colours by Texture so the texture shows (Viewport Shading, "
                                  "Color); Material Preview shows every texture layer with its blending")
        elif areas[0].spaces.active.shading.type == 'WIREFRAME':
            self.report({'INFO'}, "Switch the viewport to Solid or Material Preview shading to see the texture")

    @staticmethod
    def _default_point(geo, obj, context, region, rv3d, covered=0):
        """Under the centre of the view's visible part (left of the ``covered`` pixels of its
        sidebar); where the mesh is not there, under its vertex drawn nearest to that centre; with
        no view, the surface point nearest to the 3D cursor."""
        if region is not None:
            centre = np.array([max(region.width - covered, 1) / 2, region.height / 2])
            try:
                return picking.pick_region(geo, obj, region, rv3d, centre)
            except picking.PickMissed:
                pass
            screen = picking.project(obj, region, rv3d, geo.V)
            shown = np.all(np.isfinite(screen) & (screen >= 0.0) & (screen <= 2.0 * centre), axis=1)
            if shown.any():
                nearest = screen[shown][np.argmin(np.linalg.norm(screen[shown] - centre, axis=1))]
                try:
                    return picking.pick_region(geo, obj, region, rv3d, nearest)
                except picking.PickMissed:
                    pass
        return picking.nearest_point(geo, obj, context.scene.cursor.location)


class DEPICT_OT_remove_texture(TextureOperator, bpy.types.Operator):
    """Remove a Depict texture with its UV map and mask (the image file is untouched)"""

    bl_idname = "depict.remove_texture"
    bl_label = "Remove Texture"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        def body(core, obj):
            layer = self.target_layer(obj)
            name = layer.name
            api.remove_texture(obj, layer)
            return f"Texture '{name}' removed"
        return self.run(context, body)


class DEPICT_OT_move_texture_layer(TextureOperator, bpy.types.Operator):
    """Move a texture up (drawn over the ones below) or down the layer list"""

    bl_idname = "depict.move_texture_layer"
    bl_label = "Move Texture"
    bl_options = {'REGISTER', 'UNDO'}

    direction: EnumProperty(name="Direction", items=(
        ('UP', "Up", "Over the texture above"),
        ('DOWN', "Down", "Under the texture below"),
    ))

    def execute(self, context):
        def body(core, obj):
            layer = self.target_layer(obj)
            index = next(i for i, other in enumerate(obj.data.depict_texture.layers) if other.uid == layer.uid)
            api.move_layer(obj, index, +1 if self.direction == 'UP' else -1)
            return None
        return self.run(context, body)


classes = (DEPICT_OT_add_texture, redo.file_browser_twin(DEPICT_OT_add_texture), DEPICT_OT_remove_texture,
           DEPICT_OT_move_texture_layer)
