# SPDX-License-Identifier: GPL-3.0-or-later
"""What a mesh stores about its Depict textures (saved with the .blend,
restored by undo): ``Mesh.depict_texture`` (DepictTextureSettings); and the
texture tools' settings, ``Scene.depict_texture_tools``
(DepictTextureToolSettings).

Per texture layer (DepictTextureLayer), in stacking order (index 0 at the
bottom):
  image, mask         the user's image (never written) and the layer's own
                      mask, a packed float RGBA image whose alpha the
                      airbrush lowers (thesis §1.3 "blending")
  uv_map              the UV map that places the image on the surface
  aspect              image width / height when the texture was added
  metric              SURFACE (as placed) or TEXTURE (after Make Plastic); both
                      deform in the rest texture's own plane
  pins                pushpins: surface point (loop triangle + barycentric)
                      and the texture point held there
  glues               glue strokes and radius-widget rings: triangle lists
                      (active_glue: the one selected in the panel's list)
  radius, ...         the radius widget (thesis §1.3)
The exact numerical state lives in float64 ID-property arrays on the layer
(live.py reads and writes them, stack.py fills a new layer's; nothing else should):
  layer["patch_faces"]  int32, loop triangles of the patch (whole polygons)
  layer["rest_uv"]      float64 #PV*2, rest texture coordinates, image units
  layer["uv"]           float64 #PV*2, current texture coordinates, image units
  layer["frozen"]       float64 #PV*2, frozen bending values of glued vertices
and on each pin, pin["barycentric"] (3) and pin["texture_point"] (2, UV).
``state_token`` changes on every commit; sessions.py compares it with its
cached native session to notice undo, redo and file reloads.
"""

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty, FloatVectorProperty,
                       IntProperty, PointerProperty, StringProperty)

from . import material


def _pin_barycentric(self):
    return tuple(self.get("barycentric", (1.0, 0.0, 0.0)))


def _pin_texture_point(self):
    return tuple(self.get("texture_point", (0.0, 0.0)))


class DepictTexturePin(bpy.types.PropertyGroup):
    """A pushpin: texture point ``texture_point`` (UV) held at a surface point."""

    uid: IntProperty(name="ID", description="Unique within its texture layer")
    face: IntProperty(name="Triangle", description="Row of the mesh's loop triangles")
    barycentric: FloatVectorProperty(name="Barycentric", size=3, get=_pin_barycentric,
                                     description="Weights of the triangle's corners (read-only view)")
    texture_point: FloatVectorProperty(name="Texture Point", size=2, get=_pin_texture_point,
                                       description="The UV held at the surface point (read-only view)")
    ring: IntProperty(name="Radius Ring", description="Glue ring of the radius widget around this pin (0: none)")


class DepictTextureGlue(bpy.types.PropertyGroup):
    """Glued triangles (hidden pushpins on their vertices), in the ID property glue["faces"] (int32)."""

    uid: IntProperty(name="ID")
    kind: EnumProperty(name="Kind", items=(
        ('BRUSH', "Brush", "Glue brush stroke"),
        ('RING', "Radius Ring", "Ring under the radius widget's circle, removed with its pin"),
    ))


class DepictTextureLayer(bpy.types.PropertyGroup):
    """One texture placed on the mesh (thesis §1.3: each keeps its own patch,
    constraints, glue and plastic state)."""

    uid: IntProperty(name="ID", description="Unique within the mesh")
    image: PointerProperty(name="Image", type=bpy.types.Image)
    mask: PointerProperty(name="Mask", type=bpy.types.Image,
                          description="Packed float image whose alpha fades this texture out")
    uv_map: StringProperty(name="UV Map")
    aspect: FloatProperty(name="Aspect", default=1.0, min=1e-6, description="Image width / height")
    metric: EnumProperty(name="Rest State", items=(
        ('SURFACE', "Surface", "Deformations start from the texture as placed on the surface"),
        ('TEXTURE', "Plastic", "Deformations start from the plastic (current) texture state"),
    ))
    plastic_conversions: IntProperty(name="Plastic Conversions")
    pins: CollectionProperty(type=DepictTexturePin)
    active_pin: IntProperty(name="Active Pin", default=-1)
    glues: CollectionProperty(type=DepictTextureGlue)
    active_glue: IntProperty(name="Active Glue", default=-1,
                             description="The glue record depict.remove_glue removes by default")
    next_uid: IntProperty(default=1)
    use_radius: BoolProperty(
        name="Limit Radius", default=False,
        description="Limit each new constraint's influence to a circle (the radius widget) by gluing the "
                    "triangles under it")
    radius_unit: EnumProperty(name="Radius Unit", items=(
        ('VIEW', "View", "Radius in screen pixels (needs a 3D viewport)"),
        ('SCENE', "Scene", "Radius in mesh units, a sphere around the constraint"),
    ))
    radius: FloatProperty(name="Radius", default=80.0, min=1.0, soft_max=1000.0, subtype='PIXEL',
                          description="Radius widget in screen pixels")
    scene_radius: FloatProperty(name="Scene Radius", default=0.25, min=1e-6, soft_max=10.0, subtype='DISTANCE',
                                description="Radius widget in mesh units")
    flipped_triangles: IntProperty(name="Flipped Triangles",
                                   description="Triangles of the stored texture map that are inside out (folds)")
    triangle_count: IntProperty(description="Loop triangles of the mesh when the texture was added")
    vertex_count: IntProperty(description="Vertices of the mesh when the texture was added")
    state_token: IntProperty(description="Changes on every commit of this layer's state")
    mask_token: IntProperty(description="Changes on every commit of this layer's mask")


def _base_color_changed(self, _context):

    if len(self.layers):
        material.rebuild(self.id_data)


class DepictTextureSettings(bpy.types.PropertyGroup):
    layers: CollectionProperty(type=DepictTextureLayer)
    active_index: IntProperty(name="Active Texture", default=0)
    next_uid: IntProperty(default=1)
    material: PointerProperty(name="Material", type=bpy.types.Material,
                              description="The material that layers this mesh's Depict textures")
    previous_material: PointerProperty(name="Previous Material", type=bpy.types.Material,
                                       description="The first material slot's material before Depict's")
    baked_material: PointerProperty(name="Baked Material", type=bpy.types.Material)
    base_color: FloatVectorProperty(name="Base Color", subtype='COLOR', size=4, min=0.0, max=1.0,
                                    default=(0.8, 0.8, 0.8, 1.0), update=_base_color_changed,
                                    description="Colour under all textures")


def _blend_radius_set(settings, _context):
    settings.blend_auto_radius = False


class DepictTextureToolSettings(bpy.types.PropertyGroup):
    """Settings of the Place, Glue and Blend tools (Scene.depict_texture_tools)."""

    place_method: EnumProperty(name="Method", items=(
        ('DRAG', "Drag", "Drag to slide the texture; G, R, S move, rotate and scale it"),
        ('TWO_POINTS', "Two Points", "Click where the first texture point goes, then where the second goes: "
                                     "the texture moves, turns and scales to fit (two-point placement)"),
    ))
    place_point_1: FloatVectorProperty(name="First Texture Point", size=2, default=(0.0, 0.5),
                                       description="UV of the image that the first click places (0.0, 0.5: "
                                                   "the middle of its left edge)")
    place_point_2: FloatVectorProperty(name="Second Texture Point", size=2, default=(1.0, 0.5),
                                       description="UV of the image that the second click places (1.0, 0.5: "
                                                   "the middle of its right edge)")

    glue_radius: FloatProperty(name="Radius", default=25.0, min=1.0, soft_max=500.0, subtype='PIXEL',
                               description="Glue brush radius in screen pixels")
    blend_radius: FloatProperty(name="Radius", default=40.0, min=1.0, soft_max=500.0, subtype='PIXEL',
                                update=_blend_radius_set,
                                description="Airbrush radius in screen pixels (with Auto Radius off)")
    blend_auto_radius: BoolProperty(name="Auto Radius", default=True,
                                    description="Airbrush radius follows the texture's size on screen (a small "
                                                "fraction of its diagonal); F or a typed radius turns it off")
    blend_flow: FloatProperty(name="Flow", default=0.5, min=0.0, max=1.0, subtype='FACTOR',
                              description="Alpha removed at the brush centre per dab is 3/4 of the flow "
                                          "(Ctrl paints it back)")


classes = (
    DepictTexturePin,
    DepictTextureGlue,
    DepictTextureLayer,
    DepictTextureSettings,
    DepictTextureToolSettings,
)


def register():
    bpy.types.Mesh.depict_texture = PointerProperty(type=DepictTextureSettings)
    bpy.types.Scene.depict_texture_tools = PointerProperty(type=DepictTextureToolSettings)


def unregister():
    del bpy.types.Scene.depict_texture_tools
    del bpy.types.Mesh.depict_texture
