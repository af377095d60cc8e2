"""A drawing and its annotation JSON -> a 3D model, headless (thesis ch. 3).

    blender --background --factory-startup --python blender_scripts/annotate_drawing.py -- \
        [--json data/drawings/teddy_bear.json] [--output out] [--samples 16] [--armature]

Loads the annotated drawing with depict.load_annotations (the drawing as an
image underlay, the orthographic 2D camera, one mesh per part built by the
native core), optionally adds the armature (depict.make_armature), and writes
<output>/<name>.blend and <output>/<name>.png: a Cycles (CPU) render from a
three-quarter view, so the depth the annotations gave the model shows. The
main job calls ``build()``. The Depict add-on must be installed; it is
enabled here if it is not yet.
"""

import argparse
import math
import sys
import time
from pathlib import Path

import addon_utils
import bpy
from mathutils import Euler, Matrix, Vector

HERE = Path(__file__).resolve().parent
DEFAULT_JSON = HERE / "data" / "drawings" / "teddy_bear.json"


def parse_arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="annotate_drawing.py", description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=Path, default=DEFAULT_JSON, help="annotation file (docs/annotate.md)")
    parser.add_argument("--output", type=Path, default=Path("out"), help="output folder (default: out)")
    parser.add_argument("--samples", type=int, default=16, help="Cycles samples per pixel")
    parser.add_argument("--resolution", type=int, default=480, help="render width and height in pixels")
    parser.add_argument("--armature", action="store_true", help="also make the armature")
    parser.add_argument("--view", choices=sorted(VIEWS), default="three-quarter", help="render camera direction")
    return parser.parse_args(argv)


def enable_addon():
    for name in ("depict", "bl_ext.user_default.depict"):
        if name in bpy.context.preferences.addons:
            return name
    addon_utils.enable("depict", default_set=True, handle_error=None)
    if "depict" not in bpy.context.preferences.addons:
        raise SystemExit("the Depict add-on is not installed (tools/main_job.sh installs it)")
    return "depict"


def empty_scene():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)


VIEWS = {  # world directions toward the camera; the drawing is the front view (from -y)
    "three-quarter": (-0.6, -1.0, 0.25),  # from the front, the left, above
    "side": (-1.0, -0.02, 0.05),
    "front": (0.0, -1.0, 0.0),
}


def model_centre(scene):
    """The drawing's centre in the world (the model frame's origin, on the floor at half its height)."""
    s = scene.depict_annotate
    return Vector((0.0, 0.0, 0.5 * s.height * s.get("_pixel_size", s.pixel_size)))


def add_view_camera(scene, extent, view="three-quarter"):
    """A perspective camera looking at the model from one of VIEWS."""
    cam = bpy.data.objects.new("Check Camera", bpy.data.cameras.new("Check Camera"))
    scene.collection.objects.link(cam)
    direction = Vector(VIEWS[view]).normalized()
    forward = -direction
    right = forward.cross(Vector((0.0, 0.0, 1.0))).normalized()  # world up (the drawing's up) stays up
    up = right.cross(forward)
    cam.matrix_world = Matrix.Translation(model_centre(scene) + direction * 2.6 * extent) @ Matrix(
        (right, up, -forward)).transposed().to_4x4()
    cam.data.lens = 50
    cam.data.clip_end = 20 * extent
    return cam


def add_lights(scene, extent):
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", 'SUN'))
    sun.data.energy = 3.0
    # From the front (-y), above and from the left, as the drawing's view sees it.
    sun.matrix_world = Matrix.Rotation(math.pi / 2, 4, 'X') @ Euler(
        (math.radians(-35), math.radians(-25), 0.0)).to_matrix().to_4x4()
    scene.collection.objects.link(sun)
    world = scene.world or bpy.data.worlds.new("World")
    scene.world = world
    world.color = (0.8, 0.8, 0.82)
    if world.node_tree is not None and "Background" in world.node_tree.nodes:
        background = world.node_tree.nodes["Background"]
        background.inputs["Color"].default_value = (0.8, 0.8, 0.82, 1.0)
        background.inputs["Strength"].default_value = 0.8


def configure_cycles(scene, samples, resolution):
    """Cycles on the CPU, square renders of ``resolution`` pixels."""
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False  # Debian's Blender is built without OpenImageDenoise
    scene.render.resolution_x = scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100


def build(json_path, output, samples=16, resolution=480, armature=False, view="three-quarter", clear=True):
    """Load json_path, build the model, write <output>/<stem>.blend and .png. Returns the paths.

    clear: start from a scene without objects (the factory cube, light and camera go).
    """
    enable_addon()
    output = Path(output)
    output.mkdir(parents=True, exist_ok=True)
    if clear:
        empty_scene()
    scene = bpy.context.scene
    start = time.perf_counter()
    result = bpy.ops.depict.load_annotations(filepath=str(json_path))
    if result != {'FINISHED'}:
        raise SystemExit(f"depict.load_annotations failed on {json_path}")
    built = time.perf_counter() - start
    s = scene.depict_annotate
    parts = [o for o in s.collection.objects if o.type == 'MESH']
    print(f"annotate_drawing: {len(s.primitives)} primitives, {len(s.annotations)} annotations -> "
          f"{len(parts)} parts in {built:.2f} s; {s.status}")
    if armature:
        bpy.ops.depict.make_armature()

    extent = max(s.width, s.height) * s.get("_pixel_size", s.pixel_size)
    drawing_camera = scene.camera
    scene.camera = add_view_camera(scene, extent, view)
    add_lights(scene, extent)
    configure_cycles(scene, samples, resolution)
    stem = Path(json_path).stem
    png = output / f"{stem}.png"
    scene.render.filepath = str(png)
    bpy.ops.render.render(write_still=True)
    # Keep the drawing's camera as the scene camera of the saved file (the 2D work view).
    scene.camera = drawing_camera
    scene.render.resolution_x, scene.render.resolution_y = s.width, s.height
    blend = output / f"{stem}.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    print(f"annotate_drawing: wrote {blend} and {png}")
    return blend, png


if __name__ == "__main__":
    args = parse_arguments()
    build(args.json, args.output, args.samples, args.resolution, args.armature, args.view)
