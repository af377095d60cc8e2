# SPDX-License-Identifier: GPL-3.0-or-later
"""Checks the main job's outputs, inside Blender 3.4.

    blender --background --factory-startup --python-exit-code 1 \
        --python tests/workflow/check_demo.py -- <main job output folder>

Asserts that:
  * the glTF file is one mesh with one material and one texture, skinned to
    an armature with one bone per spine segment (a cylinder's spine is
    resampled into Bones-per-Spine segments, an ellipsoid's axis is one),
    and it imports back into Blender that way;
  * the three PNG renders are not empty: most of the picture is background
    but the model covers a sizeable, varied part of it;
  * the .blend reopens with every stage's tool state (annotated model,
    stroke lists, texture layer with its pins) and each stage can still be
    edited: a handle-free rebuild of the model, an edit of a listed stroke
    (re-solved), a new pin.
"""

import json
import struct
import sys
import traceback
from pathlib import Path

import addon_utils
import bpy
import numpy as np

STEM = "depict_demo"
SAMPLE = Path(__file__).resolve().parents[2] / "blender_scripts" / "data" / "drawings" / "teddy_bear.json"


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def glb_json(path):
    data = path.read_bytes()
    magic, _version, _length = struct.unpack_from("<4sII", data, 0)
    check(magic == b"glTF", f"{path} is not a GLB file")
    chunk_length, chunk_type = struct.unpack_from("<I4s", data, 12)
    check(chunk_type == b"JSON", "the GLB's first chunk is not JSON")
    return json.loads(data[20:20 + chunk_length])


def expected_bones(scene):
    """One bone per spine segment of every part (mirrored copies included)."""
    settings = scene.depict_annotate
    kinds = {p.id: p.kind for p in settings.primitives}
    per_spine = 3  # depict.make_armature's default Bones per Spine
    parts = [o for o in settings.collection.objects if "depict_primitive" in o]
    return sum(per_spine if kinds[o["depict_primitive"]] == 'CYLINDER' else 1 for o in parts), len(parts)


def check_gltf(path, bones):
    gltf = glb_json(path)
    meshes = [n for n in gltf["nodes"] if "mesh" in n]
    check(len(gltf["meshes"]) == 1 and len(meshes) == 1, f"{len(gltf['meshes'])} meshes in the glTF, not one")
    check(len(gltf["materials"]) == 1, f"{len(gltf['materials'])} materials in the glTF, not one")
    check(len(gltf.get("images", [])) == 1 and len(gltf.get("textures", [])) == 1,
          f"{len(gltf.get('images', []))} images in the glTF, not one")
    check(len(gltf.get("skins", [])) == 1 and len(gltf["skins"][0]["joints"]) == bones,
          f"the glTF's skin has {[len(s['joints']) for s in gltf.get('skins', [])]} joints, not {bones}")
    if not hasattr(np, "bool"):
        np.bool = bool  # Blender 3.4's glTF importer calls np.bool, which NumPy 1.24 removed
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    check(bpy.ops.import_scene.gltf(filepath=str(path)) == {'FINISHED'}, "the glTF did not import")
    imported = [o for o in bpy.data.objects if o.type == 'MESH' and o.parent is not None]
    armatures = [o for o in bpy.data.objects if o.type == 'ARMATURE']
    check(len(armatures) == 1 and len(armatures[0].data.bones) == bones,
          f"imported armatures: {[len(a.data.bones) for a in armatures]} bones, expected one with {bones}")
    check(len(imported) == 1, f"{len(imported)} skinned meshes imported, not one")
    materials = [m for m in imported[0].data.materials if m is not None]
    check(len(materials) == 1, f"the imported mesh has {len(materials)} materials")
    images = [n.image for n in materials[0].node_tree.nodes if n.bl_idname == "ShaderNodeTexImage" and n.image]
    check(len(images) == 1 and images[0].size[0] > 0, "the imported material has no texture")
    pixels = np.empty(images[0].size[0] * images[0].size[1] * 4, np.float32)
    images[0].pixels.foreach_get(pixels)
    check(np.ptp(pixels.reshape(-1, 4)[:, :3], axis=0).max() > 0.3, "the baked texture is one flat colour")


def check_render(path):
    image = bpy.data.images.load(str(path))
    w, h = image.size
    pixels = np.empty(w * h * 4, np.float32)
    image.pixels.foreach_get(pixels)
    rgb = pixels.reshape(h, w, 4)[:, :, :3]
    background = rgb[0, 0]
    covered = np.abs(rgb - background).max(axis=2) > 0.05
    fraction = covered.mean()
    check(0.03 < fraction < 0.9, f"{path.name}: the model covers {fraction:.1%} of the picture")
    check(rgb[covered].std(axis=0).max() > 0.05, f"{path.name}: the model is one flat colour")
    bpy.data.images.remove(image)
    return fraction


def check_drawing_colours(scene, body):
    """The body's (the one surface's) projected image shows the drawing's brown, not a palette colour."""
    drawing = scene.depict_annotate.image
    layer = body.data.depict_texture.layers[0]
    medians = []
    for image in (drawing, layer.image):
        pixels = np.empty(image.size[0] * image.size[1] * 4, np.float32)
        image.pixels.foreach_get(pixels)
        pixels = pixels.reshape(-1, 4)
        medians.append(np.median(pixels[pixels[:, 3] > 0.5, :3], axis=0))
    lab = sys.modules["depict.annotate.colours"].srgb_to_lab
    delta = float(np.linalg.norm(lab(medians[0]) - lab(medians[1])))
    check(delta < 10.0, f"the body's colours are ΔE {delta:.1f} from the drawing's")


def check_file_views(scene, armature):
    """The file opens as the tutorial leaves it: the drawing's camera beside a perspective view of
    the model, bones hidden, no other camera, Shading's light the tutorial's Direction."""
    # Headless, a split's areas are laid out only when a window draws them: their order is not known yet.
    kinds = sorted(a.spaces.active.region_3d.view_perspective
                   for a in bpy.context.window_manager.windows[0].screen.areas if a.type == 'VIEW_3D')
    check(kinds == ['CAMERA', 'PERSP'], f"the file's 3D views are {kinds}, not the work view and the checking view")
    cameras = [o.name for o in scene.objects if o.type == 'CAMERA']
    check(cameras == [scene.camera.name], f"the file has cameras {cameras} besides the drawing's")
    check(armature.hide_get(), "the armature's bones are drawn over the model")
    check(scene.depict_shading.light_source == 'DIRECTION', f"Shading's light is {scene.depict_shading.light_source}")


def check_blend(path):
    bpy.ops.wm.open_mainfile(filepath=str(path))
    scene = bpy.context.scene
    model = scene.depict_annotate
    sample = json.loads(SAMPLE.read_text())
    check(len(model.primitives) == len(sample["primitives"]) and len(model.annotations) == len(sample["annotations"]),
          f"annotated model: {len(model.primitives)} primitives, {len(model.annotations)} annotations")
    objects = bpy.data.objects
    for name in ("muzzle", "nose", "eye", "eye.mirror0", "paw pad", "toe pad"):
        check(name in objects, f"the model has no part '{name}'")
    # The one surface shows the model: it carries the strokes, the colours and the flower; the parts
    # stay, hidden, as its source.
    surface = model.surface
    check(surface is not None and surface.visible_get(), "the model does not show its one surface")
    hidden = [o.name for o in sys.modules["depict.annotate.model"].part_objects(scene).values() if o.visible_get()]
    check(not hidden, f"parts {hidden} show beside the one surface")
    check(len(surface.depict_shading.strokes) == 4, "the stroke list did not survive")
    projected = list(sys.modules["depict.annotate.colours"].PROJECTED_UV_MAPS)
    check([layer.uv_map for layer in surface.data.depict_texture.layers][:2] == projected,
          "the one surface does not carry the drawing's colours")
    check_drawing_colours(scene, surface)
    layers = surface.data.depict_texture.layers
    check(len(layers) == 3 and len(layers[2].pins) == 3, "the flower's texture layer or its pins did not survive")
    flower = layers[2]
    texture_settings = surface.data.depict_texture
    check(surface.data.materials[0] == texture_settings.material and texture_settings.baked_material is not None,
          "the surface should show its live Depict material, with the bake kept beside it")
    bones, parts = expected_bones(scene)
    armatures = [o for o in scene.objects if o.type == 'ARMATURE']
    check(len(armatures) == 1 and len(armatures[0].data.bones) == bones,
          f"the .blend's armature has {[len(a.data.bones) for a in armatures]} bones, not {bones}")
    check_file_views(scene, armatures[0])

    # Every stage is still editable.
    for obj in bpy.context.view_layer.objects:
        obj.select_set(False)
    bpy.context.view_layer.objects.active = surface
    before = np.empty(len(surface.data.vertices) * 3)
    surface.data.vertices.foreach_get("co", before)
    stroke = surface.depict_shading.strokes[0]
    stroke.value = 0.5  # re-solves the stroke (and replays the later ones)
    after = np.empty(len(surface.data.vertices) * 3)
    surface.data.vertices.foreach_get("co", after)
    check(surface.depict_shading.message == "", f"editing a stroke failed: {surface.depict_shading.message}")
    check(len(after) != len(before) or not np.array_equal(after, before), "editing a stroke changed nothing")
    bpy.context.view_layer.objects.active = surface
    surface.select_set(True)
    texture_settings.active_index = 2
    session = sys.modules["depict.texture.api"].get_session(surface)
    pinned = {pin.face for pin in flower.pins}
    face = next(int(f) for f in session.patch_faces[len(session.patch_faces) // 2:] if int(f) not in pinned)
    result = bpy.ops.depict.add_pin(face=face, barycentric=(1 / 3, 1 / 3, 1 / 3))
    check(result == {'FINISHED'} and len(flower.pins) == 4, "adding a pin after reopening failed")
    check(bpy.ops.depict.rebuild_model() == {'FINISHED'}, "rebuilding the annotated model failed")
    # Nothing later is lost by the rebuild: strokes, texture and pins stay.
    check(len(surface.depict_shading.strokes) == 4
          and len(layers) == 3 and len(surface.data.depict_texture.layers[2].pins) == 4,
          f"rebuilding the model lost later stages ({scene.depict_annotate.status})")
    return bones, parts


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    folder = Path(argv[0])
    addon_utils.enable("depict", default_set=True)
    bones, parts = check_blend(folder / f"{STEM}.blend")
    fractions = [check_render(folder / f"{STEM}_{view}.png") for view in ("drawing", "three_quarter", "side")]
    check_gltf(folder / f"{STEM}.glb", bones)
    print(f"check_demo: {parts} parts, {bones} bones; renders cover "
          + ", ".join(f"{f:.0%}" for f in fractions) + "; glTF: one mesh, one material, one texture")


try:
    main()
except Exception:  # noqa: BLE001  (any failure is the verdict)
    traceback.print_exc()
    sys.stdout.flush()
    sys.exit(1)
