# SPDX-License-Identifier: GPL-3.0-or-later
"""The one material per mesh that layers all of its Depict textures.

Rebuilt from scratch from the layer list (``rebuild``) after every add,
remove and reorder, so the node tree always matches the layers:

    base colour --+
                  Mix(fac = image alpha * mask alpha, A = below, B = image colour)   layer 0
                  Mix(...)                                                        layer 1 ...
                  -> Principled BSDF Base Color -> Material Output

Each layer reads its image and its mask through its own UV map with the
CLIP extension: outside [0, 1]^2 both are transparent, so a texture is
clipped, never repeated (thesis §1.3). Only Principled BSDF, Image Texture,
UV Map, Math, Mix and RGB nodes are used, which Material Preview, Eevee
and Cycles all render, in Blender 3.4 and 5.0 alike (sockets are found by
identifier: the Mix node has more of them in 5.0).
"""

import bpy

NODE_PREFIX = "Depict"


def _socket(sockets, identifier):
    for socket in sockets:
        if socket.identifier == identifier:
            return socket
    raise KeyError(f"no socket '{identifier}' (Blender {bpy.app.version_string})")


def material_name(mesh):
    return f"Depict {mesh.name}"


def _new_material(name):
    material = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):  # 5.0 materials always use nodes (use_nodes is deprecated)
        material.use_nodes = True
    return material


def surface_color(material):
    """The colour a material shows: its Principled BSDF's Base Color, else its viewport colour."""
    tree = material.node_tree if material.use_nodes or bpy.app.version >= (5, 0, 0) else None
    if tree is not None:
        for node in tree.nodes:
            if node.type == 'BSDF_PRINCIPLED' and not node.inputs["Base Color"].is_linked:
                return tuple(node.inputs["Base Color"].default_value)
    return tuple(material.diffuse_color)


def ensure_material(mesh):
    """The mesh's Depict material, created and put in the first material slot.

    The first time, the colour under the textures becomes the colour of the
    material it replaces, so adding a texture does not repaint the rest of
    the surface."""
    settings = mesh.depict_texture
    material = settings.material
    created = material is None
    if created:
        material = _new_material(material_name(mesh))
        settings.material = material
    if len(mesh.materials) == 0:
        mesh.materials.append(material)
    elif mesh.materials[0] != material:
        if mesh.materials[0] is not None and mesh.materials[0] != settings.baked_material:
            settings.previous_material = mesh.materials[0]
        mesh.materials[0] = material
    if created and settings.previous_material is not None:
        settings.base_color = surface_color(settings.previous_material)
    return material


def release_material(mesh):
    """After the last texture is removed: give the first slot back and drop the material."""
    settings = mesh.depict_texture
    material = settings.material
    if material is None:
        return
    for i, slot_material in enumerate(mesh.materials):
        if slot_material == material:
            mesh.materials[i] = settings.previous_material
    if mesh.materials and all(m is None for m in mesh.materials) and settings.previous_material is None:
        mesh.materials.clear()
    settings.material = None
    settings.previous_material = None
    if material.users == 0:
        bpy.data.materials.remove(material)


def rebuild(mesh):
    """Rebuild the Depict material's node tree from mesh.depict_texture.layers."""
    settings = mesh.depict_texture
    if len(settings.layers) == 0:
        release_material(mesh)
        return None
    material = ensure_material(mesh)
    tree = material.node_tree
    tree.nodes.clear()
    nodes, links = tree.nodes, tree.links

    output = nodes.new("ShaderNodeOutputMaterial")
    output.location = (300 + 400 * len(settings.layers), 0)
    bsdf = nodes.new("ShaderNodeBsdfPrincipled")
    bsdf.location = (output.location[0] - 300, 0)
    links.new(bsdf.outputs["BSDF"], output.inputs["Surface"])

    base = nodes.new("ShaderNodeRGB")
    base.name = base.label = f"{NODE_PREFIX} base colour"
    base.outputs[0].default_value = tuple(settings.base_color)
    base.location = (-400, 300)
    below = base.outputs[0]

    shown = None  # the image node Solid shading's Texture colour shows: the active layer's
    for i, layer in enumerate(settings.layers):
        x = 400 * i
        tag = f"{NODE_PREFIX} {layer.uid}"
        uv = nodes.new("ShaderNodeUVMap")
        uv.name, uv.label = f"{tag} uv", f"{layer.name} UV"
        uv.uv_map = layer.uv_map
        uv.location = (x - 400, -300)
        image = nodes.new("ShaderNodeTexImage")
        image.name, image.label = f"{tag} image", layer.name
        image.image = layer.image
        image.extension = 'CLIP'
        image.location = (x - 200, -100)
        if i == settings.active_index or shown is None:
            shown = image
        mask = nodes.new("ShaderNodeTexImage")
        mask.name, mask.label = f"{tag} mask", f"{layer.name} mask"
        mask.image = layer.mask
        mask.extension = 'CLIP'
        mask.location = (x - 200, -400)
        links.new(uv.outputs["UV"], image.inputs["Vector"])
        links.new(uv.outputs["UV"], mask.inputs["Vector"])
        alpha = nodes.new("ShaderNodeMath")
        alpha.name, alpha.label = f"{tag} alpha", f"{layer.name} alpha"
        alpha.operation = 'MULTIPLY'
        alpha.use_clamp = True
        alpha.location = (x, -250)
        links.new(image.outputs["Alpha"], alpha.inputs[0])
        links.new(mask.outputs["Alpha"], alpha.inputs[1])
        mix = nodes.new("ShaderNodeMix")
        mix.data_type = 'RGBA'
        mix.name, mix.label = f"{tag} mix", f"{layer.name} over"
        mix.location = (x + 200, 100)
        links.new(alpha.outputs["Value"], _socket(mix.inputs, "Factor_Float"))
        links.new(below, _socket(mix.inputs, "A_Color"))
        links.new(image.outputs["Color"], _socket(mix.inputs, "B_Color"))
        below = _socket(mix.outputs, "Result_Color")

    links.new(below, bsdf.inputs["Base Color"])
    tree.nodes.active = shown
    return material


def color_output(material):
    """The socket that carries the layered colour (into the BSDF's Base Color)."""
    bsdf = next(n for n in material.node_tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled")
    return bsdf.inputs["Base Color"].links[0].from_socket


def baked_material(mesh, image, uv_map):
    """One Principled material showing ``image`` through ``uv_map`` (what a
    glTF export carries after Bake)."""
    settings = mesh.depict_texture
    material = settings.baked_material
    if material is None:
        material = _new_material(f"Depict Baked {mesh.name}")
        settings.baked_material = material
    tree = material.node_tree
    tree.nodes.clear()
    output = tree.nodes.new("ShaderNodeOutputMaterial")
    output.location = (600, 0)
    bsdf = tree.nodes.new("ShaderNodeBsdfPrincipled")
    bsdf.location = (300, 0)
    texture = tree.nodes.new("ShaderNodeTexImage")
    texture.image = image
    texture.location = (0, 0)
    uv = tree.nodes.new("ShaderNodeUVMap")
    uv.uv_map = uv_map
    uv.location = (-200, 0)
    tree.links.new(uv.outputs["UV"], texture.inputs["Vector"])
    tree.links.new(texture.outputs["Color"], bsdf.inputs["Base Color"])
    tree.links.new(bsdf.outputs["BSDF"], output.inputs["Surface"])
    return material
