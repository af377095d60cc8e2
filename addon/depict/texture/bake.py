# SPDX-License-Identifier: GPL-3.0-or-later
"""Bake all Depict textures of a mesh into one image on one UV map, with
Blender's own bake (the thesis names the lack of this as a limitation,
§1.6): Smart UV Project into a new UV map, then a Cycles EMIT bake of the
layered colour (fed to a temporary Emission shader, so the baked colour is
exactly the layered base colour in every Blender version; the mesh's other
materials emit their own colours the same way), and a material that shows
the result: a glTF export then carries one material and one image.
``bake_appearance`` is the same bake for any mesh (the main job bakes the
whole joined model with it).
"""

import math
import os

import bpy
import numpy as np

from ..bridge import mesh as bridge_mesh
from ..utils import long_work
from . import material

BAKED_UV_MAP = "Depict Baked"
# Largest bake and export texture side. A Cycles bake needs about
# BAKE_BYTES_PER_PIXEL bytes a pixel (measured: a 1024² bake peaks 200 MB
# above the scene), so 8192² is already 13 GB.
MAX_RESOLUTION = 8192
BAKE_BYTES_PER_PIXEL = 200


class BakeProblem(RuntimeError):
    pass


def available_memory():
    """Bytes of memory free for new work, or None where the system does not say."""
    try:
        with open("/proc/meminfo") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return None


def check_bake_memory(resolution):
    """Refuse a bake the free memory cannot hold, before anything is allocated."""
    if not 16 <= resolution <= MAX_RESOLUTION:
        raise BakeProblem(f"A bake resolution of {resolution} is outside 16 to {MAX_RESOLUTION} pixels")
    free = available_memory()
    need = resolution * resolution * BAKE_BYTES_PER_PIXEL
    if free is None or need <= free:
        return
    fits = 16
    while (2 * fits) ** 2 * BAKE_BYTES_PER_PIXEL <= free and 2 * fits <= MAX_RESOLUTION:
        fits *= 2
    raise BakeProblem(f"A {resolution}×{resolution} bake needs about {need / 2 ** 30:.1f} GB of memory and "
                      f"{free / 2 ** 30:.1f} GB is free: choose a resolution of {fits} or less")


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
    # Edit Mode takes every selected mesh along, and Smart UV Project would
    # overwrite their active UV maps: only obj is selected meanwhile.
    others = [o for o in view_layer.objects if o.select_get() and o != obj]
    for other in others:
        other.select_set(False)
    selection = _mesh_selection(mesh)
    try:
        bpy.ops.object.mode_set(mode='EDIT')
        bpy.ops.mesh.select_all(action='SELECT')
        # The bake's image is square: no correction for the aspect of the material's image.
        bpy.ops.uv.smart_project(angle_limit=math.radians(66.0), island_margin=island_margin,
                                 correct_aspect=False)
    finally:
        bpy.ops.object.mode_set(mode='OBJECT')
        _set_mesh_selection(mesh, selection)
        for other in others:
            other.select_set(True)
        view_layer.objects.active = previous_object
    if previous_active >= 0:  # a mesh without UV maps keeps the new one active (the bake needs one)
        mesh.uv_layers.active_index = previous_active


def _mesh_selection(mesh):
    """The select flags of mesh's vertices, edges and faces (Smart UV Project needs all selected)."""
    selection = {}
    for name in ("vertices", "edges", "polygons"):
        elements = getattr(mesh, name)
        flags = np.empty(len(elements), dtype=bool)
        elements.foreach_get("select", flags)
        selection[name] = flags
    return selection


def _set_mesh_selection(mesh, selection):
    for name, flags in selection.items():
        getattr(mesh, name).foreach_set("select", flags)


def _colour_source(material):
    """(output node or None, colour socket or None, constant RGBA): the
    material's output and what it shows as its colour.

    The Principled BSDF feeding the output's Surface gives it: the socket
    linked to its Base Color, else that input's value; a material without
    one shows its viewport colour."""
    tree = material.node_tree
    output = next((n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial" and n.is_active_output),
                  None) or next((n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial"), None)
    bsdf = None
    if output is not None and output.inputs["Surface"].links:
        node = output.inputs["Surface"].links[0].from_node
        if node.bl_idname == "ShaderNodeBsdfPrincipled":
            bsdf = node
    if bsdf is None:
        bsdf = next((n for n in tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled"), None)
    if bsdf is None:
        return output, None, tuple(material.diffuse_color)
    base = bsdf.inputs["Base Color"]
    return output, (base.links[0].from_socket if base.links else None), tuple(base.default_value)


def _emit_colours(materials, image):
    """Make every material emit exactly its colour and bake into ``image``;
    returns a function that puts the materials back as they were."""
    undo = []
    for slot_material in materials:
        if bpy.app.version < (5, 0, 0) and not slot_material.use_nodes:
            slot_material.use_nodes = True
            undo.append(lambda m=slot_material: setattr(m, "use_nodes", False))
        tree = slot_material.node_tree
        output, source, constant = _colour_source(slot_material)
        if output is None:
            output = tree.nodes.new("ShaderNodeOutputMaterial")
            undo.append(lambda t=tree, n=output: t.nodes.remove(n))
        surface = output.inputs["Surface"]
        previous = surface.links[0].from_socket if surface.links else None
        emission = tree.nodes.new("ShaderNodeEmission")
        emission.inputs["Strength"].default_value = 1.0
        if source is not None:
            tree.links.new(source, emission.inputs["Color"])
        else:
            emission.inputs["Color"].default_value = constant
        tree.links.new(emission.outputs["Emission"], surface)
        # The bake writes into the active image node of every material.
        target = tree.nodes.new("ShaderNodeTexImage")
        target.image = image
        previous_active = tree.nodes.active
        tree.nodes.active = target

        def restore(t=tree, e=emission, n=target, s=surface, p=previous, a=previous_active):
            t.nodes.remove(e)
            t.nodes.remove(n)
            if p is not None:
                t.links.new(p, s)
            if a is not None:
                t.nodes.active = a
        undo.append(restore)

    def restore_all():
        for step in reversed(undo):
            step()
    return restore_all


def bake_appearance(context, obj, resolution=1024, margin=8, uv_map=BAKED_UV_MAP, name=None):
    """Bake what obj's materials show (each one's colour, unlit) into one
    image on a new Smart UV Project map ``uv_map``; returns the image (not
    yet packed). The materials are left as they were."""
    return long_work.run_to_end(bake_steps(context, obj, resolution, margin, uv_map, name),
                                context.window_manager)


def bake_steps(context, obj, resolution=1024, margin=8, uv_map=BAKED_UV_MAP, name=None, span=(0.0, 1.0),
               before_bake=None):
    """bake_appearance() as long work (utils/long_work.py), its progress in ``span``: a cancel
    between the UV map and Blender's bake, or a failed bake, leaves obj's UV maps as they were.
    ``before_bake()`` runs past the cancel point, just before the bake (what it writes stays)."""
    mesh = obj.data
    if before_bake is None and not any(mesh.materials):
        raise BakeProblem(f"Mesh '{mesh.name}' has no material to bake")
    check_bake_memory(resolution)
    if not hasattr(context.scene, "cycles"):
        raise BakeProblem("Baking needs the Cycles render engine; enable the Cycles add-on")
    restore_uvs = _uv_map_restorer(mesh, uv_map)
    baked = False
    try:
        _smart_project(context, obj, uv_map, island_margin=0.01)
        yield long_work.step(span[0] + 0.2 * (span[1] - span[0]), "Baking")
        if before_bake is not None:
            before_bake()
        materials = {m for m in mesh.materials if m is not None}
        if not materials:
            raise BakeProblem(f"Mesh '{mesh.name}' has no material to bake")
        image = _bake_image(context, obj, materials, resolution, margin, uv_map, name or f"{mesh.name} baked")
        baked = True
    finally:
        if not baked:
            restore_uvs()
    return image


def _uv_map_restorer(mesh, uv_map):
    """A function that puts mesh's UV map ``uv_map`` (or its absence) and the active one back."""
    active = mesh.uv_layers.active_index
    layer = mesh.uv_layers.get(uv_map)
    saved = None
    if layer is not None:
        saved = np.empty(2 * len(layer.data), dtype=np.float32)
        data, key = bridge_mesh.uv_loop_data(mesh, uv_map)
        data.foreach_get(key, saved)

    def restore():
        current = mesh.uv_layers.get(uv_map)
        if saved is None:
            if current is not None:
                mesh.uv_layers.remove(current)
        elif current is not None:
            data, key = bridge_mesh.uv_loop_data(mesh, uv_map)
            data.foreach_set(key, saved)
        if 0 <= active < len(mesh.uv_layers):
            mesh.uv_layers.active_index = active
    return restore


def _bake_image(context, obj, materials, resolution, margin, uv_map, name):
    image = bpy.data.images.get(name)
    if image is not None and tuple(image.size) != (resolution, resolution):
        bpy.data.images.remove(image)
        image = None
    if image is None:
        image = bpy.data.images.new(name, resolution, resolution, alpha=False)
    scene = context.scene
    restore_materials = _emit_colours(materials, image)
    saved = {"engine": scene.render.engine,
             "selection": [o for o in context.view_layer.objects if o.select_get()],
             "active": context.view_layer.objects.active}
    try:
        scene.render.engine = 'CYCLES'
        cycles = scene.cycles
        saved["cycles"] = {key: getattr(cycles, key) for key in ("samples", "device", "use_denoising")}
        cycles.samples = 1  # an emission bake: one sample per texel is its exact colour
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
        restore_materials()
        scene.render.engine = saved["engine"]
        for key, value in saved.get("cycles", {}).items():
            setattr(scene.cycles, key, value)
        obj.select_set(False)
        for o in saved["selection"]:
            o.select_set(True)
        context.view_layer.objects.active = saved["active"]
    return image


def bake_textures(context, obj, resolution=1024, margin=8, uv_map=BAKED_UV_MAP, assign=True):
    """Bake obj's Depict textures (and the colours of its other materials); returns the baked image."""
    return long_work.run_to_end(bake_textures_steps(context, obj, resolution, margin, uv_map, assign),
                                context.window_manager)


def bake_textures_steps(context, obj, resolution=1024, margin=8, uv_map=BAKED_UV_MAP, assign=True):
    """bake_textures() as long work (utils/long_work.py): cancelled, the mesh is as it was."""
    mesh = obj.data
    settings = mesh.depict_texture
    if len(settings.layers) == 0:
        raise BakeProblem(f"Mesh '{mesh.name}' has no Depict texture to bake")
    check_bake_memory(resolution)  # before the material is touched
    yield long_work.step(0.0, "Making the baked UV map")
    image = yield from bake_steps(context, obj, resolution, margin, uv_map, span=(0.0, 0.95),
                                  before_bake=lambda: material.rebuild(mesh))
    image.pack()
    baked = material.baked_material(mesh, image, uv_map)
    if assign:
        if len(mesh.materials) == 0:
            mesh.materials.append(baked)
        else:
            mesh.materials[0] = baked
    return image
