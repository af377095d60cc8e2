"""Colours from the drawing (depict.project_drawing, addon/depict/annotate/colours.py).

From the drawing's view the rendered model must show the drawing's colours
(mean CIELAB ΔE76 under 10 inside the silhouette), the outlines must stay at
the silhouette, hidden surfaces take their own part's colour, and the
colours are ordinary texture layers (drag, bake)."""

import json
from pathlib import Path

import bpy
import numpy as np
import pytest

from test_workflow import load_teddy

ROOT = Path(__file__).resolve().parents[2]


def colours(addon):
    return addon.annotate.colours


def lab(addon, rgb):
    return colours(addon).srgb_to_lab(rgb)


def render_unlit(scene, camera, path, width, height, mirror_view=False):
    """Render the parts' colours without light (each material's layered colour
    into an Emission shader) through ``camera``; returns sRGB RGBA (h, w, 4),
    row 0 at the bottom."""
    saved = []
    for obj in scene.depict_annotate.collection.objects:
        if obj.type != 'MESH':
            continue
        for material in {m for m in obj.data.materials if m is not None}:
            tree = material.node_tree
            bsdf = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled")
            output = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial")
            emission = tree.nodes.new("ShaderNodeEmission")
            base = bsdf.inputs["Base Color"]
            if base.links:
                tree.links.new(base.links[0].from_socket, emission.inputs["Color"])
            else:
                emission.inputs["Color"].default_value = base.default_value
            tree.links.new(emission.outputs["Emission"], output.inputs["Surface"])
            saved.append((tree, emission, bsdf, output))
    scene.camera = camera
    scene.render.engine = 'CYCLES'
    scene.cycles.samples = 1
    scene.cycles.use_denoising = False
    scene.cycles.pixel_filter_type = 'BOX'
    scene.render.film_transparent = True
    scene.view_settings.view_transform = 'Standard'
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = 'PNG'
    scene.render.image_settings.color_mode = 'RGBA'
    scene.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    for tree, emission, bsdf, output in saved:
        tree.nodes.remove(emission)
        tree.links.new(bsdf.outputs["BSDF"], output.inputs["Surface"])
    image = bpy.data.images.load(str(path))
    pixels = np.empty(width * height * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    bpy.data.images.remove(image)
    return pixels.reshape(height, width, 4)


def drawing_pixels(scene):
    image = scene.depict_annotate.image
    pixels = np.empty(image.size[0] * image.size[1] * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    return pixels.reshape(image.size[1], image.size[0], 4)


def mean_delta_e(addon, scene, render, without_strokes=False):
    """Mean ΔE76 between the render and the drawing where both are opaque
    (without_strokes: and the drawing has no outline or hatching stroke)."""
    drawing = drawing_pixels(scene)
    inside = (render[..., 3] > 0.99) & (drawing[..., 3] > 0.5)
    assert inside.mean() > 0.2, "the model hardly covers the drawing"
    if without_strokes:
        inside &= ~colours(addon).strokes(drawing, 8.0)
    difference = lab(addon, render[..., :3][inside]) - lab(addon, drawing[..., :3][inside])
    return float(np.linalg.norm(difference, axis=1).mean())


def drawing_camera(scene, addon):
    return colours(addon).drawing_camera(scene)


DRAWINGS = {
    "teddy_bear": ROOT / "blender_scripts" / "data" / "drawings" / "teddy_bear.json",  # outlined, flat colours
    "rubber_duck": ROOT / "tests" / "data" / "drawings" / "rubber_duck.json",  # no outlines, shaded (openclipart)
}


def load(path):
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    assert bpy.ops.depict.load_annotations(filepath=str(path)) == {'FINISHED'}
    scene = bpy.context.scene
    return scene, {o.name: o for o in scene.depict_annotate.collection.objects if o.type == 'MESH'}


@pytest.mark.parametrize("name", sorted(DRAWINGS))
def test_the_model_matches_the_drawing_from_its_view(addon, tmp_path, name):
    scene, parts = load(DRAWINGS[name])
    camera = drawing_camera(scene, addon)
    w, h = scene.depict_annotate.width, scene.depict_annotate.height
    palette = mean_delta_e(addon, scene, render_unlit(scene, camera, tmp_path / "palette.png", w, h))
    assert bpy.ops.depict.project_drawing() == {'FINISHED'}
    render = render_unlit(scene, camera, tmp_path / "projected.png", w, h)
    projected, colour = mean_delta_e(addon, scene, render), mean_delta_e(addon, scene, render, without_strokes=True)
    print(f"{name}: mean ΔE from the drawing's view: {projected:.2f} inside the silhouette, "
          f"{colour:.2f} off the strokes")
    assert projected < 10.0, f"mean ΔE {projected:.1f} from the drawing's view"
    assert colour < 5.0, f"mean ΔE {colour:.1f} from the drawing's view, off the drawing's strokes"
    assert palette > 20.0, f"the part palette already matches the drawing (ΔE {palette:.1f}): the check is void"
    for obj in parts.values():
        layers = obj.data.depict_texture.layers
        assert [layer.uv_map for layer in layers] == list(colours(addon).PROJECTED_UV_MAPS), obj.name
    # A second run replaces the first one's layers and images.
    images = len(bpy.data.images)
    assert bpy.ops.depict.project_drawing() == {'FINISHED'}
    assert len(bpy.data.images) == images
    assert all(len(obj.data.depict_texture.layers) == 2 for obj in parts.values())


def test_the_one_surface_takes_the_drawing_too(addon, tmp_path):
    scene, _parts = load(DRAWINGS["rubber_duck"])
    assert bpy.ops.depict.make_surface(voxel_size=0.04, blend_radius=0.08) == {'FINISHED'}  # coarse: fast
    surface = scene.depict_annotate.surface
    assert bpy.ops.depict.project_drawing() == {'FINISHED'}
    assert [layer.uv_map for layer in surface.data.depict_texture.layers] == list(colours(addon).PROJECTED_UV_MAPS)
    w, h = scene.depict_annotate.width, scene.depict_annotate.height
    render = render_unlit(scene, drawing_camera(scene, addon), tmp_path / "surface.png", w, h)
    delta = mean_delta_e(addon, scene, render)
    print(f"rubber duck, one surface: mean ΔE from the drawing's view: {delta:.2f} inside the silhouette")
    assert delta < 10.0


def synthetic_drawing(path):
    """A red body and a blue head over it, 5 px black outlines, transparent
    around: (pixels, annotations JSON path)."""
    w, h = 200, 240
    y, x = np.mgrid[0:h, 0:w] + 0.5
    body = ((x - 100) / 70) ** 2 + ((y - 150) / 80) ** 2
    head = ((x - 100) / 45) ** 2 + ((y - 70) / 45) ** 2
    rgba = np.zeros((h, w, 4), dtype=np.float32)
    outline = lambda r, a: np.abs(np.sqrt(r) - 1.0) * a < 2.5  # noqa: E731
    for field, radius, colour in ((body, 75, (0.8, 0.1, 0.1)), (head, 45, (0.1, 0.2, 0.8))):
        inside = field <= 1.0
        rgba[inside] = (*colour, 1.0)
        rgba[outline(field, radius) & (field <= 1.15)] = (0.0, 0.0, 0.0, 1.0)
    image = bpy.data.images.new("synthetic", w, h, alpha=True)
    image.pixels.foreach_set(rgba[::-1].ravel())
    image.filepath_raw = str(path / "synthetic.png")
    image.file_format = 'PNG'
    image.save()
    bpy.data.images.remove(image)
    annotations = {
        "format": "depict-annotations", "version": 1, "units": "pixels",
        "drawing": {"image": "synthetic.png", "width": w, "height": h, "pixel_size": 0.01},
        "primitives": [
            {"id": 1, "name": "body", "type": "ellipsoid", "center": [100, 150], "major": 80, "minor": 70,
             "angle": 1.5708},
            {"id": 2, "name": "head", "type": "ellipsoid", "center": [100, 70], "major": 45, "minor": 44, "angle": 0},
        ],
        "annotations": [{"type": "connection", "first": 1, "second": 2, "curve": [[100, 110]]}],
    }
    json_path = path / "synthetic.json"
    json_path.write_text(json.dumps(annotations))
    return rgba[::-1], json_path


def part_image(obj):
    image = obj.data.depict_texture.layers[0].image
    pixels = np.empty(image.size[0] * image.size[1] * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    return pixels.reshape(image.size[1], image.size[0], 4)


def test_outlines_stay_out_and_hidden_surfaces_take_their_own_colour(addon, tmp_path):
    _drawing, json_path = synthetic_drawing(tmp_path)
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    assert bpy.ops.depict.load_annotations(filepath=str(json_path)) == {'FINISHED'}
    scene = bpy.context.scene
    parts = {o.name: o for o in scene.depict_annotate.collection.objects}
    assert bpy.ops.depict.project_drawing() == {'FINISHED'}
    camera = drawing_camera(scene, addon)
    front = render_unlit(scene, camera, tmp_path / "front.png", 200, 240)
    assert mean_delta_e(addon, scene, front) < 10.0
    # Each part's image: its own colour everywhere, the outlines and the other part gone.
    for name, colour in (("body", (0.8, 0.1, 0.1)), ("head", (0.1, 0.2, 0.8))):
        pixels = part_image(parts[name])
        delta = np.linalg.norm(lab(addon, pixels[..., :3]) - lab(addon, np.array(colour)), axis=-1)
        assert np.percentile(delta, 99) < 3.0, f"{name}: {np.mean(delta > 3.0):.1%} of its image is not its colour"
    # From behind (the drawing camera turned half a turn about the model's centre), the back is the front
    # mirrored: red and blue only (no outline), blue where only the head is, red where only the body is.
    behind = camera.copy()
    scene.collection.objects.link(behind)
    centre = np.mean([np.array(o.matrix_world.translation) for o in parts.values()], axis=0)
    up = np.array(camera.matrix_world.to_3x3().col[1])
    from mathutils import Matrix, Vector
    turn = Matrix.Translation(Vector(centre)) @ Matrix.Rotation(np.pi, 4, Vector(up)) @ \
        Matrix.Translation(-Vector(centre))
    behind.matrix_world = turn @ camera.matrix_world
    back = render_unlit(scene, behind, tmp_path / "back.png", 200, 240)[::-1, ::-1]  # rows top-down, mirrored
    seen = back[..., 3] > 0.99
    assert seen.mean() > 0.2
    back_lab = lab(addon, back[..., :3])
    to = {name: np.linalg.norm(back_lab - lab(addon, np.array(c)), axis=-1)
          for name, c in (("body", (0.8, 0.1, 0.1)), ("head", (0.1, 0.2, 0.8)))}
    assert np.mean(np.minimum(to["body"], to["head"])[seen] < 5.0) > 0.97
    rows = np.arange(240)[:, None]
    assert np.mean(to["head"][seen & (rows < 60)] < 5.0) > 0.95
    assert np.mean(to["body"][seen & (rows > 130)] < 5.0) > 0.95


def test_the_colours_are_texture_layers_that_drag_and_bake(addon):
    scene, parts = load_teddy()
    assert bpy.ops.depict.project_drawing() == {'FINISHED'}
    head = parts["head"]
    for obj in bpy.context.view_layer.objects:
        obj.select_set(obj == head)
    bpy.context.view_layer.objects.active = head
    session = addon.texture.api
    s = session.get_session(head, head.data.depict_texture.layers[0])
    before = s.uv.copy()
    faces = s.patch_faces
    a, b = int(faces[len(faces) // 2]), int(faces[len(faces) // 3])
    w = (1 / 3, 1 / 3, 1 / 3)
    assert bpy.ops.depict.drag_texture(face=a, barycentric=w, face_to=b, barycentric_to=w) == {'FINISHED'}
    moved = session.get_session(head, head.data.depict_texture.layers[0]).uv
    assert np.abs(moved - before).max() > 1e-3, "the drag did not move the projected colours"
    assert bpy.ops.depict.bake_textures(resolution=128, margin=2, assign=True) == {'FINISHED'}
    baked = head.data.materials[0].node_tree.nodes
    image = next(n.image for n in baked if n.bl_idname == "ShaderNodeTexImage")
    pixels = np.empty(128 * 128 * 4, dtype=np.float32)
    image.pixels.foreach_get(pixels)
    rgb = pixels.reshape(-1, 4)[:, :3]
    rgb = rgb[rgb.max(axis=1) > 0.02]  # the baked islands, not the empty space between them
    drawing = drawing_pixels(scene).reshape(-1, 4)
    brown = drawing[drawing[:, 3] > 0.5, :3].mean(axis=0)
    assert np.linalg.norm(lab(addon, np.median(rgb, axis=0)) - lab(addon, brown)) < 15.0


def test_export_leaves_the_parts_uv_maps_as_they_were(addon, tmp_path):
    scene, parts = load_teddy()
    assert bpy.ops.depict.project_drawing() == {'FINISHED'}

    def uv_maps():
        out = {}
        for obj in parts.values():
            for uv_map in obj.data.uv_layers:
                values = np.empty(len(obj.data.loops) * 2)
                uv_map.data.foreach_get("uv", values)
                out[obj.name, uv_map.name] = values
        return out

    before = uv_maps()
    for obj in parts.values():
        obj.select_set(True)  # Edit Mode for the export's bake must not take them along
    assert bpy.ops.depict.export_model(filepath=str(tmp_path / "model.glb"), resolution=64) == {'FINISHED'}
    after = uv_maps()
    assert before.keys() == after.keys()
    assert all(np.array_equal(before[key], after[key]) for key in before), \
        [key for key in before if not np.array_equal(before[key], after[key])]


def test_refuses_without_a_drawing(addon):
    with pytest.raises(RuntimeError):
        bpy.ops.depict.project_drawing()
