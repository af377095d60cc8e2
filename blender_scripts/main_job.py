"""Depict's main job: a drawing through all three systems to a textured, rigged model.

    blender --background --factory-startup --python blender_scripts/main_job.py -- \
        [--output out] [--samples 16] [--resolution 640] [--bake-resolution 512] [--docs-images docs/images]

The thesis's concluding workflow (drawing -> model -> detail -> texture), on
the bundled samples in data/drawings/, headless, through the add-on's
operators only:
  1. model:   teddy_bear.png and its annotations (teddy_bear.json) ->
              depict.load_annotations (one mesh per part) -> depict.make_surface
              (the parts as one closed surface, blended where they meet) ->
              depict.make_armature;
  2. detail:  the shading strokes of teddy_bear_detail.json, drawn over the
              drawing's view -> depict.shading_stroke (eye sockets, brow, a
              crease) on the one surface;
  3. colour:  the drawing's colours on the one surface, projected from its view
              (depict.project_drawing: texture layers under the others);
  4. texture: flower.png on the body's side of the surface -> depict.add_texture, placed by two
              points (depict.place_texture), adjusted with a live constraint
              and pins (depict.drag_texture, depict.add_pin), blended with
              the airbrush (depict.blend_texture);
  5. bake:    depict.bake_textures on the surface, then
              depict.export_model: the surface (a copy) baked into one image;
  6. out:     <output>/depict_demo.glb (one mesh, one material, one
              texture, skinned to the armature), <output>/depict_demo.blend
              (the surface, the parts and every tool's state, still editable), and Cycles
              renders from the drawing's view and two other angles:
              depict_demo_{drawing,three_quarter,side}.png. The file opens as
              the tutorial leaves it: the drawing's camera view beside a
              framed three-quarter view, bones hidden, the Direction light.
Progress goes to the console, one line a stage. The Depict add-on must be
installed (tools/main_job.sh does that); it is enabled here if it is not yet.
Exits non-zero with a message if a stage fails.
"""

import argparse
import json
import sys
import time
from pathlib import Path

import bpy
import numpy as np
from mathutils import Vector

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import annotate_drawing  # noqa: E402  (camera views, lights, add-on enabling)

DRAWINGS = HERE / "data" / "drawings"
STEM = "depict_demo"
STAGES = ("model", "detail", "colour", "texture", "bake", "export", "render", "save")


def parse_arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="main_job.py", description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=Path("out"), help="output folder (default: out)")
    parser.add_argument("--annotations", type=Path, default=DRAWINGS / "teddy_bear.json")
    parser.add_argument("--detail", type=Path, default=DRAWINGS / "teddy_bear_detail.json",
                        help="shading strokes and texture steps, in drawing pixels")
    parser.add_argument("--samples", type=int, default=16, help="Cycles samples per pixel")
    parser.add_argument("--resolution", type=int, default=640, help="render width and height")
    parser.add_argument("--bake-resolution", type=int, default=512, help="baked texture size")
    parser.add_argument("--docs-images", type=Path, default=None,
                        help="also write the renders as JPEG into this folder (the README's: docs/images)")
    return parser.parse_args(argv)


class Progress:
    """One console line per stage, numbered, with its duration."""

    def __init__(self):
        self.start = time.perf_counter()

    def stage(self, name, message):
        k = STAGES.index(name) + 1
        print(f"main_job [{k}/{len(STAGES)}] {name}: {message} ({time.perf_counter() - self.start:.1f} s)",
              flush=True)


def fail(message):
    sys.exit(f"main_job: {message}")


def run(operator, **properties):
    """Call a depict.* operator; a refusal ends the job with the operator's message."""
    try:
        result = operator(**properties)
    except RuntimeError as error:
        fail(f"{operator.idname_py()} refused: {error}")
    if result != {'FINISHED'}:
        fail(f"{operator.idname_py()} returned {result}")


def activate(obj):
    for other in bpy.context.view_layer.objects:
        other.select_set(other == obj)
    bpy.context.view_layer.objects.active = obj


class Drawing:
    """Drawing pixels <-> the world, through the drawing's orthographic camera
    (it frames the drawing exactly, whichever way the world holds it)."""

    def __init__(self, scene, addon):
        self.scene = scene
        self.colours = sys.modules[addon + ".annotate.colours"]
        self.session = sys.modules[addon + ".texture.api"]
        self.camera = scene.camera
        if self.camera is None or self.camera.data.type != 'ORTHO':
            fail("depict.load_annotations did not set up the drawing's orthographic camera")
        settings = scene.depict_annotate
        self.size = (settings.width, settings.height)
        self.clip = self.colours.world_to_clip(scene, self.camera, *self.size)

    def ray(self, pixel):
        """(origin, direction) in the world of the drawing's view ray through a pixel (origin top left, y down)."""
        x, y = pixel
        origins, directions = self.colours.pixel_rays(self.clip, np.array([[x, self.size[1] - y]], dtype=float),
                                                      *self.size)
        return Vector(origins[0]), Vector(directions[0])

    def camera_point(self, pixel):
        """The drawing camera's normalized image coordinates ((0, 0) bottom left) of a drawing pixel."""
        return (pixel[0] / self.size[0], 1.0 - pixel[1] / self.size[1])

    def surface(self, obj, pixel):
        """The point of obj under a drawing pixel, seen from the drawing's view: (face, barycentric)."""
        to_local = obj.matrix_world.inverted()
        origin, direction = self.ray(pixel)
        hit, location, _normal, _face = obj.ray_cast(to_local @ origin, to_local.to_3x3() @ direction)
        if not hit:
            fail(f"drawing pixel {pixel} is not over part '{obj.name}'")
        point = self.session.surface_point_near(obj, obj.matrix_world @ location)
        return {"face": point.face, "barycentric": tuple(point.barycentric)}


def part(scene, addon, name):
    """The object that shows part ``name``: the one surface, or the part itself when there is none."""
    surface = sys.modules[addon + ".annotate.one_surface"].surface_object(scene)
    if surface is not None:
        return surface
    parts = sys.modules[addon + ".annotate.model"].part_objects(scene)
    for obj in parts.values():
        if obj.name == name:
            return obj
    fail(f"the model has no part '{name}' (parts: {sorted(o.name for o in parts.values())})")


def build_model(progress, args, addon):
    run(bpy.ops.depict.load_annotations, filepath=str(args.annotations))
    scene = bpy.context.scene
    settings = scene.depict_annotate
    parts = len(sys.modules[addon + ".annotate.model"].part_objects(scene))
    run(bpy.ops.depict.make_surface)
    run(bpy.ops.depict.make_armature)
    armatures = [o for o in scene.objects if o.type == 'ARMATURE']
    surface = settings.surface
    progress.stage("model", f"{len(settings.primitives)} primitives, {len(settings.annotations)} annotations -> "
                   f"{parts} parts -> one surface of {len(surface.data.vertices)} vertices, "
                   f"{sum(len(a.data.bones) for a in armatures)} bones")


def add_detail(progress, drawing, addon, strokes, light):
    scene = drawing.scene
    # Widths and refinement thresholds are render pixels of the scene camera:
    # drawing pixels at the drawing's own resolution.
    settings = scene.depict_annotate
    scene.render.resolution_x, scene.render.resolution_y = settings.width, settings.height
    scene.render.resolution_percentage = 100
    for stroke in strokes:
        obj = part(scene, addon, stroke["part"])
        activate(obj)
        points = [{"name": "", "co": drawing.camera_point(p)} for p in stroke["points"]]
        run(bpy.ops.depict.shading_stroke, space='CAMERA', points=points, kind=stroke["kind"],
            mode=stroke["mode"], value=stroke["value"], opacity=stroke["opacity"], width=stroke["width"],
            softness=stroke["softness"], glossiness=stroke["glossiness"], light_source='DIRECTION', light_direction=light)
    counts = {}
    for stroke in strokes:
        counts[stroke["part"]] = counts.get(stroke["part"], 0) + 1
    shown = part(scene, addon, strokes[0]["part"]).name if strokes else ""
    progress.stage("detail", ", ".join(f"{n} strokes on {name}" for name, n in counts.items()) + f" ({shown})")


def add_colours(progress, scene):
    """The drawing's colours on what the model shows (depict.project_drawing), under the textures that follow."""
    run(bpy.ops.depict.project_drawing)
    shown = [o for o in scene.depict_annotate.collection.objects if o.type == 'MESH' and o.visible_get()]
    layers = sum(len(o.data.depict_texture.layers) for o in shown)
    progress.stage("colour", f"the drawing projected onto {', '.join(o.name for o in shown)} "
                   f"({layers} texture layers)")


def add_texture(progress, drawing, addon, steps):
    scene = drawing.scene
    obj = part(scene, addon, steps["part"])
    activate(obj)
    at = lambda pixel: drawing.surface(obj, pixel)  # noqa: E731
    place = steps["place"]
    first, second = (at(p) for p in place["points"])
    run(bpy.ops.depict.add_texture, filepath=str(DRAWINGS / steps["image"]), height=steps["height"],
        up=tuple(obj.matrix_world.inverted().to_3x3() @ drawing.camera.matrix_world.to_3x3().col[1]), **first)
    run(bpy.ops.depict.place_texture, face=first["face"], barycentric=first["barycentric"],
        face_2=second["face"], barycentric_2=second["barycentric"],
        texture_point=place["texture_points"][0], texture_point_2=place["texture_points"][1])
    for pixel in steps["pins"]:
        run(bpy.ops.depict.add_pin, **at(pixel))
    for drag in steps["drags"]:
        start, end = at(drag["from"]), at(drag["to"])
        run(bpy.ops.depict.drag_texture, face=start["face"], barycentric=start["barycentric"],
            face_to=end["face"], barycentric_to=end["barycentric"])
    airbrush = steps["airbrush"]
    stroke = [{"name": "", "location": (-1, -1), **at(p)} for p in airbrush["points"]]
    run(bpy.ops.depict.blend_texture, stroke=stroke, radius=airbrush["radius"], unit='SCENE',
        flow=airbrush["flow"])
    layer = obj.data.depict_texture.layers[-1]
    progress.stage("texture", f"'{steps['image']}' on {obj.name}: placed by two points, "
                   f"{len(layer.pins)} pins, airbrushed")
    return obj


def bake(progress, obj, resolution):
    activate(obj)
    # assign=False: the part keeps showing its live Depict material, so the
    # textures stay editable by hand in the saved file (the bake is kept).
    run(bpy.ops.depict.bake_textures, resolution=resolution, margin=4, assign=False)
    progress.stage("bake", f"{obj.name}'s textures baked into one {resolution}² image")


def export_gltf(progress, scene, output, resolution):
    """The whole model as one mesh with one baked texture and the armature
    (depict.export_model: a joined copy, baked, exported, removed)."""
    path = output / f"{STEM}.glb"
    run(bpy.ops.depict.export_model, filepath=str(path), resolution=resolution)
    armatures = [o for o in scene.objects if o.type == 'ARMATURE']
    progress.stage("export", f"{path.name}: the one surface, one {resolution}² texture, one material, "
                   f"{sum(len(a.data.bones) for a in armatures)} bones")
    return path


def frame_closer(camera, factor):
    """Move ``camera`` along its view axis to ``factor`` of its distance from
    what it looks at (add_view_camera frames the whole drawing; the model is
    smaller)."""
    target = annotate_drawing.model_centre(camera.users_scene[0])
    forward = camera.matrix_world.to_3x3() @ Vector((0.0, 0.0, -1.0))
    distance = (target - camera.matrix_world.translation).dot(forward)
    camera.location = camera.matrix_world.translation + forward * (1.0 - factor) * distance


def save_jpeg(scene, png, jpeg, quality=90):
    """A JPEG copy of a render (for the docs)."""
    image = bpy.data.images.load(str(png))
    settings = scene.render.image_settings
    saved = settings.file_format, settings.color_mode, settings.quality
    settings.file_format, settings.color_mode, settings.quality = 'JPEG', 'RGB', quality
    try:
        image.save_render(str(jpeg), scene=scene)
    finally:
        settings.file_format, settings.color_mode, settings.quality = saved
        bpy.data.images.remove(image)


def render_views(progress, scene, output, samples, resolution, docs=None):
    settings = scene.depict_annotate
    extent = max(settings.width, settings.height) * settings.pixel_size
    drawing_camera = scene.camera
    annotate_drawing.add_lights(scene, extent)
    annotate_drawing.configure_cycles(scene, samples, resolution)
    scene.render.film_transparent = False
    underlays = [o for o in scene.objects if o.type == 'EMPTY' and o.empty_display_type == 'IMAGE']
    for underlay in underlays:
        underlay.hide_render = True
    paths = []
    for view in ("front", "three-quarter", "side"):
        camera = annotate_drawing.add_view_camera(scene, extent, view)
        frame_closer(camera, 0.75)
        scene.camera = camera
        name = "drawing" if view == "front" else view.replace("-", "_")
        path = output / f"{STEM}_{name}.png"
        scene.render.filepath = str(path)
        bpy.ops.render.render(write_still=True)
        if not path.is_file():
            fail(f"render did not write {path}")
        paths.append(path)
        if docs is not None:
            save_jpeg(scene, path, docs / f"{STEM}_{name}.jpg")
    scene.camera = drawing_camera  # the 2D work view stays the file's camera
    for camera in [o for o in scene.objects if o.type == 'CAMERA' and o != drawing_camera]:
        data = camera.data
        bpy.data.objects.remove(camera)  # the render cameras are no part of the model
        bpy.data.cameras.remove(data)
    scene.render.resolution_x, scene.render.resolution_y = settings.width, settings.height
    progress.stage("render", ", ".join(p.name for p in paths))
    return paths


def set_up_file(scene, addon, light):
    """The saved file as the tutorial leaves it: the drawing's camera in the left view and the model
    framed from the front left in the right one, bones hidden, Shading's light the tutorial's
    Direction (the one the strokes were drawn under)."""
    for armature in [o for o in scene.objects if o.type == 'ARMATURE']:
        armature.hide_set(True)
    scene.depict_shading.light_source = 'DIRECTION'
    scene.depict_shading.light_direction = light
    window = bpy.context.window_manager.windows[0]
    with bpy.context.temp_override(window=window, screen=window.screen):
        checking = sys.modules[addon + ".annotate.drawing"].set_up_views(bpy.context)
    if checking is None:
        fail("the file's screen could not be split into the work view and the checking view")


def main():
    args = parse_arguments()
    output = args.output.resolve()
    output.mkdir(parents=True, exist_ok=True)
    addon = annotate_drawing.enable_addon()
    print(f"main_job: add-on '{addon}' enabled; writing into {output}", flush=True)
    detail = json.loads(args.detail.read_text())
    if detail.get("format") != "depict-demo-detail":
        fail(f"{args.detail} is not a Depict demo detail file")

    progress = Progress()
    annotate_drawing.empty_scene()
    build_model(progress, args, addon)
    scene = bpy.context.scene
    drawing = Drawing(scene, addon)
    add_detail(progress, drawing, addon, detail["shading_strokes"], detail["light"]["direction"])
    add_colours(progress, scene)
    textured = add_texture(progress, drawing, addon, detail["texture"])
    bake(progress, textured, args.bake_resolution)
    export_gltf(progress, scene, output, args.bake_resolution)
    render_views(progress, scene, output, args.samples, args.resolution, args.docs_images)
    set_up_file(scene, addon, detail["light"]["direction"])
    blend = output / f"{STEM}.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend), check_existing=False)
    progress.stage("save", f"{blend.name}")
    print(f"main_job: done; outputs in {output}", flush=True)


main()
