# SPDX-License-Identifier: GPL-3.0-or-later
"""Bake all Depict textures of a mesh into one image on one UV map, with
Blender's own bake (the thesis names the lack of this as a limitation,
§1.6): Smart UV Project into a new UV map, then a Cycles EMIT bake of the
layered colour (fed to a temporary Emission shader, so the baked colour is
exactly the layered base colour in every Blender version), and a material
that shows the result: a glTF export then carries one material and one
image.
"""

import math

import bpy

from . import material

BAKED_UV_MAP = "Depict Baked"


class BakeProblem(RuntimeError):
    pass


def _smart_project(context, obj, uv_name, island_margin):
    mesh = obj.data
    previous_active = mesh.uv_layers.active_index
    layer = mesh.uv_layers.get(uv_name)
    if layer is None:
        if len(mesh.uv_layers) >= 8:
            raise BakeProblem(f"Mesh '{mesh.name}' already has 8 UV maps; remove one to bake")
        layer = mesh.uv_layers.new(name=uv_name, do_init=False)
    mesh.uv_layers.active = mesh.uv_layers[uv_name]
    view_layer = context.view_layer
    previous_object = view_layer.objects.active
    view_layer.objects.active = obj
    try:
        bpy.ops.object.mode_set(mode='EDIT')
        bpy.ops.mesh.select_all(action='SELECT')
        bpy.ops.uv.smart_project(angle_limit=math.radians(66.0), island_margin=island_margin)
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')
        view_layer.objects.active = previous_object
    mesh.uv_layers.active_index = previous_active


def bake_textures(context, obj, resolution=1024, margin=8, uv_map=BAKED_UV_MAP, assign=True):
    """Bake obj's Depict textures; returns the baked image."""
    mesh = obj.data
    settings = mesh.depict_texture
    if len(settings.layers) == 0:
        raise BakeProblem(f"Mesh '{mesh.name}' has no Depict texture to bake")
    if not hasattr(context.scene, "cycles"):
        raise BakeProblem("Baking needs the Cycles render engine; enable the Cycles add-on")
    layered = material.rebuild(mesh)
    _smart_project(context, obj, uv_map, island_margin=0.01)

    name = f"{mesh.name} baked"
    image = bpy.data.images.get(name)
    if image is not None and tuple(image.size) != (resolution, resolution):
        bpy.data.images.remove(image)
        image = None
    if image is None:
        image = bpy.data.images.new(name, resolution, resolution, alpha=False)

    scene = context.scene
    tree = layered.node_tree
    output = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial")
    emission = tree.nodes.new("ShaderNodeEmission")
    tree.links.new(material.color_output(layered), emission.inputs["Color"])
    emission.inputs["Strength"].default_value = 1.0
    tree.links.new(emission.outputs["Emission"], output.inputs["Surface"])
    # Every material of the object needs the target image node active.
    targets = []
    for slot_material in {m for m in mesh.materials if m is not None and m.node_tree is not None}:
        node = slot_material.node_tree.nodes.new("ShaderNodeTexImage")
        node.image = image
        slot_material.node_tree.nodes.active = node
        targets.append((slot_material, node))

    saved = {"engine": scene.render.engine,
             "selection": [o for o in context.view_layer.objects if o.select_get()],
             "active": context.view_layer.objects.active}
    try:
        scene.render.engine = 'CYCLES'
        cycles = scene.cycles
        saved["cycles"] = {key: getattr(cycles, key) for key in ("samples", "device", "use_denoising")}
        cycles.samples = 4
        cycles.device = 'CPU'
        # A Cycles without OpenImageDenoise (Debian's 3.4) drops a denoised bake silently: all black.
        cycles.use_denoising = False
        for o in saved["selection"]:
            o.select_set(False)
        obj.select_set(True)
        context.view_layer.objects.active = obj
        with context.temp_override(active_object=obj, object=obj, selected_objects=[obj]):
            result = bpy.ops.object.bake(type='EMIT', uv_layer=uv_map, margin=margin, use_clear=True,
                                         target='IMAGE_TEXTURES')
        if result != {'FINISHED'}:
            raise BakeProblem(f"Blender's bake did not finish ({result})")
    finally:
        for slot_material, node in targets:
            slot_material.node_tree.nodes.remove(node)
        tree.nodes.remove(emission)
        material.rebuild(mesh)
        scene.render.engine = saved["engine"]
        for key, value in saved.get("cycles", {}).items():
            setattr(scene.cycles, key, value)
        obj.select_set(False)
        for o in saved["selection"]:
            o.select_set(True)
        context.view_layer.objects.active = saved["active"]
    image.pack()
    baked = material.baked_material(mesh, image, uv_map)
    if assign:
        if len(mesh.materials) == 0:
            mesh.materials.append(baked)
        else:
            mesh.materials[0] = baked
    return image
